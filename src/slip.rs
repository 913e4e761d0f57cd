//! Slips and their converters (sect. 11.1.8–11.1.9 and ch. 2 of the same book).
//!
//! # Sign conventions (read this)
//!
//! bristle works in the chapter's **theoretical slip** σ = (σx, σy) (11.25), the slip
//! velocity V_s = V_c − V_r divided by the rolling speed V_r, and the **spin slip**
//! φ = −ω_sz / V_r (11.29), in 1/m. Axes: x along the pure-rolling direction, y lateral, z up.
//! Forces are those the road applies to the tire, so in the linear range
//! F = −C_σ σ + C_φ φ j (11.77):
//!
//! * braking, σx > 0, gives Fx < 0; driving, σx < 0, gives Fx > 0;
//! * σy < 0 gives Fy > 0; φ > 0 gives Fy > 0 (camber thrust);
//! * the slip angle α has tan α = σy / (1 + σx) (2.78), so a **positive α gives a negative Fy**
//!   in the linear range: Fy ≈ −C_σ σy. Users of other conventions (SAE, ISO with α of the
//!   opposite sign) must flip α when they convert.
//!
//! Practical slips: κx = σx / (1 + σx), κy = σy / (1 + σx) (2.75)–(2.76).
//! Camber: φ = −sin γ (1 − ε_r) / r_r (2.68'); with a yaw rate ω_z and the wheel spin ω_c,
//! φ = −(ω_z + ω_c sin γ (1 − ε_r)) / (ω_c r_r) (2.65').

use crate::error::{Error, Result};

/// Largest |σx|, |σy| accepted (the patch slides entirely long before).
pub const MAX_SIGMA: f64 = 1e6;
/// Largest dimensionless spin |φ|·max(a, b) accepted.
pub const MAX_SPIN: f64 = 1e4;

/// One steady-state slip point: theoretical slip σ (11.25) and spin slip φ (11.29).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Slip {
    /// Longitudinal theoretical slip σx, dimensionless (> 0 braking).
    pub sx: f64,
    /// Lateral theoretical slip σy, dimensionless.
    pub sy: f64,
    /// Spin slip φ, 1/m.
    pub phi: f64,
}

fn finite(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::InvalidInput {
            name: name.to_string(),
            value: v,
            allowed: "a finite number",
        })
    }
}

impl Slip {
    /// A slip point; σx, σy dimensionless, φ in 1/m.
    pub fn new(sx: f64, sy: f64, phi: f64) -> Slip {
        Slip { sx, sy, phi }
    }

    /// A slip point, refused unless every component is finite.
    pub fn checked(sx: f64, sy: f64, phi: f64) -> Result<Slip> {
        Ok(Slip {
            sx: finite("sx", sx)?,
            sy: finite("sy", sy)?,
            phi: finite("phi", phi)?,
        })
    }

    /// Checks that every component is finite.
    pub fn validate(&self) -> Result<()> {
        Slip::checked(self.sx, self.sy, self.phi).map(|_| ())
    }

    /// Checks every component against its range for `tire`: finite, |σx|, |σy| ≤
    /// [`MAX_SIGMA`] and |φ|·max(a, b) ≤ [`MAX_SPIN`] (beyond these the patch slides
    /// entirely and the arithmetic would overflow).
    pub fn validate_for(&self, tire: &crate::model::Tire) -> Result<()> {
        self.validate()?;
        for (name, v) in [("sx", self.sx), ("sy", self.sy)] {
            if v.abs() > MAX_SIGMA {
                return Err(Error::InvalidInput {
                    name: name.into(),
                    value: v,
                    allowed: "|value| <= 1e6",
                });
            }
        }
        let half = tire.a.max(tire.b);
        if self.phi.abs() * half > MAX_SPIN {
            return Err(Error::InvalidInput {
                name: format!("phi (1/m; |phi| <= {:.4e} for this patch)", MAX_SPIN / half),
                value: self.phi,
                allowed: "|phi| * max(a, b) <= 1e4",
            });
        }
        Ok(())
    }

    /// |σ|, dimensionless.
    pub fn sigma(&self) -> f64 {
        self.sx.hypot(self.sy)
    }

    /// The mirror image in y: (σx, −σy, −φ) (a symmetry of the problem).
    pub fn mirrored(&self) -> Slip {
        Slip::new(self.sx, -self.sy, -self.phi)
    }
}

/// σ from the practical slips κx, κy (inverse of (2.75)–(2.76)): σx = κx/(1−κx),
/// σy = κy/(1−κx). κx must be < 1 (κx = 1 would be a wheel sliding with V_r = 0).
pub fn sigma_from_practical(kappa_x: f64, kappa_y: f64) -> Result<(f64, f64)> {
    let kx = finite("kappa_x", kappa_x)?;
    let ky = finite("kappa_y", kappa_y)?;
    if kx >= 1.0 {
        return Err(Error::InvalidInput {
            name: "kappa_x".into(),
            value: kx,
            allowed: "a finite number < 1",
        });
    }
    Ok((kx / (1.0 - kx), ky / (1.0 - kx)))
}

