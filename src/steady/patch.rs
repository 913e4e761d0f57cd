//! Patch integration: lines across y, forces and moments of the patch ((11.72)–(11.75)).
//!
//! Lines sit at Gauss–Legendre nodes of panels in y (rectangle) or in τ with y = b sin τ
//! (ellipse, superellipse), so that the integrand is smooth at ±b. With μ0 > μ1 the line
//! force **jumps** wherever a line's zone sequence changes: where lines begin to slide at
//! the leading edge (|K λ(x0(y), y)| x0(y) = 2 μ0 p0, a closed-form condition found by
//! bisection on a cheap function) and where a zone is born inside the line (found by
//! bisection on the line's zone signature). The y-integral is split at those points, so
//! that Gauss–Legendre converges spectrally on every piece.
//!
//! With φ = 0 on an isotropic tire every line has the closed form (11.92)–(11.96): no
//! marching at all.

use super::line::{solve_line, Line, LineForces, NoObserver, SlidingModel};
use crate::analytic::mz_from_mzd;
use crate::error::{Error, Result};
use crate::model::{Shape, Tire};
use crate::quad::gauss_legendre_cached;
use crate::slip::Slip;
use std::f64::consts::FRAC_PI_2;

/// How the patch is discretized (lines across y, steps along each line).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discretization {
    /// Uniform panels across the patch width (before splitting at jumps).
    pub panels: usize,
    /// Gauss–Legendre lines per panel.
    pub nodes: usize,
    /// Sliding steps per line length 2 x0(y).
    pub steps: usize,
    /// Sliding model: exact (11.62), or the approximations (11.69), (11.70).
    pub model: SlidingModel,
}

impl Default for Discretization {
    /// The default: 4 panels × 6 lines, 24 sliding steps per line (each two half steps and a
    /// whole one for the extrapolation; steps into an edge split); within 2e-5·Fz of an 8×
    /// refined solution on the convergence cases (tests/convergence.rs).
    fn default() -> Self {
        Discretization {
            panels: 4,
            nodes: 6,
            steps: 24,
            model: SlidingModel::Exact,
        }
    }
}

impl Discretization {
    /// Checks the ranges: panels 1..=4096, nodes 1..=64, steps 1..=10⁶.
    pub fn validate(&self) -> Result<()> {
        if !(1..=4096).contains(&self.panels) {
            return Err(Error::InvalidDiscretization {
                name: "panels",
                value: self.panels,
                allowed: "1 to 4096",
            });
        }
        if !(1..=64).contains(&self.nodes) {
            return Err(Error::InvalidDiscretization {
                name: "nodes",
                value: self.nodes,
                allowed: "1 to 64",
            });
        }
        if !(1..=1_000_000).contains(&self.steps) {
            return Err(Error::InvalidDiscretization {
                name: "steps",
                value: self.steps,
                allowed: "1 to 1000000",
            });
        }
        Ok(())
    }

    /// The same discretization refined by an integer factor in lines and steps.
    pub fn refined(&self, factor: usize) -> Discretization {
        Discretization {
            panels: self.panels * factor,
            steps: self.steps * factor,
            ..*self
        }
    }
}

/// Relative width (of the integration range) to which a zone-sequence change between lines is
/// located by bisection (the shader's f64 build uses the same).
pub(crate) const JUMP_TOL: f64 = 1e-7;

/// The trail is reported where |F_y| ≥ this fraction of F_z.
pub const TRAIL_MIN_FY: f64 = 1e-5;

/// The steady-state answer for one slip point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SteadyResult {
    /// Longitudinal force F_x (11.72), N.
    pub fx: f64,
    /// Lateral force F_y (11.72), N.
    pub fy: f64,
    /// Vertical moment about the patch centre M_z^D (11.74), N·m.
    pub mz_d: f64,
    /// Vertical moment about O, M_z (11.75), N·m.
    pub mz: f64,
    /// Vertical load F_z, N.
    pub fz: f64,
    /// F_x / F_z (11.73).
    pub fx_n: f64,
    /// F_y / F_z (11.73).
    pub fy_n: f64,
    /// Pneumatic trail t_c = −M_z^D / F_y (11.103), m; `None` where |F_y| < 1e−5 F_z, where
    /// F_y is at the level of the discretization error and the ratio means nothing.
    pub trail: Option<f64>,
    /// Fraction of the patch area in adhesion, in [0, 1].
    pub adhesion_fraction: f64,
    /// Number of line solves used (including those of the jump search).
    pub lines: usize,
    /// Number of jump points at which the y-integral was split.
    pub splits: usize,
}

