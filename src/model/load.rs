//! The load model: how the patch, the pressure and the friction follow the vertical load.
//!
//! **An extension beyond the chapter**, which solves the patch at one given load (its data
//! set (11.52) fixes a, b and p0). In a vehicle the load moves, and a tire's characteristics
//! with it, so a parameter file may carry a `[load]` table (docs/parameters.md):
//!
//! - half-length and half-width follow power laws of the load,
//!   a(F_z) = a₀ (F_z/F_z0)^n_a and b(F_z) = b₀ (F_z/F_z0)^n_b, where a₀, b₀ and F_z0 are the
//!   file's patch and its load ((11.6), (11.9));
//! - the peak pressure follows from the load and the patch by the same relations: for every
//!   shape F_z = (2/3) p0 · area and the area is proportional to a b, so
//!   p0(F_z) = p0₀ (F_z/F_z0) (a₀ b₀)/(a b);
//! - the friction coefficients degrade with the load (measured tires lose friction with
//!   load; the Magic Formula's PDX2, PDY2): μ(F_z) = μ (1 + p_μ df_z), df_z = (F_z − F_z0)/F_z0,
//!   for μ0 and μ1 alike (χ is kept);
//! - the tread and carcass stiffnesses, the rolling radius and ε_r do not change.
//!
//! Without a `[load]` table the tire is exactly the chapter's, at its one load.

use super::Tire;
use crate::error::{Error, Result};
use crate::number::num;

/// How the patch, pressure and friction of a tire follow its vertical load (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadModel {
    /// The nominal load F_z0, N: the load of the parameter file's patch and pressure
    /// ((11.6), (11.9)), where the tire is the file's, bit for bit.
    pub fz0: f64,
    /// Exponent n_a of the half-length a ∝ F_z^n_a, in (0, 1] (the patch lengthens with load).
    pub na: f64,
    /// Exponent n_b of the half-width b ∝ F_z^n_b, in [0, 1].
    pub nb: f64,
    /// Friction load degression p_μ: μ(F_z) = μ (1 + p_μ (F_z − F_z0)/F_z0), in [−1, 1].
    pub p_mu: f64,
    /// Vertical stiffness C_z, N/m, where given: not used by the brush model; written as the
    /// Magic Formula file's VERTICAL_STIFFNESS.
    pub cz: Option<f64>,
}

/// The `[load]` table's defaults (what `bristle params --load` prints), for the chapter's
/// tire: the local slopes d ln a/d ln F_z and d ln b/d ln F_z of the MF 6.1 contact-patch
/// relations (Pacejka & Besselink) with the published MF-Tyre 6.1 sample coefficients
/// ([`MF61_SAMPLE_CONTACT_PATCH`]), scaled to this tire (unloaded radius r_r, and the
/// deflection and width that give a = 0.075 m and b = 0.056 m at its 3360 N); C_z is that
/// deflection's stiffness; p_μ within the PDX2, PDY2 of published passenger-car files.
pub const LOAD_DEFAULTS: LoadDefaults = LoadDefaults {
    na: 0.63,
    nb: 0.11,
    p_mu: -0.08,
    cz: 1.24e5,
};

/// The coefficients Q_RA1, Q_RA2, Q_RB1, Q_RB2 of the MF-Tyre 6.1 sample file's
/// `[CONTACT_PATCH]` (a 205/60R15 tire), from which [`LOAD_DEFAULTS`] come.
pub const MF61_SAMPLE_CONTACT_PATCH: [f64; 4] = [0.671, 0.733, 1.059, -1.1878];

/// The values of [`LOAD_DEFAULTS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadDefaults {
    /// n_a.
    pub na: f64,
    /// n_b.
    pub nb: f64,
    /// p_μ.
    pub p_mu: f64,
    /// C_z, N/m.
    pub cz: f64,
}

/// The smallest friction factor 1 + p_μ df_z a load may give.
const MIN_FRICTION_FACTOR: f64 = 0.1;

