//! The pictures of `bristle surface`: Figs. 11.28–11.30 and 11.35–11.38 of the chapter,
//! drawn from lines of the grid kept while the rows stream past (memory ∝ Nx + Ny).

use super::svg::fmt;
use crate::error::Result;
use crate::model::Tire;
use crate::render::plot::{family_colour, surface_view, LinePlot, Mesh3, Series};
use crate::slip::Slip;
use crate::steady::engine::Solver;
use crate::steady::{Discretization, SteadyResult};
use crate::surface::{Chunk, Grid, XAxis, YAxis, ZAxis};

/// Up to 7 evenly spaced indices of 0..n, both ends included.
fn select(n: usize) -> Vec<usize> {
    if n <= 7 {
        (0..n).collect()
    } else {
        (0..7).map(|t| (t * (n - 1) + 3) / 6).collect()
    }
}

/// The indices of 0..n the action surface's mesh takes: every s-th with at most
/// `lines` − 1 intervals, and the last.
fn mesh_select(n: usize, lines: usize) -> Vec<usize> {
    let stride = n.saturating_sub(1).div_ceil(lines - 1).max(1);
    let mut v: Vec<usize> = (0..n).step_by(stride).collect();
    if v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}

/// Points on each line of constant slip angle (Fig. 11.30), solved for the picture.
pub const ALPHA_POINTS: usize = 121;

/// At most this many mesh lines each way on the action surface (from the grid's own lines).
pub const MESH_LINES: usize = 41;
/// At most this many points on the action surface's curve when the grid has one row.
pub const CURVE_POINTS: usize = 401;

/// The (x, y) a picture draws of a point.
type PtXy = fn(&Pt) -> (f64, f64);

#[derive(Clone, Copy)]
struct Pt {
    x: f64,
    y: f64,
    r: SteadyResult,
}

/// Every file name a plot of the action surface can have (SVG, and PNG with `--png`): what
/// a plot directory may hold from an earlier run (removed there when a run does not write it).
pub const PLOT_NAMES: &[&str] = &[
    "fy_vs_sy.svg",
    "fy_vs_sy.png",
    "mz_vs_sy.svg",
    "mz_vs_sy.png",
    "gough.svg",
    "gough.png",
    "friction_circle_sy.svg",
    "friction_circle_sy.png",
    "mz_vs_fx.svg",
    "mz_vs_fx.png",
    "friction_circle_alpha.svg",
    "friction_circle_alpha.png",
    "action_surface.svg",
    "action_surface.png",
    "fy_vs_sy_loads.svg",
    "fy_vs_sy_loads.png",
    "mz_vs_sy_loads.svg",
    "mz_vs_sy_loads.png",
    "fx_vs_sx_loads.svg",
    "fx_vs_sx_loads.png",
];

/// Keeps the grid lines the plots need (at the first value of the third axis and the first
/// load; with a load axis, also one line each way per selected load: the families per load).
pub struct PlotCollector {
    grid: Grid,
    sel_x: Vec<usize>,
    sel_y: Vec<usize>,
    /// For each selected i: points along j.
    along_y: Vec<Vec<Pt>>,
    /// For each selected j: points along i.
    along_x: Vec<Vec<Pt>>,
    /// The mesh of the action surface: indices along i and j, and (Fx, Fy, Mz) row-major.
    mesh_x: Vec<usize>,
    mesh_y: Vec<usize>,
    mesh: Vec<[f64; 3]>,
    /// The loads of the load axis (empty without one) and those drawn.
    loads: Vec<f64>,
    sel_l: Vec<usize>,
    /// The grid's x and y indices nearest to zero slip: the lines drawn per load.
    i0: usize,
    j0: usize,
    /// Per selected load: points along j at i0, along i at j0.
    load_y: Vec<Vec<Pt>>,
    load_x: Vec<Vec<Pt>>,
}

/// The index of the value nearest to zero.
fn nearest_zero(values: &[f64]) -> usize {
    (0..values.len())
        .min_by(|&a, &b| values[a].abs().total_cmp(&values[b].abs()))
        .unwrap_or(0)
}

