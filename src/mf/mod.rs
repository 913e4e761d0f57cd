//! The Magic Formula tyre model of the property files simulators load: its coefficient sets
//! for MF 5.2 (`FITTYP = 6`, the PAC2002 equations) and MF 6.1 (`FITTYP = 61`), the `.tir`
//! file ([`tir`]) and the steady-state evaluator of F_x, F_y and M_z, pure and combined
//! slip, with load, camber and (6.1) pressure dependence (`USE_MODE = 4`; no turn slip, no
//! relaxation, M_x and M_y not evaluated).
//!
//! Signs are ISO (those of the files): the longitudinal slip `SL` is positive when driving
//! (bristle's practical slip κx = −SL), the slip angle α and the camber γ are the chapter's
//! (α > 0 gives F_y < 0; γ > 0 gives F_y < 0 through φ = −sin γ (1 − ε_r)/r_r), and the
//! forces and moments are those the road applies to the tyre, as in bristle. Units SI:
//! N, N·m, rad, m.
//!
//! The two versions differ where their references differ: MF 5.2 takes the slip angle α
//! itself and γ in the formulas (Pacejka, *Tyre and Vehicle Dynamics*, 2002, sect. 4.3.2, as
//! PAC2002 readers evaluate it, trail times F_y0 with camber); MF 6.1 takes α* = tan α and
//! γ* = sin γ, the camber stiffness PKY6/PKY7 and the trail times F_y at γ = 0 (Pacejka,
//! 3rd ed. 2012, sect. 4.3.2, as MF-Tyre 6.1 evaluates it, turn-slip factors ζ = 1).

pub mod keys;
pub mod tir;

pub use keys::{KeyDef, Versions, ALL_KEYS, K, KEYS};

use std::f64::consts::FRAC_2_PI;

/// The Magic Formula version of a property file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// MF 5.2, `FITTYP = 6` (PAC2002).
    V52,
    /// MF 6.1, `FITTYP = 61`.
    V61,
}

impl Version {
    /// The file's `FITTYP`.
    pub fn fittyp(self) -> u32 {
        match self {
            Version::V52 => 6,
            Version::V61 => 61,
        }
    }

    /// The version of a `FITTYP`, if bristle evaluates it.
    pub fn from_fittyp(f: f64) -> Option<Version> {
        if f == 6.0 {
            Some(Version::V52)
        } else if f == 61.0 {
            Some(Version::V61)
        } else {
            None
        }
    }

    /// "5.2" or "6.1".
    pub fn name(self) -> &'static str {
        match self {
            Version::V52 => "5.2",
            Version::V61 => "6.1",
        }
    }

    /// Whether this version's template has the key.
    pub fn has(self, k: &KeyDef) -> bool {
        matches!(
            (self, k.versions),
            (_, Versions::Both) | (Version::V52, Versions::V52) | (Version::V61, Versions::V61)
        )
    }
}

/// A complete coefficient set: every key of [`KEYS`] with a value (the neutral one unless set).
#[derive(Debug, Clone, PartialEq)]
pub struct Coefficients {
    /// The version whose equations evaluate it.
    pub version: Version,
    values: Vec<f64>,
}

impl Coefficients {
    /// Every key at its neutral value, `FITTYP` that of `version`.
    pub fn neutral(version: Version) -> Coefficients {
        let mut c = Coefficients {
            version,
            values: KEYS.iter().map(|k| k.neutral).collect(),
        };
        c.set(K::FITTYP, version.fittyp() as f64);
        c
    }

    /// The value of a key.
    pub fn get(&self, k: K) -> f64 {
        self.values[k as usize]
    }

    /// Sets a key.
    pub fn set(&mut self, k: K, v: f64) {
        self.values[k as usize] = v;
    }

    /// Steady-state forces and moment (`USE_MODE = 4`: combined slip) at the ISO longitudinal
    /// slip `sl`, the slip angle `alpha` (rad), the camber `gamma` (rad) and the load `fz`
    /// (N), at the file's inflation pressure (6.1).
    pub fn eval(&self, sl: f64, alpha: f64, gamma: f64, fz: f64) -> MfForces {
        Eval::new(self, fz).combined(sl, alpha, gamma)
    }
}

/// F_x, F_y (N) and M_z (N·m) of the Magic Formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MfForces {
    /// Longitudinal force, N.
    pub fx: f64,
    /// Lateral force, N.
    pub fy: f64,
    /// Aligning moment about the contact centre, N·m.
    pub mz: f64,
}

