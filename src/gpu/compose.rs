//! The one composer of bristle's shaders: each shader is its preludes (the shared codes of
//! [`super::codes`], layout constants from the host, the precision `real` of
//! `shaders/prelude/`) followed by its stage files, joined in a fixed order, each part
//! preceded by a line naming its file (so that a compiler message's context says which stage
//! it is in). WGSL declarations at module scope may come in any order, so a stage file is a
//! plain slice of the shader: no import syntax, no preprocessing, nothing to build.
//!
//! naga_oil (0.23, on naga 30), the `#import` composer of the Bevy engine, was weighed
//! against this join: it resolves imports between modules with name mangling and
//! conditional compilation, but adds 16 crates to bristle's build (regex, tracing,
//! data-encoding, pp-rs, a second codespan-reporting, …: 152 CPU-seconds of compile units)
//! and its composition of the steady shader took 162 ms against naga's 26 ms parse of the
//! joined text (the join itself: 6 µs); bristle's stages have one fixed order and no
//! conditional code, which the join gives for nothing.

use crate::adapter::Precision;

/// A part of a shader: its file under `shaders/` and its text.
#[derive(Debug, Clone, Copy)]
pub struct Stage {
    /// The path under `shaders/`.
    pub path: &'static str,
    /// The WGSL text.
    pub text: &'static str,
}

macro_rules! stage {
    ($path:literal) => {
        Stage {
            path: $path,
            text: include_str!(concat!("../../shaders/", $path)),
        }
    };
}

/// The precision prelude: `alias real = f32;` and the f32 builtins.
pub const REAL_F32: Stage = stage!("prelude/real_f32.wgsl");
/// The precision prelude: `alias real = f64;` and the f64 transcendental functions.
pub const REAL_F64: Stage = stage!("prelude/real_f64.wgsl");

/// The stages of the steady line marcher, in order (each names its CPU twin in its header).
pub const STEADY_STAGES: [Stage; 10] = [
    stage!("steady/bindings.wgsl"),
    stage!("steady/shape.wgsl"),
    stage!("steady/poly.wgsl"),
    stage!("steady/line.wgsl"),
    stage!("steady/closed_form.wgsl"),
    stage!("steady/workgroup.wgsl"),
    stage!("steady/merge.wgsl"),
    stage!("steady/search.wgsl"),
    stage!("steady/march.wgsl"),
    stage!("steady/main.wgsl"),
];

/// The general transient's kernel.
pub const GENERAL: Stage = stage!("general.wgsl");
/// The full-patch transient's kernel (f32).
pub const TRANSIENT: Stage = stage!("transient.wgsl");

/// The precision prelude of `p`.
pub fn real(p: Precision) -> Stage {
    match p {
        Precision::F32 => REAL_F32,
        Precision::F64 => REAL_F64,
    }
}

/// A shader: `host` (constants the host generates: codes, layout) and then the `stages`,
/// each after a line `// ---- shaders/<path>`.
pub fn compose(host: &str, stages: &[Stage]) -> String {
    let len = host.len() + stages.iter().map(|s| s.text.len() + 64).sum::<usize>();
    let mut out = String::with_capacity(len);
    out.push_str(host);
    for s in stages {
        if !out.is_empty() && !out.ends_with('\n') {
            out.push('\n');
        }
        out.push_str("// ---- shaders/");
        out.push_str(s.path);
        out.push('\n');
        out.push_str(s.text);
    }
    out
}

/// The steady shader's stages after the precision prelude of `p`.
pub fn steady_stages(p: Precision) -> Vec<Stage> {
    std::iter::once(real(p)).chain(STEADY_STAGES).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_are_joined_in_order_with_their_names() {
        let s = compose("const A: u32 = 1u;", &[REAL_F32, STEADY_STAGES[0]]);
        assert!(s.starts_with("const A: u32 = 1u;\n// ---- shaders/prelude/real_f32.wgsl\n"));
        let a = s.find("alias real = f32;").unwrap();
        let b = s.find("// ---- shaders/steady/bindings.wgsl").unwrap();
        assert!(a < b);
        // Every stage names its CPU twin (or, the first, the host side).
        for st in STEADY_STAGES {
            assert!(st.text.contains("CPU twin: src/"), "{}", st.path);
        }
    }
}
