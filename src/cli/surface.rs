//! `bristle surface`: the tire action surface over a slip grid, streamed to CSV with its
//! JSON sidecar and plots, all committed together.

use super::{discretization, inputs, load_tire, open_engine, plural, Common};
use anyhow::{bail, Context, Result};
use bristle::io::output::{io_err, OutputFile, OutputSet};
use bristle::model::Tire;
use bristle::steady::Discretization;
use bristle::surface::{self as sf, Grid, Range, XAxis, YAxis, ZAxis};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `bristle surface`.
#[derive(Args)]
pub(crate) struct SurfaceArgs {
    /// σx grid `A:B:N` (N values from A to B inclusive) or one value [default: -0.3:0.3:61].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "kappa")]
    pub(crate) sx: Option<String>,
    /// Practical slip κx grid instead of σx (σx = κx/(1−κx)).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) kappa: Option<String>,
    /// σy grid `A:B:N` or one value [default: -0.3:0.3:61].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "alpha_deg")]
    pub(crate) sy: Option<String>,
    /// Slip angle grid in degrees instead of σy (σy = (1+σx) tan α; α > 0 gives Fy < 0).
    #[arg(long = "alpha-deg", allow_hyphen_values = true)]
    pub(crate) alpha_deg: Option<String>,
    /// Spin slip φ (1/m): one value or a grid `A:B:N` [default: 0].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "gamma_deg")]
    pub(crate) phi: Option<String>,
    /// Camber grid in degrees instead of φ (φ = −sin γ (1−ε_r)/r_r).
    #[arg(long = "gamma-deg", allow_hyphen_values = true)]
    pub(crate) gamma_deg: Option<String>,
    /// Vertical loads F_z, N: a grid `A:B:N` or one value, outermost in the row order (the CSV's
    /// fz column holds it). Needs a load model: a [load] table in --params (`bristle params
    /// --load` prints one) [default: the parameter file's load].
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) fz: Option<String>,
    /// CSV output (`-` for standard output); the JSON sidecar goes next to a regular file
    /// with the extension .json.
    #[arg(long, default_value = "action_surface.csv")]
    pub(crate) out: PathBuf,
    /// Directory for the SVG plots [default: <out stem>_plots beside a regular --out].
    #[arg(long)]
    pub(crate) plots: Option<PathBuf>,
    /// Write no plots.
    #[arg(long, conflicts_with = "plots")]
    pub(crate) no_plots: bool,
    /// Also write each plot as PNG (the same name with .png, 2 pixels per SVG unit), for
    /// reports and slides.
    #[arg(long, conflicts_with = "no_plots")]
    pub(crate) png: bool,
    /// Also write the surface as a TYDEX measurement file (ISO signs, W-axis: LONGSLIP,
    /// SLIPANGL and INCLANGL in degrees, FZW, FXW, FYW, MZW), for Magic Formula fitting tools.
    #[arg(long)]
    pub(crate) tydex: Option<PathBuf>,
    /// One self-contained HTML report of the run: parameters, grid, engine and timings,
    /// characteristic numbers, every plot inline and the CSV's first rows (no network, no
    /// other file; readable on a phone, printable).
    #[arg(long)]
    pub(crate) report: Option<PathBuf>,
    /// Output format: `csv`, or `parquet` (typed columns, one row group per chunk, the
    /// sidecar's metadata in the file) [default: by the extension of --out: .parquet or .pq
    /// is Parquet, anything else CSV].
    #[arg(long, value_parser = ["csv", "parquet"])]
    pub(crate) format: Option<String>,
    /// Solve only shard K of N (`K/N`, 1 ≤ K ≤ N): the K-th of N contiguous slices of the
    /// grid's row order, written as a CSV with the header and its rows, the sidecar naming
    /// its row range; `bristle merge` joins the shards into the whole surface (a Slurm job
    /// array or a Kubernetes indexed Job runs one shard per task). No plots, report or
    /// TYDEX file: those come from the whole surface.
    #[arg(long)]
    pub(crate) shard: Option<String>,
    /// Slip points per batch (memory is bounded by this, not by the grid).
    #[arg(long, default_value_t = 65536)]
    pub(crate) chunk: usize,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
    #[command(flatten)]
    pub(crate) common: Common,
}

