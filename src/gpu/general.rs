//! The general transient (11.49)–(11.51) on the GPU: host side of `shaders/general.wgsl`.
//! One workgroup per case, the lines across its invocations; cases in chunks sized from the
//! adapter's limits with every buffer counted; each chunk one submit of short passes and one
//! readback; a case the shader could not finish (a march or a pass cut short, a non-finite
//! row) runs on the CPU reference instead.

use super::{buffer_entry, GpuContext};
use crate::adapter::Precision;
use crate::error::{Error, Result};
use crate::model::Tire;
use crate::steady::Discretization;
use crate::transient::general::{self, GeneralTrace, History, Row, Start};
use bytemuck::{Pod, Zeroable};

/// The complete shader for a precision: the precision prelude followed by
/// shaders/general.wgsl (written in `real`).
pub fn general_source(p: Precision) -> String {
    use super::compose::{compose, real, GENERAL};
    compose("", &[real(p), GENERAL])
}

/// Uniform parameters; kept in sync with `struct Params` in shaders/general.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq, Eq)]
pub struct GpuGeneralParams {
    /// Lines L.
    pub lines: u32,
    /// Node slots per line.
    pub stride: u32,
    /// Steps per case.
    pub steps: u32,
    /// Cases in the dispatch.
    pub count: u32,
    /// 0 the undeformed tire, 1 the steady state.
    pub start: u32,
    /// 1 when kx ≠ ky.
    pub aniso: u32,
    /// Offset of the lines in the read-only buffer (reals).
    pub lines_at: u32,
    /// Offset of τ in the read-only buffer.
    pub dtau_at: u32,
    /// Offset of the inputs in the read-only buffer.
    pub drive_at: u32,
    /// Offset of the per-case state in the flag buffer (u32).
    pub state_at: u32,
    /// Evaluations per pass.
    pub budget: u32,
    /// The last step a pass marches to (a snapshot's step, or `steps`).
    pub stop: u32,
    /// Offset of each case's (base, target) in the flag buffer (u32): it marches steps
    /// base + 1 ..= target, its inputs and rows at k − base.
    pub step_at: u32,
    /// Padding to 16 bytes.
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
    /// Padding.
    pub pad2: u32,
}

real_twins! {
    /// The tire and the run's tolerances, read once per invocation; `struct Tire` of the
    /// shader (a uniform).
    pub struct GpuTire / GpuTire64 {
        /// Node spacing h, m.
        h: real,
        /// kx, N/m³.
        kx: real,
        /// ky, N/m³.
        ky: real,
        /// μ0.
        mu0: real,
        /// μ1.
        mu1: real,
        /// p0, Pa.
        p0: real,
        /// W_x of (11.147), N.
        wx: real,
        /// W_y, N.
        wy: real,
        /// The patch area A of the lines, m².
        area: real,
        /// F_z, N.
        fz: real,
        /// The Newton tolerance on the force balance, N.
        tol: real,
        /// The step tolerance (a few ulps of the precision).
        step_tol: real,
    }
}

/// Reals per output row (ρx, ρy, Fx, Fy, M_z^D, adhesion area, iterations, best residual).
pub(super) const ROW: usize = 8;
/// Invocations per workgroup (`WG` in the shader).
pub(super) const WG: usize = 64;
/// Loop iterations one invocation may do in a pass: llvmpipe counts the iterations of every
/// loop of an invocation against one limit of 65 535 and ends every loop beyond it (the
/// shader's inner loops are unrolled; what is left is a node loop per line and evaluation).
/// Half the limit, counted as the host does: at 60 000 one case of the tests (f64, with
/// snapshots) came out 2 % off the CPU with no loop seen to end early — a cut the shader
/// could not detect (it checks how every loop of every invocation ended, and at 58 000 and
/// below the case is exact) — so the budget keeps a factor of two from the limit.
pub(super) const WORK_PER_PASS: usize = 30_000;
/// The most device memory one chunk may take, bytes (the field of every case, the inputs
/// and the rows), whatever the binding limits allow.
const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// What one case takes in each buffer, bytes, and the shared part of the read-only one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseBytes {
    /// Inputs in the read-only buffer.
    pub drive: u64,
    /// The field: e at every node, two copies.
    pub field: u64,
    /// Sliding flags, two copies, 4 u32 of state and the (base, target) pair.
    pub flags: u64,
    /// Rows and 4 reals of state.
    pub out: u64,
    /// The lines and τ (once per dispatch).
    pub shared: u64,
}

