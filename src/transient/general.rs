//! The general transient brush model (sect. 11.2): the bristle field e(x̂, ŷ, s) over the
//! whole patch with translational slip σ(s) and spin slip φ(s), each longitudinal line a
//! two-state system — adhesion (11.49) or sliding (11.50) — with e = 0 at the leading edge
//! (11.44), all lines coupled through the carcass by (11.51). Any patch shape, anisotropic
//! K = diag(kx, ky), μ0 ≥ μ1; the chapter calls it prohibitive and solves it only in special
//! cases (sect. 11.8.2 for one).
//!
//! **Grid.** Lines across the width at the steady solver's Gauss lines (uniform panels of
//! `Discretization::nodes` Gauss–Legendre lines, in y on the rectangle and in v with
//! y = b sin v on the rounded shapes); along each line nodes x̂_m = x̂0(ŷ) − m h,
//! m = 0 … M (M h ≤ 2x̂0 < (M + 1) h), and the step Δs = h = 2a/cells. The characteristics
//! run x̂ = x̂_start − (s − s_start), so that one step carries the bristle at node m − 1 to
//! node m exactly and a new bristle enters at the leading edge with e = 0 (11.44).
//!
//! **One step** s_n → s_n + h with the step's transient slip ρ (the unknown, constant over
//! the step as in the full-patch model) and σ, φ at the step's midpoint:
//! * adhesion (11.49): along the characteristic de/ds = −ε, ε = ρ − (x̂ j − ŷ i) φ; x̂ enters
//!   linearly, so the midpoint x̂_m − h/2 of the bristle's path integrates it exactly: the
//!   trial e* = e_{m−1} − h ε(x̂_{m−1} − h/2);
//! * sliding (11.50): K e = μ1 p u with u along the discrete sliding velocity
//!   −(Δe/h + ε) = (e* − e)/h: the implicit (backward Euler) return of e* onto the friction
//!   ellipse |K e| = μ1 p in the K metric. Isotropic K: the radial return
//!   e = μ1 p e*/(k |e*|). Anisotropic: e* = (μ1 p K⁻¹ + δ I) u with |u| = 1, one scalar
//!   equation for δ ≥ 0, convex and decreasing, solved by Newton from δ = 0 (the closest
//!   point is not the radial one when kx ≠ ky; this one keeps the stress along the sliding
//!   velocity, which is what (11.50) says);
//! * switching (the steady line marcher's state machine), both on the bristle's path
//!   within the step, located to second order: an adhering bristle starts to slide where
//!   |K e*| ≥ μ0 p (the static limit), at the point of its path where |K e| reaches μ0 p
//!   (linear interpolation), jumps there to μ1 p along itself (11.61) and slides on over the
//!   rest of the path (jumping at the node instead loses the stress direction's relaxation
//!   over that piece: an O(h) error in the whole sliding zone, first order in the cells,
//!   wherever the stress turns as it slides — spin, or anisotropic K); a line sliding from
//!   the leading edge starts, anisotropic, on the stable direction of its frozen equation
//!   (not along K ε: that error decays only like a power of the distance, order ≈ 1); a
//!   sliding one slides on while its sliding speed (11.68) at the node is positive, and
//!   otherwise adheres again where the speed, linear along the path, vanishes — so that its
//!   deflection is continuous in ρ as the re-adhesion point passes either end of the path;
//! * the carcass (11.51), W dq/ds = W(ρ − σ) with F = W q: F_patch(ρ) − F_n = h W(ρ − σ),
//!   one 2-vector equation, solved by Newton with the 2 × 2 Jacobian (from the nodes'
//!   derivatives — exact, or by central differences on the paths that break or re-adhere —
//!   and, with falling friction, the motion of the break points), with
//!   backtracking, and the chord iteration with the all-adhesion Jacobian as the fallback;
//!   the iterations are reported, and the steps whose balance missed its tolerance counted;
//! * falling friction (μ0 > μ1): the patch force jumps where a bristle passes the static
//!   limit and drops to μ1 p, so F_patch(ρ) is discontinuous and a step's balance may have no
//!   root (the stick-slip collapse of the adhesion zone within one step). The step resolves
//!   it as a cascade (`Balance::solve`): the bristles beyond the static limit at the step's
//!   starting ρ break; then the balance is solved with every other adhering bristle held
//!   (F_patch continuous), those that end beyond μ0 p break, and the balance is solved
//!   again, until none is beyond it — the static-to-kinetic jumps in sequence, each followed
//!   by the carcass's balance. A bristle that broke slides on the kinetic limit while its
//!   trial is beyond it (continuously in ρ), and the line integrals of a broken or kinetic
//!   node behind an adhering one are those that keep F_patch continuous in ρ.
//!
//! **Patch integrals** on each line: the trapezoid rule between adhering nodes; on sliding
//! pieces μ1 p times the linearly interpolated direction, by 3-point Gauss–Legendre (exact:
//! a polynomial of degree ≤ 4); the adhesion → sliding point located between two nodes by
//! linear interpolation of |K e| − μ0 p (the trial at the sliding node), as the full-patch
//! model does; the stress vanishes at the trailing edge (p = 0). In the full-patch model's
//! case (rectangle, φ = 0, one direction, μ0 = μ1) the discrete equations are that model's
//! (`full_patch.rs`), which the tests check.

use super::Input;

mod stepping;
use crate::analytic::mz_from_mzd;
use crate::error::{Error, Result};
use crate::math::quad::{GL3_W, GL3_X};
use crate::model::Tire;
use crate::schema::Column;
use crate::steady::field::{FieldPoint, ZoneState};
use crate::steady::Discretization;
#[cfg(feature = "gpu")]
pub(crate) use stepping::{
    check_grid, check_input, check_lengths, check_step_on, of_tire, output_of, plan_step,
};
pub use stepping::{GeneralBatch, GeneralOutput, GeneralState, MAX_CELLS_A_STEP};

/// Cells along the patch length 2a by default (Δs = 2a/200 = 0.75 mm for the data set).
pub const DEFAULT_CELLS: usize = super::full_patch::DEFAULT_CELLS;

/// Uniform panels across the width by default (of `Discretization::nodes` = 6 Gauss lines
/// each: 48 lines), twice the steady solver's: the transient cannot split its panels at
/// the jumps of the zone sequence across the width as the steady solver does, and twice the
/// lines keep the jumps' quadrature error under 2e-4·Fz on the tests' seeded cases.
pub const DEFAULT_PANELS: usize = 8;

/// The central-difference step of a breaking bristle's de/dρ, relative: ∛ε_mach (the
/// shader's `FD_R` in f64).
const FD_STEP: f64 = 6.0554544523933395e-6;

/// A kinetic bristle's step ([`Patch::kinetic_path`]): e (m), and de/dρ where it still
/// slides (`None` where it adheres again).
type KineticStep = ([f64; 2], Option<[[f64; 2]; 2]>);

/// Most Newton steps of a leading-edge sliding direction ([`Patch::leading_direction`]).
const LEADING_NEWTON: usize = 8;

/// Most Newton iterations of the carcass balance per step.
const MAX_NEWTON: u32 = 60;

/// The slip history of a general transient run: any of σx(s), σy(s), φ(s) (1/m); a missing
/// one is 0 throughout.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    /// σx(s).
    pub sx: Option<Input>,
    /// σy(s).
    pub sy: Option<Input>,
    /// φ(s), 1/m.
    pub phi: Option<Input>,
}

impl History {
    /// One input along `dir` (σx or σy), with the spin step `phi` (1/m) where given.
    pub fn along(dir: super::Direction, input: Input, phi: Option<f64>) -> History {
        let phi = phi.map(|v| Input::Step { sigma: v });
        match dir {
            super::Direction::X => History {
                sx: Some(input),
                sy: None,
                phi,
            },
            super::Direction::Y => History {
                sx: None,
                sy: Some(input),
                phi,
            },
        }
    }

    /// (σx, σy, φ) at s.
    pub fn at(&self, s: f64) -> [f64; 3] {
        let v = |i: &Option<Input>| i.as_ref().map_or(0.0, |i| i.at(s));
        [v(&self.sx), v(&self.sy), v(&self.phi)]
    }

    /// The inputs given, each checked ([`Input::validate`]).
    pub fn validate(&self) -> Result<()> {
        for i in [&self.sx, &self.sy, &self.phi].into_iter().flatten() {
            i.validate()?;
        }
        Ok(())
    }
}

/// How a batch of general-transient cases runs along s: over `distance` (m) on `cells`
/// cells along 2a, from `start`, with every case's field at the distances `snapshots` (m,
/// each at the nearest step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span<'a> {
    /// Rolling distance, m.
    pub distance: f64,
    /// Cells along the patch length 2a.
    pub cells: usize,
    /// The initial state.
    pub start: Start,
    /// Distances of the field snapshots, m.
    pub snapshots: &'a [f64],
    /// The memory the snapshots may keep, bytes ([`crate::limits`]).
    pub max_memory: f64,
}

impl Span<'static> {
    /// `distance` (m) on `cells` cells along 2a, from the undeformed tire, no snapshots.
    pub fn new(distance: f64, cells: usize) -> Span<'static> {
        Span {
            distance,
            cells,
            start: Start::Undeformed,
            snapshots: &[],
            max_memory: crate::limits::DEFAULT_MAX_MEMORY,
        }
    }
}

impl Span<'_> {
    /// The same span from `start`.
    pub fn from(self, start: Start) -> Self {
        Span { start, ..self }
    }

    /// The same span keeping the field at `snapshots` (m, each at the nearest step).
    pub fn with_snapshots(self, snapshots: &[f64]) -> Span<'_> {
        Span {
            distance: self.distance,
            cells: self.cells,
            start: self.start,
            snapshots,
            max_memory: self.max_memory,
        }
    }

    /// The same span with the snapshots' memory limited to `max_memory` (bytes).
    pub fn with_max_memory(self, max_memory: f64) -> Self {
        Span { max_memory, ..self }
    }
}

