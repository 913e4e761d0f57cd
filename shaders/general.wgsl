// bristle: the general transient brush model (11.49)-(11.51) in batches; written in `real`
// (f32, or f64 with SHADER_F64; the precision prelude comes first).
//
// Mirrors src/transient/general.rs step for step. One workgroup per case; the lines of the
// patch across the invocations (line l on invocation l mod WG), each invocation marching
// its lines node by node: every node of the new field comes from the node before it in the
// old field (the exact shift along the characteristics, Δs = h), through adhesion (11.49),
// the sliding update (11.50) or the switch between them, and the line's integrals (force,
// moment, adhesion length, dF/dρ, and the sum of |t| that bounds the rounding of the sums)
// are taken in the same march. The patch totals are reduced over the workgroup (a fixed
// tree in workgroup memory: the same order every run). Invocation 0 runs the carcass Newton
// (11.51) of the step — the same iteration, backtracking and chord fallback as the CPU —
// as a small state machine whose next trial ρ it broadcasts; every invocation evaluates it.
//
// Memory: the field (e and the sliding flag at every node, two copies: the old field and
// the new) lives in storage buffers, node-major so that the lines of a case are adjacent:
// index ((case·2 + copy)·stride + m)·L + l. A run is marched in passes (llvmpipe caps the
// loop work of an invocation; some drivers stop long invocations): a pass goes on while its
// budget of evaluations holds a step's worst case, and each case keeps its own state between
// passes (the field, q, ρ, the steps done), so the host dispatches passes until every case
// is done. A march cut short is flagged, and the host runs that case on the CPU, as it
// does a case with a non-finite row.
//
// Host layout: src/gpu/general.rs (GpuGeneralParams, GpuTire, the offsets into RO, the row
// layout).

