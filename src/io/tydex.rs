//! TYDEX measurement files (TYDEX-Format, Release 1.3): the blocks `**HEADER`, `**COMMENTS`,
//! `**CONSTANTS`, `**MEASURCHANNELS`, `**MEASURDATA` and `**END`, every line at most 80
//! characters. Header, constant and channel lines keep the fixed columns: name in columns
//! 1–10, description 11–40, unit 41–50, value from 51 (a channel's conversion factor,
//! measurement offset and physical offset in three fields of 10: 51–60, 61–70, 71–80). Each
//! text sits one blank inside its field (description from column 12, unit from 42), so that
//! readers that cut at 11–40/41–50 and those that cut at 12–40/42–49 read the same. The data
//! are one line per measurement point, a field of 11 characters per channel (a blank, then
//! the number right-aligned in 10: at most 77 characters for the 7 channels of a surface),
//! each value the shortest decimal that fits 10 characters (8 significant digits for a force
//! of thousands of newtons, at least 7 from 1e-3 to 1e7 and 5 beyond: far below any rig's
//! resolution).
//!
//! bristle writes its action surfaces this way so that Magic Formula fitting tools take them
//! as measurements: ISO signs and the W-axis system (`LONGSLIP` > 0 driving, bristle's
//! κx = −LONGSLIP; `SLIPANGL` the chapter's α; `INCLANGL` γ from φ = −sin γ (1 − ε_r)/r_r, no
//! yaw rate), angles in degrees, forces in N, the moment in N·m. What TYDEX leaves to the
//! supplier (the header's entries, the constants' names) is kept to what is certain:
//! `RELEASE`, `MEASID`, `SUPPLIER`, and the constant `FNOMIN`.

use crate::error::{Error, Result};
use crate::model::Tire;
use crate::slip::{camber_from_phi, practical_from_sigma, slip_angle, Slip};
use crate::steady::SteadyResult;
use crate::surface::Inputs;

/// One line of `**HEADER` or `**CONSTANTS`: name, description, unit (empty in the header)
/// and value (text in the header, a number among the constants).
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Name, at most 10 characters, no spaces.
    pub name: String,
    /// Description, at most 29 characters (ASCII).
    pub description: String,
    /// Unit, at most 9 characters.
    pub unit: String,
    /// Value as written.
    pub value: String,
}

/// One measurement channel of `**MEASURCHANNELS`.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Name, at most 10 characters (e.g. `FYW`).
    pub name: String,
    /// Description, at most 29 characters.
    pub description: String,
    /// Unit, at most 9 characters.
    pub unit: String,
    /// Conversion factor to the unit (bristle writes 1).
    pub factor: f64,
}

/// A TYDEX file.
#[derive(Debug, Clone, PartialEq)]
pub struct Tydex {
    /// `**HEADER` entries.
    pub header: Vec<Entry>,
    /// `**COMMENTS` lines.
    pub comments: Vec<String>,
    /// `**CONSTANTS` entries.
    pub constants: Vec<Entry>,
    /// `**MEASURCHANNELS`.
    pub channels: Vec<Channel>,
    /// `**MEASURDATA`: one row per point, one value per channel.
    pub data: Vec<Vec<f64>>,
}

/// The columns of a fixed-width line: name (1–10), description (12–39), unit (42–49), value
/// (from 51).
fn fixed(name: &str, description: &str, unit: &str, value: &str) -> String {
    let line = format!("{name:<10} {description:<28}  {unit:<8} {value}");
    line.trim_end().to_string()
}

/// Width of a number's field in `**MEASURDATA` (after its separating blank) and of each of a
/// channel's factor and offsets.
pub const FIELD: usize = 10;

/// The shortest decimal of `v` that fits `width` characters: its round-trip form where that
/// fits, else `v` rounded to the most significant digits that do.
pub fn fit_number(v: f64, width: usize) -> String {
    let s = crate::mf::tir::format_value(v);
    if s.len() <= width {
        return s;
    }
    // The most significant digits that fit, in the fixed or the exponent form.
    for digits in (1..=16).rev() {
        let r: f64 = format!("{:.*e}", digits - 1, v).parse().unwrap_or(v);
        for s in [crate::mf::tir::format_value(r), format!("{r:e}")] {
            if s.len() <= width {
                return s;
            }
        }
    }
    s
}

