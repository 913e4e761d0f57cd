//! The steady-state line marcher on the GPU: host side of `shaders/steady/` (composed by `super::compose`).
//!
//! A workgroup solves [`SteadyLayout::points`] slip points (chosen from the adapter's
//! workgroup memory); batches are split into chunks within the adapter's limits (storage
//! binding size, workgroups per dimension) and a bound on each dispatch's estimated work,
//! double-buffered (chunk k + 1 runs while chunk k is read back). Pipelines, layouts and
//! buffers are created once and grown on demand.

use super::{buffer_entry, GpuContext};
use crate::error::{Error, Result};
use crate::math::quad::gauss_legendre_cached;
use crate::model::{Shape, Tire};
use crate::slip::Slip;
use crate::steady::Discretization;

pub use crate::adapter::Precision;

/// How the steady shader lays out its workgroup: slip points per workgroup and the lines
/// their pool holds (the arrays of every point, sized at compile time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SteadyLayout {
    /// Slip points per workgroup (their lines share the lanes and the pool).
    pub points: u32,
    /// Line records in the workgroup's pool; a point needing more goes to the CPU.
    pub pool: u32,
}

/// The layouts of a precision, the fullest first: a kernel takes the first whose workgroup
/// memory fits the adapter's limit (the last fits the 16 KiB every adapter has).
pub fn layouts(p: Precision) -> &'static [SteadyLayout] {
    const fn l(points: u32, pool: u32) -> SteadyLayout {
        SteadyLayout { points, pool }
    }
    const F32: [SteadyLayout; 3] = [l(8, 384), l(4, 256), l(1, 320)];
    const F64: [SteadyLayout; 4] = [l(8, 320), l(4, 256), l(2, 160), l(1, 192)];
    match p {
        Precision::F32 => &F32,
        Precision::F64 => &F64,
    }
}

/// The complete shader for a precision, in its fullest layout: the prelude followed by the
/// one source.
pub fn steady_source(p: Precision) -> String {
    steady_source_layout(p, false, layouts(p)[0])
}

/// The shader for a precision in a layout, or with `counting` its counting build: the
/// constant `COUNTING` (false in the engine's build, where the compiler removes every use)
/// makes each workgroup also report its lane work (see [`GpuResult::useful`]).
pub fn steady_source_layout(p: Precision, counting: bool, layout: SteadyLayout) -> String {
    let host = format!(
        "{}const PTS_HOST: u32 = {}u;\nconst KEYS_HOST: u32 = {}u;\n\
         const MAX_EDGES_HOST: u32 = {MAX_EDGES_WGSL}u;\n\
         const COUNTING: bool = {counting};\n",
        super::codes::wgsl_prelude(layout.pool),
        layout.points,
        layout.pool.next_power_of_two()
    );
    super::compose::compose(&host, &super::compose::steady_stages(p))
}

/// The workgroup memory a WGSL source declares, bytes (every `var<workgroup>`, each at its
/// alignment), from naga's layout of the module; `None` if it does not parse.
pub fn workgroup_bytes(src: &str) -> Option<u64> {
    let module = naga::front::wgsl::parse_str(src).ok()?;
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).ok()?;
    let mut total = 0u64;
    for (_, var) in module.global_variables.iter() {
        if var.space == naga::AddressSpace::WorkGroup {
            let l = &layouter[var.ty];
            let align = u64::from(l.alignment.round_up(1));
            total = total.div_ceil(align) * align + u64::from(l.size);
        }
    }
    Some(total)
}

/// The fullest layout of a precision whose workgroup memory fits `limit` bytes (the last
/// layout if none does: pipeline creation then says why). On a software adapter
/// (`software`), at most [`software_points`] points a workgroup.
pub fn layout_for(p: Precision, limit: u32, software: bool) -> SteadyLayout {
    let all = layouts(p);
    all.iter()
        .copied()
        .filter(|l| !software || l.points <= software_points(p))
        .find(|&l| {
            workgroup_bytes(&steady_source_layout(p, true, l))
                .is_some_and(|b| b <= u64::from(limit))
        })
        .unwrap_or(all[all.len() - 1])
}

