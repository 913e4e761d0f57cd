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

pub mod cycle;
pub mod engine;
pub mod full_patch;
pub mod general;
pub mod plots;
pub mod request;
pub mod single;
pub mod sweep;

use crate::error::{Error, Result};
use crate::schema::Column;
pub use engine::{plan_models, CpuEngine, Engine, Models, Plan};
pub use request::{Drive, Outcome, Request, SineSweep};
use single::Slips;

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

    /// Checks the ranges (|σ| ≤ 1e6, a wavelength in (0, 1e6] m) and an ascending table.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, value: f64, allowed: &'static str| Error::InvalidInput {
            name: name.into(),
            value,
            allowed,
        };
        const SLIP: &str = "a finite number with |value| <= 1e6";
        let slip_ok = |v: f64| v.is_finite() && v.abs() <= crate::slip::MAX_SIGMA;
        match self {
            Input::Step { sigma } if !slip_ok(*sigma) => Err(bad("step", *sigma, SLIP)),
            Input::Sine {
                amplitude,
                wavelength,
                offset,
            } => {
                if !slip_ok(*amplitude) {
                    return Err(bad("amplitude", *amplitude, SLIP));
                }
                if !slip_ok(*offset) || amplitude.abs() + offset.abs() > crate::slip::MAX_SIGMA {
                    return Err(bad(
                        "offset",
                        *offset,
                        "a finite number with |offset| + |amplitude| <= 1e6",
                    ));
                }
                if !(wavelength.is_finite() && *wavelength > 0.0 && *wavelength <= 1e6) {
                    return Err(bad("wavelength", *wavelength, "a number in (0, 1e6] m"));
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
                if let Some(v) = s.iter().find(|v| !v.is_finite()) {
                    return Err(bad("table s", *v, "finite numbers (m)"));
                }
                if let Some(v) = sigma.iter().find(|v| !slip_ok(**v)) {
                    return Err(bad("table sigma", *v, SLIP));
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
    /// The general transient of the whole patch (11.49)–(11.51) ([`general`]).
    General,
}

impl Model {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Model::Linear => "linear",
            Model::SemiNonlinear => "semi-nonlinear",
            Model::Nonlinear => "nonlinear",
            Model::FullPatch => "full-patch",
            Model::General => "general",
        }
    }

    /// Parses a CLI name.
    pub fn parse(s: &str) -> Option<Model> {
        Model::ALL.into_iter().find(|m| m.name() == s)
    }

    /// All five, in order of complexity (the chapter's four, then the general transient).
    pub const ALL: [Model; 5] = [
        Model::Linear,
        Model::SemiNonlinear,
        Model::Nonlinear,
        Model::FullPatch,
        Model::General,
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

/// The columns of a trace's row after the distance and the input (`s`, `sigma_x`,
/// `sigma_y`: [`INPUT_COLUMNS`]): the transient slip, the force and the carcass deflection
/// (the CSV of `bristle transient`, suffixed with the model's name where several run; the
/// Python dict); [`Trace::row`] gives their values.
pub const TRACE_COLUMNS: [Column; 6] = [
    Column::new("rho_x", "1", "transient longitudinal slip ρx (11.33)"),
    Column::new("rho_y", "1", "transient lateral slip ρy (11.33)"),
    Column::new("fx", "N", "longitudinal force F_x"),
    Column::new("fy", "N", "lateral force F_y"),
    Column::new(
        "qx",
        "m",
        "longitudinal carcass deflection q_x = F_x / w_x (11.14)",
    ),
    Column::new(
        "qy",
        "m",
        "lateral carcass deflection q_y = F_y / w_y (11.14)",
    ),
];

/// The columns before [`TRACE_COLUMNS`]: the distance and the input.
pub const INPUT_COLUMNS: [Column; 3] = [
    Column::new("s", "m", "rolling distance s (11.23)"),
    Column::new(
        "sigma_x",
        "1",
        "longitudinal theoretical slip σx, the input",
    ),
    Column::new("sigma_y", "1", "lateral theoretical slip σy, the input"),
];

impl Trace {
    /// The values of row `k` in the order of [`TRACE_COLUMNS`].
    pub fn row(&self, k: usize) -> [f64; 6] {
        let (r, f, q) = (self.rho[k], self.f[k], self.q[k]);
        [r[0], r[1], f[0], f[1], q[0], q[1]]
    }
}

/// Where a run goes along s: over `distance` (m) with the single-point models' output step
/// `h` (m) and the full patch's `cells` along 2a (its step 2a/cells).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Rolling distance, m.
    pub distance: f64,
    /// Output step of the single-point models, m.
    pub h: f64,
    /// Cells of the full patch (and the general transient) along 2a.
    pub cells: usize,
}

/// Runs one model in one direction on `grid`.
pub fn run(
    model: Model,
    tire: &crate::model::Tire,
    disc: &crate::steady::Discretization,
    dir: Direction,
    input: &Input,
    grid: Grid,
) -> Result<Trace> {
    let Grid { distance, h, cells } = grid;
    single::check(input, distance, h)?;
    tire.validate()?;
    Ok(match model {
        Model::Linear => single::linear(tire, Slips::one(dir, input), distance, h),
        Model::SemiNonlinear => {
            single::semi_nonlinear(tire, disc, Slips::one(dir, input), distance, h)
        }
        Model::Nonlinear => single::nonlinear(tire, disc, Slips::one(dir, input), distance, h),
        Model::FullPatch => full_patch::full_patch(tire, dir, input, distance, cells)?,
        Model::General => {
            let hist = general::History::along(dir, input.clone(), None);
            general::trace(tire, disc, &hist, distance, cells)?
        }
    })
}

/// The map between time and rolling distance, s(t) = ∫ V_r dt (11.23), for time-domain
/// inputs and outputs on top of the s-domain models. V_r > 0 everywhere.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeMap {
    /// Times, s (ascending).
    t: Vec<f64>,
    /// Rolling speed at those times, m/s.
    v: Vec<f64>,
    /// Rolling distance at those times, m.
    s: Vec<f64>,
}

/// The fastest rolling speed a time map takes, m/s (1800 km/h: beyond any vehicle a
/// tire carries; a V_r of 1e300 would put every sample at t ≈ 0).
pub const MAX_SPEED: f64 = 500.0;

impl TimeMap {
    /// Constant rolling speed V_r (m/s).
    pub fn constant(v: f64) -> Result<TimeMap> {
        TimeMap::table(&[0.0], &[v])
    }

    /// V_r(t) piecewise linear through (t_i, V_i), constant after the last point;
    /// s(t_0) = 0.
    pub fn table(t: &[f64], v: &[f64]) -> Result<TimeMap> {
        if t.is_empty() || t.len() != v.len() {
            return Err(Error::InvalidInput {
                name: "speed table".into(),
                value: t.len() as f64,
                allowed: "at least one (t, V_r) row",
            });
        }
        if let Some(&bad) = v
            .iter()
            .find(|x| !(x.is_finite() && **x > 0.0 && **x <= MAX_SPEED))
        {
            return Err(Error::InvalidInput {
                name: "rolling speed V_r".into(),
                value: bad,
                allowed: "> 0 and at most 500 m/s (s(t) must be one-to-one, sect. 11.1.8.1)",
            });
        }
        if let Some(&bad) = t.iter().find(|x| !x.is_finite()) {
            return Err(Error::InvalidInput {
                name: "speed table t".into(),
                value: bad,
                allowed: "finite times",
            });
        }
        for w in t.windows(2) {
            if w[1] <= w[0] {
                return Err(Error::InvalidInput {
                    name: "speed table t".into(),
                    value: w[1],
                    allowed: "strictly ascending times",
                });
            }
        }
        let mut s = vec![0.0];
        for k in 1..t.len() {
            s.push(s[k - 1] + 0.5 * (v[k - 1] + v[k]) * (t[k] - t[k - 1]));
        }
        Ok(TimeMap {
            t: t.to_vec(),
            v: v.to_vec(),
            s,
        })
    }

    /// s(t), m: exact for V_r piecewise linear (s is piecewise quadratic).
    pub fn s_of_t(&self, t: f64) -> f64 {
        let n = self.t.len();
        if t <= self.t[0] {
            return self.v[0] * (t - self.t[0]);
        }
        if t >= self.t[n - 1] {
            return self.s[n - 1] + self.v[n - 1] * (t - self.t[n - 1]);
        }
        let k = self.t.partition_point(|&x| x <= t);
        let (t0, t1) = (self.t[k - 1], self.t[k]);
        let (v0, v1) = (self.v[k - 1], self.v[k]);
        let h = t - t0;
        self.s[k - 1] + v0 * h + 0.5 * (v1 - v0) / (t1 - t0) * h * h
    }

    /// t(s), s: the inverse of the increasing s(t), by bisection.
    pub fn t_of_s(&self, s: f64) -> f64 {
        let n = self.t.len();
        if s <= 0.0 {
            return self.t[0] + s / self.v[0];
        }
        if s >= self.s[n - 1] {
            return self.t[n - 1] + (s - self.s[n - 1]) / self.v[n - 1];
        }
        let k = self.s.partition_point(|&x| x <= s);
        let (mut lo, mut hi) = (self.t[k - 1], self.t[k]);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.s_of_t(mid) < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_map_is_exact_for_linear_speed_and_inverts() {
        let c = TimeMap::constant(20.0).unwrap();
        assert!((c.s_of_t(1.5) - 30.0).abs() < 1e-12);
        assert!((c.t_of_s(30.0) - 1.5).abs() < 1e-12);
        // V_r = 10 + 10 t on [0, 2], then 30 m/s: s = 10 t + 5 t² (exact).
        let m = TimeMap::table(&[0.0, 2.0], &[10.0, 30.0]).unwrap();
        for t in [0.0, 0.3, 1.0, 1.7, 2.0] {
            assert!(
                (m.s_of_t(t) - (10.0 * t + 5.0 * t * t)).abs() < 1e-12,
                "{t}"
            );
            assert!((m.t_of_s(m.s_of_t(t)) - t).abs() < 1e-12);
        }
        assert!((m.s_of_t(3.0) - (40.0 + 30.0)).abs() < 1e-12);
        assert!(TimeMap::table(&[0.0, 1.0], &[10.0, 0.0]).is_err());
        assert!(TimeMap::table(&[1.0, 1.0], &[10.0, 10.0]).is_err());
    }
}
