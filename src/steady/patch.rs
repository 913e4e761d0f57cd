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
use crate::math::quad::gauss_legendre_cached;
use crate::model::{Shape, Tire};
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
    /// Error tolerance relative to F_z (`--tol`): where set, each slip point is refined
    /// from this discretization (steps or panels doubled, whichever part of the estimate
    /// dominates) until [`Discretization::meets_tol`] (err_est ≤ tol·F_z/3 and
    /// err_est_mz ≤ tol·F_z·a/3), or the refinement limits ([`MAX_TOL_STEPS`],
    /// [`MAX_TOL_PANELS`]) are reached. Allowed 1e-9 to 0.1.
    pub tol: Option<f64>,
    /// Whether to estimate the discretization error (`err_est`; default true). Off
    /// (`--no-estimate`) saves the estimate's two companions, 0.3–1.2× a solve, for sweeps
    /// that do not need it; `tol` needs it.
    pub estimate: bool,
}

/// Most sliding steps the `--tol` refinement goes to.
pub const MAX_TOL_STEPS: usize = 6144;
/// Most uniform panels the `--tol` refinement goes to.
pub const MAX_TOL_PANELS: usize = 256;
/// The `--tol` refinement stops at err_est ≤ tol·F_z / TOL_SAFETY (see
/// [`Discretization::meets_tol`]).
pub const TOL_SAFETY: f64 = 3.0;
/// Smallest `--tol` (relative to F_z).
pub const MIN_TOL: f64 = 1e-9;
/// Largest `--tol`.
pub const MAX_TOL: f64 = 0.1;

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
            tol: None,
            estimate: true,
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
        if let Some(t) = self.tol {
            if !(MIN_TOL..=MAX_TOL).contains(&t) {
                return Err(Error::InvalidTolerance { value: t });
            }
            if !self.estimate {
                return Err(Error::TolWithoutEstimate);
            }
        }
        Ok(())
    }

    /// Whether `r` (solved with this discretization's tolerance) meets it: always without one.
    /// The estimate must be within a third of the tolerance, err_est ≤ tol·F_z/3 and
    /// err_est_mz ≤ tol·F_z·a/3: the estimate is at least a third of the true error on the
    /// validation set (tests/validation.rs), so the true error is then within tol.
    pub fn meets_tol(&self, tire: &Tire, r: &SteadyResult) -> bool {
        self.tol.is_none_or(|t| {
            let t = t / TOL_SAFETY;
            r.err_est <= t * r.fz && r.err_est_mz <= t * r.fz * tire.a
        })
    }

    /// Where the `--tol` refinement starts: this discretization with at least the default's
    /// 4 panels (24 lines: coarser, the sampling misses zone changes between lines and the
    /// estimate, which shares the sampling, cannot see what it misses).
    pub fn tol_start(&self) -> Discretization {
        match self.tol {
            Some(_) => Discretization {
                panels: self.panels.max(Discretization::default().panels),
                ..*self
            },
            None => *self,
        }
    }

    /// The next discretization of the `--tol` refinement after a result `r` that missed the
    /// tolerance: steps doubled where the march's part of the estimate is at least the
    /// lines' part, panels doubled where the lines' part is; both where each alone exceeds
    /// half the tolerance. `None` once at the limits.
    pub fn refine_for(&self, r: &SteadyResult) -> Option<Discretization> {
        let t = self.tol? / TOL_SAFETY * r.fz;
        let more_steps = r.err_steps >= r.err_lines || r.err_steps > 0.5 * t;
        let more_panels = r.err_lines > r.err_steps || r.err_lines > 0.5 * t;
        let grow = |v: usize, max: usize, want: bool| if want { (v * 2).min(max) } else { v };
        let mut next = (
            grow(r.steps, MAX_TOL_STEPS, more_steps),
            grow(r.panels, MAX_TOL_PANELS, more_panels),
        );
        if next == (r.steps, r.panels) {
            // The dominant part is at its limit: refine the other one while it can be.
            next = (
                grow(r.steps, MAX_TOL_STEPS, true),
                grow(r.panels, MAX_TOL_PANELS, true),
            );
        }
        (next != (r.steps, r.panels)).then_some(Discretization {
            steps: next.0,
            panels: next.1,
            ..*self
        })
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
/// located by bisection at most (the shader's f64 build uses the same).
pub(crate) const JUMP_TOL: f64 = 1e-7;

/// Relative width below which the bisection of a zone-sequence change may stop early, once
/// the jump it brackets is located well enough (see [`jump_allowance`]). Below it the smooth
/// variation of the line force across the bracket is far below any jump that matters, so
/// that the force difference across the bracket measures the jump.
pub(crate) const JUMP_CAP: f64 = 1e-4;

/// The error a located jump may leave in the forces at the default discretization, relative
/// to F_z (and in M_z^D to F_z·a): 1e-7, half a percent of that discretization's error
/// (≲ 2e-5·F_z). See [`jump_error`] for other discretizations.
pub(crate) const JUMP_ERR: f64 = 1e-7;

/// The error a located jump may leave, relative to F_z, for a discretization: [`JUMP_ERR`]
/// scaled as the discretization error falls, (24/steps)³ (the march is third order) and
/// (4/panels)² (the lines at least second order), at most 1e-7; and at most a hundredth of
/// `--tol`. A refined solution (a reference) thus keeps its jumps placed to well within its
/// own error, down to the search's floor ([`JUMP_TOL`] of the width).
pub(crate) fn jump_error(disc: &Discretization) -> f64 {
    let d = Discretization::default();
    let steps = (d.steps as f64 / disc.steps as f64).min(1.0);
    let panels = (d.panels as f64 / disc.panels as f64).min(1.0);
    let eps = JUMP_ERR * steps.powi(3) * panels.powi(2);
    disc.tol.map_or(eps, |t| eps.min(0.01 * t))
}

/// The allowance of the jump search: a bracket [a, b] (integration variable v) whose ends'
/// line forces differ by D = max(|ΔF_x|, |ΔF_y|, |ΔM_z|/a) (N/m) locates its jump well enough
/// when D·|b − a| ≤ this: the split at the midpoint then misplaces the jump by at most
/// |b − a|/2, an error of at most D·(dy/dv)·|b − a|/2 ≤ ε F_z in the integral (dy/dv ≤ b on the
/// rounded shapes, 1 on the rectangle; ε = [`jump_error`]).
pub(crate) fn jump_allowance(tire: &Tire, disc: &Discretization) -> f64 {
    let eps = jump_error(disc);
    let jmax = if tire.shape.uses_sine_map() {
        tire.b
    } else {
        1.0
    };
    2.0 * eps * tire.fz() / jmax
}

/// The bracket width (integration variable) below which a jump search may stop early:
/// [`JUMP_CAP`] of the range.
pub(crate) fn jump_cap(tire: &Tire) -> f64 {
    let map = Map::new(tire);
    JUMP_CAP * (map.hi - map.lo)
}

/// Whether a jump search may stop at a bracket of width `w` (integration variable) whose ends'
/// line forces are `fa` and `fb` (fx, fy, mz; those of the midpoints that last moved each
/// end): `w` within [`JUMP_CAP`] of the range and the jump located within `allow`
/// ([`jump_allowance`]). Symmetric in the ends, so that a mirrored problem stops alike.
pub(crate) fn jump_located(
    fa: [f64; 3],
    fb: [f64; 3],
    w: f64,
    cap: f64,
    a: f64,
    allow: f64,
) -> bool {
    let d = (fa[0] - fb[0])
        .abs()
        .max((fa[1] - fb[1]).abs())
        .max((fa[2] - fb[2]).abs() / a);
    w <= cap && d * w <= allow
}

pub use super::result::{SteadyResult, TRAIL_MIN_FY};

/// Solves one slip point on the CPU (f64). Validates the tire, the slip and the
/// discretization first.
pub fn solve(tire: &Tire, slip: &Slip, disc: &Discretization) -> Result<SteadyResult> {
    tire.validate()?;
    slip.validate()?;
    disc.validate()?;
    Ok(solve_unchecked(tire, slip, disc))
}

/// [`solve`] without validation: the caller guarantees valid inputs (e.g. a batch
/// driver that validated them once). With a tolerance, refines until the estimate meets
/// it (see [`Discretization::tol`]).
pub fn solve_unchecked(tire: &Tire, slip: &Slip, disc: &Discretization) -> SteadyResult {
    let mut r = solve_fixed(tire, slip, &disc.tol_start());
    while !disc.meets_tol(tire, &r) {
        let Some(d) = disc.refine_for(&r) else { break };
        let done = r.lines;
        r = solve_fixed(tire, slip, &d);
        r.lines += done;
    }
    r
}

/// One solve at exactly this discretization (its tolerance ignored).
fn solve_fixed(tire: &Tire, slip: &Slip, disc: &Discretization) -> SteadyResult {
    let sums = if has_closed_form(tire, slip) {
        closed_form_patch(tire, slip, disc)
    } else {
        marched_patch(tire, slip, disc)
    };
    finish(tire, &sums, disc)
}

/// What a patch integration returns: the integrals and its own error estimate.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PatchSums {
    /// ∫ (F_x, F_y, M_z^D, adhesion length) over the width: N, N, N·m, m².
    pub(crate) f: [f64; 4],
    /// Line solves used.
    pub(crate) lines: usize,
    /// Jump points split at.
    pub(crate) splits: usize,
    /// Estimated error of (F_x, F_y, M_z^D) from the sliding march, N, N, N·m.
    pub(crate) err_steps: [f64; 3],
    /// Estimated error of (F_x, F_y, M_z^D) from the quadrature across the lines.
    pub(crate) err_lines: [f64; 3],
    /// Rounding floor of the arithmetic, N (the GPU's f32; 0 on the CPU, where it is far
    /// below the discretization error).
    pub(crate) err_round: f64,
}

