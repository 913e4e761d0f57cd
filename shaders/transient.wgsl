// bristle: the nonlinear full-contact-patch transient model (11.146), (11.153)-(11.154),
// f32, one workgroup per case, the patch's nodes across the invocations.
//
// Mirrors src/transient/full_patch.rs step for step: nodes x_j = a - j dx, ds = dx so that
// advection is the exact shift e_{j+1}(s + ds) = e_j(s) - rho ds; each step solves the
// carcass balance F(rho) - F(s) = w (rho - sigma) ds for rho by a bracketed secant
// (Illinois, stopped once the root is resolved in f32), where F(rho) needs the first node
// with k|e| >= mu p (a workgroup atomicMin), the trapezoid sum of the adhesion stress (a
// workgroup tree reduction) and the exact sliding integral. The bracket [-span, span],
// span = 1 + |rho_prev| + |sigma| >= 1 > sigma_s, holds without widening: at -span every
// node slides with positive stress, so F(-span) = mu Fz >= F(s) and the residual is > 0
// (and < 0 at +span).
//
// Long runs are split into passes of at most a few dozen steps (some drivers stop or kill
// long-running invocations): the state of each case (e at the nodes, F, the last rho) is kept
// in a storage buffer between passes, and `Chunk` (a dynamic-offset uniform) says which
// steps a pass marches.
//
// Host structs are kept in sync with src/gpu/transient.rs (GpuTransientParams, GpuCase,
// GpuChunk).

struct Params {
    cells: u32,     // N: nodes 0..=N
    steps: u32,     // steps per case (output has steps + 1 samples)
    count: u32,     // cases in this dispatch
    _pad0: u32,
    a: f32,         // half-length, m
    two_b: f32,     // 2b, m
    k: f32,         // bristle stiffness along the direction, N/m^3
    w: f32,         // carcass stiffness along the direction, N/m
    mu_p0: f32,     // mu p0, Pa
    dx: f32,        // cell width = ds, m
    _pad1: f32,
    _pad2: f32,
}

