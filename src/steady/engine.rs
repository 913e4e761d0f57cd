//! The steady engine seam: the [`Solver`] trait every steady engine implements, and the CPU
//! reference ([`CpuSolver`]: f64, slip points in parallel). The GPU engine implementing it
//! is `crate::gpu::solver::GpuSolver`; `crate::engine` picks and opens either.

use crate::error::Result;
use crate::model::Tire;
use crate::slip::Slip;
use crate::steady::{solve_unchecked, Discretization, SteadyResult};
use rayon::prelude::*;

/// A steady-state batch solver. `Send`: an engine can move to another thread (the Python
/// bindings solve with the GIL released).
pub trait Solver: Send {
    /// "cpu" or "gpu".
    fn name(&self) -> &'static str;
    /// A description of the hardware (adapter name, or the thread count).
    fn device(&self) -> String;
    /// Solves every slip point; the results are in the order of `slips`.
    fn solve_batch(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        slips: &[Slip],
    ) -> Result<Vec<SteadyResult>>;
    /// Slip points of the last batch that the engine handed to the CPU reference (0 for the
    /// CPU engine).
    fn fallbacks(&self) -> usize {
        0
    }
    /// Of [`Solver::fallbacks`], the points handed to the CPU because their `--tol` needs
    /// more than the engine's precision or arrays support (0 for the CPU engine).
    fn tol_fallbacks(&self) -> usize {
        0
    }
    /// Seconds the engine's kernels ran on the GPU since it was opened, from timestamp
    /// queries (None for the CPU engine and on adapters without TIMESTAMP_QUERY): the
    /// kernel-side time beside a run's wall clock.
    fn gpu_kernel_seconds(&self) -> Option<f64> {
        None
    }
}

pub(crate) fn validate(tire: &Tire, disc: &Discretization, slips: &[Slip]) -> Result<()> {
    tire.validate()?;
    disc.validate()?;
    slips.iter().try_for_each(|s| s.validate_for(tire))
}

/// The CPU reference engine: f64, slip points in parallel with rayon. Deterministic:
/// each slip point is solved independently, so the result does not depend on the
/// number of threads.
#[derive(Debug, Default, Clone, Copy)]
pub struct CpuSolver;

impl Solver for CpuSolver {
    fn name(&self) -> &'static str {
        "cpu"
    }
    fn device(&self) -> String {
        let n = rayon::current_num_threads();
        format!("CPU, {n} thread{}", if n == 1 { "" } else { "s" })
    }
    fn solve_batch(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        slips: &[Slip],
    ) -> Result<Vec<SteadyResult>> {
        validate(tire, disc, slips)?;
        Ok(slips
            .par_iter()
            .map(|s| solve_unchecked(tire, s, disc))
            .collect())
    }
}
