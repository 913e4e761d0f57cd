//! `bristle transient --model general`: the general transient of the whole patch with spin
//! and combined slip ((11.49)–(11.51), `bristle::transient::general`) for one history of
//! σx(s), σy(s), φ(s): the CSV, the field at chosen distances, pictures and the report.

use super::transient::{Prepared, TransientArgs};
use super::{beside, plural, push_nums, Picture};
use anyhow::{bail, Result};
use bristle::io::output::{io_err, num, OutputFile, OutputSet};
use bristle::model::Tire;
use bristle::steady::Discretization;
use bristle::transient::cycle::{settling, Envelope, Settling};
use bristle::transient::general::{self, GeneralTrace, Snapshot};
use bristle::transient::{Drive, Outcome, Request, TimeMap};
use std::path::PathBuf;

/// F_x, F_y (kN), M_z about O (11.75) and M_z^D, the stresses' moment about the patch
/// centre (11.42) (daN·m = 10 N·m), against s.
fn forces_svg(tr: &GeneralTrace, title: &str) -> String {
    use bristle::render::plot::{LinePlot, Series, PALETTE};
    let s: Vec<f64> = tr.s.iter().map(|s| 100.0 * s).collect();
    let curves: [(&str, Vec<f64>, bool); 4] = [
        ("Fx (kN)", tr.f.iter().map(|f| f[0] / 1e3).collect(), false),
        ("Fy (kN)", tr.f.iter().map(|f| f[1] / 1e3).collect(), false),
        (
            "Mz, about O (daN·m)",
            tr.mz.iter().map(|m| m / 10.0).collect(),
            true,
        ),
        (
            "Mz^D, the stresses about the patch centre (daN·m)",
            tr.mz_d.iter().map(|m| m / 10.0).collect(),
            true,
        ),
    ];
    let series = curves
        .into_iter()
        .enumerate()
        .map(|(i, (label, v, dashed))| Series {
            label: label.into(),
            points: s.iter().copied().zip(v).collect(),
            dashed,
            colour: PALETTE[i].into(),
            end_label: None,
        })
        .collect();
    LinePlot {
        title: title.into(),
        xlabel: "rolling distance s (cm)".into(),
        ylabel: "Fx, Fy (kN); Mz, Mz^D (daN·m)".into(),
        series,
        equal_aspect: false,
    }
    .to_svg()
}

/// The field of a snapshot as the stress figures draw it (arrows, states, separation).
fn snapshot_svg(tire: &bristle::model::Tire, tr: &GeneralTrace, snap: &Snapshot) -> String {
    use bristle::steady::field::{Field, ZoneBand, ZoneState};
    let k =
        tr.s.iter()
            .position(|&s| s == snap.s)
            .unwrap_or(tr.s.len() - 1);
    // The lines' nodes (y ascending); the arrows on a display grid of about 25 a line
    // (each display row the nearest line, each sample its nearest node: not bunched on the
    // lines); the separation line where a line's first sliding node is; every adhesion run
    // of a line as a band between the midpoints to its neighbours (islands included).
    let mut rows: Vec<Vec<bristle::steady::field::FieldPoint>> = Vec::new();
    for p in &snap.points {
        match rows.last_mut() {
            Some(r) if r[0].y == p.y => r.push(*p),
            _ => rows.push(vec![*p]),
        }
    }
    rows.sort_by(|a, b| a[0].y.total_cmp(&b[0].y));
    let (nx, ny) = (25, ((25.0 * tire.b / tire.a).round() as usize).clamp(6, 40));
    let points = display_points(&rows, tire, (nx, ny));
    let mut separation = Vec::new();
    let mut zones = Vec::new();
    for (j, r) in rows.iter().enumerate() {
        let y = r[0].y;
        let x0 = r[0].x;
        let xs = r
            .iter()
            .find(|p| p.state == ZoneState::Sliding)
            .map_or(-x0, |p| p.x);
        separation.push((y, xs));
        let lo = if j == 0 {
            -tire.b
        } else {
            0.5 * (rows[j - 1][0].y + y)
        };
        let hi = if j + 1 == rows.len() {
            tire.b
        } else {
            0.5 * (rows[j + 1][0].y + y)
        };
        zones.push(ZoneBand {
            y_lo: lo,
            y_hi: hi,
            adhesion: adhesion_runs(r),
        });
    }
    let input = tr.input[k];
    let fz = tire.fz();
    let result = bristle::steady::SteadyResult {
        fx: tr.f[k][0],
        fy: tr.f[k][1],
        mz_d: tr.mz_d[k],
        mz: tr.mz[k],
        fz,
        fx_n: tr.f[k][0] / fz,
        fy_n: tr.f[k][1] / fz,
        adhesion_fraction: tr.adhesion_fraction[k],
        ..Default::default()
    };
    let field = Field {
        points,
        separation,
        nx,
        ny,
        result,
        zones,
    };
    let slip = bristle::slip::Slip::new(input[0], input[1], input[2]);
    let svg = bristle::render::svg::field_svg(tire, &slip, &field);
    // Say which distance this is.
    svg.replacen(
        "(σx, σy, φ) = (",
        &format!(
            "s = {} cm: (σx, σy, φ) = (",
            super::report::sig(100.0 * snap.s, 6)
        ),
        1,
    )
}