impl Tydex {
    /// The file's text.
    pub fn write(&self) -> String {
        use std::fmt::Write;
        let mut out = String::from("**HEADER\n");
        for e in &self.header {
            let _ = writeln!(out, "{}", fixed(&e.name, &e.description, "", &e.value));
        }
        out.push_str("**COMMENTS\n");
        for c in &self.comments {
            for l in wrap(c, 80) {
                let _ = writeln!(out, "{l}");
            }
        }
        out.push_str("**CONSTANTS\n");
        for e in &self.constants {
            let _ = writeln!(out, "{}", fixed(&e.name, &e.description, &e.unit, &e.value));
        }
        out.push_str("**MEASURCHANNELS\n");
        for c in &self.channels {
            let v = format!(
                "{:>w$}{:>w$}{:>w$}",
                fit_number(c.factor, FIELD),
                0,
                0,
                w = FIELD
            );
            let _ = writeln!(out, "{}", fixed(&c.name, &c.description, &c.unit, &v));
        }
        out.push_str("**MEASURDATA\n");
        for row in &self.data {
            for v in row {
                let _ = write!(out, " {:>w$}", fit_number(*v, FIELD), w = FIELD);
            }
            out.push('\n');
        }
        out.push_str("**END\n");
        out
    }

    /// Reads a TYDEX file's text; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<Tydex> {
        let bad = |line: usize, message: String| Error::Tydex {
            origin: origin.to_string(),
            line,
            message,
        };
        let mut t = Tydex {
            header: vec![],
            comments: vec![],
            constants: vec![],
            channels: vec![],
            data: vec![],
        };
        let mut block = String::new();
        let mut ended = false;
        // Fixed columns (characters): 0..10 name, 10..40 description, 40..50 unit, 50.. value.
        let cols = |line: &str| -> (String, String, String, String) {
            let ch: Vec<char> = line.chars().collect();
            let part = |a: usize, b: usize| -> String {
                ch.get(a.min(ch.len())..b.min(ch.len()))
                    .map(|s| s.iter().collect::<String>().trim().to_string())
                    .unwrap_or_default()
            };
            (
                part(0, 10),
                part(10, 40),
                part(40, 50),
                part(50, usize::MAX),
            )
        };
        for (i, line) in text.lines().enumerate() {
            let n = i + 1;
            if let Some(b) = line.trim().strip_prefix("**") {
                block = b.trim().to_ascii_uppercase();
                if block == "END" {
                    ended = true;
                    break;
                }
                continue;
            }
            if line.trim().is_empty() && block != "COMMENTS" {
                continue;
            }
            match block.as_str() {
                "HEADER" => {
                    let (name, description, unit, value) = cols(line);
                    // The header's value may start in the unit's columns.
                    let value = format!("{unit} {value}").trim().to_string();
                    t.header.push(Entry {
                        name,
                        description,
                        unit: String::new(),
                        value,
                    });
                }
                "COMMENTS" => t.comments.push(line.to_string()),
                "CONSTANTS" => {
                    let (name, description, unit, value) = cols(line);
                    t.constants.push(Entry {
                        name,
                        description,
                        unit,
                        value,
                    });
                }
                "MEASURCHANNELS" => {
                    let (name, description, unit, value) = cols(line);
                    let factor = value
                        .split_whitespace()
                        .next()
                        .and_then(|v| v.parse::<f64>().ok())
                        .ok_or_else(|| {
                            bad(n, format!("channel `{name}` has no conversion factor"))
                        })?;
                    t.channels.push(Channel {
                        name,
                        description,
                        unit,
                        factor,
                    });
                }
                "MEASURDATA" => {
                    let row: Vec<f64> = line
                        .split_whitespace()
                        .map(|v| v.parse::<f64>())
                        .collect::<std::result::Result<_, _>>()
                        .map_err(|_| bad(n, "a data row that is not all numbers".into()))?;
                    if row.len() != t.channels.len() {
                        return Err(bad(
                            n,
                            format!("{} values for {} channels", row.len(), t.channels.len()),
                        ));
                    }
                    t.data.push(row);
                }
                "" => return Err(bad(n, "text before **HEADER".into())),
                _ => {} // Other blocks (e.g. **MODELPARAMETERS) are kept out.
            }
        }
        if !ended {
            return Err(bad(0, "no **END".into()));
        }
        Ok(t)
    }

    /// The column of channel `name`, if the file has it.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.channels.iter().position(|c| c.name == name)?;
        Some(self.data.iter().map(|r| r[j]).collect())
    }
}