/// Slip points per workgroup on a software adapter: llvmpipe ends an invocation's loops
/// silently once it has run a fixed number of iterations in all (the kernel then hands the
/// point to the CPU); more points a workgroup give each invocation more lines. Measured on
/// llvmpipe: beyond 4 points in f32 the pure-spin points of the benchmark hit that cap, beyond
/// 2 in f64 most points of the fine discretizations `--tol 1e-6` asks for.
pub fn software_points(p: Precision) -> u32 {
    match p {
        Precision::F32 => 4,
        Precision::F64 => 2,
    }
}

real_twins! {
    /// Uniform parameters; `struct Params` of the shader.
    pub struct GpuParams / GpuParams64 {
        /// 0 rectangle, 1 ellipse, 2 superellipse.
        shape: u32,
        /// 0 exact, 1 fictitious linear, 2 algebraic.
        model: u32,
        /// Sliding steps per line length.
        steps: u32,
        /// Uniform panels.
        panels: u32,
        /// Lines per panel.
        nodes: u32,
        /// Slip points in the dispatch.
        count: u32,
        /// 1 when kx == ky.
        iso: u32,
        /// Gauss nodes per piece on the φ = 0 path.
        cf_nodes: u32,
        /// 0 the solution; 1 the march companion of the error estimate, 2 the lines
        /// companion (`patch::companions`), each on the edges the solution wrote.
        mode: u32,
        /// Mode 0: 1 with the error estimate (the solution writes each point's edges for the
        /// companions that follow; a closed form adds its companion with half the Gauss
        /// nodes).
        write_edges: u32,
        /// Mode 2: the lines companion's uniform panels.
        c_panels: u32,
        /// Padding.
        c_pad: u32,
        /// a, m.
        a: real,
        /// b, m.
        b: real,
        /// Superellipse exponent.
        n_exp: real,
        /// p0, Pa.
        p0: real,
        /// μ0.
        mu0: real,
        /// μ1.
        mu1: real,
        /// kx, N/m³.
        kx: real,
        /// ky, N/m³.
        ky: real,
        /// The jump search's allowance, N (see `patch::jump_allowance`).
        jump: real,
        /// The bracket width (integration variable) below which the jump search may stop
        /// early.
        jump_cap: real,
    }
}

real_twins! {
    /// One slip point; `struct SlipIn` of the shader.
    pub struct GpuSlip / GpuSlip64 {
        /// σx.
        sx: real,
        /// σy.
        sy: real,
        /// φ, 1/m.
        phi: real,
        /// Padding to four reals.
        _pad: real,
    }
}

real_twins! {
    /// One result; `struct SlipOut` of the shader.
    pub struct GpuOut / GpuOut64 {
        /// Fx, N.
        fx: real,
        /// Fy, N.
        fy: real,
        /// M_z^D, N·m.
        mz_d: real,
        /// Adhesion area, m².
        adh_area: real,
        /// Line solves used.
        lines: u32,
        /// Jump splits (u32::MAX: the point overflowed the shader's arrays).
        splits: u32,
        /// Padding.
        _pad0: u32,
        /// Padding.
        _pad1: u32,
        /// The march companion's F_x, N (modes 1, 2 of `GpuParams`; a closed form's
        /// companion with half the Gauss nodes; else F_x).
        s_fx: real,
        /// The march companion's F_y, N.
        s_fy: real,
        /// The march companion's M_z^D, N·m.
        s_mz: real,
        /// The lines companion's F_x, N.
        l_fx: real,
        /// The lines companion's F_y, N.
        l_fy: real,
        /// The lines companion's M_z^D, N·m.
        l_mz: real,
        /// Padding.
        _pad2: real,
        /// Padding.
        _pad3: real,
    }
}