impl SteadyResult {
    /// An error naming the slip point if any force, moment or fraction is not finite (a bug:
    /// inputs are range-checked so that this cannot happen).
    pub fn check_finite(&self, slip: &crate::slip::Slip) -> crate::error::Result<()> {
        let ok = [self.fx, self.fy, self.mz_d, self.mz, self.adhesion_fraction]
            .iter()
            .all(|v| v.is_finite())
            && self.trail.is_none_or(f64::is_finite);
        if ok {
            Ok(())
        } else {
            Err(crate::error::Error::NonFinite(format!(
                "(sx, sy, phi) = ({}, {}, {})",
                crate::output::num(slip.sx),
                crate::output::num(slip.sy),
                crate::output::num(slip.phi)
            )))
        }
    }
}

/// Solves one slip point on the CPU (f64). Validates the tire, the slip and the
/// discretization first.
pub fn solve(tire: &Tire, slip: &Slip, disc: &Discretization) -> Result<SteadyResult> {
    tire.validate()?;
    slip.validate()?;
    disc.validate()?;
    Ok(solve_unchecked(tire, slip, disc))
}

/// [`solve`] without validation: the caller guarantees valid inputs (e.g. a batch
/// driver that validated them once).
pub fn solve_unchecked(tire: &Tire, slip: &Slip, disc: &Discretization) -> SteadyResult {
    let (fx, fy, mz_d, adh_area, lines, splits) = if slip.phi == 0.0 && tire.is_isotropic() {
        closed_form_patch(tire, slip, disc)
    } else {
        marched_patch(tire, slip, disc)
    };
    finish(tire, fx, fy, mz_d, adh_area, lines, splits)
}

pub(crate) fn finish(
    tire: &Tire,
    fx: f64,
    fy: f64,
    mz_d: f64,
    adh_area: f64,
    lines: usize,
    splits: usize,
) -> SteadyResult {
    let fz = tire.fz();
    let area = tire.shape.area(tire.a, tire.b);
    SteadyResult {
        fx,
        fy,
        mz_d,
        mz: mz_from_mzd(tire, fx, fy, mz_d),
        fz,
        fx_n: fx / fz,
        fy_n: fy / fz,
        trail: (fy.abs() >= TRAIL_MIN_FY * fz).then(|| -mz_d / fy),
        adhesion_fraction: (adh_area / area).clamp(0.0, 1.0),
        lines,
        splits,
    }
}

/// The line at lateral position y for this tire and slip.
pub fn make_line(tire: &Tire, slip: &Slip, disc: &Discretization, y: f64) -> Line {
    Line {
        y,
        x0: tire.shape.x0(tire.a, tire.b, y),
        p0: tire.p0,
        mu0: tire.mu0,
        mu1: tire.mu1(),
        kx: tire.kx,
        ky: tire.ky,
        sx: slip.sx,
        sy: slip.sy,
        phi: slip.phi,
        model: disc.model,
        steps: disc.steps,
        force_general: false,
    }
}

/// Closed-form line, φ = 0, isotropic ((11.92)–(11.97)): (∫|t|dx, ∫x|t|dx, adhesion length).
fn closed_line(tire: &Tire, sigma: f64, x0: f64) -> (f64, f64, f64) {
    if x0.is_nan() || x0 <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if sigma == 0.0 {
        return (0.0, 0.0, 2.0 * x0);
    }
    let (k, p0, mu0, mu1) = (tire.kx, tire.p0, tire.mu0, tire.mu1());
    // (11.94)
    let xs = (x0 * (k * x0 * sigma / (mu0 * p0) - 1.0)).clamp(-x0, x0);
    let ks = k * sigma;
    let d = x0 - xs;
    // Adhesion: t_a = kσ(x0 − x) on [xs, x0].
    let ta = 0.5 * ks * d * d;
    let ma = ks * (x0 * (x0 * x0 - xs * xs) / 2.0 - (x0 * x0 * x0 - xs * xs * xs) / 3.0);
    // Sliding: t_s = μ1 p on [−x0, xs].
    let i2 = 1.0 / (x0 * x0);
    let prim = |x: f64| x - x * x * x * i2 / 3.0;
    let primx = |x: f64| x * x / 2.0 - x * x * x * x * i2 / 4.0;
    let ts = mu1 * p0 * (prim(xs) - prim(-x0));
    let msl = mu1 * p0 * (primx(xs) - primx(-x0));
    (ta + ts, ma + msl, d)
}

