// Precision prelude of the steady and general shaders (shaders/steady/, shaders/general.wgsl):
// f64 (needs the SHADER_F64 feature). Composed first by src/gpu/compose.rs.
//
// SPIR-V's GLSL.std.450 trigonometric and exponential instructions are 32-bit only, so the
// few transcendental functions the marcher needs are written here in f64: Cody–Waite range
// reduction and Taylor/Horner polynomials, accurate to a few ulps on the ranges used.
alias real = f64;

const EPS_R: real = 2.220446049250313e-16;
const PROBE_R: real = 1e-9;
const BIG_T_R: real = 1e100;
const TOL_U_R: real = 1e-14;
const TOL_EDGE_R: real = 1e-13;
const TOL_SIG_R: real = 1e-7;
const ATANH_LIM_R: real = 0.999999999999999;  // artanh's argument clamped inside ±this
const TOL_TH_R: real = 1e-14;        // a sliding direction's Newton step, rad
const FD_R: real = 6.0554544523933395e-6;   // central differences' step, relative: the cube root of EPS_R

const PI_R: real = 3.141592653589793;
const PIO2_HI: real = 1.5707963267341256;
const PIO2_MID: real = 6.077100506506192e-11;
const PIO2_LO: real = 2.0222662487959506e-21;
const LN2_HI: real = 0.6931471803691238;
const LN2_LO: real = 1.9082149292705877e-10;
const LN2_R: real = 0.6931471805599453;

fn len_r(v: vec2<real>) -> real { return sqrt(v.x * v.x + v.y * v.y); }

// 2^k exactly, |k| <= 2047, by eleven unrolled squarings. No loop: llvmpipe caps the loop
// iterations of an invocation (about 65 535), and these functions run in every step.
fn pow2_r(k: i32) -> real {
    var base: real = 2.0;
    if (k < 0) { base = 0.5; }
    let n = u32(abs(k));
    var r: real = 1.0;
    r = r * select(1.0, base, (n & 1u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 2u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 4u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 8u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 16u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 32u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 64u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 128u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 256u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 512u) != 0u); base = base * base;
    r = r * select(1.0, base, (n & 1024u) != 0u);
    return r;
}

fn exp_r(x: real) -> real {
    if (x < -745.0) { return 0.0; }
    if (x > 709.0) { return 8.2e307; }
    let k = round(x / LN2_R);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // e^r, |r| <= 0.35: Taylor to r^15 (truncation < 1e-19).
    var p: real = 1.0 / 1307674368000.0;
    p = p * r + 1.0 / 87178291200.0;
    p = p * r + 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    return p * pow2_r(i32(k));
}

// Natural log for x > 0 (returns a large negative number at 0).
fn log_r(x: real) -> real {
    if (x <= 0.0) { return -1e308; }
    // x = m 2^k with m in [sqrt(1/2), sqrt(2)); k from an f32 estimate, then corrected.
    var k = i32(round(log2(f32(max(min(x, 1e38), 1e-38)))));
    var m = x * pow2_r(-k);
    if (m > 1.4142135623730951) { m = m * 0.5; k = k + 1; }
    if (m < 0.7071067811865476) { m = m * 2.0; k = k - 1; }
    // log m = 2 atanh(t), t = (m − 1)/(m + 1), |t| <= 0.172: series to t^31.
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    var s: real = 1.0 / 31.0;
    s = s * t2 + 1.0 / 29.0;
    s = s * t2 + 1.0 / 27.0;
    s = s * t2 + 1.0 / 25.0;
    s = s * t2 + 1.0 / 23.0;
    s = s * t2 + 1.0 / 21.0;
    s = s * t2 + 1.0 / 19.0;
    s = s * t2 + 1.0 / 17.0;
    s = s * t2 + 1.0 / 15.0;
    s = s * t2 + 1.0 / 13.0;
    s = s * t2 + 1.0 / 11.0;
    s = s * t2 + 1.0 / 9.0;
    s = s * t2 + 1.0 / 7.0;
    s = s * t2 + 1.0 / 5.0;
    s = s * t2 + 1.0 / 3.0;
    s = s * t2 + 1.0;
    return 2.0 * t * s + real(k) * LN2_HI + real(k) * LN2_LO;
}