/// A result of either build, widened to f64.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GpuResult {
    /// Fx, N.
    pub fx: f64,
    /// Fy, N.
    pub fy: f64,
    /// M_z^D, N·m.
    pub mz_d: f64,
    /// Adhesion area, m².
    pub adh_area: f64,
    /// Line solves used.
    pub lines: u32,
    /// Jump splits (u32::MAX: overflowed, solve on the CPU).
    pub splits: u32,
    /// The error estimate's companions (`patch::companions`), each (F_x, F_y, M_z^D) in
    /// N, N, N·m: the same lines at the march companion's steps, and the lines companion's
    /// pieces (the solution's edges on half the uniform panels) at those steps too. A closed
    /// form (φ = 0, isotropic; not the rectangle) has its companion with half the Gauss nodes
    /// first. Without the estimate, both are the solution's forces.
    pub companions: [[f64; 3]; 2],
    /// The counting build's useful lane work: the work units (an adhesion zone or a sliding
    /// step of a line march) of every invocation of the point's workgroup, reported on the
    /// workgroup's first point (0 on the others, in the engine's build, and for a workgroup of
    /// closed forms, φ = 0).
    pub useful: u32,
    /// The counting build's lane capacity: over the phases between barriers, the
    /// workgroup's lanes times its busiest lane's units. useful / capacity is the lane
    /// efficiency, the fraction of the lock-step lane-iterations doing useful work.
    pub capacity: u32,
}

/// Most edges (piece ends) of a slip point in the shader: its uniform panel edges and every
/// split (`MAX_EDGES` there).
pub const MAX_EDGES_WGSL: usize = 48;

/// Largest discretization the shader's workgroup arrays hold.
pub const MAX_PANELS: usize = 16;
/// Largest number of lines per panel on the GPU.
pub const MAX_NODES: usize = 8;

/// Timings of the last batch, s (wall clock on the host).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GpuTimings {
    /// Writing the inputs and submitting the chunks (a chunk may run meanwhile).
    pub upload: f64,
    /// Waiting for the chunks' dispatches (double-buffered: a chunk runs while the host reads
    /// the one before, so the kernel time may exceed this; never the sum of all three).
    pub dispatch: f64,
    /// Mapping and reading the results.
    pub readback: f64,
    /// The kernels' own time on the GPU (timestamp queries), where the adapter has them.
    pub kernel: Option<f64>,
}

/// The steady-state GPU kernel with its buffers.
pub struct SteadyKernel {
    ctx: GpuContext,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    /// The parameters of each dispatch of a chunk: the solution and the estimate's two
    /// companions (`Params.mode` 0, 1, 2).
    params: [wgpu::Buffer; 3],
    /// Two sets of buffers: chunk k + 1 runs while chunk k is read back.
    bufs: [Option<Bufs>; 2],
    gl_key: Option<(usize, usize)>,
    gl: Option<wgpu::Buffer>,
    /// Per set, per mode.
    bind: [[Option<wgpu::BindGroup>; 3]; 2],
    precision: Precision,
    wg_layout: SteadyLayout,
    timer: [Option<super::KernelTimer>; 2],
    /// Slip points per chunk (default: as many as the limits allow, up to 2^18).
    pub chunk: usize,
    /// Timings of the last call.
    pub timings: GpuTimings,
}

struct Bufs {
    cap: usize,
    input: wgpu::Buffer,
    output: wgpu::Buffer,
    /// Each point's edges, `MAX_EDGES_WGSL` reals: from the solution to its companions.
    edges: wgpu::Buffer,
    staging: wgpu::Buffer,
}

impl std::fmt::Debug for SteadyKernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SteadyKernel")
            .field("ctx", &self.ctx)
            .field("chunk", &self.chunk)
            .finish()
    }
}

