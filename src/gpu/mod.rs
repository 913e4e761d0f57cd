//! Everything that imports wgpu: the adapter and device, the pipelines, buffers and
//! chunking. The kernels (`shaders/*.wgsl`) and the CPU reference never import wgpu.

#[macro_use]
mod twins;

pub mod cache;
pub mod codes;
pub mod compose;
pub mod general;
pub mod general_batch;
pub mod solver;
pub mod steady;
pub mod transient;

use crate::error::{Error, Result};
use std::sync::{Arc, Mutex};

/// A compute-stage buffer binding of a bind group layout.
pub(crate) fn buffer_entry(
    binding: u32,
    ty: wgpu::BufferBindingType,
    min: usize,
    dynamic: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: dynamic,
            min_binding_size: wgpu::BufferSize::new(min as u64),
        },
        count: None,
    }
}

pub use crate::adapter::AdapterSummary;
pub use cache::{default_cache_dir, set_compile_notice, set_pipeline_cache};

fn summarize(
    info: &wgpu::AdapterInfo,
    features: wgpu::Features,
    limits: &wgpu::Limits,
) -> AdapterSummary {
    AdapterSummary {
        workgroup_memory: limits.max_compute_workgroup_storage_size,
        f64: features.contains(wgpu::Features::SHADER_F64),
        timestamps: features.contains(wgpu::Features::TIMESTAMP_QUERY),
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        driver: format!("{} {}", info.driver, info.driver_info)
            .trim()
            .to_string(),
        software: info.device_type == wgpu::DeviceType::Cpu,
    }
}

fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// Lists the adapters wgpu can see (all backends compiled in).
pub fn list_adapters() -> Vec<AdapterSummary> {
    let inst = instance();
    pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()))
        .iter()
        .map(|a| summarize(&a.get_info(), a.features(), &a.limits()))
        .collect()
}

fn rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// Adapter, device and queue, created once and reused for every batch (cheap to clone:
/// the kernels share one device).
#[derive(Clone)]
pub struct GpuContext {
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    /// The adapter in use.
    pub adapter: AdapterSummary,
    pub(crate) limits: wgpu::Limits,
    /// What wgpu says of the adapter (the pipeline cache's key).
    info: wgpu::AdapterInfo,
    /// Whether the device was opened with SHADER_F64.
    pub(crate) f64: bool,
    /// Whether the device was opened with TIMESTAMP_QUERY (kernel-side timing).
    timestamps: bool,
    errors: Arc<Mutex<Vec<String>>>,
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuContext")
            .field("adapter", &self.adapter)
            .finish()
    }
}

impl GpuContext {
    /// Opens the best adapter: hardware first; a software adapter only if
    /// `allow_software`. Fails with [`Error::NoAdapter`] when none qualifies.
    pub fn new(allow_software: bool) -> Result<GpuContext> {
        GpuContext::open(allow_software, false)
    }