/// A line plot as (file name, SVG): its title, (x label, y label), series, equal axes.
fn picture(
    name: &str,
    title: String,
    (xlabel, ylabel): (&str, &str),
    series: Vec<Series>,
    equal_aspect: bool,
) -> (String, String) {
    let plot = LinePlot {
        title,
        xlabel: xlabel.into(),
        ylabel: ylabel.into(),
        series,
        equal_aspect,
    };
    (name.to_string(), plot.to_svg())
}

/// "σy = 0.1", "α = 2°".
fn value_text(name: &str, v: f64) -> String {
    if name == "α" {
        format!("α = {}°", fmt(v))
    } else {
        format!("{name} = {}", fmt(v))
    }
}

impl PlotCollector {
    /// A collector for `grid`.
    pub fn new(grid: &Grid) -> PlotCollector {
        let (nx, ny, _) = grid.shape();
        let sel_x = select(nx);
        let sel_y = select(ny);
        let lines = |other: usize| if other > 1 { MESH_LINES } else { CURVE_POINTS };
        let (mesh_x, mesh_y) = (mesh_select(nx, lines(ny)), mesh_select(ny, lines(nx)));
        let loads = grid.load_values().unwrap_or_default();
        let sel_l = if loads.len() > 1 {
            select(loads.len())
        } else {
            vec![]
        };
        let (xs, ys, _) = grid.axis_values();
        PlotCollector {
            grid: *grid,
            i0: nearest_zero(&xs),
            j0: nearest_zero(&ys),
            load_y: vec![Vec::with_capacity(ny); sel_l.len()],
            load_x: vec![Vec::with_capacity(nx); sel_l.len()],
            loads,
            sel_l,
            mesh: vec![[f64::NAN; 3]; mesh_x.len() * mesh_y.len()],
            mesh_x,
            mesh_y,
            along_y: vec![Vec::with_capacity(ny); sel_x.len()],
            along_x: vec![Vec::with_capacity(nx); sel_y.len()],
            sel_x,
            sel_y,
        }
    }

    /// Takes the rows of a chunk.
    pub fn take(&mut self, c: &Chunk<'_>) {
        let load = self.grid.load_of(c.start);
        let family = self.sel_l.iter().position(|&l| l == load);
        for (n, ((s, inp), r)) in c.pts.iter().zip(c.res).enumerate() {
            let (k, i, j) = self.grid.index(c.start + n);
            if k != 0 {
                continue;
            }
            let p = Pt {
                x: inp.kappa.unwrap_or(s.sx),
                y: inp.alpha_deg.unwrap_or(s.sy),
                r: *r,
            };
            if let Some(f) = family {
                if i == self.i0 {
                    self.load_y[f].push(p);
                }
                if j == self.j0 {
                    self.load_x[f].push(p);
                }
            }
            if load != 0 {
                continue;
            }
            if let Some(a) = self.sel_x.iter().position(|&v| v == i) {
                self.along_y[a].push(p);
            }
            if let Some(b) = self.sel_y.iter().position(|&v| v == j) {
                self.along_x[b].push(p);
            }
            if let (Ok(a), Ok(b)) = (self.mesh_x.binary_search(&i), self.mesh_y.binary_search(&j)) {
                self.mesh[a * self.mesh_y.len() + b] = [r.fx, r.fy, r.mz];
            }
        }
    }

    fn labels(&self) -> (&'static str, &'static str, String) {
        let xl = match self.grid.x {
            XAxis::Sigma(_) => "σx",
            XAxis::Kappa(_) => "κx",
        };
        let yl = match self.grid.y {
            YAxis::Sigma(_) => "σy",
            YAxis::AlphaDeg(_) => "α",
        };
        let mut z = self.third_axis_text();
        if let Some(f) = self.loads.first() {
            z.push_str(&format!(", Fz = {} N", fmt(*f)));
        }
        (xl, yl, z)
    }