/// y = D sin(C atan(B x − E (B x − atan B x))) without D: the Magic Formula's shape (2.90).
pub(crate) fn shape(b: f64, c: f64, e: f64, x: f64) -> f64 {
    let bx = b * x;
    (c * (bx - e * (bx - bx.atan())).atan()).sin()
}

/// cos(C atan(B x − E (B x − atan B x))): the weighting functions' and the trail's shape.
fn cos_shape(b: f64, c: f64, e: f64, x: f64) -> f64 {
    let bx = b * x;
    (c * (bx - e * (bx - bx.atan())).atan()).cos()
}

/// sgn with sgn(0) = 1, as the references' `sign` of a slip that is exactly zero is
/// immaterial (its terms multiply zero) except in E's asymmetry, where 1 is the convention.
fn sgn(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// The load-dependent quantities of one evaluation.
struct Eval<'a> {
    c: &'a Coefficients,
    fz: f64,
    fz0: f64,
    dfz: f64,
    dpi: f64,
    r0: f64,
}

/// Pure lateral slip: F_y0 and the parts the combined formulas and M_z reuse.
struct Lateral {
    fy0: f64,
    mu_y: f64,
    ky: f64,
    by: f64,
    cy: f64,
    shy: f64,
    svy: f64,
}

impl<'a> Eval<'a> {
    fn new(c: &'a Coefficients, fz: f64) -> Eval<'a> {
        let fz0 = c.get(K::FNOMIN) * c.get(K::LFZO);
        let dpi = match c.version {
            Version::V52 => 0.0,
            Version::V61 => {
                let p0 = c.get(K::NOMPRES);
                if p0 > 0.0 {
                    (c.get(K::INFLPRES) - p0) / p0
                } else {
                    0.0
                }
            }
        };
        Eval {
            c,
            fz,
            fz0,
            dfz: (fz - fz0) / fz0,
            dpi,
            r0: c.get(K::UNLOADED_RADIUS),
        }
    }

    fn p(&self, k: K) -> f64 {
        self.c.get(k)
    }

    /// The slip angle and camber as the version's formulas take them: (α, γ) for 5.2,
    /// (tan α, sin γ) for 6.1.
    fn angles(&self, alpha: f64, gamma: f64) -> (f64, f64) {
        match self.c.version {
            Version::V52 => (alpha, gamma),
            Version::V61 => (alpha.tan(), gamma.sin()),
        }
    }

    /// Fx0, and the slip stiffness K_xκ.
    fn fx0(&self, kappa: f64, g: f64) -> (f64, f64) {
        let (p, fz, dfz, dpi) = (|k| self.p(k), self.fz, self.dfz, self.dpi);
        let g = match self.c.version {
            Version::V52 => g * p(K::LGAX),
            Version::V61 => g,
        };
        let cx = p(K::PCX1) * p(K::LCX);
        let mu = (p(K::PDX1) + p(K::PDX2) * dfz)
            * (1.0 + p(K::PPX3) * dpi + p(K::PPX4) * dpi * dpi)
            * (1.0 - p(K::PDX3) * g * g)
            * p(K::LMUX);
        let dx = mu * fz;
        let kx = fz
            * (p(K::PKX1) + p(K::PKX2) * dfz)
            * (p(K::PKX3) * dfz).exp()
            * (1.0 + p(K::PPX1) * dpi + p(K::PPX2) * dpi * dpi)
            * p(K::LKX);
        let bx = kx / (cx * dx);
        let shx = (p(K::PHX1) + p(K::PHX2) * dfz) * p(K::LHX);
        let svx = fz * (p(K::PVX1) + p(K::PVX2) * dfz) * p(K::LVX) * p(K::LMUX);
        let kx_s = kappa + shx;
        let ex = ((p(K::PEX1) + p(K::PEX2) * dfz + p(K::PEX3) * dfz * dfz)
            * (1.0 - p(K::PEX4) * sgn(kx_s))
            * p(K::LEX))
        .min(1.0);
        (dx * shape(bx, cx, ex, kx_s) + svx, kx)
    }

    /// Fy0 at the version's angles (a, g), and what the combined formulas reuse.
    fn fy0(&self, a: f64, g: f64) -> Lateral {
        let (p, fz, fz0, dfz, dpi) = (|k| self.p(k), self.fz, self.fz0, self.dfz, self.dpi);
        let cy = p(K::PCY1) * p(K::LCY);
        let g = match self.c.version {
            Version::V52 => g * p(K::LGAY),
            Version::V61 => g,
        };
        let (ky, shy, svy) = match self.c.version {
            Version::V52 => {
                let ky = p(K::PKY1)
                    * fz0
                    * (2.0 * (fz / (p(K::PKY2) * fz0)).atan()).sin()
                    * (1.0 - p(K::PKY3) * g.abs())
                    * p(K::LKY);
                let shy = (p(K::PHY1) + p(K::PHY2) * dfz) * p(K::LHY) + p(K::PHY3) * g;
                let svy = fz
                    * ((p(K::PVY1) + p(K::PVY2) * dfz) * p(K::LVY)
                        + (p(K::PVY3) + p(K::PVY4) * dfz) * g)
                    * p(K::LMUY);
                (ky, shy, svy)
            }
            Version::V61 => {
                let ky = p(K::PKY1)
                    * fz0
                    * (1.0 + p(K::PPY1) * dpi)
                    * (1.0 - p(K::PKY3) * g.abs())
                    * (p(K::PKY4)
                        * (fz
                            / ((p(K::PKY2) + p(K::PKY5) * g * g)
                                * (1.0 + p(K::PPY2) * dpi)
                                * fz0))
                            .atan())
                    .sin()
                    * p(K::LKY);
                let svyg = fz * (p(K::PVY3) + p(K::PVY4) * dfz) * g * p(K::LKYC) * p(K::LMUY);
                let svy = fz * (p(K::PVY1) + p(K::PVY2) * dfz) * p(K::LVY) * p(K::LMUY) + svyg;
                let kyg0 =
                    fz * (p(K::PKY6) + p(K::PKY7) * dfz) * (1.0 + p(K::PPY5) * dpi) * p(K::LKYC);
                let shy = (p(K::PHY1) + p(K::PHY2) * dfz) * p(K::LHY) + (kyg0 * g - svyg) / ky;
                (ky, shy, svy)
            }
        };
        let ay = a + shy;
        let mu_y = (p(K::PDY1) + p(K::PDY2) * dfz)
            * (1.0 + p(K::PPY3) * dpi + p(K::PPY4) * dpi * dpi)
            * (1.0 - p(K::PDY3) * g * g)
            * p(K::LMUY);
        let dy = mu_y * fz;
        let e5 = match self.c.version {
            Version::V52 => 0.0,
            Version::V61 => p(K::PEY5) * g * g,
        };
        let ey = ((p(K::PEY1) + p(K::PEY2) * dfz)
            * (1.0 + e5 - (p(K::PEY3) + p(K::PEY4) * g) * sgn(ay))
            * p(K::LEY))
        .min(1.0);
        let by = ky / (cy * dy);
        Lateral {
            fy0: dy * shape(by, cy, ey, ay) + svy,
            mu_y,
            ky,
            by,
            cy,
            shy,
            svy,
        }
    }

    /// F_x, F_y, M_z at combined slip (the pure-slip values where the other slip is zero).
    fn combined(&self, sl: f64, alpha: f64, gamma: f64) -> MfForces {
        let p = |k| self.p(k);
        let (fz, fz0, dfz, dpi, r0) = (self.fz, self.fz0, self.dfz, self.dpi, self.r0);
        let (a, g) = self.angles(alpha, gamma);
        let kappa = sl;
        let (fx0, kx) = self.fx0(kappa, g);
        let lat = self.fy0(a, g);
        // The trail multiplies F_y0 with camber in 5.2, at γ = 0 in 6.1.
        let fy0_no_camber = match self.c.version {
            Version::V52 => lat.fy0,
            Version::V61 => self.fy0(a, 0.0).fy0,
        };
        let v61 = self.c.version == Version::V61;
        // Fx: Gxα.
        let rbx3 = if v61 { p(K::RBX3) * g * g } else { 0.0 };
        let bxa = (p(K::RBX1) + rbx3) * (p(K::RBX2) * kappa).atan().cos() * p(K::LXAL);
        let (cxa, exa, shxa) = (
            p(K::RCX1),
            (p(K::REX1) + p(K::REX2) * dfz).min(1.0),
            p(K::RHX1),
        );
        let gxa = cos_shape(bxa, cxa, exa, a + shxa) / cos_shape(bxa, cxa, exa, shxa);
        let fx = gxa * fx0;
        // Fy: Gyκ and the κ-induced side force.
        let rby4 = if v61 { p(K::RBY4) * g * g } else { 0.0 };
        let byk = (p(K::RBY1) + rby4) * (p(K::RBY2) * (a - p(K::RBY3))).atan().cos() * p(K::LYKA);
        let (cyk, eyk, shyk) = (
            p(K::RCY1),
            (p(K::REY1) + p(K::REY2) * dfz).min(1.0),
            p(K::RHY1) + p(K::RHY2) * dfz,
        );
        let gyk = cos_shape(byk, cyk, eyk, kappa + shyk) / cos_shape(byk, cyk, eyk, shyk);
        let dvyk = lat.mu_y
            * fz
            * (p(K::RVY1) + p(K::RVY2) * dfz + p(K::RVY3) * g)
            * (p(K::RVY4) * a).atan().cos();
        let svyk = dvyk * (p(K::RVY5) * (p(K::RVY6) * kappa).atan()).sin() * p(K::LVYKA);
        let fy = gyk * lat.fy0 + svyk;
        // Mz: the trail and the residual moment at the equivalent slip angles, and Fx's arm.
        let gz = if v61 { g } else { g * p(K::LGAZ) };
        let sht = p(K::QHZ1) + p(K::QHZ2) * dfz + (p(K::QHZ3) + p(K::QHZ4) * dfz) * gz;
        let at = a + sht;
        let ar = a + lat.shy + lat.svy / lat.ky;
        // (4.E40) with QBZ4 and without QBZ6 in 6.1 too, as the MF-Tyre 6.1.2 manual and the
        // published 6.1 files have it (the book's QBZ6 is in no file; MFeval and TyreDyn drop
        // it likewise).
        let bt = (p(K::QBZ1) + p(K::QBZ2) * dfz + p(K::QBZ3) * dfz * dfz)
            * (1.0 + p(K::QBZ4) * gz + p(K::QBZ5) * gz.abs())
            * p(K::LKY)
            / p(K::LMUY);
        let ct = p(K::QCZ1);
        let dt = fz
            * (r0 / fz0)
            * (p(K::QDZ1) + p(K::QDZ2) * dfz)
            * (1.0 - if v61 { p(K::PPZ1) * dpi } else { 0.0 })
            * p(K::LTR)
            * if v61 {
                1.0 + p(K::QDZ3) * gz.abs() + p(K::QDZ4) * gz * gz
            } else {
                1.0 + p(K::QDZ3) * gz + p(K::QDZ4) * gz * gz
            };
        let et = ((p(K::QEZ1) + p(K::QEZ2) * dfz + p(K::QEZ3) * dfz * dfz)
            * (1.0 + (p(K::QEZ4) + p(K::QEZ5) * gz) * FRAC_2_PI * (bt * ct * at).atan()))
        .min(1.0);
        let br = p(K::QBZ9) * p(K::LKY) / p(K::LMUY) + p(K::QBZ10) * lat.by * lat.cy;
        let dr = fz
            * r0
            * p(K::LMUY)
            * if v61 {
                (p(K::QDZ6) + p(K::QDZ7) * dfz) * p(K::LRES)
                    + ((p(K::QDZ8) + p(K::QDZ9) * dfz) * (1.0 + p(K::PPZ2) * dpi)
                        + (p(K::QDZ10) + p(K::QDZ11) * dfz) * gz.abs())
                        * gz
                        * p(K::LKZC)
            } else {
                (p(K::QDZ6) + p(K::QDZ7) * dfz) * p(K::LRES) + (p(K::QDZ8) + p(K::QDZ9) * dfz) * gz
            };
        let r = (kx / lat.ky) * kappa;
        // The equivalent slip angles: the 6.1 slips are tangents already.
        let eq = |x: f64| -> f64 {
            if v61 {
                (x * x + r * r).sqrt() * sgn(x)
            } else {
                (x.tan().powi(2) + r * r).sqrt().atan() * sgn(x)
            }
        };
        let (ateq, areq) = (eq(at), eq(ar));
        let cos_a = alpha.cos();
        let t = dt * cos_shape(bt, ct, et, ateq) * cos_a;
        let mzr = dr * (br * areq).atan().cos() * cos_a;
        let s = r0
            * (p(K::SSZ1) + p(K::SSZ2) * (fy / fz0) + (p(K::SSZ3) + p(K::SSZ4) * dfz) * gz)
            * p(K::LS);
        let fy_prime = gyk * fy0_no_camber;
        MfForces {
            fx,
            fy,
            mz: -t * fy_prime + mzr + s * fx,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(version: Version) -> Coefficients {
        let mut c = Coefficients::neutral(version);
        for (k, v) in [
            (K::PCX1, 1.6),
            (K::PDX1, 1.1),
            (K::PEX1, 0.3),
            (K::PEX4, 0.1),
            (K::PKX1, 20.0),
            (K::PCY1, 1.3),
            (K::PDY1, 0.9),
            (K::PEY1, -0.5),
            (K::PKY1, -15.0),
            (K::QBZ1, 8.0),
            (K::QCZ1, 1.2),
            (K::QDZ1, 0.1),
            (K::RBX1, 12.0),
            (K::RBY1, 10.0),
        ] {
            c.set(k, v);
        }
        c
    }

    #[test]
    fn pure_slip_is_the_formula_at_the_nominal_load() {
        for v in [Version::V52, Version::V61] {
            let c = sample(v);
            let fz = c.get(K::FNOMIN);
            for &sl in &[-0.3, -0.05, 0.02, 0.2] {
                let f = c.eval(sl, 0.0, 0.0, fz);
                let e = 0.3 * (1.0 - 0.1 * sl.signum());
                let d = 1.1 * fz;
                let want = d * shape(20.0 * fz / (1.6 * d), 1.6, e, sl);
                assert!(
                    (f.fx - want).abs() < 1e-9 * d,
                    "{v:?} {sl}: {} vs {want}",
                    f.fx
                );
                assert_eq!(f.fy, 0.0);
            }
            for &al in &[-0.2f64, 0.01, 0.1, 0.4] {
                let f = c.eval(0.0, al, 0.0, fz);
                let d = 0.9 * fz;
                let x = if v == Version::V61 { al.tan() } else { al };
                let want = d * shape(-15.0 * fz / (1.3 * d), 1.3, -0.5, x);
                assert!((f.fy - want).abs() < 1e-9 * d, "{v:?} {al}");
                assert!(f.fx.abs() < 1e-12, "no Fx without longitudinal slip");
                // The trail's moment: α > 0 gives Fy < 0 and Mz > 0.
                assert_eq!(f.mz > 0.0, al > 0.0, "{v:?} {al}: Mz {}", f.mz);
            }
        }
    }

    /// QBZ4 scales the trail's stiffness factor by (1 + QBZ4 γ*) in both versions (γ* = γ in
    /// 5.2, sin γ in 6.1): the same moment as QBZ1 scaled by that factor.
    #[test]
    fn qbz4_scales_the_trail_stiffness_in_both_versions() {
        for v in [Version::V52, Version::V61] {
            let (gamma, q) = (0.05_f64, 0.4);
            let g_star = if v == Version::V61 {
                gamma.sin()
            } else {
                gamma
            };
            let mut with = sample(v);
            with.set(K::QBZ4, q);
            let mut scaled = sample(v);
            scaled.set(K::QBZ1, 8.0 * (1.0 + q * g_star));
            let fz = with.get(K::FNOMIN);
            for &al in &[-0.1, 0.03, 0.15] {
                let (a, b) = (
                    with.eval(0.0, al, gamma, fz),
                    scaled.eval(0.0, al, gamma, fz),
                );
                assert!(
                    (a.mz - b.mz).abs() <= 1e-12 * a.mz.abs().max(1.0),
                    "{v:?} {al}"
                );
                assert_ne!(
                    a.mz,
                    sample(v).eval(0.0, al, gamma, fz).mz,
                    "{v:?}: QBZ4 acts"
                );
            }
        }
    }

    #[test]
    fn combined_slip_reduces_both_forces() {
        for v in [Version::V52, Version::V61] {
            let c = sample(v);
            let fz = c.get(K::FNOMIN);
            let px = c.eval(-0.1, 0.0, 0.0, fz);
            let py = c.eval(0.0, 0.1, 0.0, fz);
            let both = c.eval(-0.1, 0.1, 0.0, fz);
            assert!(both.fx.abs() < px.fx.abs() && both.fx < 0.0, "{v:?}");
            assert!(both.fy.abs() < py.fy.abs() && both.fy < 0.0, "{v:?}");
        }
    }
}