impl CaseBytes {
    /// The bytes of a case with `lines` lines of `stride` node slots, `steps` steps, reals
    /// of `real` bytes.
    pub fn new(lines: usize, stride: usize, steps: usize, real: usize) -> CaseBytes {
        let (nodes, rows) = ((lines * stride) as u64, steps as u64 + 1);
        let r = real as u64;
        CaseBytes {
            drive: rows * 3 * r,
            field: 2 * nodes * 2 * r,
            flags: 2 * nodes * 4 + 24,
            out: (4 + rows * ROW as u64) * r,
            shared: (8 * lines as u64 + nodes) * r,
        }
    }

    /// Cases per dispatch within the binding and buffer limits of every buffer and
    /// [`MAX_CHUNK_BYTES`] in all (0 when one case alone does not fit).
    pub fn chunk(&self, limits: &wgpu::Limits) -> usize {
        let max = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let ro = max.saturating_sub(self.shared) / self.drive.max(1);
        let per = [self.field, self.flags, self.out]
            .iter()
            .map(|&b| max / b.max(1))
            .min()
            .unwrap_or(0);
        let total = MAX_CHUNK_BYTES.saturating_sub(self.shared)
            / (self.drive + self.field + self.flags + 2 * self.out).max(1);
        ro.min(per).min(total).min(65_535) as usize
    }
}

/// The general transient kernel.
pub struct GeneralKernel {
    pub(super) ctx: GpuContext,
    pub(super) precision: Precision,
    pub(super) pipeline: wgpu::ComputePipeline,
    pub(super) layout: wgpu::BindGroupLayout,
    pub(super) params: wgpu::Buffer,
    pub(super) tire: wgpu::Buffer,
    /// Time of the last batch's dispatches (submit and wait), s.
    pub dispatch_seconds: f64,
    /// Cases of the last batch that ran on the CPU instead.
    pub fallbacks: usize,
}

impl std::fmt::Debug for GeneralKernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GeneralKernel")
            .field("ctx", &self.ctx)
            .field("precision", &self.precision)
            .finish()
    }
}

pub(super) fn pack(v: &[f64], p: Precision) -> Vec<u8> {
    match p {
        Precision::F32 => {
            let f: Vec<f32> = v.iter().map(|&x| x as f32).collect();
            bytemuck::cast_slice(&f).to_vec()
        }
        Precision::F64 => bytemuck::cast_slice(v).to_vec(),
    }
}

pub(super) fn unpack(b: &[u8], p: Precision) -> Vec<f64> {
    match p {
        Precision::F32 => bytemuck::pod_collect_to_vec::<u8, f32>(b)
            .into_iter()
            .map(f64::from)
            .collect(),
        Precision::F64 => bytemuck::pod_collect_to_vec::<u8, f64>(b),
    }
}

impl GeneralKernel {
    /// Builds the pipeline on `ctx` (f64 needs a context opened with SHADER_F64).
    pub fn new(ctx: GpuContext, precision: Precision) -> Result<GeneralKernel> {
        use std::mem::size_of;
        use wgpu::BufferBindingType as T;
        if precision == Precision::F64 && !ctx.f64 {
            return Err(Error::Gpu(
                "the f64 general kernel needs a device opened with SHADER_F64".into(),
            ));
        }
        let r = real_bytes(precision);
        let tire_bytes = match precision {
            Precision::F32 => size_of::<GpuTire>(),
            Precision::F64 => size_of::<GpuTire64>(),
        };
        let (pipeline, layout) = ctx.compute_pipeline(
            "general",
            precision == Precision::F64,
            &general_source(precision),
            &[
                buffer_entry(0, T::Uniform, size_of::<GpuGeneralParams>(), false),
                buffer_entry(1, T::Storage { read_only: true }, r, false),
                buffer_entry(2, T::Storage { read_only: false }, 2 * r, false),
                buffer_entry(3, T::Storage { read_only: false }, 4, false),
                buffer_entry(4, T::Storage { read_only: false }, r, false),
                buffer_entry(5, T::Uniform, tire_bytes, false),
            ],
        )?;
        let params = ctx.uniform_buffer("general params", size_of::<GpuGeneralParams>());
        let tire = ctx.uniform_buffer("general tire", tire_bytes);
        Ok(GeneralKernel {
            ctx,
            precision,
            pipeline,
            layout,
            params,
            tire,
            dispatch_seconds: 0.0,
            fallbacks: 0,
        })
    }

