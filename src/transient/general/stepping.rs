//! The general transient (11.49)–(11.51) advanced step by step, for a vehicle simulator that
//! needs the tire's forces after each of its time steps: [`GeneralState`].
//!
//! The state is the discretized patch's bristle field (every node's deflection and whether it
//! slides), the carcass deflection q and the transient slip ρ of the last step, on the grid
//! s = 0, h, 2h, … with h = 2a/cells — the grid of [`super::general`], whose run is a loop of
//! [`GeneralState::advance_cell`]: stepping a history cell by cell with its inputs at the
//! cells' midpoints ([`super::drive`]) gives the same bits as [`super::general`].
//!
//! **Steps that are not whole cells.** A simulator's step rolls ds = V·dt, rarely a whole
//! number of cells. [`GeneralState::step`] holds its input (σx, σy, φ) over its interval of
//! rolling distance [S, S + ds] (a zero-order hold: the input a simulator computed at the
//! step's start) and advances every cell that ends within S + ds, each with the held input at
//! its midpoint — so a cell that straddles two calls takes the input of the call its midpoint
//! falls in; the rest of the interval (less than a cell, [`GeneralOutput::lag`]) is carried
//! into the next call. The forces returned are those at the last whole cell, s = k h ≤ S + ds:
//! they lag the simulator by less than h (0.75 mm on the default tire), and the grid's
//! solution converges to the continuous one as h → 0 (tests/general.rs measures both).

use super::{Balance, Field, Patch, Row, Start, Sums};
use crate::analytic::mz_from_mzd;
use crate::error::{Error, Result};
use crate::model::Tire;
use crate::steady::field::FieldPoint;
use crate::steady::Discretization;
use std::sync::Arc;

/// The outputs of the general transient at one grid point, s = k h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralOutput {
    /// Rolling distance of the grid point, m (a whole number of cells).
    pub s: f64,
    /// Distance given to [`GeneralState::step`] beyond `s`, m, in [0, h): carried into the
    /// next call.
    pub lag: f64,
    /// The input (σx, σy, φ in 1/m) over the cell that ended at `s` (at s = 0: the first).
    pub input: [f64; 3],
    /// Transient slip ρ (11.33) of the cell that ended at `s`.
    pub rho: [f64; 2],
    /// Tangential force F = W q (11.13), N.
    pub f: [f64; 2],
    /// Vertical moment about the patch centre M_z^D (11.74), N·m.
    pub mz_d: f64,
    /// Vertical moment about O, M_z (11.75) with the carcass deflection q, N·m.
    pub mz: f64,
    /// Fraction of the patch area in adhesion, in [0, 1].
    pub adhesion_fraction: f64,
    /// Newton iterations of the cell's carcass balance (0 at s = 0).
    pub iterations: u32,
    /// The cell's balance residual at its end, N.
    pub residual: f64,
}

impl GeneralOutput {
    /// The values in the order of [`super::GENERAL_COLUMNS`], as [`super::GeneralTrace::row`]
    /// gives a run's row — but the input is the cell's (a history's value at its midpoint),
    /// where a run's row has the history's value at s.
    pub fn row(&self) -> [f64; 11] {
        let [sx, sy, phi] = self.input;
        [
            sx,
            sy,
            phi,
            self.rho[0],
            self.rho[1],
            self.f[0],
            self.f[1],
            self.mz_d,
            self.mz,
            self.adhesion_fraction,
            f64::from(self.iterations),
        ]
    }
}

/// The general transient of one tire at constant load, advanced cell by cell or by a
/// simulator's steps ([`GeneralState::step`]); clone it to save the state, and restore by
/// assigning the clone back (the continuation is the same bits).
#[derive(Debug, Clone)]
pub struct GeneralState {
    tire: Tire,
    patch: Arc<Patch>,
    cur: Field,
    next: Field,
    broke: Vec<bool>,
    q: [f64; 2],
    rho: [f64; 2],
    /// Cells advanced.
    k: usize,
    /// Distance given beyond the grid point k h, m.
    ahead: f64,
    /// The input of the last call (over its interval); before any call, the first input.
    held: [f64; 3],
    row: Row,
    input: [f64; 3],
    tol: f64,
    j_adh: [[f64; 2]; 2],
}