/// The sidecar of a CSV: the same name with `.json` (`x.json.meta.json` for `x.json`).
pub(crate) fn sidecar_path(out: &Path) -> PathBuf {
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
    if let Some(l) = &t.load {
        v["load"] =
            serde_json::json!({"fz0": l.fz0, "na": l.na, "nb": l.nb, "p_mu": l.p_mu, "cz": l.cz});
    }
    v
}

fn grid(a: &SurfaceArgs) -> Result<Grid> {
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
    let fz = a.fz.as_deref().map(|f| Range::parse("fz", f)).transpose()?;
    let grid = Grid { x, y, z, fz };
    grid.validate()?;
    Ok(grid)
}

/// TYDEX needs an inclination angle and a practical slip: every φ of the grid must be a
/// camber angle's (|φ| r_r/(1 − ε_r) ≤ 1) and σx > −1, checked before anything is solved.
fn tydex_check(tire: &Tire, grid: &Grid) -> Result<()> {
    if let ZAxis::Phi(r) = grid.z {
        for phi in [r.from, r.to] {
            bristle::slip::camber_from_phi(phi, tire.eps_r, tire.rr).with_context(|| {
                format!(
                    "--tydex: the spin slip phi = {phi} 1/m has no camber angle (TYDEX's INCLANGL)"
                )
            })?;
        }
    }
    if let XAxis::Sigma(r) = grid.x {
        if r.from <= -1.0 {
            bail!(
                "--tydex: sx = {} has no longitudinal slip (LONGSLIP needs sx > -1)",
                r.from
            );
        }
    }
    Ok(())
}

/// Parses `--shard K/N` for a grid of `total` rows: (K, N) with 1 ≤ K ≤ N ≤ total.
pub(crate) fn parse_shard(s: &str, total: usize) -> Result<(usize, usize)> {
    let bad = || {
        anyhow::anyhow!(
            "--shard `{s}`: allowed K/N with whole numbers 1 <= K <= N <= {total} (the grid's rows)"
        )
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if !(1 <= k && k <= n && n <= total) {
        return Err(bad());
    }
    Ok((k, n))
}

/// The rows a run solves and how it writes them (`--shard`, `--format`, `--chunk`), checked
/// before anything else.
struct Job {
    req: sf::Request,
    shard: Option<(usize, usize)>,
    parquet: bool,
}

impl Job {
    fn parse(a: &SurfaceArgs) -> Result<Job> {
        let grid = grid(a)?;
        let shard = a
            .shard
            .as_deref()
            .map(|s| parse_shard(s, grid.len()))
            .transpose()?;
        if shard.is_some()
            && (a.plots.is_some() || a.png || a.report.is_some() || a.tydex.is_some())
        {
            bail!(
                "--shard solves part of the grid: its plots, --report and --tydex come from the \
                 whole surface (merge the shards with `bristle merge`, then run the whole grid for \
                 pictures); leave --plots, --png, --report and --tydex out"
            );
        }
        let rows = match shard {
            Some((k, n)) => sf::shard_rows(grid.len(), k, n),
            None => 0..grid.len(),
        };
        let parquet = match a.format.as_deref() {
            Some(f) => f == "parquet",
            None => a
                .out
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("parquet") || e.eq_ignore_ascii_case("pq")),
        };
        if parquet && shard.is_some() {
            bail!(
                "--shard writes CSV shards (`bristle merge` joins them byte for byte): give --out \
                 FILE.csv"
            );
        }
        if !(1..=sf::MAX_CHUNK).contains(&a.chunk) {
            bail!("--chunk {}: allowed 1 to {}", a.chunk, sf::MAX_CHUNK);
        }
        let disc = discretization(&a.common)?;
        let req = sf::Request {
            rows,
            ..sf::Request::new(grid, disc, a.chunk)
        };
        Ok(Job {
            req,
            shard,
            parquet,
        })
    }
}

