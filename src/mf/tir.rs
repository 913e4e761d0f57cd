//! The `.tir` property file (the TNO / MSC ADAMS "TeimOrbit" format): `[SECTION]` headers,
//! `KEY = value $comment` lines, `$` and `!` comment lines, quoted strings and the [SHAPE]
//! table. The writer writes every key of the version's template ([`super::KEYS`]) with a
//! value; the reader takes any MF 5.2 (`FITTYP = 6`) or MF 6.1 (`FITTYP = 61`) file.

use super::{Coefficients, Version, K, KEYS};
use crate::error::{Error, Result};

/// A property file read: its coefficients (the neutral value where a key is absent), the
/// keys it lacked and the ones bristle does not know.
#[derive(Debug, Clone, PartialEq)]
pub struct TirFile {
    /// The coefficients, every key set.
    pub coefficients: Coefficients,
    /// Keys of the version's template the file does not have (their neutral values are used).
    pub missing: Vec<&'static str>,
    /// `KEY = value` lines whose key bristle does not know (not used by the evaluator).
    pub unknown: Vec<String>,
    /// The string values (`FILE_TYPE`, `PROPERTY_FILE_FORMAT`, `TYRESIDE`, units …).
    pub strings: Vec<(String, String)>,
}

fn syntax(origin: &str, line: usize, message: String) -> Error {
    Error::Tir {
        origin: origin.to_string(),
        line,
        message,
    }
}

/// The value text of a `KEY = value $comment` line: up to a `$` outside quotes.
fn value_part(rest: &str) -> &str {
    let mut quoted = false;
    for (i, ch) in rest.char_indices() {
        match ch {
            '\'' => quoted = !quoted,
            '$' if !quoted => return rest[..i].trim(),
            _ => {}
        }
    }
    rest.trim()
}

/// The version of a file without `FITTYP` from its `PROPERTY_FILE_FORMAT`: 'PAC2002' (the
/// Adams/Car MF 5.2 files, e.g. Project Chrono's published samples) is MF 5.2 (FITTYP 6);
/// another format, or none, is refused naming it.
fn fittyp_from_format(strings: &[(String, String)], origin: &str) -> Result<f64> {
    let format = strings
        .iter()
        .rev()
        .find(|(k, _)| k == "PROPERTY_FILE_FORMAT")
        .map(|(_, v)| v.trim());
    match format {
        Some(f) if f.eq_ignore_ascii_case("PAC2002") => Ok(6.0),
        Some(f) => Err(syntax(
            origin,
            0,
            format!(
                "no `FITTYP` in [MODEL], and PROPERTY_FILE_FORMAT = '{f}' does not say the \
                 version: bristle reads FITTYP 6 (MF 5.2) and 61 (MF 6.1) files, and \
                 PROPERTY_FILE_FORMAT = 'PAC2002' (MF 5.2) without FITTYP"
            ),
        )),
        None => Err(syntax(origin, 0, "no `FITTYP` in [MODEL]".into())),
    }
}

/// The sections whose keys the force and moment equations read: a file without one of
/// them, or that ends inside one of them with its keys missing, is refused (its neutral
/// values would give forces that look plausible and are wrong).
const REQUIRED_SECTIONS: [&str; 5] = [
    "DIMENSION",
    "VERTICAL",
    "LONGITUDINAL_COEFFICIENTS",
    "LATERAL_COEFFICIENTS",
    "ALIGNING_COEFFICIENTS",
];

/// The `[UNITS]` a property file may state: SI, the only units bristle reads (its
/// coefficients are used as they stand; a file in mm or degrees would give wrong forces
/// without a word): (key, the names of the SI unit).
const SI_UNITS: [(&str, &[&str]); 5] = [
    ("LENGTH", &["meter", "metre", "m"]),
    ("FORCE", &["newton", "n"]),
    ("ANGLE", &["radians", "radian", "rad"]),
    ("MASS", &["kg", "kilogram"]),
    ("TIME", &["second", "sec", "s"]),
];

