//! Engines: one API, two implementations — the CPU reference (f64, rayon across slip
//! points) and the GPU marcher (f32 or f64, wgpu) — for the steady state ([`Solver`], opened
//! by [`open`]) and for transient batches ([`crate::transient::Engine`], opened by
//! [`open_transient`]). This module picks and opens them: the steady seam and the CPU
//! reference live in `crate::steady::engine`, the GPU engines in `crate::gpu` (the steady one
//! in `crate::gpu::solver`). `auto` picks a hardware GPU when there is one, else the CPU (a
//! software adapter is a GPU for `--engine gpu`, but `auto` prefers the CPU over it). Both
//! follow one fallback policy: points or cases the GPU cannot finish are solved by the CPU
//! reference and counted (`fallbacks`). Without the `gpu` feature only the CPU engines exist
//! and `gpu` is refused with a message.

pub use crate::adapter::{AdapterSummary, EngineChoice, Precision};
use crate::error::Result;
#[cfg(feature = "gpu")]
pub use crate::gpu::list_adapters;
#[cfg(feature = "gpu")]
pub use crate::gpu::solver::{GpuSolver, GPU_F32_FLOOR, GPU_F64_FLOOR};
#[cfg(feature = "gpu")]
pub use crate::gpu::steady::GpuTimings;
pub use crate::steady::engine::{CpuSolver, Solver};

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

/// `$open` (an engine of `crate::gpu`) where the GPU engines are built in; else the error
/// that says they are not (`$unused`: the arguments `$open` would have taken).
macro_rules! with_gpu {
    ($unused:expr, $open:expr) => {{
        #[cfg(feature = "gpu")]
        {
            $open
        }
        #[cfg(not(feature = "gpu"))]
        {
            let _ = $unused;
            Err(no_gpu())
        }
    }};
}

/// The GPU steady engine on the best adapter (software ones if `allow_software`).
fn gpu_solver(allow_software: bool, precision: Precision) -> Result<Box<dyn Solver>> {
    with_gpu!(
        (allow_software, precision),
        Ok(Box::new(GpuSolver::with_precision(
            allow_software,
            precision
        )?))
    )
}

/// The GPU transient engine on the best adapter (software ones if `allow_software`).
fn gpu_transient(
    allow_software: bool,
    precision: Precision,
) -> Result<Box<dyn crate::transient::Engine>> {
    with_gpu!(
        (allow_software, precision),
        Ok(Box::new(crate::gpu::transient::open(
            allow_software,
            precision
        )?))
    )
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

/// Opens the transient batch engine (the full-patch model and the general transient): the
/// CPU reference, or the GPU kernels of `shaders/transient.wgsl` (f32) and
/// `shaders/general.wgsl` (in `precision`); for `auto`, a note saying which one runs.
pub fn open_transient(
    choice: EngineChoice,
    precision: Precision,
) -> Result<(Box<dyn crate::transient::Engine>, Option<String>)> {
    choose(
        choice,
        |sw| gpu_transient(sw, precision),
        || Box::new(crate::transient::CpuEngine),
        |e: &(dyn crate::transient::Engine + 'static)| e.device(),
    )
}

/// The GPU adapters wgpu can see (none without the `gpu` feature).
#[cfg(not(feature = "gpu"))]
pub fn list_adapters() -> Vec<AdapterSummary> {
    Vec::new()
}
