//! The `bristle` command line: one module per command; shared options and helpers here.
//! The binary parses, calls the library and prints; every numeric result comes from the
//! library.

pub(crate) mod characterize;
pub(crate) mod field;
pub(crate) mod fmu;
pub(crate) mod general;
pub(crate) mod info;
pub(crate) mod merge;
pub(crate) mod mf_eval;
pub(crate) mod report;
pub(crate) mod solve;
pub(crate) mod surface;
pub(crate) mod transient;

use anyhow::{Context, Result};
use bristle::engine::{self, EngineChoice, Precision, Solver};
use bristle::model::Tire;
use bristle::options::SolveOptions;
use bristle::slip::Slip;
use bristle::steady::{Discretization, SlidingModel};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Engine option of every command.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Engine {
    /// A hardware GPU if there is one, else the CPU engine.
    Auto,
    /// The CPU reference engine (f64).
    Cpu,
    /// The GPU engine.
    Gpu,
}

impl From<Engine> for EngineChoice {
    fn from(e: Engine) -> EngineChoice {
        match e {
            Engine::Auto => EngineChoice::Auto,
            Engine::Cpu => EngineChoice::Cpu,
            Engine::Gpu => EngineChoice::Gpu,
        }
    }
}

/// Arithmetic of the GPU engine.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum GpuPrecision {
    /// Every adapter.
    F32,
    /// Adapters with SHADER_F64.
    F64,
}

impl From<GpuPrecision> for Precision {
    fn from(p: GpuPrecision) -> Precision {
        match p {
            GpuPrecision::F32 => Precision::F32,
            GpuPrecision::F64 => Precision::F64,
        }
    }
}

/// Output format of `solve`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Format {
    /// JSON object.
    Json,
    /// Aligned table.
    Table,
}

/// Options every solving command takes.
#[derive(Args)]
pub(crate) struct Common {
    /// Parameter file (TOML; `bristle params` prints the default, docs/parameters.md
    /// describes every key); defaults to the data set (11.52).
    #[arg(long)]
    pub(crate) params: Option<PathBuf>,
    /// Engine.
    #[arg(long, value_enum, default_value = "auto")]
    pub(crate) engine: Engine,
    /// Arithmetic of the GPU engine: f32 (every adapter) or f64 (adapters with SHADER_F64).
    #[arg(long = "gpu-precision", value_enum, default_value = "f32")]
    pub(crate) gpu_precision: GpuPrecision,
    /// Uniform panels across the patch width.
    #[arg(long)]
    pub(crate) panels: Option<usize>,
    /// Gauss–Legendre lines per panel.
    #[arg(long)]
    pub(crate) nodes: Option<usize>,
    /// Sliding steps per line length.
    #[arg(long)]
    pub(crate) steps: Option<usize>,
    /// Error tolerance relative to Fz, 1e-9 to 0.1: each steady point is refined (steps or
    /// panels doubled, from the discretization above, at least 4 panels) until its error
    /// estimate err_est is at most T·Fz/3 (and the moment's at most T·Fz·a/3: the estimate is
    /// not below a third of the true error on the validation set). The GPU engine refines
    /// down to what its precision supports and hands a point that needs more to the CPU.
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub(crate) tol: Option<f64>,
    /// Skip the error estimate (err_est, err_est_mz left empty): saves its two companions,
    /// 0.3–1.2× the time of a solve; not with --tol.
    #[arg(long = "no-estimate")]
    pub(crate) no_estimate: bool,
    /// Sliding model of the steady state: exact (11.62), fictitious-linear (11.69),
    /// algebraic (11.70).
    #[arg(long = "sliding-model", default_value = "exact")]
    pub(crate) sliding_model: SlidingModel,
}

impl Common {
    /// The library's options of a solve.
    pub(crate) fn options(&self) -> SolveOptions {
        SolveOptions {
            engine: self.engine.into(),
            precision: self.gpu_precision.into(),
            panels: self.panels,
            nodes: self.nodes,
            steps: self.steps,
            tol: self.tol,
            estimate: !self.no_estimate,
            sliding_model: self.sliding_model,
        }
    }
}

/// The library's error with the flag of the option it concerns, if any (`--tol: tolerance 2
/// is out of range …`).
pub(crate) fn flagged(e: bristle::Error) -> anyhow::Error {
    let flag = match &e {
        bristle::Error::InvalidDiscretization { name: "cells", .. } => Some("--cells"),
        _ => e.option().map(|o| o.flag()),
    };
    match flag {
        Some(f) => anyhow::Error::new(e).context(f),
        None => e.into(),
    }
}