/// Refuses a `[UNITS]` entry that is not SI (see [`SI_UNITS`]).
fn check_unit(key: &str, unit: &str, origin: &str, line: usize) -> Result<()> {
    if let Some((_, si)) = SI_UNITS.iter().find(|(k, _)| *k == key) {
        let u = unit.trim().to_ascii_lowercase();
        if !si.contains(&u.as_str()) {
            return Err(syntax(
                origin,
                line,
                format!(
                    "[UNITS] {key} = '{}': bristle reads SI property files ({key} in {}); \
                     convert the file's coefficients to SI (the keys' dimensions differ, so no \
                     single factor does it)",
                    crate::error::clip(unit),
                    si[0]
                ),
            ));
        }
    }
    Ok(())
}

/// Reads a property file's text; `origin` names it in messages. Line ends LF or CRLF.
pub fn parse(text: &str, origin: &str) -> Result<TirFile> {
    let mut section = String::new();
    let mut numbers: Vec<(K, f64)> = Vec::new();
    let mut unknown = Vec::new();
    let mut strings = Vec::new();
    // Where each key was given (its line), to refuse one given twice; the sections seen.
    let mut given: std::collections::HashMap<(String, String), usize> = Default::default();
    let mut sections: Vec<String> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        if let Some(c) = raw
            .chars()
            .find(|c| c.is_control() && *c != '\t' && *c != '\r')
        {
            return Err(syntax(
                origin,
                line_no,
                format!("a control character ({:?}) in the line", c),
            ));
        }
        let line = raw.trim();
        if line.is_empty() || line.starts_with('$') || line.starts_with('!') {
            continue;
        }
        if let Some(name) = line.strip_prefix('[') {
            let Some(name) = name.split(']').next().filter(|_| name.contains(']')) else {
                return Err(syntax(
                    origin,
                    line_no,
                    format!("section header `{line}` has no `]`"),
                ));
            };
            section = name.trim().to_ascii_uppercase();
            sections.push(section.clone());
            continue;
        }
        let Some((key, rest)) = line.split_once('=') else {
            // Table rows ([SHAPE], load-deflection tables): not used by the force equations.
            if section == "SHAPE" || !section.ends_with("COEFFICIENTS") {
                continue;
            }
            return Err(syntax(
                origin,
                line_no,
                format!("`{line}` in [{section}] is not `KEY = value`"),
            ));
        };
        let key = key.trim().to_ascii_uppercase();
        let value = value_part(rest);
        if value.is_empty() {
            return Err(syntax(origin, line_no, format!("`{key}` has no value")));
        }
        // Numeric keys are one set whatever their section; strings (and the header's
        // entries) are per section ([UNITS] MASS = 'kg' beside [INERTIA] MASS = 9.3).
        let scope = if value.starts_with('\'') || section == "MDI_HEADER" {
            section.clone()
        } else {
            String::new()
        };
        if let Some(first) = given.insert((scope, key.clone()), line_no) {
            return Err(syntax(
                origin,
                line_no,
                format!("`{key}` is given twice: lines {first} and {line_no}"),
            ));
        }
        if let Some(s) = value.strip_prefix('\'') {
            let Some(s) = s.strip_suffix('\'') else {
                return Err(syntax(
                    origin,
                    line_no,
                    format!("`{key}`: its quoted string has no closing quote"),
                ));
            };
            if section == "UNITS" {
                check_unit(&key, s, origin, line_no)?;
            }
            strings.push((key, s.to_string()));
            continue;
        }
        if section == "MDI_HEADER" {
            // FILE_VERSION: the file format's, not the tyre's.
            strings.push((key, value.to_string()));
            continue;
        }
        let v: f64 = value.replace(['D', 'd'], "e").parse().map_err(|_| {
            syntax(
                origin,
                line_no,
                format!("`{key}` = `{value}` is not a number (nor a quoted string)"),
            )
        })?;
        if !v.is_finite() {
            return Err(syntax(
                origin,
                line_no,
                format!("`{key}` = {value} is not finite"),
            ));
        }
        match K::from_name(&key) {
            Some(k) => numbers.push((k, v)),
            None => unknown.push(key),
        }
    }
    let (coefficients, seen) = coefficients_of(origin, numbers, &strings)?;
    let version = coefficients.version;
    let missing = missing_keys(origin, &sections, &seen, version)?;
    Ok(TirFile {
        coefficients,
        missing,
        unknown,
        strings,
    })
}