/// The arrows of a snapshot on a display grid of `nx` × `ny` samples: each display row the
/// nearest line of `rows` (y ascending), each sample its nearest node.
fn display_points(
    rows: &[Vec<bristle::steady::field::FieldPoint>],
    tire: &bristle::model::Tire,
    (nx, ny): (usize, usize),
) -> Vec<bristle::steady::field::FieldPoint> {
    let mut points = Vec::new();
    for j in 0..ny {
        let y = -tire.b + (j as f64 + 0.5) * 2.0 * tire.b / ny as f64;
        let Some(r) = rows
            .iter()
            .min_by(|a, b| (a[0].y - y).abs().total_cmp(&(b[0].y - y).abs()))
        else {
            continue;
        };
        let x0 = r[0].x;
        let mut last = usize::MAX;
        for i in 0..nx {
            let x = -x0 + (i as f64 + 0.5) * 2.0 * x0 / nx as f64;
            let m = r
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1.x - x).abs().total_cmp(&(b.1.x - x).abs()))
                .map_or(0, |(m, _)| m);
            if m != last {
                points.push(r[m]);
                last = m;
            }
        }
    }
    points
}

/// The adhesion intervals (x_lo, x_hi) of one line's nodes (x descending from the leading
/// edge), m: each run of adhering nodes to the midpoints to its sliding neighbours and to
/// the line's ends; the entering node alone (e = 0 at the leading edge, 11.44) is no zone.
fn adhesion_runs(r: &[bristle::steady::field::FieldPoint]) -> Vec<(f64, f64)> {
    use bristle::steady::field::ZoneState;
    let adh = |i: usize| r[i].state == ZoneState::Adhesion;
    let x0 = r[0].x;
    let mut out = Vec::new();
    let mut i = 0;
    while i < r.len() {
        if !adh(i) {
            i += 1;
            continue;
        }
        let start = i;
        while i + 1 < r.len() && adh(i + 1) {
            i += 1;
        }
        let hi = if start == 0 {
            x0
        } else {
            0.5 * (r[start - 1].x + r[start].x)
        };
        let lo = if i + 1 == r.len() {
            -x0
        } else {
            0.5 * (r[i].x + r[i + 1].x)
        };
        if start != i || start != 0 {
            out.push((lo, hi));
        }
        i += 1;
    }
    out
}

/// The outputs beside the CSV: the report, the field of the snapshots, the pictures (the
/// forces, one field a snapshot).
struct Claims {
    report: Option<OutputFile>,
    field_file: Option<(PathBuf, OutputFile)>,
    pictures: Option<(Picture, Vec<Picture>)>,
    /// The sidecar `<out>.json` of a CSV file: the run's balance and how it settles.
    sidecar: Option<(PathBuf, OutputFile)>,
}