    /// The dashed secondary curves of a plot, grey, each labelled at its end, the first
    /// with the legend entry that says so: lines of constant y running along x
    /// (`along_x`, `const_y`) or of constant x running along y.
    fn secondary(
        &self,
        lines: &[Vec<Pt>],
        const_y: bool,
        xy: impl Fn(&Pt) -> (f64, f64),
    ) -> Vec<Series> {
        let (xl, yl, _) = self.labels();
        let (name, along) = if const_y { (yl, xl) } else { (xl, yl) };
        let value = |p: &Pt| if const_y { p.y } else { p.x };
        let end = |p: &Pt| if const_y { p.x } else { p.y };
        lines
            .iter()
            .enumerate()
            .map(|(n, line)| Series {
                label: match (n, line.last()) {
                    (0, Some(p)) => format!(
                        "{name} const. (dashed), labelled at {}",
                        value_text(along, end(p))
                    ),
                    _ => String::new(),
                },
                points: line.iter().map(&xy).collect(),
                dashed: true,
                colour: "#666".into(),
                end_label: line.first().map(|p| value_text(name, value(p))),
            })
            .collect()
    }

    /// Renders every picture the grid supports: (file name, SVG). Lines of constant slip
    /// angle (Fig. 11.30) are solved here, on `solver`, unless the grid is in α already.
    pub fn render(
        &self,
        tire: &Tire,
        disc: &Discretization,
        solver: &mut dyn Solver,
    ) -> Result<Vec<(String, String)>> {
        let (nx, ny, _) = self.grid.shape();
        let (xl, yl, zt) = self.labels();
        let mut out = Vec::new();
        if ny >= 2 {
            out.extend(self.along_y_pictures(nx >= 2));
        }
        if nx >= 2 {
            out.extend(self.along_x_pictures(ny >= 2));
            out.push((
                "friction_circle_alpha.svg".to_string(),
                self.alpha_lines(tire, disc, solver)?.to_svg(),
            ));
        }
        if nx >= 2 || ny >= 2 {
            // Fig. 11.38: the action surface (Fx, Fy, Mz) over the grid's mesh.
            let what = match (nx >= 2, ny >= 2) {
                (true, true) => format!("over the {xl}–{yl} grid"),
                (true, false) => format!("along {xl}"),
                _ => format!("along {yl}"),
            };
            out.push((
                "action_surface.svg".to_string(),
                surface_view(
                    &format!("Fig. 11.38: tire action surface {what}; {zt}"),
                    ["Fx (N)", "Fy (N)", "Mz (N·m)"],
                    &Mesh3 {
                        rows: self.mesh_x.len(),
                        cols: self.mesh_y.len(),
                        points: self.mesh.clone(),
                    },
                ),
            ));
        }
        out.extend(self.load_pictures(nx >= 2, ny >= 2));
        Ok(out)
    }

    /// "φ = 0.5 1/m" or "γ = 2°": the third axis at its first value (where the pictures are).
    fn third_axis_text(&self) -> String {
        match self.grid.z {
            ZAxis::Phi(r) => format!("φ = {} 1/m", fmt(r.value(0))),
            ZAxis::GammaDeg(r) => format!("γ = {}°", fmt(r.value(0))),
        }
    }

    /// With a load axis: Fy and Mz along σy (or α) at the σx nearest zero, and Fx along σx
    /// (or κ) at the σy nearest zero, one curve per load (at most 7 loads).
    fn load_pictures(&self, along_x: bool, along_y: bool) -> Vec<(String, String)> {
        if self.sel_l.is_empty() {
            return vec![];
        }
        let (xl, yl, _) = self.labels();
        let z = self.third_axis_text();
        let (xs, ys, _) = self.grid.axis_values();
        let per_load = |lines: &[Vec<Pt>], xy: PtXy| -> Vec<Series> {
            lines
                .iter()
                .zip(&self.sel_l)
                .enumerate()
                .map(|(a, (line, &l))| Series {
                    label: format!("Fz = {} N", fmt(self.loads[l])),
                    points: line.iter().map(xy).collect(),
                    dashed: false,
                    colour: family_colour(a, lines.len()),
                    end_label: None,
                })
                .collect()
        };
        let yunit = if yl == "α" { "α (deg)" } else { "σy (-)" };
        let xunit = if xl == "κx" { "κx (-)" } else { "σx (-)" };
        let mut out = Vec::new();
        if along_y {
            let at = format!("{}; {z}", value_text(xl, xs[self.i0]));
            let outputs: [(&str, &str, &str, PtXy); 2] = [
                ("fy_vs_sy_loads.svg", "Fy", "Fy (N)", |p| (p.y, p.r.fy)),
                ("mz_vs_sy_loads.svg", "Mz", "Mz (N·m)", |p| (p.y, p.r.mz)),
            ];
            for (file, name, unit, xy) in outputs {
                out.push(picture(
                    file,
                    format!("{name} vs {yl}, one curve per load; {at}"),
                    (yunit, unit),
                    per_load(&self.load_y, xy),
                    false,
                ));
            }
        }
        if along_x {
            let at = format!("{}; {z}", value_text(yl, ys[self.j0]));
            out.push(picture(
                "fx_vs_sx_loads.svg",
                format!("Fx vs {xl}, one curve per load; {at}"),
                (xunit, "Fx (N)"),
                per_load(&self.load_x, |p| (p.x, p.r.fx)),
                false,
            ));
        }
        out
    }

