//! The tire action surface (sect. 11.5.1, Fig. 11.38): Fx, Fy, M_z over grids of slips,
//! in batches on whichever engine, streamed to CSV with bounded memory.
//!
//! # Grids and row order
//!
//! A grid axis is `A:B:N` — N evenly spaced values from A to B inclusive (A ≤ B) — or a
//! single value. The three axes are σx (or the practical slip κx), σy (or the slip angle
//! α in degrees) and φ (or the camber γ in degrees), converted with the documented
//! converters of [`crate::slip`]: σx = κx/(1 − κx), σy = (1 + σx) tan α,
//! φ = −sin γ (1 − ε_r)/r_r. Rows are written with φ outermost, then σx, then σy
//! innermost: row r = (k·Nx + i)·Ny + j.
//!
//! # CSV
//!
//! Header `sx,sy,phi,fx,fy,mz_d,mz,fz,fx_n,fy_n,trail,adhesion_fraction,err_est,err_est_mz`
//! followed by the input columns that were used instead of σ/φ (`kappa`, `alpha_deg`,
//! `gamma_deg`). `err_est` (N) and `err_est_mz` (N·m) are each point's estimate of its own
//! discretization error ([`SteadyResult::err_est`]), empty with `--no-estimate`. Numbers
//! are written in their shortest round-trip form (exponent form below 1e-5 and from 1e16);
//! `trail` is empty where |F_y| < 1e-5 F_z.

use crate::error::{Error, Result};
use crate::model::Tire;
use crate::number::num;
use crate::schema::Column;
use crate::slip::Slip;
use crate::steady::engine::Solver;
use crate::steady::{Discretization, SteadyResult, STEADY_COLUMNS};
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// Most values on one axis.
pub const MAX_AXIS: usize = 100_000;
/// Most points in one grid.
pub const MAX_POINTS: usize = 100_000_000;
/// Most points in one chunk.
pub const MAX_CHUNK: usize = 1 << 22;

/// N evenly spaced values from `from` to `to` inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// First value.
    pub from: f64,
    /// Last value (≥ from).
    pub to: f64,
    /// Number of values, 1..=MAX_AXIS.
    pub n: usize,
}

impl Range {
    /// A single value.
    pub fn single(v: f64) -> Range {
        Range {
            from: v,
            to: v,
            n: 1,
        }
    }

    /// Parses `A:B:N` or `V`; `name` is the option for messages.
    pub fn parse(name: &str, s: &str) -> Result<Range> {
        let bad = |reason: String| Error::InvalidGrid {
            name: name.into(),
            value: s.into(),
            reason,
        };
        let parts: Vec<&str> = s.split(':').collect();
        let num = |t: &str, what: &str| -> Result<f64> {
            let v: f64 = t
                .trim()
                .parse()
                .map_err(|_| bad(format!("{what} `{t}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(format!("{what} must be finite")))
            }
        };
        let r = match parts.as_slice() {
            [v] => Range::single(num(v, "value")?),
            [a, b, n] => {
                let n: usize = n.trim().parse().map_err(|_| {
                    bad(format!(
                        "N `{n}` is not a whole number (allowed 1 to {MAX_AXIS})"
                    ))
                })?;
                Range {
                    from: num(a, "A")?,
                    to: num(b, "B")?,
                    n,
                }
            }
            _ => return Err(bad("expected A:B:N or a single value".into())),
        };
        r.check().map_err(bad)?;
        Ok(r)
    }

    fn check(&self) -> std::result::Result<(), String> {
        if !(self.from.is_finite() && self.to.is_finite()) {
            return Err("values must be finite".into());
        }
        if self.n == 0 || self.n > MAX_AXIS {
            return Err(format!(
                "N = {} is out of range: allowed 1 to {MAX_AXIS}",
                self.n
            ));
        }
        if self.from > self.to {
            return Err(format!(
                "A = {} > B = {}: give the range in increasing order",
                num(self.from),
                num(self.to)
            ));
        }
        if self.n == 1 && self.from != self.to {
            return Err("N = 1 needs A = B (or give a single value)".into());
        }
        Ok(())
    }

    /// All N values, in order (see [`Range::value`]).
    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }

    /// The i-th value (exactly `from` and `to` at the ends). Interior values are rounded to
    /// 15 significant digits, so that `-0.3:0.3:61` gives −0.28, not −0.27999999999999997: the
    /// value solved is the value written.
    pub fn value(&self, i: usize) -> f64 {
        if self.n <= 1 || i == 0 {
            self.from
        } else if i + 1 == self.n {
            self.to
        } else {
            let t = i as f64 / (self.n - 1) as f64;
            let raw = self.from * (1.0 - t) + self.to * t;
            let v: f64 = format!("{raw:.14e}").parse().unwrap_or(raw);
            // Rounding cannot cross the neighbours (their spacing is far above 1e-15 relative).
            v + 0.0
        }
    }
}

/// What the x axis of the grid holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum XAxis {
    /// Theoretical slip σx.
    Sigma(Range),
    /// Practical slip κx (< 1).
    Kappa(Range),
}