/// The outputs of a run, claimed (and checked against the inputs and each other) before
/// anything is solved.
struct Outputs {
    csv: OutputFile,
    side: Option<(PathBuf, OutputFile)>,
    plots_path: Option<PathBuf>,
    tydex: Option<OutputFile>,
    report: Option<OutputFile>,
}

impl Outputs {
    fn claim(a: &SurfaceArgs, job: &Job, set: &mut OutputSet, tire: &Tire) -> Result<Outputs> {
        let csv = set.file(&a.out)?;
        if job.shard.is_some() && !csv.is_regular() {
            bail!(
                "--shard writes a file with its sidecar for `bristle merge`: give --out FILE, not -"
            );
        }
        let side = if csv.is_regular() {
            Some((sidecar_path(&a.out), set.file(&sidecar_path(&a.out))?))
        } else {
            None
        };
        let plots_path = match (&a.plots, a.no_plots || job.shard.is_some()) {
            (_, true) => None,
            (Some(p), false) => Some(p.clone()),
            (None, false) if csv.is_regular() => {
                Some(super::beside(&a.out, "action_surface", "_plots"))
            }
            (None, false) => None,
        };
        let tydex = a.tydex.as_deref().map(|p| set.file(p)).transpose()?;
        let report = a.report.as_deref().map(|p| set.file(p)).transpose()?;
        if tydex.is_some() {
            tydex_check(tire, &job.req.grid)?;
        }
        Ok(Outputs {
            csv,
            side,
            plots_path,
            tydex,
            report,
        })
    }
}

/// What every chunk of a run feeds besides its output: the CSV's first lines for the
/// report, the TYDEX rows, the plots' samples, the CPU fallbacks and the accuracy.
struct Sink<'a> {
    disc: &'a Discretization,
    head: Option<Vec<String>>,
    tydex_rows: Option<Vec<Vec<f64>>>,
    collector: bristle::render::surface_plots::PlotCollector,
    fallbacks: usize,
    accuracy: Accuracy,
    /// FNV-1a of the CSV's bytes as written, for a shard only (its sidecar carries it for
    /// `merge`; a whole surface's bytes are not hashed).
    csv_hash: Option<u64>,
}

impl Sink<'_> {
    /// Continues the shard's checksum with `bytes` where there is one.
    fn hash(&mut self, bytes: Option<&[u8]>) {
        if let (Some(h), Some(b)) = (self.csv_hash.as_mut(), bytes) {
            *h = bristle::io::output::fnv1a(*h, b);
        }
    }

    /// Takes one chunk and the CSV text of its rows where it was formatted.
    fn take(
        &mut self,
        c: &sf::Chunk<'_>,
        rows_text: Option<&[u8]>,
    ) -> Result<(), bristle::error::Error> {
        self.hash(rows_text);
        let (pts, res) = (c.pts, c.res);
        if let Some(head) = self
            .head
            .as_mut()
            .filter(|h| h.len() <= super::report::CSV_ROWS)
        {
            let more = super::report::CSV_ROWS + 1 - head.len();
            let n = more.min(pts.len());
            let own;
            let text = match rows_text {
                Some(t) => String::from_utf8_lossy(t),
                None => {
                    own = sf::format_rows(&pts[..n], &res[..n]);
                    String::from_utf8_lossy(&own)
                }
            };
            head.extend(text.lines().take(more).map(String::from));
        }
        if let Some(rows) = self.tydex_rows.as_mut() {
            for ((slip, inp), r) in pts.iter().zip(res) {
                rows.push(bristle::io::tydex::surface_row(c.tire, slip, inp, r)?);
            }
        }
        self.collector.take(c);
        self.fallbacks += c.fallbacks;
        self.accuracy.take(c.tire, self.disc, res, c.tol_fallbacks);
        Ok(())
    }
}

