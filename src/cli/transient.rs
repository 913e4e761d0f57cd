//! `bristle transient`: the transient models of sect. 11.8 for step, sine or tabulated
//! inputs; batches of step heights and sine sweeps, the full patch through the transient
//! engine (CPU or GPU). The arguments become one [`Request`] (checked whole before any
//! output is claimed), the library runs it, and this module writes what it gives.

use super::{inputs, load_tire, plural, push_nums, Common, LoadArgs, Picture};
use anyhow::{bail, Context, Result};
use bristle::io::output::{io_err, num, OutputFile, OutputSet};
use bristle::io::table;
use bristle::model::Tire;
use bristle::surface::Range;
use bristle::transient::general::{History, Start};
use bristle::transient::request::PatternSnapshot;
use bristle::transient::sweep::Harmonic;
use bristle::transient::{
    self as tr, Direction, Drive, Input, Model, Models, Outcome, Plan, Request, SineSweep, TimeMap,
    Trace,
};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

/// The kind of input of every driven direction (`--input`).
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum InputKind {
    /// A step at s = 0 (the chapter's tests).
    Step,
    /// A sine of wavelength --wavelength (and mean --offset).
    Sine,
    /// The table --table, scaled.
    Table,
}

impl TransientArgs {
    /// The name of `--input`.
    pub(crate) fn input_name(&self) -> &'static str {
        self.input.name()
    }
}

impl InputKind {
    fn name(self) -> &'static str {
        match self {
            InputKind::Step => "step",
            InputKind::Sine => "sine",
            InputKind::Table => "table",
        }
    }
}

/// Arguments of `bristle transient`.
#[derive(Args)]
pub(crate) struct TransientArgs {
    /// linear | semi-nonlinear | nonlinear | full-patch | general (the whole patch with spin
    /// and combined slip, (11.49)–(11.51)) | all (the five side by side).
    #[arg(long, default_value = "all")]
    pub(crate) model: Models,
    /// Longitudinal input: step height, sine amplitude, or scale of the table (with --sy
    /// too: combined slip, single-point models only).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) sx: Option<f64>,
    /// Lateral input: step height, sine amplitude, or scale of the table.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) sy: Option<f64>,
    /// Spin input φ (1/m) of `--model general`: step height, sine amplitude, or scale of
    /// the table, like --sx and --sy.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) phi: Option<f64>,
    /// The whole history for `--model general`: a CSV whose header names its columns, `s`
    /// (m; or t in s with --table-time) and any of `sx`, `sy`, `phi` (linear in between,
    /// constant beyond the ends); instead of --sx/--sy/--phi.
    #[arg(long)]
    pub(crate) history: Option<PathBuf>,
    /// `--model general`: start from the steady state at the first input value instead of
    /// the undeformed tire.
    #[arg(long = "from-steady")]
    pub(crate) from_steady: bool,
    /// `--model general`: write the bristle field at these distances (m, comma separated;
    /// each at the nearest step) to `--field-out` (columns s,x,y,state,ex,ey,tx,ty).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) snapshots: Option<String>,
    /// The field CSV of --snapshots [default: <out stem>_field.csv beside --out].
    #[arg(long = "field-out")]
    pub(crate) field_out: Option<PathBuf>,
    /// step | sine | table.
    #[arg(long, default_value = "step")]
    pub(crate) input: InputKind,
    /// Sine wavelength L in m, or a sweep `A:B:N` (gain and phase of the first harmonic).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) wavelength: Option<String>,
    /// A batch of step heights (step input) or sine amplitudes (sine input) `A:B:N`; then
    /// --sx/--sy only give the direction. Steps write one trace per value; sines the first
    /// harmonic per (amplitude, wavelength).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) values: Option<String>,
    /// Mean value added to the sine input.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub(crate) offset: f64,
    /// CSV with columns s (m), sigma for `--input table` (a header line is allowed).
    #[arg(long)]
    pub(crate) table: Option<PathBuf>,
    /// Constant rolling speed V_r, m/s: adds a time column t = s/V_r.
    #[arg(long, conflicts_with = "speed_table")]
    pub(crate) speed: Option<f64>,
    /// Rolling speed V_r(t) as a CSV `t,V_r` (s, m/s; linear in between): adds a time column
    /// t(s) with s(t) = ∫V_r dt (11.23).
    #[arg(long = "speed-table")]
    pub(crate) speed_table: Option<PathBuf>,
    /// The `--table` gives σ against time t (s) instead of s (needs --speed or --speed-table).
    #[arg(long = "table-time")]
    pub(crate) table_time: bool,
    /// Rolling distance to simulate, m.
    #[arg(long, default_value_t = 0.5)]
    pub(crate) distance: f64,
    /// CSV output (`-` for standard output).
    #[arg(long, default_value = "transient.csv")]
    pub(crate) out: PathBuf,
    /// SVG comparison of the models (and, with the full patch, `<stem>_pattern.svg`).
    #[arg(long)]
    pub(crate) svg: Option<PathBuf>,
    /// Also write each picture as PNG (the same name with .png, 2 pixels per SVG unit), for
    /// reports and slides.
    #[arg(long, requires = "svg")]
    pub(crate) png: bool,
    /// One self-contained HTML report of the run: parameters, input, models and timing,
    /// characteristic numbers, the pictures inline and the CSV's first rows.
    #[arg(long)]
    pub(crate) report: Option<PathBuf>,
    /// Cells along the patch for the full-patch model (Δs = 2a/cells for every model).
    #[arg(long, default_value_t = bristle::transient::full_patch::DEFAULT_CELLS)]
    pub(crate) cells: usize,
    /// The memory the run may keep (its traces, a batch's or a sweep's, the snapshots'
    /// fields), GB: estimated before anything runs, a run over it refused with its estimate.
    #[arg(long, value_name = "GB", default_value_t = super::DEFAULT_MAX_MEMORY_GB)]
    pub(crate) max_memory: f64,
    #[command(flatten)]
    pub(crate) common: Common,
    /// The vertical load F_z, N, constant over the run (one value), by the load model of
    /// --params.
    #[command(flatten)]
    pub(crate) load: LoadArgs,
}