/// What the y axis holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YAxis {
    /// Theoretical slip σy.
    Sigma(Range),
    /// Slip angle α in degrees (|α| < 90); positive α gives negative Fy.
    AlphaDeg(Range),
}

/// What the third axis holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ZAxis {
    /// Spin slip φ, 1/m.
    Phi(Range),
    /// Camber γ in degrees, with no yaw rate (2.68').
    GammaDeg(Range),
}

/// A slip grid, optionally over several vertical loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// σx or κx.
    pub x: XAxis,
    /// σy or α.
    pub y: YAxis,
    /// φ or γ.
    pub z: ZAxis,
    /// The vertical loads F_z, N (outermost in the row order; each > 0, and the tire needs
    /// a load model: [`Tire::at_load`]), or `None`: the tire's own load.
    pub fz: Option<Range>,
}

/// The inputs of one grid point in the user's variables (κx, α in degrees, γ in degrees
/// where those were given).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// κx where the x axis is κx.
    pub kappa: Option<f64>,
    /// α in degrees where the y axis is α.
    pub alpha_deg: Option<f64>,
    /// γ in degrees where the third axis is γ.
    pub gamma_deg: Option<f64>,
}

impl Grid {
    fn ranges(&self) -> (Range, Range, Range) {
        let x = match self.x {
            XAxis::Sigma(r) | XAxis::Kappa(r) => r,
        };
        let y = match self.y {
            YAxis::Sigma(r) | YAxis::AlphaDeg(r) => r,
        };
        let z = match self.z {
            ZAxis::Phi(r) | ZAxis::GammaDeg(r) => r,
        };
        (x, y, z)
    }

    /// (Nx, Ny, Nz).
    pub fn shape(&self) -> (usize, usize, usize) {
        let (x, y, z) = self.ranges();
        (x.n, y.n, z.n)
    }

    /// Number of points at one load (Nx·Ny·Nz).
    pub fn per_load(&self) -> usize {
        let (a, b, c) = self.shape();
        a * b * c
    }

    /// Number of loads (1 without a load axis).
    pub fn loads(&self) -> usize {
        self.fz.map_or(1, |r| r.n)
    }

    /// The loads of the load axis, N (`None` without one).
    pub fn load_values(&self) -> Option<Vec<f64>> {
        self.fz.map(|r| r.values())
    }

    /// The load index of row r (0 without a load axis).
    pub fn load_of(&self, r: usize) -> usize {
        r / self.per_load().max(1)
    }

    /// Number of points (every load).
    pub fn len(&self) -> usize {
        self.per_load() * self.loads()
    }

    /// The tire at each load of the grid (the tire itself without a load axis).
    pub fn tires(&self, tire: &Tire) -> Result<Vec<Tire>> {
        tires_at(tire, self.fz)
    }