impl Claims {
    fn of(
        a: &TransientArgs,
        tire: &Tire,
        req: &Request,
        set: &mut OutputSet,
        csv: &OutputFile,
    ) -> Result<Claims> {
        let report = a.report.as_deref().map(|p| set.file(p)).transpose()?;
        let sidecar = if csv.is_regular() {
            let p = super::surface::sidecar_path(&a.out);
            Some((p.clone(), set.file(&p)?))
        } else {
            None
        };
        // One picture per snapshot kept (distances on the same step are one).
        let snaps = match &req.drive {
            Drive::History { snapshots, .. } => bristle::transient::general::snapshot_count(
                tire,
                req.cells,
                req.distance,
                snapshots,
            ),
            _ => 0,
        };
        let field_file = match (&a.field_out, snaps == 0) {
            (Some(_), true) => bail!("--field-out writes the field of --snapshots: give them"),
            (Some(p), false) => Some((p.clone(), set.file(p)?)),
            (None, false) if csv.is_regular() => {
                let p = beside(&a.out, "transient", "_field.csv");
                Some((p.clone(), set.file(&p)?))
            }
            (None, false) => bail!("--snapshots with --out -: give --field-out FILE"),
            (None, true) => None,
        };
        let pictures = match &a.svg {
            Some(svg) => {
                let main = Picture::claim(set, svg, a.png)?;
                let fields = (0..snaps)
                    .map(|i| {
                        let p = beside(svg, "transient", &format!("_field_{}.svg", i + 1));
                        Picture::claim(set, &p, a.png)
                    })
                    .collect::<Result<Vec<_>>>()?;
                Some((main, fields))
            }
            None => None,
        };
        Ok(Claims {
            report,
            field_file,
            pictures,
            sidecar,
        })
    }
}

/// `bristle transient --model general` on one history (the request parsed and planned by
/// [`super::transient::prepare`], the CSV claimed): the field file, the pictures, the run, the
/// CSV, the report.
pub(crate) fn run(a: &TransientArgs, p: Prepared) -> Result<()> {
    let (tire, plan, req) = (&p.tire, &p.plan, &p.parsed.request);
    let (mut set, csv) = (p.set, p.csv);
    let Claims {
        report,
        field_file,
        pictures,
        sidecar,
    } = Claims::of(a, tire, req, &mut set, &csv)?;
    let (out, elapsed, engine) = super::run_transient(&a.common, req, tire, plan)?;
    let Outcome::General(tr) = out else {
        bail!("internal error: the general transient gave no trace")
    };
    let settled = settling(&tr, tire);
    if let Some((_, f)) = &sidecar {
        let json = sidecar_json(a, &tr, &settled, iterations_a_step(&tr));
        set.write_bytes(f, format!("{json:#}\n").as_bytes())?;
    }
    let head = write_csv(a, &mut set, &csv, p.parsed.time.as_ref(), &tr)?;
    if let Some((path, f)) = &field_file {
        set.write(f, |w| {
            let err = io_err(path);
            writeln!(w, "s,x,y,state,ex,ey,tx,ty").map_err(&err)?;
            for sn in &tr.snapshots {
                for p in &sn.points {
                    writeln!(w, "{},{}", num(sn.s), super::field::row(p)).map_err(&err)?;
                }
            }
            Ok(())
        })?;
    }
    let figures = if pictures.is_some() || report.is_some() {
        figures(a, tire, &tr, &settled)
    } else {
        Vec::new()
    };
    if let Some((main, fields)) = &pictures {
        main.write(&mut set, &figures[0].1)?;
        for (p, (_, svg)) in fields.iter().zip(&figures[1..]) {
            p.write(&mut set, svg)?;
        }
    }
    let disc = req.discretization()?;
    if let Some(r) = &report {
        let (name, device) = engine.unwrap_or_default();
        let html = report_html(
            a,
            tire,
            &disc,
            (&tr, &settled),
            &figures,
            &head,
            elapsed,
            (&name, &device),
        )?;
        set.write_bytes(r, html.as_bytes())?;
    }
    set.commit(&[])?;
    let n = tr.s.len();
    eprintln!(
        "bristle: general transient, {} over {} m in {elapsed:.2} s ({} lines x {} cells, {} Newton iterations a step{}) -> {}{}",
        plural(n, "sample"),
        a.distance,
        disc.panels * disc.nodes,
        a.cells,
        super::report::sig(iterations_a_step(&tr), 3),
        if tr.unbalanced_steps > 0 {
            format!(
                ", {} whose carcass balance did not reach its tolerance 1e-11·Fz (residual up to {:.1e} N: the patch force jumps in ρ there — a bristle at its static limit, or the quadrature switching where one re-adheres — so no ρ closes it; each keeps its best iterate)",
                plural(tr.unbalanced_steps, "step"),
                tr.worst_residual
            )
        } else {
            String::new()
        },
        a.out.display(),
        field_file
            .as_ref()
            .map_or(String::new(), |(p, _)| format!(", field {}", p.display()))
    );
    if let Some(d) = settled.describe() {
        eprintln!("bristle: {d}");
    }
    Ok(())
}