/// Integration variable: y itself (rectangle) or τ with y = b sin τ.
struct Map {
    sine: bool,
    b: f64,
    lo: f64,
    hi: f64,
}

impl Map {
    fn new(tire: &Tire) -> Map {
        if tire.shape.uses_sine_map() {
            Map {
                sine: true,
                b: tire.b,
                lo: -FRAC_PI_2,
                hi: FRAC_PI_2,
            }
        } else {
            Map {
                sine: false,
                b: tire.b,
                lo: -tire.b,
                hi: tire.b,
            }
        }
    }
    /// The i-th of n + 1 equally spaced points from lo to hi, computed on the half with
    /// v ≤ 0 and mirrored, so that point n − i is exactly −(point i) (the mirror y → −y
    /// maps the discretization onto itself).
    fn symmetric_point(&self, i: usize, n: usize) -> f64 {
        debug_assert!(self.lo == -self.hi);
        match (2 * i).cmp(&n) {
            std::cmp::Ordering::Less => -self.hi * ((n - 2 * i) as f64 / n as f64),
            std::cmp::Ordering::Equal => 0.0,
            std::cmp::Ordering::Greater => self.hi * ((2 * i - n) as f64 / n as f64),
        }
    }

    /// The integration variable at y ≥ 0 (the inverse of [`Map::y`]).
    fn v(&self, y: f64) -> f64 {
        if self.sine {
            (y / self.b).clamp(-1.0, 1.0).asin()
        } else {
            y
        }
    }

    /// (y, dy/dv) at v.
    #[inline]
    fn y(&self, v: f64) -> (f64, f64) {
        if self.sine {
            let (s, c) = v.sin_cos();
            (self.b * s, self.b * c)
        } else {
            (v, 1.0)
        }
    }
}

/// Gauss nodes of `n` points on each panel between consecutive `edges`: (v, weight).
fn panel_nodes(edges: &[f64], n: usize) -> Vec<(f64, f64)> {
    let rule = gauss_legendre_cached(n);
    let (x, w) = (&rule.0, &rule.1);
    let mut out = Vec::with_capacity(edges.len().saturating_sub(1) * n);
    for e in edges.windows(2) {
        let (mid, half) = (0.5 * (e[0] + e[1]), 0.5 * (e[1] - e[0]));
        for i in 0..n {
            out.push((mid + half * x[i], half * w[i]));
        }
    }
    out
}

fn uniform_edges(map: &Map, panels: usize) -> Vec<f64> {
    (0..=panels)
        .map(|i| map.symmetric_point(i, panels))
        .collect()
}

fn closed_form_patch(
    tire: &Tire,
    slip: &Slip,
    disc: &Discretization,
) -> (f64, f64, f64, f64, usize, usize) {
    let sigma = slip.sigma();
    let (ux, uy) = if sigma > 0.0 {
        (slip.sx / sigma, slip.sy / sigma)
    } else {
        (0.0, 0.0)
    };
    if tire.shape == Shape::Rectangle {
        let (t, tx, adh) = closed_line(tire, sigma, tire.a);
        let w = 2.0 * tire.b;
        // The y·t_x term of (11.74) integrates to zero over the symmetric patch.
        return (-ux * t * w, -uy * t * w, -uy * tx * w, adh * w, 1, 0);
    }
    // Ellipse and superellipse: τ with y = b sin τ; the lines at ±y carry the same |t|,
    // so integrate τ ∈ [0, π/2] and double (the y·t_x term of (11.74) cancels).
    // Lines longer than 2 μ0 p0/(kσ) slide from the leading edge (11.94): split there.
    let mut edges = vec![0.0, FRAC_PI_2];
    let mut splits = 0;
    if sigma > 0.0 {
        if let Some(ys) =
            tire.shape
                .y_at_x0(tire.a, tire.b, 2.0 * tire.mu0 * tire.p0 / (tire.kx * sigma))
        {
            let v = (ys / tire.b).clamp(-1.0, 1.0).asin();
            if v > 0.0 && v < FRAC_PI_2 {
                edges.insert(1, v);
                splits = 2;
            }
        }
    }
    let rule = gauss_legendre_cached(disc.nodes.max(CLOSED_FORM_NODES));
    let (mut fx, mut fy, mut mz, mut adh) = (0.0, 0.0, 0.0, 0.0);
    let mut lines = 0;
    for e in edges.windows(2) {
        let (mid, half) = (0.5 * (e[0] + e[1]), 0.5 * (e[1] - e[0]));
        for (&u, &w) in rule.0.iter().zip(&rule.1) {
            let tau = mid + half * u;
            let (s, c) = tau.sin_cos();
            let x0 = tire.shape.x0(tire.a, tire.b, tire.b * s);
            let (t, tx, a) = closed_line(tire, sigma, x0);
            let wj = 2.0 * half * w * tire.b * c;
            fx += -ux * t * wj;
            fy += -uy * t * wj;
            mz += -uy * tx * wj;
            adh += a * wj;
            lines += 1;
        }
    }
    (fx, fy, mz, adh, lines, splits)
}