// sin and cos of r, |r| <= π/4 (Taylor to r^23 / r^22).
fn sin_poly(r: real) -> real {
    let r2 = r * r;
    var p: real = -1.0 / 25852016738884976640000.0;
    p = p * r2 + 1.0 / 51090942171709440000.0;
    p = p * r2 - 1.0 / 121645100408832000.0;
    p = p * r2 + 1.0 / 355687428096000.0;
    p = p * r2 - 1.0 / 1307674368000.0;
    p = p * r2 + 1.0 / 6227020800.0;
    p = p * r2 - 1.0 / 39916800.0;
    p = p * r2 + 1.0 / 362880.0;
    p = p * r2 - 1.0 / 5040.0;
    p = p * r2 + 1.0 / 120.0;
    p = p * r2 - 1.0 / 6.0;
    p = p * r2 + 1.0;
    return p * r;
}

fn cos_poly(r: real) -> real {
    let r2 = r * r;
    var p: real = -1.0 / 1124000727777607680000.0;
    p = p * r2 + 1.0 / 2432902008176640000.0;
    p = p * r2 - 1.0 / 6402373705728000.0;
    p = p * r2 + 1.0 / 20922789888000.0;
    p = p * r2 - 1.0 / 87178291200.0;
    p = p * r2 + 1.0 / 479001600.0;
    p = p * r2 - 1.0 / 3628800.0;
    p = p * r2 + 1.0 / 40320.0;
    p = p * r2 - 1.0 / 720.0;
    p = p * r2 + 1.0 / 24.0;
    p = p * r2 - 0.5;
    p = p * r2 + 1.0;
    return p;
}

// (sin x, cos x) with x reduced by multiples of π/2 (three-part constant).
fn sincos_r(x: real) -> vec2<real> {
    let q = round(x / (PIO2_HI + PIO2_MID));
    let r = ((x - q * PIO2_HI) - q * PIO2_MID) - q * PIO2_LO;
    let s = sin_poly(r);
    let c = cos_poly(r);
    let n = i32(q) & 3;
    if (n == 0) { return vec2<real>(s, c); }
    if (n == 1) { return vec2<real>(c, -s); }
    if (n == 2) { return vec2<real>(-s, -c); }
    return vec2<real>(-c, s);
}

fn sin_r(x: real) -> real { return sincos_r(x).x; }
fn cos_r(x: real) -> real { return sincos_r(x).y; }

// atan x: |x| > 1 through π/2 − atan(1/x), then two half-angle reductions to |x| <= 0.2.
fn atan_r(x0: real) -> real {
    var x = abs(x0);
    var add: real = 0.0;
    var sgn: real = 1.0;
    if (x > 1.0) {
        x = 1.0 / x;
        add = PIO2_HI + PIO2_MID;
        sgn = -1.0;
    }
    x = x / (1.0 + sqrt(1.0 + x * x));
    x = x / (1.0 + sqrt(1.0 + x * x));
    let x2 = x * x;
    var p: real = 1.0 / 29.0;
    p = -p * x2 + 1.0 / 27.0;
    p = -p * x2 + 1.0 / 25.0;
    p = -p * x2 + 1.0 / 23.0;
    p = -p * x2 + 1.0 / 21.0;
    p = -p * x2 + 1.0 / 19.0;
    p = -p * x2 + 1.0 / 17.0;
    p = -p * x2 + 1.0 / 15.0;
    p = -p * x2 + 1.0 / 13.0;
    p = -p * x2 + 1.0 / 11.0;
    p = -p * x2 + 1.0 / 9.0;
    p = -p * x2 + 1.0 / 7.0;
    p = -p * x2 + 1.0 / 5.0;
    p = -p * x2 + 1.0 / 3.0;
    p = -p * x2 + 1.0;
    let a = 4.0 * x * p;
    var r = add + sgn * a;
    if (x0 < 0.0) { r = -r; }
    return r;
}

fn atan2_r(y: real, x: real) -> real {
    if (x > 0.0) { return atan_r(y / x); }
    if (x < 0.0) {
        if (y >= 0.0) { return atan_r(y / x) + PI_R; }
        return atan_r(y / x) - PI_R;
    }
    if (y > 0.0) { return 0.5 * PI_R; }
    if (y < 0.0) { return -0.5 * PI_R; }
    return 0.0;
}

fn asin_r(x: real) -> real {
    return atan2_r(x, sqrt(max(1.0 - x * x, 0.0)));
}

fn pow_r(b: real, e: real) -> real {
    if (b <= 0.0) { return 0.0; }
    return exp_r(e * log_r(b));
}