/// Whether a slip point has the closed form: φ = 0 on an isotropic tire, every line
/// (11.92)–(11.96), no marching.
pub(crate) fn has_closed_form(tire: &Tire, slip: &Slip) -> bool {
    slip.phi == 0.0 && tire.is_isotropic()
}

/// The error estimate's (march part, lines part) of (F_x, F_y, M_z^D) from a solution `f` and
/// its companions' forces `comp` (N, N, N·m), as the CPU makes them: with the closed form,
/// `comp[0]` is its companion with half the Gauss nodes ([`closed_form_errors`]; none on the
/// rectangle, whose lines are all one closed form); else the companions of [`companions`],
/// the same lines at half the steps and the half-panel pieces at those steps
/// ([`companion_errors`]). For an
/// engine that solves the companions apart from the solution (the GPU's).
#[cfg(feature = "gpu")]
pub(crate) fn estimate_parts(
    tire: &Tire,
    slip: &Slip,
    disc: &Discretization,
    f: [f64; 3],
    comp: [[f64; 3]; 2],
) -> ([f64; 3], [f64; 3]) {
    if !has_closed_form(tire, slip) {
        let ((_, step_scale), (_, line_scale)) = companions(disc);
        return companion_errors(f, comp[0], comp[1], (step_scale, line_scale));
    }
    if tire.shape == Shape::Rectangle {
        ([0.0; 3], [0.0; 3])
    } else {
        ([0.0; 3], closed_form_errors(f, comp[0]))
    }
}