impl LoadModel {
    /// Checks every coefficient against its range; the error names the key.
    pub fn validate(&self) -> Result<()> {
        let bad = |key: &str, value: f64, allowed: &'static str| Error::InvalidParameter {
            key: key.into(),
            value,
            allowed,
        };
        if !(self.na.is_finite() && self.na > 0.0 && self.na <= 1.0) {
            return Err(bad(
                "load.na",
                self.na,
                "a number in (0, 1]: the patch lengthens with load",
            ));
        }
        if !(self.nb.is_finite() && (0.0..=1.0).contains(&self.nb)) {
            return Err(bad(
                "load.nb",
                self.nb,
                "a number in [0, 1]: the patch does not narrow with load",
            ));
        }
        if !(self.p_mu.is_finite() && (-1.0..=1.0).contains(&self.p_mu)) {
            return Err(bad("load.p_mu", self.p_mu, "a number in [-1, 1]"));
        }
        if let Some(cz) = self.cz {
            if !(cz.is_finite() && (1e3..=1e10).contains(&cz)) {
                return Err(bad("load.cz", cz, "a number in [1e3, 1e10] N/m"));
            }
        }
        if !(self.fz0.is_finite() && self.fz0 > 0.0) {
            return Err(bad("load.fz0", self.fz0, "a positive load, N"));
        }
        Ok(())
    }

    /// The friction factor 1 + p_μ (F_z − F_z0)/F_z0 at `fz` N.
    pub fn friction_factor(&self, fz: f64) -> f64 {
        1.0 + self.p_mu * (fz - self.fz0) / self.fz0
    }

    /// The loads at which the friction factor stays at or above 0.1, N (the upper or lower
    /// end is infinite where p_μ does not bound it).
    pub fn friction_range(&self) -> (f64, f64) {
        // 1 + p (F − F0)/F0 ≥ m  ⇔  p (F/F0 − 1) ≥ m − 1.
        let m = MIN_FRICTION_FACTOR - 1.0;
        if self.p_mu < 0.0 {
            (0.0, self.fz0 * (1.0 + m / self.p_mu))
        } else if self.p_mu > 0.0 {
            (self.fz0 * (1.0 + m / self.p_mu).max(0.0), f64::INFINITY)
        } else {
            (0.0, f64::INFINITY)
        }
    }
}

impl Tire {
    /// The tire at the vertical load `fz`, N, by its load model (module docs): a, b, p0, μ0
    /// at that load, everything else unchanged. At the tire's own load ([`Tire::fz`]) it is
    /// the tire itself, bit for bit, with or without a load model. Errors: another load
    /// without a load model, a load that is not positive and finite, a load where the
    /// friction factor falls below 0.1, or where the patch or the pressure leave their ranges
    /// (docs/parameters.md).
    pub fn at_load(&self, fz: f64) -> Result<Tire> {
        if fz == self.fz() {
            return Ok(self.clone());
        }
        let model = self.load.ok_or(Error::Missing {
            key: "load",
            why: "a load other than the file's needs a [load] table in the parameter file \
                  (bristle params --load prints one)",
        })?;
        if !(fz.is_finite() && fz > 0.0 && fz <= 1e8) {
            return Err(Error::InvalidInput {
                name: "fz".into(),
                value: fz,
                allowed: "a load in (0, 1e8] N",
            });
        }
        let (lo, hi) = model.friction_range();
        if fz < lo || fz > hi {
            return Err(Error::Request(format!(
                "load fz = {} N: the friction factor 1 + p_mu (fz - fz0)/fz0 = {} of \
                 load.p_mu = {} falls below {MIN_FRICTION_FACTOR}: allowed loads {} to {} N",
                num(fz),
                num(model.friction_factor(fz)),
                num(model.p_mu),
                num(lo),
                num(hi)
            )));
        }
        let own = self.fz();
        let r = fz / own;
        let mut t = self.clone();
        t.a = self.a * r.powf(model.na);
        t.b = self.b * r.powf(model.nb);
        // F_z = (2/3) p0 · area and area ∝ a b for every shape (11.6), (11.9); the load
        // written is the load asked for: p0 within a few ulps gives F_z = fz exactly where
        // one does.
        t.p0 = self.p0 * r * ((self.a * self.b) / (t.a * t.b));
        t.p0 = exact_load_pressure(&t, fz);
        t.mu0 = self.mu0 * (model.friction_factor(fz) / model.friction_factor(own));
        t.validate().map_err(|e| {
            Error::Request(format!(
                "load fz = {} N: the load model gives {e} (allowed loads keep the patch and \
                 the pressure within their ranges, docs/parameters.md)",
                num(fz)
            ))
        })?;
        Ok(t)
    }