    /// Whether the grid is empty (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Checks ranges, the total size and the converters' domains.
    pub fn validate(&self) -> Result<()> {
        let (x, y, z) = self.ranges();
        for (name, r) in [(self.x_name(), x), (self.y_name(), y), (self.z_name(), z)] {
            r.check().map_err(|reason| Error::InvalidGrid {
                name: name.into(),
                value: range_text(r),
                reason,
            })?;
        }
        if let Some(f) = self.fz {
            check_loads(f)?;
        }
        let total =
            x.n.saturating_mul(y.n)
                .saturating_mul(z.n)
                .saturating_mul(self.loads());
        if total > MAX_POINTS {
            return Err(Error::InvalidGrid {
                name: "sx/sy/phi/fz".into(),
                value: format!("{} x {} x {} x {}", x.n, y.n, z.n, self.loads()),
                reason: format!("{total} points: allowed at most {MAX_POINTS}"),
            });
        }
        if let XAxis::Kappa(r) = self.x {
            if r.to >= 1.0 {
                return Err(Error::InvalidGrid {
                    name: "kappa".into(),
                    value: range_text(r),
                    reason: "practical slip must be < 1".into(),
                });
            }
        }
        if let XAxis::Sigma(r) = self.x {
            if matches!(self.y, YAxis::AlphaDeg(_)) && r.from <= -1.0 {
                return Err(Error::InvalidGrid {
                    name: "sx".into(),
                    value: range_text(r),
                    reason: "with --alpha-deg, sigma_x must be > -1".into(),
                });
            }
        }
        if let YAxis::AlphaDeg(r) = self.y {
            if r.from <= -90.0 || r.to >= 90.0 {
                return Err(Error::InvalidGrid {
                    name: "alpha-deg".into(),
                    value: range_text(r),
                    reason: "slip angle must be within (-90, 90) degrees".into(),
                });
            }
        }
        Ok(())
    }

    /// Checks that every point of the grid is a slip within its range for `tire` (the
    /// converters are monotone, so the corners bound the grid).
    /// With a load axis every load's tire is checked (and the load model at every load).
    pub fn validate_for(&self, tire: &Tire) -> Result<()> {
        self.checked_tires(tire).map(|_| ())
    }

    /// The tire at each load ([`Grid::tires`]), each checked as [`Grid::validate_for`] does.
    pub fn checked_tires(&self, tire: &Tire) -> Result<Vec<Tire>> {
        let tires = self.tires(tire)?;
        for t in &tires {
            self.corners_for(t)?;
        }
        Ok(tires)
    }

    fn corners_for(&self, tire: &Tire) -> Result<()> {
        let (nx, ny, nz) = self.shape();
        for k in [0, nz - 1] {
            for i in [0, nx - 1] {
                for j in [0, ny - 1] {
                    let (s, _) = self.point(tire, k, i, j);
                    s.validate_for(tire).map_err(|e| Error::InvalidGrid {
                        name: format!("{}/{}/{}", self.x_name(), self.y_name(), self.z_name()),
                        value: format!("corner (sx, sy, phi) = ({}, {}, {})", s.sx, s.sy, s.phi),
                        reason: e.to_string(),
                    })?;
                }
            }
        }
        Ok(())
    }

