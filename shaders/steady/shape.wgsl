// bristle steady shader, stage shape: the patch shape, its half-length x0(y) and the map y(v) of the integration variable.
// CPU twin: src/steady/patch.rs (Map: the integration variable, the line ends x0(y)) and src/model/shape.rs.
// Composed after the stages before it by src/gpu/compose.rs (STEADY_STAGES).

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
