//! The full-patch transient model on the GPU: host side of `shaders/transient.wgsl`.
//! One workgroup per case; cases in chunks within the storage binding limit; one submit and
//! one readback per chunk; the pipeline built once.

use super::{buffer_entry, GpuContext};
use crate::error::{Error, Result};
use crate::model::Tire;
use crate::transient::full_patch::check_assumptions;
use crate::transient::{Direction, Input, Model, Trace};
use bytemuck::{Pod, Zeroable};

/// Most cells the shader's workgroup arrays hold.
pub const MAX_CELLS: usize = super::codes::MAX_CELLS as usize;

/// The complete transient shader: the shared codes followed by shaders/transient.wgsl.
pub fn transient_source() -> String {
    use super::compose::{compose, TRANSIENT};
    compose(&super::codes::wgsl_prelude(0), &[TRANSIENT])
}

/// Uniform parameters; kept in sync with `struct Params` in shaders/transient.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct GpuTransientParams {
    /// Cells N (nodes 0..=N).
    pub cells: u32,
    /// Steps per case.
    pub steps: u32,
    /// Cases in the dispatch.
    pub count: u32,
    /// Padding.
    pub _pad0: u32,
    /// a, m.
    pub a: f32,
    /// 2b, m.
    pub two_b: f32,
    /// k along the direction, N/m³.
    pub k: f32,
    /// w along the direction, N/m.
    pub w: f32,
    /// μ p0, Pa.
    pub mu_p0: f32,
    /// Cell width = Δs, m.
    pub dx: f32,
    /// Padding.
    pub _pad1: f32,
    /// Padding.
    pub _pad2: f32,
}

/// One case; kept in sync with `struct Case`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct GpuCase {
    /// 0 step, 1 sine.
    pub kind: u32,
    /// Padding.
    pub _pad0: u32,
    /// Padding.
    pub _pad1: u32,
    /// Padding.
    pub _pad2: u32,
    /// Step height or sine amplitude.
    pub value: f32,
    /// Sine wavelength, m.
    pub wavelength: f32,
    /// Sine offset.
    pub offset: f32,
    /// Padding.
    pub _pad3: f32,
}

/// The steps of one pass; kept in sync with `struct Chunk` (a dynamic-offset uniform).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct GpuChunk {
    /// First step of the pass (1 initializes the state).
    pub step0: u32,
    /// Steps in the pass.
    pub nsteps: u32,
    /// Padding.
    pub _pad0: u32,
    /// Padding.
    pub _pad1: u32,
}

/// Steps per pass: short passes, because some drivers stop long-running invocations.
pub const STEPS_PER_PASS: usize = 24;

/// The full-patch kernel.
pub struct TransientKernel {
    ctx: GpuContext,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    /// Time of the last batch's dispatch (submit and wait), s.
    pub dispatch_seconds: f64,
    /// Cases of the last batch that the driver cut short and that ran on the CPU instead.
    pub fallbacks: usize,
    /// Evaluations of the patch force F(ρ) per step, the mean over the last full-patch batch's
    /// GPU cases (the Illinois iteration stops once the root is resolved in f32).
    pub evaluations_per_step: f64,
    /// The precision of the general transient's kernel.
    precision: super::steady::Precision,
    /// The general transient's kernel, built on first use.
    general: Option<super::general::GeneralKernel>,
}

impl std::fmt::Debug for TransientKernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TransientKernel")
            .field("ctx", &self.ctx)
            .finish()
    }
}