/// The initial state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Start {
    /// The undeformed tire: e = 0, q = 0 (the chapter's tests, sect. 11.8.4).
    #[default]
    Undeformed,
    /// The discrete steady state at the history's first value (σ(0), φ(0)): ρ = σ,
    /// q = W⁻¹ F (`--from-steady`).
    Steady,
}

/// The general transient's result, sampled at s = 0, h, 2h, …
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralTrace {
    /// Rolling distance, m.
    pub s: Vec<f64>,
    /// The input (σx, σy, φ) at each s (φ in 1/m).
    pub input: Vec<[f64; 3]>,
    /// Transient slip ρ (11.33) of the step that ended at s (at s = 0: the instantaneous
    /// balance of the starting state).
    pub rho: Vec<[f64; 2]>,
    /// Tangential force F = W q (11.13), N.
    pub f: Vec<[f64; 2]>,
    /// Vertical moment about the patch centre M_z^D (11.74), N·m.
    pub mz_d: Vec<f64>,
    /// Vertical moment about O, M_z (11.75) with the carcass deflection q, N·m.
    pub mz: Vec<f64>,
    /// Fraction of the patch area in adhesion, in [0, 1].
    pub adhesion_fraction: Vec<f64>,
    /// Newton iterations of the carcass balance at each step (0 at s = 0).
    pub iterations: Vec<u32>,
    /// Steps whose carcass balance ended above its tolerance (1e-11·F_z) within the Newton
    /// iterations (60 a round of the cascade): there the carcass is advanced with the ρ of
    /// smallest residual. With the cascade of falling friction every tested step balances.
    pub unbalanced_steps: usize,
    /// The largest residual of a step's balance at its end, N.
    pub worst_residual: f64,
    /// The field at the requested distances (each at the nearest step).
    pub snapshots: Vec<Snapshot>,
}

/// The columns of a general-transient row after the distance `s` (and, with a rolling
/// speed, the time `t`): the input, the transient slip, the forces and moments, the adhesion
/// fraction and the step's Newton iterations (the CSV of `transient --model general`, the
/// Python dict); [`GeneralTrace::row`] gives their values.
pub const GENERAL_COLUMNS: [Column; 11] = [
    Column::new(
        "sigma_x",
        "1",
        "longitudinal theoretical slip σx (11.23), the input",
    ),
    Column::new(
        "sigma_y",
        "1",
        "lateral theoretical slip σy (11.23), the input",
    ),
    Column::new("phi", "1/m", "spin slip φ (11.23), the input"),
    Column::new("rho_x", "1", "transient longitudinal slip ρx (11.33)"),
    Column::new("rho_y", "1", "transient lateral slip ρy (11.33)"),
    Column::new("fx", "N", "longitudinal force F_x = (W q)_x (11.13)"),
    Column::new("fy", "N", "lateral force F_y = (W q)_y (11.13)"),
    Column::new(
        "mz_d",
        "N·m",
        "vertical moment about the patch centre M_z^D (11.74)",
    ),
    Column::new("mz", "N·m", "vertical moment about O, M_z (11.75)"),
    Column::new(
        "adhesion_fraction",
        "1",
        "fraction of the patch area in adhesion",
    ),
    Column::new(
        "newton_iterations",
        "1",
        "Newton iterations of the carcass balance",
    ),
];

impl GeneralTrace {
    /// The values of row `k` in the order of [`GENERAL_COLUMNS`].
    pub fn row(&self, k: usize) -> [f64; 11] {
        let [sx, sy, phi] = self.input[k];
        [
            sx,
            sy,
            phi,
            self.rho[k][0],
            self.rho[k][1],
            self.f[k][0],
            self.f[k][1],
            self.mz_d[k],
            self.mz[k],
            self.adhesion_fraction[k],
            f64::from(self.iterations[k]),
        ]
    }
}

/// The bristle field at one distance.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Rolling distance, m (the step nearest the one asked for).
    pub s: f64,
    /// The nodes of every line: position, state, deflection and stress.
    pub points: Vec<FieldPoint>,
}

#[derive(Debug, Clone)]
struct Line {
    y: f64,
    x0: f64,
    /// Width weight (quadrature across the patch), m.
    wy: f64,
    /// Last node index M.
    m: usize,
    /// Trailing remainder 2x0 − M h, m.
    r: f64,
    /// Index of node 0 in the state arrays.
    at: usize,
}

/// The discretized patch of one tire.
#[derive(Debug, Clone)]
struct Patch {
    lines: Vec<Line>,
    nodes: usize,
    h: f64,
    k: [f64; 2],
    mu0: f64,
    mu1: f64,
    /// Falling friction (μ0 > μ1): a step's balance holds the adhering bristles' states and
    /// breaks those beyond the static limit in a cascade (see [`general`]).
    cascade: bool,
    p0: f64,
    w: [f64; 2],
    /// The pressure at each node, p(x_m, y), Pa (index l.at + m; the same at every step).
    p_node: Vec<f64>,
    /// τ = ∫ ds/p over the step that ends at each node (index l.at + m, m ≥ 1), m/Pa.
    dtau_node: Vec<f64>,
}

/// What one evaluation of a step gives: the patch integrals and the Jacobian of F.
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    f: [f64; 2],
    mz: f64,
    adhesion: f64,
    /// dF/dρ (row i, column j: dF_i/dρ_j), from the nodes, N.
    jac: [[f64; 2]; 2],
    /// Bristles held adhering beyond the static limit (`Static::Hold`).
    over: usize,
}

impl Sums {
    /// Adds a line's integrals (∫t_x, ∫t_y, ∫(x t_y − y t_x), adhesion length) with its
    /// width weight `wy`.
    fn add_line(&mut self, wy: f64, li: [f64; 4]) {
        self.f[0] += wy * li[0];
        self.f[1] += wy * li[1];
        self.mz += wy * li[2];
        self.adhesion += wy * li[3];
    }
}

/// The state of the field: e and the state of each node.
#[derive(Debug, Clone)]
struct Field {
    e: Vec<[f64; 2]>,
    sliding: Vec<bool>,
    /// The trial value e* of each node's last step (the transition's interpolation).
    trial: Vec<[f64; 2]>,
    /// Whether the bristle slid at the node before, in the field before the step (it slides
    /// on the kinetic limit; one that did not either adheres or broke in this step).
    kinetic: Vec<bool>,
    /// Whether the bristle is held adhering beyond the static limit |K e*| ≥ μ0 p (the
    /// cascade breaks it before the step ends).
    over: Vec<bool>,
}

impl Field {
    fn new(nodes: usize) -> Field {
        Field {
            e: vec![[0.0; 2]; nodes],
            sliding: vec![false; nodes],
            trial: vec![[0.0; 2]; nodes],
            kinetic: vec![false; nodes],
            over: vec![false; nodes],
        }
    }
}

/// The first `n` elements of `rest`, which keeps the others.
fn take_front<'a, T>(rest: &mut &'a mut [T], n: usize) -> &'a mut [T] {
    let (head, tail) = std::mem::take(rest).split_at_mut(n);
    *rest = tail;
    head
}

/// One line's part of a [`Field`] and of the break flags (its nodes 0 … M), for marching
/// the lines in parallel.
struct LineSlices<'a> {
    e: &'a mut [[f64; 2]],
    sliding: &'a mut [bool],
    trial: &'a mut [[f64; 2]],
    kinetic: &'a mut [bool],
    over: &'a mut [bool],
    broke: &'a mut [bool],
}

impl LineSlices<'_> {
    fn view(&self) -> LineView<'_> {
        LineView {
            e: self.e,
            sliding: self.sliding,
            trial: self.trial,
            kinetic: self.kinetic,
        }
    }
}

/// One line's part of a [`Field`] to read (its nodes 0 … M, indexed along the line).
#[derive(Clone, Copy)]
struct LineView<'a> {
    e: &'a [[f64; 2]],
    sliding: &'a [bool],
    trial: &'a [[f64; 2]],
    kinetic: &'a [bool],
}

impl Field {
    /// The view of line `l`.
    fn line(&self, l: &Line) -> LineView<'_> {
        let r = l.at..=l.at + l.m;
        LineView {
            e: &self.e[r.clone()],
            sliding: &self.sliding[r.clone()],
            trial: &self.trial[r.clone()],
            kinetic: &self.kinetic[r],
        }
    }
}

/// How a bristle that adhered at the node before treats the static limit μ0 p.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Static {
    /// It breaks where |K e*| ≥ μ0 p: the steady march, and every step where μ0 = μ1
    /// (then the patch force is continuous in ρ).
    Break,
    /// It adheres whatever its trial, and is flagged `over` beyond μ0 p: a step's balance
    /// with falling friction, the bristle's state held (so that the patch force is
    /// continuous in ρ) until the cascade breaks it.
    Hold,
    /// It broke in this step's cascade: it slides while |K e*| > μ1 p (continuously in ρ).
    Broke,
}

impl Patch {
    /// The lines of `tire`'s patch on the lines of `disc` and `cells` cells, and their nodes
    /// in all (what sizes a run, without the nodes' own values).
    fn lines(tire: &Tire, disc: &Discretization, cells: usize) -> (Vec<Line>, usize) {
        let h = 2.0 * tire.a / cells as f64;
        let mut lines = Vec::new();
        let mut at = 0;
        for (y, wy) in crate::steady::patch::width_lines(tire, disc.panels, disc.nodes) {
            let x0 = tire.shape.x0(tire.a, tire.b, y);
            let m = ((2.0 * x0 / h) * (1.0 + 1e-12)).floor() as usize;
            let r = (2.0 * x0 - m as f64 * h).max(0.0);
            lines.push(Line {
                y,
                x0,
                wy,
                m,
                r,
                at,
            });
            at += m + 1;
        }
        (lines, at)
    }

