//! The one reader of every numeric table bristle takes (the command line's `--table`,
//! `--speed-table` and `--history`): a UTF-8 byte-order mark and CRLF line ends accepted,
//! blank lines and `#` comments skipped; a first line with a cell that is not a number is the
//! header (its names trimmed); every other line has the first line's number of cells, each a
//! finite number — else the message names the table, the line and the column.

use crate::error::{Error, Result};
use crate::transient::general::History;
use crate::transient::{Input, TimeMap};

/// A numeric table: its header (if it has one) and its rows, each as wide as the first line.
pub type Numeric = (Option<Vec<String>>, Vec<Vec<f64>>);

fn err(msg: String) -> Error {
    Error::Request(msg)
}

/// Reads the text of a numeric table; `what` (`table`, `history`) and `origin` (its file)
/// name it in messages. Returns the header and the rows.
pub fn numeric(text: &str, what: &str, origin: &str) -> Result<Numeric> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut header: Option<Vec<String>> = None;
    let mut width = None;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let first = width.is_none();
        let width = *width.get_or_insert(cells.len());
        if first && cells.iter().any(|c| c.parse::<f64>().is_err()) {
            header = Some(cells.iter().map(|c| c.to_string()).collect());
            continue;
        }
        if cells.len() != width {
            return Err(err(format!(
                "{what} `{origin}` line {}: {} values, the {} has {width}",
                n + 1,
                cells.len(),
                if header.is_some() {
                    "header"
                } else {
                    "first row"
                }
            )));
        }
        let mut row = Vec::with_capacity(width);
        for (c, cell) in cells.iter().enumerate() {
            match cell.parse::<f64>().ok().filter(|x| x.is_finite()) {
                Some(x) => row.push(x),
                None => {
                    let name = header
                        .as_ref()
                        .map_or_else(|| format!("{}", c + 1), |h| format!("`{}`", h[c]));
                    return Err(err(format!(
                        "{what} `{origin}` line {}, column {name}: `{}` is not a finite number",
                        n + 1,
                        crate::error::clip(cell)
                    )));
                }
            }
        }
        rows.push(row);
    }
    Ok((header, rows))
}

/// The two columns of a `--table` or `--speed-table` ([`numeric`]: exactly two columns, a
/// header line and `#` comments allowed): (abscissa, value).
pub fn pairs(text: &str, origin: &str) -> Result<(Vec<f64>, Vec<f64>)> {
    let (header, rows) = numeric(text, "table", origin)?;
    if let Some(h) = header.as_ref().filter(|h| h.len() != 2) {
        return Err(err(format!(
            "table `{origin}`: {} columns in the header, allowed 2 (the abscissa and the value)",
            h.len()
        )));
    }
    if let Some(r) = rows.first().filter(|r| r.len() != 2) {
        return Err(err(format!(
            "table `{origin}`: {} values a row, allowed 2 (the abscissa and the value)",
            r.len()
        )));
    }
    Ok(rows.into_iter().map(|r| (r[0], r[1])).unzip())
}

/// A `--table` input: (s in m, or t in s mapped through `time`; σ) pairs, σ times `scale`,
/// checked ([`Input::validate`]: s strictly ascending, σ within range).
pub fn table_input(text: &str, origin: &str, scale: f64, time: Option<&TimeMap>) -> Result<Input> {
    let (x, sigma) = pairs(text, origin)?;
    let s = match time {
        Some(m) => x.iter().map(|&t| m.s_of_t(t)).collect(),
        None => x,
    };
    let input = Input::Table {
        s,
        sigma: sigma.iter().map(|v| v * scale).collect(),
    };
    input
        .validate()
        .map_err(|e| err(format!("table `{origin}`: {e}")))?;
    Ok(input)
}

/// A `--speed-table`: (t in s, V_r in m/s) pairs, checked ([`TimeMap::table`]: t strictly
/// ascending, 0 < V_r ≤ 500 m/s); a refusal names the table.
pub fn speed_table(text: &str, origin: &str) -> Result<TimeMap> {
    let (t, v) = pairs(text, origin)?;
    TimeMap::table(&t, &v).map_err(|e| err(format!("speed table `{origin}`: {e}")))
}

/// A `--history` table: `s` (or `t` with `time`) and any of `sx`, `sy`, `phi`, named by the
/// header (each once), each column a checked table input.
pub fn history(text: &str, origin: &str, time: Option<&TimeMap>) -> Result<History> {
    let (header, rows) = numeric(text, "history", origin)?;
    let first = if time.is_some() { "t" } else { "s" };
    let Some(names) = header else {
        return Err(err(format!(
            "history `{origin}`: no header: the first line names the columns ({first} and any \
             of sx, sy, phi)"
        )));
    };
    if names.first().map(String::as_str) != Some(first) {
        return Err(err(format!(
            "history `{origin}`: the first column must be `{first}` (the header names the \
             columns: {first} and any of sx, sy, phi), got `{}`",
            crate::error::clip(&names.join(","))
        )));
    }
    for (i, n) in names.iter().enumerate().skip(1) {
        if !["sx", "sy", "phi"].contains(&n.as_str()) {
            return Err(err(format!(
                "history `{origin}`: unknown column `{}`: allowed sx, sy, phi",
                crate::error::clip(n)
            )));
        }
        if names[1..i].contains(n) {
            return Err(err(format!("history `{origin}`: column `{n}` given twice")));
        }
    }
    if names.len() < 2 {
        return Err(err(format!(
            "history `{origin}`: no input column (sx, sy, phi)"
        )));
    }
    if rows.is_empty() {
        return Err(err(format!("history `{origin}`: no rows")));
    }
    let cols: Vec<Vec<f64>> = (0..names.len())
        .map(|c| rows.iter().map(|r| r[c]).collect())
        .collect();
    let s: Vec<f64> = match time {
        Some(m) => cols[0].iter().map(|&t| m.s_of_t(t)).collect(),
        None => cols[0].clone(),
    };
    let mut h = History::default();
    for (c, name) in names.iter().enumerate().skip(1) {
        let input = Input::Table {
            s: s.clone(),
            sigma: cols[c].clone(),
        };
        input
            .validate()
            .map_err(|e| err(format!("history `{origin}`, column `{name}`: {e}")))?;
        match name.as_str() {
            "sx" => h.sx = Some(input),
            "sy" => h.sy = Some(input),
            _ => h.phi = Some(input),
        }
    }
    Ok(h)
}