impl TransientKernel {
    /// Builds the pipeline on `ctx`.
    pub fn new(ctx: GpuContext) -> Result<TransientKernel> {
        use std::mem::size_of;
        use wgpu::BufferBindingType as T;
        let (pipeline, layout) = ctx.compute_pipeline(
            "transient",
            false,
            &transient_source(),
            &[
                buffer_entry(0, T::Uniform, size_of::<GpuTransientParams>(), false),
                buffer_entry(
                    1,
                    T::Storage { read_only: true },
                    size_of::<GpuCase>(),
                    false,
                ),
                buffer_entry(2, T::Storage { read_only: false }, 8, false),
                buffer_entry(3, T::Uniform, size_of::<GpuChunk>(), true),
                buffer_entry(4, T::Storage { read_only: false }, 4, false),
            ],
        )?;
        let params = ctx.uniform_buffer("transient params", size_of::<GpuTransientParams>());
        Ok(TransientKernel {
            ctx,
            pipeline,
            layout,
            params,
            dispatch_seconds: 0.0,
            fallbacks: 0,
            evaluations_per_step: 0.0,
            precision: super::steady::Precision::F32,
            general: None,
        })
    }

    /// Sets the precision of the general transient's kernel (f64 needs a context opened
    /// with SHADER_F64; the full-patch kernel is f32).
    pub fn with_general_precision(mut self, p: super::steady::Precision) -> TransientKernel {
        self.precision = p;
        self.general = None;
        self
    }

    fn dispatch(
        &mut self,
        params: &GpuTransientParams,
        cases: &[GpuCase],
        per_case: usize,
    ) -> Result<Vec<[f32; 2]>> {
        let dev = &self.ctx.device;
        let q = &self.ctx.queue;
        let n = cases.len();
        let bytes = (n * per_case) as u64;
        let input = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("transient cases"),
            size: std::mem::size_of_val(cases) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let output = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("transient out"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("transient staging"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        q.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
        q.write_buffer(&input, 0, bytemuck::cast_slice(cases));
        // One pass per STEPS_PER_PASS steps; the state between passes lives in `state`.
        let steps = params.steps as usize;
        let passes = steps.div_ceil(STEPS_PER_PASS).max(1);
        let align = (self.ctx.limits.min_uniform_buffer_offset_alignment as usize).max(16);
        let mut chunk_bytes = vec![0u8; passes * align];
        for p in 0..passes {
            let c = GpuChunk {
                step0: (1 + p * STEPS_PER_PASS) as u32,
                nsteps: STEPS_PER_PASS as u32,
                _pad0: 0,
                _pad1: 0,
            };
            chunk_bytes[p * align..p * align + 16].copy_from_slice(bytemuck::bytes_of(&c));
        }
        let chunks = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("transient passes"),
            size: chunk_bytes.len() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        q.write_buffer(&chunks, 0, &chunk_bytes);
        let state = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("transient state"),
            size: (n * (params.cells as usize + 4) * 4) as u64,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("transient"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: input.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: output.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &chunks,
                        offset: 0,
                        size: wgpu::BufferSize::new(16),
                    }),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: state.as_entire_binding(),
                },
            ],
        });
        let (gx, gy) = self.ctx.workgroup_grid(n);
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("transient"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("transient"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            for p in 0..passes {
                pass.set_bind_group(0, &bind, &[(p * align) as u32]);
                pass.dispatch_workgroups(gx, gy, 1);
            }
        }
        enc.copy_buffer_to_buffer(&output, 0, &staging, 0, bytes);
        let mut data: Vec<[f32; 2]> = Vec::with_capacity(n * per_case / 8);
        let (wait, _) = self.ctx.submit_and_read(enc, &staging, bytes, &mut data)?;
        self.dispatch_seconds += wait;
        if let Some(v) = data
            .iter()
            .find(|v| !(v[0].is_finite() && v[1].is_finite()))
        {
            return Err(Error::Gpu(format!("non-finite transient result {v:?}")));
        }
        Ok(data)
    }
}

/// Cases per dispatch: as many as keep every storage buffer within the adapter's binding
/// and buffer size limits (0 when one case alone does not fit); at most 65 535.
pub fn chunk_cases(limits: &wgpu::Limits, out_per_case: usize, state_per_case: usize) -> usize {
    let max = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size) as usize;
    (max / out_per_case.max(state_per_case).max(1)).min(65_535)
}

