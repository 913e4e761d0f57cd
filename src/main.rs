//! The `bristle` command line (DESIGN §8, a contract): parse, call the library, print.

use anyhow::{bail, Context, Result};
use bristle::engine::{self, EngineChoice, Solver};
use bristle::model::{Tire, DEFAULT_PARAMS_TOML};
use bristle::output::{io_err, write_atomic};
use bristle::slip::Slip;
use bristle::steady::field::field;
use bristle::steady::{Discretization, SlidingModel, SteadyResult};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::PathBuf;

/// The brush tire model (Guiggiani, ch. 11) on a discretized contact patch.
#[derive(Parser)]
#[command(name = "bristle", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Steady-state forces and moments at one slip point.
    Solve(SolveArgs),
    /// The stress field inside the patch on a display grid (CSV, optional SVG).
    Field(FieldArgs),
    /// Print the built-in default parameter file (the data set (11.52)).
    Params,
    /// List the GPU adapters wgpu can see and the engine `auto` would pick.
    Info,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Engine {
    /// A hardware GPU if there is one, else the CPU engine.
    Auto,
    /// The CPU reference engine (f64).
    Cpu,
    /// The GPU engine.
    Gpu,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    Json,
    Table,
}

#[derive(Args)]
struct Common {
    /// Parameter file (TOML, DESIGN §3); defaults to the data set (11.52).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Engine.
    #[arg(long, value_enum, default_value = "auto")]
    engine: Engine,
    /// Uniform panels across the patch width.
    #[arg(long)]
    panels: Option<usize>,
    /// Gauss–Legendre lines per panel.
    #[arg(long)]
    nodes: Option<usize>,
    /// Sliding steps per line length.
    #[arg(long)]
    steps: Option<usize>,
    /// Sliding model: exact (11.62), fictitious-linear (11.69), algebraic (11.70).
    #[arg(long, default_value = "exact")]
    model: String,
}

#[derive(Args)]
struct SlipArgs {
    /// Longitudinal theoretical slip σx (> 0 braking).
    #[arg(long, allow_hyphen_values = true)]
    sx: f64,
    /// Lateral theoretical slip σy.
    #[arg(long, allow_hyphen_values = true)]
    sy: f64,
    /// Spin slip φ, 1/m.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    phi: f64,
}

#[derive(Args)]
struct SolveArgs {
    #[command(flatten)]
    slip: SlipArgs,
    #[command(flatten)]
    common: Common,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
}

#[derive(Args)]
struct FieldArgs {
    #[command(flatten)]
    slip: SlipArgs,
    #[command(flatten)]
    common: Common,
    /// CSV output: x,y,state,ex,ey,tx,ty.
    #[arg(long)]
    out: PathBuf,
    /// SVG picture of the field.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Samples per line on the display grid.
    #[arg(long, default_value_t = 25)]
    nx: usize,
    /// Lines on the display grid.
    #[arg(long, default_value_t = 19)]
    ny: usize,
}

fn load_tire(c: &Common) -> Result<Tire> {
    Ok(match &c.params {
        Some(p) => Tire::from_file(p)?,
        None => Tire::default(),
    })
}

fn discretization(c: &Common) -> Result<Discretization> {
    let d = Discretization::default();
    let model = SlidingModel::parse(&c.model).with_context(|| {
        format!(
            "unknown --model `{}`: allowed exact, fictitious-linear, algebraic",
            c.model
        )
    })?;
    let d = Discretization {
        panels: c.panels.unwrap_or(d.panels),
        nodes: c.nodes.unwrap_or(d.nodes),
        steps: c.steps.unwrap_or(d.steps),
        model,
    };
    d.validate()?;
    Ok(d)
}

/// Opens the engine; `auto` says on stderr which one runs.
fn open_engine(e: Engine) -> Result<Box<dyn Solver>> {
    let choice = match e {
        Engine::Auto => EngineChoice::Auto,
        Engine::Cpu => EngineChoice::Cpu,
        Engine::Gpu => EngineChoice::Gpu,
    };
    let (solver, note) = engine::open(choice).context("--engine gpu")?;
    // (Only `gpu` can fail: `auto` falls back to the CPU engine and `cpu` never fails.)
    if let Some(n) = note {
        eprintln!("bristle: {n}");
    }
    Ok(solver)
}

fn slip(s: &SlipArgs) -> Result<Slip> {
    Ok(Slip::checked(s.sx, s.sy, s.phi)?)
}

fn check_finite(r: &SteadyResult) -> Result<()> {
    for (k, v) in [
        ("fx", r.fx),
        ("fy", r.fy),
        ("mz_d", r.mz_d),
        ("mz", r.mz),
        ("adhesion_fraction", r.adhesion_fraction),
    ] {
        if !v.is_finite() {
            bail!("internal error: {k} is not finite ({v}); please report this input");
        }
    }
    Ok(())
}