/// A point's edges in the edge buffer, bytes: `MAX_EDGES_WGSL` reals.
fn edge_bytes(p: Precision) -> usize {
    let (_, _, _, gauss_pair) = sizes(p);
    MAX_EDGES_WGSL * gauss_pair / 2
}

/// (params, slip, out, Gauss pair) sizes in bytes for a precision.
fn sizes(p: Precision) -> (usize, usize, usize, usize) {
    use std::mem::size_of;
    match p {
        Precision::F32 => (
            size_of::<GpuParams>(),
            size_of::<GpuSlip>(),
            size_of::<GpuOut>(),
            8,
        ),
        Precision::F64 => (
            size_of::<GpuParams64>(),
            size_of::<GpuSlip64>(),
            size_of::<GpuOut64>(),
            16,
        ),
    }
}

impl SteadyKernel {
    /// Builds the pipeline on `ctx` (the f64 build needs a context opened with f64).
    pub fn new(ctx: GpuContext, precision: Precision) -> Result<SteadyKernel> {
        SteadyKernel::build(ctx, precision, false)
    }

    /// The counting build of the kernel (the same results, and each point's lane work in
    /// [`GpuResult::useful`] and [`GpuResult::capacity`]): lane efficiency measured on any
    /// adapter, a software one included.
    pub fn counting(ctx: GpuContext, precision: Precision) -> Result<SteadyKernel> {
        SteadyKernel::build(ctx, precision, true)
    }

    fn build(ctx: GpuContext, precision: Precision, counting: bool) -> Result<SteadyKernel> {
        if precision == Precision::F64 && !ctx.f64 {
            return Err(Error::Gpu(format!(
                "the adapter {} has no SHADER_F64: use the f32 GPU engine",
                ctx.adapter.name
            )));
        }
        let (sp, ss, so, sg) = sizes(precision);
        let wg_layout = layout_for(
            precision,
            ctx.limits.max_compute_workgroup_storage_size,
            ctx.adapter.software,
        );
        use wgpu::BufferBindingType as T;
        let (pipeline, layout) = ctx.compute_pipeline(
            "steady",
            precision == Precision::F64,
            &steady_source_layout(precision, counting, wg_layout),
            &[
                buffer_entry(0, T::Uniform, sp, false),
                buffer_entry(1, T::Storage { read_only: true }, ss, false),
                buffer_entry(2, T::Storage { read_only: false }, so, false),
                buffer_entry(3, T::Storage { read_only: true }, sg, false),
                buffer_entry(4, T::Storage { read_only: false }, sg / 2, false),
            ],
        )?;
        let params = [0, 1, 2].map(|_| ctx.uniform_buffer("steady params", sp));
        // The largest per-point array bounds the chunk: the edges.
        let max_by_binding =
            (ctx.limits.max_storage_buffer_binding_size as usize) / so.max(edge_bytes(precision));
        let chunk = max_by_binding.clamp(1, 1 << 18);
        let timer = [super::KernelTimer::new(&ctx), super::KernelTimer::new(&ctx)];
        Ok(SteadyKernel {
            ctx,
            pipeline,
            layout,
            params,
            bufs: [None, None],
            gl_key: None,
            gl: None,
            bind: Default::default(),
            precision,
            wg_layout,
            timer,
            chunk,
            timings: GpuTimings::default(),
        })
    }

    /// The adapter this kernel runs on.
    pub fn adapter(&self) -> &super::AdapterSummary {
        &self.ctx.adapter
    }

    /// The workgroup layout this kernel was built with (from the adapter's limit).
    pub fn layout(&self) -> SteadyLayout {
        self.wg_layout
    }

