//! Parquet output of the action surface (`surface --out FILE.parquet`): the CSV's columns,
//! typed (DOUBLE; `trail`, `err_est` and `err_est_mz` OPTIONAL, null where the CSV cell is
//! empty), one row group per chunk of the run as it finishes, Snappy-compressed, the sidecar's
//! metadata as the file's key-value metadata (key `bristle`, the sidecar's JSON). Behind the
//! default Cargo feature `parquet`.

use crate::error::{Error, Result};
use crate::schema::Column;
use crate::slip::Slip;
use crate::steady::SteadyResult;
use crate::surface::{row_values, Inputs};
use parquet::basic::Compression;
use parquet::data_type::DoubleType;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use std::io::Write;
use std::sync::Arc;

fn perr(e: parquet::errors::ParquetError) -> Error {
    Error::Output(format!("writing Parquet: {e}"))
}

/// A Parquet file of surface rows, written a row group at a time.
pub struct SurfaceParquet<W: Write + Send> {
    writer: SerializedFileWriter<W>,
    optional: Vec<bool>,
}

impl<W: Write + Send> SurfaceParquet<W> {
    /// Starts the file with the columns `columns` ([`crate::surface::Grid::columns`]):
    /// OPTIONAL where a row may leave the column empty, else REQUIRED.
    pub fn new(out: W, columns: &[Column]) -> Result<SurfaceParquet<W>> {
        let optional: Vec<bool> = columns.iter().map(|c| c.nullable).collect();
        let mut schema = String::from("message bristle_surface {\n");
        for c in columns {
            let rep = if c.nullable { "OPTIONAL" } else { "REQUIRED" };
            schema.push_str(&format!("  {rep} DOUBLE {};\n", c.name));
        }
        schema.push('}');
        let schema = Arc::new(parquet::schema::parser::parse_message_type(&schema).map_err(perr)?);
        let props = Arc::new(
            WriterProperties::builder()
                .set_compression(Compression::SNAPPY)
                .set_created_by(format!("bristle {}", env!("CARGO_PKG_VERSION")))
                .build(),
        );
        Ok(SurfaceParquet {
            writer: SerializedFileWriter::new(out, schema, props).map_err(perr)?,
            optional,
        })
    }

    /// Writes the rows of one chunk as a row group.
    pub fn write_chunk(&mut self, pts: &[(Slip, Inputs)], res: &[SteadyResult]) -> Result<()> {
        let rows: Vec<Vec<Option<f64>>> = pts
            .iter()
            .zip(res)
            .map(|((s, i), r)| row_values(s, i, r))
            .collect();
        let mut rg = self.writer.next_row_group().map_err(perr)?;
        let mut c = 0;
        while let Some(mut col) = rg.next_column().map_err(perr)? {
            let cells = rows.iter().map(|r| r.get(c).copied().flatten());
            let w = col.typed::<DoubleType>();
            if self.optional.get(c).copied().unwrap_or(false) {
                let def: Vec<i16> = rows
                    .iter()
                    .map(|r| i16::from(r.get(c).copied().flatten().is_some()))
                    .collect();
                let vals: Vec<f64> = cells.flatten().collect();
                w.write_batch(&vals, Some(&def), None).map_err(perr)?;
            } else {
                let vals: Vec<f64> = cells.map(|v| v.unwrap_or(f64::NAN)).collect();
                w.write_batch(&vals, None, None).map_err(perr)?;
            }
            col.close().map_err(perr)?;
            c += 1;
        }
        rg.close().map_err(perr)?;
        Ok(())
    }

    /// Ends the file with the key-value metadata `meta` (key, value).
    pub fn finish(mut self, meta: &[(&str, String)]) -> Result<()> {
        for (k, v) in meta {
            self.writer
                .append_key_value_metadata(KeyValue::new((*k).to_string(), v.clone()));
        }
        self.writer.close().map_err(perr)?;
        Ok(())
    }
}
