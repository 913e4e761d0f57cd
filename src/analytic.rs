//! Closed forms of the chapter: the test oracles of the field solver
//! and its fast path. Every function cites the equation it implements. Forces in N,
//! moments in N·m, slips dimensionless, φ in 1/m, lengths in m.

use crate::math::quad::gauss_legendre_cached;
use crate::model::{Shape, Tire};

/// ∫_{−b}^{b} f(x0(y), y) dy for the tire's shape, to near machine precision
/// (exact for the rectangle; y = b sin τ and a 96-point rule otherwise).
fn shape_integral(tire: &Tire, f: impl Fn(f64, f64) -> f64) -> f64 {
    let (a, b) = (tire.a, tire.b);
    match tire.shape {
        Shape::Rectangle => {
            let rule = gauss_legendre_cached(8);
            let (x, w) = (&rule.0, &rule.1);
            x.iter().zip(w).map(|(&u, &w)| w * b * f(a, b * u)).sum()
        }
        s => {
            let rule = gauss_legendre_cached(96);
            let (x, w) = (&rule.0, &rule.1);
            let h = std::f64::consts::FRAC_PI_2;
            x.iter()
                .zip(w)
                .map(|(&u, &w)| {
                    let tau = h * u;
                    let y = b * tau.sin();
                    w * h * b * tau.cos() * f(s.x0(a, b, y), y)
                })
                .sum()
        }
    }
}

/// Linear-range stiffnesses of (11.77) and (11.82), for any shape and diagonal K.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearStiffness {
    /// Longitudinal slip stiffness C_σ (from k_x), N: Fx = −C_σx σx.
    pub c_sigma_x: f64,
    /// Lateral slip stiffness C_σ (from k_y), N: Fy = −C_σy σy + C_φ φ.
    pub c_sigma_y: f64,
    /// Spin stiffness C_φ, N·m.
    pub c_phi: f64,
    /// Moment stiffness C_Mσ, N·m: M_z^D = C_Mσ σy + C_Mφ φ (11.82).
    pub c_m_sigma: f64,
    /// Moment stiffness C_Mφ, N·m².
    pub c_m_phi: f64,
    /// Camber stiffness C_γ = −C_φ (1 − ε_r)/r_r (11.80), N/rad.
    pub c_gamma: f64,
}

/// C_σ, C_φ, C_Mσ, C_Mφ, C_γ by integrating (11.58) over the patch ((11.77), (11.82)):
/// C_σ = k ∫ 2x0² dy, C_φ = C_Mσ = k ∫ (2/3) x0³ dy, C_Mφ = k ∫ 2 x0² y² dy.
/// For the rectangle these are (11.84)–(11.85), for the ellipse (11.89).
pub fn linear_stiffness(tire: &Tire) -> LinearStiffness {
    let i2 = shape_integral(tire, |x0, _| 2.0 * x0 * x0);
    let i3 = shape_integral(tire, |x0, _| 2.0 / 3.0 * x0 * x0 * x0);
    let iy = shape_integral(tire, |x0, y| 2.0 * x0 * x0 * y * y);
    let c_phi = tire.ky * i3;
    LinearStiffness {
        c_sigma_x: tire.kx * i2,
        c_sigma_y: tire.ky * i2,
        c_phi,
        c_m_sigma: tire.ky * i3,
        c_m_phi: tire.kx * iy,
        c_gamma: -c_phi * (1.0 - tire.eps_r) / tire.rr,
    }
}

/// Slip stiffness C_σ of an isotropic tire: 4ka²b (rectangle, (11.84)),
/// (8/3)ka²b (ellipse, (11.89)), numerically for the superellipse; N.
pub fn c_sigma(tire: &Tire) -> f64 {
    match tire.shape {
        Shape::Rectangle => 4.0 * tire.kx * tire.a * tire.a * tire.b,
        Shape::Ellipse => 8.0 / 3.0 * tire.kx * tire.a * tire.a * tire.b,
        Shape::Superellipse { .. } => linear_stiffness(tire).c_sigma_x,
    }
}