/// The sidecar of the CSV: the run, its balance (steps that missed the tolerance, the
/// largest residual) and how the forces settle where the input is held (`settled`: kind
/// "steady", "cycle", "moving" or "not held"; the period in m; each channel's [min, max]).
fn sidecar_json(
    a: &TransientArgs,
    tr: &GeneralTrace,
    settled: &Settling,
    iterations: f64,
) -> serde_json::Value {
    use serde_json::json;
    let env = |e: &Envelope| {
        json!({
            "over_m": e.over,
            "fx_n": e.fx,
            "fy_n": e.fy,
            "mz_nm": e.mz,
            "adhesion_fraction": e.adhesion,
        })
    };
    let settled = match settled {
        Settling::Steady(e) => json!({"kind": "steady", "envelope": env(e)}),
        Settling::Cycle {
            period,
            periods,
            envelope,
        } => json!({
            "kind": "cycle",
            "period_m": period,
            "periods": periods,
            "envelope": env(envelope),
        }),
        Settling::Moving(e) => json!({"kind": "moving", "envelope": env(e)}),
        Settling::NotHeld => json!({"kind": "not held"}),
    };
    json!({
        "bristle_version": env!("CARGO_PKG_VERSION"),
        "model": "general",
        "distance_m": a.distance,
        "cells": a.cells,
        "samples": tr.s.len(),
        "newton_iterations_a_step": iterations,
        "unbalanced_steps": tr.unbalanced_steps,
        "worst_residual_n": tr.worst_residual,
        "settled": settled,
    })
}

/// The pictures of the run (the forces, one field a snapshot), each with what it shows.
fn figures(
    a: &TransientArgs,
    tire: &Tire,
    tr: &GeneralTrace,
    settled: &Settling,
) -> Vec<(String, String)> {
    let mut figures = vec![(
        "forces and moment".to_string(),
        forces_svg(tr, &forces_title(a, tire, tr, settled)),
    )];
    for (i, sn) in tr.snapshots.iter().enumerate() {
        let what = format!(
            "the field at s = {} cm (snapshot {})",
            num(100.0 * sn.s),
            i + 1
        );
        figures.push((what, snapshot_svg(tire, tr, sn)));
    }
    figures
}

