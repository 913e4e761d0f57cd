// bristle: the steady-state line marcher (real), PTS slip points per workgroup.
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
// a test checks their layout against naga's reflection of this file.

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

// ---------------------------------------------------------------- shape and map

fn x0_of(y: real) -> real {
    let r = min(abs(y / P.b), 1.0);
    if (P.shape == SHAPE_RECTANGLE) {
        return P.a;
    }
    if (P.shape == SHAPE_ELLIPSE) {
        return P.a * sqrt(max((1.0 - r) * (1.0 + r), 0.0));
    }
    let base = 1.0 - pow_r(max(r, 1e-30), P.n_exp);
    if (base <= 0.0) {
        return 0.0;
    }
    return P.a * pow_r(base, 1.0 / P.n_exp);
}

fn map_lo() -> real {
    if (P.shape == SHAPE_RECTANGLE) { return -P.b; }
    return -PI_2;
}

fn map_hi() -> real {
    if (P.shape == SHAPE_RECTANGLE) { return P.b; }
    return PI_2;
}

// The i-th of n + 1 equally spaced points from lo to hi, computed on the half v <= 0 and
// mirrored, so that point n - i is exactly -(point i) (as the CPU's `symmetric_point`).
fn sym_point(i: u32, n: u32) -> real {
    let hi = map_hi();
    if (2u * i < n) { return -hi * (real(n - 2u * i) / real(n)); }
    if (2u * i == n) { return 0.0; }
    return hi * (real(2u * i - n) / real(n));
}

// (y, dy/dv) at the integration variable v.
fn map_y(v: real) -> vec2<real> {
    if (P.shape == SHAPE_RECTANGLE) {
        return vec2<real>(v, 1.0);
    }
    return vec2<real>(P.b * sin_r(v), P.b * cos_r(v));
}

// ---------------------------------------------------------------- polynomials (degree <= 4)

struct Poly {
    c: array<real, 5>,
}

fn poly_eval(p: Poly, t: real) -> real {
    var v = p.c[4];
    v = v * t + p.c[3];
    v = v * t + p.c[2];
    v = v * t + p.c[1];
    v = v * t + p.c[0];
    return v;
}

fn poly_deriv(p: Poly) -> Poly {
    var d: Poly;
    d.c[0] = p.c[1];
    d.c[1] = 2.0 * p.c[2];
    d.c[2] = 3.0 * p.c[3];
    d.c[3] = 4.0 * p.c[4];
    d.c[4] = 0.0;
    return d;
}

fn poly_mul(a: Poly, b: Poly) -> Poly {
    var r: Poly;
    for (var i = 0u; i < 5u; i++) {
        r.c[i] = 0.0;
    }
    for (var i = 0u; i < 5u; i++) {
        for (var j = 0u; i + j < 5u; j++) {
            r.c[i + j] += a.c[i] * b.c[j];
        }
    }
    return r;
}

fn poly3(c0: real, c1: real, c2: real) -> Poly {
    var r: Poly;
    r.c[0] = c0;
    r.c[1] = c1;
    r.c[2] = c2;
    r.c[3] = 0.0;
    r.c[4] = 0.0;
    return r;
}

struct Roots {
    r: array<real, 4>,
    n: u32,
}

fn degree(p: Poly) -> u32 {
    var d = 4u;
    loop {
        if (d == 0u || p.c[d] != 0.0) { break; }
        d -= 1u;
    }
    return d;
}

// Sign-change root on [a, b] by safeguarded Newton (a bracket is kept).
fn bracketed(p: Poly, a0: real, b0: real, fa: real) -> real {
    var a = a0;
    var b = b0;
    let neg_at_a = fa < 0.0;
    var x = 0.5 * (a + b);
    let dp = poly_deriv(p);
    for (var it = 0u; it < 80u; it++) {
        let v = poly_eval(p, x);
        if (v == 0.0) { return x; }
        if ((v < 0.0) == neg_at_a) { a = x; } else { b = x; }
        let d = poly_eval(dp, x);
        var nx = 0.5 * (a + b);
        if (d != 0.0) {
            let nn = x - v / d;
            if (nn > a && nn < b) { nx = nn; }
        }
        if (nx == x || b - a <= 4.0 * EPS_R * max(abs(a), abs(b))) { return nx; }
        x = nx;
    }
    return x;
}

fn roots_quadratic(p: Poly, lo: real, hi: real) -> Roots {
    var out: Roots;
    out.n = 0u;
    let deg = degree(p);
    if (deg == 0u) { return out; }
    if (deg == 1u) {
        let x = -p.c[0] / p.c[1];
        if (x > lo && x < hi) { out.r[0] = x; out.n = 1u; }
        return out;
    }
    let a = p.c[2];
    let b = p.c[1];
    let c = p.c[0];
    let disc = b * b - 4.0 * a * c;
    if (disc < 0.0) { return out; }
    var sgn: real = 1.0;
    if (b < 0.0) { sgn = -1.0; }
    let q = -0.5 * (b + sgn * sqrt(disc));
    var x1: real = 0.0;
    var x2: real = 0.0;
    if (q != 0.0) { x1 = q / a; x2 = c / q; }
    if (x1 > x2) { let t = x1; x1 = x2; x2 = t; }
    if (x1 > lo && x1 < hi) { out.r[out.n] = x1; out.n += 1u; }
    if (x2 > lo && x2 < hi && (out.n == 0u || x2 != out.r[0])) { out.r[out.n] = x2; out.n += 1u; }
    // Newton polish inside (lo, hi).
    for (var i = 0u; i < out.n; i++) {
        var x = out.r[i];
        for (var k = 0u; k < 3u; k++) {
            let v = poly_eval(p, x);
            let d = poly_eval(poly_deriv(p), x);
            if (d == 0.0) { break; }
            let nx = x - v / d;
            if (!(nx > lo && nx < hi) || nx == x) { break; }
            x = nx;
        }
        out.r[i] = x;
    }
    return out;
}

// Roots of p in (lo, hi) from the critical points `crit` (the roots of p').
fn roots_from_crit(p: Poly, crit: Roots, lo: real, hi: real) -> Roots {
    var out: Roots;
    out.n = 0u;
    var a = lo;
    var fa = poly_eval(p, lo);
    for (var i = 0u; i <= crit.n; i++) {
        var b = hi;
        if (i < crit.n) { b = crit.r[i]; }
        let fb = poly_eval(p, b);
        if (fa == 0.0 && a > lo && (out.n == 0u || out.r[out.n - 1u] != a)) {
            if (out.n < 4u) { out.r[out.n] = a; out.n += 1u; }
        } else if ((fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0)) {
            if (out.n < 4u) { out.r[out.n] = bracketed(p, a, b, fa); out.n += 1u; }
        }
        a = b;
        fa = fb;
    }
    return out;
}

fn roots_in(p: Poly, lo: real, hi: real) -> Roots {
    var out: Roots;
    out.n = 0u;
    if (!(hi > lo)) { return out; }
    let deg = degree(p);
    if (deg <= 2u) { return roots_quadratic(p, lo, hi); }
    let d1 = poly_deriv(p);
    if (deg == 3u) {
        return roots_from_crit(p, roots_quadratic(d1, lo, hi), lo, hi);
    }
    let d2 = poly_deriv(d1);
    let c1 = roots_from_crit(d1, roots_quadratic(d2, lo, hi), lo, hi);
    return roots_from_crit(p, c1, lo, hi);
}

// ---------------------------------------------------------------- one line

struct Ctx {
    y: real,
    x0: real,
    lx: real,    // sigma_x + phi y
    sy: real,
    ph: real,    // phi x0
    kx: real,    // kx x0 / p0
    ky: real,    // ky x0 / p0
    iso: bool,
}

struct LineOut {
    fx: real,    // u-integrals of the dimensionless stress
    fy: real,
    mu: real,    // u-integral of u t_y
    adh: real,   // adhesion length in u
    sig: u32,
    lead: u32,
    ok: u32,     // 1 when the march reached the trailing edge
}

fn ph_(u: real) -> real { return max(1.0 - u * u, 0.0); }
fn dph_(u: real) -> real { return -2.0 * u; }
fn lam(c: Ctx, u: real) -> vec2<real> { return vec2<real>(c.lx, c.sy - c.ph * u); }

// tau(u) = atanh(u), +-BIG at the edges (no infinities in WGSL).
fn tau_(u: real) -> real {
    if (u >= 1.0) { return BIG; }
    if (u <= -1.0) { return -BIG; }
    return 0.5 * log_r((1.0 + u) / (1.0 - u));
}

// tau(a) - tau(b): 0 for a piece of zero length (also both ends on the same edge), BIG
// for a piece into an edge (as the CPU's `dtau`).
fn dtau(ta: real, tb: real) -> real {
    if (ta == tb) { return 0.0; }
    if (ta >= BIG || tb <= -BIG) { return BIG; }
    return ta - tb;
}

// tanh from exp_r (WGSL has no f64 tanh).
fn tanh_r(v: real) -> real {
    let e = exp_r(-2.0 * min(abs(v), 40.0));
    return sign(v) * (1.0 - e) / (1.0 + e);
}

fn unit_or(v: vec2<real>, fb: vec2<real>) -> vec2<real> {
    let n = len_r(v);
    if (n > 0.0) { return v / n; }
    return fb;
}

fn e_adh(c: Ctx, ua: real, e0: vec2<real>, u: real) -> vec2<real> {
    let d = u - ua;
    return vec2<real>(e0.x + c.lx * d, e0.y + c.sy * d - 0.5 * c.ph * (u * u - ua * ua));
}

fn kmul(c: Ctx, v: vec2<real>) -> vec2<real> { return vec2<real>(c.kx * v.x, c.ky * v.y); }
fn kinv(c: Ctx, v: vec2<real>) -> vec2<real> { return vec2<real>(v.x / c.kx, v.y / c.ky); }

fn dir_from_e(c: Ctx, e: vec2<real>, u: real) -> vec2<real> {
    let ke = kmul(c, e);
    let n = len_r(ke);
    if (n > 0.0) { return -ke / n; }
    return unit_or(lam(c, u), vec2<real>(1.0, 0.0));
}