/// The first bytes of [`GeneralState::state_bytes`]: the format and its version.
const STATE_MAGIC: &[u8; 16] = b"bristle-gs-v1\0\0\0";

/// Most cells one call of [`GeneralState::step`] may advance.
pub const MAX_CELLS_A_STEP: f64 = 1e7;

fn invalid(name: &str, value: f64, allowed: &'static str) -> Error {
    Error::InvalidInput {
        name: name.into(),
        value,
        allowed,
    }
}

impl GeneralState {
    /// The state of `tire` on the lines of `disc` (panels × nodes) and `cells` cells along
    /// 2a, at s = 0 from `start`, with the first input `first` = (σx, σy, φ in 1/m): the
    /// undeformed tire in the instantaneous balance with it, or its discrete steady state.
    pub fn new(
        tire: &Tire,
        disc: &Discretization,
        cells: usize,
        start: Start,
        first: [f64; 3],
    ) -> Result<GeneralState> {
        check_grid(tire, disc, cells)?;
        check_input(tire, first)?;
        Ok(GeneralState::unchecked(tire, disc, cells, start, first))
    }

    /// [`GeneralState::new`] for inputs already checked ([`super::prepare`]).
    pub(super) fn unchecked(
        tire: &Tire,
        disc: &Discretization,
        cells: usize,
        start: Start,
        first: [f64; 3],
    ) -> GeneralState {
        let patch = Patch::new(tire, disc, cells);
        let mut cur = Field::new(patch.nodes);
        let next = Field::new(patch.nodes);
        let w = patch.w;
        let area = tire.shape.area(tire.a, tire.b);
        let (q, rho, sums) = match start {
            Start::Undeformed => {
                // The instantaneous balance of the undeformed patch: −K A ρ = W (ρ − σ)
                // (11.147).
                let rho0 = [0, 1].map(|i| w[i] * first[i] / (w[i] + patch.k[i] * area));
                ([0.0; 2], rho0, Sums::default())
            }
            Start::Steady => {
                let s = patch.steady([first[0], first[1]], first[2], &mut cur);
                ([s.f[0] / w[0], s.f[1] / w[1]], [first[0], first[1]], s)
            }
        };
        let h = patch.h;
        let row = Row {
            residual: 0.0,
            rho,
            f: [w[0] * q[0], w[1] * q[1]],
            mz_d: sums.mz,
            // The undeformed tire adheres everywhere (its sums are empty).
            adhesion: match start {
                Start::Undeformed => area,
                Start::Steady => sums.adhesion,
            },
            iterations: 0,
        };
        // The all-adhesion Jacobian of the residual: −h (K A + W), the chord fallback's.
        let j_adh = [
            [-h * (patch.k[0] * area + w[0]), 0.0],
            [0.0, -h * (patch.k[1] * area + w[1])],
        ];
        GeneralState {
            tire: tire.clone(),
            broke: vec![false; patch.nodes],
            patch: Arc::new(patch),
            cur,
            next,
            q,
            rho,
            k: 0,
            ahead: 0.0,
            held: first,
            row,
            input: first,
            tol: 1e-11 * tire.fz(),
            j_adh,
        }
    }

    /// The tire.
    pub fn tire(&self) -> &Tire {
        &self.tire
    }

    /// The cell length h = 2a/cells, m.
    pub fn cell(&self) -> f64 {
        self.patch.h
    }

    /// Cells advanced since s = 0.
    pub fn cells_advanced(&self) -> usize {
        self.k
    }

    /// The outputs at the current grid point.
    pub fn output(&self) -> GeneralOutput {
        output_of(
            &self.tire,
            &self.row,
            self.k as f64 * self.patch.h,
            self.ahead,
            self.input,
        )
    }

    /// The row of the current grid point, as [`super::general`] records it.
    pub(super) fn row(&self) -> Row {
        self.row
    }

