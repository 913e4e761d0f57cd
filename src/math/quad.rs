//! Gauss–Legendre quadrature (nodes and weights on [−1, 1]).

/// Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1], nodes ascending.
/// Exact for polynomials of degree ≤ 2n − 1. Newton on P_n from Chebyshev guesses;
/// accurate to a few ulps for n up to several hundred.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n >= 1, "gauss_legendre needs n >= 1");
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let m = n.div_ceil(2);
    for i in 0..m {
        // Initial guess (Tricomi), root i counted from the right.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, z);
            dp = d;
            let dz = p / d;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(n, z);
        if d != 0.0 {
            dp = d;
        }
        x[n - 1 - i] = z;
        x[i] = -z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    if n % 2 == 1 {
        x[n / 2] = 0.0;
    }
    (x, w)
}

/// The n-point rule from a process-wide cache (computed once per n ≤ 128; larger n are
/// computed on each call).
pub fn gauss_legendre_cached(n: usize) -> std::borrow::Cow<'static, (Vec<f64>, Vec<f64>)> {
    use std::sync::OnceLock;
    const MAX: usize = 128;
    static CACHE: [OnceLock<(Vec<f64>, Vec<f64>)>; MAX + 1] = [const { OnceLock::new() }; MAX + 1];
    if n <= MAX {
        std::borrow::Cow::Borrowed(CACHE[n].get_or_init(|| gauss_legendre(n)))
    } else {
        std::borrow::Cow::Owned(gauss_legendre(n))
    }
}

/// (P_n(z), P_n'(z)) by the three-term recurrence.
fn legendre(n: usize, z: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = z;
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (z * p1 - p0) / (z * z - 1.0);
    (p1, d)
}

/// The 3-point rule on [−1, 1] (exact to degree 5), used for polynomial pieces.
pub(crate) const GL3_X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
/// Weights of the 3-point rule.
pub(crate) const GL3_W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_polynomials() {
        for n in [1, 2, 3, 5, 8, 16, 33] {
            let (x, w) = gauss_legendre(n);
            let s: f64 = w.iter().sum();
            assert!((s - 2.0).abs() < 1e-13, "n={n}");
            let deg = 2 * n - 1;
            let q: f64 = x
                .iter()
                .zip(&w)
                .map(|(x, w)| w * x.powi(deg as i32 - 1))
                .sum();
            let exact = 2.0 / deg as f64; // even power deg-1
            assert!((q - exact).abs() < 1e-13, "n={n}: {q} vs {exact}");
        }
        let (x, _) = gauss_legendre(3);
        for i in 0..3 {
            assert!((x[i] - GL3_X[i]).abs() < 1e-15);
        }
    }
}
