//! `bristle mf-eval`: the Magic Formula of a `.tir` property file (MF 5.2 or 6.1) on a grid
//! of slips, to compare a fitted file with the brush model or to use any property file.

use anyhow::Result;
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
    if !file.unknown.is_empty() {
        let shown: Vec<String> = file
            .unknown
            .iter()
            .take(12)
            .map(|k| bristle::error::clip(k))
            .collect();
        eprintln!(
            "bristle: {}: {} keys bristle does not know, not used: {}{}",
            a.tir.display(),
            file.unknown.len(),
            shown.join(" "),
            if file.unknown.len() > shown.len() {
                " …"
            } else {
                ""
            }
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
    let points = gammas.len() * kappas.len() * alphas.len();
    if points > bristle::surface::MAX_POINTS {
        anyhow::bail!(
            "--kappa x --alpha-deg x --gamma-deg: {points} points: allowed at most {}",
            bristle::surface::MAX_POINTS
        );
    }
    let (gs, ks, als) = (&gammas, &kappas, &alphas);
    let each = |f: &mut dyn FnMut(f64, f64, f64) -> Result<()>| -> Result<()> {
        for &g in gs {
            for &k in ks {
                for &al in als {
                    f(g, k, al)?;
                }
            }
        }
        Ok(())
    };
    let eval = |g: f64, k: f64, al: f64| c.eval(-k, al.to_radians(), g.to_radians(), fz);
    // Every point is evaluated before the first row is written (a file whose formulas
    // degenerate somewhere on the grid writes nothing), and again as the rows are written
    // (the same arithmetic: the same numbers), so that no grid needs to fit in memory.
    each(&mut |g, k, al| {
        let f = eval(g, k, al);
        if !(f.fx.is_finite() && f.fy.is_finite() && f.mz.is_finite()) {
            anyhow::bail!(
                "the Magic Formula of {} is not finite at kappa {k}, alpha {al} deg, gamma {g} deg \
                 (nothing written)",
                a.tir.display()
            );
        }
        Ok(())
    })?;
    let mut out = std::io::BufWriter::new(bristle::io::output::stdout()?);
    writeln!(out, "kappa,sl,alpha_deg,gamma_deg,fz,fx,fy,mz")?;
    each(&mut |g, k, al| {
        let f = eval(g, k, al);
        writeln!(out, "{k},{},{al},{g},{fz},{},{},{}", -k, f.fx, f.fy, f.mz)?;
        Ok(())
    })?;
    out.flush()?;
    Ok(())
}