    /// One series a line of `lines`, coloured by its place in the family, labelled by
    /// `label` of its first point, through the points `xy`.
    fn family(
        lines: &[Vec<Pt>],
        label: impl Fn(&Pt) -> String,
        xy: impl Fn(&Pt) -> (f64, f64),
        dashed: bool,
    ) -> Vec<Series> {
        lines
            .iter()
            .enumerate()
            .map(|(a, line)| Series {
                label: line.first().map_or_else(String::new, &label),
                points: line.iter().map(&xy).collect(),
                dashed,
                colour: family_colour(a, lines.len()),
                end_label: None,
            })
            .collect()
    }

    /// The pictures along σy (or α) at constant σx (or κ): Figs. 11.28, 11.35, 11.37 (with
    /// the lines along σx dashed in the Gough plot where `cross`).
    fn along_y_pictures(&self, cross: bool) -> Vec<(String, String)> {
        let (xl, yl, zt) = self.labels();
        let yunit = if yl == "α" { "α (deg)" } else { "σy (-)" };
        let lines = &self.along_y;
        let at_x = |what: &'static str| move |p: &Pt| format!("{what}, {xl} = {}", fmt(p.x));
        // Fig. 11.28: Fy and Fx versus σy at constant σx (the two of a line side by side).
        let fy = Self::family(lines, at_x("Fy"), |p| (p.y, p.r.fy), false);
        let fx = Self::family(lines, at_x("Fx"), |p| (p.y, p.r.fx), true);
        let forces = fy.into_iter().zip(fx).flat_map(|(a, b)| [a, b]).collect();
        let value = |p: &Pt| value_text(xl, p.x);
        // Fig. 11.37: Gough plot, Fy versus −Mz.
        let mut gough = Self::family(lines, value, |p| (-p.r.mz, p.r.fy), false);
        if cross {
            gough.extend(self.secondary(&self.along_x, true, |p| (-p.r.mz, p.r.fy)));
        }
        let gough_title = if cross {
            format!("Fig. 11.37 Gough plot: Fy vs −Mz; solid {xl}, dashed {yl} const.; {zt}")
        } else {
            format!("Fig. 11.37 Gough plot: Fy vs −Mz at constant {xl}; {zt}")
        };
        vec![
            picture(
                "fy_vs_sy.svg",
                format!("Fig. 11.28: Fy (solid) and Fx (dashed) vs {yl}; {zt}"),
                (yunit, "force (N)"),
                forces,
                false,
            ),
            // Fig. 11.35: Mz versus σy at constant σx.
            picture(
                "mz_vs_sy.svg",
                format!("Fig. 11.35: Mz vs {yl} at constant {xl}; {zt}"),
                (yunit, "Mz (N·m)"),
                Self::family(lines, value, |p| (p.y, p.r.mz), false),
                false,
            ),
            picture(
                "gough.svg",
                gough_title,
                ("−Mz (N·m)", "Fy (N)"),
                gough,
                false,
            ),
        ]
    }