/// What the sidecar says of a run, beside what its chunks tallied.
struct Meta<'a> {
    a: &'a SurfaceArgs,
    job: &'a Job,
    tire: &'a Tire,
    engine: (&'static str, String),
    characteristics: serde_json::Value,
}

impl Meta<'_> {
    /// The sidecar's JSON after `elapsed` seconds.
    fn json(&self, sink: &Sink<'_>, elapsed: f64) -> serde_json::Value {
        let (a, disc) = (self.a, &self.job.req.disc);
        let total = self.job.req.rows.len();
        let columns: Vec<&str> = self.job.req.grid.columns().iter().map(|c| c.name).collect();
        serde_json::json!({
            "bristle_version": env!("CARGO_PKG_VERSION"),
            (if self.job.parquet { "parquet" } else { "csv" }): a.out.file_name().map(|n| n.to_string_lossy().into_owned()),
            "rows": total,
            "columns": columns,
            "grid": self.job.req.grid.to_json(),
            "params": tire_json(self.tire),
            "engine": self.engine.0,
            "device": self.engine.1,
            "cpu_fallback_points": sink.fallbacks,
            "discretization": {"panels": disc.panels, "nodes": disc.nodes, "steps": disc.steps, "model": disc.model.name(), "tol": disc.tol},
            "accuracy": sink.accuracy.to_json(),
            "run_time_s": elapsed,
            "points_per_second": total as f64 / elapsed.max(1e-12),
            "characteristics": self.characteristics,
        })
    }
}

/// `bristle surface`: parse, claim the outputs, solve the rows chunk by chunk into the CSV
/// or Parquet file, then the sidecar, TYDEX, plots and report.
pub(crate) fn run(a: &SurfaceArgs) -> Result<()> {
    let job = Job::parse(a)?;
    let tire = load_tire(&a.common)?;
    job.req.grid.validate_for(&tire)?;
    let disc = job.req.disc;
    let mut set = OutputSet::new(&inputs(&a.common));
    let outs = Outputs::claim(a, &job, &mut set, &tire)?;
    let mut solver = open_engine(&a.common)?;
    let plots = outs
        .plots_path
        .as_deref()
        .map(|p| set.plot_dir(p))
        .transpose()?;
    // The characteristic numbers (sidecar, report, Parquet metadata), before the run.
    let (chars_section, characteristics) =
        if outs.side.is_some() || outs.report.is_some() || job.parquet {
            let (s, j) = super::report::characteristics_section(&tire, &disc)?;
            (Some(s), j)
        } else {
            (None, serde_json::Value::Null)
        };
    let meta = Meta {
        a,
        job: &job,
        tire: &tire,
        engine: (solver.name(), solver.device()),
        characteristics,
    };
    let mut sink = Sink {
        disc: &disc,
        head: outs.report.is_some().then(|| vec![job.req.grid.header()]),
        tydex_rows: outs.tydex.is_some().then(Vec::new),
        collector: bristle::render::surface_plots::PlotCollector::new(&job.req.grid),
        fallbacks: 0,
        accuracy: Accuracy::default(),
        csv_hash: job.shard.map(|_| bristle::io::output::FNV1A_OFFSET),
    };
    let kernel0 = solver.gpu_kernel_seconds();
    let elapsed = solve_rows(a, &job, &mut set, &outs.csv, &mut *solver, &mut sink, &meta)?;
    // The sidecar (for Parquet: what its footer holds).
    let mut json = meta.json(&sink, elapsed);
    json["gpu_kernel_s"] = kernel_since(&*solver, kernel0);
    if let Some((k, n)) = job.shard {
        json["shard"] = serde_json::json!({
            "index": k,
            "count": n,
            "first_row": job.req.rows.start,
            "end_row": job.req.rows.end,
            "grid_rows": job.req.grid.len(),
            "csv_fnv1a64": sink.csv_hash.map(|h| format!("{h:016x}")),
        });
    }
    if let Some((_, side)) = &outs.side {
        set.write_bytes(side, serde_json::to_string_pretty(&json)?.as_bytes())?;
    }
    if let (Some(t), Some(rows)) = (&outs.tydex, sink.tydex_rows.take()) {
        let file = bristle::io::tydex::surface_file(&tire, rows);
        set.write_bytes(t, file.write().as_bytes())?;
    }
    let pictures = if plots.is_some() || outs.report.is_some() {
        // The pictures of one load are drawn at the first one.
        let first = match job.req.grid.load_values() {
            Some(f) => tire.at_load(f[0])?,
            None => tire.clone(),
        };
        sink.collector.render(&first, &disc, &mut *solver)?
    } else {
        vec![]
    };
    if let Some(r) = &outs.report {
        let head = sink.head.take().unwrap_or_default();
        let html = surface_report(&tire, &json, chars_section, &pictures, &head, a)?;
        set.write_bytes(r, html.as_bytes())?;
    }
    if let Some(pd) = plots {
        for (name, svg) in pictures {
            set.write_plot(pd, &name, svg.as_bytes())?;
            if a.png {
                let png = std::path::Path::new(&name).with_extension("png");
                set.write_plot(pd, &png.to_string_lossy(), &super::png_of(&svg)?)?;
            }
        }
    }
    let n_plots = plots.map_or(0, |pd| set.plots_written(pd).len());
    set.commit(bristle::render::surface_plots::PLOT_NAMES)?;
    tell(a, &job, &outs, &sink, solver.name(), elapsed, n_plots);
    Ok(())
}