/// `text` in lines of at most `width` characters, broken at blanks (a longer word alone).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("one line at least");
        if last.is_empty() {
            last.push_str(word);
        } else if last.len() + 1 + word.len() <= width {
            last.push(' ');
            last.push_str(word);
        } else {
            lines.push(word.to_string());
        }
    }
    lines
}

/// The channels of a bristle surface: (name, description, unit).
pub const SURFACE_CHANNELS: [(&str, &str, &str); 7] = [
    ("LONGSLIP", "Longitudinal slip", "-"),
    ("SLIPANGL", "Slip angle", "deg"),
    ("INCLANGL", "Inclination angle", "deg"),
    ("FZW", "Vertical force", "N"),
    ("FXW", "Longitudinal force", "N"),
    ("FYW", "Lateral force", "N"),
    ("MZW", "Aligning torque", "Nm"),
];

/// One surface point as a TYDEX row ([`SURFACE_CHANNELS`]): the user's κx, α, γ where given
/// (so that the file carries the grid's values exactly), else converted from σ and φ.
/// Fails where φ has no camber angle (|φ| r_r/(1 − ε_r) > 1) or σx ≤ −1.
pub fn surface_row(
    tire: &Tire,
    slip: &Slip,
    inputs: &Inputs,
    r: &SteadyResult,
) -> Result<Vec<f64>> {
    let kappa = match inputs.kappa {
        Some(k) => k,
        None => practical_from_sigma(slip.sx, slip.sy)?.0,
    };
    let alpha = match inputs.alpha_deg {
        Some(a) => a,
        None => slip_angle(slip.sx, slip.sy)?.to_degrees(),
    };
    let gamma = match inputs.gamma_deg {
        Some(g) => g,
        None => camber_from_phi(slip.phi, tire.eps_r, tire.rr)?.to_degrees(),
    };
    Ok(vec![-kappa, alpha, gamma, r.fz, r.fx, r.fy, r.mz])
}

