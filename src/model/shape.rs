//! Contact-patch shapes (sect. 11.1.2, Fig. 11.3): the leading edge x0(y).

use std::fmt;

/// Shape of the contact patch 𝒫 = {(x, y): |x| ≤ x0(y), |y| ≤ b} (11.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Rectangle 2a × 2b: x0(y) = a.
    Rectangle,
    /// Ellipse with semi-axes a, b: x0(y) = a √(1 − y²/b²) (11.2).
    Ellipse,
    /// Superellipse |x/a|^n + |y/b|^n = 1, n > 2: the rounded rectangle of Fig. 11.12.
    Superellipse {
        /// Exponent n (dimensionless, > 2).
        n: f64,
    },
}

impl Shape {
    /// Half-length x0(y) of the longitudinal line at lateral position y, m.
    /// `a`, `b` in m; y is clamped to [−b, b].
    pub fn x0(&self, a: f64, b: f64, y: f64) -> f64 {
        let r = (y / b).abs().min(1.0);
        match *self {
            Shape::Rectangle => a,
            Shape::Ellipse => a * ((1.0 - r) * (1.0 + r)).sqrt(),
            Shape::Superellipse { n } => a * (1.0 - r.powf(n)).max(0.0).powf(1.0 / n),
        }
    }

    /// Area of the patch, m² (4ab, πab, 4ab Γ(1+1/n)²/Γ(1+2/n)).
    pub fn area(&self, a: f64, b: f64) -> f64 {
        match *self {
            Shape::Rectangle => 4.0 * a * b,
            Shape::Ellipse => std::f64::consts::PI * a * b,
            Shape::Superellipse { n } => {
                let g1 = ln_gamma(1.0 + 1.0 / n);
                let g2 = ln_gamma(1.0 + 2.0 / n);
                4.0 * a * b * (2.0 * g1 - g2).exp()
            }
        }
    }

    /// The |y| at which the line half-length x0(y) equals `x0c` (m), for shapes whose x0
    /// decreases with |y|; None when no line has that length (or every line has it).
    pub fn y_at_x0(&self, a: f64, b: f64, x0c: f64) -> Option<f64> {
        if !(x0c > 0.0 && x0c < a) {
            return None;
        }
        let r = x0c / a;
        match *self {
            Shape::Rectangle => None,
            Shape::Ellipse => Some(b * ((1.0 - r) * (1.0 + r)).sqrt()),
            Shape::Superellipse { n } => Some(b * (1.0 - r.powf(n)).powf(1.0 / n)),
        }
    }

    /// Whether lines are best placed in τ with y = b sin τ (smooth integrand at ±b).
    pub fn uses_sine_map(&self) -> bool {
        !matches!(self, Shape::Rectangle)
    }

    /// The name used in the parameter file.
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Rectangle => "rectangle",
            Shape::Ellipse => "ellipse",
            Shape::Superellipse { .. } => "superellipse",
        }
    }
}

impl fmt::Display for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Shape::Superellipse { n } => write!(f, "superellipse(n = {n})"),
            s => f.write_str(s.name()),
        }
    }
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9; relative error ~1e-15).
pub(crate) fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut s = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        s += c / (x + i as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + s.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_values() {
        assert!((ln_gamma(1.0)).abs() < 1e-14);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-14);
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-13);
    }

    #[test]
    fn superellipse_area_limits() {
        // n = 2 is the ellipse; large n tends to the rectangle.
        let e = Shape::Superellipse { n: 2.0 }.area(0.075, 0.056);
        assert!((e / Shape::Ellipse.area(0.075, 0.056) - 1.0).abs() < 1e-13);
        let r = Shape::Superellipse { n: 400.0 }.area(0.075, 0.056);
        assert!((r / Shape::Rectangle.area(0.075, 0.056) - 1.0).abs() < 5e-3);
    }
}