/// A file's text for a table reader, with the file named when it cannot be read.
fn table_text(path: &Path, what: &str) -> Result<String> {
    std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the {what} `{}`", path.display()))
}

/// A `--speed-table` ([`table::speed_table`]).
fn read_speed_table(path: &Path) -> Result<TimeMap> {
    let origin = path.display().to_string();
    Ok(table::speed_table(&table_text(path, "table")?, &origin)?)
}

fn read_table(path: &std::path::Path, scale: f64, time: Option<&TimeMap>) -> Result<Input> {
    let origin = path.display().to_string();
    Ok(table::table_input(
        &table_text(path, "table")?,
        &origin,
        scale,
        time,
    )?)
}

/// A `--history` table ([`table::history`]).
fn read_history(path: &Path, time: Option<&TimeMap>) -> Result<History> {
    let origin = path.display().to_string();
    Ok(table::history(
        &table_text(path, "history")?,
        &origin,
        time,
    )?)
}

/// The distances of `--snapshots`.
fn snapshot_distances(list: &str) -> Result<Vec<f64>> {
    list.split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .with_context(|| format!("--snapshots: `{v}` is not a distance in m"))
        })
        .collect()
}

/// The map between time and distance of `--speed` / `--speed-table`, if given.
fn time_map(a: &TransientArgs) -> Result<Option<TimeMap>> {
    Ok(match (a.speed, &a.speed_table) {
        (Some(v), _) => Some(TimeMap::constant(v)?),
        (None, Some(p)) => Some(read_speed_table(p)?),
        (None, None) => None,
    })
}

/// What the arguments give beside the request: the time map of `--speed`, the wavelength
/// axis of `--wavelength`.
pub(crate) struct Parsed {
    pub(crate) request: Request,
    pub(crate) time: Option<TimeMap>,
    pub(crate) wavelength: Option<Range>,
}