/// The coefficients of a file's numbers (its version from FITTYP or the PAC2002 format; the
/// keys it must have and their ranges checked), and which keys it gave.
fn coefficients_of(
    origin: &str,
    numbers: Vec<(K, f64)>,
    strings: &[(String, String)],
) -> Result<(Coefficients, Vec<bool>)> {
    let fittyp = match numbers.iter().rev().find(|(k, _)| *k == K::FITTYP) {
        Some(&(_, f)) => f,
        None => fittyp_from_format(strings, origin)?,
    };
    let version = Version::from_fittyp(fittyp).ok_or_else(|| {
        syntax(
            origin,
            0,
            format!(
                "FITTYP = {fittyp}: bristle evaluates 6 (MF 5.2) and 61 (MF 6.1) property files"
            ),
        )
    })?;
    let mut coefficients = Coefficients::neutral(version);
    let mut seen = vec![false; KEYS.len()];
    // FITTYP said by PROPERTY_FILE_FORMAT is not missing.
    coefficients.set(K::FITTYP, fittyp);
    seen[K::FITTYP as usize] = true;
    for (k, v) in numbers {
        coefficients.set(k, v);
        seen[k as usize] = true;
    }
    for required in [K::FNOMIN, K::UNLOADED_RADIUS] {
        if !seen[required as usize] {
            return Err(syntax(
                origin,
                0,
                format!(
                    "`{}` is missing: the Magic Formula needs it",
                    required.def().name
                ),
            ));
        }
    }
    for (k, allowed) in [
        (K::FNOMIN, "> 0 N"),
        (K::UNLOADED_RADIUS, "> 0 m"),
        (K::LFZO, "> 0"),
    ] {
        if coefficients.get(k) <= 0.0 {
            return Err(syntax(
                origin,
                0,
                format!(
                    "`{}` = {}: allowed {allowed}",
                    k.def().name,
                    coefficients.get(k)
                ),
            ));
        }
    }
    Ok((coefficients, seen))
}

/// The template's keys a file lacks, after refusing a file without a force section or cut
/// inside one ([`REQUIRED_SECTIONS`]): `sections` in the file's order, `seen` by key.
fn missing_keys(
    origin: &str,
    sections: &[String],
    seen: &[bool],
    version: Version,
) -> Result<Vec<&'static str>> {
    let absent: Vec<&str> = REQUIRED_SECTIONS
        .iter()
        .copied()
        .filter(|r| !sections.iter().any(|s| s == r))
        .collect();
    if !absent.is_empty() {
        return Err(syntax(
            origin,
            0,
            format!(
                "no [{}] section: the Magic Formula's forces need it (a file cut short, or its \
                 section headers lost?)",
                absent.join("], [")
            ),
        ));
    }
    let missing: Vec<&'static super::KeyDef> = KEYS
        .iter()
        .zip(seen)
        .filter(|(d, s)| !**s && version.has(d))
        .map(|(d, _)| d)
        .collect();
    // A file that ends inside a required section with keys of it missing was cut there.
    if let Some(last) = sections
        .last()
        .filter(|l| REQUIRED_SECTIONS.contains(&l.as_str()))
    {
        let cut: Vec<&str> = missing
            .iter()
            .filter(|d| d.section == last)
            .map(|d| d.name)
            .collect();
        if !cut.is_empty() {
            return Err(syntax(
                origin,
                0,
                format!(
                    "the file ends inside [{last}] without {} of its keys ({}…): cut short?",
                    cut.len(),
                    cut[..cut.len().min(5)].join(", ")
                ),
            ));
        }
    }
    Ok(missing.iter().map(|d| d.name).collect())
}

/// Reads a property file.
pub fn read(path: &std::path::Path) -> Result<TirFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, &path.display().to_string())
}

/// A number as a `.tir` value: the shortest text that reads back to the same f64.
pub fn format_value(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// What the file says about where its numbers come from, in `!`-comment lines above
/// [MDI_HEADER] and per key (a key's comment: its meaning, plus the note if any). The
/// header's lines start with `!`, not `$`: published readers (MFPy, TyreDyn) skip `!` lines
/// but take a `$` line holding `=` for a key, and fail on it before the first section.
pub struct TirText<'a> {
    /// Header comment lines (without the leading `! `).
    pub header: &'a [String],
    /// Per-key notes appended to the key's comment (e.g. "fitted", "from the brush model").
    pub notes: &'a [(K, String)],
}

