//! `--report FILE.html` of `bristle surface` and `bristle transient`: the parts of the
//! self-contained report ([`bristle::render::report`]) that every run has.

use anyhow::Result;
use bristle::characterize::Characteristics;
use bristle::model::Tire;
use bristle::render::report::{Block, Section};
use bristle::steady::Discretization;

/// Rows of the CSV the report shows.
pub(crate) const CSV_ROWS: usize = 20;

/// Keeps `line` among a report's first CSV lines (`head`: the header, then up to
/// [`CSV_ROWS`] rows).
pub(crate) fn keep_head(head: &mut Vec<String>, line: String) {
    if head.len() <= CSV_ROWS {
        head.push(line);
    }
}

/// `v` with `sig` significant digits, without trailing zeros ("37800", "0.2667", "1.2e-7").
pub(crate) fn sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let e = v.abs().log10().floor() as i32;
    if !(-4..=9).contains(&e) {
        let s = format!("{:.*e}", sig.saturating_sub(1), v);
        let (m, x) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        return format!("{m}e{x}");
    }
    let dec = (sig as i32 - 1 - e).max(0) as usize;
    let s = format!("{v:.dec$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn row(name: &str, value: String, unit: &str) -> (String, String, String) {
    (name.to_string(), value, unit.to_string())
}

