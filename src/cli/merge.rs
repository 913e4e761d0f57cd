//! `bristle merge OUT SHARD…`: joins the shards of one action surface (`bristle surface
//! --shard K/N`) into the whole CSV and its sidecar, after checking that they are the same
//! grid, parameters and discretization, complete and disjoint. On the CPU engine the result
//! is byte for byte the one-process run's CSV.

use super::surface::sidecar_path;
use anyhow::{bail, Context, Result};
use bristle::io::output::{fnv1a, io_err, num, OutputSet, FNV1A_OFFSET};
use bristle::surface::Range;
use clap::Args;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// Arguments of `bristle merge`.
#[derive(Args)]
pub(crate) struct MergeArgs {
    /// The merged CSV (its sidecar beside it, `.json`).
    pub(crate) out: PathBuf,
    /// The shard CSVs (`bristle surface --shard K/N --out …`), each with its sidecar, in any
    /// order.
    #[arg(required = true)]
    pub(crate) shards: Vec<PathBuf>,
}

/// What a shard's sidecar says of it.
struct Shard {
    csv: PathBuf,
    meta: serde_json::Value,
    index: usize,
    count: usize,
    rows: std::ops::Range<usize>,
    grid_rows: usize,
}

/// The keys of the sidecar that must be the same in every shard: the surface they are parts of.
const SAME: [&str; 5] = [
    "grid",
    "params",
    "discretization",
    "columns",
    "bristle_version",
];

fn read_shard(csv: &Path) -> Result<Shard> {
    let side = sidecar_path(csv);
    let text = std::fs::read_to_string(&side).with_context(|| {
        format!(
            "shard {}: cannot read its sidecar {} (written beside the CSV by `bristle surface \
             --shard K/N`)",
            csv.display(),
            side.display()
        )
    })?;
    let meta: serde_json::Value = serde_json::from_str(&text).with_context(|| {
        format!(
            "shard {}: its sidecar {} is not JSON",
            csv.display(),
            side.display()
        )
    })?;
    let sh = &meta["shard"];
    let num = |k: &str| -> Result<usize> {
        sh[k].as_u64().map(|v| v as usize).with_context(|| {
            format!(
                "{} is not a shard's sidecar (no shard.{k}; written by `bristle surface --shard K/N`)",
                side.display()
            )
        })
    };
    let (index, count) = (num("index")?, num("count")?);
    let rows = num("first_row")?..num("end_row")?;
    let grid_rows = num("grid_rows")?;
    if !(1..=count).contains(&index)
        || rows != bristle::surface::shard_rows(grid_rows, index, count)
    {
        bail!(
            "shard {}: its sidecar's rows {}..{} are not shard {index}/{count} of {grid_rows} rows",
            csv.display(),
            rows.start,
            rows.end
        );
    }
    Ok(Shard {
        csv: csv.to_path_buf(),
        meta,
        index,
        count,
        rows,
        grid_rows,
    })
}

/// `bristle merge`: reads and checks the shards (one surface, one split, every shard once
/// and whole), then writes the merged CSV and its sidecar.
pub(crate) fn run(a: &MergeArgs) -> Result<()> {
    let mut shards = a
        .shards
        .iter()
        .map(|p| read_shard(p))
        .collect::<Result<Vec<_>>>()?;
    same_surface(&shards)?;
    // The merged sidecar starts from the first shard given.
    let first_meta = shards[0].meta.clone();
    shards.sort_by_key(|s| s.index);
    complete_split(&shards)?;
    // Every shard whole: the header, then exactly its rows.
    let header = first_meta["columns"]
        .as_array()
        .map(|c| {
            c.iter()
                .filter_map(|v| v.as_str())
                .collect::<Vec<_>>()
                .join(",")
        })
        .unwrap_or_default();
    // Checked by streaming (a shard may be larger than memory); copied the same way below.
    let axes = grid_axes(&first_meta["grid"], &header)?;
    let width = header.split(',').count();
    for s in &shards {
        if s.meta["rows"].as_u64() != Some(s.rows.len() as u64) {
            bail!(
                "shard {}: its sidecar's rows ({}) are not its split's {}",
                s.csv.display(),
                s.meta["rows"],
                s.rows.len()
            );
        }
        check_rows(s, &header, &axes, width)?;
    }
    let sides: Vec<PathBuf> = shards.iter().map(|s| sidecar_path(&s.csv)).collect();
    let mut ins: Vec<&Path> = shards.iter().map(|s| s.csv.as_path()).collect();
    ins.extend(sides.iter().map(PathBuf::as_path));
    let mut set = OutputSet::new(&ins);
    let csv = set.file(&a.out)?;
    if !csv.is_regular() {
        bail!("bristle merge writes a file and its sidecar: give OUT as a file, not -");
    }
    let side_out = set.file(&sidecar_path(&a.out))?;
    set.write(&csv, |w| {
        let err = io_err(&a.out);
        writeln!(w, "{header}").map_err(&err)?;
        for s in &shards {
            let mut r =
                std::io::BufReader::new(std::fs::File::open(&s.csv).map_err(io_err(&s.csv))?);
            let mut first = String::new();
            r.read_line(&mut first).map_err(io_err(&s.csv))?;
            std::io::copy(&mut r, w).map_err(&err)?;
        }
        Ok(())
    })?;
    let meta = merged_meta(a, first_meta, &shards);
    set.write_bytes(&side_out, serde_json::to_string_pretty(&meta)?.as_bytes())?;
    set.commit(&[])?;
    eprintln!(
        "bristle: {} of {} rows -> {}, {}",
        super::plural(shards.len(), "shard"),
        shards[0].grid_rows,
        a.out.display(),
        sidecar_path(&a.out).display()
    );
    Ok(())
}