    /// The pictures along σx (or κ) at constant σy (or α): Figs. 11.29 and 11.36 (with the
    /// lines along σy dashed where `cross`).
    fn along_x_pictures(&self, cross: bool) -> Vec<(String, String)> {
        let (xl, yl, zt) = self.labels();
        let lines = &self.along_x;
        let value = |p: &Pt| value_text(yl, p.y);
        // Fig. 11.36: Mz versus Fx.
        let mut mz = Self::family(lines, value, |p| (p.r.fx, p.r.mz), false);
        if cross {
            mz.extend(self.secondary(&self.along_y, false, |p| (p.r.fx, p.r.mz)));
        }
        let mz_title = if cross {
            format!("Fig. 11.36: Mz vs Fx; solid {yl}, dashed {xl} const.; {zt}")
        } else {
            format!("Fig. 11.36: Mz vs Fx at constant {yl}; {zt}")
        };
        vec![
            // Fig. 11.29: friction circle with lines of constant σy.
            picture(
                "friction_circle_sy.svg",
                format!("Fig. 11.29: friction circle, lines of constant {yl}; {zt}"),
                ("Fx (N)", "Fy (N)"),
                Self::family(lines, value, |p| (p.r.fx, p.r.fy), false),
                true,
            ),
            picture("mz_vs_fx.svg", mz_title, ("Fx (N)", "Mz (N·m)"), mz, false),
        ]
    }

    /// Fig. 11.30: the friction circle with lines of constant slip angle α.
    fn alpha_lines(
        &self,
        tire: &Tire,
        disc: &Discretization,
        solver: &mut dyn Solver,
    ) -> Result<LinePlot> {
        let (_, _, zt) = self.labels();
        let series = if let YAxis::AlphaDeg(_) = self.grid.y {
            self.along_x
                .iter()
                .enumerate()
                .map(|(b, line)| Series {
                    label: format!("α = {}°", fmt(line.first().map_or(0.0, |p| p.y))),
                    points: line.iter().map(|p| (p.r.fx, p.r.fy)).collect(),
                    dashed: false,
                    colour: family_colour(b, self.along_x.len()),
                    end_label: None,
                })
                .collect()
        } else {
            // Round slip angles within the grid's range (α at σx = 0), then
            // σy = (1 + σx) tan α along the σx range.
            let (nx, ny, _) = self.grid.shape();
            let (s_lo, _) = self.grid.point(tire, 0, 0, 0);
            let (s_hi, _) = self.grid.point(tire, 0, 0, ny - 1);
            let amax = s_lo.sy.abs().max(s_hi.sy.abs()).atan().to_degrees();
            let alphas: Vec<f64> = [-10.0, -5.0, -2.0, -1.0, 0.0, 1.0, 2.0, 5.0, 10.0]
                .into_iter()
                .filter(|a: &f64| a.abs() <= amax + 1e-9)
                .collect();
            // Each line solved at ALPHA_POINTS values of σx over the grid's range, however
            // coarse the grid (a 5-point grid would draw polygons).
            let (sx0, sx1) = (s_lo.sx, self.grid.point(tire, 0, nx - 1, 0).0.sx);
            let n = ALPHA_POINTS;
            let mut series = Vec::new();
            let n_alphas = alphas.len();
            for (b, alpha_deg) in alphas.into_iter().enumerate() {
                let alpha = alpha_deg.to_radians();
                let slips: Vec<Slip> = (0..n)
                    .map(|t| sx0 + (sx1 - sx0) * t as f64 / (n - 1) as f64)
                    .filter(|&sx| sx > -1.0)
                    .map(|sx| Slip::new(sx, (1.0 + sx) * alpha.tan(), s_lo.phi))
                    .collect();
                let res = solver.solve_batch(tire, disc, &slips)?;
                series.push(Series {
                    label: format!("α = {}°", fmt(alpha_deg)),
                    points: res.iter().map(|r| (r.fx, r.fy)).collect(),
                    dashed: false,
                    colour: family_colour(b, n_alphas),
                    end_label: None,
                });
            }
            series
        };
        Ok(LinePlot {
            title: format!("Fig. 11.30: friction circle, lines of constant slip angle α; {zt}"),
            xlabel: "Fx (N)".into(),
            ylabel: "Fy (N)".into(),
            series,
            equal_aspect: true,
        })
    }
}