/// The input of one direction from `--input` (step height, sine amplitude or table scale
/// `v`).
fn make_input(
    a: &TransientArgs,
    v: f64,
    wl: Option<Range>,
    table_time: Option<&TimeMap>,
) -> Result<Input> {
    Ok(match a.input {
        InputKind::Step => Input::Step { sigma: v },
        InputKind::Sine => {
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
        InputKind::Table => read_table(
            a.table
                .as_deref()
                .context("--input table needs --table FILE")?,
            v,
            table_time,
        )?,
    })
}

/// The flags that belong to one history of the general transient.
fn general_only_flags(a: &TransientArgs) -> bool {
    a.history.is_some() || a.snapshots.is_some() || a.from_steady
}

/// The arguments as one request (the tables read, every flag combination checked).
pub(crate) fn parse(a: &TransientArgs) -> Result<Parsed> {
    let general = a.model == Models::One(Model::General);
    if !general && (a.phi.is_some() || general_only_flags(a)) {
        bail!(
            "--phi, --history, --snapshots and --from-steady belong to --model general (the \
             whole patch with spin); the other models take --sx/--sy"
        );
    }
    if a.table.is_some() && (a.input != InputKind::Table || a.history.is_some()) {
        bail!(
            "--table is the input of --input table (a --history names its own columns): give \
             --input table, or leave out --table"
        );
    }
    for (name, v) in [("sx", a.sx), ("sy", a.sy), ("phi", a.phi)] {
        if let Some(v) = v.filter(|v| !v.is_finite()) {
            bail!("input `{name}` = {v} is invalid: allowed a finite number");
        }
    }
    let wavelength = a
        .wavelength
        .as_deref()
        .map(|w| Range::parse("wavelength", w))
        .transpose()?;
    let time = time_map(a)?;
    if a.table_time && time.is_none() {
        bail!("--table-time needs the rolling speed: --speed V or --speed-table FILE");
    }
    let values: Option<Vec<f64>> = a
        .values
        .as_deref()
        .map(|r| Range::parse("values", r).map(|r| r.values()))
        .transpose()?;
    let sweep = a.input == InputKind::Sine && wavelength.is_some_and(|w| w.n > 1);
    let drive = if values.is_some() || sweep {
        batch_drive(a, values, wavelength)?
    } else {
        history_drive(
            a,
            wavelength,
            if a.table_time { time.as_ref() } else { None },
        )?
    };
    let request = Request {
        models: a.model,
        drive,
        distance: a.distance,
        cells: a.cells,
        options: a.common.options(),
        max_memory: super::max_memory_bytes(a.max_memory)?,
    };
    Ok(Parsed {
        request,
        time,
        wavelength,
    })
}

/// A batch: step heights (`--values`) or a sine sweep (`--wavelength A:B:N`, amplitudes
/// `--values` or the one of --sx/--sy), in one direction.
fn batch_drive(a: &TransientArgs, values: Option<Vec<f64>>, wl: Option<Range>) -> Result<Drive> {
    if general_only_flags(a) {
        bail!(
            "--history, --snapshots and --from-steady belong to one run of --model general: \
             batches (--values, a sine sweep over --wavelength A:B:N) take --sx or --sy and \
             the spin --phi"
        );
    }
    let (dir, v) = match (a.sx, a.sy) {
        (Some(_), Some(_)) if values.is_some() => {
            bail!("--values drives one direction: give --sx or --sy, not both")
        }
        (Some(_), Some(_)) => {
            bail!("a sine sweep drives one direction: give --sx or --sy, not both")
        }
        (Some(v), None) => (Direction::X, v),
        (None, Some(v)) => (Direction::Y, v),
        (None, None) => bail!("give the input direction and value: --sx V or --sy V"),
    };
    if (a.svg.is_some() && a.input != InputKind::Sine) || a.report.is_some() {
        bail!(
            "--svg and --report show one run; batches (--values of steps) write their CSV only \
             (a sine sweep's --svg draws its gain and phase): leave them out, or run one value"
        );
    }
    match (a.input, wl) {
        (InputKind::Sine, Some(w)) => {
            if w.from <= 0.0 {
                bail!("--wavelength {}: allowed > 0 m", w.from);
            }
            Ok(Drive::Sweep(SineSweep {
                dir,
                amplitudes: values.unwrap_or_else(|| vec![v]),
                wavelengths: w.values(),
                offset: a.offset,
                phi: a.phi,
            }))
        }
        (InputKind::Step, _) => Ok(Drive::Steps {
            dir,
            heights: values.unwrap_or_default(),
            phi: a.phi,
        }),
        (InputKind::Sine, None) => bail!("--input sine needs --wavelength L (m) or A:B:N"),
        (InputKind::Table, _) => {
            bail!("--values batches step heights (--input step) or sine amplitudes (--input sine)")
        }
    }
}

/// One history: --sx, --sy (and --phi) through --input, or the --history table.
fn history_drive(
    a: &TransientArgs,
    wl: Option<Range>,
    table_time: Option<&TimeMap>,
) -> Result<Drive> {
    let general = a.model == Models::One(Model::General);
    let history = match &a.history {
        Some(p) => {
            if a.sx.is_some() || a.sy.is_some() || a.phi.is_some() {
                bail!("--history gives the whole input: leave out --sx, --sy and --phi");
            }
            read_history(p, table_time)?
        }
        None => {
            let make = |v: Option<f64>| v.map(|v| make_input(a, v, wl, table_time)).transpose();
            History {
                sx: make(a.sx)?,
                sy: make(a.sy)?,
                phi: make(a.phi)?,
            }
        }
    };
    if history.sx.is_none() && history.sy.is_none() && history.phi.is_none() {
        if general {
            bail!("give the input: any of --sx, --sy, --phi, or --history FILE");
        }
        bail!("give the input direction and value: --sx V or --sy V");
    }
    let snapshots = a
        .snapshots
        .as_deref()
        .map(snapshot_distances)
        .transpose()?
        .unwrap_or_default();
    Ok(Drive::History {
        history,
        start: if a.from_steady {
            Start::Steady
        } else {
            Start::Undeformed
        },
        snapshots,
    })
}

/// A request parsed and planned, the CSV claimed: what both writers (the models here, the
/// general transient in `cli/general.rs`) start from.
pub(crate) struct Prepared {
    pub(crate) parsed: Parsed,
    pub(crate) tire: Tire,
    pub(crate) plan: Plan,
    pub(crate) set: OutputSet,
    pub(crate) csv: OutputFile,
}

/// `bristle transient`, first half: parse the flags into the request, plan it whole, claim
/// the CSV (main.rs then hands the general transient on one history to `cli/general.rs`,
/// everything else to [`run`]).
pub(crate) fn prepare(a: &TransientArgs) -> Result<Prepared> {
    // The flags first (the request, its options and history), then the tire they run on.
    let parsed = parse(a)?;
    let tire = a.load.one_tire(&load_tire(&a.common)?, "a transient run")?;
    let plan = parsed.request.plan(&tire).map_err(super::flagged)?;
    for n in &plan.notes {
        eprintln!("bristle: {n}");
    }
    let mut ins = inputs(&a.common);
    ins.extend(a.table.as_deref());
    ins.extend(a.speed_table.as_deref());
    ins.extend(a.history.as_deref());
    let mut set = OutputSet::new(&ins);
    let csv = set.file(&a.out)?;
    Ok(Prepared {
        parsed,
        tire,
        plan,
        set,
        csv,
    })
}

/// `bristle transient` for the models compared, a step batch or a sweep: run, write.
pub(crate) fn run(a: &TransientArgs, p: Prepared) -> Result<()> {
    match &p.parsed.request.drive {
        Drive::History { .. } => run_compare(a, p),
        Drive::Steps { .. } => {
            let req = &p.parsed.request;
            let out = super::run_transient(&a.common, req, &p.tire, &p.plan)?.0;
            let Outcome::Steps(traces) = out else {
                bail!("internal error: a step batch gave no traces")
            };
            write_steps(a, p.set, &p.csv, req, &p.plan, &traces)
        }
        Drive::Sweep { .. } => run_sweep(a, p),
    }
}

/// The pictures of one history through the models: the comparison, the lateral force
/// where both directions are driven, the full patch's stress pattern.
struct ComparePictures {
    main: Picture,
    fy: Option<Picture>,
    pattern: Option<Picture>,
}

impl ComparePictures {
    fn claim(
        a: &TransientArgs,
        set: &mut OutputSet,
        combined: bool,
        plan: &Plan,
    ) -> Result<Option<Self>> {
        let Some(svg) = &a.svg else { return Ok(None) };
        let main = Picture::claim(set, svg, a.png)?;
        let mut beside = |want: bool, suffix: &str| {
            want.then(|| Picture::claim(set, &super::beside(svg, "transient", suffix), a.png))
                .transpose()
        };
        let fy = beside(combined, "_fy.svg")?;
        let pattern = beside(plan.models.contains(&Model::FullPatch), "_pattern.svg")?;
        Ok(Some(ComparePictures { main, fy, pattern }))
    }
}

/// One history through every planned model: the CSV, the pictures, the report.
fn run_compare(a: &TransientArgs, p: Prepared) -> Result<()> {
    let parsed = &p.parsed;
    let (tire, plan, req) = (&p.tire, &p.plan, &p.parsed.request);
    let (mut set, csv) = (p.set, p.csv);
    let Drive::History { history, .. } = &req.drive else {
        bail!("internal error: not one history")
    };
    let report = a.report.as_deref().map(|p| set.file(p)).transpose()?;
    let combined = history.sx.is_some() && history.sy.is_some();
    let dir = if history.sx.is_some() {
        Direction::X
    } else {
        Direction::Y
    };
    let svgs = ComparePictures::claim(a, &mut set, combined, plan)?;
    let (out, elapsed, _) = super::run_transient(&a.common, req, tire, plan)?;
    let Outcome::Compare { traces, pattern } = out else {
        bail!("internal error: one history gave no traces")
    };
    let head = write_compare_csv(a, &mut set, &csv, parsed.time.as_ref(), history, &traces)?;
    let mut pictures: Vec<(String, String)> = Vec::new();
    if svgs.is_some() || report.is_some() {
        pictures = compare_pictures(a, tire, dir, combined, &traces, &pattern);
    }
    if let Some(p) = &svgs {
        let mut pics = pictures.iter().map(|p| &p.1);
        let mut next = || pics.next().expect("one picture per claimed file");
        p.main.write(&mut set, next())?;
        for pic in [&p.fy, &p.pattern].into_iter().flatten() {
            pic.write(&mut set, next())?;
        }
    }
    let n = traces[0].s.len();
    if let Some(r) = &report {
        let disc = req.discretization()?;
        let html = compare_report(
            a,
            parsed,
            tire,
            &disc,
            (combined, dir),
            &traces,
            &pictures,
            &head,
            elapsed,
        )?;
        set.write_bytes(r, html.as_bytes())?;
    }
    set.commit(&[])?;
    eprintln!(
        "bristle: {}, {} over {} m -> {}{}",
        plural(traces.len(), "model"),
        plural(n, "sample"),
        a.distance,
        a.out.display(),
        a.report
            .as_ref()
            .map_or(String::new(), |r| format!(", report {}", r.display()))
    );
    Ok(())
}

/// The CSV of one history through the models: `s` (and `t`), the input, then each model's
/// trace row (suffixed with its name where several run). Returns its first lines.
fn write_compare_csv(
    a: &TransientArgs,
    set: &mut OutputSet,
    csv: &OutputFile,
    time: Option<&TimeMap>,
    history: &History,
    traces: &[Trace],
) -> Result<Vec<String>> {
    let mut head: Vec<String> = Vec::new();
    set.write(csv, |w| {
        let err = io_err(&a.out);
        let mut header = String::from(if time.is_some() {
            "s,t,sigma_x,sigma_y"
        } else {
            "s,sigma_x,sigma_y"
        });
        for t in traces {
            let sfx = if traces.len() == 1 {
                String::new()
            } else {
                format!("_{}", t.model.name())
            };
            for c in &tr::TRACE_COLUMNS {
                header.push_str(&format!(",{}{sfx}", c.name));
            }
        }
        writeln!(w, "{header}").map_err(&err)?;
        head.push(header);
        for k in 0..traces[0].s.len() {
            let s = traces[0].s[k];
            let [sgx, sgy, _] = history.at(s);
            let mut line = match time {
                Some(m) => format!("{},{},{},{}", num(s), num(m.t_of_s(s)), num(sgx), num(sgy)),
                None => format!("{},{},{}", num(s), num(sgx), num(sgy)),
            };
            for t in traces {
                push_nums(&mut line, t.row(k));
            }
            writeln!(w, "{line}").map_err(&err)?;
            super::report::keep_head(&mut head, line);
        }
        Ok(())
    })?;
    Ok(head)
}

/// "σx = 0.05", "σx = 0.03, σy = -0.05".
fn components(a: &TransientArgs, combined: bool, dir: Direction) -> String {
    let v = |x: Option<f64>| num(x.unwrap_or(0.0));
    match (combined, dir) {
        (true, _) => format!("σx = {}, σy = {}", v(a.sx), v(a.sy)),
        (false, Direction::X) => format!("σx = {}", v(a.sx)),
        (false, Direction::Y) => format!("σy = {}", v(a.sy)),
    }
}

/// The pictures of one history: (what, SVG) each.
fn compare_pictures(
    a: &TransientArgs,
    tire: &Tire,
    dir: Direction,
    combined: bool,
    traces: &[Trace],
    pattern: &[PatternSnapshot],
) -> Vec<(String, String)> {
    use bristle::transient::plots;
    let comp = components(a, combined, dir);
    let title = format!(
        "{} input {comp}: {} (Figs. 11.56/11.58)",
        a.input.name(),
        tire.shape
    );
    let mut pictures = vec![(
        "the models compared".to_string(),
        plots::comparison(traces, dir, &title),
    )];
    if combined {
        pictures.push((
            "the lateral force".into(),
            plots::comparison(traces, Direction::Y, &format!("{title}, lateral")),
        ));
    }
    if traces.iter().any(|t| t.model == Model::FullPatch) {
        let k = if dir == Direction::X {
            tire.kx
        } else {
            tire.ky
        };
        pictures.push((
            "the stress pattern of the full patch".into(),
            plots::pattern(
                pattern,
                k,
                dir,
                &format!("full patch: stress along the patch, {comp} (Figs. 11.57/11.59)"),
            ),
        ));
    }
    pictures
}

/// The HTML report of one history through the models.
#[allow(clippy::too_many_arguments, reason = "the run and what it gave")]
fn compare_report(
    a: &TransientArgs,
    parsed: &Parsed,
    tire: &Tire,
    disc: &bristle::steady::Discretization,
    (combined, dir): (bool, Direction),
    traces: &[Trace],
    pictures: &[(String, String)],
    head: &[String],
    elapsed: f64,
) -> Result<String> {
    use super::report::{sig, value_row, version_row, RunReport};
    let n = traces[0].s.len();
    let names: Vec<&str> = traces.iter().map(|t| t.model.name()).collect();
    let direction = match (combined, dir) {
        (true, _) => "combined",
        (false, Direction::X) => "longitudinal",
        (false, Direction::Y) => "lateral",
    };
    let h = parsed.request.step(tire);
    let mut run = vec![
        version_row(),
        value_row("models", names.join(", "), ""),
        value_row("input", a.input.name().into(), ""),
        value_row("direction", direction.into(), ""),
        value_row("σx", a.sx.map_or("—".into(), |v| sig(v, 6)), "–"),
        value_row("σy", a.sy.map_or("—".into(), |v| sig(v, 6)), "–"),
        value_row("rolling distance", sig(a.distance, 6), "m"),
        value_row("cells along the patch", a.cells.to_string(), ""),
        value_row("step Δs = 2a/cells", sig(h, 6), "m"),
        value_row("samples", n.to_string(), ""),
        value_row("run time", sig(elapsed, 4), "s"),
    ];
    if let Some(w) = parsed.wavelength {
        run.push(value_row("wavelength", sig(w.from, 6), "m"));
    }
    if let Some(v) = a.speed {
        run.push(value_row("rolling speed", sig(v, 6), "m/s"));
    }
    RunReport {
        title: "bristle: transient models".into(),
        summary: format!(
            "{} over {} m of rolling, {} input, {} patch, Fz = {} N.",
            plural(traces.len(), "model"),
            sig(a.distance, 6),
            a.input.name(),
            tire.shape,
            sig(tire.fz(), 6)
        ),
        run,
        tire,
        disc,
        pictures,
        what: "transient",
        head,
        rows: n,
        file: a.out.display().to_string(),
    }
    .html()
}

/// A batch of step inputs: one trace per (step height, model), long format.
fn write_steps(
    a: &TransientArgs,
    mut set: OutputSet,
    csv: &OutputFile,
    req: &Request,
    plan: &Plan,
    traces: &[(f64, Trace)],
) -> Result<()> {
    let Drive::Steps { dir, heights, phi } = &req.drive else {
        bail!("internal error: not a step batch")
    };
    set.write(csv, |w| {
        let err = io_err(&a.out);
        // With the spin held (--phi, the general transient only) it is a column.
        let phi_col = if phi.is_some() { ",phi" } else { "" };
        let columns =
            bristle::schema::header(&[&tr::INPUT_COLUMNS[..], &tr::TRACE_COLUMNS].concat());
        writeln!(w, "value,model,{columns}{phi_col}").map_err(&err)?;
        for (v, t) in traces {
            let (sx, sy) = match dir {
                Direction::X => (*v, 0.0),
                Direction::Y => (0.0, *v),
            };
            for k in 0..t.s.len() {
                let mut line = format!("{},{},{}", num(*v), t.model.name(), num(t.s[k]));
                push_nums(&mut line, [sx, sy].into_iter().chain(t.row(k)).chain(*phi));
                writeln!(w, "{line}").map_err(&err)?;
            }
        }
        Ok(())
    })?;
    set.commit(&[])?;
    eprintln!(
        "bristle: {} x {} -> {}",
        plural(heights.len(), "step height"),
        plural(plan.models.len(), "model"),
        a.out.display()
    );
    Ok(())
}

/// A sine sweep: the first harmonic per (amplitude, wavelength, model); its gain and phase
/// pictures.
fn run_sweep(a: &TransientArgs, p: Prepared) -> Result<()> {
    let (tire, plan, req) = (&p.tire, &p.plan, &p.parsed.request);
    let (mut set, csv) = (p.set, p.csv);
    let Drive::Sweep(sw) = &req.drive else {
        bail!("internal error: not a sweep")
    };
    let (dir, wavelengths, offset, phi) = (&sw.dir, &sw.wavelengths, &sw.offset, &sw.phi);
    // The pictures (gain, and phase in <stem>_phase.svg) are claimed before solving.
    let pictures = match &a.svg {
        Some(p) => {
            let phase = super::beside(p, "sweep", "_phase.svg");
            Some((
                Picture::claim(&mut set, p, a.png)?,
                Picture::claim(&mut set, &phase, a.png)?,
            ))
        }
        None => None,
    };
    let Outcome::Sweep(rows) = super::run_transient(&a.common, req, tire, plan)?.0 else {
        bail!("internal error: a sweep gave no harmonics")
    };
    write_sweep_csv(a, &mut set, &csv, &rows, *offset, *phi)?;
    if let Some((gain, phase)) = &pictures {
        let what = match dir {
            Direction::X => "Fx to σx",
            Direction::Y => "Fy to σy",
        };
        let title = format!(
            "sine inputs: first harmonic of {what}, {} patch",
            tire.shape
        );
        let plot = |ph: bool, t: &str| tr::plots::sweep(&rows, ph, &format!("{title}: {t}"));
        gain.write(&mut set, &plot(false, "gain"))?;
        phase.write(&mut set, &plot(true, "phase lag"))?;
    }
    set.commit(&[])?;
    eprintln!(
        "bristle: sine sweep over {} -> {}",
        plural(wavelengths.len(), "wavelength"),
        a.out.display()
    );
    Ok(())
}

fn write_sweep_csv(
    a: &TransientArgs,
    set: &mut OutputSet,
    csv: &OutputFile,
    rows: &[(f64, Model, Vec<Harmonic>)],
    offset: f64,
    phi: Option<f64>,
) -> Result<()> {
    set.write(csv, |w| {
        let err = io_err(&a.out);
        writeln!(
            w,
            "wavelength,amplitude,offset,model,gain,phase_deg,gain_linear_11_138,phase_linear_11_138_deg{}",
            if phi.is_some() { ",phi" } else { "" }
        )
        .map_err(&err)?;
        let phi = phi.map_or(String::new(), |v| format!(",{}", num(v)));
        for (amp, m, hs) in rows {
            for h in hs {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{}{phi}",
                    num(h.wavelength),
                    num(*amp),
                    num(offset),
                    m.name(),
                    num(h.gain),
                    num(h.phase.to_degrees()),
                    num(h.gain_linear),
                    num(h.phase_linear.to_degrees())
                )
                .map_err(&err)?;
            }
        }
        Ok(())
    })?;
    Ok(())
}
