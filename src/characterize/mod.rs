//! Tire characterization (sect. 11.5.1): the characteristic numbers of a tire from the
//! field solver — so that they hold for every shape, anisotropic tread and spin — and the
//! Magic Formula (2.90) fitted to the brush curve F_t(σ) by the four conditions of Sect. 2.11
//! (peak, asymptote, slope at the origin, abscissa of the peak).
//!
//! Forces in N, moments in N·m, slips dimensionless, φ in 1/m, lengths in m.

use crate::analytic;
use crate::error::{Error, Result};
use crate::model::Tire;
use crate::slip::Slip;
use crate::steady::{solve, Discretization, SteadyResult};
use std::f64::consts::PI;

pub mod mf_fit;
pub mod mf_plots;
pub use mf_fit::{fit_mf, MfFit};

/// The Magic Formula y(x) = D sin(C arctan(Bx − E(Bx − arctan Bx))) (2.90).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagicFormula {
    /// Stiffness factor B (1/unit of x).
    pub b: f64,
    /// Shape factor C.
    pub c: f64,
    /// Peak value D (unit of y; N for a force).
    pub d: f64,
    /// Curvature factor E.
    pub e: f64,
}

impl MagicFormula {
    /// y(x) (2.90).
    pub fn eval(&self, x: f64) -> f64 {
        self.d * crate::mf::shape(self.b, self.c, self.e, x)
    }

    /// The four-condition fit (Sect. 2.11, used in sect. 11.5.1): the peak value `y_m`, the
    /// asymptotic value `y_a` (0 < y_a < y_m), the slope at the origin `slope` (> 0) and the
    /// abscissa of the peak `x_m` (> 0) give D = y_m, C = 1 + (1 − (2/π) arcsin(y_a/D)),
    /// B = y'(0)/(C D), E = (B x_m − tan(π/(2C)))/(B x_m − arctan(B x_m)).
    pub fn four_conditions(y_m: f64, y_a: f64, slope: f64, x_m: f64) -> Result<MagicFormula> {
        let bad = |reason: String| Error::MagicFormula(reason);
        if !(y_m.is_finite() && y_m > 0.0) {
            return Err(bad(format!("peak value {y_m} must be positive")));
        }
        if !(y_a.is_finite() && y_a > 0.0 && y_a < y_m) {
            return Err(bad(format!(
                "asymptotic value {y_a} must lie in (0, peak = {y_m}): a curve without a peak \
                 (χ = 0: μ0 = μ1) has no four-condition fit"
            )));
        }
        if !(slope.is_finite() && slope > 0.0 && x_m.is_finite() && x_m > 0.0) {
            return Err(bad(format!(
                "slope at the origin {slope} and abscissa of the peak {x_m} must be positive"
            )));
        }
        let d = y_m;
        let c = 1.0 + (1.0 - 2.0 / PI * (y_a / d).asin());
        let b = slope / (c * d);
        let bx = b * x_m;
        let e = (bx - (PI / (2.0 * c)).tan()) / (bx - bx.atan());
        Ok(MagicFormula { b, c, d, e })
    }

    /// E < −(1 + C²/2): y'''(0) > 0, the initial increase of the slope that no measured curve
    /// shows (sect. 11.5.1, Fig. 11.25).
    pub fn stiffens_initially(&self) -> bool {
        self.e < -(1.0 + 0.5 * self.c * self.c)
    }
}

/// How well a Magic Formula reproduces a sampled curve: the residual y_MF − y over the samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residual {
    /// Root mean square residual (unit of y; N for a force).
    pub rms: f64,
    /// Largest |residual|.
    pub max: f64,
}

impl Residual {
    /// The residual of `mf` on the samples (x_i, y_i).
    pub fn of(mf: &MagicFormula, xs: &[f64], ys: &[f64]) -> Residual {
        let r: Vec<f64> = xs.iter().zip(ys).map(|(&x, &y)| mf.eval(x) - y).collect();
        Residual::of_values(&r)
    }