    /// The tire at each load of `fzs` (see [`Tire::at_load`]).
    pub fn at_loads(&self, fzs: &[f64]) -> Result<Vec<Tire>> {
        fzs.iter().map(|&f| self.at_load(f)).collect()
    }
}

/// The p0 within 8 ulps of `t.p0` whose load [`Tire::fz`] is `fz` exactly, or the nearest.
fn exact_load_pressure(t: &Tire, fz: f64) -> f64 {
    let area = t.shape.area(t.a, t.b);
    let load = |p0: f64| 2.0 / 3.0 * p0 * area;
    let mut best = t.p0;
    let (mut up, mut down) = (t.p0, t.p0);
    for _ in 0..8 {
        for p in [up, down] {
            if load(p) == fz {
                return p;
            }
            if (load(p) - fz).abs() < (load(best) - fz).abs() {
                best = p;
            }
        }
        up = up.next_up();
        down = down.next_down();
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loaded() -> Tire {
        Tire::from_toml_str(crate::model::DEFAULT_PARAMS_LOAD_TOML, "<t>").unwrap()
    }

    #[test]
    fn the_own_load_is_the_tire_bit_for_bit() {
        let t = loaded();
        assert_eq!(t.at_load(t.fz()).unwrap(), t);
    }

    /// The printed defaults are the local slopes of the MF 6.1 relations (A3.7)/(A3.8)
    /// with the sample coefficients, scaled to a = 0.075, b = 0.056 at r_r = 0.25: solve the
    /// length relation for the deflection ratio x = ρ/R0, then the width's scale.
    #[test]
    fn defaults_are_the_mf61_relations_local_slopes() {
        let [qa1, qa2, qb1, qb2] = MF61_SAMPLE_CONTACT_PATCH;
        let (r0, a, b, fz) = (0.25, 0.075, 0.056, Tire::default().fz());
        // qa2 x + qa1 √x = a/r0 in u = √x.
        let c = a / r0;
        let u = (-qa1 + (qa1 * qa1 + 4.0 * qa2 * c).sqrt()) / (2.0 * qa2);
        let x = u * u;
        let na = (qa2 * x + 0.5 * qa1 * u) / c;
        let width_term = qb2 * x + qb1 * x.cbrt();
        let nb = (qb2 * x + qb1 * x.cbrt() / 3.0) / width_term;
        let cz = fz / (x * r0);
        let d = LOAD_DEFAULTS;
        assert!((na - d.na).abs() < 0.005, "na {na}");
        assert!((nb - d.nb).abs() < 0.005, "nb {nb}");
        assert!((cz - d.cz).abs() < 0.005 * d.cz, "cz {cz}");
        // The width that scale gives is a tire's (0.15 m).
        assert!((b / width_term - 0.149).abs() < 0.001, "{}", b / width_term);
    }

    #[test]
    fn refusals_name_the_key() {
        let t = loaded();
        for (bad, key) in [
            ("na = 0.0", "load.na"),
            ("na = -0.5", "load.na"),
            ("nb = -0.1", "load.nb"),
            ("p_mu = 2.0", "load.p_mu"),
            ("cz = -1.0e5", "load.cz"),
        ] {
            let text = format!("[load]\n{bad}\n");
            let e = Tire::from_toml_str(&text, "<t>").unwrap_err().to_string();
            assert!(e.contains(key), "{bad}: {e}");
        }
        for fz in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = t.at_load(fz).unwrap_err().to_string();
            assert!(e.contains("fz"), "{fz}: {e}");
        }
        // p_mu = -0.08 leaves a friction factor of 0.1 at fz0 (1 + 0.9/0.08).
        let e = t.at_load(13.0 * t.fz()).unwrap_err().to_string();
        assert!(
            e.contains("load.p_mu") && e.contains("allowed loads"),
            "{e}"
        );
        let e = Tire::default().at_load(3000.0).unwrap_err().to_string();
        assert!(e.contains("[load]"), "{e}");
        // The tire's own load needs no load model.
        let d = Tire::default();
        assert_eq!(d.at_load(d.fz()).unwrap(), d);
    }
}