/// Solves the job's rows into the CSV (or Parquet) file, chunk by chunk, with a progress
/// bar on a terminal; returns the run time (for Parquet the one its footer holds).
fn solve_rows(
    a: &SurfaceArgs,
    job: &Job,
    set: &mut OutputSet,
    csv: &OutputFile,
    solver: &mut dyn bristle::engine::Solver,
    sink: &mut Sink<'_>,
    meta: &Meta<'_>,
) -> Result<f64> {
    use std::io::IsTerminal;
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(job.req.rows.len() as u64);
        if let Ok(st) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} points, {per_sec}, eta {eta}",
        ) {
            b.set_style(st);
        }
        b
    });
    let progress = |done: usize| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    };
    let t0 = std::time::Instant::now();
    let (tire, grid) = (meta.tire, &job.req.grid);
    let elapsed = if job.parquet {
        write_parquet(set, csv, solver, sink, progress, t0, meta)?
    } else {
        set.write(csv, |w| {
            let err = io_err(&a.out);
            let head = format!("{}\n", grid.header());
            w.write_all(head.as_bytes()).map_err(&err)?;
            sink.hash(Some(head.as_bytes()));
            job.req.run(
                tire,
                solver,
                &crate::CANCEL,
                |c| {
                    let text = sf::format_rows(c.pts, c.res);
                    w.write_all(&text).map_err(&err)?;
                    sink.take(&c, Some(&text))
                },
                progress,
            )
        })?;
        t0.elapsed().as_secs_f64()
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    Ok(elapsed)
}