    /// The rms and largest magnitude of residuals `r`.
    pub fn of_values(r: &[f64]) -> Residual {
        Residual {
            rms: (r.iter().map(|v| v * v).sum::<f64>() / r.len().max(1) as f64).sqrt(),
            max: r.iter().fold(0.0, |m, v| m.max(v.abs())),
        }
    }
}

/// The least-squares problem of fitting (B, C, D, E) of (2.90) to samples, for the
/// Levenberg–Marquardt solver of the `levenberg-marquardt` crate (analytic Jacobian).
struct MfProblem<'a> {
    xs: &'a [f64],
    ys: &'a [f64],
    p: nalgebra::Vector4<f64>,
}

impl MfProblem<'_> {
    fn formula(&self) -> MagicFormula {
        MagicFormula {
            b: self.p[0],
            c: self.p[1],
            d: self.p[2],
            e: self.p[3],
        }
    }
}

impl levenberg_marquardt::LeastSquaresProblem<f64, nalgebra::Dyn, nalgebra::U4> for MfProblem<'_> {
    type ResidualStorage = nalgebra::VecStorage<f64, nalgebra::Dyn, nalgebra::U1>;
    type JacobianStorage = nalgebra::VecStorage<f64, nalgebra::Dyn, nalgebra::U4>;
    type ParameterStorage = nalgebra::Owned<f64, nalgebra::U4>;

    fn set_params(&mut self, p: &nalgebra::Vector4<f64>) {
        self.p = *p;
    }
    fn params(&self) -> nalgebra::Vector4<f64> {
        self.p
    }
    fn residuals(&self) -> Option<nalgebra::DVector<f64>> {
        let m = self.formula();
        Some(nalgebra::DVector::from_iterator(
            self.xs.len(),
            self.xs.iter().zip(self.ys).map(|(&x, &y)| m.eval(x) - y),
        ))
    }
    fn jacobian(&self) -> Option<nalgebra::OMatrix<f64, nalgebra::Dyn, nalgebra::U4>> {
        let MagicFormula { b, c, d, e } = self.formula();
        let mut j = nalgebra::OMatrix::<f64, nalgebra::Dyn, nalgebra::U4>::zeros(self.xs.len());
        for (i, &x) in self.xs.iter().enumerate() {
            // y = D sin(C atan ψ), ψ = Bx − E (Bx − atan Bx).
            let bx = b * x;
            let g = bx - bx.atan();
            let psi = bx - e * g;
            let at = psi.atan();
            let (s, co) = (c * at).sin_cos();
            let dy_dpsi = d * co * c / (1.0 + psi * psi);
            j[(i, 0)] = dy_dpsi * x * (1.0 - e + e / (1.0 + bx * bx));
            j[(i, 1)] = d * co * at;
            j[(i, 2)] = s;
            j[(i, 3)] = -dy_dpsi * g;
        }
        Some(j)
    }
}

impl MagicFormula {
    /// The least-squares fit of (2.90) to the samples (x_i, y_i), by Levenberg–Marquardt
    /// from `start`; `None` if the solver does not converge to finite coefficients.
    pub fn least_squares(xs: &[f64], ys: &[f64], start: &MagicFormula) -> Option<MagicFormula> {
        let problem = MfProblem {
            xs,
            ys,
            p: nalgebra::Vector4::new(start.b, start.c, start.d, start.e),
        };
        let (problem, report) = levenberg_marquardt::LevenbergMarquardt::new().minimize(problem);
        let m = problem.formula();
        (report.termination.was_successful() && [m.b, m.c, m.d, m.e].iter().all(|v| v.is_finite()))
            .then_some(m)
    }
}