/// The grid's axes as the sidecar gives them (`grid`: one `{from, to, n}` per input column,
/// innermost last: sy or alpha_deg, sx or kappa, phi or gamma_deg, then fz): (the column's
/// index in the header, the axis).
fn grid_axes(grid: &serde_json::Value, header: &str) -> Result<Vec<(usize, Range)>> {
    let cols: Vec<&str> = header.split(',').collect();
    let mut axes = Vec::new();
    let slips: [&[&str]; 3] = [
        &["sy", "alpha_deg"],
        &["sx", "kappa"],
        &["phi", "gamma_deg"],
    ];
    // The slip axes always, the load axis where the grid has one.
    for (names, required) in slips
        .map(|n| (n, true))
        .into_iter()
        .chain([(&["fz"][..], false)])
    {
        let Some((name, r)) = names.iter().find_map(|n| grid.get(*n).map(|r| (*n, r))) else {
            if !required {
                continue;
            }
            bail!(
                "the shards' sidecars give no `{}` axis in their grid",
                names[0]
            );
        };
        let get = |k: &str| r[k].as_f64();
        let (Some(from), Some(to), Some(n)) = (get("from"), get("to"), r["n"].as_u64()) else {
            bail!("the shards' grid axis `{name}` is not {{from, to, n}}");
        };
        let col = cols
            .iter()
            .position(|c| *c == name)
            .with_context(|| format!("the shards' columns have no `{name}` for their grid axis"))?;
        axes.push((
            col,
            Range {
                from,
                to,
                n: n as usize,
            },
        ));
    }
    Ok(axes)
}

/// A shard read once, streamed (a shard may be larger than memory): its header the sidecar's
/// columns; exactly its rows, the last one whole; every row as its grid has it — as many
/// fields as the header, its input columns the grid's values at its row (so that a swapped
/// or edited row is refused), every other field empty or a finite number.
fn check_rows(s: &Shard, header: &str, axes: &[(usize, Range)], width: usize) -> Result<()> {
    let reading = || format!("reading shard {}", s.csv.display());
    let f = std::fs::File::open(&s.csv).with_context(reading)?;
    let mut r = std::io::BufReader::with_capacity(1 << 20, f);
    let mut line = String::new();
    r.read_line(&mut line).with_context(reading)?;
    if line.trim_end_matches('\n') != header {
        bail!(
            "shard {}: its header is not the sidecar's columns ({header})",
            s.csv.display()
        );
    }
    let inputs: Vec<usize> = axes.iter().map(|(c, _)| *c).collect();
    let (mut lines, mut whole) = (0usize, true);
    let mut hash = fnv1a(FNV1A_OFFSET, line.as_bytes());
    loop {
        line.clear();
        if r.read_line(&mut line).with_context(reading)? == 0 {
            break;
        }
        hash = fnv1a(hash, line.as_bytes());
        let Some(text) = line.strip_suffix('\n') else {
            whole = false;
            break;
        };
        lines += 1;
        if lines <= s.rows.len() {
            check_row(s, text, lines, axes, &inputs, width)?;
        }
    }
    if lines != s.rows.len() || !whole {
        bail!(
            "shard {} is incomplete: {lines} of its {} rows",
            s.csv.display(),
            s.rows.len()
        );
    }
    // Every byte as `bristle surface --shard` wrote it (an edited value that is still a
    // finite number, a changed number format).
    let written = s.meta["shard"]["csv_fnv1a64"].as_str();
    if written != Some(format!("{hash:016x}").as_str()) {
        bail!(
            "shard {}: its bytes are not those `bristle surface` wrote (its sidecar's checksum \
             csv_fnv1a64 {}, the file's {hash:016x}): edited after it was written?",
            s.csv.display(),
            bristle::error::clip(written.unwrap_or("missing"))
        );
    }
    Ok(())
}