    /// The precision this kernel was built for.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    fn ensure_bufs(&mut self, set: usize, n: usize) {
        if self.bufs[set].as_ref().is_some_and(|b| b.cap >= n) {
            return;
        }
        self.bind[set] = Default::default();
        let cap = n.next_power_of_two().min(self.chunk.max(n));
        let dev = &self.ctx.device;
        let mk = |label, size: usize, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        let (_, ss, so, _) = sizes(self.precision);
        self.bufs[set] = Some(Bufs {
            cap,
            input: mk("steady in", cap * ss, U::STORAGE | U::COPY_DST),
            output: mk("steady out", cap * so, U::STORAGE | U::COPY_SRC),
            edges: mk("steady edges", cap * edge_bytes(self.precision), U::STORAGE),
            staging: mk("steady staging", cap * so, U::MAP_READ | U::COPY_DST),
        });
    }

    fn ensure_gl(&mut self, nodes: usize, cf: usize) {
        if self.gl_key == Some((nodes, cf)) {
            return;
        }
        let mut data: Vec<[f64; 2]> = Vec::with_capacity(nodes + cf + cf / 2);
        for n in [nodes, cf, cf / 2] {
            let r = gauss_legendre_cached(n);
            data.extend(r.0.iter().zip(&r.1).map(|(&x, &w)| [x, w]));
        }
        let bytes: Vec<u8> = match self.precision {
            Precision::F32 => {
                let v: Vec<[f32; 2]> = data.iter().map(|p| [p[0] as f32, p[1] as f32]).collect();
                bytemuck::cast_slice(&v).to_vec()
            }
            Precision::F64 => bytemuck::cast_slice(&data).to_vec(),
        };
        let buf = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gauss-legendre"),
            size: bytes.len() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.ctx.queue.write_buffer(&buf, 0, &bytes);
        self.gl = Some(buf);
        self.gl_key = Some((nodes, cf));
        self.bind = Default::default();
    }

    /// Solves a batch of slip points; results in the order of `slips`.
    ///
    /// The batch runs in chunks of at most [`SteadyKernel::chunk`] points and about
    /// [`MAX_DISPATCH_WORK`] line steps each (so that no dispatch runs long enough for a
    /// driver's watchdog), double-buffered: chunk k + 1 is written and submitted before
    /// chunk k is read back, so the GPU solves while the host converts.
    pub fn solve(
        &mut self,
        tire: &Tire,
        disc: &Discretization,
        slips: &[Slip],
    ) -> Result<Vec<GpuResult>> {
        check_supported(disc)?;
        let mut out = Vec::with_capacity(slips.len());
        self.timings = GpuTimings::default();
        let cf = disc.nodes.max(12);
        self.ensure_gl(disc.nodes, cf);
        let mut pending: Option<Submitted> = None;
        for (k, range) in plan_chunks(tire, disc, slips, self.chunk)
            .into_iter()
            .enumerate()
        {
            let set = k % 2;
            let next = self.submit_chunk(set, tire, disc, cf, &slips[range])?;
            if let Some(p) = pending.replace(next) {
                self.read_chunk(p, &mut out)?;
            }
        }
        if let Some(p) = pending {
            self.read_chunk(p, &mut out)?;
        }
        Ok(out)
    }

    /// Writes and submits one chunk on buffer set `set`.
    fn submit_chunk(
        &mut self,
        set: usize,
        tire: &Tire,
        disc: &Discretization,
        cf: usize,
        slips: &[Slip],
    ) -> Result<Submitted> {
        let n = slips.len();
        let t0 = std::time::Instant::now();
        self.ensure_bufs(set, n);
        let modes = dispatch_params(tire, disc, cf, n);
        let param_bytes: Vec<Vec<u8>> = modes
            .iter()
            .map(|m| match self.precision {
                Precision::F64 => bytemuck::bytes_of(m).to_vec(),
                Precision::F32 => bytemuck::bytes_of(&GpuParams::from(m)).to_vec(),
            })
            .collect();
        let input_bytes = slip_bytes(self.precision, slips);
        let (Some(bufs), Some(gl)) = (self.bufs[set].as_ref(), self.gl.as_ref()) else {
            return Err(Error::Gpu("buffers missing".into()));
        };
        // The uniforms are shared by the two sets: a write is ordered after the submissions
        // before it, so the chunk in flight keeps its own parameters.
        let q = &self.ctx.queue;
        for (buf, bytes) in self.params.iter().zip(&param_bytes) {
            q.write_buffer(buf, 0, bytes);
        }
        q.write_buffer(&bufs.input, 0, &input_bytes);
        let dev = &self.ctx.device;
        for (mode, slot) in self.bind[set].iter_mut().enumerate() {
            slot.get_or_insert_with(|| {
                let res = [
                    self.params[mode].as_entire_binding(),
                    bufs.input.as_entire_binding(),
                    bufs.output.as_entire_binding(),
                    gl.as_entire_binding(),
                    bufs.edges.as_entire_binding(),
                ];
                let entries: Vec<wgpu::BindGroupEntry> = res
                    .into_iter()
                    .enumerate()
                    .map(|(i, resource)| wgpu::BindGroupEntry {
                        binding: i as u32,
                        resource,
                    })
                    .collect();
                dev.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("steady"),
                    layout: &self.layout,
                    entries: &entries,
                })
            });
        }
        let (gx, gy) = self
            .ctx
            .workgroup_grid(n.div_ceil(self.wg_layout.points as usize));
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("steady"),
        });
        let timer = self.timer[set].as_ref();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("steady"),
                timestamp_writes: timer.map(|t| t.writes()),
            });
            pass.set_pipeline(&self.pipeline);
            // Separate dispatches (not one): a software adapter caps each invocation's loop
            // work, and the companions would take their share of the solution's.
            for bind in self.bind[set].iter().take(modes.len()).flatten() {
                pass.set_bind_group(0, bind, &[]);
                pass.dispatch_workgroups(gx, gy, 1);
            }
        }
        if let Some(t) = timer {
            t.resolve(&mut enc);
        }
        let (_, _, so, _) = sizes(self.precision);
        let bytes = (n * so) as u64;
        enc.copy_buffer_to_buffer(&bufs.output, 0, &bufs.staging, 0, bytes);
        let idx = q.submit(Some(enc.finish()));
        self.timings.upload += t0.elapsed().as_secs_f64();
        Ok(Submitted { set, idx, bytes, n })
    }

    /// Waits for a submitted chunk and appends its results.
    fn read_chunk(&mut self, s: Submitted, out: &mut Vec<GpuResult>) -> Result<()> {
        let Some(bufs) = self.bufs[s.set].as_ref() else {
            return Err(Error::Gpu("buffers missing".into()));
        };
        let t0 = std::time::Instant::now();
        let (wait, read) = match self.precision {
            Precision::F32 => {
                let mut raw: Vec<GpuOut> = Vec::with_capacity(s.n);
                let (wait, _) =
                    self.ctx
                        .read_submitted(s.idx.clone(), &bufs.staging, s.bytes, &mut raw)?;
                out.extend(raw.iter().map(|o| GpuResult {
                    fx: f64::from(o.fx),
                    fy: f64::from(o.fy),
                    mz_d: f64::from(o.mz_d),
                    adh_area: f64::from(o.adh_area),
                    lines: o.lines,
                    splits: o.splits,
                    companions: [
                        [o.s_fx, o.s_fy, o.s_mz].map(f64::from),
                        [o.l_fx, o.l_fy, o.l_mz].map(f64::from),
                    ],
                    useful: o._pad0,
                    capacity: o._pad1,
                }));
                (wait, t0.elapsed().as_secs_f64() - wait)
            }
            Precision::F64 => {
                let mut raw: Vec<GpuOut64> = Vec::with_capacity(s.n);
                let (wait, _) =
                    self.ctx
                        .read_submitted(s.idx.clone(), &bufs.staging, s.bytes, &mut raw)?;
                out.extend(raw.iter().map(|o| GpuResult {
                    fx: o.fx,
                    fy: o.fy,
                    mz_d: o.mz_d,
                    adh_area: o.adh_area,
                    lines: o.lines,
                    splits: o.splits,
                    companions: [[o.s_fx, o.s_fy, o.s_mz], [o.l_fx, o.l_fy, o.l_mz]],
                    useful: o._pad0,
                    capacity: o._pad1,
                }));
                (wait, t0.elapsed().as_secs_f64() - wait)
            }
        };
        self.timings.dispatch += wait;
        self.timings.readback += read;
        if let Some(k) = self.timer[s.set]
            .as_ref()
            .and_then(|t| t.read(&self.ctx, s.idx))
        {
            *self.timings.kernel.get_or_insert(0.0) += k;
        }
        Ok(())
    }
}