/// The characteristic numbers of a tire (sect. 11.5.1), from the field solver.
#[derive(Debug, Clone, PartialEq)]
pub struct Characteristics {
    /// Longitudinal slip stiffness C_σ = −∂F_x/∂σ_x at 0 (11.77), N.
    pub c_sigma: f64,
    /// Lateral slip stiffness −∂F_y/∂σ_y at 0 (11.77), N (= C_σ for isotropic K).
    pub c_sigma_y: f64,
    /// Spin stiffness C_φ = ∂F_y/∂φ at 0 (11.77), N·m.
    pub c_phi: f64,
    /// Camber stiffness C_γ = −C_φ (1 − ε_r)/r_r (11.80), N/rad.
    pub c_gamma: f64,
    /// Moment stiffness C_Mσ = ∂M_z^D/∂σ_y at 0 (11.82), N·m.
    pub c_m_sigma: f64,
    /// Moment stiffness C_Mφ = ∂M_z^D/∂φ at 0 (11.82), N·m².
    pub c_m_phi: f64,
    /// σ_s = 2 μ0 p0/(k_x a) (11.105): the whole patch slides for σ_x ≥ σ_s (its longest line,
    /// x0 = a, slides from the leading edge).
    pub sigma_s: f64,
    /// Slip of the peak of F_t(σ_x) (11.112 on the rectangle); `None` where the curve only
    /// rises towards its asymptote (χ = 0; the ellipse of data set (11.52)).
    pub sigma_p: Option<f64>,
    /// Global friction coefficient μ_p = F_t^max / F_z (11.113 on the rectangle; μ1 without
    /// a peak).
    pub mu_p: f64,
    /// Peak force F_t^max = μ_p F_z (11.111), N.
    pub ft_max: f64,
    /// F_t(σ_s), N (μ1 F_z on the rectangle, where the whole patch slides from σ_s; less where
    /// short lines still adhere, e.g. the ellipse).
    pub ft_sigma_s: f64,
    /// The asymptote of F_t(σ) for σ → ∞, μ1 F_z (11.110), N: the fit's y_a.
    pub ft_asymptote: f64,
    /// Relaxation length s_x = C_σ/w_x (11.133), m.
    pub relaxation_length_x: f64,
    /// Relaxation length s_y = C_σy/w_y (11.133), m.
    pub relaxation_length_y: f64,
    /// The four-condition Magic Formula fit of F_t(σ_x), or why there is none.
    pub magic_formula: std::result::Result<MagicFormula, String>,
    /// Its residual against F_t(σ_x) on the fitted range ([`FIT_RANGE`]).
    pub magic_formula_residual: Option<Residual>,
    /// The least-squares fit of (2.90) to F_t(σ_x) on the fitted range (from the
    /// four-condition fit where there is one), and its residual.
    pub magic_formula_lsq: Option<(MagicFormula, Residual)>,
    /// The brush curve (σ_x, F_t) the fits were made to: [`FIT_POINTS`] samples on
    /// (0, [`FIT_RANGE`] σ_s].
    pub curve: Vec<(f64, f64)>,
}

impl Characteristics {
    /// The picture of Figs. 11.25–11.26: the brush curve F_t(σ) (solid), the four-condition
    /// Magic Formula fit (dashed) and the least-squares fit (dashed, another colour), SVG.
    pub fn fit_svg(&self, title: &str) -> String {
        use crate::render::plot::{LinePlot, Series, PALETTE};
        let xs: Vec<f64> = std::iter::once(0.0)
            .chain(self.curve.iter().map(|p| p.0))
            .collect();
        let of = |m: &MagicFormula| xs.iter().map(|&x| (x, m.eval(x) / 1e3)).collect();
        let mut series = vec![Series {
            label: "brush model F_t(σ)".into(),
            points: std::iter::once((0.0, 0.0))
                .chain(self.curve.iter().map(|&(x, y)| (x, y / 1e3)))
                .collect(),
            dashed: false,
            colour: "#111".into(),
            end_label: None,
        }];
        let fit = |name: &str, m: &MagicFormula, r: &Residual, colour: &str| Series {
            label: format!(
                "MF {name} B={:.2} C={:.2} E={:.2} (rms {:.0} N)",
                m.b, m.c, m.e, r.rms
            ),
            points: of(m),
            dashed: true,
            colour: colour.into(),
            end_label: None,
        };
        if let (Ok(m), Some(r)) = (&self.magic_formula, &self.magic_formula_residual) {
            series.push(fit("four conditions", m, r, PALETTE[1]));
        }
        if let Some((m, r)) = &self.magic_formula_lsq {
            series.push(fit("least squares", m, r, PALETTE[0]));
        }
        LinePlot {
            title: title.into(),
            xlabel: "theoretical slip σ".into(),
            ylabel: "F_t (kN)".into(),
            series,
            equal_aspect: false,
        }
        .to_svg()
    }
}