/// Row `k` (1-based) of shard `s`, its text `line` ([`check_rows`]).
fn check_row(
    s: &Shard,
    line: &str,
    k: usize,
    axes: &[(usize, Range)],
    inputs: &[usize],
    width: usize,
) -> Result<()> {
    let row = s.rows.start + k - 1;
    let at = || format!("shard {} line {} (row {row})", s.csv.display(), k + 1);
    let cells: Vec<&str> = line.split(',').collect();
    if cells.len() != width {
        bail!("{}: {} fields, the header has {width}", at(), cells.len());
    }
    let mut rest = row;
    for (col, axis) in axes {
        let i = rest % axis.n;
        rest /= axis.n;
        let want = num(axis.value(i));
        if cells[*col] != want {
            bail!(
                "{}: its `{}` is {}, the grid's at this row is {want} (rows swapped or edited)",
                at(),
                header_name(s, *col),
                bristle::error::clip(cells[*col])
            );
        }
    }
    for (c, cell) in cells.iter().enumerate() {
        if inputs.contains(&c) || cell.is_empty() {
            continue;
        }
        if !cell.parse::<f64>().is_ok_and(f64::is_finite) {
            bail!(
                "{}: its `{}` is `{}`, not a finite number",
                at(),
                header_name(s, c),
                bristle::error::clip(cell)
            );
        }
    }
    Ok(())
}

/// The name of column `c` in a shard's sidecar.
fn header_name(s: &Shard, c: usize) -> String {
    s.meta["columns"][c].as_str().unwrap_or("?").to_string()
}

/// Every shard is held to the first one given: the same surface, the same split, and this
/// bristle's version (a shard of another version may have other columns or numbers).
fn same_surface(shards: &[Shard]) -> Result<()> {
    let (first_meta, first_csv) = (&shards[0].meta, &shards[0].csv);
    let ours = env!("CARGO_PKG_VERSION");
    for s in shards {
        if s.meta["bristle_version"].as_str() != Some(ours) {
            bail!(
                "shard {} was written by bristle {}, this is {ours}: run the shards and the merge \
                 with one version",
                s.csv.display(),
                s.meta["bristle_version"]
            );
        }
    }
    let (count, grid_rows) = (shards[0].count, shards[0].grid_rows);
    for s in &shards[1..] {
        for key in SAME {
            if s.meta[key] != first_meta[key] {
                bail!(
                    "shard {} is not a part of the same surface as {}: its {key} differs",
                    s.csv.display(),
                    first_csv.display()
                );
            }
        }
        if (s.count, s.grid_rows) != (count, grid_rows) {
            bail!(
                "shard {} is {}/{} of {} rows, {} is one of {count} of {grid_rows}: not the same \
                 split",
                s.csv.display(),
                s.index,
                s.count,
                s.grid_rows,
                first_csv.display()
            );
        }
    }
    Ok(())
}

/// The shards (sorted by index) are each shard of the split once.
fn complete_split(shards: &[Shard]) -> Result<()> {
    let (count, grid_rows) = (shards[0].count, shards[0].grid_rows);
    for w in shards.windows(2) {
        if w[0].index == w[1].index {
            bail!(
                "shard {}/{count} given twice: {} and {} (overlapping rows {}..{})",
                w[0].index,
                w[0].csv.display(),
                w[1].csv.display(),
                w[0].rows.start,
                w[0].rows.end
            );
        }
    }
    let missing: Vec<String> = (1..=count)
        .filter(|k| !shards.iter().any(|s| s.index == *k))
        .map(|k| {
            let r = bristle::surface::shard_rows(grid_rows, k, count);
            format!("{k}/{count} (rows {}..{})", r.start, r.end)
        })
        .collect();
    if !missing.is_empty() {
        bail!("shards missing: {}", missing.join(", "));
    }
    Ok(())
}

/// The merged sidecar: the first shard's given (`meta`), with the whole surface's rows,
/// engines, fallbacks and run time, and where each shard came from (`shards`, in order).
fn merged_meta(a: &MergeArgs, mut meta: serde_json::Value, shards: &[Shard]) -> serde_json::Value {
    let engines: std::collections::BTreeSet<String> = shards
        .iter()
        .filter_map(|s| s.meta["engine"].as_str().map(String::from))
        .collect();
    let sum = |k: &str| -> f64 { shards.iter().filter_map(|s| s.meta[k].as_f64()).sum() };
    let from: Vec<serde_json::Value> = shards
        .iter()
        .map(|s| {
            serde_json::json!({
                "csv": s.csv.display().to_string(),
                "index": s.index,
                "count": s.count,
                "first_row": s.rows.start,
                "end_row": s.rows.end,
                "engine": s.meta["engine"],
                "device": s.meta["device"],
                "run_time_s": s.meta["run_time_s"],
                "accuracy": s.meta["accuracy"],
            })
        })
        .collect();
    if let Some(m) = meta.as_object_mut() {
        m.remove("shard");
        m.remove("points_per_second");
        m.insert(
            "csv".into(),
            serde_json::json!(a.out.file_name().map(|n| n.to_string_lossy().into_owned())),
        );
        m.insert("rows".into(), serde_json::json!(shards[0].grid_rows));
        let engine = if engines.len() == 1 {
            engines.iter().next().cloned().unwrap_or_default()
        } else {
            "mixed".to_string()
        };
        m.insert("engine".into(), serde_json::json!(engine));
        m.insert(
            "cpu_fallback_points".into(),
            serde_json::json!(sum("cpu_fallback_points") as u64),
        );
        m.insert("run_time_s".into(), serde_json::json!(sum("run_time_s")));
        m.insert("merged_from".into(), serde_json::Value::Array(from));
    }
    meta
}