/// Gauss nodes per piece on the φ = 0 path (the integrand is analytic in τ on each piece).
const CLOSED_FORM_NODES: usize = 12;

/// Sorts the edges and merges each cluster of edges closer than 1e-13 of the range into the
/// midpoint of its first and last member (clusters that reach an outer end become that end).
/// Mirror-invariant: a mirrored set of edges gives the mirrored result exactly.
fn sort_dedup(edges: &mut Vec<f64>, map: &Map) {
    edges.sort_by(f64::total_cmp);
    let tol = 1e-13 * (map.hi - map.lo);
    let mut out: Vec<f64> = Vec::with_capacity(edges.len());
    let mut i = 0;
    while i < edges.len() {
        let mut j = i;
        while j + 1 < edges.len() && edges[j + 1] - edges[j] <= tol {
            j += 1;
        }
        let (first, last) = (edges[i], edges[j]);
        out.push(if first - map.lo <= tol {
            map.lo
        } else if map.hi - last <= tol {
            map.hi
        } else {
            0.5 * (first + last)
        });
        i = j + 1;
    }
    if out.first() != Some(&map.lo) {
        out.insert(0, map.lo);
    }
    if out.last() != Some(&map.hi) {
        out.push(map.hi);
    }
    *edges = out;
}

/// |K λ(x0(y), y)| x0(y) − 2 μ0 p0: > 0 where a line slides from its leading edge.
fn leading_margin(tire: &Tire, slip: &Slip, y: f64) -> f64 {
    let x0 = tire.shape.x0(tire.a, tire.b, y);
    let lx = slip.sx + slip.phi * y;
    let ly = slip.sy - slip.phi * x0;
    (tire.kx * lx).hypot(tire.ky * ly) * x0 - 2.0 * tire.mu0 * tire.p0
}

/// The integration variable of the spin centre, where λ(x, y) of (11.55) vanishes:
/// x = σy/φ, y = −σx/φ, if it lies strictly inside the patch. Odd in y by construction (the
/// map of |y| with the sign applied), so that a mirrored problem gives the mirrored point.
fn spin_centre(tire: &Tire, slip: &Slip, map: &Map) -> Option<f64> {
    if slip.phi == 0.0 {
        return None;
    }
    let yc = -slip.sx / slip.phi;
    let xc = slip.sy / slip.phi;
    if !(yc.abs() < tire.b && xc.abs() < tire.shape.x0(tire.a, tire.b, yc)) {
        return None;
    }
    let v = map.v(yc.abs());
    (v < map.hi).then_some(if yc < 0.0 { -v } else { v })
}

struct Sample {
    v: f64,
    w: f64,
    y: f64,
    j: f64,
    f: LineForces,
}