struct Case {
    kind: u32,      // 0 step, 1 sine
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    value: f32,     // step height or sine amplitude
    wavelength: f32,
    offset: f32,
    _pad3: f32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> cases: array<Case>;
// (rho, F) at s = 0, ds, ..., steps ds for each case, case-major, then one row
// (evaluations of F(rho) in the whole run, 0): stride steps + 2.
@group(0) @binding(2) var<storage, read_write> outs: array<vec2<f32>>;

struct Chunk {
    step0: u32,     // first step of this pass (1 = the start: initialize)
    nsteps: u32,    // steps in this pass
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(3) var<uniform> C: Chunk;
// Per case: e at nodes 0..=N, then F, the last rho, the evaluations so far (stride N + 4).
@group(0) @binding(4) var<storage, read_write> state: array<f32>;

const WG: u32 = 256u;
const MAX_NODES: u32 = MAX_CELLS_HOST + 1u;
const ITER: u32 = 40u;

var<workgroup> e_buf: array<f32, 2050>;   // two copies of the nodes, ping-pong
var<workgroup> red: array<f32, WG>;
var<workgroup> js_min: atomic<u32>;
var<workgroup> sh_js: u32;
var<workgroup> sh_val: f32;               // F(rho) of the last evaluation
var<workgroup> sh_rho: f32;               // the rho being evaluated
var<workgroup> sh_sec: array<f32, 8>;     // secant state: a, fa, b, fb, side, f_prev, guess, sigma
var<workgroup> sh_done: u32;              // the root is resolved: stop the iterations
var<workgroup> sh_nev: f32;               // evaluations of F(rho) so far in this case
const F32_EPS: f32 = 1.1920929e-7;

fn sigma_at(c: Case, s: f32) -> f32 {
    if (c.kind == 0u) {
        if (s >= 0.0) { return c.value; }
        return 0.0;
    }
    return c.offset + c.value * sin(6.283185307179586 * s / c.wavelength);
}

fn x_of(j: u32) -> f32 {
    if (j == P.cells) { return -P.a; }
    return P.a - f32(j) * P.dx;
}

fn lim(j: u32) -> f32 {
    let r = x_of(j) / P.a;
    return P.mu_p0 / P.k * max(1.0 - r * r, 0.0);
}

fn prim(x: f32) -> f32 {
    return x - x * x * x / (3.0 * P.a * P.a);
}

// Candidate deflection at node j after a step with slip rho, from the buffer at `src`.
fn cand(src: u32, j: u32, rho: f32) -> f32 {
    if (j == 0u) { return 0.0; }
    return e_buf[src + j - 1u] - rho * P.dx;
}

// F(rho) for the state at `src`: every invocation calls it (barriers inside); the result
// lands in sh_val. When `write` is set, the new state goes to `dst` and the transition
// sign/position are applied.
fn evaluate(lid: u32, src: u32, dst: u32, write: bool) {
    let n = P.cells;
    let rho = workgroupUniformLoad(&sh_rho);
    if (lid == 0u) {
        atomicStore(&js_min, n + 1u);
        sh_nev += 1.0;
    }
    workgroupBarrier();
    for (var j = lid + 1u; j <= n; j += WG) {
        if (abs(cand(src, j, rho)) >= lim(j)) {
            atomicMin(&js_min, j);
        }
    }
    workgroupBarrier();
    if (lid == 0u) { sh_js = atomicLoad(&js_min); }
    let js = workgroupUniformLoad(&sh_js);
    // Trapezoid of the adhesion deflection over the full cells 0..js-1 (or all cells).
    var last = n;
    if (js <= n) { last = js - 1u; }
    var part = 0.0;
    for (var j = lid; j < last; j += WG) {
        part += 0.5 * (cand(src, j, rho) + cand(src, j + 1u, rho)) * P.dx;
    }
    red[lid] = part;
    workgroupBarrier();
    for (var st = WG / 2u; st > 0u; st /= 2u) {
        if (lid < st) { red[lid] += red[lid + st]; }
        workgroupBarrier();
    }
    var sgn = 1.0;
    var xs = -P.a;
    if (lid == 0u) {
        var adh = red[0];
        if (js <= n) {
            let j0 = js - 1u;
            let e0 = cand(src, j0, rho);
            let e1 = cand(src, js, rho);
            let g0 = abs(e0) - lim(j0);
            let g1 = abs(e1) - lim(js);
            var t = 0.0;
            if (g1 - g0 > 0.0) { t = clamp(-g0 / (g1 - g0), 0.0, 1.0); }
            let x0 = x_of(j0);
            let x1 = x_of(js);
            xs = x0 + t * (x1 - x0);
            if (e1 != 0.0) { sgn = sign(e1); } else { sgn = sign(e0); }
            let r = xs / P.a;
            let exs = sgn * P.mu_p0 / P.k * max(1.0 - r * r, 0.0);
            adh += 0.5 * (e0 + exs) * (x0 - xs);
        }
        sh_val = P.two_b * (P.k * adh + sgn * P.mu_p0 * (prim(xs) - prim(-P.a)));
        sh_sec[7] = sgn;
    }
    workgroupBarrier();
    if (write) {
        let sg = sh_sec[7];
        for (var j = lid; j <= n; j += WG) {
            if (j < js) {
                e_buf[dst + j] = cand(src, j, rho);
            } else {
                e_buf[dst + j] = sg * lim(j);
            }
        }
    }
    workgroupBarrier();
}

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) lid: u32) {
    let idx = wid.x + wid.y * nwg.x;
    if (idx >= P.count) {
        return;
    }
    let c = cases[idx];
    let n = P.cells;
    let stride = MAX_NODES;
    let sbase = idx * (n + 4u);
    let base = idx * (P.steps + 2u);
    var f = 0.0;
    let first = C.step0;
    let last = min(C.step0 + C.nsteps - 1u, P.steps);
    if (first == 1u) {
        for (var j = lid; j <= n; j += WG) {
            e_buf[j] = 0.0;
            e_buf[stride + j] = 0.0;
        }
        // s = 0: rho(0) = w sigma(0) / (w + 2bk 2a) (11.147).
        let rho0 = P.w * sigma_at(c, 0.0) / (P.w + P.two_b * P.k * 2.0 * P.a);
        if (lid == 0u) {
            outs[base] = vec2<f32>(rho0, 0.0);
            sh_sec[6] = rho0;
            sh_nev = 0.0;
        }
    } else {
        let src0 = ((first - 1u) % 2u) * stride;
        for (var j = lid; j <= n; j += WG) {
            e_buf[src0 + j] = state[sbase + j];
        }
        f = state[sbase + n + 1u];
        if (lid == 0u) {
            sh_sec[6] = state[sbase + n + 2u];
            sh_nev = state[sbase + n + 3u];
        }
    }
    workgroupBarrier();
    // The last step completed: llvmpipe caps the work of an invocation and silently cuts
    // loops short beyond it, so the host checks this count (kept in outs[base].y, where
    // F(0) = 0 would be) and runs an incomplete case on the CPU.
    var completed = first - 1u;
    for (var step = first; step <= last; step++) {
        let src = ((step - 1u) % 2u) * stride;
        let dst = (step % 2u) * stride;
        let sig = sigma_at(c, (f32(step - 1u) + 0.5) * P.dx);
        // Bracket.
        if (lid == 0u) {
            let span = 1.0 + abs(sh_sec[6]) + abs(sig);
            sh_sec[0] = -span;
            sh_sec[2] = span;
            sh_sec[5] = f;
            sh_rho = -span;
        }
        evaluate(lid, src, dst, false);
        if (lid == 0u) {
            sh_sec[1] = sh_val - sh_sec[5] - P.w * (sh_sec[0] - sig) * P.dx;
            sh_rho = sh_sec[2];
        }
        evaluate(lid, src, dst, false);
        if (lid == 0u) {
            sh_sec[3] = sh_val - sh_sec[5] - P.w * (sh_sec[2] - sig) * P.dx;
            sh_sec[4] = 0.0;
        }
        // Illinois iterations until the root is resolved in f32 (at most ITER): invocation 0
        // decides, every invocation reads the flag (uniform control flow).
        if (lid == 0u) { sh_done = 0u; }
        for (var it = 0u; it < ITER; it++) {
            if (workgroupUniformLoad(&sh_done) == 1u) { break; }
            if (lid == 0u) {
                let a = sh_sec[0];
                let fa = sh_sec[1];
                let b = sh_sec[2];
                let fb = sh_sec[3];
                var x = 0.5 * (a + b);
                if (fb != fa) {
                    let xx = (a * fb - b * fa) / (fb - fa);
                    if (xx > a && xx < b) { x = xx; }
                }
                sh_rho = x;
            }
            evaluate(lid, src, dst, false);
            if (lid == 0u) {
                let x = sh_rho;
                let fx = sh_val - sh_sec[5] - P.w * (x - sig) * P.dx;
                if (fx > 0.0) {
                    sh_sec[0] = x;
                    sh_sec[1] = fx;
                    if (sh_sec[4] == 1.0) { sh_sec[3] *= 0.5; }
                    sh_sec[4] = 1.0;
                } else if (fx < 0.0) {
                    sh_sec[2] = x;
                    sh_sec[3] = fx;
                    if (sh_sec[4] == -1.0) { sh_sec[1] *= 0.5; }
                    sh_sec[4] = -1.0;
                } else {
                    sh_sec[0] = x;
                    sh_sec[2] = x;
                    sh_sec[1] = 0.0;
                    sh_sec[3] = 0.0;
                }
                // Resolved: the residual at the rounding of the forces it is made of, or the
                // bracket at the resolution of ρ (where F jumps, the secant closes on the jump).
                let scale = abs(sh_val) + abs(sh_sec[5]) + P.w * P.dx * (abs(x) + abs(sig));
                let width = sh_sec[2] - sh_sec[0];
                if (abs(fx) <= 8.0 * F32_EPS * scale
                    || width <= 4.0 * F32_EPS * (abs(sh_sec[0]) + abs(sh_sec[2]))) {
                    sh_done = 1u;
                }
            }
        }
        // The root: the last evaluated point, or the bracket's midpoint once it collapsed.
        if (lid == 0u) {
            var x = sh_rho;
            if (!(x >= sh_sec[0] && x <= sh_sec[2])) { x = 0.5 * (sh_sec[0] + sh_sec[2]); }
            sh_rho = x;
        }
        evaluate(lid, src, dst, true);
        // The carcass update (see src/transient/full_patch.rs).
        f = f + P.w * (workgroupUniformLoad(&sh_rho) - sig) * P.dx;
        if (lid == 0u) {
            let r = sh_rho;
            outs[base + step] = vec2<f32>(r, f);
            sh_sec[6] = r;
        }
        workgroupBarrier();
        completed = step;
    }
    if (lid == 0u) {
        outs[base].y = f32(completed);
    }
    // Keep the state for the next pass.
    let fin = (last % 2u) * stride;
    for (var j = lid; j <= n; j += WG) {
        state[sbase + j] = e_buf[fin + j];
    }
    if (lid == 0u) {
        state[sbase + n + 1u] = f;
        state[sbase + n + 2u] = sh_sec[6];
        state[sbase + n + 3u] = sh_nev;
        // After the trace: the evaluations of F(rho) so far (the host reads the last pass's).
        outs[base + P.steps + 1u] = vec2<f32>(sh_nev, 0.0);
    }
}
