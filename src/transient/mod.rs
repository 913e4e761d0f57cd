//! Transient models (sect. 11.8), with the rolling distance s as the independent variable
//! ((11.49)–(11.51): V_r drops out). All four models of the chapter, run from one tire:
//!
//! 1. linear single point (11.132)–(11.134), closed forms (11.137)–(11.138);
//! 2. semi-nonlinear single point (11.149) with the steady force (11.150) — (11.125) when
//!    χ ≠ 0, the field solver for other shapes;
//! 3. nonlinear single point (11.127)–(11.129) with the generalized relaxation lengths
//!    (11.128), partial derivatives from (11.101) (rectangle, isotropic) or from the field
//!    solver;
//! 4. nonlinear full contact patch (11.146), (11.153)–(11.154): a transport equation for
//!    the bristles, see [`full_patch`].
//!
//! Signs as in the steady state: a step of σx = −0.21 (driving) gives a positive Fx.

pub mod full_patch;
pub mod plots;
pub mod single;
pub mod sweep;

use crate::error::{Error, Result};

/// Which component of the slip the input drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Longitudinal: σx(s), σy = 0.
    X,
    /// Lateral: σy(s), σx = 0.
    Y,
}

impl Direction {
    /// 0 for x, 1 for y.
    pub fn index(self) -> usize {
        match self {
            Direction::X => 0,
            Direction::Y => 1,
        }
    }
}

/// The input σ_i(s).
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// σ = `sigma` for s ≥ 0 (the chapter's tests, sect. 11.8.4), 0 before.
    Step {
        /// Step height.
        sigma: f64,
    },
    /// σ = `amplitude` sin(2π s / `wavelength`) (+ `offset`).
    Sine {
        /// Amplitude σ0.
        amplitude: f64,
        /// Wavelength L in m (the time-domain frequency is ω = 2π V_r / L).
        wavelength: f64,
        /// Mean value.
        offset: f64,
    },
    /// Piecewise linear σ(s) through the points (s ascending), constant beyond the ends.
    Table {
        /// Rolling distances, m, strictly ascending.
        s: Vec<f64>,
        /// Slips at those distances.
        sigma: Vec<f64>,
    },
}

impl Input {
    /// σ(s).
    pub fn at(&self, s: f64) -> f64 {
        match self {
            Input::Step { sigma } => {
                if s >= 0.0 {
                    *sigma
                } else {
                    0.0
                }
            }
            Input::Sine {
                amplitude,
                wavelength,
                offset,
            } => offset + amplitude * (2.0 * std::f64::consts::PI * s / wavelength).sin(),
            Input::Table { s: xs, sigma } => {
                if xs.is_empty() {
                    return 0.0;
                }
                if s <= xs[0] {
                    return sigma[0];
                }
                let n = xs.len();
                if s >= xs[n - 1] {
                    return sigma[n - 1];
                }
                let k = xs.partition_point(|&v| v <= s);
                let (s0, s1) = (xs[k - 1], xs[k]);
                let t = (s - s0) / (s1 - s0);
                sigma[k - 1] + t * (sigma[k] - sigma[k - 1])
            }
        }
    }

    /// Checks finiteness, a positive wavelength and an ascending table.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, value: f64, allowed: &'static str| Error::InvalidInput {
            name: name.into(),
            value,
            allowed,
        };
        match self {
            Input::Step { sigma } if !sigma.is_finite() => {
                Err(bad("step", *sigma, "a finite number"))
            }
            Input::Sine {
                amplitude,
                wavelength,
                offset,
            } => {
                if !amplitude.is_finite() {
                    return Err(bad("amplitude", *amplitude, "a finite number"));
                }
                if !offset.is_finite() {
                    return Err(bad("offset", *offset, "a finite number"));
                }
                if !(wavelength.is_finite() && *wavelength > 0.0) {
                    return Err(bad("wavelength", *wavelength, "a finite number > 0 (m)"));
                }
                Ok(())
            }
            Input::Table { s, sigma } => {
                if s.is_empty() || s.len() != sigma.len() {
                    return Err(bad("table", s.len() as f64, "at least one (s, sigma) row"));
                }
                for w in s.windows(2) {
                    if w[1].is_nan() || w[0].is_nan() || w[1] <= w[0] {
                        return Err(bad("table s", w[1], "strictly ascending distances"));
                    }
                }
                if let Some(v) = s.iter().chain(sigma).find(|v| !v.is_finite()) {
                    return Err(bad("table", *v, "finite numbers"));
                }
                Ok(())
            }
            Input::Step { .. } => Ok(()),
        }
    }
}

/// The transient models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// Linear single point (11.132)–(11.134).
    Linear,
    /// Semi-nonlinear single point (11.149)–(11.150).
    SemiNonlinear,
    /// Nonlinear single point (11.127)–(11.129).
    Nonlinear,
    /// Nonlinear full contact patch (11.146), (11.153)–(11.154).
    FullPatch,
}

impl Model {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Model::Linear => "linear",
            Model::SemiNonlinear => "semi-nonlinear",
            Model::Nonlinear => "nonlinear",
            Model::FullPatch => "full-patch",
        }
    }

    /// Parses a CLI name.
    pub fn parse(s: &str) -> Option<Model> {
        [
            Model::Linear,
            Model::SemiNonlinear,
            Model::Nonlinear,
            Model::FullPatch,
        ]
        .into_iter()
        .find(|m| m.name() == s)
    }

    /// All four, in the chapter's order of complexity.
    pub const ALL: [Model; 4] = [
        Model::Linear,
        Model::SemiNonlinear,
        Model::Nonlinear,
        Model::FullPatch,
    ];
}

/// A transient response sampled at s = 0, Δs, 2Δs, …
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The model.
    pub model: Model,
    /// Rolling distance, m.
    pub s: Vec<f64>,
    /// Transient slip ρ (11.33).
    pub rho: Vec<[f64; 2]>,
    /// Tangential force (Fx, Fy), N.
    pub f: Vec<[f64; 2]>,
    /// Carcass deflection q = W⁻¹F (11.14), m.
    pub q: Vec<[f64; 2]>,
}

/// Runs one model; `h` is the output step of the single-point models, `cells` the
/// full patch's grid (whose step is 2a/cells).
#[allow(
    clippy::too_many_arguments,
    reason = "the model, the tire, the input and the grids"
)]
pub fn run(
    model: Model,
    tire: &crate::model::Tire,
    disc: &crate::steady::Discretization,
    dir: Direction,
    input: &Input,
    distance: f64,
    h: f64,
    cells: usize,
) -> Result<Trace> {
    single::check(input, distance, h)?;
    tire.validate()?;
    Ok(match model {
        Model::Linear => single::linear(tire, dir, input, distance, h),
        Model::SemiNonlinear => single::semi_nonlinear(tire, disc, dir, input, distance, h),
        Model::Nonlinear => single::nonlinear(tire, disc, dir, input, distance, h),
        Model::FullPatch => full_patch::full_patch(tire, dir, input, distance, cells)?,
    })
}
