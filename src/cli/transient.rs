//! `bristle transient`: the transient models of sect. 11.8 for step, sine or tabulated
//! inputs; batches of step heights and sine sweeps, the full patch through the transient
//! engine (CPU or GPU).

use super::{discretization, inputs, load_tire, open_transient_engine, plural, Common};
use anyhow::{bail, Context, Result};
use bristle::model::Tire;
use bristle::output::{io_err, num, OutputFile, OutputSet};
use bristle::steady::Discretization;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `bristle transient`.
#[derive(Args)]
pub(crate) struct TransientArgs {
    /// linear | semi-nonlinear | nonlinear | full-patch | general (the whole patch with spin
    /// and combined slip, (11.49)–(11.51)) | all (the five side by side).
    #[arg(long, default_value = "all")]
    pub(crate) model: String,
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
    pub(crate) input: String,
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
    #[command(flatten)]
    pub(crate) common: Common,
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

/// The input of one direction from `--input` (step height, sine amplitude or table scale
/// `v`).
pub(crate) fn make_input(
    a: &TransientArgs,
    v: f64,
    wl: Option<bristle::surface::Range>,
    table_time: Option<&bristle::transient::TimeMap>,
) -> Result<bristle::transient::Input> {
    use bristle::transient::Input;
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
}

/// The map between time and distance of `--speed` / `--speed-table`, if given.
pub(crate) fn time_map(a: &TransientArgs) -> Result<Option<bristle::transient::TimeMap>> {
    use bristle::transient::TimeMap;
    Ok(match (a.speed, &a.speed_table) {
        (Some(v), _) => Some(TimeMap::constant(v)?),
        (None, Some(p)) => {
            let (t, v) = read_pairs(p)?;
            Some(TimeMap::table(&t, &v)?)
        }
        (None, None) => None,
    })
}

pub(crate) fn run(a: &TransientArgs) -> Result<()> {
    use bristle::surface::Range;
    use bristle::transient::{self as tr, full_patch, plots, Direction, Model};
    // Outputs are claimed (and checked against the inputs) before anything is solved.
    let mut ins = inputs(&a.common);
    ins.extend(a.table.as_deref());
    ins.extend(a.speed_table.as_deref());
    let mut set = OutputSet::new(&ins);
    let csv = set.file(&a.out)?;
    let report = a.report.as_deref().map(|p| set.file(p)).transpose()?;
    let general_only = a.model == "general";
    if (a.phi.is_some() && !general_only)
        || a.history.is_some()
        || a.snapshots.is_some()
        || a.from_steady
    {
        bail!(
            "--phi, --history, --snapshots and --from-steady belong to --model general (the \
             whole patch with spin); the other models take --sx/--sy"
        );
    }
    if let Some(phi) = a.phi {
        if !phi.is_finite() {
            bail!("input `phi` = {phi} is invalid: allowed a finite number");
        }
    }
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
    let plan = tr::plan(tr::Request::parse(&a.model)?, &tire, combined)?;
    for n in &plan.notes {
        eprintln!("bristle: {n}");
    }
    let models = plan.models;
    if !(8..=100_000).contains(&a.cells) {
        bail!("--cells {}: allowed 8 to 100000", a.cells);
    }
    let h = 2.0 * tire.a / a.cells as f64;
    let wl = a
        .wavelength
        .as_deref()
        .map(|w| Range::parse("wavelength", w))
        .transpose()?;
    let time = time_map(a)?;
    if a.table_time && time.is_none() {
        bail!("--table-time needs the rolling speed: --speed V or --speed-table FILE");
    }
    let table_time = if a.table_time { time.as_ref() } else { None };
    let make = |v: f64| make_input(a, v, wl, table_time);
    let input = make(v)?;
    let values: Option<Vec<f64>> = a
        .values
        .as_deref()
        .map(|r| Range::parse("values", r).map(|r| r.values()))
        .transpose()?;
    if values.is_some() && combined {
        bail!("--values drives one direction: give --sx or --sy, not both");
    }
    let batch = values.is_some() || (a.input == "sine" && wl.is_some_and(|w| w.n > 1));
    let sweep = a.input == "sine" && wl.is_some() && batch;
    if batch && (a.report.is_some() || (a.svg.is_some() && !sweep)) {
        bail!(
            "--svg and --report show one run; batches (--values of steps) write their CSV only \
             (a sine sweep's --svg draws its gain and phase): leave them out, or run one value"
        );
    }
    if let (true, Some(w)) = (a.input == "sine", wl) {
        if w.n > 1 || values.is_some() {
            if combined {
                bail!("a sine sweep drives one direction: give --sx or --sy, not both");
            }
            let amps = values.clone().unwrap_or_else(|| vec![v]);
            return run_sweep(a, set, &csv, &tire, &disc, &models, dir, &amps, w);
        }
    }
    if let Some(vals) = &values {
        if a.input != "step" {
            bail!("--values batches step heights (--input step) or sine amplitudes (--input sine)");
        }
        return run_step_batch(a, set, &csv, &tire, &disc, &models, dir, vals, h);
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
    let svgs = match &a.svg {
        Some(svg) => {
            let main = super::Picture::claim(&mut set, svg, a.png)?;
            let fy = match &yinput {
                Some(_) => Some(super::Picture::claim(
                    &mut set,
                    &super::beside(svg, "transient", "_fy.svg"),
                    a.png,
                )?),
                None => None,
            };
            let pattern = match models.contains(&Model::FullPatch) {
                true => Some(super::Picture::claim(
                    &mut set,
                    &super::beside(svg, "transient", "_pattern.svg"),
                    a.png,
                )?),
                false => None,
            };
            Some((main, fy, pattern))
        }
        None => None,
    };
    let mut snaps: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut traces = Vec::new();
    let mut csv_head: Vec<String> = Vec::new();
    let t0 = std::time::Instant::now();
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
                    if step.is_multiple_of(every) && snaps.len() < 9 {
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
                Model::General => {
                    let hist = tr::general::History {
                        sx: Some(input.clone()),
                        sy: Some(yin.clone()),
                        phi: None,
                    };
                    tr::general::trace(&tire, &disc, &hist, a.distance, a.cells)?
                }
                _ => tr::single::nonlinear_combined(&tire, &disc, sig, a.distance, h),
            }
        } else {
            tr::run(m, &tire, &disc, dir, &input, a.distance, h, a.cells)?
        };
        traces.push(t);
    }
    let elapsed = t0.elapsed().as_secs_f64();
    let n = traces[0].s.len();
    set.write(&csv, |w| {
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
            for c in &tr::TRACE_COLUMNS {
                head.push_str(&format!(",{}{sfx}", c.name));
            }
        }
        writeln!(w, "{head}").map_err(&err)?;
        csv_head.push(head);
        for k in 0..n {
            let s = traces[0].s[k];
            let sig = input.at(s);
            let (sgx, sgy) = match &yinput {
                Some(y) => (sig, y.at(s)),
                None if dir == Direction::X => (sig, 0.0),
                None => (0.0, sig),
            };
            let mut line = match &time {
                Some(m) => format!("{},{},{},{}", num(s), num(m.t_of_s(s)), num(sgx), num(sgy)),
                None => format!("{},{},{}", num(s), num(sgx), num(sgy)),
            };
            for t in &traces {
                for v in t.row(k) {
                    line.push(',');
                    line.push_str(&num(v));
                }
            }
            writeln!(w, "{line}").map_err(&err)?;
            if csv_head.len() <= super::report::CSV_ROWS {
                csv_head.push(line);
            }
        }
        Ok(())
    })?;
    let head = csv_head;
    let mut pictures: Vec<(String, String)> = Vec::new();
    if svgs.is_some() || report.is_some() {
        let comp = match (&yinput, dir) {
            (Some(_), _) => format!("σx = {}, σy = {}", num(v), num(a.sy.unwrap_or(0.0))),
            (None, Direction::X) => format!("σx = {}", num(v)),
            (None, Direction::Y) => format!("σy = {}", num(v)),
        };
        let title = format!(
            "{} input {comp}: {} (Figs. 11.56/11.58)",
            a.input, tire.shape
        );
        pictures.push((
            "the models compared".into(),
            plots::comparison(&traces, dir, &title),
        ));
        if yinput.is_some() {
            pictures.push((
                "the lateral force".into(),
                plots::comparison(&traces, Direction::Y, &format!("{title}, lateral")),
            ));
        }
        if models.contains(&Model::FullPatch) {
            let k = if dir == Direction::X {
                tire.kx
            } else {
                tire.ky
            };
            pictures.push((
                "the stress pattern of the full patch".into(),
                plots::pattern(
                    &snaps,
                    k,
                    dir,
                    &format!("full patch: stress along the patch, {comp} (Figs. 11.57/11.59)"),
                ),
            ));
        }
    }
    if let Some((main, fy, pattern)) = &svgs {
        let mut pics = pictures.iter().map(|p| &p.1);
        let mut next = || pics.next().expect("one picture per claimed file");
        main.write(&mut set, next())?;
        if let Some(fy) = fy {
            fy.write(&mut set, next())?;
        }
        if let Some(p) = pattern {
            p.write(&mut set, next())?;
        }
    }
    if let Some(r) = &report {
        use super::report::{self as rp, sig};
        use bristle::report::Report;
        let names: Vec<&str> = traces.iter().map(|t| t.model.name()).collect();
        let mut run = vec![
            (
                "bristle".to_string(),
                env!("CARGO_PKG_VERSION").to_string(),
                String::new(),
            ),
            ("models".into(), names.join(", "), String::new()),
            ("input".into(), a.input.clone(), String::new()),
            (
                "direction".into(),
                if combined {
                    "combined".into()
                } else if dir == Direction::X {
                    "longitudinal".into()
                } else {
                    "lateral".into()
                },
                String::new(),
            ),
            (
                "σx".into(),
                a.sx.map_or("—".into(), |v| sig(v, 6)),
                "–".into(),
            ),
            (
                "σy".into(),
                a.sy.map_or("—".into(), |v| sig(v, 6)),
                "–".into(),
            ),
            ("rolling distance".into(), sig(a.distance, 6), "m".into()),
            (
                "cells along the patch".into(),
                a.cells.to_string(),
                String::new(),
            ),
            ("step Δs = 2a/cells".into(), sig(h, 6), "m".into()),
            ("samples".into(), n.to_string(), String::new()),
            ("run time".into(), sig(elapsed, 4), "s".into()),
        ];
        if let Some(w) = wl {
            run.push(("wavelength".into(), sig(w.from, 6), "m".into()));
        }
        if let Some(v) = a.speed {
            run.push(("rolling speed".into(), sig(v, 6), "m/s".into()));
        }
        let mut sections = vec![
            rp::run_section(run),
            rp::tire_section(&tire),
            rp::characteristics_section(&tire, &disc)?.0,
        ];
        if !pictures.is_empty() {
            sections.push(rp::pictures_section(&pictures, "transient"));
        }
        sections.push(rp::csv_section(&head, n, &a.out.display().to_string()));
        let html = Report {
            title: "bristle: transient models".into(),
            summary: format!(
                "{} over {} m of rolling, {} input, {} patch, Fz = {} N.",
                plural(traces.len(), "model"),
                sig(a.distance, 6),
                a.input,
                tire.shape,
                sig(tire.fz(), 6)
            ),
            sections,
        }
        .to_html();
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

/// A batch of step inputs: one trace per (step height, model), long format; the full patch
/// as one GPU batch when the engine is a GPU.
#[allow(clippy::too_many_arguments, reason = "the batch's inputs")]
fn run_step_batch(
    a: &TransientArgs,
    mut set: OutputSet,
    csv: &OutputFile,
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
    // The full patch and the general transient run as one batch of the engine (the GPU
    // where `--engine` gives one), the other models case by case on the CPU.
    let mut engine = models
        .iter()
        .any(|m| matches!(m, Model::FullPatch | Model::General))
        .then(|| open_transient_engine(&a.common))
        .transpose()?;
    let mut traces: Vec<(f64, tr::Trace)> = Vec::new();
    for &m in models {
        if let (Some(e), Model::FullPatch) = (&mut engine, m) {
            eprintln!("bristle: full-patch batch on the {} engine", e.name());
            let ts = e.full_patch_batch(tire, dir, &inputs, a.distance, a.cells)?;
            report_fallbacks(e.as_ref());
            traces.extend(values.iter().copied().zip(ts));
        } else if let (Some(e), Model::General) = (&mut engine, m) {
            eprintln!(
                "bristle: general transient batch on the {} engine",
                e.name()
            );
            let hists: Vec<tr::general::History> = inputs
                .iter()
                .map(|i| tr::general::History::along(dir, i.clone(), a.phi))
                .collect();
            let ts = e.general_batch(
                tire,
                &tr::general::lines_for(disc),
                &hists,
                a.distance,
                a.cells,
                tr::general::Start::Undeformed,
                &[],
            )?;
            report_fallbacks(e.as_ref());
            traces.extend(
                values
                    .iter()
                    .copied()
                    .zip(ts.into_iter().map(|g| tr::general::to_trace(tire, g))),
            );
        } else {
            for (v, inp) in values.iter().zip(&inputs) {
                traces.push((
                    *v,
                    tr::run(m, tire, disc, dir, inp, a.distance, h, a.cells)?,
                ));
            }
        }
    }
    set.write(csv, |w| {
        let err = io_err(&a.out);
        // With the spin held (--phi, the general transient only) it is a column.
        let phi_col = if a.phi.is_some() { ",phi" } else { "" };
        let columns =
            bristle::schema::header(&[&tr::INPUT_COLUMNS[..], &tr::TRACE_COLUMNS].concat());
        writeln!(w, "value,model,{columns}{phi_col}").map_err(&err)?;
        for (v, t) in &traces {
            for k in 0..t.s.len() {
                let (sx, sy) = if dir == tr::Direction::X {
                    (*v, 0.0)
                } else {
                    (0.0, *v)
                };
                let mut line = format!("{},{},{}", num(*v), t.model.name(), num(t.s[k]));
                for x in [sx, sy].into_iter().chain(t.row(k)) {
                    line.push(',');
                    line.push_str(&num(x));
                }
                if let Some(phi) = a.phi {
                    line.push(',');
                    line.push_str(&num(phi));
                }
                writeln!(w, "{line}").map_err(&err)?;
            }
        }
        Ok(())
    })?;
    set.commit(&[])?;
    eprintln!(
        "bristle: {} x {} -> {}",
        plural(values.len(), "step height"),
        plural(models.len(), "model"),
        a.out.display()
    );
    Ok(())
}

#[allow(clippy::too_many_arguments, reason = "the sweep's inputs")]
fn run_sweep(
    a: &TransientArgs,
    mut set: OutputSet,
    csv: &OutputFile,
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
    // The pictures (gain, and phase in <stem>_phase.svg) are claimed before solving.
    let pictures = match &a.svg {
        Some(p) => {
            let phase = super::beside(p, "sweep", "_phase.svg");
            Some((
                super::Picture::claim(&mut set, p, a.png)?,
                super::Picture::claim(&mut set, &phase, a.png)?,
            ))
        }
        None => None,
    };
    let wls = wl.values();
    // The full patch runs as one GPU batch when the engine is a GPU (`gpu`, or `auto` with a
    // hardware adapter); everything else on the CPU, wavelengths in parallel.
    use bristle::transient::Model;
    let mut engine = models
        .iter()
        .any(|m| matches!(m, Model::FullPatch | Model::General))
        .then(|| open_transient_engine(&a.common))
        .transpose()?;
    let mut rows = Vec::new();
    for &amp in amps {
        for &m in models {
            let h = match (&mut engine, m) {
                (Some(e), Model::FullPatch | Model::General) => {
                    eprintln!("bristle: {} sweep on the {} engine", m.name(), e.name());
                    let h = sweep::sweep_batch(
                        e.as_mut(),
                        tire,
                        disc,
                        m,
                        dir,
                        amp,
                        a.offset,
                        a.phi,
                        &wls,
                        a.cells,
                    )?;
                    report_fallbacks(e.as_ref());
                    h
                }
                _ => sweep::sweep_cpu(tire, disc, m, dir, amp, a.offset, &wls, a.cells)?,
            };
            rows.push((amp, m, h));
        }
    }
    set.write(csv, |w| {
        let err = io_err(&a.out);
        writeln!(
            w,
            "wavelength,amplitude,offset,model,gain,phase_deg,gain_linear_11_138,phase_linear_11_138_deg{}",
            if a.phi.is_some() { ",phi" } else { "" }
        )
        .map_err(&err)?;
        let phi = a.phi.map_or(String::new(), |v| format!(",{}", num(v)));
        for (amp, m, hs) in &rows {
            for h in hs {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{}{phi}",
                    num(h.wavelength),
                    num(*amp),
                    num(a.offset),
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
    if let Some((gain, phase)) = &pictures {
        let what = if dir == bristle::transient::Direction::X {
            "Fx to σx"
        } else {
            "Fy to σy"
        };
        let title = format!(
            "sine inputs: first harmonic of {what}, {} patch",
            tire.shape
        );
        gain.write(
            &mut set,
            &bristle::transient::plots::sweep(&rows, false, &format!("{title}: gain")),
        )?;
        phase.write(
            &mut set,
            &bristle::transient::plots::sweep(&rows, true, &format!("{title}: phase lag")),
        )?;
    }
    set.commit(&[])?;
    eprintln!(
        "bristle: sine sweep over {} -> {}",
        plural(wls.len(), "wavelength"),
        a.out.display()
    );
    Ok(())
}

pub(crate) fn report_fallbacks(e: &dyn bristle::transient::Engine) {
    if e.fallbacks() > 0 {
        eprintln!(
            "bristle: {} the GPU could not finish ran on the CPU engine",
            plural(e.fallbacks(), "case")
        );
    }
}
