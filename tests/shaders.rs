//! Shader validation with naga, no device needed.

fn validate(src: &str) {
    let module = match naga::front::wgsl::parse_str(src) {
        Ok(m) => m,
        Err(e) => panic!("{}", e.emit_to_string(src)),
    };
    let mut v = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    );
    if let Err(e) = v.validate(&module) {
        panic!("{}", e.emit_to_string(src));
    }
}

#[test]
fn steady_shader_parses_and_validates() {
    validate(include_str!("../shaders/steady.wgsl"));
}

#[test]
fn transient_shader_parses_and_validates() {
    validate(include_str!("../shaders/transient.wgsl"));
}

/// Size and field offsets of every host struct shared with WGSL, against naga's layout.
#[test]
fn host_structs_match_naga_layout() {
    use bristle::gpu::steady::{GpuOut, GpuParams, GpuSlip};
    use std::mem::{offset_of, size_of};
    let src = include_str!("../shaders/steady.wgsl");
    let module = naga::front::wgsl::parse_str(src).unwrap();
    let layout = |name: &str| -> (u32, Vec<(String, u32)>) {
        for (_, ty) in module.types.iter() {
            if ty.name.as_deref() == Some(name) {
                if let naga::TypeInner::Struct { members, span } = &ty.inner {
                    return (
                        *span,
                        members
                            .iter()
                            .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                            .collect(),
                    );
                }
            }
        }
        panic!("struct {name} not in the shader");
    };
    macro_rules! check {
        ($wgsl:literal, $host:ty, [$($field:ident),* $(,)?]) => {{
            let (span, members) = layout($wgsl);
            assert_eq!(span as usize, size_of::<$host>(), "size of {}", $wgsl);
            let host: Vec<(String, u32)> =
                vec![$((stringify!($field).to_string(), offset_of!($host, $field) as u32)),*];
            assert_eq!(members, host, "fields of {}", $wgsl);
        }};
    }
    check!(
        "Params",
        GpuParams,
        [
            shape, model, steps, panels, nodes, count, iso, cf_nodes, a, b, n_exp, p0, mu0, mu1,
            kx, ky
        ]
    );
    check!("SlipIn", GpuSlip, [sx, sy, phi, _pad]);
    check!(
        "SlipOut",
        GpuOut,
        [fx, fy, mz_d, adh_area, lines, splits, _pad0, _pad1]
    );
}
