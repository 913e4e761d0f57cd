// bristle steady shader, stage bindings: the host's records and the bindings; the
// constants every stage uses. CPU twin: src/gpu/steady.rs (GpuParams, GpuSlip, GpuOut: the
// host side). The stages (shaders/steady/*.wgsl) are composed in the order of
// src/gpu/compose.rs (STEADY_STAGES), after the preludes: the codes, the layout constants
// and the precision (shaders/prelude/real_f32.wgsl or real_f64.wgsl).
//
// The steady-state line marcher (real), PTS slip points per workgroup.
//
// Mirrors src/steady/line.rs (the CPU reference, f64) and the line placement of
// src/steady/patch.rs: the same state machine (closed-form adhesion (11.58), the exact
// transition root (11.60)-(11.61), the stable sliding update in tau = int dx/p, re-adhesion
// (11.68), full sliding from the leading edge), the same Gauss-Legendre lines, and the same
// splits of the y-integral where the line force jumps. Each invocation marches lines;
// the workgroup reduces their forces with compensated sums.
//
// Inside a line every quantity is made dimensionless, so that real is comfortable:
// u = x/x0, p^ = p/p0 = 1 - u^2, eps = e/x0, kappa = K x0/p0, phi^ = phi x0; the stress is
// p0 kappa eps and the line force per unit width is p0 x0 times the u-integral.
//
// Host structs are kept in sync with src/gpu/steady.rs (GpuParams, GpuSlip, GpuOut);
// a test checks their layout against naga's reflection of the composed shader.

struct Params {
    shape: u32,     // SHAPE_RECTANGLE, SHAPE_ELLIPSE, SHAPE_SUPERELLIPSE
    model: u32,     // MODEL_EXACT (11.62), MODEL_FICTITIOUS_LINEAR (11.69), MODEL_ALGEBRAIC (11.70)
    steps: u32,     // sliding steps per line length
    panels: u32,    // uniform panels across the width
    nodes: u32,     // Gauss-Legendre lines per panel
    count: u32,     // slip points in this dispatch
    iso: u32,       // 1 when kx == ky
    cf_nodes: u32,  // Gauss nodes per piece on the phi = 0 path
    mode: u32,      // 0 the solution; 1 the march companion, 2 the lines companion (see main)
    write_edges: u32, // mode 0: 1 with the estimate (each point's edges to `edges`, the closed
                      // form's companion)
    c_panels: u32,  // mode 2: the companion's uniform panels (half the panels; 2 where one)
    c_pad: u32,
    a: real,
    b: real,
    n_exp: real,
    p0: real,
    mu0: real,
    mu1: real,
    kx: real,
    ky: real,
    jump: real,     // the jump search's allowance (as the CPU's jump_allowance), N
    jump_cap: real, // the bracket width below which it may stop early (jump_cap)
}

struct SlipIn {
    sx: real,
    sy: real,
    phi: real,
    _pad: real,
}

struct SlipOut {
    fx: real,
    fy: real,
    mz_d: real,
    adh_area: real,
    lines: u32,
    splits: u32,
    _pad0: u32,
    _pad1: u32,
    // The error estimate's companions (modes 1 and 2; the solution's forces until then):
    // (F_x, F_y, M_z^D) of the same lines at the companion's steps, and of the half-panel
    // pieces at the steps (the CPU's `companions`).
    s_fx: real,
    s_fy: real,
    s_mz: real,
    l_fx: real,
    l_fy: real,
    l_mz: real,
    _pad2: real,
    _pad3: real,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> slips: array<SlipIn>;
@group(0) @binding(2) var<storage, read_write> outs: array<SlipOut>;
// Gauss-Legendre (node, weight) on [-1, 1]: first the `nodes` rule, then the `cf_nodes` rule,
// then the rule of cf_nodes / 2 (the closed form's estimate).
@group(0) @binding(3) var<storage, read> gl: array<vec2<real>>;
// Each point's edges (MAX_EDGES a point, up to map_hi()): written by the solution (mode 0 with
// P.write_edges), read by its companions (modes 1, 2).
@group(0) @binding(4) var<storage, read_write> edges: array<real>;

const WG: u32 = 32u;
const PI_2: real = 1.5707963267948966;
const MAX_ZONES: u32 = 64u;
const MAX_EDGES: u32 = MAX_EDGES_HOST;
const MAX_LINES: u32 = MAX_LINES_HOST;
const MAX_LE: u32 = 257u;
const MAX_NEW: u32 = 16u;
const BIG: real = 1e30;