    fn new(tire: &Tire, disc: &Discretization, cells: usize) -> Patch {
        let h = 2.0 * tire.a / cells as f64;
        let (lines, at) = Patch::lines(tire, disc, cells);
        let mut patch = Patch {
            lines,
            nodes: at,
            h,
            k: [tire.kx, tire.ky],
            mu0: tire.mu0,
            mu1: tire.mu1(),
            cascade: tire.mu0 > tire.mu1(),
            p0: tire.p0,
            w: [tire.wx, tire.wy],
            p_node: Vec::with_capacity(at),
            dtau_node: Vec::with_capacity(at),
        };
        // What every step needs at a node and never changes, computed once.
        for l in &patch.lines {
            for m in 0..=l.m {
                let p = patch.p(l, patch.x(l, m));
                let dt = if m == 0 { 0.0 } else { patch.dtau(l, m) };
                patch.p_node.push(p);
                patch.dtau_node.push(dt);
            }
        }
        patch
    }

    fn x(&self, l: &Line, m: usize) -> f64 {
        l.x0 - m as f64 * self.h
    }

    fn p(&self, l: &Line, x: f64) -> f64 {
        let r = x / l.x0;
        (self.p0 * (1.0 - r * r)).max(0.0)
    }

    /// p_s = dp/ds = −dp/dx at x on line `l` (the parabolic pressure), Pa/m.
    fn ps(&self, l: &Line, x: f64) -> f64 {
        2.0 * self.p0 * x / (l.x0 * l.x0)
    }

    fn norm_k(&self, e: [f64; 2]) -> f64 {
        norm2(self.k[0] * e[0], self.k[1] * e[1])
    }