fn marched_patch(
    tire: &Tire,
    slip: &Slip,
    disc: &Discretization,
) -> (f64, f64, f64, f64, usize, usize) {
    let map = Map::new(tire);
    let mut edges = uniform_edges(&map, disc.panels);
    let mut lines = 0usize;
    let mut splits = 0usize;

    // 1. Leading-edge switches: sign changes of a cheap closed-form function, sampled at
    // mirror-symmetric points and bisected between the end where it is > 0 and the end
    // where it is not (so that a mirrored problem finds the mirrored switch exactly).
    let m = 16 * disc.panels;
    let lm = |v: f64| leading_margin(tire, slip, map.y(v).0);
    let mut prev_v = map.lo;
    let mut prev = lm(prev_v);
    for i in 1..=m {
        let v = map.symmetric_point(i, m);
        let cur = lm(v);
        if (prev > 0.0) != (cur > 0.0) {
            let (mut pos, mut neg) = if prev > 0.0 { (prev_v, v) } else { (v, prev_v) };
            for _ in 0..200 {
                let c = 0.5 * (pos + neg);
                if c == pos || c == neg {
                    break;
                }
                if lm(c) > 0.0 {
                    pos = c;
                } else {
                    neg = c;
                }
            }
            edges.push(0.5 * (pos + neg));
            splits += 1;
        }
        prev_v = v;
        prev = cur;
    }
    // 2. The spin centre λ = 0 at (x, y) = (σy/φ, −σx/φ): the line through it turns its
    // sliding direction by up to π there and the line force has a kink in y that no zone
    // change marks. Split there when the centre lies in the patch.
    if let Some(v) = spin_centre(tire, slip, &map) {
        edges.push(v);
        splits += 1;
    }
    sort_dedup(&mut edges, &map);

    let solve_at = |v: f64, lines: &mut usize| -> (f64, f64, LineForces) {
        let (y, j) = map.y(v);
        *lines += 1;
        (
            y,
            j,
            solve_line(&make_line(tire, slip, disc, y), &mut NoObserver),
        )
    };
    let compute = |edges: &[f64], lines: &mut usize| -> Vec<Sample> {
        panel_nodes(edges, disc.nodes)
            .into_iter()
            .map(|(v, w)| {
                let (y, j, f) = solve_at(v, lines);
                Sample { v, w, y, j, f }
            })
            .collect()
    };
    let mut samples = compute(&edges, &mut lines);

    // 3. Other zone-sequence changes between neighbouring lines: bisect on the signature.
    let mut new_edges = Vec::new();
    for pair in samples.windows(2) {
        let (l, r) = (&pair[0], &pair[1]);
        if l.f.signature == r.f.signature {
            continue;
        }
        if edges.iter().any(|&e| e > l.v && e < r.v) && l.f.leading_slide != r.f.leading_slide {
            continue; // explained by a leading-edge split already in place
        }
        // Bisect from the end with the smaller signature: the rule does not depend on which
        // end is left, so a mirrored problem finds the mirrored change exactly.
        let (mut a, mut b, sa) = if l.f.signature <= r.f.signature {
            (l.v, r.v, l.f.signature)
        } else {
            (r.v, l.v, r.f.signature)
        };
        // A change located to 1e-7 of the width moves the integral by at most ~1e-7 μ0 Fz
        // per jump, well inside the discretization error.
        let tol = JUMP_TOL * (map.hi - map.lo);
        while (b - a).abs() > tol {
            let c = 0.5 * (a + b);
            let (_, _, f) = solve_at(c, &mut lines);
            if f.signature == sa {
                a = c;
            } else {
                b = c;
            }
        }
        new_edges.push(0.5 * (a + b));
    }
    if !new_edges.is_empty() {
        splits += new_edges.len();
        // Recompute only the panels that a new edge splits.
        let mut all = edges.clone();
        all.extend_from_slice(&new_edges);
        sort_dedup(&mut all, &map);
        let mut kept: Vec<Sample> = Vec::with_capacity(samples.len() + 2 * disc.nodes);
        for pe in edges.windows(2) {
            let inner: Vec<f64> = all
                .iter()
                .copied()
                .filter(|&e| e >= pe[0] && e <= pe[1])
                .collect();
            if inner.len() == 2 {
                kept.extend(samples.drain(..disc.nodes));
            } else {
                samples.drain(..disc.nodes);
                kept.extend(compute(&inner, &mut lines));
            }
        }
        samples = kept;
    }

    // Sum the mirrored lines in pairs, from the outside in: a mirrored problem gives the
    // mirrored sums bit for bit, and a problem symmetric in y gives F_y = M_z^D = 0 exactly.
    let term = |s: &Sample| {
        debug_assert!(s.y.is_finite());
        let wj = s.w * s.j;
        [
            s.f.fx * wj,
            s.f.fy * wj,
            s.f.mz * wj,
            s.f.adhesion_length * wj,
        ]
    };
    let mut acc = [0.0f64; 4];
    let n = samples.len();
    for i in 0..n.div_ceil(2) {
        let a = term(&samples[i]);
        let pair = if n - 1 - i == i {
            a
        } else {
            let b = term(&samples[n - 1 - i]);
            [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
        };
        for (t, p) in acc.iter_mut().zip(pair) {
            *t += p;
        }
    }
    let [fx, fy, mz, adh] = acc;
    (fx, fy, mz, adh, lines, splits)
}
