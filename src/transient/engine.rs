//! The transient engine seam: one API for batches of the full-patch model, with the CPU
//! reference here and the GPU kernel in `crate::gpu::transient` (which implements this
//! trait; this module never imports the GPU code). Which models a request runs is planned
//! by [`plan`], so that every front end (the command line, an embedding program) skips the
//! same models for the same reasons.

use super::{full_patch, general, Direction, Input, Model, Trace};
use crate::error::{Error, Result};
use crate::model::Tire;
use crate::steady::Discretization;

/// A transient batch engine. `Send`, as [`crate::steady::engine::Solver`].
pub trait Engine: Send {
    /// "cpu" or "gpu".
    fn name(&self) -> &'static str;
    /// A description of the hardware.
    fn device(&self) -> String;
    /// The full-patch model (11.146), (11.153)–(11.154) for every input (steps or sines),
    /// each run over `distance` (m) on `cells` cells; traces in the order of `inputs`.
    fn full_patch_batch(
        &mut self,
        tire: &Tire,
        dir: Direction,
        inputs: &[Input],
        distance: f64,
        cells: usize,
    ) -> Result<Vec<Trace>>;
    /// The general transient (11.49)–(11.51) for every history of `hists` on the lines of
    /// `disc`, each run as `span` says (the grid and checks of [`general::general`]);
    /// traces in the order of `hists`. The CPU reference runs the cases in parallel (rayon).
    fn general_batch(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        hists: &[general::History],
        span: general::Span<'_>,
    ) -> Result<Vec<general::GeneralTrace>> {
        cpu_general_batch(tire, disc, hists, span)
    }
    /// Cases of the last batch that the engine handed to the CPU reference (0 for the CPU).
    fn fallbacks(&self) -> usize {
        0
    }
}

/// [`Engine::general_batch`] on the CPU: the cases in parallel, each independent (the
/// result does not depend on the thread count).
pub fn cpu_general_batch(
    tire: &Tire,
    disc: &Discretization,
    hists: &[general::History],
    span: general::Span<'_>,
) -> Result<Vec<general::GeneralTrace>> {
    use rayon::prelude::*;
    hists
        .par_iter()
        .map(|h| general::general(tire, disc, h, span))
        .collect()
}

/// The CPU reference: cases in parallel (rayon); each case is independent, so the result
/// does not depend on the thread count.
#[derive(Debug, Default, Clone, Copy)]
pub struct CpuEngine;

impl Engine for CpuEngine {
    fn name(&self) -> &'static str {
        "cpu"
    }
    fn device(&self) -> String {
        let n = rayon::current_num_threads();
        format!("CPU, {n} thread{}", if n == 1 { "" } else { "s" })
    }
    fn full_patch_batch(
        &mut self,
        tire: &Tire,
        dir: Direction,
        inputs: &[Input],
        distance: f64,
        cells: usize,
    ) -> Result<Vec<Trace>> {
        use rayon::prelude::*;
        inputs
            .par_iter()
            .map(|i| full_patch::full_patch(tire, dir, i, distance, cells))
            .collect()
    }
}

/// Which models a request runs: one, or all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Models {
    /// One model; an error if the tire or the input violates its assumptions.
    One(Model),
    /// Every model (the chapter's four and the general transient); those whose assumptions
    /// fail are left out with a note.
    All,
}

impl std::str::FromStr for Models {
    type Err = Error;
    /// `linear`, `semi-nonlinear`, `nonlinear`, `full-patch`, `general` or `all`.
    fn from_str(s: &str) -> Result<Models> {
        if s == "all" {
            return Ok(Models::All);
        }
        Model::parse(s).map(Models::One).ok_or_else(|| {
            Error::Request(format!(
                "unknown transient model `{s}`: allowed linear, semi-nonlinear, nonlinear, \
                 full-patch, general, all"
            ))
        })
    }
}

/// The models a request runs, and a note for each model left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Models to run, in the chapter's order.
    pub models: Vec<Model>,
    /// Why a model was left out (for `all`).
    pub notes: Vec<String>,
}

/// The full-patch model assumes one direction at a time (sect. 11.8.2, assumption 3).
pub const ONE_DIRECTION: &str = "the full-patch model assumes one direction at a time \
     (sect. 11.8.2, assumption 3): drive σx or σy, not both";

/// Plans the models `models` for `tire`; `combined` when both σx and σy are driven.
pub fn plan_models(models: Models, tire: &Tire, combined: bool) -> Result<Plan> {
    let why_not_full = || -> Option<String> {
        if combined {
            Some(ONE_DIRECTION.to_string())
        } else {
            full_patch::check_assumptions(tire)
                .err()
                .map(|e| e.to_string())
        }
    };
    match models {
        Models::One(Model::FullPatch) => {
            if combined {
                return Err(Error::Request(ONE_DIRECTION.into()));
            }
            full_patch::check_assumptions(tire)?;
            Ok(Plan {
                models: vec![Model::FullPatch],
                notes: vec![],
            })
        }
        Models::One(m) => Ok(Plan {
            models: vec![m],
            notes: vec![],
        }),
        Models::All => {
            let mut models = Model::ALL.to_vec();
            let mut notes = Vec::new();
            if let Some(why) = why_not_full() {
                notes.push(format!("full-patch model skipped: {why}"));
                models.retain(|m| *m != Model::FullPatch);
            }
            Ok(Plan { models, notes })
        }
    }
}
