//! `bristle surface --out FILE.parquet`: read back with the parquet crate's reader, the
//! values equal the CSV's (the CSV prints the shortest decimal that round-trips, so equality
//! is exact), the empty CSV cells are nulls, the sidecar's JSON is the file's key-value
//! metadata, and an interrupted run leaves no file.
#![cfg(feature = "parquet")]

mod common;

use common::cli::{outcome, tmpdir, words};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

fn csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<Option<f64>>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().ok()).collect())
        .collect();
    (head, rows)
}

#[test]
fn parquet_equals_the_csv_with_its_metadata() {
    let d = tmpdir("parquet", "equal");
    // A spin grid in slip angle (alpha_deg column), chunks of 500: several row groups; φ = 0
    // rows have no pneumatic trail at σ = 0 (a null).
    let grid = [
        "surface",
        "--sx",
        "-0.2:0.2:21",
        "--alpha-deg",
        "-8:8:33",
        "--phi",
        "-1:1:3",
        "--engine",
        "cpu",
        "--quiet",
        "--no-plots",
        "--chunk",
        "500",
    ];
    for out in ["s.csv", "s.parquet"] {
        let args = [&grid[..], &["--out", out]].concat();
        let (ok, err) = outcome(&d, &args);
        assert!(ok, "{err}");
    }
    let (head, rows) = csv(&d.join("s.csv"));
    let file = std::fs::File::open(d.join("s.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    let meta = reader.metadata();
    assert_eq!(meta.file_metadata().num_rows() as usize, rows.len());
    assert_eq!(meta.num_row_groups(), rows.len().div_ceil(500));
    let names: Vec<String> = meta
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    assert_eq!(names, head);
    let kv = meta.file_metadata().key_value_metadata().unwrap();
    let side = kv.iter().find(|k| k.key == "bristle").unwrap();
    let j: serde_json::Value = serde_json::from_str(side.value.as_deref().unwrap()).unwrap();
    assert_eq!(j["rows"], rows.len());
    assert_eq!(j["columns"].as_array().unwrap().len(), head.len());
    assert_eq!(j["grid"]["points"], rows.len());
    let sidecar: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s.json")).unwrap()).unwrap();
    assert_eq!(sidecar["grid"], j["grid"]);
    assert_eq!(sidecar["params"], j["params"]);
    let mut n = 0;
    let mut nulls = 0;
    for (row, want) in reader.get_row_iter(None).unwrap().zip(&rows) {
        let row = row.unwrap();
        for ((name, field), w) in row.get_column_iter().zip(want) {
            let got = match field {
                Field::Double(v) => Some(*v),
                Field::Null => None,
                other => panic!("{name}: {other:?}"),
            };
            assert_eq!(got, *w, "{name} in row {n}");
            nulls += usize::from(got.is_none());
        }
        n += 1;
    }
    assert_eq!(n, rows.len());
    assert!(nulls > 0, "no empty cell was tested");
}

#[test]
fn interrupted_parquet_leaves_no_file() {
    let d = tmpdir("parquet", "interrupt");
    assert_eq!(
        common::cli::interrupted_surface(&d, "big.parquet", "INT"),
        Some(130)
    );
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn parquet_refusals() {
    let d = tmpdir("parquet", "refuse");
    let (ok, err) = outcome(
        &d,
        &words("surface --sx 0:0.1:3 --shard 1/2 --out x.parquet --quiet"),
    );
    assert!(!ok && err.contains("--shard writes CSV shards"), "{err}");
    let (ok, err) = outcome(
        &d,
        &[
            "surface", "--sx", "0:0.1:3", "--format", "tsv", "--out", "x.csv", "--quiet",
        ],
    );
    assert!(!ok && err.contains("tsv"), "{err}");
    assert!(std::fs::read_dir(&d).unwrap().next().is_none());
}