    /// The state's changing part as bytes (the field, q, ρ, the position on the grid, the
    /// held input, the last outputs), to save it beyond the process: [`GeneralState::restore`]
    /// rebuilds the state from the same tire, lines and cells and these bytes, and it goes on
    /// with the same bits. Little-endian; the first bytes name the format and its version.
    pub fn state_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(64 + self.patch.nodes * 50);
        b.extend_from_slice(STATE_MAGIC);
        let mut put = |v: f64| b.extend_from_slice(&v.to_le_bytes());
        put(self.patch.nodes as f64);
        put(self.k as f64);
        put(self.ahead);
        let r = &self.row;
        for v in self
            .q
            .iter()
            .chain(&self.rho)
            .chain(&self.held)
            .chain(&self.input)
        {
            put(*v);
        }
        for v in r.rho.iter().chain(&r.f) {
            put(*v);
        }
        for v in [r.mz_d, r.adhesion, f64::from(r.iterations), r.residual] {
            put(v);
        }
        let f = &self.cur;
        for i in 0..self.patch.nodes {
            for v in f.e[i].iter().chain(&f.trial[i]) {
                put(*v);
            }
            let flags =
                u8::from(f.sliding[i]) | u8::from(f.kinetic[i]) << 1 | u8::from(f.over[i]) << 2;
            put(f64::from(flags));
        }
        b
    }

    /// The state saved by [`GeneralState::state_bytes`] of a state of `tire` on the lines of
    /// `disc` and `cells` cells; refused (naming what does not fit) for bytes of another
    /// format, another grid or a damaged copy.
    pub fn restore(
        tire: &Tire,
        disc: &Discretization,
        cells: usize,
        bytes: &[u8],
    ) -> Result<GeneralState> {
        let bad = |what: &str| Error::Request(format!("a saved general-transient state: {what}"));
        let body = bytes
            .strip_prefix(STATE_MAGIC)
            .ok_or_else(|| bad("not bristle's format (or another version of it)"))?;
        if body.len() % 8 != 0 {
            return Err(bad("its length is not whole numbers (a damaged copy?)"));
        }
        let v: Vec<f64> = body
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect();
        let mut st = GeneralState::new(tire, disc, cells, Start::Undeformed, [0.0; 3])?;
        let nodes = st.patch.nodes;
        // nodes, k, ahead; q, ρ, held, input; the row (ρ, F, M_z^D, adhesion, iterations,
        // residual); then 5 values a node.
        let head = 3 + 10 + 4 + 4;
        if v.len() != head + 5 * nodes || v[0] != nodes as f64 {
            return Err(bad(&format!(
                "saved with another patch ({} nodes; this tire, its lines and cells have {nodes})",
                v.first().copied().unwrap_or(0.0)
            )));
        }
        if !v.iter().all(|x| x.is_finite()) || v[1] < 0.0 || v[1].fract() != 0.0 {
            return Err(bad(
                "values that are not finite or not a position (a damaged copy?)",
            ));
        }
        st.k = v[1] as usize;
        st.ahead = v[2];
        let two = |i: usize| [v[i], v[i + 1]];
        let three = |i: usize| [v[i], v[i + 1], v[i + 2]];
        (st.q, st.rho, st.held, st.input) = (two(3), two(5), three(7), three(10));
        st.row = Row {
            rho: two(13),
            f: two(15),
            mz_d: v[17],
            adhesion: v[18],
            iterations: v[19] as u32,
            residual: v[20],
        };
        for i in 0..nodes {
            let n = &v[head + 5 * i..head + 5 * i + 5];
            let flags = n[4] as u8;
            st.cur.e[i] = [n[0], n[1]];
            st.cur.trial[i] = [n[2], n[3]];
            st.cur.sliding[i] = flags & 1 != 0;
            st.cur.kinetic[i] = flags & 2 != 0;
            st.cur.over[i] = flags & 4 != 0;
        }
        Ok(st)
    }

    /// The bristle field now: every node's position, state, deflection and stress.
    pub fn field(&self) -> Vec<FieldPoint> {
        self.patch.points(&self.cur)
    }

    /// Advances one cell h with the input `mid` = (σx, σy, φ) over it (a history's value
    /// at the cell's midpoint): the carcass balance (11.51) solved for ρ with the field
    /// marched one node (11.49)–(11.50), then q' = ρ − σ. Inputs are not checked here
    /// ([`GeneralState::step`] checks them).
    pub fn advance_cell(&mut self, mid: [f64; 3]) -> GeneralOutput {
        let patch = &*self.patch;
        let (h, w) = (patch.h, patch.w);
        let fn_ = [w[0] * self.q[0], w[1] * self.q[1]];
        let bal = Balance {
            patch,
            fn_,
            mid,
            tol: self.tol,
            j_adh: self.j_adh,
        };
        self.broke.fill(false);
        let (r, sums, it, best) = bal.solve(&self.cur, self.rho, &mut self.broke, &mut self.next);
        self.rho = r;
        std::mem::swap(&mut self.cur, &mut self.next);
        // The carcass: W q' = W (ρ − σ) (11.51); F = W q.
        self.q = [0, 1].map(|i| self.q[i] + h * (r[i] - mid[i]));
        self.k += 1;
        self.input = mid;
        self.row = Row {
            residual: best,
            rho: r,
            f: [w[0] * self.q[0], w[1] * self.q[1]],
            mz_d: sums.mz,
            adhesion: sums.adhesion,
            iterations: it,
        };
        self.output()
    }

    /// Rolls `ds` (m, > 0) with the input `slip` = (σx, σy, φ in 1/m) held over it: every
    /// cell that ends within the distance given so far is advanced, each with the held
    /// input at its midpoint (the previous call's where its midpoint lies before this call's
    /// interval); the remainder is carried (see the module's notes). Returns the outputs at
    /// the last whole cell.
    pub fn step(&mut self, ds: f64, slip: [f64; 3]) -> Result<GeneralOutput> {
        self.check_step(ds, slip)?;
        Ok(self.step_unchecked(ds, slip))
    }

    /// Whether [`GeneralState::step`] takes `ds` and `slip` (its refusal otherwise).
    pub fn check_step(&self, ds: f64, slip: [f64; 3]) -> Result<()> {
        check_step_on(&self.tire, self.patch.h, ds, slip)
    }

    fn step_unchecked(&mut self, ds: f64, slip: [f64; 3]) -> GeneralOutput {
        let (inputs, ahead) = plan_step(self.k, self.ahead, self.held, self.patch.h, ds, slip);
        for input in inputs {
            self.advance_cell(input);
        }
        self.ahead = ahead;
        self.held = slip;
        self.output()
    }
}

