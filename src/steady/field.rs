//! The stress field inside the patch on a display grid (Figs. 11.11–11.13, 11.18–11.20,
//! 11.42): state, deflection e and stress t at each sample, and the separation line x_s(y).

use super::line::{solve_line, LineObserver};
use super::patch::{make_line, solve_unchecked, Discretization, SteadyResult};
use crate::error::{Error, Result};
use crate::model::Tire;
use crate::slip::Slip;

/// Adhesion or sliding at a point of the patch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZoneState {
    /// The bristle tip sticks to the road (11.56).
    Adhesion,
    /// The bristle tip slides (11.57).
    Sliding,
}

impl ZoneState {
    /// `adhesion` or `sliding` (the CSV contract).
    pub fn name(&self) -> &'static str {
        match self {
            ZoneState::Adhesion => "adhesion",
            ZoneState::Sliding => "sliding",
        }
    }
}

/// One sample of the field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldPoint {
    /// Longitudinal position x, m.
    pub x: f64,
    /// Lateral position y, m.
    pub y: f64,
    /// Adhesion or sliding.
    pub state: ZoneState,
    /// Bristle deflection e = (ex, ey), m.
    pub e: [f64; 2],
    /// Tangential stress t = K e (11.71), Pa.
    pub t: [f64; 2],
}

/// The field on a display grid plus the patch totals.
#[derive(Debug, Clone)]
pub struct Field {
    /// Samples, row by row (y ascending), x ascending within a row.
    pub points: Vec<FieldPoint>,
    /// The separation line: (y, x_s(y)) per row, x_s the first adhesion → sliding point
    /// (x0 where the line slides from its leading edge, −x0 where it never slides), m.
    pub separation: Vec<(f64, f64)>,
    /// Samples per row and rows.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// The patch totals at the solver's discretization.
    pub result: SteadyResult,
    /// The adhesion regions, every one (islands included), as bands across the width.
    pub zones: Vec<ZoneBand>,
}

/// One band of the patch across the width, y_lo ≤ y ≤ y_hi (m), with the intervals of x
/// (m) where its line adheres: the pictures draw every adhesion region's boundary from them.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneBand {
    /// Lower edge of the band, m.
    pub y_lo: f64,
    /// Upper edge of the band, m.
    pub y_hi: f64,
    /// Adhesion intervals (x_lo, x_hi), m, each x_lo < x_hi.
    pub adhesion: Vec<(f64, f64)>,
}

#[derive(Default)]
struct Recorder {
    adh: Vec<(f64, f64, [f64; 2])>,
    slide: Vec<Vec<(f64, [f64; 2])>>,
    open: bool,
}

impl LineObserver for Recorder {
    fn adhesion(&mut self, x_start: f64, x_end: f64, e0: [f64; 2]) {
        self.adh.push((x_start, x_end, e0));
    }
    fn sliding_node(&mut self, x: f64, s: [f64; 2]) {
        if !self.open {
            self.slide.push(Vec::new());
            self.open = true;
        }
        if let Some(z) = self.slide.last_mut() {
            z.push((x, s));
        }
    }
    fn sliding_end(&mut self) {
        self.open = false;
    }
}

/// Most samples a line (`nx`) and lines (`ny`) of a field's display grid.
pub const MAX_GRID: usize = 2000;

/// Samples the field on an `nx` × `ny` grid (cell centres across the width; on each row,
/// cell centres of [−x0(y), x0(y)]). nx, ny in 1..=[`MAX_GRID`].
pub fn field(
    tire: &Tire,
    slip: &Slip,
    disc: &Discretization,
    nx: usize,
    ny: usize,
) -> Result<Field> {
    tire.validate()?;
    slip.validate()?;
    disc.validate()?;
    for (name, v) in [("nx", nx), ("ny", ny)] {
        if !(1..=MAX_GRID).contains(&v) {
            return Err(Error::InvalidDiscretization {
                name: if name == "nx" { "nx" } else { "ny" },
                value: v,
                allowed: "1 to 2000",
            });
        }
    }
    let result = solve_unchecked(tire, slip, disc);
    // The display lines are marched with the steps the totals used (refined with --tol).
    let disc = &Discretization {
        steps: result.steps,
        ..*disc
    };
    let mu1 = tire.mu1();
    let mut points = Vec::with_capacity(nx * ny);
    let mut separation = Vec::with_capacity(ny);
    let mut zones = Vec::with_capacity(ny);
    let dy = 2.0 * tire.b / ny as f64;
    for j in 0..ny {
        let y = -tire.b + (j as f64 + 0.5) * 2.0 * tire.b / ny as f64;
        let line = make_line(tire, slip, disc, y);
        let mut rec = Recorder::default();
        let lf = solve_line(&line, &mut rec);
        separation.push((y, lf.xs));
        zones.push(ZoneBand {
            y_lo: y - 0.5 * dy,
            y_hi: y + 0.5 * dy,
            adhesion: rec
                .adh
                .iter()
                .filter(|&&(xa, xe, _)| xa > xe)
                .map(|&(xa, xe, _)| (xe, xa))
                .collect(),
        });
        let x0 = line.x0;
        let lx = slip.sx + slip.phi * y;
        for i in 0..nx {
            let x = -x0 + (i as f64 + 0.5) * 2.0 * x0 / nx as f64;
            let p = tire.p0 * (1.0 - (x / x0) * (x / x0));
            let adh = rec
                .adh
                .iter()
                .find(|&&(xa, xe, _)| x <= xa && x >= xe)
                .copied();
            let (state, e) = if let Some((xa, _, e0)) = adh {
                let d = x - xa;
                let e = [
                    e0[0] + lx * d,
                    e0[1] + slip.sy * d - 0.5 * slip.phi * (x * x - xa * xa),
                ];
                (ZoneState::Adhesion, e)
            } else {
                let s = sliding_direction(&rec.slide, x);
                let m = mu1 * p;
                (
                    ZoneState::Sliding,
                    [-m * s[0] / tire.kx, -m * s[1] / tire.ky],
                )
            };
            points.push(FieldPoint {
                x,
                y,
                state,
                e,
                t: [tire.kx * e[0], tire.ky * e[1]],
            });
        }
    }
    Ok(Field {
        points,
        separation,
        nx,
        ny,
        result,
        zones,
    })
}

/// Sliding direction at x, interpolated between the marcher's nodes.
fn sliding_direction(zones: &[Vec<(f64, [f64; 2])>], x: f64) -> [f64; 2] {
    let mut best: Option<[f64; 2]> = None;
    let mut best_d = f64::INFINITY;
    for z in zones {
        for w in z.windows(2) {
            let ((xa, sa), (xb, sb)) = (w[0], w[1]);
            if x <= xa && x >= xb {
                let f = if xa > xb { (xa - x) / (xa - xb) } else { 0.0 };
                let v = [sa[0] + f * (sb[0] - sa[0]), sa[1] + f * (sb[1] - sa[1])];
                let n = v[0].hypot(v[1]);
                return if n > 0.0 { [v[0] / n, v[1] / n] } else { sa };
            }
        }
        for &(xn, s) in z {
            let d = (xn - x).abs();
            if d < best_d {
                best_d = d;
                best = Some(s);
            }
        }
    }
    best.unwrap_or([1.0, 0.0])
}