/// The two companions of the error estimate, each with the factor its difference is scaled
/// by: the same lines at half the steps (twice the steps where there is one), the march's
/// companion; and half the panels (two where there is one) at the march companion's steps,
/// the lines' companion, compared with the march's companion. The march is third order and
/// at least second near the edges, the lines at least second order once split at the jumps
/// and the kink: a difference over 3 bounds the error of the finer (over 4/3 times it where
/// the companion is the finer). The lines' companion shares the march companion's steps, so
/// that the two differ only in the lines (a zone's step count changes along y alike in
/// both); it costs a quarter of a solve instead of a half (the validation set's estimate is
/// as good: tests/validation.rs).
pub(crate) fn companions(disc: &Discretization) -> ((Discretization, f64), (Discretization, f64)) {
    let (steps, step_scale) = if disc.steps >= 2 {
        (disc.steps / 2, 1.0 / 3.0)
    } else {
        (2, 4.0 / 3.0)
    };
    let (panels, line_scale) = if disc.panels >= 2 {
        (disc.panels / 2, 1.0 / 3.0)
    } else {
        (2, 4.0 / 3.0)
    };
    let plain = Discretization { tol: None, ..*disc };
    let same = Discretization { steps, ..plain };
    let half = Discretization { panels, ..same };
    ((same, step_scale), (half, line_scale))
}