    /// Like [`GpuContext::new`], requiring `SHADER_F64` when `f64` is set.
    pub fn open(allow_software: bool, f64: bool) -> Result<GpuContext> {
        let inst = instance();
        let mut adapters = pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()));
        adapters.retain(|a| allow_software || a.get_info().device_type != wgpu::DeviceType::Cpu);
        if f64 {
            adapters.retain(|a| a.features().contains(wgpu::Features::SHADER_F64));
        }
        adapters.sort_by_key(|a| rank(a.get_info().device_type));
        let adapter = adapters.into_iter().next().ok_or_else(|| {
            // Only on failure: what wgpu sees at all, for the message.
            let seen = list_adapters();
            Error::NoAdapter {
            detail: if f64 && !seen.is_empty() {
                "no adapter with SHADER_F64 (f64 shaders); use the f32 GPU engine".into()
            } else if seen.is_empty() {
                "wgpu found no adapter (no Vulkan/Metal/DX12 driver; for a software one install \
                 mesa-vulkan-drivers)"
                    .into()
            } else {
                format!(
                    "only software adapters were found ({})",
                    seen.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", ")
                )
            },
        }
        })?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        // Kernel-side timing wherever the adapter offers it (it costs two timestamp writes
        // per dispatch).
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mut features = wgpu::Features::empty();
        if f64 {
            features |= wgpu::Features::SHADER_F64;
        }
        if timestamps {
            features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        // Compiled pipelines kept on disk where a cache directory is set (cache.rs).
        if cache::pipeline_cache_dir().is_some()
            && adapter.features().contains(wgpu::Features::PIPELINE_CACHE)
        {
            features |= wgpu::Features::PIPELINE_CACHE;
        }
        let desc = wgpu::DeviceDescriptor {
            label: Some("bristle"),
            required_features: features,
            // The adapter's own limits (buffer sizes, workgroup memory, storage buffers), not
            // the downlevel defaults: the kernels size their chunks from `limits`.
            required_limits: limits,
            ..Default::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&desc))
            .map_err(|e| Error::Gpu(format!("request_device on {}: {e}", info.name)))?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut v) = sink.lock() {
                v.push(error_chain(&e));
            }
        }));
        let limits = device.limits();
        Ok(GpuContext {
            device,
            queue,
            adapter: summarize(&info, adapter.features(), &limits),
            limits,
            info,
            f64,
            timestamps,
            errors,
        })
    }

    /// Whether dispatches are timed on the GPU (TIMESTAMP_QUERY): [`KernelTimer`].
    pub fn has_timestamps(&self) -> bool {
        self.timestamps
    }

    /// Submits `enc` (which ends by copying the results into `staging`), waits for it, maps
    /// the first `bytes` of `staging`, checks the mapping and appends its contents to `out`:
    /// one submit and one readback. Returns the seconds spent waiting and reading.
    pub(crate) fn submit_and_read<T: bytemuck::Pod>(
        &self,
        enc: wgpu::CommandEncoder,
        staging: &wgpu::Buffer,
        bytes: u64,
        out: &mut Vec<T>,
    ) -> Result<(f64, f64)> {
        let t0 = std::time::Instant::now();
        let idx = self.queue.submit(Some(enc.finish()));
        let (_, read) = self.read_submitted(idx, staging, bytes, out)?;
        Ok((t0.elapsed().as_secs_f64() - read, read))
    }

    /// Waits for the submission `idx` (only: later ones run on), then copies `bytes` of
    /// `staging` (which it wrote) into `out`. Returns (wait, read) seconds.
    pub(crate) fn read_submitted<T: bytemuck::Pod>(
        &self,
        idx: wgpu::SubmissionIndex,
        staging: &wgpu::Buffer,
        bytes: u64,
        out: &mut Vec<T>,
    ) -> Result<(f64, f64)> {
        let t0 = std::time::Instant::now();
        let slice = staging.slice(0..bytes);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(idx),
                timeout: None,
            })
            .map_err(|e| {
                // An invalid submission makes the wait fail; its cause is the validation
                // error wgpu reported asynchronously.
                let cause = match self.take_errors() {
                    Err(Error::Gpu(m)) => format!(" (caused by: {m})"),
                    _ => String::new(),
                };
                Error::Gpu(format!("waiting for the dispatch: {e}{cause}"))
            })?;
        let t1 = std::time::Instant::now();
        match rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(Error::Gpu(format!("mapping the results: {e}"))),
            Err(_) => return Err(Error::Gpu("mapping callback never ran".into())),
        }
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(format!("reading the results: {e}")))?;
            out.extend_from_slice(bytemuck::cast_slice(&view));
        }
        staging.unmap();
        self.take_errors()?;
        Ok(((t1 - t0).as_secs_f64(), t1.elapsed().as_secs_f64()))
    }

    /// Builds a compute pipeline (entry point `main`) and its bind group layout from WGSL
    /// (`f64`: the kernel's real type, for the cache's file and the notice), with validation
    /// errors captured into [`Error::Gpu`]. Through the pipeline cache where one is set
    /// ([`cache`]); a software adapter tells the notice first.
    pub(crate) fn compute_pipeline(
        &self,
        label: &str,
        f64: bool,
        source: &str,
        entries: &[wgpu::BindGroupLayoutEntry],
    ) -> Result<(wgpu::ComputePipeline, wgpu::BindGroupLayout)> {
        let device = &self.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries,
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        if self.adapter.software {
            cache::tell_software_compile(&self.adapter.name, label, f64);
        }
        let disk = cache::DiskCache::open(device, &self.info, label, f64, source);
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(&pl),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: disk.as_ref().map(|d| &d.cache),
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "building the {label} pipeline: {}",
                error_chain(&e)
            )));
        }
        if let Some(d) = &disk {
            d.save();
        }
        Ok((pipeline, layout))
    }

    /// The 2-D grid of workgroups for `n` workgroups within the per-dimension limit
    /// (shaders index them as x + y·nx).
    pub(crate) fn workgroup_grid(&self, n: usize) -> (u32, u32) {
        let max_x = self
            .limits
            .max_compute_workgroups_per_dimension
            .clamp(1, 65_535);
        let gx = (n as u32).min(max_x).max(1);
        (gx, (n as u32).div_ceil(gx))
    }

    /// A buffer of `size` bytes (at least 16: wgpu refuses empty bindings) with `usage`.
    pub(crate) fn buffer(&self, label: &str, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size.max(16),
            usage,
            mapped_at_creation: false,
        })
    }

    /// A uniform buffer of `size` bytes, written with `queue.write_buffer`.
    pub(crate) fn uniform_buffer(&self, label: &str, size: usize) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Returns (and clears) errors wgpu reported asynchronously.
    pub(crate) fn take_errors(&self) -> Result<()> {
        let mut v = self
            .errors
            .lock()
            .map_err(|_| Error::Gpu("error sink poisoned".into()))?;
        if v.is_empty() {
            Ok(())
        } else {
            let msg = v.join("; ");
            v.clear();
            Err(Error::Gpu(msg))
        }
    }
}

