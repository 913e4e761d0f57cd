//! The columns of a result table, defined once per result kind (the steady row
//! [`crate::steady::STEADY_COLUMNS`], the transient trace row
//! [`crate::transient::TRACE_COLUMNS`], the general-transient row
//! [`crate::transient::general::GENERAL_COLUMNS`]) and read by every writer: the CSV
//! header and its cells, Parquet's schema, JSON keys, the Python dicts.

use crate::number::write_num;
use std::io::Write;

/// One column: its name (the CSV header's, the JSON key, the Python dict key), its unit
/// (SI; "1" for a dimensionless number), whether it may be empty (null), and what it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// The name.
    pub name: &'static str,
    /// The unit.
    pub unit: &'static str,
    /// Whether a row may leave it empty (an empty CSV cell, a Parquet null, JSON null).
    pub nullable: bool,
    /// What the column holds, with the chapter's equation.
    pub about: &'static str,
}

impl Column {
    /// A column every row fills.
    pub const fn new(name: &'static str, unit: &'static str, about: &'static str) -> Column {
        Column {
            name,
            unit,
            nullable: false,
            about,
        }
    }

    /// A column a row may leave empty.
    pub const fn nullable(name: &'static str, unit: &'static str, about: &'static str) -> Column {
        Column {
            name,
            unit,
            nullable: true,
            about,
        }
    }
}

/// The CSV header of `columns`: their names, comma separated.
pub fn header(columns: &[Column]) -> String {
    let names: Vec<&str> = columns.iter().map(|c| c.name).collect();
    names.join(",")
}

/// Writes the cells of a row, comma separated, without the line end: each value in
/// [`crate::number::Num`]'s form, `None` as an empty cell. `first`: whether the row begins
/// here (no comma before the first cell).
pub fn write_cells(
    w: &mut dyn Write,
    values: impl IntoIterator<Item = Option<f64>>,
    first: bool,
) -> std::io::Result<()> {
    for (k, v) in values.into_iter().enumerate() {
        if k > 0 || !first {
            w.write_all(b",")?;
        }
        if let Some(v) = v {
            write_num(w, v)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_written_as_the_csv_writes_them() {
        let mut b = Vec::new();
        write_cells(&mut b, [Some(1.5), None, Some(-0.0)], true).unwrap();
        write_cells(&mut b, [Some(1e-300)], false).unwrap();
        assert_eq!(String::from_utf8(b).unwrap(), "1.5,,0,1e-300");
        let cols = [Column::new("a", "m", ""), Column::nullable("b", "N", "")];
        assert_eq!(header(&cols), "a,b");
    }
}
