//! `bristle characterize`: the tire's characteristic numbers and the four-condition Magic
//! Formula fit of F_t(σ) (sect. 11.5.1), from the field solver.

use super::{load_tire, Common, Engine, Format, LoadArgs};
use anyhow::Result;
use bristle::characterize::{c_sigma_tilde, characterize_with};
use bristle::steady::Discretization;
use clap::Args;
use std::io::Write;

/// Arguments of `bristle characterize`.
#[derive(Args)]
pub(crate) struct CharacterizeArgs {
    #[command(flatten)]
    pub(crate) common: Common,
    /// Also the characteristic numbers at each of these loads (JSON `loads`, one object per
    /// load; a table with one row per load), by the load model of --params; with at least 3
    /// loads, also the loads of the Magic Formula fit (default with a load model: 0.5, 0.75,
    /// 1, 1.25, 1.5 Fz0).
    #[command(flatten)]
    pub(crate) load: LoadArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    pub(crate) format: Format,
    /// The four-condition fit's asymptote as a fraction of μ1·Fz, in (0, 1]: the chapter lowers
    /// it to 0.7 for a better fit (Fig. 11.26).
    #[arg(
        long = "mf-asymptote",
        value_name = "F",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub(crate) mf_asymptote: f64,
    /// SVG of the brush curve F_t(σ) and both Magic Formula fits (Figs. 11.25–11.26).
    #[arg(long)]
    pub(crate) svg: Option<std::path::PathBuf>,
    /// Also write each picture (of --svg and --fit-plots) as PNG (the same name with .png, 2
    /// pixels per SVG unit), for reports and slides.
    #[arg(long)]
    pub(crate) png: bool,
    /// Directory for the pictures of the Magic Formula fit: the brush model (solid) and the
    /// fit (dashed) at each fitted load, for pure Fx, Fy, Mz, combined Mz and camber Mz
    /// (mf_*.svg; with --png also PNG).
    #[arg(long = "fit-plots")]
    pub(crate) fit_plots: Option<std::path::PathBuf>,
    /// Write the fitted Magic Formula as a complete `.tir` property file (every section and
    /// key of the MF 5.2 or 6.1 template; ISO signs: SL > 0 driving, bristle's κx = −SL).
    #[arg(long)]
    pub(crate) tir: Option<std::path::PathBuf>,
    /// Magic Formula version of the fit and of `--tir`: 5.2 (FITTYP = 6, PAC2002) or 6.1
    /// (FITTYP = 61).
    #[arg(long = "mf", value_enum, default_value = "6.1")]
    pub(crate) mf: MfVersion,
}

/// `--mf`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum MfVersion {
    /// MF 5.2, FITTYP = 6.
    #[value(name = "5.2")]
    V52,
    /// MF 6.1, FITTYP = 61.
    #[value(name = "6.1")]
    V61,
}

impl MfVersion {
    fn version(self) -> bristle::mf::Version {
        match self {
            MfVersion::V52 => bristle::mf::Version::V52,
            MfVersion::V61 => bristle::mf::Version::V61,
        }
    }
}

/// The discretization of a characterization, and the options checked.
fn checked_disc(a: &CharacterizeArgs) -> Result<Discretization> {
    let disc = a
        .common
        .options()
        .discretization_with(bristle::characterize::DEFAULT_PANELS)
        .map_err(super::flagged)?;
    if a.common.engine == Engine::Gpu {
        eprintln!("bristle: the characterization runs on the CPU reference engine");
    }
    if !(a.mf_asymptote > 0.0 && a.mf_asymptote <= 1.0) {
        anyhow::bail!(
            "--mf-asymptote {}: allowed a fraction in (0, 1] of the asymptote μ1·Fz",
            bristle::io::output::num(a.mf_asymptote)
        );
    }
    if a.png && a.svg.is_none() && a.fit_plots.is_none() {
        anyhow::bail!("--png writes the PNG of a picture: give --svg FILE or --fit-plots DIR");
    }
    // The numbers do not use the error estimate; skip it unless --tol asks for it. Panels:
    // 16 unless given (the superellipse's line ends need them: C_σ within 1e-6 instead of
    // 2e-5 relative; a characterization is a one-off).
    Ok(Discretization {
        estimate: disc.tol.is_some(),
        ..disc
    })
}