    /// The adapter and precision, in words.
    pub fn device(&self) -> String {
        let a = &self.ctx.adapter;
        let p = match self.precision {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        };
        format!("{} ({}, {}, {p})", a.name, a.backend, a.device_type)
    }

    /// Passes over the `n` cases of `bind` in groups until none is left unfinished (`short(c,
    /// state)`: case c's 4 u32 of state still short of its last step; a flagged case is done): the
    /// first group as many as a typical run of `steps` steps needs (about six evaluations a
    /// step of the pass's `budget`), then halving. Every pass advances every unfinished case by
    /// a step at least, so `steps` + 1 passes always suffice. `bufs` are the flag buffer,
    /// whose state starts at `state_at` bytes, and its staging copy. Returns the states and
    /// the seconds waited.
    pub(super) fn passes(
        &self,
        bind: &wgpu::BindGroup,
        n: usize,
        [flags, staging]: [&wgpu::Buffer; 2],
        state_at: u64,
        (steps, budget): (usize, u32),
        short: impl Fn(usize, &[u32]) -> bool,
    ) -> Result<(Vec<u32>, f64)> {
        let (gx, gy) = self.ctx.workgroup_grid(n);
        let mut group = steps.div_ceil((budget as usize / 6).max(1)) + 1;
        let state_bytes = 16 * n as u64;
        let (mut passes, mut waited) = (0, 0.0);
        loop {
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("general"),
                });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("general"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, bind, &[]);
                for _ in 0..group {
                    pass.dispatch_workgroups(gx, gy, 1);
                }
            }
            passes += group;
            enc.copy_buffer_to_buffer(flags, state_at, staging, 0, state_bytes);
            let mut data: Vec<u32> = Vec::with_capacity(4 * n);
            let (wait, _) = self
                .ctx
                .submit_and_read(enc, staging, state_bytes, &mut data)?;
            waited += wait;
            let left = data
                .chunks(4)
                .enumerate()
                .filter(|(c, s)| short(*c, s) && s[3] & 2 == 0)
                .count();
            if left == 0 || passes > steps {
                return Ok((data, waited));
            }
            group = group.div_ceil(2).max(1);
        }
    }

    /// The bind group of the kernel's uniforms and the four storage buffers: the inputs
    /// (read-only), the field, the flags and state, the rows.
    pub(super) fn bind_group(
        &self,
        ro: &wgpu::Buffer,
        field: &wgpu::Buffer,
        flags: &wgpu::Buffer,
        out: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        fn entry(binding: u32, buffer: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
            wgpu::BindGroupEntry {
                binding,
                resource: buffer.as_entire_binding(),
            }
        }
        self.ctx
            .device
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("general"),
                layout: &self.layout,
                entries: &[
                    entry(0, &self.params),
                    entry(1, ro),
                    entry(2, field),
                    entry(3, flags),
                    entry(4, out),
                    entry(5, &self.tire),
                ],
            })
    }

    /// Writes `tire` (on the grid `lay`) into the tire uniform; returns the shared part of
    /// the read-only buffer: the lines, then τ.
    pub(super) fn upload(&self, tire: &Tire, lay: &general::Layout) -> Vec<f64> {
        let h = lay.h;
        let fz = tire.fz();
        let eps = match self.precision {
            Precision::F32 => f64::from(f32::EPSILON),
            Precision::F64 => f64::EPSILON,
        };
        let gpu_tire = GpuTire64 {
            h,
            kx: tire.kx,
            ky: tire.ky,
            mu0: tire.mu0,
            mu1: tire.mu1(),
            p0: tire.p0,
            wx: tire.wx,
            wy: tire.wy,
            area: lay.area,
            fz,
            tol: 1e-11 * fz,
            step_tol: (4.0 * eps).max(1e-15),
        };
        // The record is twelve reals (checked against the shader's `Tire` by the layout
        // test), packed as the read-only buffer is.
        let tire_bytes = pack(bytemuck::cast_slice(&[gpu_tire]), self.precision);
        self.ctx.queue.write_buffer(&self.tire, 0, &tire_bytes);
        let mut shared = Vec::with_capacity(8 * lay.lines.len() + lay.dtau.len());
        for l in &lay.lines {
            shared.extend_from_slice(&[l[0], l[1], l[2], l[3], l[4], 0.0, 0.0, 0.0]);
        }
        shared.extend_from_slice(&lay.dtau);
        shared
    }

    /// Every history of `hists` on the lines of `disc`, each run as `span` says (the CPU's
    /// grid and checks: [`general::general`]; the field of every case at the snapshot
    /// distances, each at the nearest step); traces in the order of `hists`.
    pub fn run(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        hists: &[History],
        span: general::Span<'_>,
    ) -> Result<Vec<GeneralTrace>> {
        for hist in hists {
            general::prepare(tire, disc, hist, span)?;
        }
        let general::Span {
            distance,
            cells,
            start,
            snapshots,
            ..
        } = span;
        let lay = general::layout(tire, disc, cells);
        let h = lay.h;
        let steps = crate::transient::single::grid_steps(distance, h);
        let (nl, stride) = (lay.lines.len(), lay.stride);
        let bytes = CaseBytes::new(nl, stride, steps, real_bytes(self.precision));
        let chunk = bytes.chunk(&self.ctx.limits);
        if chunk == 0 {
            return Err(Error::GpuUnsupported {
                name: "lines x cells x steps of one case",
                value: nl * stride * (steps + 1),
                allowed: "a case whose field and trace fit the adapter's storage buffer limit \
                          (fewer --cells or panels, a shorter --distance, or --engine cpu)",
            });
        }
        let shared = self.upload(tire, &lay);
        let drives: Vec<Vec<[f64; 3]>> = hists
            .iter()
            .map(|hh| general::drive(hh, distance, h))
            .collect();
        self.dispatch_seconds = 0.0;
        self.fallbacks = 0;
        let mut out = Vec::with_capacity(hists.len());
        for (ci, part) in drives.chunks(chunk).enumerate() {
            let params = GpuGeneralParams {
                lines: nl as u32,
                stride: stride as u32,
                steps: steps as u32,
                count: part.len() as u32,
                start: u32::from(start == Start::Steady),
                aniso: u32::from(tire.kx != tire.ky),
                lines_at: 0,
                dtau_at: (8 * nl) as u32,
                drive_at: shared.len() as u32,
                state_at: (part.len() * 2 * nl * stride) as u32,
                // An evaluation: a node loop per line of the invocation, the reduction.
                budget: (WORK_PER_PASS / (nl.div_ceil(WG) * (stride + 1) + 8)) as u32,
                stop: steps as u32,
                step_at: (part.len() * (2 * nl * stride + 4)) as u32,
                pad0: 0,
                pad1: 0,
                pad2: 0,
            };
            // The steps whose field is kept (the CPU's nearest step to each distance).
            let snap_steps = general::snapshot_steps(snapshots, h, steps);
            let (rows, state, fields) = self.dispatch(&params, &shared, part, &snap_steps)?;
            for (c, st) in state.chunks(4).enumerate() {
                let k0 = ci * chunk + c;
                let r = &rows[c * (steps + 1) * ROW..(c + 1) * (steps + 1) * ROW];
                let finished = st[1] as usize == steps && st[3] == 1;
                if !finished || r.iter().any(|v| !v.is_finite()) {
                    self.fallbacks += 1;
                    out.push(general::general(tire, disc, &hists[k0], span)?);
                    continue;
                }
                let rows: Vec<Row> = r
                    .chunks(ROW)
                    .map(|v| Row {
                        rho: [v[0], v[1]],
                        f: [v[2], v[3]],
                        mz_d: v[4],
                        adhesion: v[5],
                        iterations: v[6] as u32,
                        residual: v[7],
                    })
                    .collect();
                let mut tr = general::assemble(tire, &hists[k0], h, &rows, st[2] as usize);
                for (&k, f) in snap_steps.iter().zip(&fields) {
                    let n = nl * stride;
                    let e: Vec<[f64; 2]> = f.0[c * 2 * n..(c + 1) * 2 * n]
                        .chunks(2)
                        .map(|v| [v[0], v[1]])
                        .collect();
                    let sliding: Vec<bool> = f.1[c * n..(c + 1) * n]
                        .iter()
                        .map(|&v| v & 1 != 0)
                        .collect();
                    tr.snapshots
                        .push(general::snapshot(tire, &lay, k as f64 * h, &e, &sliding));
                }
                out.push(tr);
            }
        }
        Ok(out)
    }

    /// One chunk: uploads, passes until every case is done (each pass a bounded amount of
    /// work; the per-case state read back after each group of passes), stopping at each
    /// snapshot step to read the field, one readback of the rows. Returns the rows (reals,
    /// case-major), the 4 u32 of state of each case (parity, completed steps, unbalanced steps,
    /// flags), and at each snapshot step the field (e as reals, node-major per case) and
    /// the sliding flags.
    #[allow(clippy::type_complexity, reason = "rows, states and fields")]
    fn dispatch(
        &mut self,
        params: &GpuGeneralParams,
        shared: &[f64],
        drives: &[Vec<[f64; 3]>],
        snap_steps: &[usize],
    ) -> Result<(Vec<f64>, Vec<u32>, Vec<(Vec<f64>, Vec<u32>)>)> {
        use wgpu::BufferUsages as U;
        let dev = &self.ctx.device;
        let q = &self.ctx.queue;
        let p = self.precision;
        let r = real_bytes(p) as u64;
        let n = drives.len() as u64;
        let steps = params.steps as usize;
        let nodes = u64::from(params.lines) * u64::from(params.stride);
        let mut ro = shared.to_vec();
        for d in drives {
            ro.extend(d.iter().flatten());
        }
        let mk = |label: &str, size: u64, usage| self.ctx.buffer(label, size, usage);
        let ro_bytes = pack(&ro, p);
        let ro_buf = mk(
            "general inputs",
            ro_bytes.len() as u64,
            U::STORAGE | U::COPY_DST,
        );
        // (wgpu zero-initializes new buffers: every case starts unstarted.)
        let field = mk(
            "general field",
            n * 2 * nodes * 2 * r,
            U::STORAGE | U::COPY_SRC,
        );
        let state_at = n * 2 * nodes * 4;
        let state_bytes = 4 * n * 4;
        let flags = mk(
            "general flags",
            state_at + state_bytes + 8 * n,
            U::STORAGE | U::COPY_SRC | U::COPY_DST,
        );
        // Every case marches steps 1 ..= steps, its inputs and rows from 0.
        let span: Vec<u32> = (0..n).flat_map(|_| [0, params.steps]).collect();
        q.write_buffer(&flags, state_at + state_bytes, bytemuck::cast_slice(&span));
        let rows_bytes = n * (steps as u64 + 1) * ROW as u64 * r;
        let out = mk(
            "general rows",
            4 * n * r + rows_bytes,
            U::STORAGE | U::COPY_SRC,
        );
        let staging_state = mk("general state", state_bytes, U::MAP_READ | U::COPY_DST);
        let staging = mk("general staging", rows_bytes, U::MAP_READ | U::COPY_DST);
        q.write_buffer(&ro_buf, 0, &ro_bytes);
        let bind = self.bind_group(&ro_buf, &field, &flags, &out);
        let mut stops: Vec<usize> = snap_steps.to_vec();
        stops.push(steps);
        stops.sort_unstable();
        stops.dedup();
        let mut fields = vec![(Vec::new(), Vec::new()); snap_steps.len()];
        let mut state = Vec::new();
        let mut done = 0;
        let node_bytes = nodes * 2 * r;
        for &stop in &stops {
            let mut pp = *params;
            pp.stop = stop as u32;
            q.write_buffer(&self.params, 0, bytemuck::bytes_of(&pp));
            let wanted = |_: usize, s: &[u32]| (s[1] as usize) < stop;
            let (data, wait) = self.passes(
                &bind,
                drives.len(),
                [&flags, &staging_state],
                state_at,
                (stop - done, params.budget),
                wanted,
            )?;
            self.dispatch_seconds += wait;
            state = data;
            done = stop;
            // The field after `stop` steps is copy stop mod 2 of each case: e then the
            // flags of every case into one staging buffer, one readback for every snapshot
            // at this step.
            if snap_steps.contains(&stop) {
                let copy = (stop % 2) as u64;
                let flag_bytes = nodes * 4;
                let sb = mk(
                    "general snapshot",
                    n * (node_bytes + flag_bytes),
                    U::MAP_READ | U::COPY_DST,
                );
                let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("general snapshot"),
                });
                for c in 0..n {
                    let at = (c * 2 + copy) * nodes;
                    enc.copy_buffer_to_buffer(&field, at * 2 * r, &sb, c * node_bytes, node_bytes);
                    enc.copy_buffer_to_buffer(
                        &flags,
                        at * 4,
                        &sb,
                        n * node_bytes + c * flag_bytes,
                        flag_bytes,
                    );
                }
                let mut raw: Vec<u8> = Vec::new();
                self.ctx
                    .submit_and_read(enc, &sb, n * (node_bytes + flag_bytes), &mut raw)?;
                let (e, sl) = raw.split_at((n * node_bytes) as usize);
                let snap = (unpack(e, p), bytemuck::pod_collect_to_vec::<u8, u32>(sl));
                for (f, _) in fields
                    .iter_mut()
                    .zip(snap_steps)
                    .filter(|(_, &k)| k == stop)
                {
                    *f = snap.clone();
                }
            }
        }
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("general rows"),
        });
        enc.copy_buffer_to_buffer(&out, 4 * n * r, &staging, 0, rows_bytes);
        let mut data: Vec<u8> = Vec::with_capacity(rows_bytes as usize);
        let (wait, _) = self
            .ctx
            .submit_and_read(enc, &staging, rows_bytes, &mut data)?;
        self.dispatch_seconds += wait;
        Ok((unpack(&data, p), state, fields))
    }
}

pub(super) fn real_bytes(p: Precision) -> usize {
    match p {
        Precision::F32 => 4,
        Precision::F64 => 8,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chunk keeps every buffer within the binding limit and the whole within
    /// MAX_CHUNK_BYTES; a case that cannot fit at all gives 0.
    #[test]
    fn chunks_fit_every_buffer() {
        let limits = crate::gpu::test_limits();
        // The default grid: 48 lines of 201 slots, 2000 steps, f32.
        let b = CaseBytes::new(48, 201, 2000, 4);
        let n = b.chunk(&limits) as u64;
        assert!(n > 0);
        for per in [b.drive, b.field, b.flags, b.out] {
            assert!(n * per <= 128 << 20, "{n} x {per}");
        }
        assert!(b.shared + n * b.drive <= 128 << 20);
        assert!(n * (b.drive + b.field + b.flags + 2 * b.out) <= MAX_CHUNK_BYTES);
        // The field is the largest: 48 × 201 × 2 copies × 8 B = 154 kB a case.
        assert_eq!(n, (128u64 << 20) / b.field);
        let huge = CaseBytes::new(4800, 100_001, 10, 8);
        assert_eq!(huge.chunk(&limits), 0);
    }
}