/// The run's closing lines on stderr: the CPU fallbacks, a missed tolerance, what was
/// written where.
fn tell(
    a: &SurfaceArgs,
    job: &Job,
    outs: &Outputs,
    sink: &Sink<'_>,
    engine: &str,
    elapsed: f64,
    n_plots: usize,
) {
    let (fallbacks, accuracy) = (sink.fallbacks, &sink.accuracy);
    if fallbacks > 0 {
        let tol = accuracy.tol_fallbacks;
        eprintln!(
            "bristle: {} solved by the CPU engine instead of the GPU ({} the GPU could not finish, \
             {tol} for --tol: below what its precision or arrays support)",
            plural(fallbacks, "point"),
            fallbacks - tol
        );
    }
    accuracy.warn(sink.disc);
    let total = job.req.rows.len();
    eprintln!(
        "bristle: {} on {} in {elapsed:.3} s ({:.0} points/s) -> {}{}{}{}",
        plural(total, "point"),
        engine,
        total as f64 / elapsed.max(1e-12),
        a.out.display(),
        outs.side
            .as_ref()
            .map_or(String::new(), |(p, _)| format!(", {}", p.display())),
        outs.plots_path.as_ref().map_or(String::new(), |d| format!(
            ", {} in {}",
            plural(n_plots, "plot"),
            d.display()
        )),
        a.report
            .as_ref()
            .map_or(String::new(), |r| format!(", report {}", r.display()))
    );
}

/// The GPU kernels' seconds since `before` (timestamp queries), or null where the engine
/// has none (the CPU engine, an adapter without TIMESTAMP_QUERY).
fn kernel_since(solver: &dyn bristle::engine::Solver, before: Option<f64>) -> serde_json::Value {
    match solver.gpu_kernel_seconds() {
        Some(k) => serde_json::json!(k - before.unwrap_or(0.0)),
        None => serde_json::Value::Null,
    }
}

/// The surface as Parquet (`bristle::io::columnar`): one row group per chunk as it finishes; the
/// footer's key-value metadata `bristle` is the sidecar's JSON (from `meta`, with the run
/// time since `t0` once the last chunk is written); returns that run time.
fn write_parquet(
    set: &mut OutputSet,
    out: &OutputFile,
    solver: &mut dyn bristle::engine::Solver,
    sink: &mut Sink<'_>,
    progress: impl FnMut(usize),
    t0: std::time::Instant,
    meta: &Meta<'_>,
) -> Result<f64> {
    #[cfg(feature = "parquet")]
    {
        let job = meta.job;
        let columns = job.req.grid.columns();
        let mut elapsed = 0.0;
        let kernel0 = solver.gpu_kernel_seconds();
        set.write_send(out, |w| {
            let mut pq = bristle::io::columnar::SurfaceParquet::new(w, &columns)?;
            job.req.run(
                meta.tire,
                solver,
                &crate::CANCEL,
                |c| {
                    pq.write_chunk(c.pts, c.res)?;
                    sink.take(&c, None)
                },
                progress,
            )?;
            elapsed = t0.elapsed().as_secs_f64();
            let mut m = meta.json(sink, elapsed);
            m["gpu_kernel_s"] = kernel_since(solver, kernel0);
            pq.finish(&[("bristle", m.to_string())])
        })?;
        Ok(elapsed)
    }
    #[cfg(not(feature = "parquet"))]
    {
        let _ = (set, out, solver, sink, progress, t0, meta);
        bail!("this bristle was built without the `parquet` feature: write CSV (--out FILE.csv)")
    }
}

