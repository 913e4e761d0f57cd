// bristle steady shader, stage line: one longitudinal line: adhesion (11.58), the transition (11.60)-(11.61), the sliding march (11.62)-(11.67), re-adhesion (11.68).
// CPU twin: src/steady/line.rs (solve_line).
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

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

// K^-1's quadratic forms at the unit vector s and its normal sp: (s.K^-1 s, sp.K^-1 s,
// sp.K^-1 sp) (as the CPU's `Ctx::forms`).
fn forms(c: Ctx, s: vec2<real>, sp: vec2<real>) -> vec3<real> {
    let ks = kinv(c, s);
    let ksp = kinv(c, sp);
    return vec3<real>(dot(s, ks), dot(sp, ks), dot(sp, ksp));
}

// Sliding speed (lambda - e').s (11.67); sliding lasts while > 0 (11.68).
fn speed(c: Ctx, u: real, s: vec2<real>) -> real {
    let l = lam(c, u);
    let mdp = P.mu1 * dph_(u);
    if (c.iso) {
        return dot(l, s) + mdp / c.kx;
    }
    let sp = vec2<real>(-s.y, s.x);
    let q = forms(c, s, sp);
    let aa = q.x;
    let bb = q.y;
    let dd = q.z;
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
    let q = forms(c, s, sp);
    let aa = q.x;
    let bb = q.y;
    let dd = q.z;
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
    let inv = 1.0 / (1.0 + t2);
    let r = u * ((1.0 - t2) * inv) + up * (2.0 * t * inv);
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
        let il = 1.0 / ln;
        let beta = c.ph * l.x * (il * il);
        let psi = beta * (un - un1) * g;
        let cp = cos_r(psi);
        let sp = sin_r(psi);
        let u0 = l * il;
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

// The line at y (half-length x0) of the slip (sx, sy, phi) in the line's dimensionless
// units (as the CPU's `Ctx` of solve_line).
fn line_ctx(y: real, x0: real, sx: real, sy: real, phi: real) -> Ctx {
    var c: Ctx;
    c.y = y;
    c.x0 = x0;
    c.lx = sx + phi * y;
    c.sy = sy;
    c.ph = phi * x0;
    c.kx = P.kx * x0 / P.p0;
    c.ky = P.ky * x0 / P.p0;
    c.iso = P.iso == 1u;
    return c;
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
    let c = line_ctx(y, x0, sx, sy, phi);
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