/// One slip point.
#[derive(Args)]
pub(crate) struct SlipArgs {
    /// Longitudinal theoretical slip σx (> 0 braking), |σx| ≤ 1e6.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) sx: f64,
    /// Lateral theoretical slip σy, |σy| ≤ 1e6.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) sy: f64,
    /// Spin slip φ, 1/m (|φ|·a ≤ 1e4).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub(crate) phi: f64,
}

impl SlipArgs {
    /// The slip point, checked against its ranges for `tire`.
    pub(crate) fn slip(&self, tire: &Tire) -> Result<Slip> {
        let s = Slip::checked(self.sx, self.sy, self.phi)?;
        s.validate_for(tire)?;
        Ok(s)
    }
}

/// The vertical-load option of solve, field, characterize and transient.
#[derive(Args)]
pub(crate) struct LoadArgs {
    /// Vertical load F_z, N: one value, or for solve, field and characterize a grid `A:B:N`.
    /// Needs a load model: a [load] table in --params (`bristle params --load` prints one)
    /// [default: the parameter file's load].
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) fz: Option<String>,
}

impl LoadArgs {
    /// The tire at each load asked for (the tire itself without --fz), each with its load.
    pub(crate) fn tires(&self, tire: &Tire) -> Result<Vec<Tire>> {
        let Some(spec) = &self.fz else {
            return Ok(vec![tire.clone()]);
        };
        let r = bristle::surface::Range::parse("fz", spec)?;
        Ok(bristle::surface::tires_at(tire, Some(r))?)
    }

    /// The one tire of a command that solves one load (`what` names it in the refusal).
    pub(crate) fn one_tire(&self, tire: &Tire, what: &str) -> Result<Tire> {
        let mut t = self.tires(tire)?;
        if t.len() != 1 {
            anyhow::bail!("--fz: {what} takes one load (give --fz F, a single value)");
        }
        Ok(t.remove(0))
    }
}

/// The input files of a command (for the refusal of an output that is an input).
pub(crate) fn inputs(c: &Common) -> Vec<&std::path::Path> {
    c.params.as_deref().into_iter().collect()
}

pub(crate) fn load_tire(c: &Common) -> Result<Tire> {
    Ok(match &c.params {
        Some(p) => Tire::from_file(p)?,
        None => Tire::default(),
    })
}

/// The steady discretization of the options, checked.
pub(crate) fn discretization(c: &Common) -> Result<Discretization> {
    c.options().discretization().map_err(flagged)
}

/// Opens the steady engine; `auto` says on stderr which one runs.
pub(crate) fn open_engine(c: &Common) -> Result<Box<dyn Solver>> {
    if c.engine != Engine::Cpu {
        quiet_driver_probe();
    }
    let (solver, note) =
        engine::open_with(c.engine.into(), c.gpu_precision.into()).context("--engine gpu")?;
    // (Only `gpu` can fail: `auto` falls back to the CPU engine and `cpu` never fails.)
    if let Some(n) = note {
        eprintln!("bristle: {n}");
    }
    Ok(solver)
}

/// Opens the transient engine; `auto` says on stderr which one runs.
pub(crate) fn open_transient_engine(c: &Common) -> Result<Box<dyn bristle::transient::Engine>> {
    if c.engine != Engine::Cpu {
        quiet_driver_probe();
    }
    let (e, note) =
        engine::open_transient(c.engine.into(), c.gpu_precision.into()).context("--engine gpu")?;
    if let Some(n) = note {
        eprintln!("bristle: {n}");
    }
    Ok(e)
}

/// What a run gave: the outcome, the seconds it took, and the batch engine's name and
/// device where one ran.
pub(crate) type Solved = (bristle::transient::Outcome, f64, Option<(String, String)>);

/// Runs the request (on the transient engine of --engine where it needs one).
pub(crate) fn run_transient(
    c: &Common,
    req: &bristle::transient::Request,
    tire: &Tire,
    plan: &bristle::transient::Plan,
) -> Result<Solved> {
    let mut engine = req
        .needs_engine(plan)
        .then(|| open_transient_engine(c))
        .transpose()?;
    let t0 = std::time::Instant::now();
    let e = engine
        .as_mut()
        .map(|e| e.as_mut() as &mut dyn bristle::transient::Engine);
    let out = req.run(tire, plan, e, &mut |m| eprintln!("bristle: {m}"))?;
    let about = engine.map(|e| (e.name().to_string(), e.device()));
    Ok((out, t0.elapsed().as_secs_f64(), about))
}