// First down-crossing of mu0^2 p^2 - |kappa eps|^2 below ua: (u_end, branch), branch 0 = none.
fn transition(c: Ctx, ua: real, e0: vec2<real>, leading: bool) -> vec2<real> {
    let lay = c.sy - c.ph * ua;
    let kx2 = c.kx * c.kx;
    let ky2 = c.ky * c.ky;
    let m02 = P.mu0 * P.mu0;
    var h: Poly;
    if (leading) {
        let pt = poly3(2.0, -1.0, 0.0);
        let ey = poly3(-lay, -0.5 * c.ph, 0.0);
        let pp = poly_mul(pt, pt);
        let ee = poly_mul(ey, ey);
        for (var i = 0u; i < 5u; i++) { h.c[i] = m02 * pp.c[i] - ky2 * ee.c[i]; }
        h.c[0] -= kx2 * c.lx * c.lx;
    } else {
        let pt = poly3(ph_(ua), 2.0 * ua, -1.0);
        let ex = poly3(e0.x, -c.lx, 0.0);
        let ey = poly3(e0.y, -lay, -0.5 * c.ph);
        let pp = poly_mul(pt, pt);
        let xx = poly_mul(ex, ex);
        let yy = poly_mul(ey, ey);
        for (var i = 0u; i < 5u; i++) { h.c[i] = m02 * pp.c[i] - kx2 * xx.c[i] - ky2 * yy.c[i]; }
        // From a sliding state: the margin at the start is (mu0^2 - mu1^2) p^2 exactly, and a
        // slope below the rounding of its terms is 0 (as the CPU).
        let pa = ph_(ua);
        h.c[0] = (m02 - P.mu1 * P.mu1) * pa * pa;
        let c1s = 2.0 * (m02 * abs(pt.c[0] * pt.c[1]) + kx2 * abs(ex.c[0] * ex.c[1])
            + ky2 * abs(ey.c[0] * ey.c[1]));
        if (abs(h.c[1]) <= 64.0 * EPS_R * c1s) { h.c[1] = 0.0; }
    }
    let tmax = ua + 1.0;
    let r = roots_in(h, 0.0, tmax);
    var probe = PROBE_R;
    if (r.n > 0u) { probe = min(probe, 0.5 * r.r[0]); }
    if (poly_eval(h, probe) < 0.0) { return vec2<real>(ua, 0.5); }
    for (var i = 0u; i < r.n; i++) {
        var nxt = tmax;
        if (i + 1u < r.n) { nxt = r.r[i + 1u]; }
        if (poly_eval(h, 0.5 * (r.r[i] + nxt)) < 0.0) {
            return vec2<real>(max(ua - r.r[i], -1.0), real(i + 1u) + 0.5);
        }
    }
    return vec2<real>(-1.0, -1.0);
}

// Sliding speed (lambda - e').s (11.67); sliding lasts while > 0 (11.68).
fn speed(c: Ctx, u: real, s: vec2<real>) -> real {
    let l = lam(c, u);
    let mdp = P.mu1 * dph_(u);
    if (c.iso) {
        return dot(l, s) + mdp / c.kx;
    }
    let sp = vec2<real>(-s.y, s.x);
    let ks = kinv(c, s);
    let ksp = kinv(c, sp);
    let aa = dot(s, ks);
    let bb = dot(sp, ks);
    let dd = dot(sp, ksp);
    if (P.model == MODEL_ALGEBRAIC) {
        let n2 = dot(l, l);
        var thx: real = 0.0;
        if (n2 > 0.0) { thx = -c.ph * c.lx / n2; }
        return dot(l, s) + mdp * aa + P.mu1 * ph_(u) * thx * bb;
    }
    return dot(l, s) + mdp * aa - (dot(l, sp) + mdp * bb) * bb / dd;
}

// The unit vector s turned by the angle d (as the CPU's `rotate`).
fn rotate(s: vec2<real>, d: real) -> vec2<real> {
    if (d == 0.0) { return s; }
    let sn = sin_r(d);
    let cs = cos_r(d);
    return vec2<real>(cs * s.x - sn * s.y, sn * s.x + cs * s.y);
}

// dtheta/dtau for anisotropic K with lambda, p' frozen at um, at s0 turned by d: (F, F').
fn f_aniso(c: Ctx, s0: vec2<real>, th: real, um: real) -> vec2<real> {
    return f_aniso_x(c, s0, th, um).xy;
}

// (F, F', dF/du at fixed theta) (as the CPU's `f_aniso_x`).
fn f_aniso_x(c: Ctx, s0: vec2<real>, th: real, um: real) -> vec3<real> {
    let l = lam(c, um);
    let mu1 = P.mu1;
    let mdp = mu1 * dph_(um);
    let s = rotate(s0, th);
    let sp = vec2<real>(-s.y, s.x);
    let ks = kinv(c, s);
    let ksp = kinv(c, sp);
    let aa = dot(s, ks);
    let bb = dot(sp, ks);
    let dd = dot(sp, ksp);
    let n = dot(l, sp) + mdp * bb;
    let dn = -dot(l, s) + mdp * (dd - aa);
    let fu = (-c.ph * sp.y - 2.0 * mu1 * bb) / (mu1 * dd);
    return vec3<real>(n / (mu1 * dd), (dn * dd + 2.0 * n * bb) / (mu1 * dd * dd), fu);
}

// One exponential Rosenbrock-Euler piece: (theta', ok).
// The stable equilibrium of the frozen dθ/dτ = F(θ) at um reached from th (as the CPU's
// `equilibrium`).
fn equilibrium(c: Ctx, s0: vec2<real>, th: real, um: real) -> real {
    var t = th;
    for (var i = 0u; i < 60u; i++) {
        let f = f_aniso(c, s0, t, um);
        if (f.x == 0.0) { break; }
        var d = 0.5 * sign(f.x);
        if (f.y < 0.0) { d = clamp(-f.x / f.y, -0.5, 0.5); }
        t += d;
        if (abs(d) < 8.0 * EPS_R) { break; }
    }
    return t;
}

fn ere_piece(c: Ctx, s0: vec2<real>, th: real, ua: real, ub: real) -> vec2<real> {
    let um = 0.5 * (ua + ub);
    let dt = dtau(tau_(ua), tau_(ub));
    if (dt >= BIG) {
        // Into an edge: the equilibrium there (as the CPU).
        return vec2<real>(equilibrium(c, s0, th, ub), 1.0);
    }
    let f = f_aniso_x(c, s0, th, um);
    let z = f.y * dt;
    // phi1(z) = (e^z - 1)/z and w = phi2 - phi1/2, phi2 = (e^z - 1 - z)/z^2: their series for
    // small |z| (no cancellation), as the CPU.
    var phi1 = 1.0 + z * (0.5 + z * (1.0 / 6.0 + z * (1.0 / 24.0 + z * (1.0 / 120.0
        + z * (1.0 / 720.0 + z * (1.0 / 5040.0 + z * (1.0 / 40320.0 + z / 362880.0)))))));
    var w = -z * (1.0 / 12.0 + z * (1.0 / 24.0 + z * (1.0 / 80.0 + z * (1.0 / 360.0 + z / 2016.0))));
    if (abs(z) >= 0.1) {
        var e1: real = -1.0;
        if (z >= -30.0) { e1 = exp_r(min(z, 80.0)) - 1.0; }
        phi1 = e1 / z;
        w = (e1 - z) / (z * z) - 0.5 * e1 / z;
    }
    let d = dt * (phi1 * f.x + w * (ub - ua) * f.z);
    var ok: real = 1.0;
    if (abs(d) > 0.3 || z > 1.0) { ok = 0.0; }
    return vec2<real>(th + d, ok);
}

// One classical Runge-Kutta piece in tau (as the CPU's `rk4_piece`): (theta', ok).
fn rk4_piece(c: Ctx, s0: vec2<real>, th: real, ua: real, ub: real) -> vec2<real> {
    let dt = dtau(tau_(ua), tau_(ub));
    if (dt >= BIG) {
        return vec2<real>(equilibrium(c, s0, th, ub), 1.0);
    }
    let f1 = f_aniso_x(c, s0, th, ua);
    if (abs(f1.y * dt) > 1.5 || abs(f1.x * dt) > 0.2) {
        return vec2<real>(th, 0.0);
    }
    let uh = (ua + ub) / (1.0 + ua * ub + sqrt(max((1.0 - ua * ua) * (1.0 - ub * ub), 0.0)));
    let k1 = f1.x;
    let k2 = f_aniso_x(c, s0, th + 0.5 * dt * k1, uh).x;
    let k3 = f_aniso_x(c, s0, th + 0.5 * dt * k2, uh).x;
    let k4 = f_aniso_x(c, s0, th + dt * k3, ub).x;
    let d = dt * (k1 + 2.0 * (k2 + k3) + k4) / 6.0;
    var ok: real = 1.0;
    if (abs(d) > 0.3) { ok = 0.0; }
    return vec2<real>(th + d, ok);
}

struct Acc {
    f: vec2<real>,
    mu: real,
}

const G3X: array<real, 3> = array<real, 3>(-0.7745966692414834, 0.0, 0.7745966692414834);
const G3W: array<real, 3> = array<real, 3>(0.5555555555555556, 0.8888888888888888, 0.5555555555555556);

// The cubic Hermite basis (h00, h10, h01, h11) at w in [0, 1] (as the CPU's `hermite_basis`).
fn hermite_basis(w: real) -> vec4<real> {
    let w2 = w * w;
    let w3 = w2 * w;
    return vec4<real>(2.0 * w3 - 3.0 * w2 + 1.0, w3 - 2.0 * w2 + w, 3.0 * w2 - 2.0 * w3, w3 - w2);
}

// The stress of a piece that turned s0 by tha at ua to thb at ub (as the CPU's
// `integrate_turn`): cubic Hermite in u with ds/du = s_perp dtheta/du, dtheta/du = -F/p,
// inside the line where it turns slowly enough, else linear.
fn integrate_turn(c: Ctx, s0: vec2<real>, tha: real, thb: real, ua: real, ub: real, acc: Acc) -> Acc {
    let sa = rotate(s0, tha);
    let sb = rotate(s0, thb);
    let len = ua - ub;
    let pa = ph_(ua);
    let pb = ph_(ub);
    var da = vec2<real>(0.0, 0.0);
    var db = vec2<real>(0.0, 0.0);
    var herm = pa > 0.0 && pb > 0.0;
    if (herm) {
        let ra = -f_aniso_x(c, s0, tha, ua).x / pa;
        let rb = -f_aniso_x(c, s0, thb, ub).x / pb;
        herm = abs(ra) * len <= 1.0 && abs(rb) * len <= 1.0;
        da = vec2<real>(-sa.y, sa.x) * ra;
        db = vec2<real>(-sb.y, sb.x) * rb;
    }
    let half = 0.5 * len;
    let mid = 0.5 * (ua + ub);
    let dl = -len;
    var r = acc;
    for (var g = 0u; g < 3u; g++) {
        let u = mid + half * G3X[g];
        let w = 0.5 * (1.0 - G3X[g]);
        var s: vec2<real>;
        if (herm) {
            let h = hermite_basis(w);
            s = sa * h.x + da * (h.y * dl) + sb * h.z + db * (h.w * dl);
        } else {
            s = sa * (1.0 - w) + sb * w;
        }
        let t = s * (-P.mu1 * ph_(u) * G3W[g] * half);
        r.f += t;
        r.mu += u * t.y;
    }
    return r;
}

struct Turn {
    s: vec2<real>,
    acc: Acc,
}