pub(crate) fn run(a: &CharacterizeArgs) -> Result<()> {
    let tire = load_tire(&a.common)?;
    let disc = checked_disc(a)?;
    // The report goes to standard output: refused before anything is solved or written if
    // that is closed.
    let mut out = bristle::io::output::stdout()?;
    // The outputs are claimed (checked against the inputs) before anything is solved.
    let mut set = bristle::io::output::OutputSet::new(&super::inputs(&a.common));
    let svg = a
        .svg
        .as_deref()
        .map(|p| super::Picture::claim(&mut set, p, a.png))
        .transpose()?;
    let tir = a.tir.as_deref().map(|p| set.file(p)).transpose()?;
    let fit_plots = a
        .fit_plots
        .as_deref()
        .map(|p| set.plot_dir(p))
        .transpose()?;
    let loads = match a.load.fz {
        Some(_) => a.load.tires(&tire)?,
        None => vec![],
    };
    let c = characterize_with(&tire, &disc, a.mf_asymptote)?;
    let at_loads = loads
        .iter()
        .map(|t| Ok((t, characterize_with(t, &disc, a.mf_asymptote)?)))
        .collect::<Result<Vec<_>>>()?;
    let tilde = tilde(&tire, &disc, &c)?;
    let fit = bristle::characterize::mf_fit::fit_mf_at_loads(
        &tire,
        &disc,
        &c,
        a.mf.version(),
        &fit_loads(&tire, &loads),
    )?;
    warn_four_conditions(&c);
    if let Some(svg) = &svg {
        let text = c.fit_svg("Brush model F_t(σ) and Magic Formula fits (sect. 11.5.1)");
        svg.write(&mut set, &text)?;
    }
    if let Some(tir) = &tir {
        let header = bristle::characterize::mf_fit::tir_header(&tire, &fit);
        let notes = bristle::characterize::mf_fit::tir_notes(&fit);
        let text = bristle::mf::tir::write(
            &fit.coefficients,
            &bristle::mf::tir::TirText {
                header: &header,
                notes: &notes,
            },
        );
        set.write_bytes(tir, text.as_bytes())?;
    }
    if let Some(pd) = fit_plots {
        for (name, svg) in bristle::characterize::mf_plots::fit_pictures(&tire, &disc, &fit)? {
            set.write_plot(pd, &name, svg.as_bytes())?;
            if a.png {
                let png = std::path::Path::new(&name).with_extension("png");
                set.write_plot(pd, &png.to_string_lossy(), &super::png_of(&svg)?)?;
            }
        }
    }
    set.commit(bristle::characterize::mf_plots::FIT_PLOT_NAMES)?;
    match a.format {
        Format::Json => {
            let mut v = to_json(&tire, &c, a.mf_asymptote, &tilde);
            v["mf_fit"] = fit_json(&fit);
            if a.load.fz.is_some() {
                v["loads"] = at_loads
                    .iter()
                    .map(|(t, c)| load_json(t, c, a.mf_asymptote))
                    .collect();
            }
            writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
        }
        Format::Table => {
            print_table(&mut out, &tire, &c, &tilde, &fit)?;
            if a.load.fz.is_some() {
                print_loads(&mut out, &at_loads)?;
            }
        }
    }
    Ok(())
}

/// The warning of a four-condition fit whose slope rises before it falls.
fn warn_four_conditions(c: &bristle::characterize::Characteristics) {
    if let Ok(m) = c.magic_formula.as_ref() {
        if m.stiffens_initially() {
            eprintln!(
                "bristle: warning: the four-condition Magic Formula fit has E = {:.3} < -(1 + C²/2) \
                 = {:.3}: its slope rises before it falls (y'''(0) > 0), which no measured curve \
                 does (sect. 11.5.1)",
                m.e,
                -(1.0 + 0.5 * m.c * m.c)
            );
        }
    }
}

