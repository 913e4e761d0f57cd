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
    /// The tire action surface over a slip grid: CSV (+ JSON sidecar) and plots.
    Surface(SurfaceArgs),
    /// Transient models (sect. 11.8) for step, sine or tabulated slip inputs.
    Transient(TransientArgs),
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
enum GpuPrecision {
    F32,
    F64,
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
    /// Arithmetic of the GPU engine: f32 (every adapter) or f64 (adapters with SHADER_F64).
    #[arg(long = "gpu-precision", value_enum, default_value = "f32")]
    gpu_precision: GpuPrecision,
    /// Uniform panels across the patch width.
    #[arg(long)]
    panels: Option<usize>,
    /// Gauss–Legendre lines per panel.
    #[arg(long)]
    nodes: Option<usize>,
    /// Sliding steps per line length.
    #[arg(long)]
    steps: Option<usize>,
    /// Sliding model of the steady state: exact (11.62), fictitious-linear (11.69),
    /// algebraic (11.70).
    #[arg(long = "sliding-model", default_value = "exact")]
    sliding_model: String,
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

#[derive(Args)]
struct SurfaceArgs {
    /// σx grid `A:B:N` (N values from A to B inclusive) or one value [default: -0.3:0.3:61].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "kappa")]
    sx: Option<String>,
    /// Practical slip κx grid instead of σx (σx = κx/(1−κx)).
    #[arg(long, allow_hyphen_values = true)]
    kappa: Option<String>,
    /// σy grid `A:B:N` or one value [default: -0.3:0.3:61].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "alpha_deg")]
    sy: Option<String>,
    /// Slip angle grid in degrees instead of σy (σy = (1+σx) tan α; α > 0 gives Fy < 0).
    #[arg(long = "alpha-deg", allow_hyphen_values = true)]
    alpha_deg: Option<String>,
    /// Spin slip φ (1/m): one value or a grid `A:B:N` [default: 0].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "gamma_deg")]
    phi: Option<String>,
    /// Camber grid in degrees instead of φ (φ = −sin γ (1−ε_r)/r_r).
    #[arg(long = "gamma-deg", allow_hyphen_values = true)]
    gamma_deg: Option<String>,
    /// CSV output; the JSON sidecar goes next to it with the extension .json.
    #[arg(long, default_value = "action_surface.csv")]
    out: PathBuf,
    /// Directory for the SVG plots [default: <out stem>_plots].
    #[arg(long)]
    plots: Option<PathBuf>,
    /// Write no plots.
    #[arg(long, conflicts_with = "plots")]
    no_plots: bool,
    /// Slip points per batch (memory is bounded by this, not by the grid).
    #[arg(long, default_value_t = 65536)]
    chunk: usize,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    common: Common,
}

#[derive(Args)]
struct TransientArgs {
    /// linear | semi-nonlinear | nonlinear | full-patch | all.
    #[arg(long, default_value = "all")]
    model: String,
    /// Longitudinal input: step height, sine amplitude, or scale of the table (with --sy
    /// too: combined slip, single-point models only).
    #[arg(long, allow_hyphen_values = true)]
    sx: Option<f64>,
    /// Lateral input: step height, sine amplitude, or scale of the table.
    #[arg(long, allow_hyphen_values = true)]
    sy: Option<f64>,
    /// step | sine | table.
    #[arg(long, default_value = "step")]
    input: String,
    /// Sine wavelength L in m, or a sweep `A:B:N` (gain and phase of the first harmonic).
    #[arg(long, allow_hyphen_values = true)]
    wavelength: Option<String>,
    /// A batch of step heights (step input) or sine amplitudes (sine input) `A:B:N`; then
    /// --sx/--sy only give the direction. Steps write one trace per value; sines the first
    /// harmonic per (amplitude, wavelength).
    #[arg(long, allow_hyphen_values = true)]
    values: Option<String>,
    /// Mean value added to the sine input.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    offset: f64,
    /// CSV with columns s (m), sigma for `--input table` (a header line is allowed).
    #[arg(long)]
    table: Option<PathBuf>,
    /// Constant rolling speed V_r, m/s: adds a time column t = s/V_r.
    #[arg(long, conflicts_with = "speed_table")]
    speed: Option<f64>,
    /// Rolling speed V_r(t) as a CSV `t,V_r` (s, m/s; linear in between): adds a time column
    /// t(s) with s(t) = ∫V_r dt (11.23).
    #[arg(long = "speed-table")]
    speed_table: Option<PathBuf>,
    /// The `--table` gives σ against time t (s) instead of s (needs --speed or --speed-table).
    #[arg(long = "table-time")]
    table_time: bool,
    /// Rolling distance to simulate, m.
    #[arg(long, default_value_t = 0.5)]
    distance: f64,
    /// CSV output.
    #[arg(long, default_value = "transient.csv")]
    out: PathBuf,
    /// SVG comparison of the models (and, with the full patch, `<stem>_pattern.svg`).
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Cells along the patch for the full-patch model (Δs = 2a/cells for every model).
    #[arg(long, default_value_t = bristle::transient::full_patch::DEFAULT_CELLS)]
    cells: usize,
    #[command(flatten)]
    common: Common,
}

fn load_tire(c: &Common) -> Result<Tire> {
    Ok(match &c.params {
        Some(p) => Tire::from_file(p)?,
        None => Tire::default(),
    })
}

fn discretization(c: &Common) -> Result<Discretization> {
    let d = Discretization::default();
    let model = SlidingModel::parse(&c.sliding_model).with_context(|| {
        format!(
            "unknown --sliding-model `{}`: allowed exact, fictitious-linear, algebraic",
            c.sliding_model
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
fn open_engine(c: &Common) -> Result<Box<dyn Solver>> {
    let e = c.engine;
    let precision = match c.gpu_precision {
        GpuPrecision::F32 => bristle::gpu::steady::Precision::F32,
        GpuPrecision::F64 => bristle::gpu::steady::Precision::F64,
    };
    let choice = match e {
        Engine::Auto => EngineChoice::Auto,
        Engine::Cpu => EngineChoice::Cpu,
        Engine::Gpu => EngineChoice::Gpu,
    };
    let (solver, note) = engine::open_with(choice, precision).context("--engine gpu")?;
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
    let mut solver = open_engine(&a.common)?;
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

fn sidecar_path(out: &std::path::Path) -> PathBuf {
    if out.extension().is_some_and(|e| e == "json") {
        let mut s = out.as_os_str().to_os_string();
        s.push(".meta.json");
        PathBuf::from(s)
    } else {
        out.with_extension("json")
    }
}

fn tire_json(t: &Tire) -> serde_json::Value {
    let mut v = serde_json::json!({
        "shape": t.shape.name(), "a": t.a, "b": t.b, "p0": t.p0, "fz": t.fz(),
        "mu0": t.mu0, "chi": t.chi, "mu1": t.mu1(), "kx": t.kx, "ky": t.ky,
        "wx": t.wx, "wy": t.wy, "rr": t.rr, "eps_r": t.eps_r, "c_r": t.c_r,
    });
    if let bristle::model::Shape::Superellipse { n } = t.shape {
        v["n"] = serde_json::json!(n);
    }
    v
}

fn characteristics(t: &Tire) -> serde_json::Value {
    use bristle::analytic as an;
    let c = an::linear_stiffness(t);
    let (sx, sy) = an::relaxation_lengths(t);
    let mut v = serde_json::json!({
        "c_sigma_x_N": c.c_sigma_x, "c_sigma_y_N": c.c_sigma_y, "c_phi_Nm": c.c_phi,
        "c_m_sigma_Nm": c.c_m_sigma, "c_m_phi_Nm2": c.c_m_phi, "c_gamma_N_per_rad": c.c_gamma,
        "sigma_s": an::sigma_s(t), "relaxation_length_x_m": sx, "relaxation_length_y_m": sy,
        "fz_N": t.fz(),
    });
    if t.shape == bristle::model::Shape::Rectangle && t.is_isotropic() {
        v["sigma_peak"] = serde_json::json!(an::rect_sigma_peak(t));
        v["mu_peak"] = serde_json::json!(an::rect_mu_peak(t));
    }
    v
}

fn run_surface(a: &SurfaceArgs) -> Result<()> {
    use bristle::surface::{Grid, Range, XAxis, YAxis, ZAxis};
    let x = match (&a.sx, &a.kappa) {
        (_, Some(k)) => XAxis::Kappa(Range::parse("kappa", k)?),
        (Some(s), None) => XAxis::Sigma(Range::parse("sx", s)?),
        (None, None) => XAxis::Sigma(Range::parse("sx", "-0.3:0.3:61")?),
    };
    let y = match (&a.sy, &a.alpha_deg) {
        (_, Some(v)) => YAxis::AlphaDeg(Range::parse("alpha-deg", v)?),
        (Some(s), None) => YAxis::Sigma(Range::parse("sy", s)?),
        (None, None) => YAxis::Sigma(Range::parse("sy", "-0.3:0.3:61")?),
    };
    let z = match (&a.phi, &a.gamma_deg) {
        (_, Some(g)) => ZAxis::GammaDeg(Range::parse("gamma-deg", g)?),
        (Some(p), None) => ZAxis::Phi(Range::parse("phi", p)?),
        (None, None) => ZAxis::Phi(Range::single(0.0)),
    };
    let grid = Grid { x, y, z };
    grid.validate()?;
    if a.chunk == 0 {
        bail!("--chunk 0: allowed 1 to 4194304");
    }
    let tire = load_tire(&a.common)?;
    let disc = discretization(&a.common)?;
    let mut solver = open_engine(&a.common)?;
    let plots_dir = if a.no_plots {
        None
    } else {
        Some(a.plots.clone().unwrap_or_else(|| {
            let stem = a.out.file_stem().map_or("action_surface".into(), |s| {
                s.to_string_lossy().into_owned()
            });
            a.out.with_file_name(format!("{stem}_plots"))
        }))
    };
    let created_dir = match &plots_dir {
        Some(d) if !d.exists() => {
            std::fs::create_dir_all(d)
                .with_context(|| format!("cannot create the plot directory `{}`", d.display()))?;
            Some(d.clone())
        }
        _ => None,
    };
    let res = surface_body(
        a,
        &grid,
        &tire,
        &disc,
        solver.as_mut(),
        plots_dir.as_deref(),
    );
    if res.is_err() {
        if let Some(d) = created_dir {
            let _ = std::fs::remove_dir(d); // only if still empty
        }
    }
    res
}

fn surface_body(
    a: &SurfaceArgs,
    grid: &bristle::surface::Grid,
    tire: &Tire,
    disc: &Discretization,
    solver: &mut dyn Solver,
    plots_dir: Option<&std::path::Path>,
) -> Result<()> {
    use bristle::surface as sf;
    let _ =
        ctrlc::set_handler(|| sf::INTERRUPTED.store(true, std::sync::atomic::Ordering::Relaxed));
    let total = grid.len();
    use std::io::IsTerminal;
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(total as u64);
        if let Ok(st) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} points, {per_sec}, eta {eta}",
        ) {
            b.set_style(st);
        }
        b
    });
    let mut collector = bristle::surface_plots::PlotCollector::new(grid);
    let t0 = std::time::Instant::now();
    write_atomic(&a.out, |w| {
        let err = io_err(&a.out);
        writeln!(w, "{}", grid.header()).map_err(&err)?;
        sf::run(
            tire,
            disc,
            grid,
            &mut *solver,
            a.chunk,
            |start, pts, res| {
                w.write_all(&sf::format_rows(pts, res)).map_err(&err)?;
                collector.take(start, pts, res);
                Ok(())
            },
            |done| {
                if let Some(b) = &bar {
                    b.set_position(done as u64);
                }
            },
        )
    })?;
    let elapsed = t0.elapsed().as_secs_f64();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let cleanup = |paths: &[&std::path::Path]| {
        for p in paths {
            let _ = std::fs::remove_file(p);
        }
    };
    let side = sidecar_path(&a.out);
    let meta = serde_json::json!({
        "bristle_version": env!("CARGO_PKG_VERSION"),
        "csv": a.out.file_name().map(|n| n.to_string_lossy().into_owned()),
        "rows": total,
        "columns": grid.header().split(',').collect::<Vec<_>>(),
        "grid": grid.to_json(),
        "params": tire_json(tire),
        "engine": solver.name(),
        "device": solver.device(),
        "discretization": {"panels": disc.panels, "nodes": disc.nodes, "steps": disc.steps, "model": disc.model.name()},
        "run_time_s": elapsed,
        "points_per_second": total as f64 / elapsed.max(1e-12),
        "characteristics": characteristics(tire),
    });
    let text = serde_json::to_string_pretty(&meta)?;
    if let Err(e) = write_atomic(&side, |w| {
        w.write_all(text.as_bytes()).map_err(io_err(&side))
    }) {
        cleanup(&[&a.out]);
        return Err(e.into());
    }
    let mut written = Vec::new();
    if let Some(dir) = plots_dir {
        let pics = match collector.render(tire, disc, &mut *solver) {
            Ok(p) => p,
            Err(e) => {
                cleanup(&[&a.out, &side]);
                return Err(e.into());
            }
        };
        for (name, svg) in pics {
            let p = dir.join(&name);
            if let Err(e) = write_atomic(&p, |w| w.write_all(svg.as_bytes()).map_err(io_err(&p))) {
                cleanup(&[&a.out, &side]);
                return Err(e.into());
            }
            written.push(name);
        }
    }
    eprintln!(
        "bristle: {total} points on {} in {elapsed:.3} s ({:.0} points/s) -> {}, {}{}",
        solver.name(),
        total as f64 / elapsed.max(1e-12),
        a.out.display(),
        side.display(),
        plots_dir.map_or(String::new(), |d| format!(
            ", {} plots in {}",
            written.len(),
            d.display()
        ))
    );
    Ok(())
}

/// Two numeric columns of a CSV (a header line and `#` comments allowed).
fn read_pairs(path: &std::path::Path) -> Result<(Vec<f64>, Vec<f64>)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the table `{}`", path.display()))?;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed = (cols.len() >= 2)
            .then(|| Some((cols[0].parse::<f64>().ok()?, cols[1].parse::<f64>().ok()?)))
            .flatten();
        match parsed {
            Some((x, y)) => {
                a.push(x);
                b.push(y);
            }
            None if n == 0 => {} // header
            None => bail!(
                "table `{}` line {}: expected two numbers separated by a comma, got `{line}`",
                path.display(),
                n + 1
            ),
        }
    }
    Ok((a, b))
}

