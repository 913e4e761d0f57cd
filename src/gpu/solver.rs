//! The GPU steady engine: [`GpuSolver`] implements [`Solver`] over the steady kernel
//! ([`super::steady::SteadyKernel`], shaders/steady/) with the error estimate's
//! floor, the tolerance loop (refine and dispatch again) and the fallbacks to the CPU
//! reference.

use super::steady::{GpuTimings, SteadyKernel};
use super::GpuContext;
use crate::adapter::{AdapterSummary, Precision};
use crate::error::{Error, Result};
use crate::model::Tire;
use crate::slip::Slip;
use crate::steady::engine::{validate, Solver};
use crate::steady::patch::{finish, PatchSums};
use crate::steady::{solve_unchecked, Discretization, SteadyResult};
use rayon::prelude::*;

/// The GPU engine (f32 or f64 line marcher, shaders/steady/). A slip point whose lines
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
pub const GPU_F32_FLOOR: f64 = 3e-6;
/// See [`GPU_F32_FLOOR`].
pub const GPU_F64_FLOOR: f64 = 1e-12;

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
