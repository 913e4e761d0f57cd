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
use crate::steady::patch::{finish, PatchSums};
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

/// The GPU engine (f32 or f64 line marcher, shaders/steady.wgsl). A slip point whose lines
/// or jump points overflow the shader's workgroup arrays is flagged by the shader and solved
/// on the CPU instead, so that every answer is the same discretized problem.
///
/// Error estimates come from the CPU reference's two companions (the same lines at half the
/// steps; the solution's edges on half the uniform panels; a closed form's half the Gauss
/// nodes), solved by the kernel on each point's own edges (two more dispatches of each
/// chunk, no search of their own), plus the rounding floor of the
/// precision ([`GpuSolver::precision_floor`]). With a tolerance, the points that miss it are
/// refined and dispatched again, grouped by discretization; a point whose tolerance is below
/// six times the floor (its third below twice the floor: f32 below 1.8e-5, f64 below 6e-12),
/// or whose refinement outgrows the shader's arrays, is solved by the CPU reference (counted
/// in [`Solver::fallbacks`] and [`Solver::tol_fallbacks`]).
#[cfg(feature = "gpu")]
#[derive(Debug)]
pub struct GpuSolver {
    kernel: SteadyKernel,
    fallbacks: usize,
    tol_fallbacks: usize,
    /// Kernel seconds since opened (timestamps), where the adapter has them.
    kernel_total: Option<f64>,
    timings: GpuTimings,
}

/// The rounding floor of a GPU result relative to F_z: f32 (on 2400 random points against the
/// CPU reference, tests/gpu.rs: 99.9 % within 6.5e-7·F_z, the largest 2.9e-6·F_z) and f64.
#[cfg(feature = "gpu")]
pub const GPU_F32_FLOOR: f64 = 3e-6;
/// See [`GPU_F32_FLOOR`].
#[cfg(feature = "gpu")]
pub const GPU_F64_FLOOR: f64 = 1e-12;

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
            tol_fallbacks: 0,
            timings: GpuTimings::default(),
            kernel_total: None,
        })
    }

    /// The arithmetic precision of the shader.
    pub fn precision(&self) -> Precision {
        self.kernel.precision()
    }
    /// The rounding floor of this engine's results relative to F_z (part of every err_est;
    /// a `--tol` below six times it is handed to the CPU).
    pub fn precision_floor(&self) -> f64 {
        match self.precision() {
            Precision::F32 => GPU_F32_FLOOR,
            Precision::F64 => GPU_F64_FLOOR,
        }
    }
    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        self.kernel.adapter()
    }
    /// Sets the chunk size (slip points per dispatch), clamped to the adapter's limits.
    pub fn set_chunk(&mut self, n: usize) {
        self.kernel.chunk = n.clamp(1, self.kernel.chunk.max(1));
    }
    /// Slip points of the last batch solved on the CPU (overflowed arrays or the tolerance).
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }
    /// Upload, dispatch and readback times of the last batch (all its dispatches).
    pub fn timings(&self) -> GpuTimings {
        self.timings
    }

    fn dispatch(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        slips: &[Slip],
    ) -> Result<Vec<crate::gpu::steady::GpuResult>> {
        let raw = self.kernel.solve(tire, disc, slips)?;
        let t = self.kernel.timings;
        self.timings.upload += t.upload;
        self.timings.dispatch += t.dispatch;
        self.timings.readback += t.readback;
        if let Some(k) = t.kernel {
            *self.timings.kernel.get_or_insert(0.0) += k;
            *self.kernel_total.get_or_insert(0.0) += k;
        }
        Ok(raw)
    }

    /// The points at exactly `disc` with their error estimates; `None` where the shader
    /// could not finish the point or a companion.
    fn solve_estimated(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        slips: &[Slip],
    ) -> Result<Vec<Option<SteadyResult>>> {
        // The kernel solves the companions too where the discretization asks for the
        // estimate (`GpuResult::companions`).
        let base = self.dispatch(tire, disc, slips)?;
        let floor = self.precision_floor() * tire.fz();
        let unfinished =
            |o: &crate::gpu::steady::GpuResult| o.splits == crate::gpu::codes::STATUS_UNFINISHED;
        Ok(base
            .iter()
            .zip(slips)
            .map(|(o, slip)| {
                if unfinished(o) {
                    return None;
                }
                let mut p = PatchSums {
                    f: [o.fx, o.fy, o.mz_d, o.adh_area],
                    lines: o.lines as usize,
                    splits: o.splits as usize,
                    ..PatchSums::default()
                };
                if disc.estimate {
                    (p.err_steps, p.err_lines) = crate::steady::patch::estimate_parts(
                        tire,
                        slip,
                        disc,
                        [o.fx, o.fy, o.mz_d],
                        o.companions,
                    );
                    p.err_round = floor;
                }
                Some(finish(tire, &p, disc))
            })
            .collect())
    }
}

