//! `bristle solve`: steady-state forces and moments at one slip point.

use super::{discretization, load_tire, open_engine, Common, Format, LoadArgs, SlipArgs};
use anyhow::{Context, Result};
use bristle::io::output::num;
use bristle::steady::STEADY_COLUMNS;
use clap::Args;
use std::io::Write;

/// Arguments of `bristle solve`.
#[derive(Args)]
pub(crate) struct SolveArgs {
    #[command(flatten)]
    pub(crate) slip: SlipArgs,
    #[command(flatten)]
    pub(crate) common: Common,
    #[command(flatten)]
    pub(crate) load: LoadArgs,
    /// Output format (with a load grid `--fz A:B:N`: a JSON array of one object per load, or
    /// one table per load).
    #[arg(long, value_enum, default_value = "json")]
    pub(crate) format: Format,
}

pub(crate) fn run(a: &SolveArgs) -> Result<()> {
    let tires = a.load.tires(&load_tire(&a.common)?)?;
    let disc = discretization(&a.common)?;
    let slips = tires
        .iter()
        .map(|t| a.slip.slip(t))
        .collect::<Result<Vec<_>>>()?;
    let mut solver = open_engine(&a.common)?;
    let mut out = bristle::io::output::stdout()?;
    let mut objects = Vec::new();
    for (n, (tire, slip)) in tires.iter().zip(&slips).enumerate() {
        let r = solver
            .solve_batch(tire, &disc, &[*slip])?
            .pop()
            .context("internal error: empty result")?;
        r.check_finite(slip)?;
        let fallbacks = solver.fallbacks();
        let engine = if fallbacks > 0 { "cpu" } else { solver.name() };
        if solver.tol_fallbacks() > 0 {
            eprintln!(
                "bristle: --tol is below what the GPU's precision or arrays support here; the \
                 point was solved by the CPU engine"
            );
        } else if fallbacks > 0 {
            eprintln!(
                "bristle: the GPU could not finish this point; it was solved by the CPU engine"
            );
        }
        if !disc.meets_tol(tire, &r) {
            eprintln!(
                "bristle: warning: err_est {:.2e} Fz misses --tol within the refinement limits",
                r.err_est / r.fz
            );
        }
        let device = solver.device();
        match a.format {
            Format::Json => objects.push(json_of(slip, &r, (engine, &device, fallbacks), &disc)),
            Format::Table => {
                if n > 0 {
                    writeln!(out)?;
                }
                print_table(&mut out, slip, &r, (engine, &device), &disc)?
            }
        }
    }
    if a.format == Format::Json {
        // One load (the file's, or one --fz): the object; several: an array of them.
        let v = match objects.len() {
            1 => objects.remove(0),
            _ => serde_json::Value::Array(objects),
        };
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
    }
    Ok(())
}

/// The result as a JSON object: the steady row (null for an empty cell), then what the run
/// adds ((engine, device, CPU fallbacks), the discretization).
fn json_of(
    slip: &bristle::slip::Slip,
    r: &bristle::steady::SteadyResult,
    (engine, device, fallbacks): (&str, &str, usize),
    disc: &bristle::steady::Discretization,
) -> serde_json::Value {
    let z = |v: f64| v + 0.0;
    let mut v = serde_json::Map::new();
    for (c, x) in STEADY_COLUMNS.iter().zip(r.row(slip)) {
        v.insert(c.name.into(), x.map(z).into());
    }
    let run = serde_json::json!({
        "err_est_parts": r.estimated.then(|| serde_json::json!({"steps": r.err_steps, "lines": r.err_lines})),
        "engine": engine,
        "device": device,
        "cpu_fallback_points": fallbacks,
        "model": disc.model.name(),
        "discretization": {"panels": r.panels, "nodes": disc.nodes, "steps": r.steps, "tol": disc.tol},
        "lines": r.lines,
    });
    if let serde_json::Value::Object(run) = run {
        v.extend(run);
    }
    serde_json::Value::Object(v)
}

/// The result as an aligned table.
fn print_table(
    out: &mut dyn Write,
    slip: &bristle::slip::Slip,
    r: &bristle::steady::SteadyResult,
    (engine, device): (&str, &str),
    disc: &bristle::steady::Discretization,
) -> Result<()> {
    // Six decimals, and no "-0.000000" for a tiny negative number.
    let fixed = |v: f64| {
        let s = format!("{v:.6}");
        if s == "-0.000000" {
            "0.000000".to_string()
        } else {
            s
        }
    };
    let trail = r.trail.map_or("-".to_string(), fixed);
    writeln!(
        out,
        "slip        (σx, σy, φ) = ({}, {}, {} 1/m)",
        num(slip.sx),
        num(slip.sy),
        num(slip.phi)
    )?;
    writeln!(
        out,
        "engine      {engine} on {device} (model {})",
        disc.model.name()
    )?;
    for (name, v, unit) in [
        ("fx", r.fx, " N"),
        ("fy", r.fy, " N"),
        ("mz_d", r.mz_d, " N·m"),
        ("mz", r.mz, " N·m"),
        ("fz", r.fz, " N"),
        ("fx_n", r.fx_n, ""),
        ("fy_n", r.fy_n, ""),
    ] {
        writeln!(out, "{name:<12}{:>14}{unit}", fixed(v))?;
    }
    writeln!(out, "trail       {trail:>14} m")?;
    writeln!(
        out,
        "adhesion    {:>14} of the area",
        fixed(r.adhesion_fraction)
    )?;
    if r.estimated {
        writeln!(
            out,
            "err_est     {:>14.3e} N ({:.1e} Fz; M_z^D {:.3e} N·m), {} panels × {} lines, {} steps",
            r.err_est,
            r.err_est / r.fz,
            r.err_est_mz,
            r.panels,
            disc.nodes,
            r.steps
        )?;
    }
    Ok(())
}
