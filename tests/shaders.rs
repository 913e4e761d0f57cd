//! Shader validation with naga, no device needed.

fn validate_with(src: &str, caps: naga::valid::Capabilities) {
    let module = match naga::front::wgsl::parse_str(src) {
        Ok(m) => m,
        Err(e) => panic!("{}", e.emit_to_string(src)),
    };
    let mut v = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    if let Err(e) = v.validate(&module) {
        panic!("{}", e.emit_to_string(src));
    }
}

fn validate(src: &str) {
    validate_with(src, naga::valid::Capabilities::default());
}

#[test]
fn steady_shader_parses_and_validates_in_both_precisions() {
    use bristle::gpu::steady::{layouts, steady_source_layout, Precision};
    // Every layout an adapter can get, the engine's build and the counting build.
    for (p, caps) in [
        (Precision::F32, naga::valid::Capabilities::default()),
        (Precision::F64, naga::valid::Capabilities::FLOAT64),
    ] {
        for &l in layouts(p) {
            for counting in [false, true] {
                validate_with(&steady_source_layout(p, counting, l), caps);
            }
        }
    }
}

#[test]
fn general_shader_parses_and_validates_in_both_precisions() {
    use bristle::gpu::general::general_source;
    use bristle::gpu::steady::Precision;
    validate(&general_source(Precision::F32));
    validate_with(
        &general_source(Precision::F64),
        naga::valid::Capabilities::FLOAT64,
    );
}

#[test]
fn transient_shader_parses_and_validates() {
    validate(&bristle::gpu::transient::transient_source());
}

/// Size and field offsets of every host struct shared with WGSL, against naga's layout, in
/// both precisions of the steady and general shaders, and for the transient shader.
#[test]
fn host_structs_match_naga_layout() {
    use bristle::gpu::steady::{
        steady_source, GpuOut, GpuOut64, GpuParams, GpuParams64, GpuSlip, GpuSlip64, Precision,
    };
    use bristle::gpu::transient::{GpuCase, GpuChunk, GpuTransientParams};
    use std::mem::{offset_of, size_of};
    fn layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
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
    }
    macro_rules! check {
        ($module:expr, $wgsl:literal, $host:ty, [$($field:ident),* $(,)?]) => {{
            let (span, members) = layout($module, $wgsl);
            assert_eq!(span as usize, size_of::<$host>(), "size of {}", $wgsl);
            let host: Vec<(String, u32)> =
                vec![$((stringify!($field).to_string(), offset_of!($host, $field) as u32)),*];
            assert_eq!(members, host, "fields of {}", $wgsl);
        }};
    }
    let m32 = naga::front::wgsl::parse_str(&steady_source(Precision::F32)).unwrap();
    let m64 = naga::front::wgsl::parse_str(&steady_source(Precision::F64)).unwrap();
    // The steady shader's structs, the same fields in both precisions.
    macro_rules! check_steady {
        ($module:expr, $params:ty, $slip:ty, $out:ty) => {{
            check!(
                $module,
                "Params",
                $params,
                [
                    shape,
                    model,
                    steps,
                    panels,
                    nodes,
                    count,
                    iso,
                    cf_nodes,
                    mode,
                    write_edges,
                    c_panels,
                    c_pad,
                    a,
                    b,
                    n_exp,
                    p0,
                    mu0,
                    mu1,
                    kx,
                    ky,
                    jump,
                    jump_cap
                ]
            );
            check!($module, "SlipIn", $slip, [sx, sy, phi, _pad]);
            check!(
                $module,
                "SlipOut",
                $out,
                [
                    fx, fy, mz_d, adh_area, lines, splits, _pad0, _pad1, s_fx, s_fy, s_mz, l_fx,
                    l_fy, l_mz, _pad2, _pad3
                ]
            );
        }};
    }
    check_steady!(&m32, GpuParams, GpuSlip, GpuOut);
    check_steady!(&m64, GpuParams64, GpuSlip64, GpuOut64);
    let mt = naga::front::wgsl::parse_str(&bristle::gpu::transient::transient_source()).unwrap();
    check!(
        &mt,
        "Params",
        GpuTransientParams,
        [cells, steps, count, _pad0, a, two_b, k, w, mu_p0, dx, _pad1, _pad2]
    );
    check!(
        &mt,
        "Case",
        GpuCase,
        [kind, _pad0, _pad1, _pad2, value, wavelength, offset, _pad3]
    );
    check!(&mt, "Chunk", GpuChunk, [step0, nsteps, _pad0, _pad1]);
    use bristle::gpu::general::{general_source, GpuGeneralParams, GpuTire, GpuTire64};
    macro_rules! check_tire {
        ($module:expr, $tire:ty) => {
            check!(
                $module,
                "Tire",
                $tire,
                [h, kx, ky, mu0, mu1, p0, wx, wy, area, fz, tol, step_tol]
            )
        };
    }
    let g32 = naga::front::wgsl::parse_str(&general_source(Precision::F32)).unwrap();
    let g64 = naga::front::wgsl::parse_str(&general_source(Precision::F64)).unwrap();
    check_tire!(&g32, GpuTire);
    check_tire!(&g64, GpuTire64);
    for p in [Precision::F32, Precision::F64] {
        let mg = naga::front::wgsl::parse_str(&general_source(p)).unwrap();
        check!(
            &mg,
            "Params",
            GpuGeneralParams,
            [
                lines, stride, steps, count, start, aniso, lines_at, dtau_at, drive_at, state_at,
                budget, stop, step_at, pad0, pad1, pad2
            ]
        );
    }
}

