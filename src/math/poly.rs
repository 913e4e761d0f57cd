//! Real roots of low-degree polynomials on an interval, to machine precision.
//!
//! Used for the adhesion → sliding transition (11.60): on a line, μ0² p² − |K e_a|² is a
//! polynomial of degree ≤ 4 in the distance marched, so its roots are located exactly
//! (isolation through the roots of the derivative, then safeguarded Newton), never to the
//! nearest grid cell.

/// A polynomial of degree ≤ 4, coefficients in ascending powers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Poly {
    pub(crate) c: [f64; 5],
    pub(crate) deg: usize,
}

impl Poly {
    pub(crate) fn new(c: &[f64]) -> Poly {
        let mut a = [0.0; 5];
        a[..c.len()].copy_from_slice(c);
        let mut deg = c.len().saturating_sub(1);
        while deg > 0 && a[deg] == 0.0 {
            deg -= 1;
        }
        Poly { c: a, deg }
    }

    pub(crate) fn eval(&self, t: f64) -> f64 {
        let mut v = self.c[self.deg];
        for i in (0..self.deg).rev() {
            v = v * t + self.c[i];
        }
        v
    }

    fn eval_d(&self, t: f64) -> (f64, f64) {
        let mut v = self.c[self.deg];
        let mut d = 0.0;
        for i in (0..self.deg).rev() {
            d = d * t + v;
            v = v * t + self.c[i];
        }
        (v, d)
    }

    fn derivative(&self) -> Poly {
        let mut a = [0.0; 5];
        for i in 1..=self.deg {
            a[i - 1] = self.c[i] * i as f64;
        }
        Poly::new(&a[..self.deg.max(1)])
    }

    /// Product of two polynomials whose degrees add up to ≤ 4.
    pub(crate) fn mul(&self, o: &Poly) -> Poly {
        let mut a = [0.0; 5];
        for i in 0..=self.deg {
            for j in 0..=o.deg {
                a[i + j] += self.c[i] * o.c[j];
            }
        }
        Poly::new(&a[..(self.deg + o.deg + 1).min(5)])
    }

    pub(crate) fn sub(&self, o: &Poly) -> Poly {
        let mut a = [0.0; 5];
        for (i, ai) in a.iter_mut().enumerate() {
            *ai = self.c[i] - o.c[i];
        }
        Poly::new(&a)
    }

    pub(crate) fn scale(&self, s: f64) -> Poly {
        let mut a = self.c;
        for v in &mut a {
            *v *= s;
        }
        Poly::new(&a[..=self.deg])
    }
}

/// Up to 4 roots, ascending.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Roots {
    pub(crate) r: [f64; 4],
    pub(crate) n: usize,
}

impl Roots {
    fn push(&mut self, x: f64) {
        if self.n < 4 {
            self.r[self.n] = x;
            self.n += 1;
        }
    }
    pub(crate) fn as_slice(&self) -> &[f64] {
        &self.r[..self.n]
    }
}

/// The real roots of `p` in the open interval (lo, hi), ascending; roots where the
/// polynomial only touches zero (even multiplicity) are reported once.
pub(crate) fn roots_in(p: &Poly, lo: f64, hi: f64) -> Roots {
    let mut out = Roots::default();
    if hi.is_nan() || lo.is_nan() || hi <= lo {
        return out;
    }
    match p.deg {
        0 => {}
        1 => {
            let x = -p.c[0] / p.c[1];
            if x > lo && x < hi {
                out.push(x);
            }
        }
        2 => {
            let (a, b, c) = (p.c[2], p.c[1], p.c[0]);
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                let (mut x1, mut x2) = if q != 0.0 { (q / a, c / q) } else { (0.0, 0.0) };
                if x1 > x2 {
                    std::mem::swap(&mut x1, &mut x2);
                }
                for x in [x1, x2] {
                    if x > lo && x < hi && (out.n == 0 || x != out.r[out.n - 1]) {
                        out.push(polish(p, x, lo, hi));
                    }
                }
            }
        }
        _ => {
            let crit = roots_in(&p.derivative(), lo, hi);
            let mut a = lo;
            let mut fa = p.eval(lo);
            let ends = crit.as_slice().iter().copied().chain(std::iter::once(hi));
            for b in ends {
                let fb = p.eval(b);
                if fa == 0.0 && a > lo && (out.n == 0 || out.r[out.n - 1] != a) {
                    out.push(a);
                } else if (fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0) {
                    out.push(bracketed(p, a, b, fa));
                }
                a = b;
                fa = fb;
            }
        }
    }
    out
}

/// Newton polish of a closed-form root, kept inside (lo, hi).
fn polish(p: &Poly, mut x: f64, lo: f64, hi: f64) -> f64 {
    for _ in 0..3 {
        let (v, d) = p.eval_d(x);
        if d == 0.0 {
            break;
        }
        let nx = x - v / d;
        if !(nx > lo && nx < hi) {
            break;
        }
        if nx == x {
            break;
        }
        x = nx;
    }
    x
}

/// Safeguarded Newton on a bracket [a, b] where p changes sign; `fa` = p(a).
fn bracketed(p: &Poly, mut a: f64, mut b: f64, fa: f64) -> f64 {
    let neg_at_a = fa < 0.0;
    let mut x = 0.5 * (a + b);
    for _ in 0..200 {
        let (v, d) = p.eval_d(x);
        if v == 0.0 {
            return x;
        }
        if (v < 0.0) == neg_at_a {
            a = x;
        } else {
            b = x;
        }
        let mut nx = if d != 0.0 { x - v / d } else { f64::NAN };
        if !(nx > a && nx < b) {
            nx = 0.5 * (a + b);
        }
        if nx == x || b - a <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
            return nx;
        }
        x = nx;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(rs: &[f64]) -> Poly {
        let mut p = Poly::new(&[1.0]);
        for &r in rs {
            p = p.mul(&Poly::new(&[-r, 1.0]));
        }
        p
    }

    #[test]
    fn quartic_roots() {
        let p = from_roots(&[0.1, 0.2, 0.35, 0.9]);
        let r = roots_in(&p, 0.0, 1.0);
        assert_eq!(r.n, 4);
        for (got, want) in r.as_slice().iter().zip([0.1, 0.2, 0.35, 0.9]) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
        let r = roots_in(&p, 0.15, 0.5);
        assert_eq!(r.as_slice().len(), 2);
        // Double root (touching) is reported.
        let p = from_roots(&[0.3, 0.3, 0.8]);
        let r = roots_in(&p, 0.0, 1.0);
        assert!(r.as_slice().iter().any(|&x| (x - 0.8).abs() < 1e-14));
        // Quadratic without real roots.
        assert_eq!(roots_in(&Poly::new(&[1.0, 0.0, 1.0]), -5.0, 5.0).n, 0);
    }
}