fn read_table(
    path: &std::path::Path,
    scale: f64,
    time: Option<&bristle::transient::TimeMap>,
) -> Result<bristle::transient::Input> {
    let (x, sigma) = read_pairs(path)?;
    let s = match time {
        Some(m) => x.iter().map(|&t| m.s_of_t(t)).collect(),
        None => x,
    };
    let input = bristle::transient::Input::Table {
        s,
        sigma: sigma.iter().map(|v| v * scale).collect(),
    };
    input.validate()?;
    Ok(input)
}

fn run_transient(a: &TransientArgs) -> Result<()> {
    use bristle::surface::Range;
    use bristle::transient::{self as tr, full_patch, plots, Direction, Input, Model};
    for (name, v) in [("sx", a.sx), ("sy", a.sy)] {
        if let Some(v) = v {
            if !v.is_finite() {
                bail!("input `{name}` = {v} is invalid: allowed a finite number");
            }
        }
    }
    let combined = a.sx.is_some() && a.sy.is_some();
    let (dir, v) = match (a.sx, a.sy) {
        (Some(v), _) => (Direction::X, v),
        (None, Some(v)) => (Direction::Y, v),
        (None, None) => bail!("give the input direction and value: --sx V or --sy V"),
    };
    let tire = load_tire(&a.common)?;
    let disc = discretization(&a.common)?;
    let mut models: Vec<Model> = if a.model == "all" {
        Model::ALL.to_vec()
    } else {
        vec![Model::parse(&a.model).with_context(|| {
            format!(
                "unknown --model `{}`: allowed linear, semi-nonlinear, nonlinear, full-patch, all",
                a.model
            )
        })?]
    };
    let one_direction = "the full-patch model assumes one direction at a time \
                         (sect. 11.8.2, assumption 3): give --sx or --sy, not both";
    if a.model == "all" {
        let why = if combined {
            Some(one_direction.to_string())
        } else {
            full_patch::check_assumptions(&tire)
                .err()
                .map(|e| e.to_string())
        };
        if let Some(why) = why {
            eprintln!("bristle: full-patch model skipped: {why}");
            models.retain(|m| *m != Model::FullPatch);
        }
    } else if models[0] == Model::FullPatch {
        if combined {
            bail!("{one_direction}");
        }
        full_patch::check_assumptions(&tire)?;
    }
    if !(8..=100_000).contains(&a.cells) {
        bail!("--cells {}: allowed 8 to 100000", a.cells);
    }
    let h = 2.0 * tire.a / a.cells as f64;
    let wl = a
        .wavelength
        .as_deref()
        .map(|w| Range::parse("wavelength", w))
        .transpose()?;
    let time = match (a.speed, &a.speed_table) {
        (Some(v), _) => Some(tr::TimeMap::constant(v)?),
        (None, Some(p)) => {
            let (t, v) = read_pairs(p)?;
            Some(tr::TimeMap::table(&t, &v)?)
        }
        (None, None) => None,
    };
    if a.table_time && time.is_none() {
        bail!("--table-time needs the rolling speed: --speed V or --speed-table FILE");
    }
    let table_time = if a.table_time { time.as_ref() } else { None };
    let make = |v: f64| -> Result<Input> {
        Ok(match a.input.as_str() {
            "step" => Input::Step { sigma: v },
            "sine" => {
                let w = wl.context("--input sine needs --wavelength L (m) or A:B:N")?;
                if w.from <= 0.0 {
                    bail!("--wavelength {}: allowed > 0 m", w.from);
                }
                Input::Sine {
                    amplitude: v,
                    wavelength: w.from,
                    offset: a.offset,
                }
            }
            "table" => read_table(
                a.table
                    .as_deref()
                    .context("--input table needs --table FILE")?,
                v,
                table_time,
            )?,
            other => bail!("unknown --input `{other}`: allowed step, sine, table"),
        })
    };
    let input = make(v)?;
    let values: Option<Vec<f64>> = a
        .values
        .as_deref()
        .map(|r| Range::parse("values", r).map(|r| (0..r.n).map(|i| r.value(i)).collect()))
        .transpose()?;
    if values.is_some() && combined {
        bail!("--values drives one direction: give --sx or --sy, not both");
    }
    if let (true, Some(w)) = (a.input == "sine", wl) {
        if w.n > 1 || values.is_some() {
            if combined {
                bail!("a sine sweep drives one direction: give --sx or --sy, not both");
            }
            let amps = values.clone().unwrap_or_else(|| vec![v]);
            return run_sweep(a, &tire, &disc, &models, dir, &amps, w);
        }
    }
    if let Some(vals) = &values {
        if a.input != "step" {
            bail!("--values batches step heights (--input step) or sine amplitudes (--input sine)");
        }
        return run_step_batch(a, &tire, &disc, &models, dir, vals, h);
    }
    let yinput = match (combined, a.sy) {
        (true, Some(vy)) => Some(make(vy)?),
        _ => None,
    };
    input.validate()?;
    if let Some(y) = &yinput {
        y.validate()?;
    }
    bristle::transient::single::check(&input, a.distance, h)?;
    let mut snaps: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut traces = Vec::new();
    for &m in &models {
        let t = if m == Model::FullPatch {
            // Snapshots of e(x) for the stress pattern: 9 distances over 1.2 patch lengths.
            let every = ((1.2 * 2.0 * tire.a / h) / 8.0).round().max(1.0) as usize;
            let mut step = 0usize;
            full_patch::full_patch_observed(
                &tire,
                dir,
                &input,
                a.distance,
                a.cells,
                &mut |s, x, e| {
                    if step % every == 0 && snaps.len() < 9 {
                        snaps.push((s, x.to_vec(), e.to_vec()));
                    }
                    step += 1;
                },
            )?
        } else if let Some(yin) = &yinput {
            let sig = tr::single::Slips {
                x: Some(&input),
                y: Some(yin),
            };
            match m {
                Model::Linear => tr::single::linear_combined(&tire, sig, a.distance, h),
                Model::SemiNonlinear => {
                    tr::single::semi_nonlinear_combined(&tire, &disc, sig, a.distance, h)
                }
                _ => tr::single::nonlinear_combined(&tire, &disc, sig, a.distance, h),
            }
        } else {
            tr::run(m, &tire, &disc, dir, &input, a.distance, h, a.cells)?
        };
        traces.push(t);
    }
    let n = traces[0].s.len();
    write_atomic(&a.out, |w| {
        let err = io_err(&a.out);
        let mut head = String::from(if time.is_some() {
            "s,t,sigma_x,sigma_y"
        } else {
            "s,sigma_x,sigma_y"
        });
        for t in &traces {
            let sfx = if traces.len() == 1 {
                String::new()
            } else {
                format!("_{}", t.model.name())
            };
            for c in ["rho_x", "rho_y", "fx", "fy", "qx", "qy"] {
                head.push_str(&format!(",{c}{sfx}"));
            }
        }
        writeln!(w, "{head}").map_err(&err)?;
        for k in 0..n {
            let s = traces[0].s[k];
            let sig = input.at(s);
            let (sgx, sgy) = match &yinput {
                Some(y) => (sig, y.at(s)),
                None if dir == Direction::X => (sig, 0.0),
                None => (0.0, sig),
            };
            let mut line = match &time {
                Some(m) => format!("{s},{},{sgx},{sgy}", m.t_of_s(s)),
                None => format!("{s},{sgx},{sgy}"),
            };
            for t in &traces {
                let (r, f, q) = (t.rho[k], t.f[k], t.q[k]);
                for v in [r[0], r[1], f[0], f[1], q[0], q[1]] {
                    line.push_str(&format!(",{}", v + 0.0));
                }
            }
            writeln!(w, "{line}").map_err(&err)?;
        }
        Ok(())
    })?;
    if let Some(svg) = &a.svg {
        let comp = match (&yinput, dir) {
            (Some(_), _) => format!("σx = {v}, σy = {}", a.sy.unwrap_or(0.0)),
            (None, Direction::X) => format!("σx = {v}"),
            (None, Direction::Y) => format!("σy = {v}"),
        };
        let title = format!(
            "{} input {comp}: {} (Figs. 11.56/11.58)",
            a.input, tire.shape
        );
        let stem = svg
            .file_stem()
            .map_or("transient".into(), |s| s.to_string_lossy().into_owned());
        let mut files = vec![(svg.clone(), plots::comparison(&traces, dir, &title))];
        if yinput.is_some() {
            files.push((
                svg.with_file_name(format!("{stem}_fy.svg")),
                plots::comparison(&traces, Direction::Y, &format!("{title}, lateral")),
            ));
        }
        if !snaps.is_empty() {
            let k = if dir == Direction::X {
                tire.kx
            } else {
                tire.ky
            };
            files.push((
                svg.with_file_name(format!("{stem}_pattern.svg")),
                plots::pattern(
                    &snaps,
                    k,
                    dir,
                    &format!("full patch: stress along the patch, {comp} (Figs. 11.57/11.59)"),
                ),
            ));
        }
        for (p, text) in &files {
            if let Err(e) = write_atomic(p, |w| w.write_all(text.as_bytes()).map_err(io_err(p))) {
                let _ = std::fs::remove_file(&a.out);
                for (q, _) in &files {
                    let _ = std::fs::remove_file(q);
                }
                return Err(e.into());
            }
        }
    }
    eprintln!(
        "bristle: {} model(s), {n} samples over {} m -> {}",
        traces.len(),
        a.distance,
        a.out.display()
    );
    Ok(())
}

