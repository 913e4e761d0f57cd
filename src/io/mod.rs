//! What bristle writes and reads besides its parameter files: output files that never
//! destroy anything ([`output`]), the action surface as Parquet ([`columnar`], behind the
//! `parquet` feature), TYDEX measurement files ([`tydex`]), numeric tables ([`table`]: the
//! transient's inputs and speeds).

#[cfg(feature = "parquet")]
pub mod columnar;
pub mod output;
pub mod table;
pub mod tydex;