/// A chunk in flight: its buffer set, submission, result bytes and points.
struct Submitted {
    set: usize,
    idx: wgpu::SubmissionIndex,
    bytes: u64,
    n: usize,
}

/// Estimated line steps a dispatch may hold: 2³⁰, some 620 000 spinning points of the
/// default discretization (24 lines × 24 steps × 3), 0.06 s at the goal of 10⁷ points/s of
/// an H100 and under a second on a GPU ten times slower, where a desktop driver resets a GPU
/// whose dispatch runs ~2 s. A finer discretization gets proportionally fewer points.
pub const MAX_DISPATCH_WORK: f64 = (1u64 << 30) as f64;

/// A slip point's estimated work, line steps: its uniform lines times the sliding steps; a
/// spinning point three times that for its zone-change searches; a closed-form point (φ = 0,
/// isotropic) the lines of its closed form. With the error estimate, a marched point 1.75
/// times that (its companions: the same lines at half the steps, the half-panel pieces at
/// half the steps).
pub fn point_work(tire: &Tire, disc: &Discretization, s: &Slip) -> f64 {
    let companions = if disc.estimate { 1.75 } else { 1.0 };
    let march = companions * (disc.panels * disc.nodes * disc.steps.max(1)) as f64;
    if crate::steady::patch::has_closed_form(tire, s) {
        2.0 * disc.nodes.max(12) as f64
    } else if s.phi == 0.0 {
        march
    } else {
        3.0 * march
    }
}

