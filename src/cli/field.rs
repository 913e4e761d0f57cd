//! `bristle field`: the stress field inside the patch on a display grid.

use super::{discretization, inputs, load_tire, Common, Engine, LoadArgs, SlipArgs};
use anyhow::{bail, Result};
use bristle::io::output::{io_err, num, OutputSet};
use bristle::steady::field::field;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `bristle field`.
#[derive(Args)]
pub(crate) struct FieldArgs {
    #[command(flatten)]
    pub(crate) slip: SlipArgs,
    #[command(flatten)]
    pub(crate) common: Common,
    #[command(flatten)]
    pub(crate) load: LoadArgs,
    /// CSV output: x,y,state,ex,ey,tx,ty (`-` for standard output).
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// SVG picture of the field.
    #[arg(long)]
    pub(crate) svg: Option<PathBuf>,
    /// Also write each picture as PNG (the same name with .png, 2 pixels per SVG unit), for
    /// reports and slides.
    #[arg(long, requires = "svg")]
    pub(crate) png: bool,
    /// Samples per line on the display grid.
    #[arg(long, default_value_t = 25)]
    pub(crate) nx: usize,
    /// Lines on the display grid.
    #[arg(long, default_value_t = 19)]
    pub(crate) ny: usize,
}

/// One sample of the field as a CSV row `x,y,state,ex,ey,tx,ty` (m, m, state, m, m, Pa, Pa).
pub(crate) fn row(p: &bristle::steady::field::FieldPoint) -> String {
    format!(
        "{},{},{},{},{},{},{}",
        num(p.x),
        num(p.y),
        p.state.name(),
        num(p.e[0]),
        num(p.e[1]),
        num(p.t[0]),
        num(p.t[1])
    )
}

pub(crate) fn run(a: &FieldArgs) -> Result<()> {
    let tire = a
        .load
        .one_tire(&load_tire(&a.common)?, "the field of one patch")?;
    let disc = discretization(&a.common)?;
    let slip = a.slip.slip(&tire)?;
    // Outputs are checked before anything is solved or written.
    let mut set = OutputSet::new(&inputs(&a.common));
    let csv = set.file(&a.out)?;
    let svg = a
        .svg
        .as_deref()
        .map(|p| super::Picture::claim(&mut set, p, a.png))
        .transpose()?;
    if a.common.engine == Engine::Gpu {
        eprintln!("bristle: the field is sampled by the CPU reference engine");
    }
    let f = field(&tire, &slip, &disc, a.nx, a.ny)?;
    f.result.check_finite(&slip)?;
    if f.points
        .iter()
        .any(|p| !(p.e.iter().chain(&p.t).all(|v| v.is_finite())))
    {
        bail!("internal error: non-finite field value; please report this input");
    }
    set.write(&csv, |w| {
        let err = io_err(&a.out);
        writeln!(w, "x,y,state,ex,ey,tx,ty").map_err(&err)?;
        for p in &f.points {
            writeln!(w, "{}", row(p)).map_err(&err)?;
        }
        Ok(())
    })?;
    if let Some(svg) = &svg {
        svg.write(&mut set, &bristle::render::svg::field_svg(&tire, &slip, &f))?;
    }
    set.commit(&[])?;
    eprintln!(
        "bristle: field {}x{} written to {} (Fx/Fz = {:.4}, Fy/Fz = {:.4}, Mz_D = {:.3} N·m{})",
        a.nx,
        a.ny,
        a.out.display(),
        f.result.fx_n + 0.0,
        f.result.fy_n + 0.0,
        f.result.mz_d + 0.0,
        if f.result.estimated {
            format!(", err_est {:.1e} N", f.result.err_est)
        } else {
            String::new()
        }
    );
    Ok(())
}
