//! The options of every solve, as one typed value: the engine and its precision, the
//! steady discretization (panels, nodes, steps), the tolerance, the error estimate and the
//! sliding model. The command line (`Common` in `cli/`) and the Python bindings both build
//! a [`SolveOptions`] and hand it to the library; names are parsed once, here, through
//! [`FromStr`], and every range is checked once, by [`SolveOptions::discretization`].
//!
//! Errors speak of the value ("tolerance 2 is out of range …"); [`Error::option`] says
//! which option an error concerns, so that each front door can add its own spelling (the
//! command line `--tol`, Python `tol`).

pub use crate::adapter::{EngineChoice, Precision};
pub use crate::error::SolveOption;
use crate::error::{Error, Result};
use crate::steady::{Discretization, SlidingModel};
use std::str::FromStr;

/// The options of a solve. `Default`: the `auto` engine in f32, the default discretization
/// ([`Discretization::default`]), no tolerance, the estimate on, the exact sliding model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Which engine solves.
    pub engine: EngineChoice,
    /// The GPU engine's arithmetic.
    pub precision: Precision,
    /// Uniform panels across the width; `None`: the model's default (4 for the steady
    /// state, [`crate::transient::general::DEFAULT_PANELS`] for the general transient).
    pub panels: Option<usize>,
    /// Gauss–Legendre lines per panel; `None`: 6.
    pub nodes: Option<usize>,
    /// Sliding steps per line length; `None`: 24.
    pub steps: Option<usize>,
    /// Error tolerance relative to F_z, 1e-9 to 0.1 ([`Discretization::tol`]).
    pub tol: Option<f64>,
    /// Whether to make the error estimate ([`Discretization::estimate`]).
    pub estimate: bool,
    /// The steady state's sliding model.
    pub sliding_model: SlidingModel,
}

impl Default for SolveOptions {
    fn default() -> SolveOptions {
        SolveOptions {
            engine: EngineChoice::default(),
            precision: Precision::default(),
            panels: None,
            nodes: None,
            steps: None,
            tol: None,
            estimate: true,
            sliding_model: SlidingModel::default(),
        }
    }
}

impl SolveOptions {
    /// The steady discretization these options ask for, checked
    /// ([`Discretization::validate`]).
    pub fn discretization(&self) -> Result<Discretization> {
        self.discretization_with(Discretization::default().panels)
    }

    /// [`SolveOptions::discretization`] with `panels` where the options give none (the
    /// general transient's default, [`crate::transient::general::DEFAULT_PANELS`]).
    pub fn discretization_with(&self, panels: usize) -> Result<Discretization> {
        let d = Discretization::default();
        let disc = Discretization {
            panels: self.panels.unwrap_or(panels),
            nodes: self.nodes.unwrap_or(d.nodes),
            steps: self.steps.unwrap_or(d.steps),
            model: self.sliding_model,
            tol: self.tol,
            estimate: self.estimate,
        };
        disc.validate()?;
        Ok(disc)
    }
}

/// The names of [`EngineChoice`], [`Precision`] and [`SlidingModel`]: those `FromStr`
/// accepts, for the messages of the front doors.
pub const ENGINE_NAMES: [&str; 3] = ["auto", "cpu", "gpu"];
/// See [`ENGINE_NAMES`].
pub const PRECISION_NAMES: [&str; 2] = ["f32", "f64"];
/// See [`ENGINE_NAMES`].
pub const SLIDING_MODEL_NAMES: [&str; 3] = ["exact", "fictitious-linear", "algebraic"];

fn unknown(what: SolveOption, value: &str, allowed: &[&str]) -> Error {
    Error::UnknownName {
        option: what,
        value: value.to_string(),
        allowed: allowed.join(", "),
    }
}

impl FromStr for EngineChoice {
    type Err = Error;
    /// `auto`, `cpu` or `gpu`.
    fn from_str(s: &str) -> Result<EngineChoice> {
        match s {
            "auto" => Ok(EngineChoice::Auto),
            "cpu" => Ok(EngineChoice::Cpu),
            "gpu" => Ok(EngineChoice::Gpu),
            _ => Err(unknown(SolveOption::Engine, s, &ENGINE_NAMES)),
        }
    }
}

impl FromStr for Precision {
    type Err = Error;
    /// `f32` or `f64`.
    fn from_str(s: &str) -> Result<Precision> {
        match s {
            "f32" => Ok(Precision::F32),
            "f64" => Ok(Precision::F64),
            _ => Err(unknown(SolveOption::Precision, s, &PRECISION_NAMES)),
        }
    }
}

impl FromStr for SlidingModel {
    type Err = Error;
    /// `exact`, `fictitious-linear` (or `fictitious`), `algebraic`.
    fn from_str(s: &str) -> Result<SlidingModel> {
        SlidingModel::parse(s)
            .ok_or_else(|| unknown(SolveOption::SlidingModel, s, &SLIDING_MODEL_NAMES))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_say_the_allowed_ones() {
        for n in SLIDING_MODEL_NAMES {
            assert_eq!(n.parse::<SlidingModel>().unwrap().name(), n);
        }
        assert_eq!("gpu".parse::<EngineChoice>().unwrap(), EngineChoice::Gpu);
        assert_eq!("f64".parse::<Precision>().unwrap(), Precision::F64);
        let e = "f16".parse::<Precision>().unwrap_err();
        assert_eq!(e.option(), Some(SolveOption::Precision));
        assert_eq!(e.to_string(), "unknown precision `f16`: allowed f32, f64");
    }

    #[test]
    fn discretization_errors_name_their_option() {
        let o = SolveOptions {
            tol: Some(2.0),
            ..SolveOptions::default()
        };
        let e = o.discretization().unwrap_err();
        assert_eq!(e.option(), Some(SolveOption::Tol));
        assert!(!e.to_string().contains("--"), "{e}");
        let o = SolveOptions {
            steps: Some(0),
            ..SolveOptions::default()
        };
        assert_eq!(
            o.discretization().unwrap_err().option(),
            Some(SolveOption::Steps)
        );
        let o = SolveOptions {
            panels: None,
            ..SolveOptions::default()
        };
        assert_eq!(o.discretization_with(12).unwrap().panels, 12);
        assert_eq!(o.discretization().unwrap(), Discretization::default());
    }
}