/// Uniform panels of a characterization unless the user gives them (`bristle characterize`,
/// the Python `characteristics`): the superellipse's line ends need them (C_σ within 1e-6
/// instead of 2e-5 relative); a characterization is a one-off.
pub const DEFAULT_PANELS: usize = 16;

/// The Magic Formula fits sample F_t(σ_x) at this many points on (0, FIT_RANGE σ_s].
pub const FIT_POINTS: usize = 120;
/// See [`FIT_POINTS`].
pub const FIT_RANGE: f64 = 3.0;

/// Relative step of the finite differences (of σ_s, or of σ_s/a for φ): small enough that
/// the Richardson-extrapolated central difference is exact to ~1e-9 relative.
const DIFF_STEP: f64 = 1e-4;

/// Tolerance of the golden-section search of the peak, relative to σ_s.
const PEAK_TOL: f64 = 1e-9;

/// A peak less than this (relative) above the asymptote is rounding: the curve has no peak.
const NO_PEAK: f64 = 1e-9;

/// The peak is searched on (0, PEAK_RANGE σ_s].
const PEAK_RANGE: f64 = 10.0;

/// The characteristic numbers of `tire` with the steady solver at `disc`: the linear-range
/// stiffnesses by Richardson-extrapolated central differences at the origin, the peak of
/// F_t(σ_x) = |F_x(σ_x, 0, 0)| by golden-section search on (0, 10 σ_s], and the
/// four-condition Magic Formula fit of that curve (peak, asymptote μ1 F_z, C_σ, σ_p; for the
/// book's rectangle μ1 F_z = F_t(σ_s), as in sect. 11.5.1).
pub fn characterize(tire: &Tire, disc: &Discretization) -> Result<Characteristics> {
    characterize_with(tire, disc, 1.0)
}