fn surface_report(
    tire: &Tire,
    meta: &serde_json::Value,
    characteristics: Option<bristle::render::report::Section>,
    pictures: &[(String, String)],
    head: &[String],
    a: &SurfaceArgs,
) -> Result<String> {
    use super::report::{self as rp, sig};
    use bristle::render::report::{json_rows, Block, Report, Section};
    let s = |k: &str| meta[k].as_str().unwrap_or("").to_string();
    let f = |k: &str| meta[k].as_f64().unwrap_or(f64::NAN);
    let rows = meta["rows"].as_u64().unwrap_or(0) as usize;
    let mut run = vec![
        ("bristle".to_string(), s("bristle_version"), String::new()),
        ("engine".into(), s("engine"), String::new()),
        ("device".into(), s("device"), String::new()),
        ("points".into(), rows.to_string(), String::new()),
        ("run time".into(), sig(f("run_time_s"), 4), "s".into()),
        (
            "throughput".into(),
            sig(f("points_per_second"), 4),
            "points/s".into(),
        ),
        (
            "points solved by the CPU instead of the GPU".into(),
            meta["cpu_fallback_points"].to_string(),
            String::new(),
        ),
    ];
    json_rows("discretization", &meta["discretization"], &mut run);
    json_rows("accuracy", &meta["accuracy"], &mut run);
    let mut grid = Vec::new();
    json_rows("", &meta["grid"], &mut grid);
    let mut sections = vec![
        rp::run_section(run),
        rp::tire_section(tire),
        Section {
            heading: "Grid".into(),
            blocks: vec![Block::Values(grid)],
        },
    ];
    sections.extend(characteristics);
    if !pictures.is_empty() {
        sections.push(rp::pictures_section(pictures, "action surface"));
    }
    sections.push(rp::csv_section(head, rows, &a.out.display().to_string()));
    Ok(Report {
        title: "bristle: tire action surface".into(),
        summary: format!(
            "{} points of the brush model on the {} engine, {} patch, {}.",
            rows,
            s("engine"),
            tire.shape,
            match &meta["grid"]["fz"] {
                serde_json::Value::Object(f) => format!(
                    "Fz = {} to {} N ({} loads, by the load model)",
                    sig(f["from"].as_f64().unwrap_or(f64::NAN), 6),
                    sig(f["to"].as_f64().unwrap_or(f64::NAN), 6),
                    f["n"]
                ),
                _ => format!("Fz = {} N", sig(tire.fz(), 6)),
            }
        ),
        sections,
    }
    .to_html())
}

/// The accuracy summary of a surface run (the sidecar's `accuracy`).
#[derive(Default)]
struct Accuracy {
    points: usize,
    max_err: f64,
    max_err_rel: f64,
    max_err_mz: f64,
    sum_err_rel: f64,
    refined: usize,
    missed_tol: usize,
    tol_fallbacks: usize,
    max_steps: usize,
    max_panels: usize,
}

impl Accuracy {
    fn take(
        &mut self,
        tire: &bristle::model::Tire,
        disc: &bristle::steady::Discretization,
        res: &[bristle::steady::SteadyResult],
        tol_fallbacks: usize,
    ) {
        self.tol_fallbacks += tol_fallbacks;
        for r in res.iter().filter(|r| r.estimated) {
            self.points += 1;
            self.max_err = self.max_err.max(r.err_est);
            self.max_err_rel = self.max_err_rel.max(r.err_est / r.fz);
            self.max_err_mz = self.max_err_mz.max(r.err_est_mz);
            self.sum_err_rel += r.err_est / r.fz;
            self.refined += usize::from(r.steps != disc.steps || r.panels != disc.panels);
            self.missed_tol += usize::from(!disc.meets_tol(tire, r));
            self.max_steps = self.max_steps.max(r.steps);
            self.max_panels = self.max_panels.max(r.panels);
        }
    }

    fn to_json(&self) -> serde_json::Value {
        if self.points == 0 {
            return serde_json::json!({"estimated": false});
        }
        serde_json::json!({
            "estimated": true,
            "max_err_est_n": self.max_err,
            "max_err_est_over_fz": self.max_err_rel,
            "mean_err_est_over_fz": self.sum_err_rel / self.points.max(1) as f64,
            "max_err_est_mz_nm": self.max_err_mz,
            "points_refined": self.refined,
            "points_missing_tol": self.missed_tol,
            "points_to_cpu_for_tol": self.tol_fallbacks,
            "max_steps": self.max_steps,
            "max_panels": self.max_panels,
        })
    }

    fn warn(&self, disc: &bristle::steady::Discretization) {
        if let (Some(t), true) = (disc.tol, self.missed_tol > 0) {
            eprintln!(
                "bristle: warning: {} did not reach --tol {} within the refinement limits \
                 (largest err_est {:.2e} Fz)",
                plural(self.missed_tol, "point"),
                bristle::io::output::num(t),
                self.max_err_rel
            );
        }
    }
}
