//! Pictures of the transient models: the comparison of Figs. 11.56/11.58 (force against
//! rolling distance, one curve per model) and the stress pattern t(x, s) of the full patch,
//! Figs. 11.57/11.59.

use super::{Direction, Model, Trace};
use crate::render::plot::{family_colour, LinePlot, Series, PALETTE};

fn colour(m: Model) -> &'static str {
    match m {
        Model::Linear => PALETTE[3],
        Model::SemiNonlinear => PALETTE[0],
        Model::Nonlinear => PALETTE[1],
        Model::FullPatch => "#111",
        Model::General => PALETTE[4],
    }
}

/// F_i(s) of every trace (s in cm), the semi-nonlinear model dashed as in the chapter.
/// Like the chapter (sect. 11.8.3), the linear model is left out when nonlinear ones are
/// there (its force has no friction limit and would only squash the others).
pub fn comparison(traces: &[Trace], dir: Direction, title: &str) -> String {
    let i = dir.index();
    let comp = if i == 0 { "Fx" } else { "Fy" };
    let only_linear = traces.iter().all(|t| t.model == Model::Linear);
    let series = traces
        .iter()
        .filter(|t| only_linear || t.model != Model::Linear)
        .map(|t| Series {
            label: t.model.name().to_string(),
            points: t
                .s
                .iter()
                .zip(&t.f)
                .map(|(s, f)| (100.0 * s, f[i]))
                .collect(),
            dashed: t.model == Model::SemiNonlinear || t.model == Model::Linear,
            colour: colour(t.model).into(),
            end_label: None,
        })
        .collect();
    LinePlot {
        title: title.into(),
        xlabel: "rolling distance s (cm)".into(),
        ylabel: format!("{comp} (N)"),
        series,
        equal_aspect: false,
    }
    .to_svg()
}

/// The tangential stress along the patch, t(x) at several rolling distances (x in cm,
/// leading edge on the right).
pub fn pattern(
    snapshots: &[(f64, Vec<f64>, Vec<f64>)],
    k: f64,
    dir: Direction,
    title: &str,
) -> String {
    let comp = if dir == Direction::X { "t_x" } else { "t_y" };
    let series = snapshots
        .iter()
        .enumerate()
        .map(|(n, (s, x, e))| Series {
            label: format!("s = {:.2} cm", 100.0 * s),
            points: x
                .iter()
                .zip(e)
                .map(|(x, e)| (100.0 * x, k * e / 1e6))
                .collect(),
            dashed: false,
            colour: family_colour(n, snapshots.len()),
            end_label: None,
        })
        .collect();
    LinePlot {
        title: title.into(),
        xlabel: "x (cm), leading edge at +a".into(),
        ylabel: format!("{comp} (MPa)"),
        series,
        equal_aspect: false,
    }
    .to_svg()
}

/// The gain (N per unit slip) or the phase lag (deg) of the force's first harmonic against
/// the wavelength (m) of a sine sweep: one curve per (amplitude, model) in `rows`, and the
/// linear model's (11.138) dashed in grey (the same at every amplitude).
pub fn sweep(
    rows: &[(f64, Model, Vec<super::sweep::Harmonic>)],
    phase: bool,
    title: &str,
) -> String {
    let value = |h: &super::sweep::Harmonic, linear: bool| match (phase, linear) {
        (false, false) => h.gain,
        (false, true) => h.gain_linear,
        (true, false) => h.phase.to_degrees(),
        (true, true) => h.phase_linear.to_degrees(),
    };
    let n = rows.len();
    let mut series: Vec<Series> = rows
        .iter()
        .enumerate()
        .map(|(i, (amp, m, hs))| Series {
            label: format!("{}, σ0 = {}", m.name(), crate::number::num(*amp)),
            points: hs.iter().map(|h| (h.wavelength, value(h, false))).collect(),
            dashed: false,
            colour: family_colour(i, n),
            end_label: None,
        })
        .collect();
    if let Some((_, _, hs)) = rows.first() {
        series.push(Series {
            label: "linear (11.138)".into(),
            points: hs.iter().map(|h| (h.wavelength, value(h, true))).collect(),
            dashed: true,
            colour: "#666".into(),
            end_label: None,
        });
    }
    LinePlot {
        title: title.into(),
        xlabel: "wavelength L (m)".into(),
        ylabel: if phase {
            "phase lag (deg)".into()
        } else {
            "gain |F1|/σ0 (N)".into()
        },
        series,
        equal_aspect: false,
    }
    .to_svg()
}