/// The codes shared with the shaders are the ones the shaders use: no bare literal of a
/// shape, sliding model or point status is left in the sources.
#[test]
fn shaders_use_the_shared_codes() {
    let src: String = bristle::gpu::compose::STEADY_STAGES
        .iter()
        .map(|s| s.text)
        .collect();
    for bare in [
        "P.shape == 0u",
        "P.shape == 1u",
        "P.shape == 2u",
        "P.model == 0u",
        "P.model == 1u",
        "P.model == 2u",
        "0xffffffffu",
    ] {
        assert!(!src.contains(bare), "shaders/steady/ uses `{bare}`");
    }
    for name in [
        "SHAPE_RECTANGLE",
        "SHAPE_ELLIPSE",
        "MODEL_ALGEBRAIC",
        "MODEL_FICTITIOUS_LINEAR",
        "STATUS_UNFINISHED",
        "MAX_LINES_HOST",
    ] {
        assert!(src.contains(name), "shaders/steady/ does not use {name}");
    }
    assert!(include_str!("../shaders/transient.wgsl").contains("MAX_CELLS_HOST"));
}

/// The steady shader's layouts (naga's layout of their workgroup variables): the counting
/// build takes what the engine's does, the last fits the 16 KiB every adapter has, and an
/// adapter gets the first that fits its limit.
#[test]
fn steady_layouts_fit_their_memory() {
    use bristle::gpu::steady::{
        layout_for, layouts, steady_source_layout, workgroup_bytes, Precision,
    };
    for p in [Precision::F32, Precision::F64] {
        let mut bytes = Vec::new();
        for &l in layouts(p) {
            let b = workgroup_bytes(&steady_source_layout(p, false, l)).unwrap();
            let c = workgroup_bytes(&steady_source_layout(p, true, l)).unwrap();
            println!("{p:?} {l:?}: {b} bytes");
            assert_eq!(b, c, "{p:?} {l:?}");
            bytes.push(b);
        }
        let last = *bytes.last().unwrap();
        assert!(last <= 16_384, "{p:?}: the last layout takes {last} bytes");
        assert!(bytes[0] > 16_384, "{p:?}: the fullest layout fits 16 KiB");
        assert_eq!(layout_for(p, 1 << 20, false), layouts(p)[0]);
        assert!(layout_for(p, 1 << 20, true).points <= bristle::gpu::steady::software_points(p));
        let at16 = layout_for(p, 16_384, false);
        let i = layouts(p).iter().position(|&l| l == at16).unwrap();
        assert!(bytes[i] <= 16_384 && bytes[..i].iter().all(|&b| b > 16_384));
    }
}