/// The error estimates of (F_x, F_y, M_z^D) from a solution and its two companions (see
/// [`companions`]): (march part, lines part): |solution − march companion| and |march
/// companion − lines companion|, each times its scale.
pub(crate) fn companion_errors(
    fine: [f64; 3],
    same_lines: [f64; 3],
    half_panels: [f64; 3],
    scales: (f64, f64),
) -> ([f64; 3], [f64; 3]) {
    (
        [0, 1, 2].map(|k| (fine[k] - same_lines[k]).abs() * scales.0),
        [0, 1, 2].map(|k| (same_lines[k] - half_panels[k]).abs() * scales.1),
    )
}

pub(crate) fn finish(tire: &Tire, p: &PatchSums, disc: &Discretization) -> SteadyResult {
    let [fx, fy, mz_d, adh_area] = p.f;
    let fz = tire.fz();
    let area = tire.shape.area(tire.a, tire.b);
    let round = [p.err_round, p.err_round, p.err_round * tire.a];
    let e = |i: usize| p.err_steps[i] + p.err_lines[i] + round[i];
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
        estimated: disc.estimate,
        err_est: e(0).max(e(1)),
        err_est_mz: e(2),
        err_steps: p.err_steps[0].max(p.err_steps[1]),
        err_lines: p.err_lines[0].max(p.err_lines[1]),
        panels: disc.panels,
        steps: disc.steps,
        lines: p.lines,
        splits: p.splits,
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

/// The lines across the patch width of `panels` uniform panels of `nodes` Gauss–Legendre
/// lines each (in y on the rectangle, in v with y = b sin v on the rounded shapes, mirror
/// symmetric): (y, width weight) per line, y in m, weights in m summing to 2b.
pub(crate) fn width_lines(tire: &Tire, panels: usize, nodes: usize) -> Vec<(f64, f64)> {
    let map = Map::new(tire);
    panel_nodes(&uniform_edges(&map, panels), nodes)
        .into_iter()
        .map(|(v, w)| {
            let (y, dy) = map.y(v);
            (y, w * dy)
        })
        .collect()
}

fn uniform_edges(map: &Map, panels: usize) -> Vec<f64> {
    (0..=panels)
        .map(|i| map.symmetric_point(i, panels))
        .collect()
}

fn closed_form_patch(tire: &Tire, slip: &Slip, disc: &Discretization) -> PatchSums {
    let sigma = slip.sigma();
    let (ux, uy) = if sigma > 0.0 {
        (slip.sx / sigma, slip.sy / sigma)
    } else {
        (0.0, 0.0)
    };
    if tire.shape == Shape::Rectangle {
        let (t, tx, adh) = closed_line(tire, sigma, tire.a);
        let w = 2.0 * tire.b;
        // The y·t_x term of (11.74) integrates to zero over the symmetric patch; every
        // line is the same closed form: nothing to estimate beyond round-off.
        return PatchSums {
            f: [-ux * t * w, -uy * t * w, -uy * tx * w, adh * w],
            lines: 1,
            ..PatchSums::default()
        };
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
    let n = disc.nodes.max(CLOSED_FORM_NODES);
    let quadrature = |n: usize| {
        let rule = gauss_legendre_cached(n);
        let mut acc = [0.0; 4];
        for e in edges.windows(2) {
            let (mid, half) = (0.5 * (e[0] + e[1]), 0.5 * (e[1] - e[0]));
            for (&u, &w) in rule.0.iter().zip(&rule.1) {
                let tau = mid + half * u;
                let (s, c) = tau.sin_cos();
                let x0 = tire.shape.x0(tire.a, tire.b, tire.b * s);
                let (t, tx, a) = closed_line(tire, sigma, x0);
                let wj = 2.0 * half * w * tire.b * c;
                acc[0] += -ux * t * wj;
                acc[1] += -uy * t * wj;
                acc[2] += -uy * tx * wj;
                acc[3] += a * wj;
            }
        }
        acc
    };
    let f = quadrature(n);
    if !disc.estimate {
        return PatchSums {
            f,
            lines: (edges.len() - 1) * n,
            splits,
            ..PatchSums::default()
        };
    }
    // Error estimate: from the companion with half the nodes (`closed_form_errors`).
    let half_nodes = quadrature(n / 2);
    let err_lines = closed_form_errors(
        [f[0], f[1], f[2]],
        [half_nodes[0], half_nodes[1], half_nodes[2]],
    );
    PatchSums {
        f,
        lines: (edges.len() - 1) * (n + n / 2),
        splits,
        err_lines,
        ..PatchSums::default()
    }
}

/// The closed form's error estimate of (F_x, F_y, M_z^D) from its forces `f` and those of its
/// companion with half the Gauss nodes, `half` (N, N, N·m): the integrand is analytic on
/// each piece, so that Gauss–Legendre converges geometrically and doubling the nodes squares
/// the relative error: |ΔF|²/|F|, with a floor at the rounding of the sum.
pub(crate) fn closed_form_errors(f: [f64; 3], half: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| {
        let d = (f[k] - half[k]).abs();
        let squared = d * (d / f[k].abs().max(f64::MIN_POSITIVE)).min(1.0);
        squared.max(16.0 * f64::EPSILON * f[k].abs())
    })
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

#[derive(Clone, Copy)]
struct Sample {
    v: f64,
    w: f64,
    y: f64,
    j: f64,
    f: LineForces,
}

/// One slip point's lines: what every line solve of the marched patch needs, and the lines
/// solved so far.
struct Marcher<'a> {
    tire: &'a Tire,
    slip: &'a Slip,
    disc: &'a Discretization,
    map: Map,
    /// Line solves so far.
    lines: usize,
}

impl Marcher<'_> {
    /// The line at v (integration variable) on `disc`: (y, dy/dv, its forces).
    fn solve_on(&mut self, disc: &Discretization, v: f64) -> (f64, f64, LineForces) {
        let (y, j) = self.map.y(v);
        self.lines += 1;
        let f = solve_line(&make_line(self.tire, self.slip, disc, y), &mut NoObserver);
        (y, j, f)
    }

    /// The Gauss lines of the panels between `edges`.
    fn compute(&mut self, edges: &[f64]) -> Vec<Sample> {
        let disc = self.disc;
        panel_nodes(edges, disc.nodes)
            .into_iter()
            .map(|(v, w)| {
                let (y, j, f) = self.solve_on(disc, v);
                Sample { v, w, y, j, f }
            })
            .collect()
    }

    /// Leading-edge switches (step 1): sign changes of a cheap closed-form function, sampled at
    /// mirror-symmetric points and bisected between the end where it is > 0 and the end
    /// where it is not (so that a mirrored problem finds the mirrored switch exactly).
    fn leading_switches(&self) -> Vec<f64> {
        let (tire, slip, map) = (self.tire, self.slip, &self.map);
        let m = 16 * self.disc.panels;
        let lm = |v: f64| leading_margin(tire, slip, map.y(v).0);
        let mut found = Vec::new();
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
                found.push(0.5 * (pos + neg));
            }
            prev_v = v;
            prev = cur;
        }
        found
    }

    /// Other zone-sequence changes between neighbouring lines (step 3): bisect on the signature.
    /// At most to JUMP_TOL of the width; once the bracket is narrower than JUMP_CAP, each
    /// search stops as soon as the forces at its ends (those of the midpoints that moved
    /// them: none at an end not yet moved) show the jump located within the allowance
    /// (`jump_allowance`: at most `jump_error`·F_z in the integral).
    fn jump_edges(&mut self, edges: &[f64], samples: &[Sample]) -> Vec<f64> {
        let tol = JUMP_TOL * (self.map.hi - self.map.lo);
        let cap = jump_cap(self.tire);
        let allow = jump_allowance(self.tire, self.disc);
        let mut new_edges = Vec::new();
        for pair in samples.windows(2) {
            let (l, r) = (&pair[0], &pair[1]);
            if l.f.signature == r.f.signature {
                continue;
            }
            if edges.iter().any(|&e| e > l.v && e < r.v) && l.f.leading_slide != r.f.leading_slide {
                continue; // explained by a leading-edge split already in place
            }
            // Bisect from the end with the smaller signature: the rule does not depend on
            // which end is left, so a mirrored problem finds the mirrored change exactly.
            let (mut a, mut b, sa) = if l.f.signature <= r.f.signature {
                (l.v, r.v, l.f.signature)
            } else {
                (r.v, l.v, r.f.signature)
            };
            let (mut fa, mut fb): (Option<[f64; 3]>, Option<[f64; 3]>) = (None, None);
            while (b - a).abs() > tol {
                if let (Some(x), Some(y)) = (fa, fb) {
                    if jump_located(x, y, (b - a).abs(), cap, self.tire.a, allow) {
                        break;
                    }
                }
                let c = 0.5 * (a + b);
                let (_, _, f) = self.solve_on(self.disc, c);
                if f.signature == sa {
                    a = c;
                    fa = Some([f.fx, f.fy, f.mz]);
                } else {
                    b = c;
                    fb = Some([f.fx, f.fy, f.mz]);
                }
            }
            new_edges.push(0.5 * (a + b));
        }
        new_edges
    }

    /// The panels that a new edge of `new_edges` splits, recomputed (the others kept):
    /// `edges` and `samples` become those of every edge.
    fn split_panels(&mut self, edges: &mut Vec<f64>, samples: &mut Vec<Sample>, new: &[f64]) {
        let nodes = self.disc.nodes;
        let mut all = edges.clone();
        all.extend_from_slice(new);
        sort_dedup(&mut all, &self.map);
        let mut kept: Vec<Sample> = Vec::with_capacity(samples.len() + 2 * nodes);
        for pe in edges.windows(2) {
            let inner: Vec<f64> = all
                .iter()
                .copied()
                .filter(|&e| e >= pe[0] && e <= pe[1])
                .collect();
            if inner.len() == 2 {
                kept.extend(samples.drain(..nodes));
            } else {
                samples.drain(..nodes);
                kept.extend(self.compute(&inner));
            }
        }
        *samples = kept;
        *edges = all;
    }

    /// The line forces' contribution to the sums: F_x, F_y, M_z^D and the adhesion length,
    /// times the weight and dy/dv.
    fn term(s: &Sample) -> [f64; 4] {
        debug_assert!(s.y.is_finite());
        let wj = s.w * s.j;
        [
            s.f.fx * wj,
            s.f.fy * wj,
            s.f.mz * wj,
            s.f.adhesion_length * wj,
        ]
    }

    /// The same lines solved on `d` (counted).
    fn resolved(&mut self, d: &Discretization, samples: &[Sample]) -> Vec<Sample> {
        self.lines += samples.len();
        samples
            .iter()
            .map(|s| Sample {
                f: solve_line(&make_line(self.tire, self.slip, d, s.y), &mut NoObserver),
                ..*s
            })
            .collect()
    }

    /// The line at y on `d`, times `wj`, as a term of the sums (no adhesion length; the
    /// caller counts the line).
    fn term_at(&self, d: &Discretization, y: f64, wj: f64) -> [f64; 4] {
        let f = solve_line(&make_line(self.tire, self.slip, d, y), &mut NoObserver);
        [f.fx * wj, f.fy * wj, f.mz * wj, 0.0]
    }

    /// The Gauss lines `nodes` (integration variable, weight) on `d`, summed in mirrored
    /// pairs and counted.
    fn nodes_sum(&mut self, d: &Discretization, nodes: &[(f64, f64)]) -> [f64; 4] {
        self.lines += nodes.len();
        mirrored_sum(nodes, |&(v, w)| {
            let (y, jac) = self.map.y(v);
            self.term_at(d, y, w * jac)
        })
    }

    /// The lines companion (half the uniform panels, the split points kept, on
    /// `half_panels`) of the sums `sums` over `edges` and `samples` (the march companion's
    /// lines, solved on `half_panels`' steps).
    fn half_panel_sums(
        &mut self,
        half_panels: &Discretization,
        edges: &[f64],
        samples: &[Sample],
        sums: [f64; 4],
    ) -> [f64; 4] {
        let disc = self.disc;
        let map = &self.map;
        let [fx, fy, mz, adh] = sums;
        if disc.panels.is_multiple_of(2) {
            // Half the uniform panels: the fine edges without the uniform ones of odd index.
            // A panel the two share contributes the same to both: only the merged panels
            // are solved, against the fine panels they cover.
            let n = disc.nodes;
            let odd: Vec<f64> = uniform_edges(map, disc.panels)
                .into_iter()
                .skip(1)
                .step_by(2)
                .collect();
            let keep: Vec<usize> = (0..edges.len())
                .filter(|&i| !odd.contains(&edges[i]))
                .collect();
            let merged: Vec<(usize, usize)> = keep
                .windows(2)
                .filter(|k| k[1] > k[0] + 1)
                .map(|k| (k[0], k[1]))
                .collect();
            let mut diffs: Vec<[f64; 4]> = Vec::with_capacity(merged.len());
            for &(i, j) in &merged {
                let nodes = panel_nodes(&[edges[i], edges[j]], n);
                let mut d = self.nodes_sum(half_panels, &nodes);
                let covered = mirrored_sum(&samples[i * n..j * n], Self::term);
                for (dk, ck) in d.iter_mut().zip(covered) {
                    *dk -= ck;
                }
                diffs.push(d);
            }
            let d = mirrored_sum(&diffs, |d| *d);
            [fx + d[0], fy + d[1], mz + d[2], adh]
        } else {
            // Odd panels: the companion's uniform edges are not among the fine ones.
            let uniform = uniform_edges(map, disc.panels);
            let mut companion_edges: Vec<f64> = edges
                .iter()
                .copied()
                .filter(|e| !uniform.contains(e))
                .collect();
            companion_edges.extend(uniform_edges(map, half_panels.panels));
            sort_dedup(&mut companion_edges, map);
            let nodes = panel_nodes(&companion_edges, disc.nodes);
            self.nodes_sum(half_panels, &nodes)
        }
    }
}