/// A batch of step inputs: one trace per (step height, model), long format; the full patch
/// as one GPU batch when the engine is a GPU.
#[allow(clippy::too_many_arguments, reason = "the batch's inputs")]
fn run_step_batch(
    a: &TransientArgs,
    tire: &Tire,
    disc: &Discretization,
    models: &[bristle::transient::Model],
    dir: bristle::transient::Direction,
    values: &[f64],
    h: f64,
) -> Result<()> {
    use bristle::transient::{self as tr, Input, Model};
    let inputs: Vec<Input> = values.iter().map(|&v| Input::Step { sigma: v }).collect();
    for i in &inputs {
        tr::single::check(i, a.distance, h)?;
    }
    let mut kernel = match a.common.engine {
        Engine::Cpu => None,
        Engine::Gpu => Some(bristle::gpu::transient::open(true).context("--engine gpu")?),
        Engine::Auto => bristle::gpu::transient::open(false).ok(),
    };
    let mut traces: Vec<(f64, tr::Trace)> = Vec::new();
    for &m in models {
        if let (Some(k), Model::FullPatch) = (&mut kernel, m) {
            eprintln!("bristle: full-patch batch on the GPU");
            let ts = k.run(tire, dir, &inputs, a.distance, a.cells)?;
            traces.extend(values.iter().copied().zip(ts));
        } else {
            for (v, inp) in values.iter().zip(&inputs) {
                traces.push((
                    *v,
                    tr::run(m, tire, disc, dir, inp, a.distance, h, a.cells)?,
                ));
            }
        }
    }
    write_atomic(&a.out, |w| {
        let err = io_err(&a.out);
        writeln!(w, "value,model,s,sigma_x,sigma_y,rho_x,rho_y,fx,fy,qx,qy").map_err(&err)?;
        for (v, t) in &traces {
            for k in 0..t.s.len() {
                let (sx, sy) = if dir == tr::Direction::X {
                    (*v, 0.0)
                } else {
                    (0.0, *v)
                };
                let (r, f, q) = (t.rho[k], t.f[k], t.q[k]);
                writeln!(
                    w,
                    "{v},{},{},{sx},{sy},{},{},{},{},{},{}",
                    t.model.name(),
                    t.s[k],
                    r[0] + 0.0,
                    r[1] + 0.0,
                    f[0] + 0.0,
                    f[1] + 0.0,
                    q[0] + 0.0,
                    q[1] + 0.0
                )
                .map_err(&err)?;
            }
        }
        Ok(())
    })?;
    eprintln!(
        "bristle: {} step heights x {} model(s) -> {}",
        values.len(),
        models.len(),
        a.out.display()
    );
    Ok(())
}

