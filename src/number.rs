//! Numbers as bristle writes them (CSV fields, tables, messages): shortest round-trip
//! digits, no 300-digit expansions, no negative zero.

use std::io::Write;

/// A number in its shortest round-trip form, positional for 1e-5 ≤ |v| < 1e16 and in
/// exponent form outside (`1e-300`, not 300 zeros); a negative zero is written `0`.
/// `format!("{}", Num(v))` and `write!(w, "{}", Num(v))` write it without a String.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0 + 0.0;
        if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// [`Num`] as a String.
pub fn num(v: f64) -> String {
    Num(v).to_string()
}

/// [`Num`] into a writer.
pub fn write_num(w: &mut dyn Write, v: f64) -> std::io::Result<()> {
    write!(w, "{}", Num(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(1e-300), "1e-300");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(-1.5e20), "-1.5e20");
        assert_eq!(num(123456.0), "123456");
        for v in [1e-300, 3.3e-7, 0.1, 1e15, 1e16, 2.5e-5] {
            assert_eq!(num(v).parse::<f64>().unwrap(), v);
        }
    }
}