/// The cells a step of `ds` (m) with `slip` held advances from `k` whole cells of `h` (m)
/// and `ahead` (m) beyond them, the last step's input `held`: each cell's input (the held
/// one where the cell's midpoint lies before this step), and the distance carried after
/// (the rule of [`GeneralState::step`], which the GPU batch follows too).
pub(crate) fn plan_step(
    k: usize,
    ahead: f64,
    held: [f64; 3],
    h: f64,
    ds: f64,
    slip: [f64; 3],
) -> (Vec<[f64; 3]>, f64) {
    let from = k as f64 * h + ahead;
    let end = from + ds;
    let mut k = k;
    let mut inputs = Vec::new();
    while (k + 1) as f64 * h <= end + 1e-9 * h {
        let mid = (k as f64 + 0.5) * h;
        inputs.push(if mid >= from { slip } else { held });
        k += 1;
    }
    (inputs, (end - k as f64 * h).max(0.0))
}

/// The outputs of the grid row `r` at `s` (m) with `lag` (m) carried and the cell's `input`.
pub(crate) fn output_of(tire: &Tire, r: &Row, s: f64, lag: f64, input: [f64; 3]) -> GeneralOutput {
    GeneralOutput {
        s,
        lag,
        input,
        rho: r.rho,
        f: r.f,
        mz_d: r.mz_d,
        mz: mz_from_mzd(tire, r.f[0], r.f[1], r.mz_d),
        adhesion_fraction: (r.adhesion / tire.shape.area(tire.a, tire.b)).clamp(0.0, 1.0),
        iterations: r.iterations,
        residual: r.residual,
    }
}

/// N independent tires' general transients stepped together, in parallel on the CPU
/// threads (rayon): each state as [`GeneralState::step`] advances it alone, so the outputs
/// are the same bits for any thread count and as N single runs.
#[derive(Debug, Clone)]
pub struct GeneralBatch {
    states: Vec<GeneralState>,
}

