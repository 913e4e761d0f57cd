//! Which engine solves, what the GPU engine runs on and in what arithmetic: plain data, defined whether or not
//! the `gpu` feature (wgpu) is built, so that the engine API is the same in both builds.

/// What kind of adapter wgpu found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AdapterSummary {
    /// Adapter name as the driver reports it (e.g. "llvmpipe (LLVM 15.0.7, 256 bits)").
    pub name: String,
    /// Backend ("Vulkan", "Metal", …).
    pub backend: String,
    /// Device type ("DiscreteGpu", "Cpu", …).
    pub device_type: String,
    /// Driver name and version.
    pub driver: String,
    /// Whether this is a software rasterizer (lavapipe, llvmpipe, WARP).
    pub software: bool,
    /// Whether it has SHADER_F64 (the f64 GPU engine).
    pub f64: bool,
    /// Whether it has TIMESTAMP_QUERY (kernel-side timing of the GPU engine).
    pub timestamps: bool,
    /// Workgroup memory of a compute shader, bytes (the steady kernel's slip points per
    /// workgroup are chosen from it).
    pub workgroup_memory: u32,
}

/// Arithmetic precision of the GPU engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// f32: every adapter.
    #[default]
    F32,
    /// f64: adapters with `SHADER_F64` (lavapipe, most desktop and datacenter Vulkan drivers).
    F64,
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