/// The chunks of a batch, in order: at most `max_points` points each, and at most
/// [`MAX_DISPATCH_WORK`] of [`point_work`] unless a single point holds more.
pub fn plan_chunks(
    tire: &Tire,
    disc: &Discretization,
    slips: &[Slip],
    max_points: usize,
) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let (mut start, mut acc) = (0usize, 0.0f64);
    for (i, s) in slips.iter().enumerate() {
        let w = point_work(tire, disc, s);
        if i > start && (i - start >= max_points.max(1) || acc + w > MAX_DISPATCH_WORK) {
            out.push(start..i);
            start = i;
            acc = 0.0;
        }
        acc += w;
    }
    if start < slips.len() {
        out.push(start..slips.len());
    }
    out
}

/// Checks that the shader's workgroup arrays hold this discretization.
pub fn check_supported(disc: &Discretization) -> Result<()> {
    if disc.panels > MAX_PANELS {
        return Err(Error::GpuUnsupported {
            name: "panels",
            value: disc.panels,
            allowed: "1 to 16",
        });
    }
    if disc.nodes > MAX_NODES {
        return Err(Error::GpuUnsupported {
            name: "nodes",
            value: disc.nodes,
            allowed: "1 to 8",
        });
    }
    Ok(())
}

/// The uniforms of a chunk's dispatches: the solution, then (with the estimate) its
/// companions on its edges: the same lines at the companion's steps (mode 1), and the
/// half-panel pieces (mode 2).
fn dispatch_params(tire: &Tire, disc: &Discretization, cf: usize, n: usize) -> Vec<GpuParams64> {
    let companions = crate::steady::patch::companions(disc);
    let p = GpuParams64 {
        shape: super::codes::shape_code(tire.shape),
        model: super::codes::model_code(disc.model),
        steps: disc.steps as u32,
        panels: disc.panels as u32,
        nodes: disc.nodes as u32,
        count: n as u32,
        iso: u32::from(tire.is_isotropic()),
        cf_nodes: cf as u32,
        mode: 0,
        write_edges: u32::from(disc.estimate),
        c_panels: companions.1 .0.panels as u32,
        c_pad: 0,
        a: tire.a,
        b: tire.b,
        n_exp: match tire.shape {
            Shape::Superellipse { n } => n,
            _ => 2.0,
        },
        p0: tire.p0,
        mu0: tire.mu0,
        mu1: tire.mu1(),
        kx: tire.kx,
        ky: tire.ky,
        jump: crate::steady::patch::jump_allowance(tire, disc),
        jump_cap: crate::steady::patch::jump_cap(tire),
    };
    if !disc.estimate {
        return vec![p];
    }
    vec![
        p,
        GpuParams64 {
            mode: 1,
            write_edges: 0,
            steps: companions.0 .0.steps as u32,
            ..p
        },
        GpuParams64 {
            mode: 2,
            write_edges: 0,
            steps: companions.1 .0.steps as u32,
            ..p
        },
    ]
}