    fn x_name(&self) -> &'static str {
        match self.x {
            XAxis::Sigma(_) => "sx",
            XAxis::Kappa(_) => "kappa",
        }
    }
    fn y_name(&self) -> &'static str {
        match self.y {
            YAxis::Sigma(_) => "sy",
            YAxis::AlphaDeg(_) => "alpha-deg",
        }
    }
    fn z_name(&self) -> &'static str {
        match self.z {
            ZAxis::Phi(_) => "phi",
            ZAxis::GammaDeg(_) => "gamma-deg",
        }
    }

    /// (k, i, j) of row r (at its load: [`Grid::load_of`]).
    pub fn index(&self, r: usize) -> (usize, usize, usize) {
        let (nx, ny, nz) = self.shape();
        let r = r % (nx * ny * nz).max(1);
        (r / (nx * ny), (r / ny) % nx, r % ny)
    }

    /// The slip point at (k, i, j) and the user's inputs there.
    pub fn point(&self, tire: &Tire, k: usize, i: usize, j: usize) -> (Slip, Inputs) {
        let (x, y, z) = self.ranges();
        self.convert(tire, x.value(i), y.value(j), z.value(k))
    }

    /// Every axis's values, (x, y, z), computed once (each is rounded, see
    /// [`Range::value`]): what a batch indexes instead of recomputing them per point.
    pub fn axis_values(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (x, y, z) = self.ranges();
        (x.values(), y.values(), z.values())
    }

    /// The slip point for the axis values (x, y, z) in the grid's variables (σx or κx, σy
    /// or α in degrees, φ or γ in degrees) and the user's inputs there.
    pub fn convert(&self, tire: &Tire, x: f64, y: f64, z: f64) -> (Slip, Inputs) {
        let mut inp = Inputs::default();
        let sx = match self.x {
            XAxis::Sigma(_) => x,
            XAxis::Kappa(_) => {
                inp.kappa = Some(x);
                x / (1.0 - x)
            }
        };
        let sy = match self.y {
            YAxis::Sigma(_) => y,
            YAxis::AlphaDeg(_) => {
                inp.alpha_deg = Some(y);
                (1.0 + sx) * y.to_radians().tan()
            }
        };
        let phi = match self.z {
            ZAxis::Phi(_) => z,
            ZAxis::GammaDeg(_) => {
                inp.gamma_deg = Some(z);
                -z.to_radians().sin() * (1.0 - tire.eps_r) / tire.rr
            }
        };
        (Slip::new(sx, sy, phi), inp)
    }

    /// The columns of the grid's rows: the steady row's ([`STEADY_COLUMNS`]), then the
    /// user's variables where the grid is in them (kappa, alpha_deg, gamma_deg).
    pub fn columns(&self) -> Vec<Column> {
        let mut c = STEADY_COLUMNS.to_vec();
        if matches!(self.x, XAxis::Kappa(_)) {
            c.push(INPUT_COLUMNS[0]);
        }
        if matches!(self.y, YAxis::AlphaDeg(_)) {
            c.push(INPUT_COLUMNS[1]);
        }
        if matches!(self.z, ZAxis::GammaDeg(_)) {
            c.push(INPUT_COLUMNS[2]);
        }
        c
    }

    /// The CSV header (the names of [`Grid::columns`]).
    pub fn header(&self) -> String {
        crate::schema::header(&self.columns())
    }

    /// The grid as JSON (for the sidecar).
    pub fn to_json(&self) -> serde_json::Value {
        let r = |r: Range| serde_json::json!({"from": r.from, "to": r.to, "n": r.n});
        let (x, y, z) = self.ranges();
        // The keys are the CSV's column names.
        let col = |n: &str| n.replace('-', "_");
        let mut v = serde_json::json!({
            col(self.x_name()): r(x),
            col(self.y_name()): r(y),
            col(self.z_name()): r(z),
            "points": self.len(),
            "order": "phi (or gamma) outermost, then sx (or kappa), then sy (or alpha) innermost: row = (k*Nx + i)*Ny + j",
        });
        if let Some(f) = self.fz {
            v["fz"] = r(f);
            v["order"] = serde_json::json!(
                "fz outermost, then phi (or gamma), then sx (or kappa), then sy (or alpha) innermost: row = ((l*Nz + k)*Nx + i)*Ny + j"
            );
        }
        v
    }
}

/// `A:B:N` of a range.
fn range_text(r: Range) -> String {
    format!("{}:{}:{}", num(r.from), num(r.to), r.n)
}

