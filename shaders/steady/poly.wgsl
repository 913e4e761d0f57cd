// bristle steady shader, stage poly: real roots of polynomials of degree <= 4 on an interval (the adhesion-to-sliding transition (11.60)).
// CPU twin: src/math/poly.rs.
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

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