/// The slip points as the shader's input records in `precision`.
fn slip_bytes(precision: Precision, slips: &[Slip]) -> Vec<u8> {
    let input: Vec<GpuSlip64> = slips
        .iter()
        .map(|s| GpuSlip64 {
            sx: s.sx,
            sy: s.sy,
            phi: s.phi,
            _pad: 0.0,
        })
        .collect();
    match precision {
        Precision::F64 => bytemuck::cast_slice(&input).to_vec(),
        Precision::F32 => {
            let input: Vec<GpuSlip> = input.iter().map(GpuSlip::from).collect();
            bytemuck::cast_slice(&input).to_vec()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunks cover the batch in order, none above the point cap, and a finer
    /// discretization's dispatches hold fewer points (the work bound), never none.
    #[test]
    fn chunks_cover_the_batch_within_both_bounds() {
        let tire = Tire::default();
        let slips: Vec<Slip> = (0..50_000)
            .map(|i| Slip::new(1e-5 * i as f64, 0.01, if i % 3 == 0 { 0.0 } else { 1.0 }))
            .collect();
        let coarse = Discretization::default();
        let fine = Discretization {
            panels: 16,
            nodes: 8,
            steps: 4096,
            ..Discretization::default()
        };
        for (disc, cap) in [(&coarse, 1 << 18), (&coarse, 7_000), (&fine, 1 << 18)] {
            let chunks = plan_chunks(&tire, disc, &slips, cap);
            let work = |r: std::ops::Range<usize>| -> f64 {
                slips[r].iter().map(|s| point_work(&tire, disc, s)).sum()
            };
            let mut next = 0;
            for c in &chunks {
                assert_eq!(c.start, next);
                assert!(!c.is_empty() && c.len() <= cap);
                assert!(work(c.clone()) <= MAX_DISPATCH_WORK || c.len() == 1);
                // Full: the next point would break one of the bounds.
                if c.end < slips.len() {
                    assert!(
                        c.len() == cap || work(c.start..c.end + 1) > MAX_DISPATCH_WORK,
                        "{c:?}"
                    );
                }
                next = c.end;
            }
            assert_eq!(next, slips.len());
            if std::ptr::eq(disc, &fine) {
                // 128 lines × 4096 steps × 3 a spinning point: the work bound splits the batch.
                assert!(chunks.len() > slips.len() / 1100, "{}", chunks.len());
            } else {
                assert_eq!(chunks.len(), slips.len().div_ceil(cap));
            }
        }
        assert!(plan_chunks(&tire, &coarse, &[], 10).is_empty());
    }
}