/// The TYDEX file of a surface's rows ([`surface_row`]).
pub fn surface_file(tire: &Tire, rows: Vec<Vec<f64>>) -> Tydex {
    let entry = |name: &str, description: &str, unit: &str, value: String| Entry {
        name: name.into(),
        description: description.into(),
        unit: unit.into(),
        value,
    };
    Tydex {
        header: vec![
            entry("RELEASE", "Release of TYDEX-Format", "", "1.3".into()),
            entry("MEASID", "Measurement ID", "", "bristle-surface".into()),
            entry(
                "SUPPLIER",
                "Data supplier",
                "",
                "bristle brush model".into(),
            ),
        ],
        comments: vec![
            format!(
                "Synthetic measurement: the brush tire model (bristle {}), not a test rig.",
                env!("CARGO_PKG_VERSION")
            ),
            "ISO signs, W-axis system: LONGSLIP > 0 driving; SLIPANGL > 0 gives FYW < 0.".into(),
            "INCLANGL from the spin slip phi = -sin(gamma)(1 - eps_r)/r_r (no yaw rate).".into(),
            format!(
                "Brush parameters: a = {} m, b = {} m, Fz = {} N, mu0 = {}, mu1 = {}, r_r = {} m.",
                tire.a,
                tire.b,
                tire.fz(),
                tire.mu0,
                tire.mu1(),
                tire.rr
            ),
        ],
        constants: vec![entry(
            "FNOMIN",
            "Nominal wheel load",
            "N",
            crate::mf::tir::format_value(tire.fz()),
        )],
        channels: SURFACE_CHANNELS
            .iter()
            .map(|&(name, description, unit)| Channel {
                name: name.into(),
                description: description.into(),
                unit: unit.into(),
                factor: 1.0,
            })
            .collect(),
        data: rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let rows = vec![
            vec![-0.1, 2.5, 0.0, 3500.0, -1234.5678901234, 1e-9, 12.0],
            vec![0.05, -1.0 / 3.0, 1.0, 3500.0, 987.0, -2.0e5, -0.25],
            vec![
                -1e-12,
                89.5,
                -4.0,
                1.5e7,
                -12345.678901,
                0.0,
                -0.000123456789,
            ],
        ];
        let t = surface_file(&Tire::default(), rows.clone());
        let text = t.write();
        assert!(text.lines().all(|l| l.len() <= 80), "{text}");
        // Read back: the numbers written, each within 10 characters' precision of the
        // value; written again, the same text.
        let back = Tydex::parse(&text, "t").unwrap();
        assert_eq!(back.write(), text);
        assert_eq!((&back.header, &back.channels), (&t.header, &t.channels));
        for (r, w) in back.data.iter().zip(&rows) {
            for (a, b) in r.iter().zip(w) {
                // 7 significant digits at least from 1e-3 to 1e7, 5 beyond.
                let digits = if (1e-3..1e7).contains(&b.abs()) {
                    5e-7
                } else {
                    5e-5
                };
                assert!((a - b).abs() <= digits * b.abs() + 1e-12, "{a} vs {b}");
            }
        }
        assert_eq!(back.data[0][4], -1234.5679);
        assert!(Tydex::parse(&text.replace("**END\n", ""), "t").is_err());
        let short = text.replace("         12\n", "\n");
        assert_ne!(short, text);
        assert!(Tydex::parse(&short, "t").is_err());
    }

    /// The fixed columns: name 1–10, description 12–39, unit 42–49, the value from 51, a
    /// channel's factor and offsets in 51–60, 61–70, 71–80; a reader that cuts at those
    /// widths reads each field alone.
    #[test]
    fn fixed_columns() {
        let t = surface_file(&Tire::default(), vec![vec![0.0; 7]]);
        let text = t.write();
        let block = |name: &str| -> Vec<String> {
            let start = text.find(&format!("**{name}\n")).unwrap() + name.len() + 3;
            let end = start + text[start..].find("**").unwrap();
            text[start..end].lines().map(String::from).collect()
        };
        let cut =
            |l: &str, a: usize, b: usize| l.get(a..b.min(l.len())).unwrap_or("").trim().to_string();
        for l in block("MEASURCHANNELS") {
            assert_eq!(cut(&l, 10, 11), "", "{l}");
            assert_eq!(cut(&l, 39, 41), "", "{l}");
            assert!(
                !cut(&l, 41, 49).is_empty() && cut(&l, 49, 50).is_empty(),
                "{l}"
            );
            for (a, b, want) in [(50, 60, 1.0), (60, 70, 0.0), (70, 80, 0.0)] {
                assert_eq!(cut(&l, a, b).parse::<f64>().unwrap(), want, "{l}");
            }
        }
        let fnomin = &block("CONSTANTS")[0];
        assert_eq!(cut(fnomin, 0, 10), "FNOMIN");
        assert_eq!(cut(fnomin, 11, 40), "Nominal wheel load");
        assert_eq!(cut(fnomin, 41, 49), "N");
        assert_eq!(
            cut(fnomin, 50, 80).parse::<f64>().unwrap(),
            Tire::default().fz()
        );
        let data = &block("MEASURDATA")[0];
        assert_eq!(data.len(), 77);
        for k in 0..7 {
            assert_eq!(cut(data, 11 * k + 1, 11 * (k + 1)), "0", "{data}");
        }
    }

    #[test]
    fn numbers_fit_their_field() {
        for (v, s) in [
            (-1234.5678901234, "-1234.5679"),
            (0.1, "0.1"),
            (-0.123456789012, "-0.1234568"),
            (1.0 / 3.0, "0.33333333"),
            (-1.5e-9, "-1.5e-9"),
            (-1.23456789e-9, "-1.2346e-9"),
            (-0.000123456789, "-1.2346e-4"),
            (123456789012.0, "1.23457e11"),
        ] {
            let f = fit_number(v, FIELD);
            assert_eq!(f, s, "{v}");
            assert!(f.len() <= FIELD);
        }
    }
}
