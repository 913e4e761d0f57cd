//! Engines: one API, two implementations — the CPU reference (f64, rayon across slip
//! points) and the GPU marcher (f32, wgpu). `auto` picks a hardware GPU when there is one,
//! else the CPU (a software adapter is a GPU for `--engine gpu`, but `auto` prefers the CPU
//! over it).

use crate::error::{Error, Result};
use crate::gpu::steady::{GpuTimings, Precision, SteadyKernel};
use crate::gpu::{AdapterSummary, GpuContext};
use crate::model::Tire;
use crate::slip::Slip;
use crate::steady::patch::finish;
use crate::steady::{solve_unchecked, Discretization, SteadyResult};
use rayon::prelude::*;

/// A steady-state batch solver.
pub trait Solver {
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
}

fn validate(tire: &Tire, disc: &Discretization, slips: &[Slip]) -> Result<()> {
    tire.validate()?;
    disc.validate()?;
    slips.iter().try_for_each(Slip::validate)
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
        format!("CPU, {} threads", rayon::current_num_threads())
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

/// The GPU engine (f32 line marcher, shaders/steady.wgsl). A slip point whose lines or
/// jump points overflow the shader's workgroup arrays is flagged by the shader and solved on
/// the CPU instead, so that every answer is the same discretized problem.
#[derive(Debug)]
pub struct GpuSolver {
    kernel: SteadyKernel,
    fallbacks: usize,
}

impl GpuSolver {
    /// Opens the best adapter (hardware first; software if `allow_software`), f32.
    pub fn new(allow_software: bool) -> Result<GpuSolver> {
        GpuSolver::with_precision(allow_software, Precision::F32)
    }

    /// Opens the best adapter for `precision` (f64 needs SHADER_F64).
    pub fn with_precision(allow_software: bool, precision: Precision) -> Result<GpuSolver> {
        let ctx = GpuContext::open(allow_software, precision == Precision::F64)?;
        Ok(GpuSolver {
            kernel: SteadyKernel::new(ctx, precision)?,
            fallbacks: 0,
        })
    }

    /// The arithmetic precision of the shader.
    pub fn precision(&self) -> Precision {
        self.kernel.precision()
    }
    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        self.kernel.adapter()
    }
    /// Sets the chunk size (slip points per dispatch), clamped to the adapter's limits.
    pub fn set_chunk(&mut self, n: usize) {
        self.kernel.chunk = n.clamp(1, self.kernel.chunk.max(1));
    }
    /// Slip points of the last batch that overflowed the shader's arrays and were solved
    /// on the CPU.
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }
    /// Upload, dispatch and readback times of the last batch.
    pub fn timings(&self) -> GpuTimings {
        self.kernel.timings
    }
}

impl Solver for GpuSolver {
    fn name(&self) -> &'static str {
        "gpu"
    }
    fn device(&self) -> String {
        let a = self.adapter();
        let p = match self.precision() {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        };
        format!("{} ({}, {}, {p})", a.name, a.backend, a.device_type)
    }
    fn solve_batch(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        slips: &[Slip],
    ) -> Result<Vec<SteadyResult>> {
        validate(tire, disc, slips)?;
        let raw = self.kernel.solve(tire, disc, slips)?;
        self.fallbacks = 0;
        let res: Vec<SteadyResult> = raw
            .iter()
            .zip(slips)
            .map(|(o, s)| {
                if o.splits == u32::MAX {
                    self.fallbacks += 1;
                    return solve_unchecked(tire, s, disc);
                }
                finish(
                    tire,
                    o.fx,
                    o.fy,
                    o.mz_d,
                    o.adh_area,
                    o.lines as usize,
                    o.splits as usize,
                )
            })
            .collect();
        if let Some((i, _)) = res
            .iter()
            .enumerate()
            .find(|(_, r)| !(r.fx.is_finite() && r.fy.is_finite() && r.mz_d.is_finite()))
        {
            return Err(Error::Gpu(format!(
                "non-finite result from the GPU at slip point {i} ({:?})",
                slips[i]
            )));
        }
        Ok(res)
    }
}

/// Engine choice (DESIGN §6, contract).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EngineChoice {
    /// A hardware GPU if present, else the CPU.
    Auto,
    /// The CPU engine; never touches wgpu.
    Cpu,
    /// The GPU engine on any adapter (software ones included); an error if none.
    Gpu,
}

/// Opens the engine: the boxed solver and, for `auto`, a note saying which one runs.
pub fn open(choice: EngineChoice) -> Result<(Box<dyn Solver>, Option<String>)> {
    open_with(choice, Precision::F32)
}

/// [`open`] with the GPU engine's precision (f64 needs SHADER_F64).
pub fn open_with(
    choice: EngineChoice,
    precision: Precision,
) -> Result<(Box<dyn Solver>, Option<String>)> {
    match choice {
        EngineChoice::Cpu => Ok((Box::new(CpuSolver), None)),
        EngineChoice::Gpu => Ok((Box::new(GpuSolver::with_precision(true, precision)?), None)),
        EngineChoice::Auto => match GpuSolver::with_precision(false, precision) {
            Ok(g) => {
                let note = format!("engine auto -> gpu ({})", g.device());
                Ok((Box::new(g), Some(note)))
            }
            Err(e) => Ok((
                Box::new(CpuSolver),
                Some(format!("engine auto -> cpu ({e})")),
            )),
        },
    }
}