struct Params {
    lines: u32,      // L
    stride: u32,     // node slots per line (the longest line's M + 1)
    steps: u32,      // rows per case in OUT and inputs in RO, less one
    count: u32,      // cases in this dispatch
    start: u32,      // 0 the undeformed tire, 1 the steady state at the first input
    aniso: u32,      // 1 when kx != ky
    lines_at: u32,   // offset of the lines in RO
    dtau_at: u32,    // offset of dtau in RO
    drive_at: u32,   // offset of the inputs in RO
    state_at: u32,   // offset of the per-case u32 state in FU
    budget: u32,     // evaluations per pass (llvmpipe's cap on an invocation's loop work)
    stop: u32,       // the last step to march in this pass (a snapshot's, or steps)
    step_at: u32,    // offset in FU of each case's (base, target): it marches steps
                     // base + 1 ..= target, its inputs and rows at k - base (a whole run:
                     // 0 and steps; a stepped batch: the cells of this call)
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// The tire and the run's tolerances (GpuTire on the host).
struct Tire {
    h: real,         // node spacing, m
    kx: real,
    ky: real,
    mu0: real,
    mu1: real,
    p0: real,
    wx: real,        // W of (11.147)
    wy: real,
    area: real,      // the patch area of the lines
    fz: real,
    tol: real,       // the Newton tolerance on the force balance, N
    step_tol: real,  // a few ulps
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(5) var<uniform> T: Tire;
// The lines
// (8 each: y, x0, wy, M, r), dtau[l·stride + m], and the inputs of each case
// ((steps + 1) × 3: (σx, σy, φ) at s = 0, then at the midpoint of each step).
@group(0) @binding(1) var<storage, read> RO: array<real>;
@group(0) @binding(2) var<storage, read_write> FE: array<vec2<real>>;
// Node flags (the same index as FE: bit 0 sliding, bit 1 broken in this step's cascade,
// bit 2 held beyond the static limit), then 4 per case: parity, completed steps, unbalanced
// steps, flags (1: started, 2: a loop was cut short). Zero before the first pass.
@group(0) @binding(3) var<storage, read_write> FU: array<u32>;
// 4 per case (q, ρ) between passes, then the rows, 8 per sample: ρx, ρy, Fx, Fy, M_z^D,
// adhesion area, Newton iterations, best residual.
@group(0) @binding(4) var<storage, read_write> OUT: array<real>;

const WG: u32 = 64u;
const MAX_NEWTON: u32 = 60u;
const PI_G: real = 3.141592653589793;

// The patch totals: Fx, Fy, M_z^D, adhesion area, dF/dρ (row-major), Σ|t| dA, and the
// bristles held adhering beyond the static limit (falling friction's cascade).
struct Sums {
    f: vec2<real>,
    mz: real,
    adh: real,
    jac: vec4<real>,
    abs_t: real,
    over: u32,
}

struct Node {
    e: vec2<real>,
    t: vec2<real>,     // the trial e*
    d: vec4<real>,     // de/dρ, row-major
    sl: bool,
    over: bool,        // held adhering beyond the static limit
}

struct Line {
    y: real,
    x0: real,
    wy: real,
    m: u32,
    r: real,
}

var<workgroup> red_a: array<vec4<real>, 64>;   // Fx, Fy, M_z^D, adhesion
var<workgroup> red_b: array<vec4<real>, 64>;   // dF/dρ
var<workgroup> red_c: array<real, 64>;         // Σ|t| dA
var<workgroup> sh_sum: Sums;
// Evaluations in this pass (invocation 0).
var<workgroup> sh_evals: u32;
var<workgroup> sh_rho: vec2<real>;
var<workgroup> sh_go: u32;
var<workgroup> sh_bad: atomic<u32>;
// Bristles held beyond the static limit in this evaluation.
var<workgroup> sh_over: atomic<u32>;
// How an evaluation treats the broken flags of the new field (bit 1 of FU; bit 2 is `over`):
// 0 the step's first (a bristle beyond the static limit breaks, and is flagged broken), 1 as
// they stand, 2 also break those `over`.
var<workgroup> sh_mode: u32;

// The tire, read once per invocation.
var<private> h: real;
var<private> kx: real;
var<private> ky: real;
var<private> mu0: real;
var<private> mu1: real;
var<private> p0: real;
var<private> wc: vec2<real>;
var<private> area: real;
var<private> fz: real;
var<private> tol: real;
var<private> step_tol: real;

fn line_of(l: u32) -> Line {
    let b = P.lines_at + 8u * l;
    return Line(RO[b], RO[b + 1u], RO[b + 2u], u32(RO[b + 3u] + 0.5), RO[b + 4u]);
}

fn fidx(c: u32, copy: u32, m: u32, l: u32) -> u32 {
    return ((c * 2u + copy) * P.stride + m) * P.lines + l;
}

fn x_at(ln: Line, m: u32) -> real {
    return ln.x0 - real(m) * h;
}

fn p_at(ln: Line, x: real) -> real {
    let r = x / ln.x0;
    return max(p0 * (1.0 - r * r), 0.0);
}

// p_s = dp/ds at x on line ln (Patch::ps), Pa/m.
fn ps_at(ln: Line, x: real) -> real {
    return 2.0 * p0 * x / (ln.x0 * ln.x0);
}

// ε at x on a bristle's path from ε at the step's midpoint xm (eps_along).
fn eps_at(eps: vec2<real>, phi: real, xm: real, x: real) -> vec2<real> {
    return vec2<real>(eps.x, eps.y - (x - xm) * phi);
}

// τ = ∫ ds/p from x1 to x2 < x1 on line ln (Patch::tau_between), m/Pa.
fn tau_between(ln: Line, x1: real, x2: real) -> real {
    return (ln.x0 / p0) * (atanh_c(x1 / ln.x0) - atanh_c(x2 / ln.x0));
}

// artanh(u), u clamped inside (−1, 1) (Patch::dtau's).
fn atanh_c(u: real) -> real {
    let v = clamp(u, -ATANH_LIM_R, ATANH_LIM_R);
    return 0.5 * log_r((1.0 + v) / (1.0 - v));
}

fn norm_k(e: vec2<real>) -> real {
    return len_r(vec2<real>(kx * e.x, ky * e.y));
}

// The sliding return of the trial t onto |K e| = c (|K t| > c): e, with de/de* in d.
struct Proj {
    e: vec2<real>,
    d: vec4<real>,
}

fn project(t: vec2<real>, c: real) -> Proj {
    if (P.aniso == 0u) {
        let n = len_r(t);
        let s = c / (kx * n);
        let u = t / n;
        return Proj(s * t, vec4<real>(s * (1.0 - u.x * u.x), -s * u.x * u.y,
                                       -s * u.x * u.y, s * (1.0 - u.y * u.y)));
    }
    // e* = (c K^-1 + δ I) u, |u| = 1: g(δ) = Σ (t_i / (c/k_i + δ))^2 - 1 = 0, convex and
    // decreasing, by Newton from the lower bound max(0, |t| − max a0) of the root (eight
    // steps unrolled: llvmpipe caps an invocation's loop work; see Patch::project).
    let a0 = vec2<real>(c / kx, c / ky);
    var delta = max(len_r(t) - max(a0.x, a0.y), 0.0);
    delta = project_step(t, a0, delta);
    delta = project_step(t, a0, delta);
    delta = project_step(t, a0, delta);
    delta = project_step(t, a0, delta);
    delta = project_step(t, a0, delta);
    delta = project_step(t, a0, delta);
    delta = project_step(t, a0, delta);
    delta = project_step(t, a0, delta);
    let q = a0 + vec2<real>(delta, delta);
    let u = t / q;
    let ai = u / q;
    let den = dot(u, ai);
    let r = a0 / q;
    return Proj(a0 * u, vec4<real>(r.x * (1.0 - u.x * ai.x / den), -r.x * u.x * ai.y / den,
                                   -r.y * u.y * ai.x / den, r.y * (1.0 - u.y * ai.y / den)));
}

// One Newton step of the anisotropic return's g(δ) = 0 (a fixed point once converged).
fn project_step(t: vec2<real>, a0: vec2<real>, delta: real) -> real {
    let q = a0 + vec2<real>(delta, delta);
    let u = t / q;
    let g = dot(u, u) - 1.0;
    let dg = -2.0 * (u.x * u.x / q.x + u.y * u.y / q.y);
    return max(delta - g / dg, delta);
}

// φ1(z) = (e^z − 1)/z.
fn phi1(z: real) -> real {
    if (abs(z) < 0.1) {
        var p: real = 1.0 / 362880.0;
        p = p * z + 1.0 / 40320.0;
        p = p * z + 1.0 / 5040.0;
        p = p * z + 1.0 / 720.0;
        p = p * z + 1.0 / 120.0;
        p = p * z + 1.0 / 24.0;
        p = p * z + 1.0 / 6.0;
        p = p * z + 0.5;
        return p * z + 1.0;
    }
    if (z < -700.0) { return -1.0 / z; }
    return (exp_r(z) - 1.0) / z;
}

// The anisotropic sliding's f(θ) = dθ/dτ and f'(θ) (see Patch::theta_rate).
fn theta_rate(th: real, eps: vec2<real>, ps: real) -> vec2<real> {
    let u = vec2<real>(cos_r(th), sin_r(th));
    let up = vec2<real>(-u.y, u.x);
    let kuu = u.x * u.x / kx + u.y * u.y / ky;
    let kpp = up.x * up.x / kx + up.y * up.y / ky;
    let kup = u.x * up.x / kx + u.y * up.y / ky;
    let num = dot(up, eps) + mu1 * ps * kup;
    let dnum = -dot(u, eps) + mu1 * ps * (kpp - kuu);
    let den = mu1 * kpp;
    let dden = -2.0 * mu1 * kup;
    return vec2<real>(-num / den, -(dnum * den - num * dden) / (den * den));
}

// One node's step: from the bristle `e_from` (sliding if `was`) at node m − 1 to node m of
// line ln with slip rho and spin phi (Patch::node); `stat`: how a bristle that adhered treats
// the static limit (0 breaks at μ0 p, 1 held adhering, 2 broke in this step's cascade).
fn node(ln: Line, l: u32, m: u32, e_from: vec2<real>, was: bool, stat: u32, rho: vec2<real>, phi: real) -> Node {
    let xm = x_at(ln, m - 1u) - 0.5 * h;
    let eps = vec2<real>(rho.x + ln.y * phi, rho.y - xm * phi);
    let t = e_from - h * eps;
    let p = p_at(ln, x_at(ln, m));
    let nk = norm_k(t);
    if (was) {
        let k = kinetic(ln, l, m, e_from, eps, phi);
        if (k.ok) { return Node(k.e, t, k.d, k.sliding, false); }
    }
    var slide = false;
    if (was || stat == 2u) {
        slide = nk > mu1 * p;
    } else if (stat == 0u) {
        slide = nk >= mu0 * p && nk > 0.0;
    }
    let adh_d = vec4<real>(-h, 0.0, 0.0, -h);
    if (!slide) {
        let over = stat == 1u && !was && nk >= mu0 * p && nk > 0.0;
        return Node(t, t, adh_d, false, over);
    }
    let c = mu1 * p;
    if (c <= 0.0) {
        return Node(vec2<real>(0.0, 0.0), t, vec4<real>(0.0, 0.0, 0.0, 0.0), true, false);
    }
    if (!was) {
        // Adhesion → sliding on the bristle's path (Patch::slide).
        let r = break_on_path(ln, l, m, e_from, eps, phi, c);
        if (r.ok) {
            let z4 = vec4<real>(0.0, 0.0, 0.0, 0.0);
            return Node(r.e, t, path_jacobian(0u, ln, l, m, e_from, eps, phi, c, z4), true, false);
        }
        // The jump along e* at node m (11.61).
        let s = c / nk;
        let kt = vec2<real>(kx * t.x, ky * t.y);
        let g = vec2<real>(kx * kt.x, ky * kt.y) / (nk * nk);
        let d = vec4<real>(s * (1.0 - t.x * g.x), -s * t.x * g.y,
                           -s * t.y * g.x, s * (1.0 - t.y * g.y));
        return Node(s * t, t, -h * d, true, false);
    }
    // A sliding bristle whose update has no direction (kinetic gave none): the implicit
    // return onto the kinetic limit.
    let pr = project(t, c);
    return Node(pr.e, t, -h * pr.d, true, false);
}

// The end of a bristle's path with ε = `eps` (xy; z 1 where it has one): `kind` 0 the
// path that breaks (break_on_path), 1 the one that adheres again (kinetic_path, where it
// does). WGSL has no closures: path_jacobian's central differences go through this.
fn path_end(kind: u32, ln: Line, l: u32, m: u32, e_from: vec2<real>, eps: vec2<real>, phi: real, c: real) -> vec3<real> {
    if (kind == 0u) {
        let r = break_on_path(ln, l, m, e_from, eps, phi, c);
        return vec3<real>(r.e, select(real(0.0), real(1.0), r.ok));
    }
    let k = kinetic_path(ln, l, m, e_from, eps, phi);
    return vec3<real>(k.e, select(real(0.0), real(1.0), k.ok && !k.sliding));
}

// de/dρ of a path's end by central differences in ε (central_difference): row-major, a
// column where either side has no end keeps `base`'s. No loop: llvmpipe caps the loop work
// of an invocation.
fn path_jacobian(kind: u32, ln: Line, l: u32, m: u32, e_from: vec2<real>, eps: vec2<real>, phi: real, c: real, base: vec4<real>) -> vec4<real> {
    let dl = FD_R * max(len_r(eps), 1e-2);
    var fd = base;
    let dx = vec2<real>(dl, 0.0);
    let dy = vec2<real>(0.0, dl);
    let ax = path_end(kind, ln, l, m, e_from, eps + dx, phi, c);
    let bx = path_end(kind, ln, l, m, e_from, eps - dx, phi, c);
    if (ax.z == 1.0 && bx.z == 1.0) { let col = (ax.xy - bx.xy) / (2.0 * dl); fd.x = col.x; fd.z = col.y; }
    let ay = path_end(kind, ln, l, m, e_from, eps + dy, phi, c);
    let by = path_end(kind, ln, l, m, e_from, eps - dy, phi, c);
    if (ay.z == 1.0 && by.z == 1.0) { let col = (ay.xy - by.xy) / (2.0 * dl); fd.y = col.x; fd.w = col.y; }
    return fd;
}

struct Kin {
    e: vec2<real>,
    d: vec4<real>,
    sliding: bool,
    ok: bool,
}

// A bristle that slid at node m − 1 (Patch::kinetic): e, whether it still slides, de/dρ;
// not ok where the sliding update has no direction.
fn kinetic(ln: Line, l: u32, m: u32, e_from: vec2<real>, eps: vec2<real>, phi: real) -> Kin {
    let k = kinetic_path(ln, l, m, e_from, eps, phi);
    if (!k.ok || k.sliding) { return k; }
    let fd = path_jacobian(1u, ln, l, m, e_from, eps, phi, 0.0, vec4<real>(-h, 0.0, 0.0, -h));
    return Kin(k.e, fd, false, true);
}

// The sliding speed on the kinetic limit (Patch::speed); y 1 where e ≠ 0.
fn speed(e: vec2<real>, eps: vec2<real>, ps: real) -> vec2<real> {
    let ke = vec2<real>(kx * e.x, ky * e.y);
    let n = len_r(ke);
    if (!(n > 0.0)) { return vec2<real>(0.0, 0.0); }
    let u = ke / n;
    if (P.aniso == 0u) { return vec2<real>(-(dot(eps, u) + mu1 * ps / kx), 1.0); }
    let up = vec2<real>(-u.y, u.x);
    let kuu = u.x * u.x / kx + u.y * u.y / ky;
    let kup = u.x * up.x / kx + u.y * up.y / ky;
    let f = theta_rate(atan2_r(ke.y, ke.x), eps, ps).x;
    return vec2<real>(-(dot(eps, u) + mu1 * (ps * kuu + f * kup)), 1.0);
}

// The path of a bristle that slid at node m − 1 (Patch::kinetic_path): it slides while its
// speed stays positive, else adheres again where the speed, linear along the path, vanishes.
fn kinetic_path(ln: Line, l: u32, m: u32, e_from: vec2<real>, eps: vec2<real>, phi: real) -> Kin {
    let z2 = vec2<real>(0.0, 0.0);
    let z4 = vec4<real>(0.0, 0.0, 0.0, 0.0);
    let c = mu1 * p_at(ln, x_at(ln, m));
    if (c <= 0.0) { return Kin(z2, z4, false, false); }
    let xa = x_at(ln, m - 1u);
    let xb = x_at(ln, m);
    let xm = xa - 0.5 * h;
    let dtau = RO[P.dtau_at + l * P.stride + m];
    var r: Relaxed;
    if (P.aniso == 0u) {
        r = relax_iso(e_from, eps, dtau, c);
    } else {
        r = relax_aniso(ln, e_from, eps, xm, dtau, c);
    }
    if (!r.ok) { return Kin(z2, z4, false, false); }
    let vb = speed(r.e, eps_at(eps, phi, xm, xb), ps_at(ln, xb));
    if (vb.y == 0.0) { return Kin(z2, z4, false, false); }
    if (vb.x > 0.0) {
        if (P.aniso == 1u) {
            // The implicit return's derivative stands in for the update's.
            r.d = -h * project(e_from - h * eps, c).d;
        }
        return Kin(r.e, r.d, true, true);
    }
    let va = speed(e_from, eps_at(eps, phi, xm, xa), ps_at(ln, xa));
    if (va.y == 0.0) { return Kin(z2, z4, false, false); }
    var th: real = 0.0;
    if (va.x > 0.0) { th = clamp(va.x / (va.x - vb.x), 0.0, 1.0); }
    let xr = xa - th * h;
    var er = e_from;
    if (th > 0.0) {
        let mid = 0.5 * (xa + xr);
        let dt = tau_between(ln, xa, xr);
        let cr = mu1 * p_at(ln, xr);
        let em = eps_at(eps, phi, xm, mid);
        var q: Relaxed;
        if (P.aniso == 0u) { q = relax_iso(e_from, em, dt, cr); } else { q = relax_aniso(ln, e_from, em, mid, dt, cr); }
        if (!q.ok) { return Kin(z2, z4, false, false); }
        er = q.e;
    }
    let ea = eps_at(eps, phi, xm, 0.5 * (xr + xb));
    return Kin(er - (xr - xb) * ea, z4, false, true);
}

struct Relaxed {
    e: vec2<real>,
    d: vec4<real>,
    ok: bool,
}

// The exact relaxation of the isotropic stress direction over dtau (Patch::relax): e and
// de/dρ; not ok where ε or the old deflection is 0.
fn relax_iso(e_from: vec2<real>, eps: vec2<real>, dtau: real, c: real) -> Relaxed {
    let k = kx;
    let ne = len_r(eps);
    if (!(ne > 0.0 && len_r(e_from) > 0.0)) {
        return Relaxed(vec2<real>(0.0, 0.0), vec4<real>(0.0, 0.0, 0.0, 0.0), false);
    }
    let te = atan2_r(eps.y, eps.x);
    let th0 = atan2_r(e_from.y, e_from.x);
    let a = th0 - te;
    let psi0 = a - 2.0 * PI_G * floor(a / (2.0 * PI_G)) - PI_G;
    let cc = k * ne / mu1;
    let ee = exp_r(-cc * dtau);
    let sn = sin_r(0.5 * psi0);
    let cs = cos_r(0.5 * psi0);
    let psi = 2.0 * atan2_r(sn * ee, cs);
    let th = te + PI_G + psi;
    let u = vec2<real>(cos_r(th), sin_r(th));
    let lim = c / k;
    let den = cs * cs + sn * sn * ee * ee;
    let dpsi_dpsi0 = ee / den;
    let dpsi_dc = -2.0 * sn * cs * dtau * ee / den;
    let dte = vec2<real>(-eps.y, eps.x) / (ne * ne);
    let dc = (k / mu1) * eps / ne;
    let dth = dte * (1.0 - dpsi_dpsi0) + dpsi_dc * dc;
    let perp = vec2<real>(-lim * u.y, lim * u.x);
    return Relaxed(lim * u, vec4<real>(perp.x * dth.x, perp.x * dth.y,
                                       perp.y * dth.x, perp.y * dth.y), true);
}

// The exponential Rosenbrock–Euler step of the anisotropic direction over dtau, ε and p_s
// frozen at xm (Patch::relax_general); not ok where the old deflection is 0.
fn relax_aniso(ln: Line, e_from: vec2<real>, eps: vec2<real>, xm: real, dtau: real, c: real) -> Relaxed {
    let ke = vec2<real>(kx * e_from.x, ky * e_from.y);
    let z4 = vec4<real>(0.0, 0.0, 0.0, 0.0);
    if (!(len_r(ke) > 0.0)) { return Relaxed(vec2<real>(0.0, 0.0), z4, false); }
    let ps = ps_at(ln, xm);
    let th0 = atan2_r(ke.y, ke.x);
    let fr = theta_rate(th0, eps, ps);
    let th = th0 + dtau * phi1(fr.y * dtau) * fr.x;
    return Relaxed(vec2<real>(c * cos_r(th) / kx, c * sin_r(th) / ky), z4, true);
}

// One Newton step of leading_direction on (θ, state): state 0 going, 1 converged, 2 failed.
fn leading_step(v: vec2<real>, eps: vec2<real>, ps: real) -> vec2<real> {
    if (v.y != 0.0) { return v; }
    let fr = theta_rate(v.x, eps, ps);
    if (!(fr.y < 0.0)) { return vec2<real>(v.x, 2.0); }
    let d = clamp(-fr.x / fr.y, -0.5, 0.5);
    if (abs(d) <= TOL_TH_R) { return vec2<real>(v.x + d, 1.0); }
    return vec2<real>(v.x + d, 0.0);
}

// The stable root of the anisotropic direction's f(θ) = 0 (Patch::leading_direction), eight
// Newton steps unrolled (llvmpipe caps an invocation's loop work): x θ, y 1 where found.
fn leading_direction(eps: vec2<real>, ps: real) -> vec2<real> {
    if (P.aniso == 0u || !(len_r(eps) > 0.0)) { return vec2<real>(0.0, 0.0); }
    var v = vec2<real>(atan2_r(-ky * eps.y, -kx * eps.x), 0.0);
    v = leading_step(v, eps, ps);
    v = leading_step(v, eps, ps);
    v = leading_step(v, eps, ps);
    v = leading_step(v, eps, ps);
    v = leading_step(v, eps, ps);
    v = leading_step(v, eps, ps);
    v = leading_step(v, eps, ps);
    v = leading_step(v, eps, ps);
    if (v.y == 1.0) { return v; }
    return vec2<real>(0.0, 0.0);
}

// A bristle that adhered at node m − 1 breaks on its way to node m (Patch::break_on_path):
// at the point of its path where |K e| reaches μ0 p it jumps along itself onto μ1 p and
// slides on over the rest of the path; not ok where its deflection at the break is 0 and
// no leading direction is found.
fn break_on_path(ln: Line, l: u32, m: u32, e_from: vec2<real>, eps: vec2<real>, phi: real, c: real) -> Relaxed {
    let z4 = vec4<real>(0.0, 0.0, 0.0, 0.0);
    let xa = x_at(ln, m - 1u);
    let xb = x_at(ln, m);
    let xm = xa - 0.5 * h;
    let ga = norm_k(e_from) - mu0 * p_at(ln, xa);
    let t = e_from - h * eps;
    let gb = norm_k(t) - mu0 * p_at(ln, xb);
    var th: real = 1.0;
    if (gb > ga) { th = clamp(ga / (ga - gb), 0.0, 1.0); }
    let xs = xa - th * h;
    let es = eps_at(eps, phi, xm, xa - 0.5 * th * h);
    let e_s = e_from - th * h * es;
    let ns = norm_k(e_s);
    if (!(ns > 0.0)) {
        let ld = leading_direction(eps, ps_at(ln, xm));
        if (ld.y == 0.0) { return Relaxed(vec2<real>(0.0, 0.0), z4, false); }
        return Relaxed(vec2<real>(c * cos_r(ld.x) / kx, c * sin_r(ld.x) / ky), z4, true);
    }
    let e_j = (mu1 * p_at(ln, xs) / ns) * e_s;
    if (th >= 1.0) { return Relaxed(e_j, z4, true); }
    let dtau = tau_between(ln, xs, xb);
    let x2 = 0.5 * (xs + xb);
    let e2 = eps_at(eps, phi, xm, x2);
    if (P.aniso == 0u) { return relax_iso(e_j, e2, dtau, c); }
    return relax_aniso(ln, e_j, e2, x2, dtau, c);
}

// The direction of the stress at a sliding node (from its trial where the stress is 0).
fn direction(e: vec2<real>, trial: vec2<real>) -> vec2<real> {
    let te = vec2<real>(kx * e.x, ky * e.y);
    let n = len_r(te);
    if (n > 0.0) { return te / n; }
    let tt = vec2<real>(kx * trial.x, ky * trial.y);
    let nt = len_r(tt);
    if (nt > 0.0) { return tt / nt; }
    return vec2<real>(0.0, 0.0);
}

// ∫ over [xl, xr] of μ1 p u (u linear from ur at xr to ul at xl) and of its moment:
// 3-point Gauss–Legendre, exact. (x: Fx, y: Fy, z: moment, w: Σ|t|.)
fn sliding_piece(ln: Line, xl: real, xr: real, ul: vec2<real>, ur: vec2<real>) -> vec4<real> {
    let g: real = 0.7745966692414834;
    // No loop: llvmpipe caps the loop work of an invocation.
    return gl_point(ln, xl, xr, ul, ur, -g, 5.0 / 9.0)
        + gl_point(ln, xl, xr, ul, ur, 0.0, 8.0 / 9.0)
        + gl_point(ln, xl, xr, ul, ur, g, 5.0 / 9.0);
}

fn gl_point(ln: Line, xl: real, xr: real, ul: vec2<real>, ur: vec2<real>, gx: real, w: real) -> vec4<real> {
    let mid = 0.5 * (xl + xr);
    let half = 0.5 * (xr - xl);
    let x = mid + half * gx;
    var th: real = 0.0;
    if (xr > xl) { th = (xr - x) / (xr - xl); }
    let u = (1.0 - th) * ur + th * ul;
    let s = mu1 * p_at(ln, x) * w * half;
    return vec4<real>(s * u.x, s * u.y, s * (x * u.y - ln.y * u.x), abs(s) * (abs(u.x) + abs(u.y)));
}

// The trapezoid between (xa, ta) and (xb, tb).
fn trap(ln: Line, xa: real, ta: vec2<real>, xb: real, tb: vec2<real>) -> vec4<real> {
    let d = 0.5 * (xa - xb);
    let ma = xa * ta.y - ln.y * ta.x;
    let mb = xb * tb.y - ln.y * tb.x;
    return vec4<real>(d * (ta.x + tb.x), d * (ta.y + tb.y), d * (ma + mb),
                      abs(d) * (abs(ta.x) + abs(tb.x) + abs(ta.y) + abs(tb.y)));
}

fn kmul(e: vec2<real>) -> vec2<real> {
    return vec2<real>(kx * e.x, ky * e.y);
}

// Marches line l of case c from the field copy `src` (or, for the steady state, from the
// nodes just computed) into `dst`, and returns the line's integrals with its width weight.
// `mode`: how the broken flags of the new field are read (see sh_mode).
fn march(c: u32, l: u32, src: u32, dst: u32, rho: vec2<real>, phi: real, steady: bool, mode: u32) -> Sums {
    let ln = line_of(l);
    var s = Sums(vec2<real>(0.0, 0.0), 0.0, 0.0, vec4<real>(0.0, 0.0, 0.0, 0.0), 0.0, 0u);
    let cascade = mu0 > mu1;
    var over = 0u;
    var acc = vec4<real>(0.0, 0.0, 0.0, 0.0);
    var adh: real = 0.0;
    var jac = vec4<real>(0.0, 0.0, 0.0, 0.0);
    FE[fidx(c, dst, 0u, l)] = vec2<real>(0.0, 0.0);
    FU[fidx(c, dst, 0u, l)] = 0u;
    // Node m − 1 of the new field (e, trial, state).
    var pe = vec2<real>(0.0, 0.0);
    var pt = vec2<real>(0.0, 0.0);
    var psl = false;
    var m = 1u;
    for (; m <= ln.m; m++) {
        var e_from = pe;
        var was = psl;
        // How the bristle treats the static limit (Patch::step): it breaks at μ0 p (the
        // steady march; μ0 = μ1), or is held, or broke in this step's cascade.
        var stat = 0u;
        var broke = false;
        if (!steady) {
            e_from = FE[fidx(c, src, m - 1u, l)];
            was = (FU[fidx(c, src, m - 1u, l)] & 1u) != 0u;
            if (cascade && mode != 0u) {
                let bits = FU[fidx(c, dst, m, l)];
                broke = (bits & 2u) != 0u || (mode == 2u && (bits & 4u) != 0u);
                stat = select(1u, 2u, broke);
            }
        }
        let n = node(ln, l, m, e_from, was, stat, rho, phi);
        // The step's first evaluation breaks the bristles beyond the static limit at the
        // step's starting ρ (Patch::step).
        if (cascade && !steady && mode == 0u && n.sl && !was) { broke = true; }
        FE[fidx(c, dst, m, l)] = n.e;
        FU[fidx(c, dst, m, l)] = select(0u, 1u, n.sl) | select(0u, 2u, broke) | select(0u, 4u, n.over);
        over += select(0u, 1u, n.over);
        var wx = h;
        if (m == ln.m) { wx = 0.5 * (h + ln.r); }
        jac += wx * vec4<real>(kx * n.d.x, kx * n.d.y, ky * n.d.z, ky * n.d.w);
        // The interval [x_m, x_{m-1}].
        let xa = x_at(ln, m - 1u);
        let xb = x_at(ln, m);
        if (!psl && !n.sl) {
            acc += trap(ln, xa, kmul(pe), xb, kmul(n.e));
            adh += h;
        } else if (psl && n.sl) {
            acc += sliding_piece(ln, xb, xa, direction(n.e, n.t), direction(pe, pt));
        } else if (!psl && n.sl && cascade && !steady && was) {
            // Falling friction, a bristle that slid before behind one that adheres: the two
            // nodes' stresses (Patch::line_integrals).
            acc += trap(ln, xa, kmul(pe), xb, kmul(n.e));
            adh += 0.5 * h;
        } else if (!psl && n.sl && cascade && norm_k(n.t) < mu0 * p_at(ln, xb)) {
            // A bristle broken in this step's cascade, its trial below the static limit.
            acc += trap(ln, xa, kmul(pe), xb, kmul(n.t));
            adh += h;
        } else if (!psl && n.sl) {
            // Adhesion → sliding inside the interval, where |K e| reaches μ0 p.
            let ga = norm_k(pe) - mu0 * p_at(ln, xa);
            let gb = norm_k(n.t) - mu0 * p_at(ln, xb);
            var th: real = 0.0;
            if (gb - ga > 0.0) { th = clamp(-ga / (gb - ga), 0.0, 1.0); }
            let xs = xa + th * (xb - xa);
            let u = direction(n.t, n.t);
            let ps = mu0 * p_at(ln, xs);
            acc += trap(ln, xa, kmul(pe), xs, ps * u);
            adh += xa - xs;
            acc += sliding_piece(ln, xb, xs, direction(n.e, n.t), u);
            if (cascade && th > 0.0 && th < 1.0) {
                jac += break_point_jacobian(ln, pe, n.t, ga, gb, xa, xb, xs, u);
            }
        } else {
            acc += trap(ln, xa, kmul(pe), xb, kmul(n.e));
            adh += 0.5 * h;
        }
        pe = n.e;
        pt = n.t;
        psl = n.sl;
    }
    if (m != ln.m + 1u) {
        // The march was cut short.
        atomicOr(&sh_bad, 1u);
    }
    // The trailing piece [−x0, x_M], where p and the stress vanish.
    if (ln.r > 0.0) {
        let xm = x_at(ln, ln.m);
        if (psl) {
            let u = direction(pe, pt);
            acc += sliding_piece(ln, -ln.x0, xm, u, u);
        } else {
            acc += trap(ln, xm, kmul(pe), -ln.x0, vec2<real>(0.0, 0.0));
            adh += ln.r;
        }
    }
    s.f = ln.wy * acc.xy;
    s.mz = ln.wy * acc.z;
    s.adh = ln.wy * adh;
    s.jac = ln.wy * jac;
    s.abs_t = ln.wy * acc.w;
    s.over = over;
    return s;
}

// d(force of the interval)/dρ through its break point (Patch::break_point_jacobian).
fn break_point_jacobian(ln: Line, ea: vec2<real>, tb: vec2<real>, ga: real, gb: real,
                        xa: real, xb: real, xs: real, u: vec2<real>) -> vec4<real> {
    let na = norm_k(ea);
    let nb = norm_k(tb);
    if (!(na > 0.0 && nb > 0.0)) { return vec4<real>(0.0, 0.0, 0.0, 0.0); }
    let k2 = vec2<real>(kx * kx, ky * ky);
    let dga = -h * k2 * ea / na;
    let dgb = -h * k2 * tb / nb;
    let dxs = (xb - xa) * (ga * dgb - gb * dga) / ((gb - ga) * (gb - ga));
    let ps = p_at(ln, xs);
    let dp = -ps_at(ln, xs);
    let dfdx = -0.5 * (kmul(ea) + mu0 * ps * u) + 0.5 * (xa - xs) * mu0 * dp * u + mu1 * ps * u;
    return vec4<real>(dfdx.x * dxs.x, dfdx.x * dxs.y, dfdx.y * dxs.x, dfdx.y * dxs.y);
}

// Every invocation: marches its lines with sh_rho and reduces the totals into sh_sum.
fn evaluate(lid: u32, c: u32, src: u32, dst: u32, phi: real, steady: bool) {
    if (lid == 0u) { atomicStore(&sh_over, 0u); }
    let rho = workgroupUniformLoad(&sh_rho);
    let mode = workgroupUniformLoad(&sh_mode);
    var a = vec4<real>(0.0, 0.0, 0.0, 0.0);
    var b = vec4<real>(0.0, 0.0, 0.0, 0.0);
    var c1: real = 0.0;
    var done = 0u;
    for (var l = lid; l < P.lines; l += WG) {
        let s = march(c, l, src, dst, rho, phi, steady, mode);
        a += vec4<real>(s.f, s.mz, s.adh);
        b += s.jac;
        c1 += s.abs_t;
        atomicAdd(&sh_over, s.over);
        done += 1u;
    }
    // Every loop's end is checked: llvmpipe ends loops silently beyond its cap.
    if (lid < P.lines && done != (P.lines - 1u - lid) / WG + 1u) { atomicOr(&sh_bad, 1u); }
    red_a[lid] = a;
    red_b[lid] = b;
    red_c[lid] = c1;
    workgroupBarrier();
    var w = WG / 2u;
    for (; w > 0u; w = w / 2u) {
        if (lid < w) {
            red_a[lid] = red_a[lid] + red_a[lid + w];
            red_b[lid] = red_b[lid] + red_b[lid + w];
            red_c[lid] = red_c[lid] + red_c[lid + w];
        }
        workgroupBarrier();
    }
    if (w != 0u) { atomicOr(&sh_bad, 1u); }
    if (lid == 0u) {
        sh_sum = Sums(red_a[0].xy, red_a[0].z, red_a[0].w, red_b[0], red_c[0], atomicLoad(&sh_over));
        sh_evals += 1u;
    }
    workgroupBarrier();
}

// The carcass Newton of one step (invocation 0 only): the CPU's loop as a state machine.
var<private> ns_rho: vec2<real>;
var<private> ns_res: vec2<real>;
var<private> ns_best_rho: vec2<real>;
var<private> ns_best: real;
var<private> ns_it: u32;
var<private> ns_chord: bool;
var<private> ns_stale: bool;
var<private> ns_lambda: real;
var<private> ns_d: vec2<real>;
var<private> ns_tries: u32;
var<private> ns_final: bool;
var<private> ns_sums: Sums;
var<private> ns_fn: vec2<real>;
var<private> ns_mid: vec2<real>;
var<private> ns_tol: real;
// Falling friction's cascade: the Newton iterations of the step's earlier rounds, and whether
// the next evaluation starts a round (its bristles beyond the static limit broken).
var<private> ns_it_done: u32;
var<private> ns_restart: bool;

// Where the step's Newton ends: another round of the cascade where bristles are held beyond
// the static limit (Balance::solve), with them broken; returns whether to evaluate.
fn round_end() -> bool {
    if (mu0 > mu1 && ns_sums.over > 0u) {
        ns_it_done += ns_it;
        ns_restart = true;
        ns_final = false;
        sh_mode = 2u;
        sh_rho = ns_rho;
        return true;
    }
    return false;
}

// The Newton state at the evaluation `s` of ns_rho (a step's or a round's start).
fn start_newton(s: Sums) {
    ns_sums = s;
    ns_res = resid(s, ns_rho);
    ns_best_rho = ns_rho;
    ns_best = len_r(ns_res);
    ns_it = 0u;
    ns_chord = false;
    ns_stale = false;
    ns_final = false;
    ns_d = vec2<real>(0.0, 0.0);
    ns_lambda = 1.0;
    // The tolerance, or the rounding of the sums where that is larger (f32).
    ns_tol = max(tol, 8.0 * EPS_R * (s.abs_t + len_r(ns_fn)));
}

fn resid(s: Sums, r: vec2<real>) -> vec2<real> {
    return s.f - ns_fn - h * wc * (r - ns_mid);
}

fn solve2(j: vec4<real>, r: vec2<real>) -> vec3<real> {
    let det = j.x * j.w - j.y * j.z;
    if (!(abs(det) > 0.0)) { return vec3<real>(0.0, 0.0, 0.0); }
    return vec3<real>((j.w * r.x - j.y * r.y) / det, (j.x * r.y - j.z * r.x) / det, 1.0);
}

// Stops, or sets sh_rho to the last evaluation (a stale field); returns whether to evaluate.
fn finalize() -> bool {
    if (len_r(ns_res) > ns_tol && ns_best < len_r(ns_res)) {
        ns_rho = ns_best_rho;
        ns_stale = true;
    }
    if (ns_stale) {
        ns_final = true;
        sh_rho = ns_rho;
        return true;
    }
    return false;
}

fn plan_outer() -> bool {
    // A round that will break bristles ends once near its root (Balance::newton).
    let near = ns_sums.over > 0u && len_r(ns_res) <= 1e5 * tol;
    if (len_r(ns_res) > ns_tol && ns_it < MAX_NEWTON && !near) {
        ns_it += 1u;
        let j = ns_sums.jac - vec4<real>(h * wc.x, 0.0, 0.0, h * wc.y);
        var d = vec3<real>(0.0, 0.0, 0.0);
        if (!ns_chord) { d = solve2(j, ns_res); }
        if (d.z == 0.0) {
            let ja = vec4<real>(-h * (kx * area + wc.x), 0.0, 0.0, -h * (ky * area + wc.y));
            d = solve2(ja, ns_res);
        }
        ns_d = d.xy;
        ns_lambda = 1.0;
        ns_tries = 0u;
        ns_final = false;
        sh_rho = ns_rho - ns_d;
        return true;
    }
    return finalize();
}

fn post(accepted: bool) -> bool {
    ns_stale = !accepted;
    if (!accepted) {
        ns_chord = true;
    } else if (ns_chord && mu0 > mu1) {
        // One chord step, then Newton again (Balance::newton).
        ns_chord = false;
    }
    if (len_r(ns_res) < ns_best) {
        ns_best_rho = ns_rho;
        ns_best = len_r(ns_res);
    }
    if (ns_lambda * len_r(ns_d) <= step_tol * (1.0 + len_r(ns_rho))) {
        return finalize();
    }
    return plan_outer();
}

// The result of an evaluation at sh_rho; returns whether to evaluate again.
fn process(s2: Sums) -> bool {
    if (ns_restart) {
        // A new round of the cascade from the last ρ, the broken bristles now sliding.
        ns_restart = false;
        sh_mode = 1u;
        start_newton(s2);
        return plan_outer() || round_end();
    }
    if (ns_final) {
        ns_sums = s2;
        return round_end();
    }
    let trial = sh_rho;
    let r2 = resid(s2, trial);
    if (len_r(r2) < len_r(ns_res) || ns_chord) {
        ns_rho = trial;
        ns_sums = s2;
        ns_res = r2;
        return post(true) || round_end();
    }
    ns_lambda *= 0.5;
    ns_tries += 1u;
    if (ns_tries < 12u) {
        sh_rho = ns_rho - ns_lambda * ns_d;
        return true;
    }
    return post(false);
}

// The case's first step less one (its base), shared by the workgroup.
var<private> base_c: u32;

fn drive(c: u32, k: u32) -> vec3<real> {
    let b = P.drive_at + (c * (P.steps + 1u) + k - base_c) * 3u;
    return vec3<real>(RO[b], RO[b + 1u], RO[b + 2u]);
}

fn put_row(c: u32, k: u32, rho: vec2<real>, f: vec2<real>, s: Sums, it: u32, best: real) {
    let b = 4u * P.count + (c * (P.steps + 1u) + k - base_c) * 8u;
    OUT[b] = rho.x;
    OUT[b + 1u] = rho.y;
    OUT[b + 2u] = f.x;
    OUT[b + 3u] = f.y;
    OUT[b + 4u] = s.mz;
    OUT[b + 5u] = s.adh;
    OUT[b + 6u] = real(it);
    OUT[b + 7u] = best;
}

// Whether this pass goes on with the next step (invocation 0 decides).
var<workgroup> sh_more: u32;
var<workgroup> sh_parity: u32;
var<workgroup> sh_k0: u32;
var<workgroup> sh_base: u32;
var<workgroup> sh_target: u32;
var<workgroup> sh_init: u32;

@compute @workgroup_size(64)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = wid.x + wid.y * nwg.x;
    if (c >= P.count) { return; }
    h = T.h; kx = T.kx; ky = T.ky; mu0 = T.mu0; mu1 = T.mu1; p0 = T.p0;
    wc = vec2<real>(T.wx, T.wy); area = T.area; fz = T.fz; tol = T.tol; step_tol = T.step_tol;
    let su = P.state_at + 4u * c;
    // The case's state, read by invocation 0 and shared (storage loads are not uniform).
    var q = vec2<real>(0.0, 0.0);
    var rho = vec2<real>(0.0, 0.0);
    var parity = 0u;
    var completed = 0u;
    var snapped = 0u;
    var flags = 0u;
    if (lid == 0u) {
        atomicStore(&sh_bad, 0u);
        sh_evals = 0u;
        flags = FU[su + 3u];
        parity = FU[su];
        completed = FU[su + 1u];
        snapped = FU[su + 2u];
        q = vec2<real>(OUT[4u * c], OUT[4u * c + 1u]);
        rho = vec2<real>(OUT[4u * c + 2u], OUT[4u * c + 3u]);
        sh_init = select(1u, 0u, (flags & 1u) != 0u);
        sh_k0 = completed + 1u;
        sh_base = FU[P.step_at + 2u * c];
        sh_target = FU[P.step_at + 2u * c + 1u];
    }
    base_c = workgroupUniformLoad(&sh_base);
    let last = workgroupUniformLoad(&sh_target);
    if (workgroupUniformLoad(&sh_init) == 1u) {
        let d0 = drive(c, 0u);
        if (P.start == 0u) {
            // The undeformed tire: e = 0 everywhere; ρ(0) from −K A ρ = W (ρ − σ) (11.147).
            var i = lid;
            for (; i < P.stride * P.lines; i += WG) {
                FE[(c * 2u) * P.stride * P.lines + i] = vec2<real>(0.0, 0.0);
                FU[(c * 2u) * P.stride * P.lines + i] = 0u;
            }
            if (i < P.stride * P.lines) { atomicOr(&sh_bad, 1u); }
            if (lid == 0u) {
                q = vec2<real>(0.0, 0.0);
                rho = wc * d0.xy / (wc + vec2<real>(kx, ky) * area);
                put_row(c, 0u, rho, vec2<real>(0.0, 0.0),
                        Sums(vec2<real>(0.0, 0.0), 0.0, area, vec4<real>(0.0, 0.0, 0.0, 0.0), 0.0, 0u),
                        0u, 0.0);
            }
        } else {
            // The discrete steady state at the first input: each line marched with ρ = σ.
            if (lid == 0u) { sh_rho = d0.xy; }
            evaluate(lid, c, 0u, 0u, d0.z, true);
            if (lid == 0u) {
                let s = sh_sum;
                q = s.f / wc;
                rho = d0.xy;
                put_row(c, 0u, rho, s.f, s, 0u, 0.0);
            }
        }
        if (lid == 0u) {
            parity = 0u;
            completed = 0u;
            snapped = 0u;
            flags = 1u;
        }
    }
    let k0 = workgroupUniformLoad(&sh_k0);
    var k = k0;
    var stopped = false;
    for (; k <= min(last, P.stop); k++) {
        if (lid == 0u) {
            // The first step of a pass always runs; a later one only where the pass's
            // budget still holds a step's worst case (MAX_NEWTON + 14 evaluations).
            let room = sh_evals + MAX_NEWTON + 14u <= P.budget;
            sh_more = select(0u, 1u, k == k0 || room);
            sh_parity = parity;
        }
        if (workgroupUniformLoad(&sh_more) == 0u) {
            stopped = true;
            break;
        }
        let src = workgroupUniformLoad(&sh_parity);
        let dst = 1u - src;
        let mid = drive(c, k);
        if (lid == 0u) {
            ns_fn = wc * q;
            ns_mid = mid.xy;
            sh_rho = rho;
            // The step's first evaluation: no bristle broken yet.
            sh_mode = 0u;
        }
        evaluate(lid, c, src, dst, mid.z, false);
        if (lid == 0u) {
            sh_mode = 1u;
            ns_rho = rho;
            ns_it_done = 0u;
            ns_restart = false;
            start_newton(sh_sum);
            sh_go = select(0u, 1u, plan_outer() || round_end());
        }
        // Every invocation checks that its loop ended by its own test, not cut short.
        var ended = false;
        for (var g = 0u; g < 1000u; g++) {
            if (workgroupUniformLoad(&sh_go) == 0u) {
                ended = true;
                break;
            }
            evaluate(lid, c, src, dst, mid.z, false);
            if (lid == 0u) { sh_go = select(0u, 1u, process(sh_sum)); }
        }
        if (!ended) { atomicOr(&sh_bad, 1u); }
        if (lid == 0u) {
            // A step whose balance missed its tolerance (GeneralTrace::unbalanced_steps).
            if (ns_best > ns_tol) { snapped += 1u; }
            rho = ns_rho;
            // The carcass: W q' = W (ρ − σ) (11.51); F = W q.
            q = q + h * (rho - mid.xy);
            put_row(c, k, rho, wc * q, ns_sums, ns_it_done + ns_it, ns_best);
            parity = dst;
            completed = k;
        }
    }
    if (!stopped && k <= min(last, P.stop)) { atomicOr(&sh_bad, 1u); }
    workgroupBarrier();
    if (lid == 0u) {
        OUT[4u * c] = q.x;
        OUT[4u * c + 1u] = q.y;
        OUT[4u * c + 2u] = rho.x;
        OUT[4u * c + 3u] = rho.y;
        FU[su] = parity;
        FU[su + 1u] = completed;
        FU[su + 2u] = snapped;
        FU[su + 3u] = flags | select(0u, 2u, atomicLoad(&sh_bad) != 0u);
    }
}