    /// The sliding return of the trial `t` onto |K e| = c (c > 0, |K t| > c): e and de/de*.
    fn project(&self, t: [f64; 2], c: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        let [kx, ky] = self.k;
        if kx == ky {
            let n = norm2(t[0], t[1]);
            let s = c / (kx * n);
            let u = [t[0] / n, t[1] / n];
            let d = [
                [s * (1.0 - u[0] * u[0]), -s * u[0] * u[1]],
                [-s * u[0] * u[1], s * (1.0 - u[1] * u[1])],
            ];
            return ([s * t[0], s * t[1]], d);
        }
        let a0 = [c / kx, c / ky];
        let delta = return_delta(t, a0).0;
        let q = [a0[0] + delta, a0[1] + delta];
        let u = [t[0] / q[0], t[1] / q[1]];
        let e = [a0[0] * u[0], a0[1] * u[1]];
        // de = c K⁻¹ A⁻¹ [I − u (A⁻¹u)ᵀ / (uᵀA⁻¹u)] de*, A = diag(q).
        let ai = [u[0] / q[0], u[1] / q[1]];
        let den = u[0] * ai[0] + u[1] * ai[1];
        let mut d = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                let id = if i == j { 1.0 } else { 0.0 };
                d[i][j] = a0[i] / q[i] * (id - u[i] * ai[j] / den);
            }
        }
        (e, d)
    }

    /// One node's step: from the bristle `from` (state `was_sliding`) at node m − 1 to node
    /// m of line `l`, with ε's slip `rho` and spin `phi`: (e, sliding, trial, de/dρ).
    /// `stat`: how a bristle that adhered treats the static limit (`over` is set where a
    /// held one is beyond it).
    #[allow(clippy::type_complexity, reason = "one node's five results")]
    #[allow(
        clippy::too_many_arguments,
        reason = "the node, its bristle and the slip"
    )]
    fn node(
        &self,
        l: &Line,
        m: usize,
        from: [f64; 2],
        was_sliding: bool,
        stat: Static,
        rho: [f64; 2],
        phi: f64,
    ) -> ([f64; 2], bool, [f64; 2], [[f64; 2]; 2], bool) {
        let h = self.h;
        let xm = self.x(l, m - 1) - 0.5 * h;
        let eps = [rho[0] + l.y * phi, rho[1] - xm * phi];
        let t = [from[0] - h * eps[0], from[1] - h * eps[1]];
        let p = self.p_node[l.at + m];
        let nk = self.norm_k(t);
        if was_sliding {
            if let Some((e, sl, d)) = self.kinetic(l, m, from, (eps, phi)) {
                return (e, sl, t, d, false);
            }
        }
        let slide = match (was_sliding, stat) {
            (true, _) | (false, Static::Broke) => nk > self.mu1 * p,
            (false, Static::Break) => nk >= self.mu0 * p && nk > 0.0,
            (false, Static::Hold) => false,
        };
        if !slide {
            let over = stat == Static::Hold && !was_sliding && nk >= self.mu0 * p && nk > 0.0;
            return (t, false, t, [[-h, 0.0], [0.0, -h]], over);
        }
        let (e, d) = self.slide(l, m, from, was_sliding, t, nk, (eps, phi));
        (e, true, t, d, false)
    }

    /// A sliding node's deflection and de/dρ (see [`Patch::node`]). `eps` is ε at the step's
    /// midpoint, `phi` the spin (ε varies along the path as −x̂ φ in y).
    ///
    /// A bristle that adhered at node m − 1 breaks on its way: at the point x_s of its path
    /// where |K e| reaches μ0 p (linear interpolation of |K e| − μ0 p between the bristle at
    /// node m − 1 and its trial: second order), its deflection there e_s = e_{m−1} − θh ε
    /// (exact, ε at the partial path's midpoint) jumps along itself onto the kinetic limit
    /// (11.61), and slides on from x_s to node m by the sliding update over the rest of the
    /// path. (Jumping at node m instead would lose the direction's relaxation over x_s → x_m,
    /// an O(h) error in the whole sliding zone behind — first order in the cells — wherever
    /// the stress turns as it slides: spin or anisotropic K with μ0 > μ1.)
    #[allow(
        clippy::too_many_arguments,
        reason = "the node, its bristle and its trial"
    )]
    fn slide(
        &self,
        l: &Line,
        m: usize,
        from: [f64; 2],
        was_sliding: bool,
        t: [f64; 2],
        nk: f64,
        (eps, phi): ([f64; 2], f64),
    ) -> ([f64; 2], [[f64; 2]; 2]) {
        let h = self.h;
        let p = self.p_node[l.at + m];
        let c = self.mu1 * p;
        if c <= 0.0 {
            return ([0.0; 2], [[0.0; 2]; 2]);
        }
        if !was_sliding {
            if let Some(e) = self.break_on_path(l, m, from, (eps, phi), c) {
                // The path's break point, jump and relaxation all move with ρ.
                let d = central_difference(eps, [[0.0; 2]; 2], |ej| {
                    self.break_on_path(l, m, from, (ej, phi), c)
                });
                return (e, d);
            }
            // The jump along the trial at node m, e → (μ1 p/|K e*|) e* (11.61).
            let s = c / nk;
            let kt = [self.k[0] * t[0], self.k[1] * t[1]];
            // d(s e*)/de* = s (I − e* (Kᵀ K e*)ᵀ / |K e*|²).
            let g = [self.k[0] * kt[0] / (nk * nk), self.k[1] * kt[1] / (nk * nk)];
            let d = [
                [s * (1.0 - t[0] * g[0]), -s * t[0] * g[1]],
                [-s * t[1] * g[0], s * (1.0 - t[1] * g[1])],
            ];
            return ([s * t[0], s * t[1]], d.map(|r| r.map(|v| -h * v)));
        }
        // A sliding bristle whose update has no direction ([`Patch::kinetic`] gave none):
        // the implicit return onto the kinetic limit.
        let (e, d) = self.project(t, c);
        (e, d.map(|r| r.map(|v| -h * v)))
    }

    /// A bristle that slid at node m − 1 (see [`Patch::kinetic_path`]): (e, whether it
    /// still slides, de/dρ); `None` where the sliding update has no direction (the node
    /// rule then decides: it slides while |K e*| > μ1 p).
    #[allow(clippy::type_complexity, reason = "a node's state and derivative")]
    fn kinetic(
        &self,
        l: &Line,
        m: usize,
        from: [f64; 2],
        (eps, phi): ([f64; 2], f64),
    ) -> Option<([f64; 2], bool, [[f64; 2]; 2])> {
        let (e, sliding) = self.kinetic_path(l, m, from, (eps, phi))?;
        if let Some(d) = sliding {
            return Some((e, true, d));
        }
        // The re-adhesion point moves with ρ (the adhering derivative where a perturbed path
        // slides on).
        let h = self.h;
        let d = central_difference(eps, [[-h, 0.0], [0.0, -h]], |ej| {
            match self.kinetic_path(l, m, from, (ej, phi)) {
                Some((a, None)) => Some(a),
                _ => None,
            }
        });
        Some((e, false, d))
    }

    /// The sliding speed of a bristle on the kinetic limit, e = μ1 p K⁻¹u:
    /// v = −(ε·u + μ1 p_s uᵀK⁻¹u + μ1 f(θ) uᵀK⁻¹u⊥) (the sliding velocity −(e_s + ε) along
    /// u, f = dθ/dτ of [`Patch::theta_rate`]; isotropic −(ε·u + μ1 p_s/k)), m/m; `None` where
    /// e = 0.
    fn speed(&self, e: [f64; 2], eps: [f64; 2], ps: f64) -> Option<f64> {
        let [kx, ky] = self.k;
        let ke = [kx * e[0], ky * e[1]];
        let n = norm2(ke[0], ke[1]);
        if n.is_nan() || n <= 0.0 {
            return None;
        }
        let u = [ke[0] / n, ke[1] / n];
        if kx == ky {
            return Some(-(eps[0] * u[0] + eps[1] * u[1] + self.mu1 * ps / kx));
        }
        let up = [-u[1], u[0]];
        let kuu = u[0] * u[0] / kx + u[1] * u[1] / ky;
        let kup = u[0] * up[0] / kx + u[1] * up[1] / ky;
        let f = self.theta_rate(ke[1].atan2(ke[0]), eps, ps).0;
        Some(-(eps[0] * u[0] + eps[1] * u[1] + self.mu1 * (ps * kuu + f * kup)))
    }

    /// The step of a bristle that slid at node m − 1: it slides on the kinetic limit along
    /// its path (the sliding update) while its sliding speed ([`Patch::speed`]) stays
    /// positive; where the speed at node m is not, it adheres again (11.68) at the point
    /// x_r of its path where the speed, linear between the path's ends, vanishes: slides
    /// from x_{m−1} to x_r, then adheres, e = e(x_r) − (x_r − x_m) ε. (The deflection is
    /// continuous in ρ as the re-adhesion point passes either end — the balance then has a
    /// root — and x_r is placed to second order.) (e, whether it still slides); `None`
    /// where the sliding update has no direction.
    fn kinetic_path(
        &self,
        l: &Line,
        m: usize,
        from: [f64; 2],
        (eps, phi): ([f64; 2], f64),
    ) -> Option<KineticStep> {
        let h = self.h;
        let p = self.p_node[l.at + m];
        let c = self.mu1 * p;
        if c <= 0.0 {
            return None;
        }
        let (xa, xb) = (self.x(l, m - 1), self.x(l, m));
        let xm = xa - 0.5 * h;
        let eps_at = |x: f64| eps_along(eps, phi, xm, x);
        let iso = self.k[0] == self.k[1];
        // The whole path sliding: the sliding update (isotropic: with its de/dρ).
        let dtau = self.dtau_node[l.at + m];
        let (e, d_iso) = if iso {
            let (e, d) = self.relax(from, eps, dtau, c)?;
            (e, Some(d))
        } else {
            (self.relax_general(l, from, eps, (xm, dtau), c)?, None)
        };
        let vb = self.speed(e, eps_at(xb), self.ps(l, xb))?;
        if vb > 0.0 {
            let d = d_iso.unwrap_or_else(|| {
                // The implicit return's derivative stands in for the update's (the carcass
                // Newton then converges linearly, in a few more iterations).
                let t = [from[0] - h * eps[0], from[1] - h * eps[1]];
                self.project(t, c).1.map(|r| r.map(|v| -h * v))
            });
            return Some((e, Some(d)));
        }
        let va = self.speed(from, eps_at(xa), self.ps(l, xa))?;
        let th = if va > 0.0 {
            (va / (va - vb)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let xr = xa - th * h;
        let er = if th > 0.0 {
            let (mid, dt) = (0.5 * (xa + xr), self.tau_between(l, xa, xr));
            let cr = self.mu1 * self.p(l, xr);
            if iso {
                self.relax(from, eps_at(mid), dt, cr)?.0
            } else {
                self.relax_general(l, from, eps_at(mid), (mid, dt), cr)?
            }
        } else {
            from
        };
        let ea = eps_at(0.5 * (xr + xb));
        Some(([er[0] - (xr - xb) * ea[0], er[1] - (xr - xb) * ea[1]], None))
    }

    /// τ = ∫ ds/p from x1 to x2 < x1 on line `l` (exact: (x0/p0) artanh), m/Pa.
    fn tau_between(&self, l: &Line, x1: f64, x2: f64) -> f64 {
        let at = |x: f64| (x / l.x0).clamp(-1.0 + 1e-15, 1.0 - 1e-15).atanh();
        l.x0 / self.p0 * (at(x1) - at(x2))
    }

    /// The deflection at node m of a bristle that adhered at node m − 1 and breaks on its
    /// way (see [`Patch::slide`]); `None` where its deflection at the break is 0.
    fn break_on_path(
        &self,
        l: &Line,
        m: usize,
        from: [f64; 2],
        (eps, phi): ([f64; 2], f64),
        c: f64,
    ) -> Option<[f64; 2]> {
        let h = self.h;
        let (xa, xb) = (self.x(l, m - 1), self.x(l, m));
        let xm = xa - 0.5 * h;
        let eps_at = |x: f64| eps_along(eps, phi, xm, x);
        let ga = self.norm_k(from) - self.mu0 * self.p_node[l.at + m - 1];
        let e1 = eps_at(xm);
        let t = [from[0] - h * e1[0], from[1] - h * e1[1]];
        let gb = self.norm_k(t) - self.mu0 * self.p_node[l.at + m];
        let th = if gb > ga {
            (ga / (ga - gb)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let xs = xa - th * h;
        let es = eps_at(xa - 0.5 * th * h);
        let e_s = [from[0] - th * h * es[0], from[1] - th * h * es[1]];
        let ns = self.norm_k(e_s);
        if ns.is_nan() || ns <= 0.0 {
            // Sliding from the leading edge (e = 0 there): the direction sits on the stable
            // equilibrium of its frozen equation, where it started at τ = −∞ (anisotropic;
            // the isotropic one, −ε, is the trial's).
            let th = self.leading_direction(e1, self.ps(l, xm))?;
            let (sn, cs) = th.sin_cos();
            return Some([c * cs / self.k[0], c * sn / self.k[1]]);
        }
        let j = self.mu1 * self.p(l, xs) / ns;
        let e_j = [j * e_s[0], j * e_s[1]];
        if th >= 1.0 {
            return Some(e_j);
        }
        let dtau = self.tau_between(l, xs, xb);
        let x2 = 0.5 * (xs + xb);
        let e2 = eps_at(x2);
        if self.k[0] == self.k[1] {
            self.relax(e_j, e2, dtau, c).map(|r| r.0)
        } else {
            self.relax_general(l, e_j, e2, (x2, dtau), c)
        }
    }

    /// τ = ∫ ds/p over the step from node m − 1 to node m of line `l` (exact for the
    /// parabolic pressure: (x0/p0) [artanh(x/x0)] between the nodes), m/Pa.
    fn dtau(&self, l: &Line, m: usize) -> f64 {
        self.tau_between(l, self.x(l, m - 1), self.x(l, m))
    }

    /// A sliding bristle's step on the isotropic tire, exact for ε frozen at the step's
    /// midpoint (the steady line marcher's update): the stress direction θ relaxes towards
    /// −ε, dψ/dτ = −(k|ε|/μ1) sin ψ with ψ = θ − θ_ε − π and τ = ∫ ds/p (exact for the
    /// parabolic pressure: (x0/p0) artanh), so tan(ψ/2) ← tan(ψ/2) exp(−k|ε|Δτ/μ1); then
    /// e = (μ1 p/k) u(θ). Returns e and de/dρ; `None` where ε or the old deflection is 0.
    fn relax(
        &self,
        from: [f64; 2],
        eps: [f64; 2],
        dtau: f64,
        c: f64,
    ) -> Option<([f64; 2], [[f64; 2]; 2])> {
        let k = self.k[0];
        let ne = norm2(eps[0], eps[1]);
        if !(ne > 0.0 && norm2(from[0], from[1]) > 0.0) {
            return None;
        }
        // In unit vectors, without trigonometry: b = −ε/|ε| (the direction θ relaxes to) and
        // a = from/|from|; ψ0 is the angle from b to a, tan(ψ0/2) = sin ψ0 / (1 + cos ψ0)
        // (or (1 − cos ψ0)/sin ψ0 near ψ0 = ±π, the unstable direction along +ε), and the
        // relaxed direction is b turned by ψ, cos ψ = (1 − t²)/(1 + t²), sin ψ = 2t/(1 + t²)
        // with t = tan(ψ0/2) exp(−k|ε|Δτ/μ1).
        let b = [-eps[0] / ne, -eps[1] / ne];
        let na = norm2(from[0], from[1]);
        let a = [from[0] / na, from[1] / na];
        let (cos0, sin0) = (b[0] * a[0] + b[1] * a[1], b[0] * a[1] - b[1] * a[0]);
        let cc = k * ne / self.mu1;
        let e_ = (-cc * dtau).exp();
        let tt = if cos0 > -0.5 {
            sin0 / (1.0 + cos0)
        } else if sin0 != 0.0 {
            (1.0 - cos0) / sin0
        } else {
            // Exactly along +ε: tan(±π/2), as the angle form gave it.
            (0.5 * std::f64::consts::PI).tan()
        };
        let t = tt * e_;
        let (cps, sps) = ((1.0 - t * t) / (1.0 + t * t), 2.0 * t / (1.0 + t * t));
        let (cs, sn) = (b[0] * cps - b[1] * sps, b[0] * sps + b[1] * cps);
        let lim = c / k;
        let e = [lim * cs, lim * sn];
        // dθ/dε = dθ_ε/dε (1 − dψ/dψ0) + dψ/dc · dc/dε.
        let den = 1.0 + tt * tt * e_ * e_;
        let dpsi_dpsi0 = e_ * (1.0 + tt * tt) / den;
        let dpsi_dc = -2.0 * tt * dtau * e_ / den;
        let dte = [-eps[1] / (ne * ne), eps[0] / (ne * ne)];
        let dc = [k / self.mu1 * eps[0] / ne, k / self.mu1 * eps[1] / ne];
        let dth = [0, 1].map(|j| dte[j] * (1.0 - dpsi_dpsi0) + dpsi_dc * dc[j]);
        let perp = [-lim * sn, lim * cs];
        Some((
            e,
            [
                [perp[0] * dth[0], perp[0] * dth[1]],
                [perp[1] * dth[0], perp[1] * dth[1]],
            ],
        ))
    }

    /// The anisotropic sliding's rate of the stress direction, f(θ) = dθ/dτ =
    /// −(u⊥·ε + μ1 p_s u⊥ᵀK⁻¹u)/(μ1 u⊥ᵀK⁻¹u⊥), and f'(θ) exactly (u' = u⊥, u⊥' = −u):
    /// with f = −N/D, N' = −u·ε + μ1 p_s (u⊥ᵀK⁻¹u⊥ − uᵀK⁻¹u) and D' = −2 μ1 uᵀK⁻¹u⊥.
    fn theta_rate(&self, th: f64, eps: [f64; 2], ps: f64) -> (f64, f64) {
        let [kx, ky] = self.k;
        let mu1 = self.mu1;
        let (sn, cs) = th.sin_cos();
        let (u, up) = ([cs, sn], [-sn, cs]);
        let kuu = u[0] * u[0] / kx + u[1] * u[1] / ky;
        let kpp = up[0] * up[0] / kx + up[1] * up[1] / ky;
        let kup = u[0] * up[0] / kx + u[1] * up[1] / ky;
        let num = up[0] * eps[0] + up[1] * eps[1] + mu1 * ps * kup;
        let dnum = -(u[0] * eps[0] + u[1] * eps[1]) + mu1 * ps * (kpp - kuu);
        let (den, dden) = (mu1 * kpp, -2.0 * mu1 * kup);
        (-num / den, -(dnum * den - num * dden) / (den * den))
    }

    /// The anisotropic stress direction of a bristle that slides from the leading edge: the
    /// stable root θ* of f(θ) = 0 ([`Patch::theta_rate`], f'(θ*) < 0) with ε and p_s frozen,
    /// by Newton from the stress of the trial's direction K(−ε) (at most [`LEADING_NEWTON`]
    /// steps, which the GPU kernel unrolls); `None` on the isotropic tire, where ε = 0, or
    /// where Newton leaves the stable branch or does not converge.
    fn leading_direction(&self, eps: [f64; 2], ps: f64) -> Option<f64> {
        if self.k[0] == self.k[1] || norm2(eps[0], eps[1]) <= 0.0 {
            return None;
        }
        let mut th = (-self.k[1] * eps[1]).atan2(-self.k[0] * eps[0]);
        for _ in 0..LEADING_NEWTON {
            let (f, j) = self.theta_rate(th, eps, ps);
            if j.is_nan() || j >= 0.0 {
                return None;
            }
            let d = (-f / j).clamp(-0.5, 0.5);
            th += d;
            if d.abs() <= 1e-14 {
                return Some(th);
            }
        }
        None
    }

    /// A sliding bristle's step on the anisotropic tire: the stress direction θ obeys, in
    /// τ = ∫ ds/p, dθ/dτ = f(θ) = −(u⊥·ε + μ1 p_s u⊥ᵀK⁻¹u)/(μ1 u⊥ᵀK⁻¹u⊥) (from
    /// e = μ1 p K⁻¹u with the sliding velocity −(e_s + ε) along u; p_s = dp/ds), with ε and
    /// p_s frozen at the midpoint `xm` of the path (over `dtau`); one exponential Rosenbrock–Euler step
    /// θ ← θ + Δτ φ1(J Δτ) f(θ), J = f'(θ) (second order; at a large J Δτ it lands on the
    /// stable direction, like the isotropic update); then e = μ1 p K⁻¹u(θ). `None` where
    /// the old deflection is 0.
    fn relax_general(
        &self,
        l: &Line,
        from: [f64; 2],
        eps: [f64; 2],
        (xm, dtau): (f64, f64),
        c: f64,
    ) -> Option<[f64; 2]> {
        let [kx, ky] = self.k;
        let ke = [kx * from[0], ky * from[1]];
        if norm2(ke[0], ke[1]) <= 0.0 {
            return None;
        }
        let ps = self.ps(l, xm);
        let th0 = ke[1].atan2(ke[0]);
        let (f0, jac) = self.theta_rate(th0, eps, ps);
        let z = jac * dtau;
        let phi1 = if z.abs() < 1e-8 {
            1.0 + 0.5 * z
        } else if z < -700.0 {
            -1.0 / z
        } else {
            z.exp_m1() / z
        };
        let th = th0 + dtau * phi1 * f0;
        if !th.is_finite() {
            return None;
        }
        let (sn, cs) = th.sin_cos();
        Some([c * cs / kx, c * sn / ky])
    }

    /// The direction of the stress at a sliding node (from its trial where the stress is 0).
    fn direction(&self, e: [f64; 2], trial: [f64; 2]) -> [f64; 2] {
        let te = [self.k[0] * e[0], self.k[1] * e[1]];
        let n = norm2(te[0], te[1]);
        if n > 0.0 {
            return [te[0] / n, te[1] / n];
        }
        let tt = [self.k[0] * trial[0], self.k[1] * trial[1]];
        let n = norm2(tt[0], tt[1]);
        if n > 0.0 {
            [tt[0] / n, tt[1] / n]
        } else {
            [0.0; 2]
        }
    }

    /// ∫ over [xl, xr] of μ1 p(x) u(x) (u linear from `ur` at xr to `ul` at xl), and of its
    /// moment x t_y − y t_x: 3-point Gauss–Legendre, exact for these polynomials.
    fn sliding_piece(&self, l: &Line, xl: f64, xr: f64, ul: [f64; 2], ur: [f64; 2]) -> [f64; 3] {
        let (mid, half) = (0.5 * (xl + xr), 0.5 * (xr - xl));
        let mut acc = [0.0; 3];
        for (&g, &w) in GL3_X.iter().zip(&GL3_W) {
            let x = mid + half * g;
            let th = if xr > xl { (xr - x) / (xr - xl) } else { 0.0 };
            let u = [
                (1.0 - th) * ur[0] + th * ul[0],
                (1.0 - th) * ur[1] + th * ul[1],
            ];
            let s = self.mu1 * self.p(l, x) * w * half;
            acc[0] += s * u[0];
            acc[1] += s * u[1];
            acc[2] += s * (x * u[1] - l.y * u[0]);
        }
        acc
    }

    /// The integrals of one line's nodes (states, deflections, trials): ∫ t_x, ∫ t_y,
    /// ∫ (x t_y − y t_x), adhesion length.
    ///
    /// Also dF/dρ of the line's break points (where the static limit is crossed between an
    /// adhering node and one that broke in this step), with falling friction: the stress
    /// jumps there from μ0 p to μ1 p, so that the point's motion moves the force by the jump
    /// (the nodes' own derivatives, in [`Patch::step`], do not see it).
    fn line_integrals(&self, l: &Line, f: LineView<'_>) -> ([f64; 4], [[f64; 2]; 2]) {
        let h = self.h;
        let mut jac = [[0.0; 2]; 2];
        // The view's index is the node's along the line.
        let n = |m: usize| m;
        let t = |m: usize| {
            let e = f.e[n(m)];
            [self.k[0] * e[0], self.k[1] * e[1]]
        };
        let moment = |x: f64, t: [f64; 2]| x * t[1] - l.y * t[0];
        let mut acc = [0.0; 4];
        let add = |acc: &mut [f64; 4], v: [f64; 3]| {
            acc[0] += v[0];
            acc[1] += v[1];
            acc[2] += v[2];
        };
        let trap = |xa: f64, ta: [f64; 2], xb: f64, tb: [f64; 2]| {
            let d = 0.5 * (xa - xb);
            [
                d * (ta[0] + tb[0]),
                d * (ta[1] + tb[1]),
                d * (moment(xa, ta) + moment(xb, tb)),
            ]
        };
        let dir = |m: usize| self.direction(f.e[n(m)], f.trial[n(m)]);
        for m in 0..l.m {
            let (xa, xb) = (self.x(l, m), self.x(l, m + 1));
            match (f.sliding[n(m)], f.sliding[n(m + 1)]) {
                (false, false) => {
                    add(&mut acc, trap(xa, t(m), xb, t(m + 1)));
                    acc[3] += h;
                }
                (true, true) => add(&mut acc, self.sliding_piece(l, xb, xa, dir(m + 1), dir(m))),
                // Re-adhesion; and with falling friction a bristle that slid before behind one
                // that adheres (the adhesion zone's end moving forward): the stresses of the
                // two nodes (continuous where the sliding one adheres again).
                (true, false) | (false, true)
                    if f.sliding[n(m)] || (self.cascade && f.kinetic[n(m + 1)]) =>
                {
                    add(&mut acc, trap(xa, t(m), xb, t(m + 1)));
                    acc[3] += 0.5 * h;
                }
                (false, true)
                    if self.cascade
                        && self.norm_k(f.trial[n(m + 1)]) < self.mu0 * self.p(l, xb) =>
                {
                    // A bristle that broke in this step's cascade, its trial now below the
                    // static limit (an iterate of the balance): the trial's stress, which is
                    // the adhering stress where it adheres again and μ0 p where the crossing
                    // below takes over, so that the patch force is continuous in ρ.
                    let tr = f.trial[n(m + 1)];
                    add(
                        &mut acc,
                        trap(xa, t(m), xb, [self.k[0] * tr[0], self.k[1] * tr[1]]),
                    );
                    acc[3] += h;
                }
                _ => {
                    // (false, true): adhesion → sliding inside the interval, where |K e|
                    // reaches μ0 p ((true, false) is the re-adhesion above).
                    let ga = self.norm_k(f.e[n(m)]) - self.mu0 * self.p(l, xa);
                    let gb = self.norm_k(f.trial[n(m + 1)]) - self.mu0 * self.p(l, xb);
                    let th = if gb - ga > 0.0 {
                        (-ga / (gb - ga)).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let xs = xa + th * (xb - xa);
                    let u = self.direction(f.trial[n(m + 1)], f.trial[n(m + 1)]);
                    let ps = self.mu0 * self.p(l, xs);
                    add(&mut acc, trap(xa, t(m), xs, [ps * u[0], ps * u[1]]));
                    acc[3] += xa - xs;
                    add(&mut acc, self.sliding_piece(l, xb, xs, dir(m + 1), u));
                    if self.cascade && th > 0.0 && th < 1.0 {
                        let (ea, tb) = (f.e[n(m)], f.trial[n(m + 1)]);
                        let d = self.break_point_jacobian(l, ea, tb, [ga, gb], [xa, xb, xs], u);
                        jac = [0, 1].map(|i| [0, 1].map(|j| jac[i][j] + d[i][j]));
                    }
                }
            }
        }
        // The trailing piece [−x0, x_M], where p and the stress vanish.
        let xm = self.x(l, l.m);
        if l.r > 0.0 {
            if f.sliding[n(l.m)] {
                let u = dir(l.m);
                add(&mut acc, self.sliding_piece(l, -l.x0, xm, u, u));
            } else {
                add(&mut acc, trap(xm, t(l.m), -l.x0, [0.0; 2]));
                acc[3] += l.r;
            }
        }
        (acc, jac)
    }

    /// d(force of the interval)/dρ through its break point x_s = x_a + θ (x_b − x_a),
    /// θ = −g_a/(g_b − g_a) with g = |K e| − μ0 p at the adhering node `ea` (x_a) and at the
    /// broken node's trial `tb` (x_b), both −h dρ in ρ: the interval's force
    /// ½ (x_a − x_s)(t_a + μ0 p(x_s) u) + ∫_{x_b}^{x_s} μ1 p u dx moves by
    /// −½ (t_a + μ0 p u) + ½ (x_a − x_s) μ0 p'(x_s) u + μ1 p(x_s) u per unit of x_s.
    fn break_point_jacobian(
        &self,
        l: &Line,
        ea: [f64; 2],
        tb: [f64; 2],
        [ga, gb]: [f64; 2],
        [xa, xb, xs]: [f64; 3],
        u: [f64; 2],
    ) -> [[f64; 2]; 2] {
        let (h, k) = (self.h, self.k);
        let (na, nb) = (self.norm_k(ea), self.norm_k(tb));
        if !(na > 0.0 && nb > 0.0) {
            return [[0.0; 2]; 2];
        }
        let den = (gb - ga) * (gb - ga);
        let dxs: [f64; 2] = [0, 1].map(|j| {
            let dga = -h * k[j] * k[j] * ea[j] / na;
            let dgb = -h * k[j] * k[j] * tb[j] / nb;
            (xb - xa) * (ga * dgb - gb * dga) / den
        });
        let ps = self.p(l, xs);
        let dp = -self.ps(l, xs);
        let ta = [k[0] * ea[0], k[1] * ea[1]];
        let dfdx: [f64; 2] = [0, 1].map(|i| {
            -0.5 * (ta[i] + self.mu0 * ps * u[i])
                + 0.5 * (xa - xs) * self.mu0 * dp * u[i]
                + self.mu1 * ps * u[i]
        });
        [0, 1].map(|i| [0, 1].map(|j| dfdx[i] * dxs[j]))
    }

    /// Advances every node from `old` with (ρ, φ) into `new`; returns the patch integrals and
    /// dF/dρ (each node's derivative with its trapezoid weight).
    /// `broke`: the bristles (by node of `new`) that broke in this step's cascade; on the
    /// step's `first` evaluation (with falling friction) those beyond the static limit at
    /// this ρ break and are added to it.
    fn step(
        &self,
        old: &Field,
        rho: [f64; 2],
        phi: f64,
        (broke, first): (&mut [bool], bool),
        new: &mut Field,
    ) -> Sums {
        use rayon::prelude::*;
        // The lines are independent within a step: marched in parallel (each into its own
        // slices of the field), then their integrals summed in line order — the same
        // operations in the same order as one thread, so the same bits for any thread count.
        type Marched = ([[f64; 2]; 2], usize, [f64; 4], [[f64; 2]; 2]);
        let line = |(mut ls, l): (LineSlices<'_>, &Line)| -> Marched {
            let (jac, over) = self.march_line(l, old, rho, phi, first, &mut ls);
            let (li, jb) = self.line_integrals(l, ls.view());
            (jac, over, li, jb)
        };
        let slices = self.line_slices(new, broke);
        // One thread: the same per-line work without the pool's hand-offs.
        let marched: Vec<Marched> = if rayon::current_num_threads() > 1 {
            slices
                .into_par_iter()
                .zip(self.lines.par_iter())
                .map(line)
                .collect()
        } else {
            slices
                .into_iter()
                .zip(self.lines.iter())
                .map(line)
                .collect()
        };
        let mut s = Sums::default();
        for (l, (mut jac, over, li, jb)) in self.lines.iter().zip(marched) {
            s.over += over;
            s.add_line(l.wy, li);
            for (a, row) in jb.iter().enumerate() {
                for (b, v) in row.iter().enumerate() {
                    jac[a][b] += v;
                }
            }
            for (row, jr) in s.jac.iter_mut().zip(&jac) {
                for (v, j) in row.iter_mut().zip(jr) {
                    *v += l.wy * j;
                }
            }
        }
        s
    }

    /// The field `f` and the break flags `broke` cut into each line's slices (its nodes
    /// 0 … M), in line order.
    fn line_slices<'a>(&self, f: &'a mut Field, broke: &'a mut [bool]) -> Vec<LineSlices<'a>> {
        let Field {
            e,
            sliding,
            trial,
            kinetic,
            over,
        } = f;
        let (mut e, mut sliding, mut trial) = (&mut e[..], &mut sliding[..], &mut trial[..]);
        let (mut kinetic, mut over, mut broke) = (&mut kinetic[..], &mut over[..], broke);
        let mut out = Vec::with_capacity(self.lines.len());
        let mut at = 0;
        for l in &self.lines {
            debug_assert_eq!(l.at, at, "the lines' nodes are contiguous, in line order");
            let n = l.m + 1;
            at += n;
            out.push(LineSlices {
                e: take_front(&mut e, n),
                sliding: take_front(&mut sliding, n),
                trial: take_front(&mut trial, n),
                kinetic: take_front(&mut kinetic, n),
                over: take_front(&mut over, n),
                broke: take_front(&mut broke, n),
            });
        }
        out
    }

    /// One line of a step ([`Patch::step`]): its nodes marched from `old` into `ls`;
    /// returns the nodes' part of dF/dρ (before the line integrals' own) and how many
    /// bristles are held beyond the static limit.
    fn march_line(
        &self,
        l: &Line,
        old: &Field,
        rho: [f64; 2],
        phi: f64,
        first: bool,
        ls: &mut LineSlices<'_>,
    ) -> ([[f64; 2]; 2], usize) {
        ls.e[0] = [0.0; 2];
        ls.sliding[0] = false;
        ls.trial[0] = [0.0; 2];
        ls.kinetic[0] = false;
        ls.over[0] = false;
        let mut jac = [[0.0; 2]; 2];
        let mut held = 0;
        for m in 1..=l.m {
            let j = l.at + m - 1;
            let stat = match (self.cascade, ls.broke[m], first) {
                (false, _, _) | (true, false, true) => Static::Break,
                (true, false, false) => Static::Hold,
                (true, true, _) => Static::Broke,
            };
            let (e, sl, tr, d, over) = self.node(l, m, old.e[j], old.sliding[j], stat, rho, phi);
            if self.cascade && first && sl && !old.sliding[j] {
                ls.broke[m] = true;
            }
            ls.e[m] = e;
            ls.sliding[m] = sl;
            ls.trial[m] = tr;
            ls.kinetic[m] = old.sliding[j];
            ls.over[m] = over;
            held += usize::from(over);
            let wx = if m == l.m {
                0.5 * (self.h + l.r)
            } else {
                self.h
            };
            for a in 0..2 {
                for b in 0..2 {
                    jac[a][b] += wx * self.k[a] * d[a][b];
                }
            }
        }
        (jac, held)
    }

    /// The discrete steady state at (σ, φ): each line marched once with ρ = σ.
    fn steady(&self, sigma: [f64; 2], phi: f64, f: &mut Field) -> Sums {
        for l in &self.lines {
            f.e[l.at] = [0.0; 2];
            f.sliding[l.at] = false;
            f.trial[l.at] = [0.0; 2];
            for m in 1..=l.m {
                let j = l.at + m - 1;
                let (e, sl, tr, _, _) =
                    self.node(l, m, f.e[j], f.sliding[j], Static::Break, sigma, phi);
                f.e[j + 1] = e;
                f.sliding[j + 1] = sl;
                f.trial[j + 1] = tr;
                f.kinetic[j + 1] = f.sliding[j];
            }
        }
        let mut s = Sums::default();
        for l in &self.lines {
            s.add_line(l.wy, self.line_integrals(l, f.line(l)).0);
        }
        s
    }

    fn points(&self, f: &Field) -> Vec<FieldPoint> {
        let mut out = Vec::with_capacity(self.nodes);
        for l in &self.lines {
            for m in 0..=l.m {
                let e = f.e[l.at + m];
                out.push(FieldPoint {
                    x: self.x(l, m),
                    y: l.y,
                    state: if f.sliding[l.at + m] {
                        ZoneState::Sliding
                    } else {
                        ZoneState::Adhesion
                    },
                    e,
                    t: [self.k[0] * e[0], self.k[1] * e[1]],
                });
            }
        }
        out
    }
}

/// The Euclidean norm of (a, b) without `hypot`'s guards against overflow (a fifth of the
/// march's time in glibc): every vector here — stresses |K e| ≤ 1e14 Pa·…, slips, forces —
/// squares far inside f64's range.
#[inline]
fn norm2(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// ε at x on a bristle's path, from ε at the step's midpoint `xm`: ε_y varies as −x φ.
fn eps_along(eps: [f64; 2], phi: f64, xm: f64, x: f64) -> [f64; 2] {
    [eps[0], eps[1] - (x - xm) * phi]
}

/// de/dρ of a path's end e(ε) by central differences in ε (ρ enters ε alone), step ∛ε_mach
/// relative ([`FD_STEP`]); a column where `path` has no value at either side keeps `base`'s.
fn central_difference(
    eps: [f64; 2],
    base: [[f64; 2]; 2],
    path: impl Fn([f64; 2]) -> Option<[f64; 2]>,
) -> [[f64; 2]; 2] {
    let dl = FD_STEP * norm2(eps[0], eps[1]).max(1e-2);
    let mut d = base;
    for j in 0..2 {
        let at = |sg: f64| {
            let mut ej = eps;
            ej[j] += sg * dl;
            path(ej)
        };
        if let (Some(a), Some(b)) = (at(1.0), at(-1.0)) {
            for (row, (ai, bi)) in d.iter_mut().zip(a.iter().zip(&b)) {
                row[j] = (ai - bi) / (2.0 * dl);
            }
        }
    }
    d
}

/// The anisotropic return's δ (m) for the trial `t` and a0 = c K⁻¹ (m): e* = (a0 + δ) ∘ u
/// with |u| = 1, the root of g(δ) = Σ (t_i / (a0_i + δ))² − 1, convex and decreasing, by
/// Newton from its lower bound max(0, |t| − max a0) (monotone from there); with the
/// iterations taken (at most 8 on every tested case, which the GPU kernel unrolls).
fn return_delta(t: [f64; 2], a0: [f64; 2]) -> (f64, u32) {
    let mut delta = (norm2(t[0], t[1]) - a0[0].max(a0[1])).max(0.0);
    for it in 1..=100 {
        let q = [a0[0] + delta, a0[1] + delta];
        let u = [t[0] / q[0], t[1] / q[1]];
        let g = u[0] * u[0] + u[1] * u[1] - 1.0;
        let dg = -2.0 * (u[0] * u[0] / q[0] + u[1] * u[1] / q[1]);
        let step = (-g / dg).max(0.0);
        delta += step;
        if step <= 1e-15 * (delta + a0[0].min(a0[1])) {
            return (delta, it);
        }
    }
    (delta, 100)
}

fn solve2(j: [[f64; 2]; 2], r: [f64; 2]) -> Option<[f64; 2]> {
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    if !(det.is_finite() && det.abs() > 0.0) {
        return None;
    }
    Some([
        (j[1][1] * r[0] - j[0][1] * r[1]) / det,
        (j[0][0] * r[1] - j[1][0] * r[0]) / det,
    ])
}

/// Checks the grid: cells in 8..=100 000 and lines × nodes per line ≤ 5·10⁷ (the field's
/// memory, 40 bytes a node in three copies).
fn check(tire: &Tire, disc: &Discretization, cells: usize, distance: f64) -> Result<()> {
    tire.validate()?;
    disc.validate()?;
    if !(8..=100_000).contains(&cells) {
        return Err(Error::InvalidDiscretization {
            name: "cells",
            value: cells,
            allowed: "8 to 100000",
        });
    }
    let nodes = disc.panels * disc.nodes * (cells + 1);
    if nodes > 50_000_000 {
        return Err(Error::InvalidDiscretization {
            name: "lines x cells (panels*nodes*(cells+1))",
            value: nodes,
            allowed: "at most 50000000 nodes (memory): fewer --cells or panels",
        });
    }
    let h = 2.0 * tire.a / cells as f64;
    super::single::check(&Input::Step { sigma: 0.0 }, distance, h)
}

/// Every check of a run before it solves (the grid, the inputs and their resolution by the
/// grid, the spin's range, the snapshot distances): the CPU run and the GPU batch refuse the
/// same requests with the same messages.
pub(crate) fn prepare(
    tire: &Tire,
    disc: &Discretization,
    hist: &History,
    span: Span<'_>,
) -> Result<()> {
    let Span {
        distance,
        cells,
        snapshots,
        max_memory,
        ..
    } = span;
    check(tire, disc, cells, distance)?;
    hist.validate()?;
    let h = 2.0 * tire.a / cells as f64;
    for i in [&hist.sx, &hist.sy, &hist.phi].into_iter().flatten() {
        // The sine's resolution by the grid, the distance.
        super::single::check(i, distance, h)?;
    }
    if let Some(phi) = &hist.phi {
        let max = match phi {
            Input::Step { sigma } => sigma.abs(),
            Input::Sine {
                amplitude, offset, ..
            } => amplitude.abs() + offset.abs(),
            Input::Table { sigma, .. } => sigma.iter().fold(0.0, |m, v| v.abs().max(m)),
        };
        let half = tire.a.max(tire.b);
        if max * half > crate::slip::MAX_SPIN {
            return Err(Error::InvalidInput {
                name: format!(
                    "phi (1/m; |phi| <= {:.4e} for this patch)",
                    crate::slip::MAX_SPIN / half
                ),
                value: max,
                allowed: "|phi| * max(a, b) <= 1e4",
            });
        }
    }
    for &s in snapshots {
        if !(s.is_finite() && (0.0..=distance * (1.0 + 1e-12)).contains(&s)) {
            return Err(Error::InvalidInput {
                name: format!("snapshot distance (m; the run is {} m long)", distance),
                value: s,
                allowed: "0 to the run's distance",
            });
        }
    }
    // The fields kept, estimated before anything is allocated (the lines laid out only
    // where there are snapshots: batches check every case here).
    let kept = snapshot_count(tire, cells, distance, snapshots);
    if kept == 0 {
        return Ok(());
    }
    let nodes = Patch::lines(tire, disc, cells).1;
    let points = kept as f64 * nodes as f64;
    crate::limits::within(
        points * crate::limits::FIELD_POINT_BYTES,
        max_memory,
        &format!(
            "{} snapshots ({kept} distinct steps) of {nodes} nodes each: {points:.0} field \
             points ({} of field CSV)",
            snapshots.len(),
            crate::limits::gb(points * 141.0)
        ),
        "fewer snapshots, or fewer cells or lines",
    )
}

/// The discretized patch as the GPU kernel takes it: the step h (m), the contact area
/// (m²), each line's (ŷ, x̂0, width weight, last node M, trailing remainder r) in metres
/// (M as a number), the node slots per line (the longest M + 1), and τ = ∫ ds/p of the step
/// ending at each node (m/Pa; line-major, `stride` per line, 0 at m = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Δs = cell width, m.
    pub h: f64,
    /// Contact area, m².
    pub area: f64,
    /// (ŷ, x̂0, width weight, M, r) per line.
    pub lines: Vec<[f64; 5]>,
    /// Node slots per line.
    pub stride: usize,
    /// τ per node, m/Pa.
    pub dtau: Vec<f64>,
}

/// Seconds a node and step of the CPU run takes on one core of the development machine (2.2
/// GHz; the default grid, 9648 nodes × 1333 steps a metre, about 2.5 Newton iterations
/// a step: 1.35 s a metre at σy = −0.15, 2.24 s in pure spin φ = 3.33), for
/// [`estimated_cpu_seconds`].
pub const CPU_SECONDS_PER_NODE_STEP: f64 = 1.5e-7;

/// The CPU run's estimated time over `distance` (m) on the lines of `disc` and `cells` cells,
/// s: nodes × steps × [`CPU_SECONDS_PER_NODE_STEP`] (falling friction and switching zones
/// take more evaluations a step, pure adhesion fewer).
pub fn estimated_cpu_seconds(
    tire: &Tire,
    disc: &Discretization,
    cells: usize,
    distance: f64,
) -> f64 {
    let nodes = Patch::lines(tire, disc, cells).1;
    let steps = super::single::grid_steps(distance, 2.0 * tire.a / cells as f64);
    nodes as f64 * steps as f64 * CPU_SECONDS_PER_NODE_STEP
}

/// The [`Layout`] of `tire`'s patch on the lines of `disc` and `cells` cells.
pub fn layout(tire: &Tire, disc: &Discretization, cells: usize) -> Layout {
    let patch = Patch::new(tire, disc, cells);
    let stride = patch.lines.iter().map(|l| l.m + 1).max().unwrap_or(1);
    let mut dtau = vec![0.0; stride * patch.lines.len()];
    for (i, l) in patch.lines.iter().enumerate() {
        dtau[i * stride..i * stride + l.m + 1].copy_from_slice(&patch.dtau_node[l.at..=l.at + l.m]);
    }
    Layout {
        h: patch.h,
        area: tire.shape.area(tire.a, tire.b),
        lines: patch
            .lines
            .iter()
            .map(|l| [l.y, l.x0, l.wy, l.m as f64, l.r])
            .collect(),
        stride,
        dtau,
    }
}

/// The inputs a batch engine needs at each step: (σx, σy, φ) at s = 0, then at the midpoint
/// of each step s_{k−1} + h/2 (k = 1 … steps), the values the CPU's steps use.
pub fn drive(hist: &History, distance: f64, h: f64) -> Vec<[f64; 3]> {
    let s = super::single::grid(distance, h);
    let mut out = Vec::with_capacity(s.len());
    out.push(hist.at(0.0));
    out.extend(s.windows(2).map(|w| hist.at(w[0] + 0.5 * h)));
    out
}

/// One sample of a batch engine's run: ρ, F = W q, M_z^D, the adhesion area, the Newton
/// iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// ρ of the step that ended here.
    pub rho: [f64; 2],
    /// F = W q, N.
    pub f: [f64; 2],
    /// M_z^D, N·m.
    pub mz_d: f64,
    /// Area in adhesion, m².
    pub adhesion: f64,
    /// Newton iterations of the step.
    pub iterations: u32,
    /// The step's balance residual at its end (|F_patch − F_n − h W (ρ − σ)|), N.
    pub residual: f64,
}

/// The trace of a run from its rows (one per s = k h), as the CPU run records it.
pub fn assemble(
    tire: &Tire,
    hist: &History,
    h: f64,
    rows: &[Row],
    unbalanced_steps: usize,
) -> GeneralTrace {
    let area = tire.shape.area(tire.a, tire.b);
    let s: Vec<f64> = (0..rows.len()).map(|k| k as f64 * h).collect();
    GeneralTrace {
        input: s.iter().map(|&s| hist.at(s)).collect(),
        rho: rows.iter().map(|r| r.rho).collect(),
        f: rows.iter().map(|r| r.f).collect(),
        mz_d: rows.iter().map(|r| r.mz_d).collect(),
        mz: rows
            .iter()
            .map(|r| mz_from_mzd(tire, r.f[0], r.f[1], r.mz_d))
            .collect(),
        adhesion_fraction: rows
            .iter()
            .map(|r| (r.adhesion / area).clamp(0.0, 1.0))
            .collect(),
        iterations: rows.iter().map(|r| r.iterations).collect(),
        unbalanced_steps,
        worst_residual: rows.iter().fold(0.0, |a, r| a.max(r.residual)),
        snapshots: Vec::new(),
        s,
    }
}

/// The field of a batch engine's run after some steps, as a [`Snapshot`] at `s` (m): `e`
/// (m) and `sliding` at the [`Layout`]'s node slots, node-major (slot m of line l at
/// m·L + l), in the CPU's order (line by line, leading edge first).
pub fn snapshot(tire: &Tire, lay: &Layout, s: f64, e: &[[f64; 2]], sliding: &[bool]) -> Snapshot {
    let nl = lay.lines.len();
    let mut points = Vec::new();
    for (l, line) in lay.lines.iter().enumerate() {
        let [y, x0, _, m, _] = *line;
        for j in 0..=(m as usize) {
            let ej = e[j * nl + l];
            points.push(FieldPoint {
                x: x0 - j as f64 * lay.h,
                y,
                state: if sliding[j * nl + l] {
                    ZoneState::Sliding
                } else {
                    ZoneState::Adhesion
                },
                e: ej,
                t: [tire.kx * ej[0], tire.ky * ej[1]],
            });
        }
    }
    Snapshot { s, points }
}

/// The carcass balance (11.51) of one step: F_patch(ρ) − F_n = h W (ρ − σ) at the step's
/// midpoint input `mid`, with the carcass force F_n = W q before the step.
struct Balance<'a> {
    patch: &'a Patch,
    fn_: [f64; 2],
    mid: [f64; 3],
    tol: f64,
    /// The all-adhesion Jacobian of the residual, −h (K A + W): the chord fallback's.
    j_adh: [[f64; 2]; 2],
}

impl Balance<'_> {
    fn resid(&self, s: &Sums, r: [f64; 2]) -> [f64; 2] {
        let (h, w) = (self.patch.h, self.patch.w);
        [0, 1].map(|i| s.f[i] - self.fn_[i] - h * w[i] * (r[i] - self.mid[i]))
    }

    /// Solves the step from `cur` into `next`, from the guess `rho`: (ρ, the sums of the
    /// field in `next`, Newton iterations, the smallest residual's norm, N).
    ///
    /// With falling friction (μ0 > μ1) the patch force jumps where a bristle passes the
    /// static limit μ0 p and drops to μ1 p, so that F_patch(ρ) is discontinuous and the balance
    /// may have no root. The balance is then solved with every adhering bristle's state held
    /// (F_patch continuous in ρ); the bristles that end beyond μ0 p break (they slide on the
    /// kinetic limit from then on, `broke`), and the balance is solved again, until none is
    /// beyond it: the static-to-kinetic jumps taken in sequence within the step, each followed
    /// by the carcass's balance. A bristle's break loads the ones still adhering (the patch
    /// force they share is the same), so each round's breaks belong to the step's final set,
    /// and the rounds end (at most one per bristle; in practice a few) with the balance
    /// satisfied and no adhering bristle beyond the static limit.
    fn solve(
        &self,
        cur: &Field,
        mut rho: [f64; 2],
        broke: &mut [bool],
        next: &mut Field,
    ) -> ([f64; 2], Sums, u32, f64) {
        let mut it_total = 0;
        let mut rounds = 0usize;
        loop {
            rounds += 1;
            let (r, sums, it, best) = self.newton(cur, rho, (&mut *broke, rounds == 1), next);
            rho = r;
            it_total += it;
            if sums.over == 0 {
                return (rho, sums, it_total, best);
            }
            for (b, &o) in broke.iter_mut().zip(&next.over) {
                *b |= o;
            }
        }
    }

    /// Newton's iteration on the balance with the bristles' static states held (`broke`),
    /// with backtracking, and the chord iteration with the all-adhesion Jacobian as the
    /// fallback; the field of the returned ρ is in `next`.
    /// On the step's `first` round its first evaluation breaks the bristles beyond the
    /// static limit at the step's starting ρ (the previous step's: a bristle beyond it as the
    /// step begins breaks), and the held states of the others are those from there on.
    fn newton(
        &self,
        cur: &Field,
        mut rho: [f64; 2],
        (broke, first): (&mut [bool], bool),
        next: &mut Field,
    ) -> ([f64; 2], Sums, u32, f64) {
        let (patch, phi) = (self.patch, self.mid[2]);
        let (h, w) = (patch.h, patch.w);
        let norm = |r: [f64; 2]| norm2(r[0], r[1]);
        let mut sums = patch.step(cur, rho, phi, (&mut *broke, first), next);
        let mut res = self.resid(&sums, rho);
        let (mut best_rho, mut best) = (rho, norm(res));
        let mut it = 0u32;
        let mut chord = false;
        // Whether `next` holds a rejected trial instead of the field of `rho`.
        let mut stale = false;
        // A round that will break bristles ends once near its root (the next round solves
        // again): the bristles beyond the static limit there are those of the root.
        let near = 1e5 * self.tol;
        while norm(res) > self.tol && it < MAX_NEWTON && !(sums.over > 0 && norm(res) <= near) {
            it += 1;
            let jac = [0, 1]
                .map(|a| [0, 1].map(|b| sums.jac[a][b] - if a == b { h * w[a] } else { 0.0 }));
            let dir = if chord { None } else { solve2(jac, res) };
            let d = dir.unwrap_or_else(|| solve2(self.j_adh, res).unwrap_or([0.0; 2]));
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..12 {
                let trial = [rho[0] - lambda * d[0], rho[1] - lambda * d[1]];
                let s2 = patch.step(cur, trial, phi, (&mut *broke, false), next);
                let r2 = self.resid(&s2, trial);
                if norm(r2) < norm(res) || chord {
                    rho = trial;
                    sums = s2;
                    res = r2;
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
            }
            stale = !accepted;
            if !accepted {
                chord = true;
            } else if chord && patch.cascade {
                // With falling friction one chord step, then Newton again: the held states
                // make the patch force continuous, and Newton's direction is good again once
                // the iterate has left the kink that stopped it.
                chord = false;
            }
            if norm(res) < best {
                (best_rho, best) = (rho, norm(res));
            }
            if lambda * (norm2(d[0], d[1])) <= 1e-15 * (1.0 + norm2(rho[0], rho[1])) {
                break;
            }
        }
        if norm(res) > self.tol && best < norm(res) {
            rho = best_rho;
            stale = true;
        }
        if stale {
            sums = patch.step(cur, rho, phi, (&mut *broke, false), next);
        }
        (rho, sums, it, best)
    }
}

/// Runs the general transient on the CPU: the history `hist` on the lines of `disc`
/// (panels × nodes), as `span` says: over its distance (m) on its cells along 2a, from its
/// start, the field kept at its snapshot distances (m, each ≤ the distance).
pub fn general(
    tire: &Tire,
    disc: &Discretization,
    hist: &History,
    span: Span<'_>,
) -> Result<GeneralTrace> {
    prepare(tire, disc, hist, span)?;
    let Span {
        distance,
        cells,
        start,
        snapshots,
        ..
    } = span;
    let h = 2.0 * tire.a / cells as f64;
    let s_grid = super::single::grid(distance, h);
    let mut state = GeneralState::unchecked(tire, disc, cells, start, hist.at(0.0));
    let n = s_grid.len();
    let mut rows: Vec<Row> = Vec::with_capacity(n);
    let mut snaps: Vec<Snapshot> = Vec::new();
    let snap_steps = snapshot_steps(snapshots, h, n - 1);
    let mut record = |k: usize, state: &GeneralState| {
        rows.push(state.row());
        for _ in snap_steps.iter().filter(|&&st| st == k) {
            snaps.push(Snapshot {
                s: s_grid[k],
                points: state.field(),
            });
        }
    };
    record(0, &state);
    for k in 1..n {
        state.advance_cell(hist.at(s_grid[k - 1] + 0.5 * h));
        record(k, &state);
    }
    let tol = 1e-11 * tire.fz();
    let unbalanced_steps = rows.iter().filter(|r| r.residual > tol).count();
    let mut tr = assemble(tire, hist, h, &rows, unbalanced_steps);
    tr.snapshots = snaps;
    Ok(tr)
}

/// The steps whose field a run keeps for the distances `snapshots` (m): the nearest step
/// to each, at most `steps`, each step once (distances that fall on the same step are one
/// snapshot), in the order first asked for.
pub fn snapshot_steps(snapshots: &[f64], h: f64, steps: usize) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::with_capacity(snapshots.len());
    let mut seen = std::collections::HashSet::new();
    for &s in snapshots {
        let k = ((s / h).round() as usize).min(steps);
        if seen.insert(k) {
            out.push(k);
        }
    }
    out
}

/// How many snapshots a run on `cells` cells over `distance` (m) keeps for the distances
/// `snapshots` ([`snapshot_steps`]: one per step they fall on).
pub fn snapshot_count(tire: &Tire, cells: usize, distance: f64, snapshots: &[f64]) -> usize {
    let h = 2.0 * tire.a / cells as f64;
    let steps = super::single::grid_steps(distance, h);
    snapshot_steps(snapshots, h, steps).len()
}

/// The lines the general transient uses where it runs beside the other models (`--model
/// all`, batches, sweeps): at least [`DEFAULT_PANELS`] panels.
pub fn lines_for(disc: &Discretization) -> Discretization {
    Discretization {
        panels: disc.panels.max(DEFAULT_PANELS),
        ..*disc
    }
}

/// A general trace as a [`super::Trace`] (ρ, F, q = W⁻¹F), for the comparison with the other
/// transient models.
pub fn to_trace(tire: &Tire, g: GeneralTrace) -> super::Trace {
    let q =
        g.f.iter()
            .map(|f| [f[0] / tire.wx, f[1] / tire.wy])
            .collect();
    super::Trace {
        model: super::Model::General,
        s: g.s,
        rho: g.rho,
        f: g.f,
        q,
    }
}

/// [`general`] from the undeformed tire as a [`super::Trace`], on [`lines_for`] `disc`.
pub fn trace(
    tire: &Tire,
    disc: &Discretization,
    hist: &History,
    distance: f64,
    cells: usize,
) -> Result<super::Trace> {
    let g = general(tire, &lines_for(disc), hist, Span::new(distance, cells))?;
    Ok(to_trace(tire, g))
}
