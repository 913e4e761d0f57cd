//! `bristle field`: the stress field inside the patch on a display grid.

use super::{discretization, inputs, load_tire, Common, Engine, LoadArgs, SlipArgs};
use anyhow::{bail, Result};
use bristle::io::output::{io_err, num, OutputSet};
use bristle::model::Tire;
use bristle::steady::field::field;
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `bristle field`.
#[derive(Args)]
pub(crate) struct FieldArgs {
    #[command(flatten)]
    pub(crate) slip: SlipArgs,
    #[command(flatten)]
    pub(crate) common: Common,
    #[command(flatten)]
    pub(crate) load: LoadArgs,
    /// CSV output: x,y,state,ex,ey,tx,ty (`-` for standard output); with `--fz A:B:N` a
    /// leading fz column, the loads one after another.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// SVG picture of the field (with `--fz A:B:N` one per load: `field.svg` at 1680 N is
    /// `field_fz1680.svg`).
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
    /// The memory the fields may keep (every load's grid), GB: estimated before anything
    /// runs, a run over it refused with its estimate.
    #[arg(long, value_name = "GB", default_value_t = super::DEFAULT_MAX_MEMORY_GB)]
    pub(crate) max_memory: f64,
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

/// The picture of the field at `tire`'s load when a run draws several loads: `field.svg` at
/// 1680 N is `field_fz1680.svg`.
fn picture_at(path: &Path, tire: &Tire) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(Default::default, |s| s.to_string_lossy());
    let ext = path
        .extension()
        .map_or_else(|| "svg".into(), |e| e.to_string_lossy());
    path.with_file_name(format!("{stem}_fz{}.{ext}", num(tire.fz())))
}

pub(crate) fn run(a: &FieldArgs) -> Result<()> {
    let tires = a.load.tires(&load_tire(&a.common)?)?;
    let several = tires.len() > 1;
    let disc = discretization(&a.common)?;
    let slips = tires
        .iter()
        .map(|t| a.slip.slip(t))
        .collect::<Result<Vec<_>>>()?;
    // The fields are kept until the CSV is written: their memory estimated first (a grid
    // beyond its range is refused by name below).
    let grid = 1..=bristle::steady::field::MAX_GRID;
    let points = tires.len() as f64 * a.nx as f64 * a.ny as f64;
    if grid.contains(&a.nx) && grid.contains(&a.ny) {
        bristle::limits::within(
            points * bristle::limits::FIELD_POINT_BYTES,
            super::max_memory_bytes(a.max_memory)?,
            &format!(
                "{} loads x {} x {} samples: {points:.0} field points",
                tires.len(),
                a.nx,
                a.ny
            ),
            "fewer loads or a coarser --nx/--ny",
        )?;
    }
    // Outputs are checked before anything is solved or written.
    let mut set = OutputSet::new(&inputs(&a.common));
    let csv = set.file(&a.out)?;
    let pictures = match &a.svg {
        None => Vec::new(),
        Some(p) if several && p.as_os_str() == "-" => {
            bail!("--svg -: a field at several loads draws a picture per load; give a file name")
        }
        Some(p) if several => tires
            .iter()
            .map(|t| super::Picture::claim(&mut set, &picture_at(p, t), a.png))
            .collect::<Result<Vec<_>>>()?,
        Some(p) => vec![super::Picture::claim(&mut set, p, a.png)?],
    };
    if a.common.engine == Engine::Gpu {
        eprintln!("bristle: the field is sampled by the CPU reference engine");
    }
    let mut fields = Vec::new();
    for (tire, slip) in tires.iter().zip(&slips) {
        let f = field(tire, slip, &disc, a.nx, a.ny)?;
        f.result.check_finite(slip)?;
        if f.points
            .iter()
            .any(|p| !(p.e.iter().chain(&p.t).all(|v| v.is_finite())))
        {
            bail!("internal error: non-finite field value; please report this input");
        }
        fields.push(f);
    }
    set.write(&csv, |w| {
        let err = io_err(&a.out);
        let lead = if several { "fz," } else { "" };
        writeln!(w, "{lead}x,y,state,ex,ey,tx,ty").map_err(&err)?;
        for (tire, f) in tires.iter().zip(&fields) {
            let lead = if several {
                format!("{},", num(tire.fz()))
            } else {
                String::new()
            };
            for p in &f.points {
                writeln!(w, "{lead}{}", row(p)).map_err(&err)?;
            }
        }
        Ok(())
    })?;
    for (((picture, tire), slip), f) in pictures.iter().zip(&tires).zip(&slips).zip(&fields) {
        picture.write(&mut set, &bristle::render::svg::field_svg(tire, slip, f))?;
    }
    set.commit(&[])?;
    for (tire, f) in tires.iter().zip(&fields) {
        eprintln!(
            "bristle: field {}x{}{} written to {} (Fx/Fz = {:.4}, Fy/Fz = {:.4}, Mz_D = {:.3} N·m{})",
            a.nx,
            a.ny,
            if several { format!(" at Fz = {} N", num(tire.fz())) } else { String::new() },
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
    }
    Ok(())
}
