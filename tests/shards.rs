//! Shards of an action surface (`bristle surface --shard K/N`) and `bristle merge`: merging
//! 1…7 shards of a 101 × 99 grid gives the one-process CSV byte for byte; a missing,
//! overlapping or mismatched shard is refused with a message naming it, and nothing is
//! written.

mod common;

use common::cli::{outcome, tmpdir, words};

/// The grid of the issue: 101 σx × 99 σy with a spin (marched lines, not the closed form).
const GRID: [&str; 8] = [
    "surface",
    "--sx",
    "-0.3:0.3:101",
    "--sy",
    "-0.25:0.25:99",
    "--phi",
    "0.5",
    "--quiet",
];

fn surface(dir: &std::path::Path, extra: &[&str]) {
    let args = [&GRID[..], extra, &["--engine", "cpu", "--no-plots"]].concat();
    let (ok, err) = outcome(dir, &args);
    assert!(ok, "{args:?}: {err}");
}

#[test]
fn merged_shards_are_the_one_process_surface() {
    let d = tmpdir("shards", "merge");
    surface(&d, &["--out", "whole.csv"]);
    let whole = std::fs::read(d.join("whole.csv")).unwrap();
    assert_eq!(whole.iter().filter(|&&b| b == b'\n').count(), 1 + 101 * 99);
    for n in 1..=7usize {
        let mut names = Vec::new();
        // Written in reverse order and given to merge shuffled: the order is the sidecars'.
        for k in (1..=n).rev() {
            let name = format!("s{n}_{k}.csv");
            surface(&d, &["--shard", &format!("{k}/{n}"), "--out", &name]);
            let side: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(d.join(format!("s{n}_{k}.json"))).unwrap(),
            )
            .unwrap();
            let r = bristle::surface::shard_rows(101 * 99, k, n);
            assert_eq!(side["shard"]["first_row"], r.start);
            assert_eq!(side["shard"]["end_row"], r.end);
            assert_eq!(side["rows"], r.len());
            names.push(name);
        }
        names.rotate_left(n / 2);
        let out = format!("merged{n}.csv");
        let args: Vec<&str> = ["merge", out.as_str()]
            .into_iter()
            .chain(names.iter().map(String::as_str))
            .collect();
        let (ok, err) = outcome(&d, &args);
        assert!(ok, "{err}");
        let merged = std::fs::read(d.join(&out)).unwrap();
        assert!(merged == whole, "{n} shards: the merged CSV differs");
        let side: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join(format!("merged{n}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(side["rows"], 101 * 99);
        assert!(side.get("shard").is_none());
        assert_eq!(side["merged_from"].as_array().unwrap().len(), n);
    }
}

#[test]
fn bad_shards_are_refused() {
    let d = tmpdir("shards", "refuse");
    for k in 1..=3 {
        surface(
            &d,
            &["--shard", &format!("{k}/3"), "--out", &format!("a{k}.csv")],
        );
    }
    // A shard of another tire, and one of another split.
    std::fs::write(d.join("mu.toml"), "[friction]\nmu0 = 0.9\n").unwrap();
    surface(&d, &words("--shard 2/3 --out other.csv --params mu.toml"));
    surface(&d, &["--shard", "2/4", "--out", "four.csv"]);
    // A shard cut short (its last row gone), with its sidecar.
    let t = std::fs::read_to_string(d.join("a3.csv")).unwrap();
    let cut: String = t
        .lines()
        .take(t.lines().count() - 1)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(d.join("cut.csv"), cut).unwrap();
    std::fs::copy(d.join("a3.json"), d.join("cut.json")).unwrap();
    for (shards, says) in [
        (&["a1.csv", "a3.csv"][..], "shards missing: 2/3"),
        (
            &["a1.csv", "a2.csv", "a2.csv", "a3.csv"][..],
            "shard 2/3 given twice",
        ),
        (
            &["a1.csv", "other.csv", "a3.csv"][..],
            "other.csv is not a part of the same surface",
        ),
        (&["a1.csv", "four.csv", "a3.csv"][..], "four.csv is 2/4"),
        (
            &["a1.csv", "a2.csv", "cut.csv"][..],
            "cut.csv is incomplete",
        ),
        (&["a1.csv", "nothere.csv"][..], "nothere.csv"),
    ] {
        let args: Vec<&str> = ["merge", "m.csv"]
            .into_iter()
            .chain(shards.iter().copied())
            .collect();
        let (ok, err) = outcome(&d, &args);
        assert!(!ok, "{shards:?} merged");
        assert!(err.contains(says), "{shards:?}: {err}");
        assert!(!d.join("m.csv").exists() && !d.join("m.json").exists());
    }
    // Absurd splits and shards with pictures are refused before solving.
    for (extra, says) in [
        (&["--shard", "0/3"][..], "--shard `0/3`"),
        (&["--shard", "4/3"][..], "--shard `4/3`"),
        (&["--shard", "1/99999999"][..], "N <= 9999"),
        (&["--shard", "x"][..], "--shard `x`"),
    ] {
        let args = [&GRID[..], extra, &["--out", "z.csv", "--engine", "cpu"]].concat();
        let (ok, err) = outcome(&d, &args);
        assert!(!ok && err.contains(says), "{extra:?}: {err}");
        assert!(!d.join("z.csv").exists());
    }
    let args = [
        &GRID[..],
        &["--shard", "1/3", "--report", "r.html", "--out", "z.csv"],
    ]
    .concat();
    let (ok, err) = outcome(&d, &args);
    assert!(
        !ok && err.contains("--shard solves part of the grid"),
        "{err}"
    );
    // The merge never overwrites a shard.
    let (ok, err) = outcome(&d, &["merge", "a1.csv", "a1.csv", "a2.csv", "a3.csv"]);
    assert!(!ok, "{err}");
    assert_eq!(
        std::fs::read_to_string(d.join("a1.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 3333
    );
}

/// `merge` verifies what it joins, row by row: two rows swapped, an input edited, an output
/// that is NaN or not a number, an extra field, a sidecar's row count off by one, shards of
/// another bristle version — each refused naming the shard and the line, nothing written.
/// A kappa/alpha grid with loads (other input columns) merges as before.
#[test]
fn tampered_shards_are_refused() {
    let d = tmpdir("shards", "tampered");
    let small = |extra: &[&str]| {
        let args = [
            &[
                "surface",
                "--sx",
                "-0.1:0.1:3",
                "--sy",
                "-0.05:0.05:4",
                "--quiet",
            ][..],
            extra,
            &["--engine", "cpu", "--no-plots"],
        ]
        .concat();
        let (ok, err) = outcome(&d, &args);
        assert!(ok, "{args:?}: {err}");
    };
    small(&["--shard", "1/2", "--out", "a.csv"]);
    small(&["--shard", "2/2", "--out", "b.csv"]);
    let (ok, err) = outcome(&d, &words("merge m.csv a.csv b.csv"));
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(d.join("a.csv")).unwrap();
    let json = std::fs::read_to_string(d.join("a.json")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let edit = |f: &dyn Fn(&mut Vec<String>)| {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        f(&mut l);
        l.join("\n") + "\n"
    };
    let field = |row: usize, col: usize, v: &'static str| {
        move |l: &mut Vec<String>| {
            let mut c: Vec<String> = l[row].split(',').map(String::from).collect();
            c[col] = v.to_string();
            l[row] = c.join(",");
        }
    };
    let cases: Vec<(&str, String, String, &str)> = vec![
        (
            "swapped",
            edit(&|l| l.swap(1, 2)),
            json.clone(),
            "line 2 (row 0)",
        ),
        (
            "edited input",
            edit(&field(2, 0, "0.777")),
            json.clone(),
            "its `sx` is 0.777",
        ),
        (
            "a finite output edited",
            edit(&field(3, 3, "12345")),
            json.clone(),
            "checksum csv_fnv1a64",
        ),
        (
            "a number reformatted",
            edit(&field(2, 0, "-1e-1")),
            json.clone(),
            "its `sx` is -1e-1",
        ),
        (
            "NaN output",
            edit(&field(3, 3, "NaN")),
            json.clone(),
            "its `fx` is `NaN`",
        ),
        (
            "text output",
            edit(&field(3, 4, "abc")),
            json.clone(),
            "its `fy` is `abc`",
        ),
        (
            "extra field",
            edit(&|l| l[2].push_str(",9")),
            json.clone(),
            "15 fields",
        ),
        (
            "rows",
            csv.clone(),
            json.replace("\"rows\": 6", "\"rows\": 7"),
            "sidecar's rows",
        ),
        (
            "version",
            csv.clone(),
            json.replace("\"bristle_version\": \"", "\"bristle_version\": \"9."),
            "written by bristle",
        ),
    ];
    for (what, c, j, needle) in cases {
        assert!(j != json || c != csv, "{what}: nothing tampered");
        std::fs::write(d.join("a.csv"), &c).unwrap();
        std::fs::write(d.join("a.json"), &j).unwrap();
        let (ok, err) = outcome(&d, &words("merge t.csv a.csv b.csv"));
        assert!(!ok, "{what}: merged");
        assert!(err.contains(needle) && err.contains("a."), "{what}: {err}");
        assert!(!d.join("t.csv").exists(), "{what}: wrote t.csv");
    }
    // Other input columns: κ and α with two loads.
    let params = d.join("p.toml");
    let text = common::cli::run_in(&d, &["params", "--load"]).stdout;
    std::fs::write(&params, text).unwrap();
    for k in 1..=2 {
        let args = format!(
            "surface --kappa -0.1:0.1:3 --alpha-deg -2:2:3 --fz 2000:4000:2 --params p.toml --quiet --engine cpu --no-plots --shard {k}/2 --out k{k}.csv"
        );
        let (ok, err) = outcome(&d, &words(&args));
        assert!(ok, "{err}");
    }
    let (ok, err) = outcome(&d, &words("merge k.csv k1.csv k2.csv"));
    assert!(ok, "{err}");
    let _ = std::fs::remove_dir_all(&d);
}
