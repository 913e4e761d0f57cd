//! The bracketed secant (Illinois) root finder shared by the line marcher (the re-adhesion
//! point (11.68)) and the full-patch transient model (the carcass balance per step).

/// A bracket of a root: f(pos) > 0 ≥ f(neg), the two ends in either order.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bracket {
    pub(crate) pos: f64,
    pub(crate) fpos: f64,
    pub(crate) neg: f64,
    pub(crate) fneg: f64,
}

impl Bracket {
    pub(crate) fn width(&self) -> f64 {
        (self.pos - self.neg).abs()
    }
    pub(crate) fn mid(&self) -> f64 {
        0.5 * (self.pos + self.neg)
    }
}

/// Shrinks `b` with Illinois steps (secant, falling back to bisection outside the bracket,
/// halving the stale end's value when one end is kept twice) until `stop(b)`, an exact zero,
/// or `max` steps. Returns the last point evaluated and whether it stopped before `max`.
pub(crate) fn illinois(
    mut f: impl FnMut(f64) -> f64,
    b: &mut Bracket,
    max: usize,
    stop: impl Fn(&Bracket) -> bool,
) -> (Option<f64>, bool) {
    let mut side = 0;
    let mut last = None;
    for _ in 0..max {
        if stop(b) {
            return (last, true);
        }
        let mut x = (b.pos * b.fneg - b.neg * b.fpos) / (b.fneg - b.fpos);
        let (lo, hi) = (b.pos.min(b.neg), b.pos.max(b.neg));
        if !(x > lo && x < hi) {
            x = b.mid();
        }
        let fx = f(x);
        last = Some(x);
        if fx > 0.0 {
            b.pos = x;
            b.fpos = fx;
            if side == 1 {
                b.fneg *= 0.5;
            }
            side = 1;
        } else {
            b.neg = x;
            b.fneg = fx;
            if side == -1 {
                b.fpos *= 0.5;
            }
            side = -1;
        }
        if fx == 0.0 {
            return (last, true);
        }
    }
    (last, stop(b))
}