/// Linear force and moment (11.77), (11.82): (Fx, Fy, M_z^D).
pub fn linear_forces(tire: &Tire, sx: f64, sy: f64, phi: f64) -> (f64, f64, f64) {
    let c = linear_stiffness(tire);
    (
        -c.c_sigma_x * sx,
        -(c.c_sigma_y * sy - c.c_phi * phi),
        c.c_m_sigma * sy + c.c_m_phi * phi,
    )
}

/// Linear pneumatic trail t_c = −M_z^D / Fy (11.82), m; (11.86) on the rectangle,
/// a/3 when φ = 0 (11.87), −b²/a when σy = 0 (11.88). None where Fy = 0.
pub fn linear_trail(tire: &Tire, sy: f64, phi: f64) -> Option<f64> {
    let (_, fy, mz) = linear_forces(tire, 0.0, sy, phi);
    (fy != 0.0).then(|| -mz / fy)
}

/// M_z about O (11.75): M_z^D − Fx c_r + Fx Fy (w_y − w_x)/(w_x w_y), N·m.
pub fn mz_from_mzd(tire: &Tire, fx: f64, fy: f64, mz_d: f64) -> f64 {
    mz_d - fx * tire.c_r + fx * fy * (tire.wy - tire.wx) / (tire.wx * tire.wy)
}

/// Linear M_z about O (11.83), N·m.
pub fn linear_mz(tire: &Tire, sx: f64, sy: f64, phi: f64) -> f64 {
    let (fx, fy, mzd) = linear_forces(tire, sx, sy, phi);
    mz_from_mzd(tire, fx, fy, mzd)
}

/// σ_s = 2 μ0 p0 / (k a) (11.105): total sliding on the rectangle for σ ≥ σ_s; dimensionless.
pub fn sigma_s(tire: &Tire) -> f64 {
    2.0 * tire.mu0 * tire.p0 / (tire.kx * tire.a)
}

/// Rectangle, φ = 0: the adhesion/sliding boundary x_s(σ) = a(2σ/σ_s − 1) (11.104), m,
/// clamped to [−a, a].
pub fn rect_xs(tire: &Tire, sigma: f64) -> f64 {
    (tire.a * (2.0 * sigma / sigma_s(tire) - 1.0)).clamp(-tire.a, tire.a)
}

/// Rectangle, φ = 0: |F_t|(σ) (11.107) for σ ≤ σ_s and μ1 F_z (11.110) beyond; N.
pub fn rect_ft(tire: &Tire, sigma: f64) -> f64 {
    let ss = sigma_s(tire);
    let chi = tire.chi;
    let s = sigma.abs();
    if s >= ss {
        return tire.mu1() * tire.fz();
    }
    let r = s / ss;
    c_sigma(tire)
        * s
        * (1.0 - r * (1.0 + 2.0 * chi) / (1.0 + chi)
            + r * r * (1.0 + 3.0 * chi) / (3.0 * (1.0 + chi)))
}

/// Rectangle, φ = 0: dF_t/dσ (11.108), N (0 beyond σ_s).
pub fn rect_ft_prime(tire: &Tire, sigma: f64) -> f64 {
    let ss = sigma_s(tire);
    let chi = tire.chi;
    let s = sigma.abs();
    if s >= ss {
        return 0.0;
    }
    let r = s / ss;
    c_sigma(tire)
        * (1.0 - 2.0 * r * (1.0 + 2.0 * chi) / (1.0 + chi)
            + r * r * (1.0 + 3.0 * chi) / (1.0 + chi))
}

/// Rectangle: the peak slip σ_p = (1 + χ)/(1 + 3χ) σ_s (11.112).
pub fn rect_sigma_peak(tire: &Tire) -> f64 {
    (1.0 + tire.chi) / (1.0 + 3.0 * tire.chi) * sigma_s(tire)
}