fn marched_patch(tire: &Tire, slip: &Slip, disc: &Discretization) -> PatchSums {
    let mut mr = Marcher {
        tire,
        slip,
        disc,
        map: Map::new(tire),
        lines: 0,
    };
    let mut edges = uniform_edges(&mr.map, disc.panels);
    // 1. Leading-edge switches.
    let switches = mr.leading_switches();
    let mut splits = switches.len();
    edges.extend(switches);
    // 2. The spin centre λ = 0 at (x, y) = (σy/φ, −σx/φ): the line through it turns its
    // sliding direction by up to π there and the line force has a kink in y that no zone
    // change marks. Split there when the centre lies in the patch.
    if let Some(v) = spin_centre(tire, slip, &mr.map) {
        edges.push(v);
        splits += 1;
    }
    sort_dedup(&mut edges, &mr.map);
    let mut samples = mr.compute(&edges);
    // 3. Other zone-sequence changes between neighbouring lines.
    let new_edges = mr.jump_edges(&edges, &samples);
    if !new_edges.is_empty() {
        splits += new_edges.len();
        mr.split_panels(&mut edges, &mut samples, &new_edges);
    }
    // Sum the mirrored lines in pairs, from the outside in: a mirrored problem gives the
    // mirrored sums bit for bit, and a problem symmetric in y gives F_y = M_z^D = 0 exactly.
    let sums = mirrored_sum(&samples, Marcher::term);
    let [fx, fy, mz, adh] = sums;
    if !disc.estimate {
        return PatchSums {
            f: sums,
            lines: mr.lines,
            splits,
            ..PatchSums::default()
        };
    }
    // Error estimates, from the two companions (see `companions`): the same lines at half
    // the steps, and half the uniform panels (the split points kept) at those steps.
    let ((coarse, step_scale), (half_panels, line_scale)) = companions(disc);
    let coarse_samples = mr.resolved(&coarse, &samples);
    let same_lines = mirrored_sum(&coarse_samples, Marcher::term);
    let half_lines = mr.half_panel_sums(&half_panels, &edges, &coarse_samples, same_lines);
    let three = |a: [f64; 4]| [a[0], a[1], a[2]];
    let (err_steps, err_lines) = companion_errors(
        [fx, fy, mz],
        three(same_lines),
        three(half_lines),
        (step_scale, line_scale),
    );
    PatchSums {
        f: [fx, fy, mz, adh],
        lines: mr.lines,
        splits,
        err_steps,
        err_lines,
        err_round: 0.0,
    }
}