/// Mesa's Wayland probe prints "XDG_RUNTIME_DIR is invalid or not set" on every adapter
/// enumeration when that variable is missing (a headless machine, a batch job). It means
/// nothing for a compute program: give the driver stack a private, empty runtime directory.
pub(crate) fn quiet_driver_probe() {
    let ok = std::env::var_os("XDG_RUNTIME_DIR")
        .map(PathBuf::from)
        .is_some_and(|p| p.is_absolute() && p.is_dir());
    if ok {
        return;
    }
    let dir = std::env::temp_dir().join(format!("bristle-runtime-{}", user_tag()));
    let _ = std::fs::create_dir(&dir);
    // Only a real directory of our own (not a link someone else planted in /tmp).
    let mine = std::fs::symlink_metadata(&dir).is_ok_and(|m| {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            m.is_dir() && user_tag() == m.uid().to_string()
        }
        #[cfg(not(unix))]
        {
            m.is_dir()
        }
    });
    let made = mine && {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).is_ok()
        }
        #[cfg(not(unix))]
        {
            true
        }
    };
    if made {
        // Single-threaded here: engines are opened before any solving starts.
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

fn user_tag() -> String {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let Ok(m) = std::fs::metadata("/proc/self") {
            return m.uid().to_string();
        }
    }
    std::env::var("USER").unwrap_or_else(|_| "user".into())
}

/// Appends `,v` for every value, in bristle's number format.
pub(crate) fn push_nums(line: &mut String, values: impl IntoIterator<Item = f64>) {
    for v in values {
        line.push(',');
        line.push_str(&bristle::number::num(v));
    }
}

/// "1 point", "2 points".
pub(crate) fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// `<stem><suffix>` beside `path` (`fallback` as the stem of a path without one): the
/// companions of an output (`t_fy.svg` beside `t.svg`, `s_plots` beside `s.csv`).
pub(crate) fn beside(path: &std::path::Path, fallback: &str, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or(fallback.into(), |s| s.to_string_lossy().into_owned());
    path.with_file_name(format!("{stem}{suffix}"))
}

/// Pixels per SVG unit of the `--png` pictures (a 720 × 540 plot gives 1440 × 1080).
#[cfg(feature = "png")]
pub(crate) const PNG_SCALE: f32 = 2.0;

/// `--max-memory`'s default, GB ([`bristle::limits::DEFAULT_MAX_MEMORY`]).
pub(crate) const DEFAULT_MAX_MEMORY_GB: f64 = bristle::limits::DEFAULT_MAX_MEMORY / 1e9;

/// `--max-memory GB` in bytes, checked.
pub(crate) fn max_memory_bytes(gb: f64) -> anyhow::Result<f64> {
    if !(gb.is_finite() && gb > 0.0) {
        anyhow::bail!("--max-memory {gb}: allowed a positive number of GB");
    }
    Ok(gb * 1e9)
}

/// The PNG of an SVG picture (`--png`), at [`PNG_SCALE`].
pub(crate) fn png_of(svg: &str) -> Result<Vec<u8>> {
    #[cfg(feature = "png")]
    {
        static WARNED: std::sync::Once = std::sync::Once::new();
        if !bristle::render::raster::fonts_found() {
            WARNED.call_once(|| {
                eprintln!(
                    "bristle: warning: no font found on this system: the PNG pictures have no \
                     text (install one, e.g. Debian's fonts-dejavu-core)"
                )
            });
        }
        Ok(bristle::render::raster::svg_to_png(svg, PNG_SCALE)?)
    }
    #[cfg(not(feature = "png"))]
    {
        let _ = svg;
        anyhow::bail!(
            "this bristle was built without PNG support (the `png` feature): leave out --png"
        )
    }
}

/// An SVG picture claimed in an output set, with its PNG twin (same name, `.png`) where
/// `--png` asks for one.
pub(crate) struct Picture {
    svg: bristle::io::output::OutputFile,
    png: Option<bristle::io::output::OutputFile>,
}

impl Picture {
    /// Claims `path` (and its `.png` twin when `png`) in `set`.
    pub(crate) fn claim(
        set: &mut bristle::io::output::OutputSet,
        path: &std::path::Path,
        png: bool,
    ) -> Result<Picture> {
        let svg = set.file(path)?;
        let png = match png {
            true if !svg.is_regular() => anyhow::bail!(
                "--png writes a file beside the picture: give a file for the SVG, not `{}`",
                path.display()
            ),
            true => Some(set.file(&path.with_extension("png"))?),
            false => None,
        };
        Ok(Picture { svg, png })
    }

    /// Writes the picture (and its PNG).
    pub(crate) fn write(&self, set: &mut bristle::io::output::OutputSet, svg: &str) -> Result<()> {
        set.write_bytes(&self.svg, svg.as_bytes())?;
        if let Some(p) = &self.png {
            set.write_bytes(p, &png_of(svg)?)?;
        }
        Ok(())
    }
}