// The anisotropic march from un to un1 (as the CPU's `ere_int`): Runge-Kutta pieces,
// pieces into an edge halved 8 times, pieces still stiff after 6 halvings exponential;
// integrates the stress into acc.
fn ere_int(c: Ctx, s0: vec2<real>, un: real, un1: real, acc0: Acc) -> Turn {
    var acc = acc0;
    var fin = false;
    var th: real = 0.0;
    let len = un - un1;
    var depth = 0u;
    var k = 0u;
    for (var guard = 0u; guard < 4096u; guard++) {
        let scale = 1.0 / real(1u << depth);
        let ua = un - len * real(k) * scale;
        var ub = un1;
        if (k + 1u != (1u << depth)) { ub = un - len * real(k + 1u) * scale; }
        let edge = ub <= -1.0 || ua >= 1.0;
        var r: vec2<real>;
        if (edge && depth < 8u) {
            r = vec2<real>(th, 0.0);
        } else if (depth < 6u || edge) {
            r = rk4_piece(c, s0, th, ua, ub);
        } else {
            r = ere_piece(c, s0, th, ua, ub);
        }
        if (r.y == 0.0 && depth < 16u) {
            depth += 1u;
            k *= 2u;
            continue;
        }
        // Still turning too fast after 16 bisections: the stiff limit (as the CPU).
        var thb = r.x;
        if (r.y == 0.0) { thb = equilibrium(c, s0, th, 0.5 * (ua + ub)); }
        acc = integrate_turn(c, s0, th, thb, ua, ub, acc);
        th = thb;
        k += 1u;
        loop {
            if (!(depth > 0u && k % 2u == 0u)) { break; }
            k /= 2u;
            depth -= 1u;
        }
        if (depth == 0u && k == 1u) { fin = true; break; }
    }
    if (!fin) { g_cut = true; }
    var out: Turn;
    out.s = rotate(s0, th);
    out.acc = acc;
    return out;
}

fn relax_half_angle(s: vec2<real>, u: vec2<real>, e: real) -> vec2<real> {
    let c = dot(s, u);
    let sn = u.x * s.y - u.y * s.x;
    var t: real = 0.0;
    if (c >= 0.0) {
        t = e * sn / (1.0 + c);
    } else if (sn != 0.0) {
        t = e * (1.0 - c) / sn;
    } else {
        return s;
    }
    let up = vec2<real>(-u.y, u.x);
    if (abs(t) > BIG_T_R) { return -u + up * (2.0 / t); }
    let t2 = t * t;
    let r = u * ((1.0 - t2) / (1.0 + t2)) + up * (2.0 * t / (1.0 + t2));
    // |r| = 1 up to rounding: one Newton step for 1/|r| (as the CPU).
    return r * (1.5 - 0.5 * dot(r, r));
}

struct Slide {
    s: vec2<real>,
    ef: vec2<real>,
}

fn advance_dt(c: Ctx, st: Slide, un: real, un1: real, dt: real) -> Slide {
    let um = 0.5 * (un + un1);
    let l = lam(c, um);
    var out = st;
    if (P.model == MODEL_ALGEBRAIC) {
        out.s = unit_or(lam(c, un1), st.s);
        return out;
    }
    if (P.model == MODEL_FICTITIOUS_LINEAR) {
        let ln = len_r(l);
        if (ln == 0.0) { return st; }
        let pm = ph_(um);
        let ax = c.kx * ln / P.mu1;
        let ay = c.ky * ln / P.mu1;
        var ex: real = 0.0;
        var ey: real = 0.0;
        if (dt < BIG) { ex = exp_r(-ax * dt); ey = exp_r(-ay * dt); }
        out.ef = vec2<real>(ex * st.ef.x - l.x * pm * (1.0 - ex) / ax,
                           ey * st.ef.y - l.y * pm * (1.0 - ey) / ay);
        out.s = dir_from_e(c, out.ef, un1);
        return out;
    }
    if (c.iso) {
        let ln = len_r(l);
        if (ln == 0.0) { return st; }
        let cc = (c.kx * ln / P.mu1) * dt;
        var e: real = 0.0;
        var g: real = 0.5;
        if (dt < BIG) {
            e = exp_r(-min(cc, 80.0));
            // g = 1/2 - 1/C + 1/(e^C - 1): its Bernoulli series below 1 (no cancellation;
            // truncation < 6e-13 at C = 1), above from e = exp(-C): 1/(e^C - 1) = e/(1 - e).
            let c2 = cc * cc;
            if (cc < 1.0) {
                g = cc * (1.0 / 12.0 - c2 * (1.0 / 720.0 - c2 * (1.0 / 30240.0
                    - c2 * (1.0 / 1209600.0 - c2 / 47900160.0))));
            } else if (cc < 40.0) {
                g = 0.5 - 1.0 / cc + e / (1.0 - e);
            } else {
                g = 0.5 - 1.0 / cc;
            }
        }
        let beta = c.ph * l.x / (ln * ln);
        let psi = beta * (un - un1) * g;
        let cp = cos_r(psi);
        let sp = sin_r(psi);
        let u0 = l / ln;
        let u = vec2<real>(u0.x * cp - u0.y * sp, u0.x * sp + u0.y * cp);
        out.s = relax_half_angle(st.s, u, e);
        return out;
    }
    // Anisotropic exact steps are marched (and integrated) by ere_int, never here.
    return out;
}

fn integrate_piece(c: Ctx, ua: real, ub: real, sa: vec2<real>, sm: vec2<real>, sb: vec2<real>, acc: Acc) -> Acc {
    let half = 0.5 * (ua - ub);
    let mid = 0.5 * (ua + ub);
    var r = acc;
    for (var g = 0u; g < 3u; g++) {
        let u = mid + half * G3X[g];
        var s: vec2<real>;
        if (P.model == MODEL_ALGEBRAIC) {
            s = unit_or(lam(c, u), sa);
        } else {
            let w = 0.5 * (1.0 - G3X[g]);
            let l0 = 2.0 * (w - 0.5) * (w - 1.0);
            let l1 = -4.0 * w * (w - 1.0);
            let l2 = 2.0 * w * (w - 0.5);
            s = sa * l0 + sm * l1 + sb * l2;
        }
        let t = s * (-P.mu1 * ph_(u) * G3W[g] * half);
        r.f += t;
        r.mu += u * t.y;
    }
    return r;
}

struct Step {
    mid: Slide,
    end: Slide,
    acc: Acc,
    has: bool,
}

// fine + (fine - whole)/3, renormalized (as the CPU's `extrapolate`).
fn extrapolate(fine: Slide, whole: Slide) -> Slide {
    var o: Slide;
    let v = fine.s + (fine.s - whole.s) / 3.0;
    let n = len_r(v);
    o.s = fine.s;
    if (n > 0.0) { o.s = v / n; }
    o.ef = fine.ef + (fine.ef - whole.ef) / 3.0;
    return o;
}

// ds/du of the isotropic exact sliding model (as the CPU's `dsdx`, times x0).
fn dsdu(c: Ctx, u: real, s: vec2<real>) -> vec2<real> {
    let sp = vec2<real>(-s.y, s.x);
    return sp * (-c.kx * dot(lam(c, u), sp) / (P.mu1 * ph_(u)));
}

// The stress over [ub, ua], s the cubic Hermite interpolant in v = atanh(u) (as the CPU's
// `integrate_hermite_v`): s_a exactly, the rest by 3-point Gauss in v.
fn integrate_hermite_v(ua: real, ub: real, va: real, vb: real, sa: vec2<real>, da: vec2<real>,
                       sb: vec2<real>, db: vec2<real>, acc: Acc) -> Acc {
    var r = acc;
    let w0 = (ua - ua * ua * ua / 3.0) - (ub - ub * ub * ub / 3.0);
    let w1 = (0.5 * ua * ua - 0.25 * ua * ua * ua * ua) - (0.5 * ub * ub - 0.25 * ub * ub * ub * ub);
    r.f += sa * (-P.mu1 * w0);
    r.mu += -P.mu1 * w1 * sa.y;
    let half = 0.5 * (va - vb);
    let mid = 0.5 * (va + vb);
    let dl = vb - va;
    for (var g = 0u; g < 3u; g++) {
        let u = tanh_r(mid + half * G3X[g]);
        let h = hermite_basis(0.5 * (1.0 - G3X[g]));
        let ds = da * (h.y * dl) + (sb - sa) * h.z + db * (h.w * dl);
        let q = 1.0 - u * u;
        let t = ds * (-P.mu1 * q * q * G3W[g] * half);
        r.f += t;
        r.mu += u * t.y;
    }
    return r;
}

// As the CPU's `integrate_smooth`.
// ta, tb: tau = atanh(u) at the ends, which is v here.
fn integrate_smooth(c: Ctx, ua: real, ub: real, ta: real, tb: real, st: Slide, mid: Slide,
                    end: Slide, acc: Acc) -> Acc {
    if (ph_(ua) > 0.0 && ph_(ub) > 0.0) {
        let va = ta;
        let vb = tb;
        let hv = va - vb;
        let da = dsdu(c, ua, st.s) * (1.0 - ua * ua);
        let db = dsdu(c, ub, end.s) * (1.0 - ub * ub);
        if (len_r(da) * hv <= 1.0 && len_r(db) * hv <= 1.0) {
            return integrate_hermite_v(ua, ub, va, vb, st.s, da, end.s, db, acc);
        }
    }
    return integrate_piece(c, ua, ub, st.s, mid.s, end.s, acc);
}

// One sliding step from ua down to ub (as the CPU's `step_tau`).
fn step_tau(c: Ctx, st: Slide, ua: real, ub: real, ta: real, tm: real, tb: real) -> Step {
    let um = 0.5 * (ua + ub);
    var o: Step;
    o.acc.f = vec2<real>(0.0, 0.0);
    o.acc.mu = 0.0;
    o.has = false;
    if (P.model == MODEL_EXACT && !c.iso) {
        let t1 = ere_int(c, st.s, ua, um, o.acc);
        let t2 = ere_int(c, t1.s, um, ub, t1.acc);
        o.mid = st;
        o.mid.s = t1.s;
        o.end = st;
        o.end.s = t2.s;
        o.acc = t2.acc;
        o.has = true;
        return o;
    }
    let mid = advance_dt(c, st, ua, um, dtau(ta, tm));
    let fine = advance_dt(c, mid, um, ub, dtau(tm, tb));
    let whole = advance_dt(c, st, ua, ub, dtau(ta, tb));
    o.mid = mid;
    o.end = extrapolate(fine, whole);
    if (P.model == MODEL_EXACT) {
        o.acc = integrate_smooth(c, ua, ub, ta, tb, st, mid, o.end, o.acc);
        o.has = true;
    }
    return o;
}

fn step(c: Ctx, st: Slide, ua: real, ub: real) -> Step {
    return step_tau(c, st, ua, ub, tau_(ua), tau_(0.5 * (ua + ub)), tau_(ub));
}

fn integrate_step(c: Ctx, ua: real, ub: real, st: Slide, stp: Step, acc: Acc) -> Acc {
    if (stp.has) {
        var r = acc;
        r.f += stp.acc.f;
        r.mu += stp.acc.mu;
        return r;
    }
    return integrate_piece(c, ua, ub, st.s, stp.mid.s, stp.end.s, acc);
}

fn adh_integral(c: Ctx, ua: real, e0: vec2<real>, ue: real, acc: Acc) -> Acc {
    let half = 0.5 * (ua - ue);
    let mid = 0.5 * (ua + ue);
    var r = acc;
    for (var g = 0u; g < 3u; g++) {
        let u = mid + half * G3X[g];
        let t = kmul(c, e_adh(c, ua, e0, u)) * (G3W[g] * half);
        r.f += t;
        r.mu += u * t.y;
    }
    return r;
}