/// [`characterize`] with the four-condition fit's asymptote lowered to
/// `asymptote_factor` · μ1 F_z (in (0, 1]; the chapter takes 0.7 for Fig. 11.26).
pub fn characterize_with(
    tire: &Tire,
    disc: &Discretization,
    asymptote_factor: f64,
) -> Result<Characteristics> {
    if !(asymptote_factor > 0.0 && asymptote_factor <= 1.0) {
        return Err(Error::MagicFormula(format!(
            "the asymptote factor {asymptote_factor} must lie in (0, 1]"
        )));
    }
    tire.validate()?;
    disc.validate()?;
    let at = |sx: f64, sy: f64, phi: f64| -> Result<SteadyResult> {
        solve(tire, &Slip::new(sx, sy, phi), disc)
    };
    let sigma_s = analytic::sigma_s(tire);
    // Central difference of g at 0 with step h, Richardson-extrapolated over h and h/2:
    // the first correction of the brush curve is O(|σ|σ), so the plain difference is first
    // order in h; the extrapolation removes it.
    let derivative = |g: &dyn Fn(f64) -> Result<f64>, h: f64| -> Result<f64> {
        let d1 = (g(h)? - g(-h)?) / (2.0 * h);
        let d2 = (g(0.5 * h)? - g(-0.5 * h)?) / h;
        Ok(2.0 * d2 - d1)
    };
    let hs = DIFF_STEP * sigma_s;
    let hp = DIFF_STEP * sigma_s / tire.a;
    let c_sigma = -derivative(&|s| Ok(at(s, 0.0, 0.0)?.fx), hs)?;
    let c_sigma_y = -derivative(&|s| Ok(at(0.0, s, 0.0)?.fy), hs)?;
    let c_phi = derivative(&|p| Ok(at(0.0, 0.0, p)?.fy), hp)?;
    let c_m_sigma = derivative(&|s| Ok(at(0.0, s, 0.0)?.mz_d), hs)?;
    let c_m_phi = derivative(&|p| Ok(at(0.0, 0.0, p)?.mz_d), hp)?;

    // The peak of F_t(σ): golden section on (0, 10 σ_s] (the curve rises, peaks — at or
    // below σ_s on the rectangle (11.112), beyond it where short lines still adhere, e.g. on
    // the ellipse — and falls towards its asymptote μ1 F_z (11.110)).
    let ft = |s: f64| -> Result<f64> { Ok(-at(s, 0.0, 0.0)?.fx) };
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0, PEAK_RANGE * sigma_s);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (ft(x1)?, ft(x2)?);
    while hi - lo > PEAK_TOL * sigma_s {
        if f1 >= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = ft(x1)?;
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = ft(x2)?;
        }
    }
    let fz = tire.fz();
    let ft_asymptote = tire.mu1() * fz;
    let (x_p, f_p) = if f1 >= f2 { (x1, f1) } else { (x2, f2) };
    // A curve that only rises towards its asymptote (χ = 0) has no peak.
    let peak = (f_p > ft_asymptote * (1.0 + NO_PEAK)).then_some((x_p, f_p));
    let ft_max = peak.map_or(ft_asymptote, |p| p.1);
    let magic_formula = match peak {
        Some((sp, fp)) => {
            MagicFormula::four_conditions(fp, asymptote_factor * ft_asymptote, c_sigma, sp)
                .map_err(|e| e.to_string())
        }
        None => Err(
            "F_t(σ) rises to its asymptote μ1 F_z with no peak above it (χ = 0, or short \
             lines that still adhere, as on the ellipse): the four conditions do not \
             determine the Magic Formula"
                .to_string(),
        ),
    };
    // The sampled curve on (0, 3 σ_s], and the fits' residuals on it.
    let xs: Vec<f64> = (1..=FIT_POINTS)
        .map(|i| FIT_RANGE * sigma_s * i as f64 / FIT_POINTS as f64)
        .collect();
    let ys: Vec<f64> = xs.iter().map(|&x| ft(x)).collect::<Result<_>>()?;
    let magic_formula_residual = magic_formula
        .as_ref()
        .ok()
        .map(|m| Residual::of(m, &xs, &ys));
    let start = match &magic_formula {
        Ok(m) if m.e > -10.0 => *m,
        // No four-condition fit (or a wild one): start from a plain shape.
        _ => MagicFormula {
            b: c_sigma / (1.3 * ft_max),
            c: 1.3,
            d: ft_max,
            e: 0.0,
        },
    };
    let magic_formula_lsq =
        MagicFormula::least_squares(&xs, &ys, &start).map(|m| (m, Residual::of(&m, &xs, &ys)));
    Ok(Characteristics {
        c_sigma,
        c_sigma_y,
        c_phi,
        c_gamma: -c_phi * (1.0 - tire.eps_r) / tire.rr,
        c_m_sigma,
        c_m_phi,
        sigma_s,
        sigma_p: peak.map(|p| p.0),
        mu_p: ft_max / fz,
        ft_max,
        ft_sigma_s: ft(sigma_s)?,
        ft_asymptote,
        relaxation_length_x: c_sigma / tire.wx,
        relaxation_length_y: c_sigma_y / tire.wy,
        magic_formula,
        magic_formula_residual,
        magic_formula_lsq,
        curve: xs.into_iter().zip(ys).collect(),
    })
}