/// One `KEY = 'string' $comment` line.
fn string_line(out: &mut String, k: &str, s: &str, doc: &str) {
    use std::fmt::Write;
    let value = format!("'{s}'");
    let _ = writeln!(out, "{k:<25}= {value:<25} ${doc}");
}

/// The string keys of [MODEL]. 5.2: Project Chrono's reader refuses another format than
/// 'PAC2002' or 'MF_05', and combines the slips by a friction ellipse unless FE_METHOD = 'NO'
/// tells it to use the file's combined-slip coefficients. 6.1 has no PROPERTY_FILE_FORMAT:
/// TyreDyn takes no string in [MODEL] but TYRESIDE and FITTYP, and FITTYP says the version.
fn model_strings(out: &mut String, v: Version) {
    if v == Version::V52 {
        string_line(
            out,
            "PROPERTY_FILE_FORMAT",
            "PAC2002",
            "Tyre model selection",
        );
    }
    string_line(
        out,
        "TYRESIDE",
        "LEFT",
        "Position of tyre during measurements",
    );
    if v == Version::V52 {
        string_line(
            out,
            "FE_METHOD",
            "NO",
            "Friction ellipse off: combined slip from the R coefficients",
        );
    }
}

/// The complete property file of `c`: every section and key of the version's template, with
/// CRLF line ends.
pub fn write(c: &Coefficients, text: &TirText<'_>) -> String {
    use std::fmt::Write;
    let v = c.version;
    let mut out = String::new();
    for h in text.header {
        let _ = writeln!(out, "! {h}");
    }
    let rule = |out: &mut String, name: &str| {
        let _ = writeln!(out, "${:-<70}{name}", "");
    };
    let string = string_line;
    let _ = writeln!(out, "[MDI_HEADER]");
    string(&mut out, "FILE_TYPE", "tir", "Property file type");
    let _ = writeln!(
        out,
        "{:<25}= {:<25} $Property file version",
        "FILE_VERSION", "3.0"
    );
    string(&mut out, "FILE_FORMAT", "ASCII", "File format");
    rule(&mut out, "units");
    let _ = writeln!(out, "[UNITS]");
    for (k, s) in [
        ("LENGTH", "meter"),
        ("FORCE", "newton"),
        ("ANGLE", "radians"),
        ("MASS", "kg"),
        ("TIME", "second"),
    ] {
        string(&mut out, k, s, "SI");
    }
    let mut section = "";
    for (i, d) in KEYS.iter().enumerate() {
        if !v.has(d) {
            continue;
        }
        if d.section != section {
            section = d.section;
            rule(&mut out, &section.to_ascii_lowercase());
            let _ = writeln!(out, "[{section}]");
            if section == "MODEL" {
                model_strings(&mut out, v);
            }
        }
        let k = super::ALL_KEYS[i];
        let value = if matches!(
            k,
            K::FITTYP | K::USE_MODE | K::ELLIPS_NWIDTH | K::ELLIPS_NLENGTH
        ) {
            format!("{}", c.get(k) as i64)
        } else {
            format_value(c.get(k))
        };
        let note = text
            .notes
            .iter()
            .find(|(n, _)| *n == k)
            .map(|(_, s)| format!(" ({s})"))
            .unwrap_or_default();
        let _ = writeln!(out, "{:<25}= {value:<25} ${}{note}", d.name, d.doc);
        if k == K::RIM_WIDTH {
            rule(&mut out, "shape");
            let _ = writeln!(out, "[SHAPE]\n{{radial width}}");
            for row in ["1.0 0.0", "1.0 0.4", "1.0 0.9", "0.9 1.0"] {
                let _ = writeln!(out, " {row}");
            }
        }
    }
    // CRLF, as the published files are: readers that strip each line (MFPy, TyreDyn,
    // Chrono's) read it as LF, and a reader written for CRLF that drops one character of
    // line end (MATLAB MF readers) keeps the `]` of every section header.
    out.replace('\n', "\r\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `text` with the force sections ([`REQUIRED_SECTIONS`]) completed: every key of the
    /// version's template the text does not give, at its neutral value, in a section of its
    /// own after the text (small test files are then whole, not cut short).
    fn complete(text: &str, v: Version) -> String {
        let has = |name: &str| {
            text.lines()
                .any(|l| l.split('=').next().is_some_and(|k| k.trim() == name))
        };
        let mut out = text.trim_end().to_string();
        out.push('\n');
        for sec in REQUIRED_SECTIONS {
            out.push_str(&format!("[{sec}]\n"));
            for d in KEYS
                .iter()
                .filter(|d| d.section == sec && v.has(d) && !has(d.name))
            {
                out.push_str(&format!("{} = {}\n", d.name, d.neutral));
            }
        }
        out
    }

    #[test]
    fn written_files_read_back_equal() {
        for v in [Version::V52, Version::V61] {
            let mut c = Coefficients::neutral(v);
            c.set(K::PCX1, 1.234567890123);
            c.set(K::PKY1, -12.5e-9);
            c.set(K::QDZ1, 1.0 / 3.0);
            let text = write(
                &c,
                &TirText {
                    header: &["synthetic".into()],
                    notes: &[(K::PCX1, "fitted".into())],
                },
            );
            let back = parse(&text, "test").unwrap();
            assert_eq!(back.coefficients, c, "{v:?}");
            assert!(back.missing.is_empty(), "{:?}", back.missing);
            assert!(back.unknown.is_empty(), "{:?}", back.unknown);
        }
    }

    /// CRLF line ends read as LF ones; a file without FITTYP is MF 5.2 when its
    /// PROPERTY_FILE_FORMAT is 'PAC2002' (Project Chrono's samples), and refused naming
    /// its format otherwise.
    #[test]
    fn line_ends_and_the_pac2002_format() {
        let c = Coefficients::neutral(Version::V61);
        let lf = write(
            &c,
            &TirText {
                header: &["a = 1, b = 2".into()],
                notes: &[],
            },
        );
        let crlf = lf.replace('\n', "\r\n");
        assert_eq!(
            parse(&crlf, "crlf").unwrap().coefficients,
            parse(&lf, "lf").unwrap().coefficients
        );
        let pac = &complete(
            "[MODEL]\nPROPERTY_FILE_FORMAT = 'PAC2002'\nUSE_MODE = 4\n[DIMENSION]\n\
             UNLOADED_RADIUS = 0.3\n[VERTICAL]\nFNOMIN = 4000\n",
            Version::V52,
        );
        let f = parse(pac, "pac").unwrap();
        assert_eq!(f.coefficients.version, Version::V52);
        assert_eq!(f.coefficients.get(K::FITTYP), 6.0);
        assert!(!f.missing.contains(&"FITTYP"), "{:?}", f.missing);
        let e = parse(&pac.replace("PAC2002", "MF_61"), "t").unwrap_err();
        assert!(e.to_string().contains("'MF_61'"), "{e}");
        let e = parse(&pac.replace("PROPERTY_FILE_FORMAT = 'PAC2002'\n", ""), "t").unwrap_err();
        assert!(e.to_string().contains("no `FITTYP`"), "{e}");
    }

    /// The habits of published Adams/Car PAC2002 files, written here as a small file of our
    /// own: CRLF, `!` info lines, no FITTYP, a tab before a comment, `1e+006`, a
    /// [TIRE_CONDITIONS] section, string keys outside [MODEL], keys bristle does not
    /// evaluate (listed as unknown, not refused).
    #[test]
    fn pac2002_habits_read() {
        let text = [
            "$-----------------------------------------------------info",
            "! a tire gained from an example file by scaling",
            "[UNITS]",
            "LENGTH                     = 'meter'",
            "PRESSURE                   = 'pascal'",
            "[MODEL]",
            "PROPERTY_FILE_FORMAT       = 'PAC2002'            $Tire property type",
            "USE_MODE                   = 4                    $Tyre use switch (IUSED)",
            "BELT_DYNAMICS              = 'NO'                 $belt dynamics",
            "[TIRE_CONDITIONS]",
            "IP                         = 800000               $Inflation Pressure",
            "[DIMENSION]",
            "UNLOADED_RADIUS            = 0.4699               $Free tyre radius (0.548)",
            "[VERTICAL]",
            "VERTICAL_STIFFNESS         = 1e+006           \t  $Tyre vertical stiffness",
            "FNOMIN                     = 35000                $Nominal wheel load",
            "[LONGITUDINAL_COEFFICIENTS]",
            "PCX1                       = 1.7204               $Shape factor Cfx",
            "PTX4                       = 0.1                  $Low speed damping",
        ]
        .join("\r\n");
        let f = parse(&complete(&text, Version::V52), "pac").unwrap();
        let c = &f.coefficients;
        assert_eq!(c.version, Version::V52);
        assert_eq!(c.get(K::VERTICAL_STIFFNESS), 1e6);
        assert_eq!(c.get(K::FNOMIN), 35000.0);
        assert_eq!(c.get(K::PCX1), 1.7204);
        assert_eq!(c.get(K::IP), 800000.0);
        assert!(f.unknown.iter().any(|u| u == "PTX4"), "{:?}", f.unknown);
        assert!(!f.missing.contains(&"FITTYP"));
    }

    #[test]
    fn bad_files_are_refused_with_the_line() {
        let good = &complete(
            "[MODEL]\nFITTYP = 6\n[DIMENSION]\nUNLOADED_RADIUS = 0.3\n[VERTICAL]\nFNOMIN = 4000\n",
            Version::V52,
        );
        assert!(parse(good, "t").is_ok());
        let e = parse(&good.replace("FNOMIN = 4000", "FNOMIN ="), "t").unwrap_err();
        assert!(
            e.to_string().contains("line 6") && e.to_string().contains("FNOMIN"),
            "{e}"
        );
        let e = parse(&good.replace("= 6", "= 62"), "t").unwrap_err();
        assert!(e.to_string().contains("FITTYP"), "{e}");
        let e = parse(&good.replace("FNOMIN = 4000", "FNOMIN = abc"), "t").unwrap_err();
        assert!(e.to_string().contains("not a number"), "{e}");
        let e = parse(&good.replace("FNOMIN = 4000", "QSX1 = 0"), "t").unwrap_err();
        assert!(e.to_string().contains("FNOMIN"), "{e}");
        // Never a guess: a key given twice (both lines named), a non-SI unit, a section
        // lost, a file cut inside a force section, an unclosed quote, a control character.
        let twice = good.replace("FNOMIN = 4000", "FNOMIN = 4000\nFNOMIN = 4100");
        let e = parse(&twice, "t").unwrap_err().to_string();
        assert!(e.contains("`FNOMIN` is given twice: lines 6 and 7"), "{e}");
        for (unit, key) in [("mm", "LENGTH"), ("degrees", "ANGLE"), ("kN", "FORCE")] {
            let t = format!("[UNITS]\n{key} = '{unit}'\n{good}");
            let e = parse(&t, "t").unwrap_err().to_string();
            assert!(
                e.contains(&format!("{key} = '{unit}'")) && e.contains("SI"),
                "{e}"
            );
        }
        let si = format!("[UNITS]\nLENGTH = 'meter'\nFORCE = 'newton'\nANGLE = 'radians'\n{good}");
        assert!(parse(&si, "t").is_ok());
        let lost = good.replace("[LATERAL_COEFFICIENTS]\n", "");
        let e = parse(&lost, "t").unwrap_err().to_string();
        assert!(e.contains("no [LATERAL_COEFFICIENTS] section"), "{e}");
        let lines: Vec<&str> = good.lines().collect();
        let cut = lines[..lines.len() - 3].join("\n");
        let e = parse(&cut, "t").unwrap_err().to_string();
        assert!(e.contains("ends inside [ALIGNING_COEFFICIENTS]"), "{e}");
        let quote = format!("[UNITS]\nLENGTH = 'meter\n{good}");
        let e = parse(&quote, "t").unwrap_err().to_string();
        assert!(
            e.contains("line 2") && e.contains("no closing quote"),
            "{e}"
        );
        let nul = good.replace("FNOMIN = 4000", "FNO\0MIN = 4000");
        let e = parse(&nul, "t").unwrap_err().to_string();
        assert!(
            e.contains("line 6") && e.contains("control character"),
            "{e}"
        );
    }
}