// Illinois on the sliding speed with the step map from un (as the CPU's `locate_readhesion`).
fn locate_readhesion(c: Ctx, st: Slide, un: real, pos: real, fpos: real, neg: real, fneg: real) -> real {
    var a = pos;
    var fa = fpos;
    var b = neg;
    var fb = fneg;
    var side = 0;
    for (var it = 0u; it < 60u; it++) {
        if (abs(a - b) <= TOL_U_R) { break; }
        var x = (a * fb - b * fa) / (fb - fa);
        if (!(x < a && x > b)) { x = 0.5 * (a + b); }
        let fx = speed(c, x, step(c, st, un, x).end.s);
        if (fx > 0.0) {
            a = x;
            fa = fx;
            if (side == 1) { fb *= 0.5; }
            side = 1;
        } else {
            b = x;
            fb = fx;
            if (side == -1) { fa *= 0.5; }
            side = -1;
        }
        if (fx == 0.0) { break; }
    }
    return b;
}

// The re-adhesion in the flagged step, decided with the step map (as the CPU's
// `find_readhesion`): (1, u_r) or (0, 0).
fn find_readhesion(c: Ctx, st: Slide, un: real, um: real, un1: real, end_speed: real) -> vec2<real> {
    let fa = speed(c, un, st.s);
    let end_stops = un1 > -1.0 && end_speed <= 0.0;
    if (fa <= 0.0) {
        if (end_stops) { return vec2<real>(1.0, un1); }
        return vec2<real>(0.0, 0.0);
    }
    let fm = speed(c, um, step(c, st, un, um).end.s);
    if (fm <= 0.0) {
        return vec2<real>(1.0, locate_readhesion(c, st, un, un, fa, um, fm));
    }
    if (end_stops) {
        return vec2<real>(1.0, locate_readhesion(c, st, un, um, fm, un1, end_speed));
    }
    return vec2<real>(0.0, 0.0);
}

// Set when a bounded loop of the current line ended before its work was done (llvmpipe cuts
// an invocation's loops short beyond a cap): the line then reports itself unfinished.
var<private> g_cut: bool;
// The counting build (COUNTING, set by the host): the work units of this invocation in the
// current phase (one per adhesion zone and per sliding step of a line march), and on lane 0
// the point's totals: the useful units summed over the lanes, and the capacity, the lanes
// times the longest lane's units, summed over the phases (lanes run a phase in lock step).
var<private> g_work: u32;
var<private> g_useful: u32;
var<private> g_capacity: u32;
// A companion dispatch (P.mode 1, 2): the solution's record of the point on this lane.
var<private> g_base: SlipOut;

fn mix_sig(sig: u32, code: u32) -> u32 {
    return (sig ^ code) * 16777619u;
}

fn solve_line(y: real, sx: real, sy: real, phi: real) -> LineOut {
    var out: LineOut;
    out.fx = 0.0;
    out.fy = 0.0;
    out.mu = 0.0;
    out.adh = 0.0;
    out.sig = 2166136261u;
    out.lead = 0u;
    // 0 until the march is seen to reach the trailing edge: a march cut short by llvmpipe may
    // skip the statements after its loops.
    out.ok = 0u;
    g_cut = false;
    let x0 = x0_of(y);
    if (!(x0 > 0.0)) {
        out.ok = 1u;
        return out;
    }
    var c: Ctx;
    c.y = y;
    c.x0 = x0;
    c.lx = sx + phi * y;
    c.sy = sy;
    c.ph = phi * x0;
    c.kx = P.kx * x0 / P.p0;
    c.ky = P.ky * x0 / P.p0;
    c.iso = P.iso == 1u;
    var acc: Acc;
    acc.f = vec2<real>(0.0, 0.0);
    acc.mu = 0.0;
    let steps = real(max(P.steps, 1u));

    // state: 0 adhesion, 1 sliding
    var state = 0u;
    var xa: real = 1.0;
    var e0 = vec2<real>(0.0, 0.0);
    var leading = true;
    var st: Slide;
    st.s = vec2<real>(1.0, 0.0);
    st.ef = vec2<real>(0.0, 0.0);
    var check_start = false;
    let lam0 = lam(c, 1.0);
    if (len_r(kmul(c, lam0)) > 2.0 * P.mu0) {
        out.lead = 1u;
        state = 1u;
        st.s = unit_or(lam0, vec2<real>(1.0, 0.0));
    }
    var zones = 0u;
    // Set when the line is marched to its trailing edge. llvmpipe caps the work of an
    // invocation and silently cuts loops short beyond it: the host then solves the point on
    // the CPU instead of using a truncated march.
    var done = false;
    loop {
        zones += 1u;
        let last_zone = zones >= MAX_ZONES;
        if (COUNTING) { g_work += 1u; }
        if (state == 0u) {
            out.sig = mix_sig(out.sig, 1u);
            // At the zone cap the line slides to its end (see src/steady/line.rs).
            var end = vec2<real>(xa, 0.5);
            if (!last_zone) { end = transition(c, xa, e0, leading); }
            let xe = end.x;
            acc = adh_integral(c, xa, e0, xe, acc);
            out.adh += xa - xe;
            if (end.y < 0.0) {
                done = true;
                break;
            }
            out.sig = mix_sig(out.sig, 16u + u32(end.y));
            let ea = e_adh(c, xa, e0, xe);
            var s = dir_from_e(c, ea, xe);
            if (P.model == MODEL_ALGEBRAIC) { s = unit_or(lam(c, xe), s); }
            st.s = s;
            st.ef = ea * (P.mu1 / P.mu0);
            check_start = xe < xa;
            xa = xe;
            state = 1u;
            leading = false;
        } else {
            out.sig = mix_sig(out.sig, 2u);
            let us = xa;
            if (check_start && !last_zone && speed(c, us, st.s) <= 0.0) {
                out.sig = mix_sig(out.sig, 7u);
                e0 = -kinv(c, st.s) * (P.mu1 * ph_(us));
                xa = us;
                state = 0u;
                leading = false;
                continue;
            }
            let len = us + 1.0;
            let n = max(u32(ceil(steps * len / 2.0 - 1e-9)), 1u);
            let h = len / real(n);
            // Steps into an edge split at h/4 (as the CPU; the anisotropic march grades
            // inside).
            let grade = c.iso || P.model != MODEL_EXACT;
            var lead = 0u;
            if (grade && us >= 1.0) { lead = 1u; }
            var tail = 0u;
            if (grade) { tail = 1u; }
            let total = n + lead + tail;
            var un = us;
            var tn = tau_(us);
            var readhere = false;
            var ur: real = 0.0;
            for (var i = 0u; i < total; i++) {
                var un1: real;
                if (i + 1u == total) {
                    un1 = -1.0;
                } else if (i < lead) {
                    un1 = 1.0 - 0.25 * h;
                } else if (i + 1u - lead < n) {
                    un1 = us - real(i + 1u - lead) * h;
                } else {
                    un1 = -1.0 + 0.25 * h;
                }
                if (un1 >= un && un1 > -1.0) { continue; }
                if (COUNTING) { g_work += 1u; }
                let um = 0.5 * (un + un1);
                let tm = tau_(um);
                let tn1 = tau_(un1);
                let stp = step_tau(c, st, un, un1, tn, tm, tn1);
                let bad_mid = speed(c, um, stp.mid.s) <= 0.0;
                let es = speed(c, un1, stp.end.s);
                var fr = vec2<real>(0.0, 0.0);
                if (!last_zone && (bad_mid || (un1 > -1.0 && es <= 0.0))) {
                    fr = find_readhesion(c, st, un, um, un1, es);
                }
                if (fr.x > 0.5) {
                    ur = fr.y;
                    let pe = step(c, st, un, ur);
                    acc = integrate_step(c, un, ur, st, pe, acc);
                    st = pe.end;
                    readhere = true;
                    break;
                }
                acc = integrate_step(c, un, un1, st, stp, acc);
                st = stp.end;
                un = un1;
                tn = tn1;
            }
            if (!readhere) {
                done = un == -1.0;
                break;
            }
            e0 = -kinv(c, st.s) * (P.mu1 * ph_(ur));
            xa = ur;
            state = 0u;
            leading = false;
        }
    }
    out.fx = acc.f.x;
    out.fy = acc.f.y;
    out.mu = acc.mu;
    out.ok = u32(done && !g_cut);
    return out;
}

// ---------------------------------------------------------------- phi = 0 closed form

// (int |t| dx, int x|t| dx, adhesion length) in SI, per unit width (11.92)-(11.97).
fn closed_line(sigma: real, x0: real) -> vec3<real> {
    if (!(x0 > 0.0)) { return vec3<real>(0.0, 0.0, 0.0); }
    if (sigma == 0.0) { return vec3<real>(0.0, 0.0, 2.0 * x0); }
    // Dimensionless: u = x/x0, stress / p0.
    let kap = P.kx * x0 / P.p0 * sigma;
    let us = clamp(kap / P.mu0 - 1.0, -1.0, 1.0);
    let d = 1.0 - us;
    let ta = 0.5 * kap * d * d;
    let ma = kap * ((1.0 - us * us) / 2.0 - (1.0 - us * us * us) / 3.0);
    let ts = P.mu1 * ((us - us * us * us / 3.0) + 2.0 / 3.0);
    let msl = P.mu1 * ((us * us / 2.0 - us * us * us * us / 4.0) - 0.25);
    let s = P.p0 * x0;
    return vec3<real>((ta + ts) * s, (ma + msl) * s * x0, d * x0);
}

// ---------------------------------------------------------------- workgroup phases

// A workgroup solves PTS slip points (PTS and the pool size MAX_LINES come from the host,
// chosen from the adapter's workgroup memory). Their lines share one pool: each pass lays
// out the lines of as many points as the pool holds (a wave), orders them by an estimate of
// their cost (the sliding length of the line's mean slip) so that lanes running in lock step
// get lines of similar work, marches them, and then each point's own lane (lane q for the
// point q) scans, merges and sums that point's lines in their y order, as one workgroup
// per point did. The zone-change searches of all the points run together on all lanes.

struct LineRec {
    v: real,
    w: real,
    fx: real,
    fy: real,
    mz: real,
    adh: real,
    sig: u32,
    lead: u32,
}

const PTS: u32 = PTS_HOST;
const MAX_PAIRS: u32 = PTS * MAX_NEW;
const TREE: u32 = MAX_PAIRS + WG;
const MODE_OFF: u32 = 0u;
const MODE_CLOSED: u32 = 1u;
const MODE_MARCH: u32 = 2u;