/// Rectangle: the global friction coefficient μ_p = μ1 [1 + 4χ³/(3χ+1)²] (11.113);
/// the peak force is μ_p F_z (11.111).
pub fn rect_mu_peak(tire: &Tire) -> f64 {
    let c = tire.chi;
    tire.mu1() * (1.0 + 4.0 * c * c * c / ((3.0 * c + 1.0) * (3.0 * c + 1.0)))
}

/// Rectangle: generalized slip stiffness C̃_σ(σ_other) = −∂F_x/∂σ_x at σ_x = 0
/// (11.115)–(11.116), N. Zero beyond σ_s.
pub fn rect_c_sigma_tilde(tire: &Tire, sigma_other: f64) -> f64 {
    // (11.101) at σ_x = 0 gives F_t(σ)/σ with σ = |σ_other|: equal to (11.115).
    let s = sigma_other.abs();
    if s == 0.0 {
        return c_sigma(tire);
    }
    rect_ft(tire, s) / s
}

/// Rectangle: generalized cornering stiffness C̃_α(σ_x) = (1 + σ_x) C̃_σ(σ_x) (11.117), N/rad.
pub fn rect_c_alpha_tilde(tire: &Tire, sx: f64) -> f64 {
    (1.0 + sx) * rect_c_sigma_tilde(tire, sx)
}

/// Rectangle, φ = 0: F_x, F_y = −(σ_i/σ) F_t(σ) (11.99) with (11.107); N.
pub fn rect_forces(tire: &Tire, sx: f64, sy: f64) -> (f64, f64) {
    let s = sx.hypot(sy);
    if s == 0.0 {
        return (0.0, 0.0);
    }
    let ft = rect_ft(tire, s);
    (-sx / s * ft, -sy / s * ft)
}

/// Rectangle, φ = 0: M_z^D (11.118), N·m (0 beyond σ_s, where t is symmetric in x).
pub fn rect_mz_d(tire: &Tire, sx: f64, sy: f64) -> f64 {
    let ss = sigma_s(tire);
    let s = sx.hypot(sy);
    if s >= ss || s == 0.0 {
        return 0.0;
    }
    let chi = tire.chi;
    let r = s / ss;
    sy * c_sigma(tire) * tire.a / 3.0
        * (1.0 - 3.0 * r * (1.0 + 2.0 * chi) / (1.0 + chi)
            + 3.0 * r * r * (1.0 + 3.0 * chi) / (1.0 + chi)
            - r * r * r * (1.0 + 4.0 * chi) / (1.0 + chi))
}

/// Rectangle, φ = 0: pneumatic trail t_c(σ) = −M_z^D/F_y (11.103), m.
pub fn rect_trail(tire: &Tire, sigma: f64) -> Option<f64> {
    let (_, fy) = rect_forces(tire, 0.0, sigma);
    let mz = rect_mz_d(tire, 0.0, sigma);
    (fy != 0.0).then(|| -mz / fy)
}

/// Ellipse, φ = 0: |F_t|(σ) (11.119) with C_σ of (11.89) and σ_s of (11.105); valid for
/// σ ≤ σ_s only (beyond, use the field solver); N.
pub fn ellipse_ft(tire: &Tire, sigma: f64) -> f64 {
    let ss = sigma_s(tire);
    let chi = tire.chi;
    let s = sigma.abs();
    let r = s / ss;
    let beta = std::f64::consts::PI;
    8.0 / 3.0
        * tire.kx
        * tire.a
        * tire.a
        * tire.b
        * s
        * (1.0 - 18.0 * beta / 64.0 * r * (1.0 + 2.0 * chi) / (1.0 + chi)
            + 12.0 / 45.0 * r * r * (1.0 + 3.0 * chi) / (1.0 + chi))
}

