//! N independent tires' general transients stepped together on the GPU
//! ([`GpuGeneralBatch`]): the states stay on the device between calls, each call one round
//! of passes of `shaders/general.wgsl` per [`ROUND_CELLS`] cells (one dispatch group for a
//! simulator's usual step), every tire advancing its own cells by the rule of
//! [`crate::transient::general::GeneralState::step`].

use super::general::WORK_PER_PASS;
use super::general::{pack, real_bytes, unpack, GeneralKernel, GpuGeneralParams, ROW, WG};
use crate::error::{Error, Result};
use crate::model::Tire;
use crate::steady::Discretization;
use crate::transient::general::{
    self, check_grid, check_input, check_lengths, check_step_on, of_tire, output_of, plan_step,
    GeneralOutput, Row, Start,
};

/// Most cells one round of passes advances a tire; a call that rolls more runs rounds.
pub const ROUND_CELLS: usize = 64;

/// One dispatch's tires and their buffers on the device.
struct Chunk {
    /// The tires' indices.
    range: std::ops::Range<usize>,
    ro: wgpu::Buffer,
    /// The field, held for the bind group.
    _field: wgpu::Buffer,
    flags: wgpu::Buffer,
    out: wgpu::Buffer,
    staging_state: wgpu::Buffer,
    staging_rows: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

/// N tires' general transients stepped together on the GPU: the same tire and grid, each
/// its own inputs and rolling distance. Outputs agree with N [`GeneralState`](crate::transient::general::GeneralState)s stepped on
/// the CPU to the kernel's bars (f64: the rounding of the sums; f32: ~1e-4·F_z).
pub struct GpuGeneralBatch {
    kernel: GeneralKernel,
    tire: Tire,
    h: f64,
    nodes: usize,
    params: GpuGeneralParams,
    shared: Vec<f64>,
    chunks: Vec<Chunk>,
    k: Vec<usize>,
    ahead: Vec<f64>,
    held: Vec<[f64; 3]>,
    last: Vec<GeneralOutput>,
    /// Set when a call failed midway: the device's states are no longer the host's.
    broken: bool,
}

impl std::fmt::Debug for GpuGeneralBatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuGeneralBatch")
            .field("tires", &self.k.len())
            .field("kernel", &self.kernel)
            .finish()
    }
}

impl GpuGeneralBatch {
    /// `firsts.len()` tires of `tire` on the lines of `disc` and `cells` cells from `start`,
    /// tire i at s = 0 with the first input `firsts[i]` (checked as
    /// [`GeneralState::new`](crate::transient::general::GeneralState::new) checks it; a refusal names the tire).
    pub fn new(
        kernel: GeneralKernel,
        tire: &Tire,
        disc: &Discretization,
        cells: usize,
        start: Start,
        firsts: &[[f64; 3]],
    ) -> Result<GpuGeneralBatch> {
        if firsts.is_empty() {
            return Err(Error::InvalidInput {
                name: "tires".into(),
                value: 0.0,
                allowed: "at least one tire",
            });
        }
        // The tire, grid and first inputs checked as the CPU batch checks them.
        check_grid(tire, disc, cells)?;
        for (i, &f) in firsts.iter().enumerate() {
            check_input(tire, f).map_err(|e| of_tire(i, e))?;
        }
        let lay = general::layout(tire, disc, cells);
        let (nl, stride) = (lay.lines.len(), lay.stride);
        let shared = kernel.upload(tire, &lay);
        let r = real_bytes(kernel.precision);
        let bytes = super::general::CaseBytes::new(nl, stride, ROUND_CELLS, r);
        let per = bytes.chunk(&kernel.ctx.limits);
        if per == 0 {
            return Err(Error::GpuUnsupported {
                name: "lines x cells of one tire",
                value: nl * stride,
                allowed: "a tire whose field fits the adapter's storage buffer limit (fewer cells or panels, or the CPU batch)",
            });
        }
        let n = firsts.len();
        let params = GpuGeneralParams {
            lines: nl as u32,
            stride: stride as u32,
            steps: ROUND_CELLS as u32,
            count: 0,
            start: u32::from(start == Start::Steady),
            aniso: u32::from(tire.kx != tire.ky),
            lines_at: 0,
            dtau_at: (8 * nl) as u32,
            drive_at: shared.len() as u32,
            state_at: 0,
            budget: (WORK_PER_PASS / (nl.div_ceil(WG) * (stride + 1) + 8)) as u32,
            stop: u32::MAX,
            step_at: 0,
            pad0: 0,
            pad1: 0,
            pad2: 0,
        };
        let mut batch = GpuGeneralBatch {
            h: lay.h,
            nodes: nl * stride,
            params,
            shared,
            chunks: Vec::new(),
            k: vec![0; n],
            ahead: vec![0.0; n],
            held: firsts.to_vec(),
            last: Vec::with_capacity(n),
            broken: false,
            tire: tire.clone(),
            kernel,
        };
        for lo in (0..n).step_by(per) {
            let c = batch.chunk(lo..(lo + per).min(n));
            batch.chunks.push(c);
        }
        // The first round: no cell, every tire's state at s = 0 from its first input.
        let plans: Vec<Vec<[f64; 3]>> = firsts.iter().map(|&f| vec![f]).collect();
        let rows = batch.round(&plans, true)?;
        batch.last = rows
            .iter()
            .zip(firsts)
            .map(|(r, &f)| output_of(tire, r, 0.0, 0.0, f))
            .collect();
        Ok(batch)
    }