// Per point q: its edges at q * MAX_EDGES, its new edges at q * MAX_NEW, its pairs at
// q * MAX_NEW.
var<workgroup> sh_mode: array<u32, PTS>;
var<workgroup> sh_edges: array<real, PTS * MAX_EDGES>;
var<workgroup> sh_nedges: array<u32, PTS>;
var<workgroup> sh_new: array<real, PTS * MAX_NEW>;
var<workgroup> sh_nnew: array<atomic<u32>, PTS>;
var<workgroup> sh_le: array<real, MAX_LE>;
// The pool and the current wave: each point's first slot and line count (0: not in it).
var<workgroup> sh_lines: array<LineRec, MAX_LINES>;
// The order of the wave's marches: (cost key << 16) | (0xffff - slot), sorted descending
// (a bitonic sort over KEYS, the power of two >= MAX_LINES; 0 pads).
var<workgroup> sh_key: array<u32, KEYS_HOST>;
var<workgroup> sh_off: array<u32, PTS>;
var<workgroup> sh_cnt: array<u32, PTS>;
var<workgroup> sh_total: u32;
var<workgroup> sh_wave_lo: u32;
// The wave's points lo..hi (the next wave starts at hi).
var<workgroup> sh_wave_hi: u32;
// The slots laid out and the sort's compare-exchanges: fewer when a loop was cut short,
// and then every point of the wave fails.
var<workgroup> sh_laid: atomic<u32>;
// Set when a loop with barriers inside ended early on some lanes (llvmpipe's cap on an
// invocation's loop iterations ends the loop it falls in): the lanes no longer meet at the
// same barriers, and every point of the workgroup goes to the CPU.
var<workgroup> sh_desync: atomic<u32>;
var<workgroup> sh_stages: u32;
// The searches: each point's pairs, the list of all of them, bisection steps left per pair
// (0: done), pairs still searching, each tree node's result (0 same signature, 1 different,
// 2 not evaluated).
var<workgroup> sh_pair_lo: array<real, MAX_PAIRS>;
var<workgroup> sh_pair_hi: array<real, MAX_PAIRS>;
var<workgroup> sh_pair_sig: array<u32, MAX_PAIRS>;
var<workgroup> sh_pair_left: array<u32, MAX_PAIRS>;
var<workgroup> sh_np: array<u32, PTS>;
var<workgroup> sh_plist: array<u32, MAX_PAIRS>;
var<workgroup> sh_npairs: u32;
var<workgroup> sh_active: u32;
var<workgroup> sh_tree: array<u32, TREE>;
// Per point: splits, lines solved, search lines, the sums, whether they are final.
var<workgroup> sh_splits: array<u32, PTS>;
var<workgroup> sh_lused: array<u32, PTS>;
var<workgroup> sh_used: array<atomic<u32>, PTS>;
var<workgroup> sh_tot: array<vec4<real>, PTS>;
// Per point with zone changes: the pieces of its edges the second pass solves again (a bit
// per piece, 64 pieces >= MAX_EDGES - 1), and the first pass's sum over the others.
var<workgroup> sh_fmask: array<vec2<u32>, PTS>;
var<workgroup> sh_kept: array<vec4<real>, PTS>;
var<workgroup> sh_summed: array<u32, PTS>;
// Set when a workgroup array was too small for a slip point or one of its loops was cut
// short: the host then solves the point on the CPU instead (so that GPU and CPU always answer
// the same problem).
var<workgroup> sh_ovf: array<atomic<u32>, PTS>;
// Lines of the point marched to their end in the current wave (see solve_line's `done`).
var<workgroup> sh_done: array<atomic<u32>, PTS>;
var<workgroup> sh_work_sum: atomic<u32>;
// The counting build: the busiest lane's units in each round of the current phase.
const ROUNDS: u32 = 48u;
var<workgroup> sh_round: array<atomic<u32>, ROUNDS>;

// The counting build, after a lane's work in round `round` of a phase (a round: one
// iteration of a loop the lanes run in lock step, reconverging after it).
fn count_line(round: u32) {
    if (!COUNTING) { return; }
    atomicMax(&sh_round[min(round, ROUNDS - 1u)], g_work);
    atomicAdd(&sh_work_sum, g_work);
    g_work = 0u;
}

// The end of a phase of the counting build (in uniform control flow): lane 0 adds the
// phase's useful units and its lock-step capacity, the lanes times the busiest lane's units
// summed over the rounds.
fn count_phase(lid: u32) {
    if (!COUNTING) { return; }
    workgroupBarrier();
    if (lid == 0u) {
        g_useful += atomicLoad(&sh_work_sum);
        atomicStore(&sh_work_sum, 0u);
        for (var r = 0u; r < ROUNDS; r++) {
            g_capacity += WG * atomicLoad(&sh_round[r]);
            atomicStore(&sh_round[r], 0u);
        }
    }
    workgroupBarrier();
}

fn leading_margin(y: real, sx: real, sy: real, phi: real) -> real {
    let x0 = x0_of(y);
    let lx = sx + phi * y;
    let ly = sy - phi * x0;
    let kx = P.kx / P.p0;
    let ky = P.ky / P.p0;
    return len_r(vec2<real>(kx * lx, ky * ly)) * x0 - 2.0 * P.mu0;
}

// The ordering key of a line at v of a point: the sliding length, in u = x/x0 from the
// leading edge, of a line with the mean |K lambda| of this one ((11.58)-(11.60) with a
// parabolic pressure), quantized. Lines that slide longer take more sliding steps.
fn cost_key(v: real, sx: real, sy: real, phi: real) -> u32 {
    let y = map_y(v).x;
    let x0 = x0_of(y);
    let lx = sx + phi * y;
    let ph = phi * x0;
    let kx = P.kx * x0 / P.p0;
    let ky = P.ky * x0 / P.p0;
    let d = sqrt(kx * kx * lx * lx + ky * ky * (sy * sy + ph * ph / 3.0)) / P.mu0;
    return u32(clamp(d, 0.0, 2.0) * 512.0);
}

// Insert the point q's new edges sh_new[q, 0..n) into its sorted edges, drop near-duplicates
// (the point's lane only). With `track` (the search's edges), sh_fmask[q] is carried from
// the old pieces to the new: a new piece is solved again where the old piece that holds it
// was marked, and every unmarked old piece must come through unchanged (its lines are in
// sh_kept[q]), else the point fails.
fn merge_edges(q: u32, n: u32, track: bool) {
    let eb = q * MAX_EDGES;
    let nb = q * MAX_NEW;
    var ne = sh_nedges[q];
    var old: array<real, MAX_EDGES>;
    let on = ne;
    var copied = 0u;
    if (track) {
        for (var i = 0u; i < on; i++) {
            old[i] = sh_edges[eb + i];
            copied += 1u;
        }
    }
    // Every loop counted: a loop cut short (llvmpipe's work cap) fails the point.
    var ran = 0u;
    var want = n;
    for (var i = 0u; i < n; i++) {
        ran += 1u;
        if (ne < MAX_EDGES) {
            sh_edges[eb + ne] = sh_new[nb + i];
            ne += 1u;
        } else {
            atomicStore(&sh_ovf[q], 1u);
        }
    }
    // Insertion sort; then each cluster closer than the tolerance becomes the midpoint of
    // its first and last member, or the outer end it reaches (mirror-invariant, as the CPU).
    if (ne > 1u) { want += ne - 1u; }
    for (var i = 1u; i < ne; i++) {
        ran += 1u;
        let key = sh_edges[eb + i];
        var j = i;
        loop {
            if (j == 0u || sh_edges[eb + j - 1u] <= key) { break; }
            sh_edges[eb + j] = sh_edges[eb + j - 1u];
            j -= 1u;
        }
        sh_edges[eb + j] = key;
    }
    let lo = map_lo();
    let hi = map_hi();
    let tol = TOL_EDGE_R * (hi - lo);
    var m = 0u;
    var first = sh_edges[eb];
    want += ne;
    for (var i = 1u; i <= ne; i++) {
        ran += 1u;
        // A cluster ends at i - 1 where the gap to the next edge exceeds the tolerance.
        var split = i == ne;
        if (!split) { split = sh_edges[eb + i] - sh_edges[eb + i - 1u] > tol; }
        if (split) {
            let last = sh_edges[eb + i - 1u];
            var nxt = last;
            if (i < ne) { nxt = sh_edges[eb + i]; }
            var e = 0.5 * (first + last);
            if (first - lo <= tol) { e = lo; } else if (hi - last <= tol) { e = hi; }
            // m <= i - 1: the write never reaches an edge still to be read.
            sh_edges[eb + m] = e;
            m += 1u;
            first = nxt;
        }
    }
    sh_nedges[q] = m;
    // A merge cut short (llvmpipe's cap on an invocation's loop work) must not pass for a
    // result: the edges must run from lo to hi, strictly increasing.
    var ok = m >= 2u && sh_edges[eb] == lo && sh_edges[eb + m - 1u] == hi;
    if (m > 1u) { want += m - 1u; }
    for (var k = 1u; k < m; k++) {
        ran += 1u;
        if (!(sh_edges[eb + k] > sh_edges[eb + k - 1u])) { ok = false; }
    }
    if (ran != want) { ok = false; }
    if (track && ok) {
        let om = sh_fmask[q];
        var nm = vec2<u32>(0u);
        var o = 0u;
        var kept = 0u;
        var swept = 0u;
        var intact = true;
        for (var j = 0u; j + 1u < m; j++) {
            swept += 1u;
            let a = sh_edges[eb + j];
            let b = sh_edges[eb + j + 1u];
            let mid = 0.5 * (a + b);
            for (var it = 0u; it < MAX_EDGES && o + 2u < on && old[o + 1u] <= mid; it++) {
                o += 1u;
            }
            // Checked, not trusted: a loop cut short leaves o behind.
            if (!(old[o] <= mid && mid <= old[o + 1u])) { intact = false; }
            if (mask_has(om, o)) {
                nm = mask_set(nm, j);
            } else {
                kept += 1u;
                if (a != old[o] || b != old[o + 1u]) { intact = false; }
            }
        }
        if (copied != on || swept + 1u != m
            || kept + countOneBits(om.x) + countOneBits(om.y) + 1u != on) {
            intact = false;
        }
        if (!intact) {
            // A new edge merged with an old one and moved a kept piece (possible where a piece
            // is narrower than the merge tolerance), or a loop was cut short: every piece is
            // solved again, none kept.
            nm = vec2<u32>(0u);
            for (var j = 0u; j + 1u < m; j++) { nm = mask_set(nm, j); }
            sh_kept[q] = vec4<real>(0.0);
        }
        sh_fmask[q] = nm;
    }
    if (!ok) { atomicStore(&sh_ovf[q], 1u); }
}

// A line's (F_x, F_y, M_z^D) per unit width in SI, N/m and N m/m (the CPU's LineForces).
fn line_si(y: real, lo: LineOut) -> vec3<real> {
    let x0 = x0_of(y);
    let s = P.p0 * x0;
    return vec3<real>(lo.fx * s, lo.fy * s, (x0 * lo.mu - y * lo.fx) * s);
}

// Whether a jump search may stop at the bracket of width w whose ends' lines (those of the
// midpoints that last moved them) are ea and eb, sig 1 where evaluated (as the CPU's
// jump_located).
fn jump_located(ea: LineRec, eb: LineRec, w: real) -> bool {
    if (ea.sig != 1u || eb.sig != 1u) { return false; }
    let d = max(max(abs(ea.fx - eb.fx), abs(ea.fy - eb.fy)), abs(ea.mz - eb.mz) / P.a);
    return w <= P.jump_cap && d * w <= P.jump;
}

// Whether the search of the pair whose end lines sit at pool slots ea, ea + 1 is done at the
// bracket [a, b]: at the floor tol, or the jump located (the CPU's loop condition).
fn search_done(ea: u32, a: real, b: real, tol: real) -> bool {
    return abs(b - a) <= tol || jump_located(sh_lines[ea], sh_lines[ea + 1u], abs(b - a));
}

fn line_at(q: u32, v: real, w: real, sx: real, sy: real, phi: real) -> LineRec {
    let yj = map_y(v);
    let lo = solve_line(yj.x, sx, sy, phi);
    if (lo.ok == 1u) {
        atomicAdd(&sh_done[q], 1u);
    }
    let f = line_si(yj.x, lo);
    var r: LineRec;
    r.v = v;
    r.w = w * yj.y;
    r.fx = f.x;
    r.fy = f.y;
    r.mz = f.z;
    r.adh = lo.adh * x0_of(yj.x);
    r.sig = lo.sig;
    r.lead = lo.lead;
    return r;
}

