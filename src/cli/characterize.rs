//! `bristle characterize`: the tire's characteristic numbers and the four-condition Magic
//! Formula fit of F_t(σ) (sect. 11.5.1), from the field solver.

use super::{discretization, load_tire, Common, Engine, Format};
use anyhow::Result;
use bristle::characterize::{c_sigma_tilde, characterize_with};
use bristle::steady::Discretization;
use clap::Args;
use std::io::Write;

/// Panels of the characterization when `--panels` is not given.
pub(crate) const CHARACTERIZE_PANELS: usize = 16;

/// Arguments of `bristle characterize`.
#[derive(Args)]
pub(crate) struct CharacterizeArgs {
    #[command(flatten)]
    pub(crate) common: Common,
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
}

pub(crate) fn run(a: &CharacterizeArgs) -> Result<()> {
    let tire = load_tire(&a.common)?;
    let disc = discretization(&a.common)?;
    if a.common.engine == Engine::Gpu {
        eprintln!("bristle: the characterization runs on the CPU reference engine");
    }
    // The numbers do not use the error estimate; skip it unless --tol asks for it. Panels:
    // 16 unless given (the superellipse's line ends need them: C_σ within 1e-6 instead of
    // 2e-5 relative; a characterization is a one-off).
    let disc = Discretization {
        estimate: disc.tol.is_some(),
        panels: a.common.panels.unwrap_or(CHARACTERIZE_PANELS),
        ..disc
    };
    if !(a.mf_asymptote > 0.0 && a.mf_asymptote <= 1.0) {
        anyhow::bail!(
            "--mf-asymptote {}: allowed a fraction in (0, 1] of the asymptote μ1·Fz",
            bristle::output::num(a.mf_asymptote)
        );
    }
    // The picture's file is claimed (checked against the inputs) before anything is solved.
    let mut set = bristle::output::OutputSet::new(&super::inputs(&a.common));
    let svg = a.svg.as_deref().map(|p| set.file(p)).transpose()?;
    let c = characterize_with(&tire, &disc, a.mf_asymptote)?;
    let tilde = tilde(&tire, &disc, &c)?;
    let pure = bristle::characterize::fit_mf52_pure(&tire, &disc, &c)?;
    let mf = c.magic_formula.as_ref().ok();
    if let Some(m) = mf {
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
    if let Some(svg) = &svg {
        let text = c.fit_svg("Brush model F_t(σ) and Magic Formula fits (sect. 11.5.1)");
        set.write_bytes(svg, text.as_bytes())?;
    }
    set.commit(&[])?;
    let mut out = std::io::stdout().lock();
    match a.format {
        Format::Json => {
            let mut v = to_json(&tire, &c, a.mf_asymptote, &tilde);
            v["mf52_pure"] = pure_json(&tire, &pure);
            writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
        }
        Format::Table => {
            let rows: [(&str, f64, &str); 12] = [
                ("C_sigma (11.77)", c.c_sigma, "N"),
                ("C_sigma_y", c.c_sigma_y, "N"),
                ("C_phi (11.77)", c.c_phi, "N·m"),
                ("C_gamma (11.80)", c.c_gamma, "N/rad"),
                ("C_M_sigma (11.82)", c.c_m_sigma, "N·m"),
                ("C_M_phi (11.82)", c.c_m_phi, "N·m²"),
                ("sigma_s (11.105)", c.sigma_s, ""),
                ("mu_p (11.113)", c.mu_p, ""),
                ("F_t max (11.111)", c.ft_max, "N"),
                ("F_t(sigma_s)", c.ft_sigma_s, "N"),
                ("s_x (11.133)", c.relaxation_length_x, "m"),
                ("s_y (11.133)", c.relaxation_length_y, "m"),
            ];
            for (name, v, unit) in rows {
                writeln!(out, "{name:<20}{v:>16.6} {unit}")?;
            }
            for (sx, v) in &tilde {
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
            let m = &pure.mf;
            writeln!(
                out,
                "MF 5.2 pure slip    PCX1 {:.4} PDX1 {:.4} PEX1 {:.4} PEX4 {:.4} PKX1 {:.4} (Fx rms {:.1} N)",
                m.pcx1, m.pdx1, m.pex1, m.pex4, m.pkx1, pure.residual_fx.rms
            )?;
            writeln!(
                out,
                "                    PCY1 {:.4} PDY1 {:.4} PEY1 {:.4} PKY1 {:.4} (Fy rms {:.1} N)",
                m.pcy1, m.pdy1, m.pey1, m.pky1, pure.residual_fy.rms
            )?;
            match &c.magic_formula_lsq {
                Some((m, r)) => writeln!(
                    out,
                    "Magic Formula LSQ   B = {:.4}, C = {:.4}, D = {:.2} N, E = {:.4}; residual rms {:.2} N, max {:.2} N",
                    m.b, m.c, m.d, m.e, r.rms, r.max
                )?,
                None => writeln!(out, "Magic Formula LSQ   did not converge")?,
            }
        }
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

/// The pure-slip MF 5.2 coefficients at the nominal load, with their residuals.
pub(crate) fn pure_json(
    tire: &bristle::model::Tire,
    f: &bristle::characterize::PureFit,
) -> serde_json::Value {
    let m = &f.mf;
    serde_json::json!({
        "FNOMIN": tire.fz(),
        "PCX1": m.pcx1, "PDX1": m.pdx1, "PEX1": m.pex1, "PEX4": m.pex4, "PKX1": m.pkx1,
        "PCY1": m.pcy1, "PDY1": m.pdy1, "PEY1": m.pey1, "PKY1": m.pky1, "PKY2": 1.0,
        "note": "pure slip at the nominal load Fz = FNOMIN (load, camber and shift coefficients neutral); ISO signs: SL > 0 driving (bristle's kappa = -SL), SA = the chapter's alpha",
        "residual_fx": {"rms": f.residual_fx.rms, "max": f.residual_fx.max, "sl_range": [-f.sl_max, f.sl_max]},
        "residual_fy": {"rms": f.residual_fy.rms, "max": f.residual_fy.max,
                        "alpha_range_deg": [-f.alpha_max.to_degrees(), f.alpha_max.to_degrees()]},
    })
}
