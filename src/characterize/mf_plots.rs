//! The pictures of a Magic Formula fit: the brush model (solid) and the fitted Magic Formula
//! (dashed) along one line of each channel's grid, one colour per fitted load — where a
//! channel misses its bar, the picture shows where and how.

use super::mf_fit::{brush_at, MfFit, MfPoint, Output, FIT_GAMMA, FIT_SL};
use crate::error::Result;
use crate::model::Tire;
use crate::render::plot::{family_colour, LinePlot, Series};
use crate::steady::Discretization;

/// Points along each line.
const POINTS: usize = 61;

/// The file names [`fit_pictures`] writes.
pub const FIT_PLOT_NAMES: &[&str] = &[
    "mf_fx_pure.svg",
    "mf_fy_pure.svg",
    "mf_mz_pure.svg",
    "mf_mz_combined.svg",
    "mf_mz_camber.svg",
    "mf_fx_pure.png",
    "mf_fy_pure.png",
    "mf_mz_pure.png",
    "mf_mz_combined.png",
    "mf_mz_camber.png",
];

/// One picture: a line of points (x as drawn, the point), its output and titles.
struct Line {
    file: &'static str,
    title: String,
    xlabel: &'static str,
    output: Output,
    points: Vec<(f64, MfPoint)>,
}

fn line(n: usize, f: impl Fn(f64) -> (f64, MfPoint)) -> Vec<(f64, MfPoint)> {
    (0..n)
        .map(|i| f(2.0 * i as f64 / (n - 1) as f64 - 1.0))
        .collect()
}

/// The lines drawn: pure F_x(SL), F_y(α), M_z(α), combined M_z(SL) at half the fitted slip
/// angle, camber M_z(α) at the largest fitted camber.
fn lines(fit: &MfFit) -> Vec<Line> {
    let (sl, am, gm) = (FIT_SL, fit.alpha_max, FIT_GAMMA);
    let deg = f64::to_degrees;
    let pure_sl = line(POINTS, |t| {
        (
            t * sl,
            MfPoint {
                sl: t * sl,
                alpha: 0.0,
                gamma: 0.0,
            },
        )
    });
    let pure_alpha = line(POINTS, |t| {
        (
            deg(t * am),
            MfPoint {
                sl: 0.0,
                alpha: t * am,
                gamma: 0.0,
            },
        )
    });
    vec![
        Line {
            file: "mf_fx_pure.svg",
            title: "Fx vs SL (ISO: SL > 0 driving)".into(),
            xlabel: "SL (-)",
            output: Output::Fx,
            points: pure_sl,
        },
        Line {
            file: "mf_fy_pure.svg",
            title: "Fy vs slip angle".into(),
            xlabel: "α (deg)",
            output: Output::Fy,
            points: pure_alpha.clone(),
        },
        Line {
            file: "mf_mz_pure.svg",
            title: "Mz vs slip angle".into(),
            xlabel: "α (deg)",
            output: Output::Mz,
            points: pure_alpha,
        },
        Line {
            file: "mf_mz_combined.svg",
            title: format!("Mz vs SL at α = {:.1}°", deg(am / 2.0)),
            xlabel: "SL (-)",
            output: Output::Mz,
            points: line(POINTS, |t| {
                (
                    t * sl,
                    MfPoint {
                        sl: t * sl,
                        alpha: am / 2.0,
                        gamma: 0.0,
                    },
                )
            }),
        },
        Line {
            file: "mf_mz_camber.svg",
            title: format!("Mz vs slip angle at γ = {:.1}°", deg(gm)),
            xlabel: "α (deg)",
            output: Output::Mz,
            points: line(POINTS, |t| {
                (
                    deg(t * am),
                    MfPoint {
                        sl: 0.0,
                        alpha: t * am,
                        gamma: gm,
                    },
                )
            }),
        },
    ]
}

/// The pictures of `fit` of `tire` (the tire at its own load; the others by its load model):
/// (file name, SVG), brush solid and Magic Formula dashed, one colour per load.
pub fn fit_pictures(
    tire: &Tire,
    disc: &Discretization,
    fit: &MfFit,
) -> Result<Vec<(String, String)>> {
    let tires = tire.at_loads(&fit.loads)?;
    let m = &fit.coefficients;
    let mut out = Vec::new();
    for l in lines(fit) {
        let of = |f: &crate::mf::MfForces| match l.output {
            Output::Fx => f.fx,
            Output::Fy => f.fy,
            Output::Mz => f.mz,
        };
        let mut series = Vec::new();
        for (i, (t, fz)) in tires.iter().zip(&fit.loads).enumerate() {
            let colour = family_colour(i, tires.len());
            let mut brush = Vec::with_capacity(l.points.len());
            let mut mf = Vec::with_capacity(l.points.len());
            for (x, p) in &l.points {
                brush.push((*x, of(&brush_at(t, disc, p)?)));
                mf.push((*x, of(&m.eval(p.sl, p.alpha, p.gamma, *fz))));
            }
            series.push(Series {
                label: format!("brush, Fz = {fz:.0} N"),
                points: brush,
                dashed: false,
                colour: colour.clone(),
                end_label: None,
            });
            series.push(Series {
                label: format!("MF {}, Fz = {fz:.0} N", m.version.name()),
                points: mf,
                dashed: true,
                colour,
                end_label: None,
            });
        }
        let plot = LinePlot {
            title: format!(
                "Magic Formula {} fit (dashed) and the brush model (solid): {}",
                m.version.name(),
                l.title
            ),
            xlabel: l.xlabel.into(),
            ylabel: format!(
                "{} ({})",
                match l.output {
                    Output::Fx => "Fx",
                    Output::Fy => "Fy",
                    Output::Mz => "Mz",
                },
                l.output.unit()
            ),
            series,
            equal_aspect: false,
        };
        out.push((l.file.to_string(), plot.to_svg()));
    }
    Ok(out)
}