// Whether this invocation's loops still run (see store_point): one iteration of a loop
// whose trip count, min(P.count, 1) = 1, is not a compile-time constant.
fn canary_alive() -> bool {
    var ran = 0u;
    for (var z = 0u; z < min(P.count, 1u); z++) {
        ran += 1u;
    }
    return ran == 1u;
}

// A point's output record: (fx, fy, mz_d, adhesion area), lines solved, splits (or
// STATUS_UNFINISHED); no lane work.
fn slip_out(t: vec4<real>, lines: u32, splits: u32) -> SlipOut {
    return SlipOut(t.x, t.y, t.z, t.w, lines, splits, 0u, 0u, t.x, t.y, t.z, t.x, t.y, t.z, 0.0, 0.0);
}

// The point of the current wave that slot s belongs to (PTS if none: a loop cut short).
fn point_of(s: u32, wlo: u32, whi: u32) -> u32 {
    for (var q = wlo; q < whi; q++) {
        if (sh_cnt[q] > 0u && s >= sh_off[q] && s < sh_off[q] + sh_cnt[q]) {
            return q;
        }
    }
    return PTS;
}

fn mask_has(m: vec2<u32>, p: u32) -> bool {
    if (p < 32u) { return ((m.x >> p) & 1u) == 1u; }
    return ((m.y >> (p - 32u)) & 1u) == 1u;
}

fn mask_set(m: vec2<u32>, p: u32) -> vec2<u32> {
    if (p < 32u) { return vec2<u32>(m.x | (1u << p), m.y); }
    return vec2<u32>(m.x, m.y | (1u << (p - 32u)));
}

// The piece of the k-th set bit of m (64 if none: k out of range, or a loop cut short).
fn nth_piece(m: vec2<u32>, k: u32) -> u32 {
    var w = m.x;
    var base = 0u;
    var kk = k;
    let c0 = countOneBits(m.x);
    if (kk >= c0) {
        w = m.y;
        base = 32u;
        kk -= c0;
    }
    // Clear the kk lowest set bits.
    var cleared = 0u;
    for (var i = 0u; i < kk && w != 0u; i++) {
        w &= w - 1u;
        cleared += 1u;
    }
    if (w == 0u || cleared != kk) { return 64u; }
    return base + firstTrailingBit(w);
}

// Kahan sum of (fx, fy, mz, adh) * w over the point q's lines of the wave, taken in
// mirrored pairs (i, n - 1 - i) from the outside in: a mirrored problem gives the mirrored
// sums bit for bit (as the CPU). With `skip`, the lines of the pieces in sh_fmask[q] count
// zero (the first pass's sum of the pieces the second pass leaves whole). The point's lane
// only; a sum cut short makes the point unfinished.
fn sum_lines(q: u32, skip: bool) -> vec4<real> {
    let base = sh_off[q];
    let n = sh_cnt[q];
    let nodes = P.nodes;
    let mask = sh_fmask[q];
    var s = vec4<real>(0.0);
    var comp = vec4<real>(0.0);
    // Counted: a lane whose work llvmpipe has spent ends its loops silently; a sum cut short
    // must make the point unfinished, not wrong.
    var summed = 0u;
    for (var i = 0u; 2u * i < n; i++) {
        summed += 1u;
        let r = sh_lines[base + i];
        var pair = vec4<real>(0.0);
        if (!(skip && mask_has(mask, i / nodes))) {
            pair = vec4<real>(r.fx, r.fy, r.mz, r.adh) * r.w;
        }
        let j = n - 1u - i;
        if (j != i && !(skip && mask_has(mask, j / nodes))) {
            let t = sh_lines[base + j];
            pair = pair + vec4<real>(t.fx, t.fy, t.mz, t.adh) * t.w;
        }
        let term = pair - comp;
        let t = s + term;
        comp = (t - s) - term;
        s = t;
    }
    if (summed != (n + 1u) / 2u) {
        atomicStore(&sh_ovf[q], 1u);
    }
    return s;
}

// The point q's result from the lines of the wave (and, in the second pass, the first
// pass's sum of the pieces it kept).
fn reduce_point(q: u32, which: u32) {
    var s = sum_lines(q, false);
    if (which == 2u) { s = sh_kept[q] + s; }
    sh_tot[q] = s;
    sh_summed[q] = 1u;
}

// The point q's zone-sequence changes between neighbouring lines of its first pass (its
// lane only): the pairs to bisect, from the end with the smaller signature (as the CPU).
fn scan_pairs(q: u32) {
    let base = sh_off[q];
    let total = sh_cnt[q];
    let eb = q * MAX_EDGES;
    let nedges = sh_nedges[q];
    var np = 0u;
    let nodes = P.nodes;
    var mask = vec2<u32>(0u);
    // Counted: a loop cut short by llvmpipe's work cap must not pass.
    var scanned = 0u;
    var inner = 0u;
    var compared = 0u;
    for (var i = 0u; i + 1u < total; i++) {
        scanned += 1u;
        let l = sh_lines[base + i];
        let r = sh_lines[base + i + 1u];
        if (l.sig == r.sig) { continue; }
        compared += 1u;
        var between = false;
        for (var e = 0u; e < nedges; e++) {
            inner += 1u;
            if (sh_edges[eb + e] > l.v && sh_edges[eb + e] < r.v) { between = true; }
        }
        if (between && l.lead != r.lead) { continue; }
        if (np < MAX_NEW) {
            let k = q * MAX_NEW + np;
            if (l.sig <= r.sig) {
                sh_pair_lo[k] = l.v;
                sh_pair_hi[k] = r.v;
                sh_pair_sig[k] = l.sig;
            } else {
                sh_pair_lo[k] = r.v;
                sh_pair_hi[k] = l.v;
                sh_pair_sig[k] = r.sig;
            }
            sh_pair_left[k] = 40u;
            np += 1u;
            // The change lies between the two lines: the pieces that hold them are solved
            // again in the second pass (the others are kept, as the CPU keeps its panels).
            mask = mask_set(mask_set(mask, i / nodes), (i + 1u) / nodes);
        } else {
            atomicStore(&sh_ovf[q], 1u);
        }
    }
    if (scanned + 1u < total || inner != compared * nedges) {
        atomicStore(&sh_ovf[q], 1u);
    }
    sh_np[q] = np;
    sh_fmask[q] = mask;
    if (np > 0u) { sh_kept[q] = sum_lines(q, true); }
}

// The lines companion's edges from the solution's (the point's lane; as the CPU's
// `marched_patch` estimate): with even panels, the solution's edges without the uniform ones
// of odd index; with odd panels, without any uniform edge, and the uniform edges of
// P.c_panels added.
fn companion_edges(q: u32) {
    let eb = q * MAX_EDGES;
    let n = sh_nedges[q];
    let bp = P.panels;
    let even = bp % 2u == 0u;
    var m = 0u;
    var ran = 0u;
    var want = n;
    for (var k = 0u; k < n; k++) {
        ran += 1u;
        let e = sh_edges[eb + k];
        var drop = false;
        want += bp + 1u;
        for (var i = 0u; i <= bp; i++) {
            ran += 1u;
            if ((!even || i % 2u == 1u) && e == sym_point(i, bp)) { drop = true; }
        }
        if (!drop) {
            sh_edges[eb + m] = e;
            m += 1u;
        }
    }
    sh_nedges[q] = m;
    if (ran != want) { atomicStore(&sh_ovf[q], 1u); }
    if (even) { return; }
    let cp = P.c_panels;
    if (cp + 1u > MAX_NEW) {
        atomicStore(&sh_ovf[q], 1u);
        return;
    }
    for (var j = 0u; j <= cp; j++) {
        sh_new[q * MAX_NEW + j] = sym_point(j, cp);
    }
    merge_edges(q, cp + 1u, false);
}

// One pass over the lines of the points that need it (pass 1: every marched point; pass 2:
// the points whose search split a panel; pass 3, a companion's: every piece of its edges),
// in waves that fit the pool. In uniform control flow.
fn march_pass(lid: u32, first: u32, npts: u32, which: u32) {
    if (lid == 0u) { sh_wave_hi = 0u; }
    var finished = false;
    loop {
        // Lane 0 lays out the wave: the next points in order while their lines fit (one
        // loop over every point, counted).
        if (lid == 0u) {
            let lo = sh_wave_hi;
            var hi = lo;
            var acc = 0u;
            var full = false;
            var seen = 0u;
            for (var q = 0u; q < PTS; q++) {
                seen += 1u;
                sh_cnt[q] = 0u;
                if (q < lo || q >= npts || full) { continue; }
                var need = sh_mode[q] == MODE_MARCH && atomicLoad(&sh_ovf[q]) == 0u;
                if (which == 2u && sh_np[q] == 0u) { need = false; }
                if (need) {
                    var n = (sh_nedges[q] - 1u) * P.nodes;
                    if (which == 2u) {
                        let m = sh_fmask[q];
                        n = (countOneBits(m.x) + countOneBits(m.y)) * P.nodes;
                    }
                    if (n > MAX_LINES) {
                        atomicStore(&sh_ovf[q], 1u);
                    } else if (acc + n > MAX_LINES) {
                        full = true;
                        continue;
                    } else {
                        sh_off[q] = acc;
                        sh_cnt[q] = n;
                        acc += n;
                    }
                }
                hi = q + 1u;
            }
            if (seen != PTS) {
                atomicStore(&sh_desync, 1u);
                hi = npts;
                acc = 0u;
            }
            sh_total = acc;
            sh_wave_lo = lo;
            sh_wave_hi = hi;
            atomicStore(&sh_laid, 0u);
        }
        let wlo = workgroupUniformLoad(&sh_wave_lo);
        if (wlo >= npts) {
            finished = true;
            break;
        }
        let whi = workgroupUniformLoad(&sh_wave_hi);
        let total = workgroupUniformLoad(&sh_total);
        // Each slot's line (v, w) and its cost key.
        let nodes = P.nodes;
        for (var s = lid; s < total; s += WG) {
            let q = point_of(s, wlo, whi);
            if (q >= PTS) { continue; }
            let sl = slips[first + q];
            let i = s - sh_off[q];
            let eb = q * MAX_EDGES;
            // Passes 1 and 3: every piece; the second: the pieces of sh_fmask[q].
            var piece = i / nodes;
            if (which == 2u) {
                piece = nth_piece(sh_fmask[q], i / nodes);
                if (piece + 1u >= sh_nedges[q]) { continue; }
            }
            let a = sh_edges[eb + piece];
            let b = sh_edges[eb + piece + 1u];
            let g = gl[i % nodes];
            let v = 0.5 * (a + b) + 0.5 * (b - a) * g.x;
            sh_lines[s].v = v;
            sh_lines[s].w = 0.5 * (b - a) * g.y;
            sh_key[s] = (cost_key(v, sl.sx, sl.sy, sl.phi) << 16u) | (0xffffu - s);
            atomicAdd(&sh_laid, 1u);
        }
        // The order: by key, costliest first, ties by slot (a bitonic sort, every
        // compare-exchange counted).
        // n2: the power of two >= total; its sort has s (s + 1) / 2 stages, s = log2(n2).
        var n2 = 1u;
        if (total > 1u) { n2 = 1u << (32u - countLeadingZeros(total - 1u)); }
        let lg = 31u - countLeadingZeros(n2);
        var stages = 0u;
        for (var s = total + lid; s < n2; s += WG) { sh_key[s] = 0u; }
        workgroupBarrier();
        var swaps = 0u;
        for (var k = 2u; k <= n2; k *= 2u) {
            for (var j = k / 2u; j > 0u; j /= 2u) {
                stages += 1u;
                for (var i = lid; i < n2 / 2u; i += WG) {
                    swaps += 1u;
                    // The pair (a, a + j) of this stage: a has bit j clear.
                    let a = (i / j) * 2u * j + i % j;
                    let b = a + j;
                    let ka = sh_key[a];
                    let kb = sh_key[b];
                    // Descending in blocks of k whose bit k is clear, ascending in the others.
                    let desc = (a & k) == 0u;
                    if ((ka < kb) == desc) {
                        sh_key[a] = kb;
                        sh_key[b] = ka;
                    }
                }
                workgroupBarrier();
            }
        }
        atomicAdd(&sh_laid, swaps);
        if (stages != lg * (lg + 1u) / 2u) { atomicStore(&sh_desync, 1u); }
        if (lid == 0u) { sh_stages = stages * (n2 / 2u); }
        workgroupBarrier();
        // The marches, in that order.
        for (var r = lid; r < total; r += WG) {
            let s = 0xffffu - (sh_key[r] & 0xffffu);
            let q = point_of(s, wlo, whi);
            if (q >= PTS) {
                count_line((r - lid) / WG);
                continue;
            }
            let sl = slips[first + q];
            sh_lines[s] = line_at(q, sh_lines[s].v, sh_lines[s].w, sl.sx, sl.sy, sl.phi);
            count_line((r - lid) / WG);
        }
        count_phase(lid);
        workgroupBarrier();
        // Each point of the wave on its lane: checked, scanned (pass 1), summed.
        if (lid >= wlo && lid < whi && sh_cnt[lid] > 0u) {
            let q = lid;
            if (atomicLoad(&sh_done[q]) != sh_cnt[q]
                || atomicLoad(&sh_laid) != total + sh_stages) {
                atomicStore(&sh_ovf[q], 1u);
            }
            atomicStore(&sh_done[q], 0u);
            sh_lused[q] += sh_cnt[q];
            if (which == 1u) {
                scan_pairs(q);
                if (sh_np[q] == 0u) { reduce_point(q, 1u); }
            } else if (which == 2u) {
                reduce_point(q, 2u);
            } else {
                sh_tot[q] = sum_lines(q, false);
                sh_summed[q] = 1u;
            }
        }
        workgroupBarrier();
    }
    if (!finished) { atomicStore(&sh_desync, 1u); }
}