#[allow(clippy::too_many_arguments, reason = "the sweep's inputs")]
fn run_sweep(
    a: &TransientArgs,
    tire: &Tire,
    disc: &Discretization,
    models: &[bristle::transient::Model],
    dir: bristle::transient::Direction,
    amps: &[f64],
    wl: bristle::surface::Range,
) -> Result<()> {
    use bristle::transient::sweep;
    if amps.contains(&0.0) {
        bail!("a sine sweep needs non-zero amplitudes (--sx, --sy or --values)");
    }
    let wls: Vec<f64> = (0..wl.n).map(|i| wl.value(i)).collect();
    // The full patch runs as one GPU batch when the engine is a GPU (`gpu`, or `auto` with a
    // hardware adapter); everything else on the CPU, wavelengths in parallel.
    let mut kernel = match a.common.engine {
        Engine::Cpu => None,
        Engine::Gpu => Some(bristle::gpu::transient::open(true).context("--engine gpu")?),
        Engine::Auto => bristle::gpu::transient::open(false).ok(),
    };
    let mut rows = Vec::new();
    for &amp in amps {
        for &m in models {
            let h = match (&mut kernel, m) {
                (Some(k), bristle::transient::Model::FullPatch) => {
                    eprintln!("bristle: full-patch sweep on the GPU");
                    sweep::sweep_gpu(k, tire, dir, amp, a.offset, &wls, a.cells)?
                }
                _ => sweep::sweep_cpu(tire, disc, m, dir, amp, a.offset, &wls, a.cells)?,
            };
            rows.push((amp, m, h));
        }
    }
    write_atomic(&a.out, |w| {
        let err = io_err(&a.out);
        writeln!(
            w,
            "wavelength,amplitude,offset,model,gain,phase_deg,gain_linear_11_138,phase_linear_11_138_deg"
        )
        .map_err(&err)?;
        for (amp, m, hs) in &rows {
            for h in hs {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{}",
                    h.wavelength,
                    amp,
                    a.offset,
                    m.name(),
                    h.gain,
                    h.phase.to_degrees(),
                    h.gain_linear,
                    h.phase_linear.to_degrees()
                )
                .map_err(&err)?;
            }
        }
        Ok(())
    })?;
    eprintln!(
        "bristle: sine sweep over {} wavelengths -> {}",
        wls.len(),
        a.out.display()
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
        Command::Surface(a) => run_surface(a),
        Command::Transient(a) => run_transient(a),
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
            if bristle::surface::INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) {
                return std::process::ExitCode::from(130);
            }
            std::process::ExitCode::FAILURE
        }
    }
}