/// Relaxation lengths s_x = C_σ/w_x, s_y = C_σ/w_y (11.133), m.
pub fn relaxation_lengths(tire: &Tire) -> (f64, f64) {
    let c = linear_stiffness(tire);
    (c.c_sigma_x / tire.wx, c.c_sigma_y / tire.wy)
}

/// Linear transient step response F_i(s) = −C_σ σ_i (1 − e^{−s/s_i}) (11.137) in the
/// rolling distance s = V_r t (m); N.
pub fn transient_step(c_sigma: f64, relax: f64, sigma: f64, s: f64) -> f64 {
    -c_sigma * sigma * (1.0 - (-s / relax).exp())
}

/// Steady sinusoidal response of the linear transient model (11.138), with the input
/// σ_i = σ0 sin(2π s/L) over rolling distance s (ω t = 2π s / L, so ω s_i/V_r = 2π s_i/L):
/// returns (amplitude in N, phase lag in rad).
pub fn transient_sine_gain(c_sigma: f64, relax: f64, sigma0: f64, wavelength: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * relax / wavelength;
    (c_sigma * sigma0 / (1.0 + w * w).sqrt(), w.atan())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_set_numbers() {
        let t = Tire::default();
        assert!((c_sigma(&t) - 37.8e3).abs() < 1.0); // 37.8 kN
        assert!((sigma_s(&t) - 0.2667).abs() < 1e-4);
        assert!((rect_sigma_peak(&t) - 0.2).abs() < 1e-12);
        assert!((rect_ft(&t, rect_sigma_peak(&t)) - rect_mu_peak(&t) * t.fz()).abs() < 1e-9);
        // (11.111) first form equals the second.
        let r = t.mu1() / t.mu0;
        let first = t.mu0 * (4.0 - 3.0 * r) / ((3.0 - 2.0 * r) * (3.0 - 2.0 * r));
        assert!((first - rect_mu_peak(&t)).abs() < 1e-14);
        assert!((rect_ft(&t, sigma_s(&t) * (1.0 - 1e-12)) - t.mu1() * t.fz()).abs() < 1e-6);
        let (sx, sy) = relaxation_lengths(&t);
        assert!((sx - 0.0756).abs() < 1e-12 && (sy - 0.3024).abs() < 1e-12);
    }

    #[test]
    fn numeric_stiffness_matches_closed_forms() {
        let mut t = Tire::default();
        let c = linear_stiffness(&t);
        let cs = 4.0 * t.kx * t.a * t.a * t.b;
        assert!((c.c_sigma_x / cs - 1.0).abs() < 1e-14);
        assert!((c.c_phi / (t.a / 3.0 * cs) - 1.0).abs() < 1e-14);
        assert!((c.c_m_phi / (t.b * t.b / 3.0 * cs) - 1.0).abs() < 1e-14);
        t.shape = Shape::Ellipse;
        let c = linear_stiffness(&t);
        let cs = 8.0 / 3.0 * t.kx * t.a * t.a * t.b;
        assert!((c.c_sigma_x / cs - 1.0).abs() < 1e-13);
        assert!((c.c_phi / (3.0 * std::f64::consts::PI * t.a / 32.0 * cs) - 1.0).abs() < 1e-13);
    }

    #[test]
    fn rect_trail_limits() {
        let t = Tire::default();
        // (11.87): a/3 at small slip; (11.86)/(11.88) for the linear model.
        assert!((rect_trail(&t, 1e-9).unwrap() - t.a / 3.0).abs() < 1e-9);
        assert!((linear_trail(&t, 0.0, 1.0).unwrap() + t.b * t.b / t.a).abs() < 1e-14);
        let (sy, phi) = (0.01, 0.3);
        let want = (sy * t.a + phi * t.b * t.b) / (3.0 * sy - phi * t.a);
        assert!((linear_trail(&t, sy, phi).unwrap() - want).abs() < 1e-14);
    }
}