// The closed form per line of an isotropic phi = 0 point (no marching; the point's lane).
fn closed_point(q: u32, sl: SlipIn) {
    let sx = sl.sx;
    let sy = sl.sy;
    let sigma = len_r(vec2<real>(sx, sy));
    var ux: real = 0.0;
    var uy: real = 0.0;
    if (sigma > 0.0) { ux = sx / sigma; uy = sy / sigma; }
    if (P.shape == SHAPE_RECTANGLE) {
        let t = closed_line(sigma, P.a);
        let w = 2.0 * P.b;
        sh_tot[q] = vec4<real>(-ux * t.x * w, -uy * t.x * w, -uy * t.y * w, t.z * w);
        sh_lused[q] = 1u;
        sh_splits[q] = 0u;
        sh_summed[q] = 1u;
        return;
    }
    // tau in [0, pi/2], doubled; split where lines start to slide at the leading edge.
    var e1 = PI_2;
    var np = 1u;
    var splits = 0u;
    if (sigma > 0.0) {
        let x0c = 2.0 * P.mu0 * P.p0 / (P.kx * sigma);
        if (x0c > 0.0 && x0c < P.a) {
            let r = x0c / P.a;
            var ys: real = 0.0;
            if (P.shape == SHAPE_ELLIPSE) {
                ys = P.b * sqrt((1.0 - r) * (1.0 + r));
            } else {
                ys = P.b * pow_r(1.0 - pow_r(r, P.n_exp), 1.0 / P.n_exp);
            }
            let v = asin_r(clamp(ys / P.b, -1.0, 1.0));
            if (v > 0.0 && v < PI_2) { e1 = v; np = 2u; splits = 2u; }
        }
    }
    // The cf_nodes rule; with the estimate, also the rule of half as many nodes after it in
    // gl (the CPU's companion of the closed form, to sh_kept).
    var want = np * P.cf_nodes;
    var summed = 0u;
    for (var rule = 0u; rule < 1u + P.write_edges; rule++) {
        var n = P.cf_nodes;
        var g0 = P.nodes;
        if (rule == 1u) {
            n = P.cf_nodes / 2u;
            g0 = P.nodes + P.cf_nodes;
            want += np * n;
        }
        let total = np * n;
        var s = vec4<real>(0.0);
        var comp = vec4<real>(0.0);
        for (var i = 0u; i < total; i++) {
            summed += 1u;
            let pnl = i / n;
            let k = i % n;
            var lo: real = 0.0;
            var hi = e1;
            if (pnl == 1u) { lo = e1; hi = PI_2; }
            let g = gl[g0 + k];
            let half = 0.5 * (hi - lo);
            let t = 0.5 * (lo + hi) + half * g.x;
            let cl = closed_line(sigma, x0_of(P.b * sin_r(t)));
            let w = 2.0 * half * g.y * P.b * cos_r(t);
            let term = vec4<real>(-ux * cl.x, -uy * cl.x, -uy * cl.y, cl.z) * w - comp;
            let tt = s + term;
            comp = (tt - s) - term;
            s = tt;
        }
        if (rule == 0u) { sh_tot[q] = s; } else { sh_kept[q] = s; }
    }
    sh_lused[q] = want;
    sh_splits[q] = splits;
    if (summed == want) { sh_summed[q] = 1u; } else { atomicStore(&sh_ovf[q], 1u); }
}

// The point q's workgroup state before a dispatch's work (its lane).
fn reset_point(q: u32) {
    sh_mode[q] = MODE_OFF;
    atomicStore(&sh_ovf[q], 0u);
    atomicStore(&sh_done[q], 0u);
    atomicStore(&sh_used[q], 0u);
    atomicStore(&sh_nnew[q], 0u);
    sh_np[q] = 0u;
    sh_lused[q] = 0u;
    sh_splits[q] = 0u;
    sh_summed[q] = 0u;
    sh_cnt[q] = 0u;
    sh_tot[q] = vec4<real>(0.0);
}

// A companion dispatch of the error estimate (P.mode 1: the solution's lines at P.steps, the
// march companion's; 2: the lines companion's pieces, see companion_edges), on the edges the
// solution wrote: no leading-edge switches, spin centre or search of its own (as the CPU's
// companions). It adds its lines to the solution's record and its forces to s_* (mode 1) or
// l_* (mode 2); a point it cannot finish becomes unfinished (to the CPU). Closed forms and
// points the solution did not finish are left as they are. The start, each point on its lane:
// its state and edges.
fn companion_start(lid: u32, first: u32, npts: u32) {
    let hi = map_hi();
    if (lid < PTS) {
        let q = lid;
        if (q < npts) {
            g_base = outs[first + q];
            let sl = slips[first + q];
            if (g_base.splits != STATUS_UNFINISHED && !(sl.phi == 0.0 && P.iso == 1u)) {
                sh_mode[q] = MODE_MARCH;
                var o = g_base;
                o.splits = STATUS_UNFINISHED;
                outs[first + q] = o;
                // The edges run up to map_hi().
                var n = 0u;
                for (var k = 0u; k < MAX_EDGES; k++) {
                    let e = edges[(first + q) * MAX_EDGES + k];
                    sh_edges[q * MAX_EDGES + k] = e;
                    if (e == hi) {
                        n = k + 1u;
                        break;
                    }
                }
                sh_nedges[q] = n;
                if (n < 2u) { atomicStore(&sh_ovf[q], 1u); }
                if (P.mode == 2u && n >= 2u) { companion_edges(q); }
            }
        }
    }
}

// The end of a companion dispatch, each point on its lane (after its pass over the pieces).
fn companion_end(lid: u32, first: u32, npts: u32) {
    if (lid < npts && sh_mode[lid] == MODE_MARCH) {
        let q = lid;
        if (atomicLoad(&sh_ovf[q]) == 0u && sh_summed[q] == 1u && canary_alive()
            && atomicLoad(&sh_desync) == 0u) {
            var o = g_base;
            o.lines += sh_lused[q];
            let t = sh_tot[q];
            if (P.mode == 1u) {
                o.s_fx = t.x;
                o.s_fy = t.y;
                o.s_mz = t.z;
            } else {
                o.l_fx = t.x;
                o.l_fy = t.y;
                o.l_mz = t.z;
            }
            outs[first + q] = o;
        }
    }
}