/// The forces picture's title: the input the run ends at, the patch, a limit cycle.
fn forces_title(a: &TransientArgs, tire: &Tire, tr: &GeneralTrace, settled: &Settling) -> String {
    let [sx, sy, phi] = tr.input[tr.input.len() - 1];
    format!(
        "general transient, {} input to (σx, σy, φ) = ({}, {}, {} 1/m): {} patch{}",
        if a.history.is_some() {
            "history"
        } else {
            a.input_name()
        },
        super::report::sig(sx, 4),
        super::report::sig(sy, 4),
        super::report::sig(phi, 4),
        tire.shape,
        match settled {
            Settling::Cycle { period, .. } => {
                format!(
                    " — limit cycle, period {} cm",
                    super::report::sig(100.0 * period, 3)
                )
            }
            _ => String::new(),
        }
    )
}

/// Newton iterations a step, on average.
fn iterations_a_step(tr: &GeneralTrace) -> f64 {
    let n = tr.s.len();
    tr.iterations.iter().sum::<u32>() as f64 / (n - 1).max(1) as f64
}

/// The CSV: `s` (and `t`), then the general row; returns its first lines.
fn write_csv(
    a: &TransientArgs,
    set: &mut OutputSet,
    csv: &OutputFile,
    time: Option<&TimeMap>,
    tr: &GeneralTrace,
) -> Result<Vec<String>> {
    let mut head: Vec<String> = Vec::new();
    set.write(csv, |w| {
        let err = io_err(&a.out);
        let columns = bristle::schema::header(&general::GENERAL_COLUMNS);
        let header = if time.is_some() {
            format!("s,t,{columns}")
        } else {
            format!("s,{columns}")
        };
        writeln!(w, "{header}").map_err(&err)?;
        head.push(header);
        for k in 0..tr.s.len() {
            let mut line = num(tr.s[k]);
            let t = time.map(|m| m.t_of_s(tr.s[k]));
            push_nums(&mut line, t.into_iter().chain(tr.row(k)));
            writeln!(w, "{line}").map_err(&err)?;
            super::report::keep_head(&mut head, line);
        }
        Ok(())
    })?;
    Ok(head)
}

/// The HTML report of the run.
#[allow(clippy::too_many_arguments, reason = "the run and what it gave")]
fn report_html(
    a: &TransientArgs,
    tire: &Tire,
    disc: &Discretization,
    (tr, settled): (&GeneralTrace, &Settling),
    figures: &[(String, String)],
    head: &[String],
    elapsed: f64,
    (engine, device): (&str, &str),
) -> Result<String> {
    use super::report::{sig, value_row, version_row, RunReport};
    let n = tr.s.len();
    let start = if a.from_steady {
        "steady state"
    } else {
        "undeformed"
    };
    let run = vec![
        version_row(),
        value_row("model", "general (11.49)–(11.51)".into(), ""),
        value_row("start", start.into(), ""),
        value_row("rolling distance", sig(a.distance, 6), "m"),
        value_row(
            "lines across the width",
            (disc.panels * disc.nodes).to_string(),
            "",
        ),
        value_row("cells along 2a", a.cells.to_string(), ""),
        value_row("steps", (n - 1).to_string(), ""),
        value_row(
            "Newton iterations a step",
            sig(iterations_a_step(tr), 3),
            "",
        ),
        value_row(
            "steps whose balance missed its tolerance",
            tr.unbalanced_steps.to_string(),
            "",
        ),
        value_row(
            "largest balance residual of a step",
            sig(tr.worst_residual, 3),
            "N",
        ),
        value_row(
            "where the input is held",
            settled
                .describe()
                .unwrap_or_else(|| "not held long enough to tell".into()),
            "",
        ),
        value_row("run time", sig(elapsed, 4), "s"),
        value_row("engine", engine.into(), ""),
        value_row("device", device.into(), ""),
    ];
    RunReport {
        title: "bristle: general transient".into(),
        summary: format!(
            "The whole patch over {} m of rolling, {} patch, Fz = {} N.",
            sig(a.distance, 6),
            tire.shape,
            sig(tire.fz(), 6)
        ),
        run,
        tire,
        disc,
        pictures: figures,
        what: "general transient",
        head,
        rows: n,
        file: a.out.display().to_string(),
    }
    .html()
}
