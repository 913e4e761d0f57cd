//! Engines: one API, two implementations — the CPU reference (f64, rayon across slip
//! points) and the GPU marcher (f32 or f64, wgpu) — for the steady state ([`Solver`], opened
//! by [`open`]) and for transient batches ([`crate::transient::Engine`], opened by
//! [`open_transient`]). `auto` picks a hardware GPU when there is one, else the CPU (a
//! software adapter is a GPU for `--engine gpu`, but `auto` prefers the CPU over it). Both
//! follow one fallback policy: points or cases the GPU cannot finish are solved by the CPU
//! reference and counted (`fallbacks`). Without the `gpu` feature only the CPU engines exist
//! and `gpu` is refused with a message.

pub use crate::adapter::{AdapterSummary, Precision};
#[cfg(feature = "gpu")]
use crate::error::Error;
use crate::error::Result;
#[cfg(feature = "gpu")]
pub use crate::gpu::list_adapters;
#[cfg(feature = "gpu")]
pub use crate::gpu::steady::GpuTimings;
#[cfg(feature = "gpu")]
use crate::gpu::steady::SteadyKernel;
#[cfg(feature = "gpu")]
use crate::gpu::GpuContext;
use crate::model::Tire;
use crate::slip::Slip;
#[cfg(feature = "gpu")]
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
    /// Slip points of the last batch that the engine handed to the CPU reference (0 for the
    /// CPU engine).
    fn fallbacks(&self) -> usize {
        0
    }
}

fn validate(tire: &Tire, disc: &Discretization, slips: &[Slip]) -> Result<()> {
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

/// The GPU engine (f32 line marcher, shaders/steady.wgsl). A slip point whose lines or
/// jump points overflow the shader's workgroup arrays is flagged by the shader and solved on
/// the CPU instead, so that every answer is the same discretized problem.
#[cfg(feature = "gpu")]
#[derive(Debug)]
pub struct GpuSolver {
    kernel: SteadyKernel,
    fallbacks: usize,
}

#[cfg(feature = "gpu")]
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

#[cfg(feature = "gpu")]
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
    fn fallbacks(&self) -> usize {
        self.fallbacks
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
                if o.splits == crate::gpu::codes::STATUS_UNFINISHED {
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

/// Engine choice (the `--engine` option: a contract).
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

#[cfg(not(feature = "gpu"))]
fn no_gpu() -> crate::error::Error {
    crate::error::Error::NoAdapter {
        detail: "this build of bristle has no GPU engine (built without the `gpu` feature)".into(),
    }
}

/// The one choice policy of both engines: `cpu` is the reference; `gpu` any adapter (an
/// error if none); `auto` a hardware adapter, else the CPU with a note saying why.
fn choose<T: ?Sized>(
    choice: EngineChoice,
    gpu: impl Fn(bool) -> Result<Box<T>>,
    cpu: impl Fn() -> Box<T>,
    device: impl Fn(&T) -> String,
) -> Result<(Box<T>, Option<String>)> {
    match choice {
        EngineChoice::Cpu => Ok((cpu(), None)),
        EngineChoice::Gpu => Ok((gpu(true)?, None)),
        EngineChoice::Auto => match gpu(false) {
            Ok(g) => {
                let note = format!("engine auto -> gpu ({})", device(&*g));
                Ok((g, Some(note)))
            }
            Err(e) => Ok((cpu(), Some(format!("engine auto -> cpu ({e})")))),
        },
    }
}

/// The GPU steady engine on the best adapter (software ones if `allow_software`).
fn gpu_solver(allow_software: bool, precision: Precision) -> Result<Box<dyn Solver>> {
    #[cfg(feature = "gpu")]
    {
        Ok(Box::new(GpuSolver::with_precision(
            allow_software,
            precision,
        )?))
    }
    #[cfg(not(feature = "gpu"))]
    {
        let _ = (allow_software, precision);
        Err(no_gpu())
    }
}

/// The GPU transient engine on the best adapter (software ones if `allow_software`).
fn gpu_transient(allow_software: bool) -> Result<Box<dyn crate::transient::Engine>> {
    #[cfg(feature = "gpu")]
    {
        Ok(Box::new(crate::gpu::transient::open(allow_software)?))
    }
    #[cfg(not(feature = "gpu"))]
    {
        let _ = allow_software;
        Err(no_gpu())
    }
}

/// [`open`] with the GPU engine's precision (f64 needs SHADER_F64).
pub fn open_with(
    choice: EngineChoice,
    precision: Precision,
) -> Result<(Box<dyn Solver>, Option<String>)> {
    choose(
        choice,
        |sw| gpu_solver(sw, precision),
        || Box::new(CpuSolver),
        |s: &(dyn Solver + 'static)| s.device(),
    )
}

/// Opens the transient batch engine (the full-patch model): the CPU reference, or the GPU
/// kernel of `shaders/transient.wgsl` (f32); for `auto`, a note saying which one runs.
pub fn open_transient(
    choice: EngineChoice,
) -> Result<(Box<dyn crate::transient::Engine>, Option<String>)> {
    choose(
        choice,
        gpu_transient,
        || Box::new(crate::transient::CpuEngine),
        |e: &(dyn crate::transient::Engine + 'static)| e.device(),
    )
}

/// The GPU adapters wgpu can see (none without the `gpu` feature).
#[cfg(not(feature = "gpu"))]
pub fn list_adapters() -> Vec<AdapterSummary> {
    Vec::new()
}