@compute @workgroup_size(32)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) lid: u32) {
    let first = (wid.x + wid.y * nwg.x) * PTS;
    if (first >= P.count) {
        return;
    }
    let npts = min(PTS, P.count - first);
    let lo = map_lo();
    let hi = map_hi();
    let panels = P.panels;
    if (COUNTING) {
        g_useful = 0u;
        g_capacity = 0u;
    }
    if (lid == 0u) { atomicStore(&sh_desync, 0u); }
    // The solution (P.mode 0) or a companion of its error estimate (1, 2: see companion_start).
    let solution = P.mode == 0u;
    // ---- each point on its lane: its state, its uniform edges, or its closed form.
    if (lid < PTS) { reset_point(lid); }
    if (!solution) {
        companion_start(lid, first, npts);
    } else if (lid < PTS) {
        let q = lid;
        if (q < npts) {
            // Unfinished until the end says otherwise: on llvmpipe, lanes whose loop work ran
            // out (see sh_desync) may leave the workgroup waiting at a barrier it never
            // completes, and its last stores never happen.
            outs[first + q] = slip_out(vec4<real>(0.0), 0u, STATUS_UNFINISHED);
            let sl = slips[first + q];
            if (sl.phi == 0.0 && P.iso == 1u) {
                sh_mode[q] = MODE_CLOSED;
                closed_point(q, sl);
            } else {
                sh_mode[q] = MODE_MARCH;
                for (var i = 0u; i <= panels; i++) {
                    sh_edges[q * MAX_EDGES + i] = sym_point(i, panels);
                }
                sh_nedges[q] = panels + 1u;
            }
        }
    }
    workgroupBarrier();

    if (solution) {
        // 1. Leading-edge switches, point by point: sign changes of the cheap margin.
        let m = 16u * panels;
        var points_seen = 0u;
        for (var q = 0u; q < npts; q++) {
            points_seen += 1u;
            let sl = slips[first + q];
            if (sl.phi == 0.0 && P.iso == 1u) { continue; }
            for (var j = lid; j <= m; j += WG) {
                sh_le[j] = leading_margin(map_y(sym_point(j, m)).x, sl.sx, sl.sy, sl.phi);
            }
            workgroupBarrier();
            for (var j = lid + 1u; j <= m; j += WG) {
                let pa = sh_le[j - 1u] > 0.0;
                if (pa != (sh_le[j] > 0.0)) {
                    // a where the margin is > 0, b where it is not (mirror-invariant, as the CPU).
                    var a = sym_point(j - 1u, m);
                    var b = sym_point(j, m);
                    if (!pa) { a = sym_point(j, m); b = sym_point(j - 1u, m); }
                    for (var it = 0u; it < 200u; it++) {
                        let cc = 0.5 * (a + b);
                        if (cc == a || cc == b) { break; }
                        if (leading_margin(map_y(cc).x, sl.sx, sl.sy, sl.phi) > 0.0) { a = cc; } else { b = cc; }
                    }
                    let k = atomicAdd(&sh_nnew[q], 1u);
                    if (k < MAX_NEW) {
                        sh_new[q * MAX_NEW + k] = 0.5 * (a + b);
                    } else {
                        atomicStore(&sh_ovf[q], 1u);
                    }
                }
            }
            workgroupBarrier();
        }
        if (points_seen != npts) { atomicStore(&sh_desync, 1u); }
        // 2. The spin centre (as the CPU's `spin_centre`): the kink where lambda = 0.
        if (lid < npts && sh_mode[lid] == MODE_MARCH) {
            let q = lid;
            let sl = slips[first + q];
            var n = min(atomicLoad(&sh_nnew[q]), MAX_NEW);
            if (sl.phi != 0.0) {
                let yc = -sl.sx / sl.phi;
                let xc = sl.sy / sl.phi;
                if (abs(yc) < P.b && abs(xc) < x0_of(yc)) {
                    var v = abs(yc);
                    if (P.shape != SHAPE_RECTANGLE) { v = asin_r(clamp(v / P.b, -1.0, 1.0)); }
                    if (v < hi) {
                        if (yc < 0.0) { v = -v; }
                        if (n < MAX_NEW) {
                            sh_new[q * MAX_NEW + n] = v;
                            n += 1u;
                        } else {
                            atomicStore(&sh_ovf[q], 1u);
                        }
                    }
                }
            }
            sh_splits[q] = n;
            merge_edges(q, n, false);
        }
        workgroupBarrier();
    }

    // The first pass: every line of every marched point; the points without zone changes
    // are summed.
    march_pass(lid, first, npts, select(3u, 1u, solution));

    if (solution) {
        // 3. Other zone-sequence changes between neighbouring lines: bisect on the signature,
        // the pairs of every point at once.
        if (lid == 0u) {
            var np = 0u;
            var listed = 0u;
            var want = 0u;
            for (var q = 0u; q < npts; q++) {
                if (atomicLoad(&sh_ovf[q]) != 0u) { sh_np[q] = 0u; }
                want += sh_np[q];
                for (var i = 0u; i < sh_np[q]; i++) {
                    listed += 1u;
                    sh_plist[np] = q * MAX_NEW + i;
                    np += 1u;
                }
            }
            if (listed != want) {
                for (var q = 0u; q < npts; q++) { atomicStore(&sh_ovf[q], 1u); }
                np = 0u;
            }
            sh_npairs = np;
            sh_active = np;
        }
        let npairs = workgroupUniformLoad(&sh_npairs);
        if (npairs > 0u) {
            // The bisections of every pair at once, all lanes but lane 0 (which walks the trees;
            // llvmpipe caps the loop work of an invocation): each round, the lanes of a pair
            // evaluate the midpoints of the first d levels of its bisection tree from the current
            // bracket (2^d - 1 nodes, heap order), and the walk then takes d bisection steps with
            // them. The same midpoints, the same decisions and the same brackets as one lane
            // bisecting alone (the CPU's search), in 40/d rounds instead of 40. With more pairs
            // than lanes, each lane takes several pairs a round (d = 1). A pair stops early, as
            // the CPU's does, once its bracket is narrow and the forces of the lines at its ends
            // show the jump located (jump_located): the pool, free between the passes, holds each
            // tree node's line at its slot and each pair's two ends after the slots.
            let tol = TOL_SIG_R * (hi - lo);
            let per = max((WG - 1u) / npairs, 1u);
            // depth: the most levels whose 2^d - 1 nodes fit the pair's lanes.
            let depth = 31u - countLeadingZeros(per + 1u);
            let nodes_per = (1u << depth) - 1u;
            let slots = npairs * per;
            let ends = slots;
            if (ends + 2u * npairs > MAX_LINES) {
                if (lid == 0u) {
                    for (var q = 0u; q < npts; q++) { atomicStore(&sh_ovf[q], 1u); }
                    sh_active = 0u;
                }
            } else {
                for (var e = lid; e < 2u * npairs; e += WG) { sh_lines[ends + e].sig = 0u; }
            }
            var round = 0u;
            var rounds_ended = false;
            loop {
                let searching = workgroupUniformLoad(&sh_active);
                if (searching == 0u || round >= 40u) {
                    rounds_ended = true;
                    break;
                }
                if (lid >= 1u) {
                    for (var sl = lid - 1u; sl < slots; sl += WG - 1u) {
                        let j = sl / per;
                        let k = sl % per;
                        let pr = sh_plist[j];
                        let q = pr / MAX_NEW;
                        var res = 2u;
                        if (k < nodes_per && sh_pair_left[pr] > 0u) {
                            var a = sh_pair_lo[pr];
                            var b = sh_pair_hi[pr];
                            // The path from the root to node k: the bits of k + 1 after its
                            // leading 1 (0: the midpoint had the bracket's signature, a moves;
                            // 1: b moves).
                            let n = k + 1u;
                            let level = 31u - countLeadingZeros(n);
                            var ok = true;
                            for (var bit = level; bit > 0u; bit--) {
                                if (abs(b - a) <= tol) { ok = false; break; }
                                let cc = 0.5 * (a + b);
                                if (((n >> (bit - 1u)) & 1u) == 0u) { a = cc; } else { b = cc; }
                            }
                            if (ok && level < sh_pair_left[pr] && abs(b - a) > tol) {
                                let cc = 0.5 * (a + b);
                                let sp = slips[first + q];
                                let yc = map_y(cc).x;
                                let lf = solve_line(yc, sp.sx, sp.sy, sp.phi);
                                atomicAdd(&sh_used[q], 1u);
                                if (lf.ok == 0u) {
                                    atomicStore(&sh_ovf[q], 1u);
                                }
                                res = select(1u, 0u, lf.sig == sh_pair_sig[pr]);
                                let f = line_si(yc, lf);
                                sh_lines[sl].fx = f.x;
                                sh_lines[sl].fy = f.y;
                                sh_lines[sl].mz = f.z;
                            }
                        }
                        sh_tree[sl] = res;
                    }
                    count_line(round);
                }
                count_phase(lid);
                workgroupBarrier();
                if (lid == 0u) {
                    var left = 0u;
                    var walked = 0u;
                    for (var j = 0u; j < npairs; j++) {
                        walked += 1u;
                        let pr = sh_plist[j];
                        var a = sh_pair_lo[pr];
                        var b = sh_pair_hi[pr];
                        var k = 0u;
                        var it = sh_pair_left[pr];
                        let ea = ends + 2u * j;
                        for (var level = 0u; level < depth && it > 0u; level++) {
                            if (search_done(ea, a, b, tol)) {
                                it = 0u;
                                break;
                            }
                            let r = sh_tree[j * per + k];
                            if (r > 1u) { atomicStore(&sh_ovf[pr / MAX_NEW], 1u); it = 0u; break; }
                            let cc = 0.5 * (a + b);
                            // The node's line becomes the end it moved.
                            var node = sh_lines[j * per + k];
                            node.sig = 1u;
                            if (r == 0u) {
                                a = cc;
                                sh_lines[ea] = node;
                                k = 2u * k + 1u;
                            } else {
                                b = cc;
                                sh_lines[ea + 1u] = node;
                                k = 2u * k + 2u;
                            }
                            it -= 1u;
                        }
                        if (search_done(ea, a, b, tol)) {
                            it = 0u;
                        } else if (it == 0u) {
                            // Its levels spent before it was located: not a result.
                            atomicStore(&sh_ovf[pr / MAX_NEW], 1u);
                        }
                        sh_pair_lo[pr] = a;
                        sh_pair_hi[pr] = b;
                        sh_pair_left[pr] = it;
                        if (it > 0u) { left += 1u; }
                    }
                    // Every node back to "not evaluated": a lane whose loops llvmpipe ended (its
                    // work spent) leaves it so, and the next walk then fails the point instead
                    // of reading a stale result.
                    var cleared = 0u;
                    for (var s = 0u; s < slots; s++) {
                        sh_tree[s] = 2u;
                        cleared += 1u;
                    }
                    if (cleared != slots || walked != npairs) {
                        for (var q = 0u; q < npts; q++) { atomicStore(&sh_ovf[q], 1u); }
                        left = 0u;
                    }
                    sh_active = left;
                }
                round += 1u;
            }
            if (!rounds_ended) { atomicStore(&sh_desync, 1u); }
            // Each point's new edges on its lane.
            if (lid < npts && sh_np[lid] > 0u) {
                let q = lid;
                let np = sh_np[q];
                var ended = 0u;
                for (var i = 0u; i < np; i++) {
                    ended += 1u;
                    let a = sh_pair_lo[q * MAX_NEW + i];
                    let b = sh_pair_hi[q * MAX_NEW + i];
                    // A pair still searching when the rounds ended is not located.
                    if (sh_pair_left[q * MAX_NEW + i] != 0u) {
                        atomicStore(&sh_ovf[q], 1u);
                    }
                    sh_new[q * MAX_NEW + i] = 0.5 * (a + b);
                }
                if (ended != np) { atomicStore(&sh_ovf[q], 1u); }
                merge_edges(q, np, true);
                sh_splits[q] += np;
                sh_lused[q] += atomicLoad(&sh_used[q]);
            }
            workgroupBarrier();
            // The second pass: the pieces that held a zone change solved again on the new
            // edges; the others are the first pass's (sh_kept), as the CPU keeps its panels.
            march_pass(lid, first, npts, 2u);
        }
    }

    // ---- the results, each point on its lane.
    if (!solution) {
        companion_end(lid, first, npts);
    } else if (lid < npts) {
        let q = lid;
        var splits = sh_splits[q];
        if (atomicLoad(&sh_ovf[q]) != 0u || sh_summed[q] != 1u || !canary_alive()
            || atomicLoad(&sh_desync) != 0u) {
            splits = STATUS_UNFINISHED;
        }
        var o = slip_out(sh_tot[q], sh_lused[q], splits);
        if (P.write_edges == 1u && sh_mode[q] == MODE_CLOSED && P.shape != SHAPE_RECTANGLE) {
            // The closed form's companion: half the Gauss nodes.
            o.s_fx = sh_kept[q].x;
            o.s_fy = sh_kept[q].y;
            o.s_mz = sh_kept[q].z;
        }
        // The companions march on the point's edges (a closed form has none: its companions
        // are its own forces).
        if (P.write_edges == 1u && splits != STATUS_UNFINISHED && sh_mode[q] == MODE_MARCH) {
            let n = sh_nedges[q];
            for (var k = 0u; k < n; k++) {
                edges[(first + q) * MAX_EDGES + k] = sh_edges[q * MAX_EDGES + k];
            }
        }
        if (q == 0u) {
            o._pad0 = g_useful;
            o._pad1 = g_capacity;
        }
        outs[first + q] = o;
    }
}