#[cfg(feature = "gpu")]
impl Solver for GpuSolver {
    fn name(&self) -> &'static str {
        "gpu"
    }
    fn gpu_kernel_seconds(&self) -> Option<f64> {
        self.kernel_total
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
    fn tol_fallbacks(&self) -> usize {
        self.tol_fallbacks
    }
    fn solve_batch(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        slips: &[Slip],
    ) -> Result<Vec<SteadyResult>> {
        validate(tire, disc, slips)?;
        self.fallbacks = 0;
        self.tol_fallbacks = 0;
        self.timings = GpuTimings::default();
        let mut first = self.solve_estimated(tire, &disc.tol_start(), slips)?;
        // The points the GPU could not finish, on the CPU reference, in parallel.
        let missing: Vec<usize> = (0..first.len()).filter(|&i| first[i].is_none()).collect();
        self.fallbacks += missing.len();
        let solved: Vec<(usize, SteadyResult)> = missing
            .par_iter()
            .map(|&i| (i, solve_unchecked(tire, &slips[i], disc)))
            .collect();
        for (i, r) in solved {
            first[i] = Some(r);
        }
        let mut res: Vec<SteadyResult> = first.into_iter().flatten().collect();
        if let Some(tol) = disc.tol {
            // The estimate must come down to tol/3 (`meets_tol`): the GPU takes a tolerance
            // whose third is at least twice its rounding floor.
            let to_cpu = tol / crate::steady::patch::TOL_SAFETY < 2.0 * self.precision_floor();
            // Refine the points that miss the tolerance, a group per discretization.
            let mut pending: Vec<usize> = (0..slips.len())
                .filter(|&i| !disc.meets_tol(tire, &res[i]))
                .collect();
            while !pending.is_empty() {
                let mut groups: Vec<(Discretization, Vec<usize>)> = Vec::new();
                for &i in &pending {
                    let next = if to_cpu {
                        None
                    } else {
                        disc.refine_for(&res[i])
                    };
                    match next {
                        Some(d) if crate::gpu::steady::check_supported(&d).is_ok() => {
                            match groups.iter_mut().find(|g| g.0 == d) {
                                Some(g) => g.1.push(i),
                                None => groups.push((d, vec![i])),
                            }
                        }
                        None if !to_cpu => {} // at the limits: the best estimate stays
                        _ => {
                            // Below the precision, or beyond the shader's arrays: the CPU.
                            self.fallbacks += 1;
                            self.tol_fallbacks += 1;
                            res[i] = solve_unchecked(tire, &slips[i], disc);
                        }
                    }
                }
                let mut next_pending = Vec::new();
                for (d, idx) in groups {
                    let sub: Vec<Slip> = idx.iter().map(|&i| slips[i]).collect();
                    let out = self.solve_estimated(tire, &d, &sub)?;
                    for (&i, r) in idx.iter().zip(out) {
                        let done = res[i].lines;
                        match r {
                            Some(mut r) => {
                                r.lines += done;
                                res[i] = r;
                                if !disc.meets_tol(tire, &res[i]) {
                                    next_pending.push(i);
                                }
                            }
                            None => {
                                // The shader could not finish the refined point.
                                self.fallbacks += 1;
                                res[i] = solve_unchecked(tire, &slips[i], disc);
                            }
                        }
                    }
                }
                pending = next_pending;
            }
        }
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EngineChoice {
    /// A hardware GPU if present, else the CPU.
    #[default]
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
fn gpu_transient(
    allow_software: bool,
    precision: Precision,
) -> Result<Box<dyn crate::transient::Engine>> {
    #[cfg(feature = "gpu")]
    {
        Ok(Box::new(crate::gpu::transient::open(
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