/// The loads of the Magic Formula fit: with a load model, the loads of --fz where it gives
/// at least 3, else 5 from 0.5 to 1.5 F_z0; without one, the tire's own load.
fn fit_loads(tire: &bristle::model::Tire, asked: &[bristle::model::Tire]) -> Vec<f64> {
    if tire.load.is_none() {
        return vec![tire.fz()];
    }
    if asked.len() >= 3 {
        return asked.iter().map(|t| t.fz()).collect();
    }
    if !asked.is_empty() {
        eprintln!(
            "bristle: the Magic Formula fit across loads takes at least 3 loads: fitting at the \
             default 0.5, 0.75, 1, 1.25 and 1.5 Fz0"
        );
    }
    [0.5, 0.75, 1.0, 1.25, 1.5]
        .iter()
        .map(|r| r * tire.fz())
        .collect()
}

/// The characteristic numbers at one load, with the patch, pressure and friction the load
/// model gives there.
fn load_json(
    t: &bristle::model::Tire,
    c: &bristle::characterize::Characteristics,
    factor: f64,
) -> serde_json::Value {
    let mut v = to_json(t, c, factor, &[]);
    if let Some(o) = v.as_object_mut() {
        o.remove("c_sigma_tilde");
        o.remove("units");
    }
    v["a"] = t.a.into();
    v["b"] = t.b.into();
    v["p0"] = t.p0.into();
    v["mu0"] = t.mu0.into();
    v["mu1"] = t.mu1().into();
    v
}

/// One row per load: the load, the patch and the main characteristic numbers.
fn print_loads(
    out: &mut dyn Write,
    at: &[(
        &bristle::model::Tire,
        bristle::characterize::Characteristics,
    )],
) -> Result<()> {
    writeln!(out)?;
    writeln!(
        out,
        "{:>10} {:>8} {:>8} {:>11} {:>7} {:>12} {:>12} {:>9} {:>8}",
        "fz (N)",
        "a (m)",
        "b (m)",
        "p0 (Pa)",
        "mu0",
        "C_sigma (N)",
        "C_phi (N·m)",
        "sigma_p",
        "mu_p"
    )?;
    for (t, c) in at {
        let sigma_p = c.sigma_p.map_or("no peak".into(), |s| format!("{s:.5}"));
        writeln!(
            out,
            "{:>10.1} {:>8.5} {:>8.5} {:>11.4e} {:>7.4} {:>12.1} {:>12.3} {:>9} {:>8.5}",
            t.fz(),
            t.a,
            t.b,
            t.p0,
            t.mu0,
            c.c_sigma,
            c.c_phi,
            sigma_p,
            c.mu_p
        )?;
    }
    Ok(())
}

/// The characteristic numbers and the fits as an aligned table.
fn print_table(
    out: &mut dyn Write,
    tire: &bristle::model::Tire,
    c: &bristle::characterize::Characteristics,
    tilde: &[(f64, f64)],
    fit: &bristle::characterize::mf_fit::MfFit,
) -> Result<()> {
    for (name, _, v, unit) in numbers(c) {
        writeln!(out, "{name:<20}{v:>16.6} {unit}")?;
    }
    for (sx, v) in tilde {
        writeln!(
            out,
            "C~sigma({sx:.4})   {v:>16.6} N ({:.4} of C_sigma_y, (11.115))",
            v / c.c_sigma_y
        )?;
    }
    match c.sigma_p {
        Some(s) => writeln!(out, "{:<20}{s:>16.6}", "sigma_p (11.112)")?,
        None => writeln!(out, "{:<20}{:>16}", "sigma_p (11.112)", "no peak")?,
    }
    match &c.magic_formula {
        Ok(m) => writeln!(
            out,
            "Magic Formula       B = {:.4}, C = {:.4}, D = {:.2} N, E = {:.4} (four conditions)",
            m.b, m.c, m.d, m.e
        )?,
        Err(e) => writeln!(out, "Magic Formula       none: {e}")?,
    }
    if let Some(r) = c.magic_formula_residual {
        writeln!(
            out,
            "  residual          rms {:.2} N, max {:.2} N",
            r.rms, r.max
        )?;
    }
    writeln!(
        out,
        "MF {} fit (FNOMIN = {} N), residual MF - brush on the check grids:",
        fit.coefficients.version.name(),
        tire.fz()
    )?;
    for ch in &fit.channels {
        writeln!(
            out,
            "  {:<14}rms {:>10.3} {u:<4} max {:>10.3} {u:<4} ({} points; fitted {})",
            ch.name,
            ch.residual.rms,
            ch.residual.max,
            ch.points.len(),
            ch.fitted
                .iter()
                .map(|k| k.def().name)
                .collect::<Vec<_>>()
                .join(" "),
            u = ch.output.unit()
        )?;
    }
    write!(out, "  max residual, % of peak, at Fz (N) =")?;
    for f in &fit.loads {
        write!(out, " {f:>8.0}")?;
    }
    writeln!(out)?;
    for ch in &fit.channels {
        write!(out, "    {:<34}", ch.name)?;
        for l in &ch.per_load {
            write!(out, " {:>8.2}", l.max_percent())?;
        }
        writeln!(out)?;
    }
    match &c.magic_formula_lsq {
        Some((m, r)) => writeln!(
            out,
            "Magic Formula LSQ   B = {:.4}, C = {:.4}, D = {:.2} N, E = {:.4}; residual rms {:.2} N, max {:.2} N",
            m.b, m.c, m.d, m.e, r.rms, r.max
        )?,
        None => writeln!(out, "Magic Formula LSQ   did not converge")?,
    }
    Ok(())
}