/// The generalized slip stiffness C̃_σ(σ_x) = −∂F_y/∂σ_y at σ_y = 0 with σ_x held (11.115):
/// how a longitudinal slip softens the lateral response, from the field solver (central
/// differences, Richardson-extrapolated), N. On the isotropic rectangle (11.116).
pub fn c_sigma_tilde(tire: &Tire, disc: &Discretization, sigma_x: f64) -> Result<f64> {
    let h = DIFF_STEP * analytic::sigma_s(tire);
    let fy = |sy: f64| -> Result<f64> { Ok(solve(tire, &Slip::new(sigma_x, sy, 0.0), disc)?.fy) };
    let d1 = (fy(h)? - fy(-h)?) / (2.0 * h);
    let d2 = (fy(0.5 * h)? - fy(-0.5 * h)?) / h;
    Ok(-(2.0 * d2 - d1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_conditions_of_the_book() {
        // Sect. 11.5.1: y_m = 2.835 kN, y_a = 2.80 kN, C_σ = 37.8 kN, σ_p = 0.2 give
        // B = 12.1, C = 1.10, E = −3.63; with y_a lowered to 0.7·2.80 kN, B = 8.81, C = 1.51,
        // E = 0.1.
        let m = MagicFormula::four_conditions(2835.0, 2800.0, 37800.0, 0.2).unwrap();
        assert!(
            (m.b - 12.1).abs() < 0.05 && (m.c - 1.10).abs() < 0.005,
            "{m:?}"
        );
        assert!((m.e + 3.63).abs() < 0.02 && m.stiffens_initially(), "{m:?}");
        let m = MagicFormula::four_conditions(2835.0, 0.7 * 2800.0, 37800.0, 0.2).unwrap();
        assert!(
            (m.b - 8.81).abs() < 0.01 && (m.c - 1.51).abs() < 0.005,
            "{m:?}"
        );
        assert!((m.e - 0.1).abs() < 0.01 && !m.stiffens_initially(), "{m:?}");
        // The four conditions hold: peak at x_m, slope C_σ at 0.
        let h = 1e-7;
        assert!(((m.eval(h) - m.eval(-h)) / (2.0 * h) - 37800.0).abs() < 1e-3);
        let dm = (m.eval(0.2 + h) - m.eval(0.2 - h)) / (2.0 * h);
        assert!(
            dm.abs() < 1e-3 && (m.eval(0.2) - 2835.0).abs() < 1e-9,
            "{dm}"
        );
    }

    #[test]
    fn least_squares_recovers_a_known_formula() {
        let truth = MagicFormula {
            b: 10.0,
            c: 1.5,
            d: 3000.0,
            e: 0.2,
        };
        let xs: Vec<f64> = (1..=100).map(|i| 0.01 * i as f64).collect();
        let ys: Vec<f64> = xs.iter().map(|&x| truth.eval(x)).collect();
        let start = MagicFormula {
            b: 8.0,
            c: 1.3,
            d: 2800.0,
            e: 0.0,
        };
        let m = MagicFormula::least_squares(&xs, &ys, &start).unwrap();
        for (a, b) in [(m.b, 10.0), (m.c, 1.5), (m.d, 3000.0), (m.e, 0.2)] {
            assert!((a - b).abs() <= 1e-8 * b.abs(), "{m:?}");
        }
        assert!(Residual::of(&m, &xs, &ys).max < 1e-6);
    }

    #[test]
    fn no_fit_without_a_peak() {
        assert!(MagicFormula::four_conditions(2800.0, 2800.0, 37800.0, 0.2).is_err());
        assert!(MagicFormula::four_conditions(2800.0, f64::NAN, 37800.0, 0.2).is_err());
    }
}