/// Checks a load axis: a well-formed range of loads in (0, 1e8] N; the error names `--fz`.
fn check_loads(f: Range) -> Result<()> {
    let bad = |reason: String| Error::InvalidGrid {
        name: "fz".into(),
        value: range_text(f),
        reason,
    };
    f.check().map_err(bad)?;
    if f.from <= 0.0 || f.to > 1e8 {
        return Err(bad("loads must be within (0, 1e8] N".into()));
    }
    Ok(())
}

/// The tire at each load of the load axis `fz`, checked ([`Tire::at_load`]; the error names
/// `--fz`), or the tire itself without one.
pub fn tires_at(tire: &Tire, fz: Option<Range>) -> Result<Vec<Tire>> {
    let Some(f) = fz else {
        return Ok(vec![tire.clone()]);
    };
    check_loads(f)?;
    tire.at_loads(&f.values()).map_err(|e| Error::InvalidGrid {
        name: "fz".into(),
        value: range_text(f),
        reason: e.to_string(),
    })
}

/// The columns of the user's variables of a grid in practical slip, slip angle or camber
/// (after [`STEADY_COLUMNS`], those of the grid's axes: [`Grid::columns`]).
pub const INPUT_COLUMNS: [Column; 3] = [
    Column::new("kappa", "1", "practical longitudinal slip κ (11.24)"),
    Column::new("alpha_deg", "deg", "slip angle α (11.25)"),
    Column::new("gamma_deg", "deg", "camber angle γ (sect. 11.1.9)"),
];

/// The values of one surface row, in the order of [`Grid::columns`]: the steady row
/// ([`SteadyResult::row`]), then the user's variables the grid is in (`None`: an empty cell).
pub fn row_values(s: &Slip, inp: &Inputs, r: &SteadyResult) -> Vec<Option<f64>> {
    row_cells(s, inp, r).collect()
}

/// The cells of [`row_values`], without collecting them (the CSV writer's, per row).
fn row_cells(s: &Slip, inp: &Inputs, r: &SteadyResult) -> impl Iterator<Item = Option<f64>> {
    let inputs = [inp.kappa, inp.alpha_deg, inp.gamma_deg];
    r.row(s)
        .into_iter()
        .chain(inputs.into_iter().flatten().map(Some))
}

/// Writes one CSV row (the values of [`row_values`]).
pub fn write_row(
    w: &mut dyn Write,
    s: &Slip,
    inp: &Inputs,
    r: &SteadyResult,
) -> std::io::Result<()> {
    crate::schema::write_cells(w, row_cells(s, inp, r), true)?;
    writeln!(w)
}

/// The CSV rows of a chunk, formatted in parallel (rayon) and concatenated in order: the
/// bytes do not depend on the thread count.
pub fn format_rows(pts: &[(Slip, Inputs)], res: &[SteadyResult]) -> Vec<u8> {
    use rayon::prelude::*;
    let parts: Vec<Vec<u8>> = pts
        .par_chunks(2048)
        .zip(res.par_chunks(2048))
        .map(|(p, r)| {
            let mut buf = Vec::with_capacity(p.len() * 200);
            for ((s, i), r) in p.iter().zip(r) {
                // Writing into a Vec cannot fail.
                let _ = write_row(&mut buf, s, i, r);
            }
            buf
        })
        .collect();
    parts.concat()
}

/// The rows of shard `k` of `n` (1 ≤ k ≤ n) of a grid of `total` rows: the k-th of n
/// contiguous slices of the row order, ⌊(k−1)·total/n⌋ … ⌊k·total/n⌋ (sizes differ by at
/// most one; their union is every row, once).
pub fn shard_rows(total: usize, k: usize, n: usize) -> std::ops::Range<usize> {
    let at = |i: usize| ((i as u128 * total as u128) / n.max(1) as u128) as usize;
    at(k.saturating_sub(1))..at(k)
}