    /// Tires in the batch.
    pub fn len(&self) -> usize {
        self.k.len()
    }

    /// Whether the batch has no tire (never: a batch has at least one).
    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }

    /// The adapter and precision, in words.
    pub fn device(&self) -> String {
        self.kernel.device()
    }

    /// Every tire's outputs at its current grid point.
    pub fn outputs(&self) -> &[GeneralOutput] {
        &self.last
    }

    /// The buffers of the tires `range`.
    fn chunk(&self, range: std::ops::Range<usize>) -> Chunk {
        use wgpu::BufferUsages as U;
        let r = real_bytes(self.kernel.precision) as u64;
        let n = range.len() as u64;
        let nodes = self.nodes as u64;
        let rows = ROUND_CELLS as u64 + 1;
        let mk = |label: &str, size: u64, usage| self.kernel.ctx.buffer(label, size, usage);
        let ro = mk(
            "general batch inputs",
            (self.shared.len() as u64 + n * rows * 3) * r,
            U::STORAGE | U::COPY_DST,
        );
        let field = mk("general batch field", n * 2 * nodes * 2 * r, U::STORAGE);
        let flags = mk(
            "general batch flags",
            n * (2 * nodes + 6) * 4,
            U::STORAGE | U::COPY_SRC | U::COPY_DST,
        );
        let out = mk(
            "general batch rows",
            (4 * n + n * rows * ROW as u64) * r,
            U::STORAGE | U::COPY_SRC,
        );
        let staging_state = mk("general batch state", n * 16, U::MAP_READ | U::COPY_DST);
        let staging_rows = mk(
            "general batch staging",
            n * rows * ROW as u64 * r,
            U::MAP_READ | U::COPY_DST,
        );
        let bind = self.kernel.bind_group(&ro, &field, &flags, &out);
        let q = &self.kernel.ctx.queue;
        q.write_buffer(&ro, 0, &pack(&self.shared, self.kernel.precision));
        Chunk {
            range,
            ro,
            _field: field,
            flags,
            out,
            staging_state,
            staging_rows,
            bind,
        }
    }

    /// Steps tire i by `ds[i]` (m) with `slips[i]` = (σx, σy, φ in 1/m) held, for every i,
    /// as [`GeneralState::step`](crate::transient::general::GeneralState::step) steps one tire; every input is checked before any tire
    /// moves (a refusal names the tire). Returns the outputs in the batch's order.
    pub fn step(&mut self, ds: &[f64], slips: &[[f64; 3]]) -> Result<Vec<GeneralOutput>> {
        if self.broken {
            return Err(Error::Gpu(
                "an earlier step of this GPU batch failed: its states are lost (make a new batch)"
                    .into(),
            ));
        }
        let n = self.len();
        check_lengths(n, ds, slips)?;
        let h = self.h;
        for (i, (&d, &slip)) in ds.iter().zip(slips).enumerate() {
            check_step_on(&self.tire, h, d, slip).map_err(|e| of_tire(i, e))?;
        }
        let plans: Vec<(Vec<[f64; 3]>, f64)> = (0..n)
            .map(|i| plan_step(self.k[i], self.ahead[i], self.held[i], h, ds[i], slips[i]))
            .collect();
        let cells: Vec<&[[f64; 3]]> = plans.iter().map(|(p, _)| p.as_slice()).collect();
        let longest = cells.iter().map(|c| c.len()).max().unwrap_or(0);
        let mut rows: Vec<Option<Row>> = vec![None; n];
        for round in (0..longest).step_by(ROUND_CELLS) {
            let part: Vec<Vec<[f64; 3]>> = cells
                .iter()
                .map(|c| c[round.min(c.len())..(round + ROUND_CELLS).min(c.len())].to_vec())
                .collect();
            let got = self
                .round(&part, false)
                .inspect_err(|_| self.broken = true)?;
            for (i, (r, p)) in got.into_iter().zip(&part).enumerate() {
                if !p.is_empty() {
                    rows[i] = Some(r);
                    self.k[i] += p.len();
                }
            }
        }
        for i in 0..n {
            self.ahead[i] = plans[i].1;
            self.held[i] = slips[i];
            let prev = self.last[i];
            self.last[i] = match (&rows[i], cells[i].last()) {
                (Some(r), Some(&input)) => {
                    output_of(&self.tire, r, self.k[i] as f64 * h, self.ahead[i], input)
                }
                _ => GeneralOutput {
                    lag: self.ahead[i],
                    ..prev
                },
            };
        }
        Ok(self.last.clone())
    }

    /// One round: tire i marches the cells `plans[i]` (at most [`ROUND_CELLS`]; none where
    /// empty) from its current cell (`init`: no cell, its state at s = 0 from the one input
    /// given); returns each tire's row at the last cell it marched (where it marched none,
    /// whatever the buffer holds).
    fn round(&mut self, plans: &[Vec<[f64; 3]>], init: bool) -> Result<Vec<Row>> {
        let mut rows = Vec::with_capacity(plans.len());
        for ci in 0..self.chunks.len() {
            let range = self.chunks[ci].range.clone();
            rows.extend(self.round_chunk(ci, &plans[range], init)?);
        }
        Ok(rows)
    }

    fn round_chunk(&mut self, ci: usize, plans: &[Vec<[f64; 3]>], init: bool) -> Result<Vec<Row>> {
        let steps = self.upload_round(ci, plans, init)?;
        let most = plans.iter().map(Vec::len).max().unwrap_or(0);
        let ch = &self.chunks[ci];
        let n = plans.len();
        let state_at = (n * 2 * self.nodes * 4) as u64;
        let (state, waited) = self.kernel.passes(
            &ch.bind,
            n,
            [&ch.flags, &ch.staging_state],
            state_at,
            (most + 1, self.params.budget),
            |c, st| st[1] < steps[2 * c + 1],
        )?;
        let ctx = &self.kernel.ctx;
        let p = self.kernel.precision;
        let r = real_bytes(p) as u64;
        let (span, first) = (ROUND_CELLS + 1, ch.range.start);
        let rows_bytes = (n * span * ROW) as u64 * r;
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("general batch rows"),
            });
        enc.copy_buffer_to_buffer(&ch.out, 4 * n as u64 * r, &ch.staging_rows, 0, rows_bytes);
        let mut raw: Vec<u8> = Vec::with_capacity(rows_bytes as usize);
        let (wait, _) = ctx.submit_and_read(enc, &ch.staging_rows, rows_bytes, &mut raw)?;
        self.kernel.dispatch_seconds += waited + wait;
        let all = unpack(&raw, p);
        let mut out = Vec::with_capacity(n);
        for (c, (st, plan)) in state.chunks(4).zip(plans).enumerate() {
            let tire = first + c;
            if st[3] & 2 != 0 || st[1] != steps[2 * c + 1] || st[3] & 1 == 0 {
                return Err(Error::Gpu(format!(
                    "tire {tire}: the GPU kernel could not finish its cells (a march cut short); step this batch on the CPU (GeneralBatch)"
                )));
            }
            let j = if init { 0 } else { plan.len() };
            let v = &all[(c * span + j) * ROW..(c * span + j + 1) * ROW];
            if (init || !plan.is_empty()) && v.iter().any(|x| !x.is_finite()) {
                return Err(Error::Gpu(format!(
                    "tire {tire}: the GPU kernel gave a non-finite row; step this batch on the CPU (GeneralBatch)"
                )));
            }
            out.push(Row {
                rho: [v[0], v[1]],
                f: [v[2], v[3]],
                mz_d: v[4],
                adhesion: v[5],
                iterations: v[6] as u32,
                residual: v[7],
            });
        }
        Ok(out)
    }

    /// Writes chunk `ci`'s round: each tire's inputs (cell j at c·span + 1 + j after the
    /// shared part; the first input at 0 for the first round), its (base, last) pair and the
    /// uniform; returns the pairs.
    fn upload_round(&self, ci: usize, plans: &[Vec<[f64; 3]>], init: bool) -> Result<Vec<u32>> {
        let ch = &self.chunks[ci];
        let q = &self.kernel.ctx.queue;
        let (n, span, first) = (plans.len(), ROUND_CELLS + 1, ch.range.start);
        // Only the inputs: the shared part (the lines, τ) went in with the buffer.
        let mut drive = vec![0.0; n * span * 3];
        let mut steps = Vec::with_capacity(2 * n);
        for (c, plan) in plans.iter().enumerate() {
            let at = c * span * 3 + if init { 0 } else { 3 };
            for (j, v) in plan.iter().enumerate() {
                drive[at + 3 * j..at + 3 * j + 3].copy_from_slice(v);
            }
            let base = self.k[first + c];
            let last = base + if init { 0 } else { plan.len() };
            let (Ok(base), Ok(last)) = (u32::try_from(base), u32::try_from(last)) else {
                return Err(Error::Gpu(format!(
                    "tire {}: more than 4e9 cells rolled, beyond the GPU batch's counters",
                    first + c
                )));
            };
            steps.extend([base, last]);
        }
        let nodes = self.nodes;
        let mut params = self.params;
        params.count = n as u32;
        params.state_at = (n * 2 * nodes) as u32;
        params.step_at = (n * (2 * nodes + 4)) as u32;
        let p = self.kernel.precision;
        let drive_at = (self.shared.len() * real_bytes(p)) as u64;
        q.write_buffer(&ch.ro, drive_at, &pack(&drive, p));
        let pairs_at = (n * (2 * nodes + 4) * 4) as u64;
        q.write_buffer(&ch.flags, pairs_at, bytemuck::cast_slice(&steps));
        q.write_buffer(&self.kernel.params, 0, bytemuck::bytes_of(&params));
        Ok(steps)
    }
}