/// Σ term(item) summed in mirrored pairs (first with last, from the outside in), so that
/// mirrored items give mirrored sums bit for bit.
fn mirrored_sum<T>(items: &[T], term: impl Fn(&T) -> [f64; 4]) -> [f64; 4] {
    let mut acc = [0.0f64; 4];
    let n = items.len();
    for i in 0..n.div_ceil(2) {
        let a = term(&items[i]);
        let pair = if n - 1 - i == i {
            a
        } else {
            let b = term(&items[n - 1 - i]);
            [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
        };
        for (t, p) in acc.iter_mut().zip(pair) {
            *t += p;
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The early stop of the jump search against the search run to its floor (a tolerance of
    /// 1e-9 makes the allowance 1e-11·F_z, which no bracket above JUMP_TOL meets): each located
    /// jump moves the forces by at most JUMP_ERR·F_z (M_z^D by JUMP_ERR·F_z·a), and the
    /// search takes fewer lines.
    #[test]
    fn jump_search_stops_within_its_allowance() {
        let tire = Tire {
            shape: Shape::Ellipse,
            ..Tire::default()
        };
        let disc = Discretization {
            estimate: false,
            ..Discretization::default()
        };
        let floor = Discretization {
            tol: Some(1e-9),
            ..disc
        };
        let fz = tire.fz();
        let (mut lines, mut lines_floor, mut moved) = (0, 0, 0);
        for (i, phi) in [5.0f64, 3.33, -5.0, 3.0, 1.0].into_iter().enumerate() {
            for k in 0..8 {
                let t = f64::from(k) * 0.8 + i as f64;
                let s = if phi.abs() > 3.2 { 0.03 } else { 0.2 };
                let slip = Slip::new(s * t.cos(), s * t.sin(), phi);
                let a = marched_patch(&tire, &slip, &disc);
                let b = marched_patch(&tire, &slip, &floor);
                assert_eq!(a.splits, b.splits, "{slip:?}");
                let bound = a.splits as f64 * JUMP_ERR * fz;
                let df = (a.f[0] - b.f[0]).abs().max((a.f[1] - b.f[1]).abs());
                let dm = (a.f[2] - b.f[2]).abs();
                assert!(df <= bound, "{slip:?}: {df:e} N > {bound:e} N");
                assert!(dm <= bound * tire.a, "{slip:?}: {dm:e} N m");
                if df > 0.0 {
                    moved += 1;
                }
                lines += a.lines;
                lines_floor += b.lines;
            }
        }
        // The early stops happened (a split moved) and saved at least a tenth of the lines.
        assert!(moved >= 10, "only {moved} points moved");
        assert!(
            10 * lines <= 9 * lines_floor,
            "{lines} lines against {lines_floor} without the early stop"
        );
    }

    /// The allowance shrinks with the discretization's error: a reference keeps the search
    /// to its floor (within 1e-9·F_z of it on pure spin), a tolerance below 1e-5 tightens it.
    #[test]
    fn jump_error_follows_the_discretization() {
        let d = Discretization::default();
        assert_eq!(jump_error(&d), JUMP_ERR);
        let fine = d.refined(2);
        assert!((jump_error(&fine) - JUMP_ERR / 32.0).abs() < 1e-20);
        let coarse = Discretization {
            steps: 8,
            panels: 2,
            ..d
        };
        assert_eq!(jump_error(&coarse), JUMP_ERR);
        let tight = Discretization {
            tol: Some(1e-6),
            ..d
        };
        assert!((jump_error(&tight) - 1e-8).abs() < 1e-20);
        let tire = Tire {
            shape: Shape::Ellipse,
            ..Tire::default()
        };
        let reference = Discretization {
            estimate: false,
            ..d.refined(8)
        };
        let floor = Discretization {
            tol: Some(1e-9),
            ..reference
        };
        for phi in [5.0, -3.33] {
            let slip = Slip::new(0.01, 0.02, phi);
            let a = marched_patch(&tire, &slip, &reference);
            let b = marched_patch(&tire, &slip, &floor);
            let df = (a.f[0] - b.f[0]).abs().max((a.f[1] - b.f[1]).abs());
            assert!(df <= 1e-9 * tire.fz(), "{slip:?}: {df:e} N");
        }
    }

    #[test]
    fn jump_located_is_symmetric_and_needs_a_narrow_bracket() {
        let fa = [100.0, -50.0, 2.0];
        let fb = [90.0, -45.0, 1.0];
        // D = max(10, 5, 1/0.1) = 10.
        assert!(jump_located(fa, fb, 1e-3, 1e-2, 0.1, 1e-2));
        assert!(jump_located(fb, fa, 1e-3, 1e-2, 0.1, 1e-2));
        assert!(!jump_located(fa, fb, 2e-3, 1e-2, 0.1, 1e-2));
        // Wider than the cap: never, however small the jump.
        assert!(!jump_located(fa, fa, 2e-2, 1e-2, 0.1, 1e-2));
        // M_z^D counts over the half-length a: 1/0.01 = 100 > 10.
        assert!(!jump_located(fa, fb, 1e-3, 1e-2, 0.01, 1e-2));
    }
}