/// C̃σ(σx) (11.115) at σx = k σ_s / 8, k = 1…7: (σx, C̃σ) in N.
pub(crate) fn tilde(
    tire: &bristle::model::Tire,
    disc: &Discretization,
    c: &bristle::characterize::Characteristics,
) -> Result<Vec<(f64, f64)>> {
    (1..8)
        .map(|k| {
            let sx = c.sigma_s * k as f64 / 8.0;
            Ok((sx, c_sigma_tilde(tire, disc, sx)?))
        })
        .collect()
}

/// The JSON of `bristle characterize` (its keys are a contract), also the `characteristics`
/// of the surface sidecar.
pub(crate) fn to_json(
    tire: &bristle::model::Tire,
    c: &bristle::characterize::Characteristics,
    factor: f64,
    tilde: &[(f64, f64)],
) -> serde_json::Value {
    let mf = c.magic_formula.as_ref().ok();
    serde_json::json!({
        "c_sigma": c.c_sigma, "c_sigma_y": c.c_sigma_y, "c_phi": c.c_phi,
        "c_gamma": c.c_gamma, "c_m_sigma": c.c_m_sigma, "c_m_phi": c.c_m_phi,
        "sigma_s": c.sigma_s, "sigma_p": c.sigma_p, "mu_p": c.mu_p,
        "ft_max": c.ft_max, "ft_sigma_s": c.ft_sigma_s, "ft_asymptote": c.ft_asymptote,
        "fz": tire.fz(),
        "relaxation_length_x": c.relaxation_length_x,
        "relaxation_length_y": c.relaxation_length_y,
        "magic_formula": mf.map(|m| serde_json::json!({
            "b": m.b, "c": m.c, "d": m.d, "e": m.e,
            "method": "four conditions: peak, asymptote (asymptote_factor * mu1*Fz), slope C_sigma, peak abscissa",
            "asymptote_factor": factor,
            "stiffens_initially": m.stiffens_initially(),
            "rms_residual": c.magic_formula_residual.map(|r| r.rms),
            "max_residual": c.magic_formula_residual.map(|r| r.max),
        })),
        "magic_formula_lsq": c.magic_formula_lsq.map(|(m, r)| serde_json::json!({
            "b": m.b, "c": m.c, "d": m.d, "e": m.e,
            "method": "least squares (Levenberg-Marquardt) over the fitted range",
            "stiffens_initially": m.stiffens_initially(),
            "rms_residual": r.rms, "max_residual": r.max,
        })),
        "c_sigma_tilde": tilde.iter().map(|&(sx, v)| serde_json::json!({
            "sigma_x": sx, "c_sigma_tilde": v, "over_c_sigma_y": v / c.c_sigma_y,
        })).collect::<Vec<_>>(),
        "fit_range": {"sigma_from": 0.0, "sigma_to": bristle::characterize::FIT_RANGE * c.sigma_s,
                      "points": bristle::characterize::FIT_POINTS},
        "magic_formula_note": c.magic_formula.as_ref().err(),
        "units": "N, N·m, N·m², N/rad, m; slips dimensionless",
    })
}

