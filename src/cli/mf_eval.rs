//! `bristle mf-eval`: the Magic Formula of a `.tir` property file (MF 5.2 or 6.1) on a grid
//! of slips, to compare a fitted file with the brush model or to use any property file.

use anyhow::{Context, Result};
use bristle::surface::Range;
use clap::Args;
use std::io::Write;

/// Arguments of `bristle mf-eval`.
#[derive(Args)]
pub(crate) struct MfEvalArgs {
    /// The property file (FITTYP = 6 or 61).
    #[arg(long)]
    pub(crate) tir: std::path::PathBuf,
    /// Practical longitudinal slip κx in bristle's sign (κx > 0 braking; the file's
    /// SL = −κx): `A:B:N` or one value [default: 0].
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) kappa: Option<String>,
    /// Slip angle in degrees (α > 0 gives Fy < 0): `A:B:N` or one value [default: 0].
    #[arg(long = "alpha-deg", allow_hyphen_values = true)]
    pub(crate) alpha_deg: Option<String>,
    /// Camber in degrees: `A:B:N` or one value [default: 0].
    #[arg(long = "gamma-deg", allow_hyphen_values = true)]
    pub(crate) gamma_deg: Option<String>,
    /// Vertical load in N [default: the file's FNOMIN].
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) fz: Option<f64>,
}

pub(crate) fn run(a: &MfEvalArgs) -> Result<()> {
    let file = bristle::mf::tir::read(&a.tir)?;
    if !file.missing.is_empty() {
        eprintln!(
            "bristle: {}: {} keys of the MF {} template are missing; their neutral values are used: {}",
            a.tir.display(),
            file.missing.len(),
            file.coefficients.version.name(),
            file.missing.join(" ")
        );
    }
    let c = &file.coefficients;
    let range = |name: &str, s: &Option<String>| -> Result<Vec<f64>> {
        Ok(match s {
            Some(s) => Range::parse(name, s)?.values(),
            None => vec![0.0],
        })
    };
    let kappas = range("kappa", &a.kappa)?;
    let alphas = range("alpha-deg", &a.alpha_deg)?;
    let gammas = range("gamma-deg", &a.gamma_deg)?;
    if let Some(k) = kappas.iter().find(|k| k.is_nan() || k.abs() >= 1.0) {
        anyhow::bail!("--kappa {k}: allowed -1 < kappa < 1");
    }
    for (name, v) in [("alpha-deg", &alphas), ("gamma-deg", &gammas)] {
        if let Some(x) = v.iter().find(|x| x.is_nan() || x.abs() >= 90.0) {
            anyhow::bail!("--{name} {x}: allowed -90 < value < 90 degrees");
        }
    }
    let fz = a.fz.unwrap_or(c.get(bristle::mf::K::FNOMIN));
    if !(fz.is_finite() && fz > 0.0) {
        anyhow::bail!("--fz {fz}: allowed a load > 0 N");
    }
    let mut out = bristle::io::output::stdout()?;
    writeln!(out, "kappa,sl,alpha_deg,gamma_deg,fz,fx,fy,mz").context("stdout")?;
    for &g in &gammas {
        for &k in &kappas {
            for &al in &alphas {
                let f = c.eval(-k, al.to_radians(), g.to_radians(), fz);
                if !(f.fx.is_finite() && f.fy.is_finite() && f.mz.is_finite()) {
                    anyhow::bail!(
                        "the Magic Formula of {} is not finite at kappa {k}, alpha {al} deg, gamma {g} deg",
                        a.tir.display()
                    );
                }
                writeln!(out, "{k},{},{al},{g},{fz},{},{},{}", -k, f.fx, f.fy, f.mz)
                    .context("stdout")?;
            }
        }
    }
    Ok(())
}