/// A surface run as the command line and Python ask for it: the grid, the rows of its row
/// order to solve (all of them, a shard: [`shard_rows`], or a slice), the discretization, and
/// the points per chunk handed to the engine.
#[derive(Debug, Clone)]
pub struct Request {
    /// The axes.
    pub grid: Grid,
    /// The rows of the grid's row order to solve.
    pub rows: std::ops::Range<usize>,
    /// The discretization of every point.
    pub disc: Discretization,
    /// Points per chunk (1 ..= [`MAX_CHUNK`]); memory is bounded by the chunk, not the grid.
    pub chunk: usize,
}

impl Request {
    /// Every row of `grid` on `disc`, in chunks of `chunk` points.
    pub fn new(grid: Grid, disc: Discretization, chunk: usize) -> Request {
        let rows = 0..grid.len();
        Request {
            grid,
            rows,
            disc,
            chunk,
        }
    }

    /// Runs the rows in chunks: `sink` receives each [`Chunk`] in row order (a chunk holds
    /// rows of one load); `progress` the number of rows done since `rows.start`. Every input
    /// is checked first (the grid, the grid for this tire at each load, the tire, the
    /// discretization). `cancel` is checked between chunks: once set, the run stops with
    /// [`Error::Interrupted`].
    pub fn run<S, P>(
        &self,
        tire: &Tire,
        solver: &mut dyn Solver,
        cancel: &AtomicBool,
        mut sink: S,
        mut progress: P,
    ) -> Result<()>
    where
        S: FnMut(Chunk<'_>) -> Result<()>,
        P: FnMut(usize),
    {
        let Request {
            grid,
            rows,
            disc,
            chunk,
        } = self;
        let (rows, chunk) = (rows.clone(), *chunk);
        grid.validate()?;
        tire.validate()?;
        let tires = grid.checked_tires(tire)?;
        disc.validate()?;
        let total = rows.end.min(grid.len());
        let chunk = chunk.clamp(1, MAX_CHUNK);
        let per_load = grid.per_load();
        let (xs, ys, zs) = grid.axis_values();
        let first = rows.start.min(total);
        let mut start = first;
        let mut pts: Vec<(Slip, Inputs)> = Vec::with_capacity(chunk.min(total));
        let mut slips: Vec<Slip> = Vec::with_capacity(chunk.min(total));
        while start < total {
            if cancel.load(Ordering::Relaxed) {
                return Err(Error::Interrupted);
            }
            let load = grid.load_of(start);
            let tire = &tires[load];
            // A chunk ends at its load's last row.
            let end = (start + chunk).min(total).min((load + 1) * per_load);
            {
                use rayon::prelude::*;
                (start..end)
                    .into_par_iter()
                    .map(|r| {
                        let (k, i, j) = grid.index(r);
                        grid.convert(tire, xs[i], ys[j], zs[k])
                    })
                    .collect_into_vec(&mut pts);
            }
            slips.clear();
            slips.extend(pts.iter().map(|p| p.0));
            let res = solver.solve_batch(tire, disc, &slips)?;
            for (r, (s, _)) in res.iter().zip(&pts) {
                r.check_finite(s)?;
            }
            sink(Chunk {
                tire,
                start,
                pts: &pts,
                res: &res,
                fallbacks: solver.fallbacks(),
                tol_fallbacks: solver.tol_fallbacks(),
            })?;
            start = end;
            progress(start - first);
        }
        Ok(())
    }
}

/// One chunk of a surface run, as [`Request::run`] hands it to its sink.
pub struct Chunk<'a> {
    /// The tire at the chunk's load.
    pub tire: &'a Tire,
    /// Its first row (a global row index).
    pub start: usize,
    /// Its points and the user's inputs there, in row order.
    pub pts: &'a [(Slip, Inputs)],
    /// Their results.
    pub res: &'a [SteadyResult],
    /// How many of its points the engine handed to the CPU reference.
    pub fallbacks: usize,
    /// How many of those for the tolerance.
    pub tol_fallbacks: usize,
}