/// The command line as typed (arguments with spaces quoted).
pub(crate) fn command_line() -> String {
    std::env::args()
        .enumerate()
        .map(|(i, a)| {
            let a = if i == 0 { "bristle".to_string() } else { a };
            if a.contains([' ', '"', '\'']) {
                format!("'{}'", a.replace('\'', "'\\''"))
            } else {
                a
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The run: the command line, then `rows` (name, value, unit).
pub(crate) fn run_section(rows: Vec<(String, String, String)>) -> Section {
    Section {
        heading: "Run".into(),
        blocks: vec![
            Block::Text(format!("Command: {}", command_line())),
            Block::Values(rows),
        ],
    }
}

/// The tire's parameters with their units (the parameter file's keys).
pub(crate) fn tire_section(t: &Tire) -> Section {
    let mut rows = vec![row("shape", t.shape.to_string(), "")];
    for (name, v, unit) in [
        ("a (half-length)", t.a, "m"),
        ("b (half-width)", t.b, "m"),
        ("p0 (pressure scale)", t.p0, "Pa"),
        ("Fz (vertical load)", t.fz(), "N"),
        ("mu0 (static friction)", t.mu0, "–"),
        ("chi (mu0 = (1 + chi) mu1)", t.chi, "–"),
        ("mu1 (sliding friction)", t.mu1(), "–"),
        ("kx (tread stiffness)", t.kx, "N/m³"),
        ("ky", t.ky, "N/m³"),
        ("wx (carcass stiffness)", t.wx, "N/m"),
        ("wy", t.wy, "N/m"),
        ("rr (rolling radius)", t.rr, "m"),
        ("eps_r (camber reduction)", t.eps_r, "–"),
        ("c_r (offset of D in Mz)", t.c_r, "m"),
    ] {
        rows.push(row(name, sig(v, 6), unit));
    }
    Section {
        heading: "Tire parameters".into(),
        blocks: vec![Block::Values(rows)],
    }
}

/// The characteristic numbers (as `bristle characterize` gives them).
pub(crate) fn characteristics_section(
    t: &Tire,
    disc: &Discretization,
) -> Result<(Section, serde_json::Value)> {
    let disc = Discretization {
        estimate: false,
        tol: None,
        panels: disc.panels.max(bristle::characterize::DEFAULT_PANELS),
        ..*disc
    };
    let c: Characteristics = bristle::characterize::characterize(t, &disc)?;
    let tilde = super::characterize::tilde(t, &disc, &c)?;
    let json = super::characterize::to_json(t, &c, 1.0, &tilde);
    let mut rows: Vec<(String, String, String)> = super::characterize::numbers(&c)
        .into_iter()
        // The report writes "–" for a dimensionless number.
        .map(|(_, name, v, unit)| row(name, sig(v, 6), if unit.is_empty() { "–" } else { unit }))
        .collect();
    rows.push(row(
        "σ_p, peak slip (11.112)",
        c.sigma_p.map_or("no peak".into(), |s| sig(s, 6)),
        "–",
    ));
    for (sx, v) in &tilde {
        rows.push(row(
            &format!("C̃_σ at σx = {} (11.115)", sig(*sx, 4)),
            sig(*v, 6),
            "N",
        ));
    }
    let mf = |name: &str, m: &bristle::characterize::MagicFormula, rms: Option<f64>| {
        row(
            name,
            format!(
                "B {} C {} D {} E {}{}",
                sig(m.b, 4),
                sig(m.c, 4),
                sig(m.d, 5),
                sig(m.e, 4),
                rms.map_or(String::new(), |r| format!(" (rms {} N)", sig(r, 3)))
            ),
            "",
        )
    };
    if let Ok(m) = &c.magic_formula {
        rows.push(mf(
            "Magic Formula, four conditions",
            m,
            c.magic_formula_residual.map(|r| r.rms),
        ));
    }
    if let Some((m, r)) = &c.magic_formula_lsq {
        rows.push(mf("Magic Formula, least squares", m, Some(r.rms)));
    }
    Ok((
        Section {
            heading: "Characteristic numbers".into(),
            blocks: vec![Block::Values(rows)],
        },
        json,
    ))
}

/// The first lines of a CSV as a table (`lines[0]` the header), with how many rows it has.
pub(crate) fn csv_section(lines: &[String], total_rows: usize, file: &str) -> Section {
    let header: Vec<String> = lines
        .first()
        .map_or(vec![], |h| h.split(',').map(String::from).collect());
    let rows: Vec<Vec<String>> = lines
        .iter()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let note = format!("The first {} of {} rows of {file}.", rows.len(), total_rows);
    Section {
        heading: "First rows of the CSV".into(),
        blocks: vec![Block::Table { header, rows, note }],
    }
}

/// The pictures as figures: (file name, SVG) each, the caption naming the file.
pub(crate) fn pictures_section(pictures: &[(String, String)], what: &str) -> Section {
    let blocks = pictures
        .iter()
        .map(|(name, svg)| Block::Figure {
            svg: svg.clone(),
            caption: format!("{what}: {name}"),
        })
        .collect();
    Section {
        heading: "Pictures".into(),
        blocks,
    }
}

/// A report of one run: its title and summary, the run's rows, the tire and its
/// characteristic numbers on `disc`, the pictures (where there are some) and the CSV's first
/// lines (`head`, of `rows` rows in `file`).
pub(crate) struct RunReport<'a> {
    pub(crate) title: String,
    pub(crate) summary: String,
    pub(crate) run: Vec<(String, String, String)>,
    pub(crate) tire: &'a Tire,
    pub(crate) disc: &'a Discretization,
    pub(crate) pictures: &'a [(String, String)],
    pub(crate) what: &'a str,
    pub(crate) head: &'a [String],
    pub(crate) rows: usize,
    pub(crate) file: String,
}

impl RunReport<'_> {
    /// The self-contained HTML.
    pub(crate) fn html(self) -> Result<String> {
        let mut sections = vec![
            run_section(self.run),
            tire_section(self.tire),
            characteristics_section(self.tire, self.disc)?.0,
        ];
        if !self.pictures.is_empty() {
            sections.push(pictures_section(self.pictures, self.what));
        }
        sections.push(csv_section(self.head, self.rows, &self.file));
        Ok(bristle::render::report::Report {
            title: self.title,
            summary: self.summary,
            sections,
        }
        .to_html())
    }
}

/// The first rows of a run's report: the version, then `rows` as (name, value, unit).
pub(crate) fn version_row() -> (String, String, String) {
    row("bristle", env!("CARGO_PKG_VERSION").to_string(), "")
}

/// A (name, value, unit) row of a report.
pub(crate) fn value_row(name: &str, value: String, unit: &str) -> (String, String, String) {
    row(name, value, unit)
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(37799.999915988956, 6), "37800");
        assert_eq!(sig(0.26666666666666666, 4), "0.2667");
        assert_eq!(sig(-3780.000007, 6), "-3780");
        assert_eq!(sig(1.2e-7, 3), "1.2e-7");
        assert_eq!(sig(2.5e11, 3), "2.5e11");
        assert_eq!(sig(0.0, 3), "0");
    }
}