fn run_solve(a: &SolveArgs) -> Result<()> {
    let tire = load_tire(&a.common)?;
    let disc = discretization(&a.common)?;
    let slip = slip(&a.slip)?;
    let mut solver = open_engine(a.common.engine)?;
    let r = solver
        .solve_batch(&tire, &disc, &[slip])?
        .pop()
        .context("internal error: empty result")?;
    check_finite(&r)?;
    let engine = solver.name();
    let device = solver.device();
    let mut out = std::io::stdout().lock();
    match a.format {
        Format::Json => {
            let v = serde_json::json!({
                "sx": slip.sx, "sy": slip.sy, "phi": slip.phi,
                "fx": r.fx, "fy": r.fy, "mz_d": r.mz_d, "mz": r.mz, "fz": r.fz,
                "fx_n": r.fx_n, "fy_n": r.fy_n,
                "trail": r.trail,
                "adhesion_fraction": r.adhesion_fraction,
                "engine": engine,
                "device": device,
                "model": disc.model.name(),
                "discretization": {"panels": disc.panels, "nodes": disc.nodes, "steps": disc.steps},
                "lines": r.lines,
            });
            writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
        }
        Format::Table => {
            let trail = r.trail.map_or("-".to_string(), |t| format!("{t:.6}"));
            writeln!(
                out,
                "slip        (σx, σy, φ) = ({}, {}, {} 1/m)",
                slip.sx, slip.sy, slip.phi
            )?;
            writeln!(
                out,
                "engine      {engine} on {device} (model {})",
                disc.model.name()
            )?;
            writeln!(out, "fx          {:>14.6} N", r.fx)?;
            writeln!(out, "fy          {:>14.6} N", r.fy)?;
            writeln!(out, "mz_d        {:>14.6} N·m", r.mz_d)?;
            writeln!(out, "mz          {:>14.6} N·m", r.mz)?;
            writeln!(out, "fz          {:>14.6} N", r.fz)?;
            writeln!(out, "fx_n        {:>14.6}", r.fx_n)?;
            writeln!(out, "fy_n        {:>14.6}", r.fy_n)?;
            writeln!(out, "trail       {trail:>14} m")?;
            writeln!(out, "adhesion    {:>14.6} of the area", r.adhesion_fraction)?;
        }
    }
    Ok(())
}

fn run_field(a: &FieldArgs) -> Result<()> {
    let tire = load_tire(&a.common)?;
    let disc = discretization(&a.common)?;
    let slip = slip(&a.slip)?;
    if a.common.engine == Engine::Gpu {
        eprintln!("bristle: the field is sampled by the CPU reference engine");
    }
    let f = field(&tire, &slip, &disc, a.nx, a.ny)?;
    check_finite(&f.result)?;
    if f.points
        .iter()
        .any(|p| !(p.e.iter().chain(&p.t).all(|v| v.is_finite())))
    {
        bail!("internal error: non-finite field value; please report this input");
    }
    write_atomic(&a.out, |w| {
        let err = io_err(&a.out);
        writeln!(w, "x,y,state,ex,ey,tx,ty").map_err(&err)?;
        for p in &f.points {
            writeln!(
                w,
                "{:e},{:e},{},{:e},{:e},{:e},{:e}",
                p.x,
                p.y,
                p.state.name(),
                p.e[0],
                p.e[1],
                p.t[0],
                p.t[1]
            )
            .map_err(&err)?;
        }
        Ok(())
    })?;
    if let Some(svg) = &a.svg {
        let text = bristle::svg::field_svg(&tire, &slip, &f);
        let res = write_atomic(svg, |w| w.write_all(text.as_bytes()).map_err(io_err(svg)));
        if let Err(e) = res {
            let _ = std::fs::remove_file(&a.out);
            return Err(e.into());
        }
    }
    eprintln!(
        "bristle: field {}x{} written to {} (Fx/Fz = {:.4}, Fy/Fz = {:.4}, Mz_D = {:.3} N·m)",
        a.nx,
        a.ny,
        a.out.display(),
        f.result.fx_n,
        f.result.fy_n,
        f.result.mz_d
    );
    Ok(())
}

fn run_info() -> Result<()> {
    let adapters = bristle::gpu::list_adapters();
    if adapters.is_empty() {
        println!("no GPU adapters (the GPU engine needs a Vulkan, Metal or DX12 driver;");
        println!("for a software one on Debian/Ubuntu: apt-get install mesa-vulkan-drivers)");
    }
    for a in &adapters {
        println!(
            "{} [{} {}{}] {}",
            a.name,
            a.backend,
            a.device_type,
            if a.software { ", software" } else { "" },
            a.driver
        );
    }
    let (solver, _) = engine::open(EngineChoice::Auto)?;
    println!("engine auto -> {} ({})", solver.name(), solver.device());
    Ok(())
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Solve(a) => run_solve(a),
        Command::Field(a) => run_field(a),
        Command::Params => {
            print!("{DEFAULT_PARAMS_TOML}");
            Ok(())
        }
        Command::Info => run_info(),
    };
    match res {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