/// Kernel-side timing of a compute pass: a timestamp at its beginning and its end, resolved
/// and read back after the pass's submission completed.
pub(crate) struct KernelTimer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    staging: wgpu::Buffer,
    /// Nanoseconds per timestamp tick.
    period_ns: f64,
}

impl KernelTimer {
    /// A timer on `ctx`, if its device has TIMESTAMP_QUERY.
    pub(crate) fn new(ctx: &GpuContext) -> Option<KernelTimer> {
        if !ctx.timestamps {
            return None;
        }
        let dev = &ctx.device;
        let set = dev.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("kernel timer"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let mk = |label, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 2 * u64::from(wgpu::QUERY_SIZE),
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        Some(KernelTimer {
            set,
            resolve: mk("timestamps", U::QUERY_RESOLVE | U::COPY_SRC),
            staging: mk("timestamps staging", U::MAP_READ | U::COPY_DST),
            period_ns: f64::from(ctx.queue.get_timestamp_period()),
        })
    }

    /// The pass's timestamp writes.
    pub(crate) fn writes(&self) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        }
    }

    /// Resolves the timestamps into the staging buffer (after the pass, in its encoder).
    pub(crate) fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        enc.resolve_query_set(&self.set, 0..2, &self.resolve, 0);
        enc.copy_buffer_to_buffer(
            &self.resolve,
            0,
            &self.staging,
            0,
            2 * u64::from(wgpu::QUERY_SIZE),
        );
    }

    /// The pass's duration in seconds, once the submission `idx` that holds it completed
    /// (waiting for it only). None if the reading failed or the counter ran backwards.
    pub(crate) fn read(&self, ctx: &GpuContext, idx: wgpu::SubmissionIndex) -> Option<f64> {
        let mut t: Vec<u64> = Vec::with_capacity(2);
        ctx.read_submitted(idx, &self.staging, 2 * u64::from(wgpu::QUERY_SIZE), &mut t)
            .ok()?;
        let (a, b) = (*t.first()?, *t.get(1)?);
        (b >= a).then(|| (b - a) as f64 * self.period_ns * 1e-9)
    }
}

/// An error and all its sources, `a: b: c` (wgpu puts the cause of a validation error in the
/// source chain, not in the top-level message).
pub(crate) fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let t = c.to_string();
        if !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        src = c.source();
    }
    s
}

/// The limits of the chunking tests: a 128 MiB storage binding, 256 MiB buffers.
#[cfg(test)]
pub(crate) fn test_limits() -> wgpu::Limits {
    wgpu::Limits {
        max_storage_buffer_binding_size: 128 << 20,
        max_buffer_size: 256 << 20,
        ..wgpu::Limits::downlevel_defaults()
    }
}