impl crate::transient::Engine for TransientKernel {
    fn name(&self) -> &'static str {
        "gpu"
    }
    fn device(&self) -> String {
        let a = &self.ctx.adapter;
        let p = match self.precision {
            super::steady::Precision::F32 => "f32",
            super::steady::Precision::F64 => "f32; the general transient f64",
        };
        format!("{} ({}, {}, {p})", a.name, a.backend, a.device_type)
    }
    /// Every case (step or sine inputs) of the full-patch model in GPU dispatches; the same
    /// grid as [`crate::transient::full_patch::full_patch`] (Δs = 2a/cells).
    fn full_patch_batch(
        &mut self,
        tire: &Tire,
        dir: Direction,
        inputs: &[Input],
        distance: f64,
        cells: usize,
    ) -> Result<Vec<Trace>> {
        check_assumptions(tire)?;
        if !(8..=MAX_CELLS).contains(&cells) {
            return Err(Error::GpuUnsupported {
                name: "cells",
                value: cells,
                allowed: "8 to 1024",
            });
        }
        let dx = 2.0 * tire.a / cells as f64;
        // Ranges, the distance and the aliasing limit of every case (check validates).
        for i in inputs {
            crate::transient::single::check(i, distance, dx)?;
        }
        let steps = crate::transient::single::grid_steps(distance, dx);
        let (k, w) = match dir {
            Direction::X => (tire.kx, tire.wx),
            Direction::Y => (tire.ky, tire.wy),
        };
        let mut gcases = Vec::with_capacity(inputs.len());
        for inp in inputs {
            gcases.push(match *inp {
                Input::Step { sigma } => GpuCase {
                    kind: 0,
                    value: sigma as f32,
                    ..Zeroable::zeroed()
                },
                Input::Sine {
                    amplitude,
                    wavelength,
                    offset,
                } => GpuCase {
                    kind: 1,
                    value: amplitude as f32,
                    wavelength: wavelength as f32,
                    offset: offset as f32,
                    ..Zeroable::zeroed()
                },
                Input::Table { .. } => {
                    return Err(Error::GpuUnsupported {
                        name: "table inputs",
                        value: 1,
                        allowed: "step and sine inputs (run tables on the CPU)",
                    })
                }
            });
        }
        // The trace's rows and one row of the run's evaluation count.
        let per_case = (steps + 2) * 8;
        // Every storage buffer of a dispatch must fit the binding limit (and the buffer
        // size limit): the output rows, and the persistent state of each case's cells.
        let chunk = chunk_cases(&self.ctx.limits, per_case, (cells + 4) * 4);
        if chunk == 0 {
            return Err(Error::GpuUnsupported {
                name: "steps per case",
                value: steps,
                allowed: "a trace of one case that fits the adapter's storage buffer limit (shorten --distance or use fewer --cells)",
            });
        }
        let mut out = Vec::with_capacity(inputs.len());
        self.dispatch_seconds = 0.0;
        self.fallbacks = 0;
        let (mut evals_sum, mut gpu_cases) = (0.0, 0usize);
        for part in gcases.chunks(chunk) {
            let params = GpuTransientParams {
                cells: cells as u32,
                steps: steps as u32,
                count: part.len() as u32,
                _pad0: 0,
                a: tire.a as f32,
                two_b: (2.0 * tire.b) as f32,
                k: k as f32,
                w: w as f32,
                mu_p0: (tire.mu1() * tire.p0) as f32,
                dx: dx as f32,
                _pad1: 0.0,
                _pad2: 0.0,
            };
            let raw = self.dispatch(&params, part, per_case)?;
            for c in 0..part.len() {
                let at = c * (steps + 2);
                let mut rows = raw[at..at + steps + 1].to_vec();
                let evals = f64::from(raw[at + steps + 1][0]);
                // outs[base].y holds the number of steps completed (F(0) = 0 itself).
                if rows[0][1] as usize != steps {
                    self.fallbacks += 1;
                    out.push(crate::transient::full_patch::full_patch(
                        tire,
                        dir,
                        &inputs[out.len()],
                        distance,
                        cells,
                    )?);
                    continue;
                }
                rows[0][1] = 0.0;
                evals_sum += evals / steps.max(1) as f64;
                gpu_cases += 1;
                let i = dir.index();
                let pack = |v: f64| {
                    let mut r = [0.0; 2];
                    r[i] = v;
                    r
                };
                let s = (0..=steps).map(|n| n as f64 * dx).collect();
                let rho = rows.iter().map(|v| pack(f64::from(v[0]))).collect();
                let f: Vec<[f64; 2]> = rows.iter().map(|v| pack(f64::from(v[1]))).collect();
                let q = f.iter().map(|v| [v[0] / tire.wx, v[1] / tire.wy]).collect();
                out.push(Trace {
                    model: Model::FullPatch,
                    s,
                    rho,
                    f,
                    q,
                });
            }
        }
        self.evaluations_per_step = evals_sum / gpu_cases.max(1) as f64;
        Ok(out)
    }
    /// The general transient in GPU batches ([`super::general::GeneralKernel`]).
    fn general_batch(
        &mut self,
        tire: &Tire,
        disc: &crate::steady::Discretization,
        hists: &[crate::transient::general::History],
        span: crate::transient::general::Span<'_>,
    ) -> Result<Vec<crate::transient::general::GeneralTrace>> {
        let kernel = match &mut self.general {
            Some(k) => k,
            None => self.general.insert(super::general::GeneralKernel::new(
                self.ctx.clone(),
                self.precision,
            )?),
        };
        let out = kernel.run(tire, disc, hists, span)?;
        self.dispatch_seconds = kernel.dispatch_seconds;
        self.fallbacks = kernel.fallbacks;
        Ok(out)
    }
    fn fallbacks(&self) -> usize {
        self.fallbacks
    }
}

