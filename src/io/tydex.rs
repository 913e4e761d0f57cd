//! TYDEX measurement files (TYDEX-Format, Release 1.3): the blocks `**HEADER`, `**COMMENTS`,
//! `**CONSTANTS`, `**MEASURCHANNELS`, `**MEASURDATA` and `**END`, each header, constant and
//! channel line in fixed columns — name (10 characters), description (30), unit (10), then
//! the value (a channel's: conversion factor, measurement offset, physical offset) — and the
//! data as one row of numbers per measurement point, a column per channel.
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

/// The columns of a fixed-width line: name, description, unit, value.
fn fixed(name: &str, description: &str, unit: &str, value: &str) -> String {
    format!("{name:<10}{description:<30}{unit:<10}{value}")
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
            let _ = writeln!(out, "{c}");
        }
        out.push_str("**CONSTANTS\n");
        for e in &self.constants {
            let _ = writeln!(out, "{}", fixed(&e.name, &e.description, &e.unit, &e.value));
        }
        out.push_str("**MEASURCHANNELS\n");
        for c in &self.channels {
            let v = format!("{} 0 0", crate::mf::tir::format_value(c.factor));
            let _ = writeln!(out, "{}", fixed(&c.name, &c.description, &c.unit, &v));
        }
        out.push_str("**MEASURDATA\n");
        for row in &self.data {
            let line: Vec<String> = row
                .iter()
                .map(|v| format!("{:>24}", crate::mf::tir::format_value(*v)))
                .collect();
            let _ = writeln!(out, "{}", line.join(" "));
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
        let t = surface_file(
            &Tire::default(),
            vec![
                vec![-0.1, 2.5, 0.0, 3500.0, -1234.5678901234, 1e-9, 12.0],
                vec![0.05, -1.0 / 3.0, 1.0, 3500.0, 987.0, -2.0e5, -0.25],
            ],
        );
        let text = t.write();
        assert_eq!(Tydex::parse(&text, "t").unwrap(), t);
        assert!(Tydex::parse(&text.replace("**END\n", ""), "t").is_err());
        let short = text.replace("                      12\n", "\n");
        assert_ne!(short, text);
        assert!(Tydex::parse(&short, "t").is_err());
    }
}