/// Practical slips (κx, κy) = (σx, σy)/(1 + σx) (2.75)–(2.76); σx must be > −1.
pub fn practical_from_sigma(sx: f64, sy: f64) -> Result<(f64, f64)> {
    check_sx(sx)?;
    finite("sy", sy)?;
    Ok((sx / (1.0 + sx), sy / (1.0 + sx)))
}

fn check_sx(sx: f64) -> Result<f64> {
    if sx.is_finite() && sx > -1.0 {
        Ok(sx)
    } else {
        Err(Error::InvalidInput {
            name: "sx".into(),
            value: sx,
            allowed: "a finite number > -1 (for slip-angle and practical-slip conversion)",
        })
    }
}

/// Lateral theoretical slip from the slip angle α (rad) at longitudinal slip σx:
/// σy = (1 + σx) tan α (2.78). A positive α gives a negative Fy (see the module docs).
pub fn sigma_y_from_slip_angle(alpha: f64, sx: f64) -> Result<f64> {
    check_sx(sx)?;
    let a = finite("alpha", alpha)?;
    if a.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(Error::InvalidInput {
            name: "alpha".into(),
            value: a,
            allowed: "|alpha| < pi/2 rad",
        });
    }
    Ok((1.0 + sx) * a.tan())
}

/// Slip angle α = atan(σy / (1 + σx)) in rad (2.78).
pub fn slip_angle(sx: f64, sy: f64) -> Result<f64> {
    check_sx(sx)?;
    Ok(finite("sy", sy)?.atan2(1.0 + sx))
}

/// Spin slip from camber with no yaw rate: φ = −sin γ (1 − ε_r)/r_r (2.68'); γ in rad,
/// r_r in m, result in 1/m.
pub fn phi_from_camber(gamma: f64, eps_r: f64, rr: f64) -> Result<f64> {
    phi_from_camber_and_yaw(gamma, 0.0, 1.0, eps_r, rr)
}

/// Spin slip with yaw rate ω_z and wheel spin ω_c (both rad/s):
/// φ = −(ω_z + ω_c sin γ (1 − ε_r)) / (ω_c r_r) (2.65').
pub fn phi_from_camber_and_yaw(
    gamma: f64,
    omega_z: f64,
    omega_c: f64,
    eps_r: f64,
    rr: f64,
) -> Result<f64> {
    let g = finite("gamma", gamma)?;
    let wz = finite("omega_z", omega_z)?;
    let wc = finite("omega_c", omega_c)?;
    if wc == 0.0 {
        return Err(Error::InvalidInput {
            name: "omega_c".into(),
            value: wc,
            allowed: "a finite non-zero number (rad/s)",
        });
    }
    if !(rr.is_finite() && rr > 0.0) {
        return Err(Error::InvalidInput {
            name: "rr".into(),
            value: rr,
            allowed: "a finite number > 0 (m)",
        });
    }
    Ok(-(wz + wc * g.sin() * (1.0 - eps_r)) / (wc * rr))
}

/// Camber angle γ (rad) giving spin slip φ (1/m) with no yaw rate: inverse of (2.68').
pub fn camber_from_phi(phi: f64, eps_r: f64, rr: f64) -> Result<f64> {
    let phi = finite("phi", phi)?;
    let s = -phi * rr / (1.0 - eps_r);
    if s.is_nan() || s.abs() > 1.0 {
        return Err(Error::InvalidInput {
            name: "phi".into(),
            value: phi,
            allowed: "|phi| <= (1 - eps_r)/r_r (no camber angle gives more)",
        });
    }
    Ok(s.asin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn practical_roundtrip() {
        let (kx, ky) = practical_from_sigma(0.1, -0.05).unwrap();
        let (sx, sy) = sigma_from_practical(kx, ky).unwrap();
        assert!((sx - 0.1).abs() < 1e-15 && (sy + 0.05).abs() < 1e-15);
    }

    #[test]
    fn slip_angle_sign() {
        // Positive alpha gives positive sigma_y, hence negative Fy in the linear range.
        let sy = sigma_y_from_slip_angle(0.02, 0.0).unwrap();
        assert!(sy > 0.0);
        assert!((slip_angle(0.0, sy).unwrap() - 0.02).abs() < 1e-15);
    }

    #[test]
    fn exercise_11_9_12() {
        // phi = -1, -2, -3 1/m, eps_r = 0, r_r = 0.25 m -> 14.5, 30.0, 48.6 degrees.
        for (phi, deg) in [(-1.0, 14.5), (-2.0, 30.0), (-3.0, 48.6)] {
            let g = camber_from_phi(phi, 0.0, 0.25).unwrap().to_degrees();
            assert!((g - deg).abs() < 0.05, "{phi} -> {g}");
            let back = phi_from_camber(g.to_radians(), 0.0, 0.25).unwrap();
            assert!((back - phi).abs() < 1e-12);
        }
    }

    #[test]
    fn non_finite_refused() {
        assert!(Slip::checked(f64::NAN, 0.0, 0.0).is_err());
        assert!(Slip::checked(0.0, f64::INFINITY, 0.0).is_err());
        assert!(Slip::checked(0.0, 0.0, f64::NEG_INFINITY).is_err());
    }
}