/// The Magic Formula fit: version, the coefficients fitted or taken from the brush model,
/// and each channel's residual on its check grid.
pub(crate) fn fit_json(f: &bristle::characterize::MfFit) -> serde_json::Value {
    let c = &f.coefficients;
    let mut coefficients = serde_json::Map::new();
    for (k, _) in &f.from_brush {
        coefficients.insert(k.def().name.into(), c.get(*k).into());
    }
    for ch in &f.channels {
        for k in &ch.fitted {
            coefficients.insert(k.def().name.into(), c.get(*k).into());
        }
    }
    serde_json::json!({
        "version": c.version.name(),
        "fittyp": c.version.fittyp(),
        "coefficients": coefficients,
        "channels": f.channels.iter().map(|ch| serde_json::json!({
            "name": ch.name,
            "unit": ch.output.unit(),
            "fitted": ch.fitted.iter().map(|k| k.def().name).collect::<Vec<_>>(),
            "rms_residual": ch.residual.rms,
            "max_residual": ch.residual.max,
            "check_points": ch.points.len(),
            "per_load": ch.per_load.iter().map(|l| serde_json::json!({
                "fz": l.fz,
                "rms_residual": l.residual.rms,
                "max_residual": l.residual.max,
                "peak": l.peak,
                "max_percent_of_peak": l.max_percent(),
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "loads": f.loads,
        "range": {"sl": bristle::characterize::mf_fit::FIT_SL,
                  "alpha_rad": f.alpha_max,
                  "gamma_rad": bristle::characterize::mf_fit::FIT_GAMMA},
        "note": if f.loads.len() > 1 {
            "across the loads `loads` (FNOMIN = the tire's own load; pressure and turn-slip coefficients neutral); bounded least squares; ISO signs: SL > 0 driving (bristle's kappa = -SL), SA = the chapter's alpha; residuals MF - brush on check grids twice as fine as the fitted ones, per load, with the peak |brush| there"
        } else {
            "at the nominal load Fz = FNOMIN (load, pressure and turn-slip coefficients neutral); bounded least squares; ISO signs: SL > 0 driving (bristle's kappa = -SL), SA = the chapter's alpha; residuals MF - brush on check grids twice as fine as the fitted ones, with the peak |brush| there"
        },
    })
}

/// The characteristic numbers every output lists, in order: (the table's name, the name
/// with its meaning, value, unit; "" where dimensionless).
pub(crate) fn numbers(
    c: &bristle::characterize::Characteristics,
) -> [(&'static str, &'static str, f64, &'static str); 12] {
    [
        (
            "C_sigma (11.77)",
            "C_σ, slip stiffness (11.77)",
            c.c_sigma,
            "N",
        ),
        (
            "C_sigma_y",
            "C_σy, lateral slip stiffness",
            c.c_sigma_y,
            "N",
        ),
        (
            "C_phi (11.77)",
            "C_φ, spin stiffness (11.77)",
            c.c_phi,
            "N·m",
        ),
        (
            "C_gamma (11.80)",
            "C_γ, camber stiffness (11.80)",
            c.c_gamma,
            "N/rad",
        ),
        (
            "C_M_sigma (11.82)",
            "C_Mσ, aligning stiffness (11.82)",
            c.c_m_sigma,
            "N·m",
        ),
        ("C_M_phi (11.82)", "C_Mφ (11.82)", c.c_m_phi, "N·m²"),
        (
            "sigma_s (11.105)",
            "σ_s, full sliding (11.105)",
            c.sigma_s,
            "",
        ),
        ("mu_p (11.113)", "μ_p (11.113)", c.mu_p, ""),
        ("F_t max (11.111)", "F_t max (11.111)", c.ft_max, "N"),
        ("F_t(sigma_s)", "F_t(σ_s)", c.ft_sigma_s, "N"),
        (
            "s_x (11.133)",
            "s_x, relaxation length (11.133)",
            c.relaxation_length_x,
            "m",
        ),
        (
            "s_y (11.133)",
            "s_y, relaxation length (11.133)",
            c.relaxation_length_y,
            "m",
        ),
    ]
}