impl GeneralBatch {
    /// A batch of the given states.
    pub fn new(states: Vec<GeneralState>) -> GeneralBatch {
        GeneralBatch { states }
    }

    /// `tire` on the lines of `disc` and `cells` cells from `start`, one state for each of
    /// the first inputs `first` (built in parallel); a refusal names the tire.
    pub fn uniform(
        tire: &Tire,
        disc: &Discretization,
        cells: usize,
        start: Start,
        first: &[[f64; 3]],
    ) -> Result<GeneralBatch> {
        use rayon::prelude::*;
        let states = first
            .par_iter()
            .enumerate()
            .map(|(i, &f)| {
                GeneralState::new(tire, disc, cells, start, f).map_err(|e| of_tire(i, e))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(GeneralBatch { states })
    }

    /// The states (index i is tire i).
    pub fn states(&self) -> &[GeneralState] {
        &self.states
    }

    /// Steps tire i by `ds[i]` (m) with `slips[i]` held, for every i; the inputs of every
    /// tire are checked before any is stepped (a refusal names the tire and leaves every
    /// state as it was). Returns the outputs in the batch's order.
    pub fn step(&mut self, ds: &[f64], slips: &[[f64; 3]]) -> Result<Vec<GeneralOutput>> {
        use rayon::prelude::*;
        check_lengths(self.states.len(), ds, slips)?;
        for (i, ((st, &d), &s)) in self.states.iter().zip(ds).zip(slips).enumerate() {
            st.check_step(d, s).map_err(|e| of_tire(i, e))?;
        }
        Ok(self
            .states
            .par_iter_mut()
            .zip(ds.par_iter().zip(slips))
            .map(|(st, (&d, &s))| st.step_unchecked(d, s))
            .collect())
    }
}

/// The checks of [`GeneralState::new`] on the tire and the grid (one cell is the shortest
/// run the grid's checks allow), for a batch that builds no CPU state.
pub(crate) fn check_grid(tire: &Tire, disc: &Discretization, cells: usize) -> Result<()> {
    super::check(tire, disc, cells, 2.0 * tire.a / cells.max(1) as f64)
}

/// Whether a step of `ds` (m) with `slip` held is taken on cells of `h` (m): the refusal of
/// [`GeneralState::step`] (and of the batches, tire by tire) otherwise.
pub(crate) fn check_step_on(tire: &Tire, h: f64, ds: f64, slip: [f64; 3]) -> Result<()> {
    if !(ds.is_finite() && ds > 0.0) {
        return Err(invalid("ds (m)", ds, "a finite distance > 0"));
    }
    if ds / h > MAX_CELLS_A_STEP {
        return Err(invalid(
            "ds (m)",
            ds,
            "at most 1e7 cells of 2a/cells a step (a shorter step or fewer cells)",
        ));
    }
    check_input(tire, slip)
}

/// A batch's refusal of tire i's input or state, naming the tire.
pub(crate) fn of_tire(i: usize, e: Error) -> Error {
    Error::Request(format!("tire {i} of the batch: {e}"))
}

/// A batch of `n` tires takes `n` distances and `n` slips a step.
pub(crate) fn check_lengths(n: usize, ds: &[f64], slips: &[[f64; 3]]) -> Result<()> {
    if ds.len() != n || slips.len() != n {
        return Err(Error::Request(format!(
            "a batch of {n} tires takes {n} distances and {n} slips (got {} and {})",
            ds.len(),
            slips.len()
        )));
    }
    Ok(())
}

/// The ranges of an input (σx, σy, φ): finite, |σ| ≤ 1e6, |φ|·max(a, b) ≤ 1e4.
pub(crate) fn check_input(tire: &Tire, v: [f64; 3]) -> Result<()> {
    for (name, x) in ["sx", "sy"].iter().zip(v) {
        if !(x.is_finite() && x.abs() <= 1e6) {
            return Err(invalid(name, x, "a finite number with |value| <= 1e6"));
        }
    }
    if !(v[2].is_finite() && v[2].abs() * tire.a.max(tire.b) <= 1e4) {
        return Err(invalid(
            "phi (1/m)",
            v[2],
            "finite, |phi| * max(a, b) <= 1e4",
        ));
    }
    Ok(())
}