/// Opens a transient kernel on the best adapter (software ones if `allow_software`), its
/// general transient in `precision` (f64: an adapter with SHADER_F64).
pub fn open(allow_software: bool, precision: super::steady::Precision) -> Result<TransientKernel> {
    let f64 = precision == super::steady::Precision::F64;
    Ok(
        TransientKernel::new(GpuContext::open(allow_software, f64)?)?
            .with_general_precision(precision),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The batch of the hardening issue: 33 000 cases × 1024 cells on an adapter with a
    /// 128 MiB storage binding limit. The output rows of a case are small; its persistent
    /// state (cells + 3 floats) is what overflowed the binding when only the rows were
    /// counted.
    #[test]
    fn chunks_fit_every_buffer() {
        let limits = crate::gpu::test_limits();
        let cells = 1024;
        let steps = 100; // a short run: 101 rows of 8 bytes per case
        let (out, state) = ((steps + 1) * 8, (cells + 3) * 4);
        let chunk = chunk_cases(&limits, out, state);
        assert!(
            chunk * state <= 128 << 20 && chunk * out <= 128 << 20,
            "{chunk}"
        );
        assert!(chunk > 30_000 && chunk < 33_000, "{chunk}");
        // (The old sizing counted the rows only: 128 MiB / 808 B would have put all 33 000
        // cases, 135 MB of state, in one dispatch.)
        // A case that cannot fit at all gives 0 (refused with a message by the caller).
        assert_eq!(chunk_cases(&limits, 200 << 20, state), 0);
    }

    #[test]
    fn errors_carry_their_cause() {
        #[derive(Debug)]
        struct Outer(std::io::Error);
        impl std::fmt::Display for Outer {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "Tried to wait using a submission index")
            }
        }
        impl std::error::Error for Outer {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.0)
            }
        }
        let e = Outer(std::io::Error::other(
            "binding size 135 MB exceeds the limit 128 MiB",
        ));
        let s = super::super::error_chain(&e);
        assert!(
            s.contains("submission index") && s.contains("exceeds the limit"),
            "{s}"
        );
    }
}
