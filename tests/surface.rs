//! `bristle surface`: the CSV contract, the sidecar, determinism, engines, bad grids, plots.

mod common;

use common::cli::{stderr, words};
use std::path::Path;
use std::process::Output;

fn bristle_in(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = common::cli::bin();
    c.current_dir(dir).args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run bristle")
}

fn tmpdir(name: &str) -> common::cli::TestDir {
    common::cli::tmpdir("surface", name)
}

fn rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn val(s: &str) -> f64 {
    s.parse().unwrap()
}

#[test]
fn csv_contract_order_and_sidecar() {
    let d = tmpdir("contract");
    let o = bristle_in(
        &d,
        &words("surface --sx -0.2:0.2:5 --sy=-0.1:0.3:9 --phi -1:1:3 --out s.csv --no-plots --engine cpu"),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, r) = rows(&d.join("s.csv"));
    assert_eq!(
        h.join(","),
        "sx,sy,phi,fx,fy,mz_d,mz,fz,fx_n,fy_n,trail,adhesion_fraction,err_est,err_est_mz"
    );
    assert_eq!(r.len(), 5 * 9 * 3);
    for (n, row) in r.iter().enumerate() {
        assert_eq!(row.len(), h.len());
        let (k, i, j) = (n / 45, (n / 9) % 5, n % 9);
        assert!(
            (val(&row[0]) - (-0.2 + 0.1 * i as f64)).abs() < 1e-12,
            "row {n}"
        );
        assert!(
            (val(&row[1]) - (-0.1 + 0.05 * j as f64)).abs() < 1e-12,
            "row {n}"
        );
        assert!((val(&row[2]) - (-1.0 + k as f64)).abs() < 1e-12, "row {n}");
        for (c, v) in row.iter().enumerate() {
            if c == 10 && v.is_empty() {
                continue; // no trail where Fy = 0
            }
            assert!(val(v).is_finite(), "row {n} col {c}: {v}");
        }
    }
    // Ends exact.
    assert_eq!(r.last().unwrap()[0], "0.2");
    assert_eq!(r.last().unwrap()[1], "0.3");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s.json")).unwrap()).unwrap();
    assert_eq!(meta["rows"], 135);
    assert_eq!(meta["engine"], "cpu");
    assert_eq!(meta["grid"]["sx"]["n"], 5);
    assert_eq!(meta["grid"]["phi"]["to"], 1.0);
    assert_eq!(meta["params"]["a"], 0.075);
    assert!(meta["run_time_s"].as_f64().unwrap() >= 0.0);
    // The characteristic numbers are those of `bristle characterize`.
    assert!((meta["characteristics"]["c_sigma"].as_f64().unwrap() - 37800.0).abs() < 1e-3);
    assert!(
        (meta["characteristics"]["magic_formula"]["b"]
            .as_f64()
            .unwrap()
            - 12.1)
            .abs()
            < 0.05
    );
    assert_eq!(meta["discretization"]["steps"], 24);
    // Every row carries its error estimate, and the sidecar summarizes them.
    let est: Vec<f64> = r.iter().map(|row| val(&row[12])).collect();
    assert!(est.iter().all(|&e| e.is_finite() && e >= 0.0));
    let max = est.iter().copied().fold(0.0, f64::max);
    assert_eq!(meta["accuracy"]["max_err_est_n"].as_f64().unwrap(), max);
    assert!(max > 0.0 && max < 2e-5 * 3360.0, "{max}");
    assert_eq!(meta["accuracy"]["points_missing_tol"], 0);
    // The solver's numbers are in the file: the point (0.2, -0.1, 0) against `solve`.
    let row = &r[45 + 4 * 9];
    let o = bristle_in(
        &d,
        &["solve", "--sx", "0.2", "--sy", "-0.1", "--engine", "cpu"],
        &[],
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(val(&row[3]), v["fx"].as_f64().unwrap());
    assert_eq!(val(&row[6]), v["mz"].as_f64().unwrap());
    assert_eq!(val(&row[12]), v["err_est"].as_f64().unwrap());
}

#[test]
fn practical_slip_angle_and_camber_inputs() {
    let d = tmpdir("inputs");
    let o = bristle_in(
        &d,
        &words("surface --kappa -0.1:0.1:3 --alpha-deg -4:4:5 --gamma-deg 0:30:2 --out k.csv --no-plots --engine cpu"),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, r) = rows(&d.join("k.csv"));
    assert_eq!(&h[14..], ["kappa", "alpha_deg", "gamma_deg"]);
    assert_eq!(r.len(), 30);
    for row in &r {
        let (sx, sy, phi) = (val(&row[0]), val(&row[1]), val(&row[2]));
        let (k, a, g) = (val(&row[14]), val(&row[15]), val(&row[16]));
        assert!((sx - k / (1.0 - k)).abs() < 1e-12);
        assert!((sy - (1.0 + sx) * a.to_radians().tan()).abs() < 1e-12);
        assert!((phi + g.to_radians().sin() / 0.25).abs() < 1e-12);
        // Positive slip angle, negative lateral force (linear range, no camber).
        if g == 0.0 && a > 0.0 {
            assert!(val(&row[4]) < 0.0);
        }
    }
}

#[test]
fn cpu_output_is_byte_identical_across_threads_and_chunks() {
    let d = tmpdir("determinism");
    let args = |out: &'static str, chunk: &'static str| {
        vec![
            "surface",
            "--sx",
            "-0.3:0.3:11",
            "--sy",
            "-0.3:0.3:13",
            "--phi",
            "0.5",
            "--out",
            out,
            "--no-plots",
            "--engine",
            "cpu",
            "--chunk",
            chunk,
        ]
    };
    let a = bristle_in(&d, &args("a.csv", "65536"), &[("RAYON_NUM_THREADS", "1")]);
    let b = bristle_in(&d, &args("b.csv", "7"), &[]);
    let c = bristle_in(&d, &args("c.csv", "1"), &[("RAYON_NUM_THREADS", "2")]);
    for o in [&a, &b, &c] {
        assert!(o.status.success(), "{}", stderr(o));
    }
    let fa = std::fs::read(d.join("a.csv")).unwrap();
    assert_eq!(fa, std::fs::read(d.join("b.csv")).unwrap());
    assert_eq!(fa, std::fs::read(d.join("c.csv")).unwrap());
}

#[test]
fn gpu_and_cpu_surfaces_agree() {
    let d = tmpdir("engines");
    let args = |out: &'static str, engine: &'static str| {
        vec![
            "surface",
            "--sx",
            "-0.3:0.3:9",
            "--sy",
            "-0.3:0.3:9",
            "--phi",
            "-2:2:3",
            "--out",
            out,
            "--no-plots",
            "--engine",
            engine,
            "--params",
            "e.toml",
        ]
    };
    std::fs::write(d.join("e.toml"), "[patch]\nshape = \"ellipse\"\n").unwrap();
    let g = bristle_in(&d, &args("g.csv", "gpu"), &[]);
    let ran = g.status.success().then_some(()).ok_or_else(|| stderr(&g));
    require_gpu!(common::Need::Adapter, ran);
    let c = bristle_in(&d, &args("c.csv", "cpu"), &[]);
    assert!(c.status.success());
    let (_, rg) = rows(&d.join("g.csv"));
    let (_, rc) = rows(&d.join("c.csv"));
    assert_eq!(rg.len(), rc.len());
    let a = 0.075;
    let mut worst = 0.0f64;
    for (x, y) in rg.iter().zip(&rc) {
        assert_eq!(&x[..3], &y[..3]);
        let fz = val(&y[7]);
        let ef = (val(&x[3]) - val(&y[3]))
            .abs()
            .max((val(&x[4]) - val(&y[4])).abs())
            / fz;
        let em = (val(&x[5]) - val(&y[5])).abs() / (fz * a);
        worst = worst.max(ef).max(em);
    }
    println!("worst GPU-CPU difference on the surface: {worst:e}");
    assert!(worst <= 2e-4);
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("g.json")).unwrap()).unwrap();
    assert_eq!(meta["engine"], "gpu");
}

#[test]
fn tol_refines_each_point_until_its_estimate_meets_it() {
    let d = tmpdir("tol");
    let args = |tol: Option<&str>, out: &str| {
        let mut v = vec![
            "surface",
            "--sx",
            "-0.1:0.3:3",
            "--sy",
            "-0.05:0.05:3",
            "--phi",
            "-4:4:3",
            "--out",
            out,
            "--no-plots",
            "--engine",
            "cpu",
        ];
        if let Some(t) = tol {
            v.extend(["--tol", t]);
        }
        v.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = bristle_in(&d, &a, &[]);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run(args(None, "plain.csv"));
    run(args(Some("1e-7"), "tight.csv"));
    let (_, plain) = rows(&d.join("plain.csv"));
    let (h, tight) = rows(&d.join("tight.csv"));
    assert_eq!(h[12], "err_est");
    let fz = 3360.0;
    let mut refined = 0;
    for (p, t) in plain.iter().zip(&tight) {
        let (ep, et) = (val(&p[12]), val(&t[12]));
        assert!(et <= 1e-7 * fz / 3.0, "err_est {et} above tol/3");
        // A refined point moved by about the estimate of the unrefined one.
        let moved = (val(&p[3]) - val(&t[3]))
            .abs()
            .max((val(&p[4]) - val(&t[4])).abs());
        assert!(
            moved <= 10.0 * ep + 1e-9 * fz,
            "moved {moved} with err_est {ep}"
        );
        refined += usize::from(ep > 1e-7 * fz / 3.0);
    }
    assert!(
        refined > 0,
        "no point needed refinement: the test checks nothing"
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("tight.json")).unwrap()).unwrap();
    assert_eq!(meta["discretization"]["tol"], 1e-7);
    assert!(meta["accuracy"]["points_refined"].as_u64().unwrap() >= refined as u64);
    assert_eq!(meta["accuracy"]["points_missing_tol"], 0);
    // --no-estimate: the same forces, the estimate columns empty; not with --tol.
    let mut a = args(None, "quick.csv");
    a.push("--no-estimate".into());
    run(a);
    let (_, quick) = rows(&d.join("quick.csv"));
    for (p, q) in plain.iter().zip(&quick) {
        assert_eq!(p[..12], q[..12]);
        assert!(q[12].is_empty() && q[13].is_empty());
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("quick.json")).unwrap()).unwrap();
    assert_eq!(meta["accuracy"]["estimated"], false);
    let mut a = args(Some("1e-6"), "never.csv");
    a.push("--no-estimate".into());
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let o = bristle_in(&d, &a, &[]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--no-estimate"), "{}", stderr(&o));
    assert!(!d.join("never.csv").exists());
}

#[test]
fn bad_grids_refused_and_no_file_written() {
    let d = tmpdir("bad");
    for (flag, v, needle) in [
        ("--sx", "0:1:0", "N = 0"),
        ("--sx", "0:1:x", "whole number"),
        ("--sx", "a:1:3", "not a number"),
        ("--sy", "NaN:1:3", "finite"),
        ("--sy", "0.3:-0.3:5", "increasing"),
        ("--sx", "0:1:1000000000", "out of range"),
        ("--phi", "0:1", "A:B:N"),
        ("--sx", "0:0.1:1", "N = 1"),
        ("--kappa", "0:1:3", "< 1"),
        ("--alpha-deg", "-95:10:3", "90"),
        ("--tol", "1e-12", "allowed 1e-9 to 0.1"),
        ("--tol", "NaN", "allowed 1e-9 to 0.1"),
        ("--tol", "-1e-6", "allowed 1e-9 to 0.1"),
    ] {
        let o = bristle_in(
            &d,
            &["surface", flag, v, "--out", "x.csv", "--engine", "cpu"],
            &[],
        );
        assert!(!o.status.success(), "{flag} {v} accepted");
        assert!(stderr(&o).contains(needle), "{flag} {v}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
        assert!(!d.join("x.csv").exists() && !d.join("x.json").exists());
    }
    // Too many points in total.
    let o = bristle_in(
        &d,
        &words("surface --sx 0:1:100000 --sy 0:1:100000 --out x.csv"),
        &[],
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("at most"), "{}", stderr(&o));
    assert!(!d.join("x.csv").exists());
    // --sx and --kappa together.
    let o = bristle_in(
        &d,
        &["surface", "--sx", "0", "--kappa", "0", "--out", "x.csv"],
        &[],
    );
    assert!(!o.status.success());
}

#[test]
fn interrupt_leaves_no_file() {
    let d = tmpdir("interrupt");
    assert_eq!(
        common::cli::interrupted_surface(&d, "big.csv", "INT"),
        Some(130)
    );
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .collect();
    assert!(
        left.iter()
            .all(|e| !e.file_name().to_string_lossy().starts_with("big")),
        "{left:?}"
    );
}

#[test]
fn plots_are_valid_svg_with_labelled_axes() {
    let d = tmpdir("plots");
    let o = bristle_in(
        &d,
        &words("surface --sx -0.3:0.3:13 --sy -0.3:0.3:13 --phi 0.21 --out p.csv --plots pics --engine cpu"),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let mut names: Vec<String> = std::fs::read_dir(d.join("pics"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "action_surface.svg",
            "friction_circle_alpha.svg",
            "friction_circle_sy.svg",
            "fy_vs_sy.svg",
            "gough.svg",
            "mz_vs_fx.svg",
            "mz_vs_sy.svg"
        ]
    );
    for n in &names {
        let text = std::fs::read_to_string(d.join("pics").join(n)).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{n}: {e}"));
        let classed = |c: &str| {
            doc.descendants()
                .filter(|e| e.attribute("class") == Some(c))
                .map(|e| e.text().unwrap_or("").to_string())
                .collect::<Vec<_>>()
        };
        if n == "action_surface.svg" {
            let l = classed("axislabel");
            assert_eq!(l, ["Fx (N)", "Fy (N)", "Mz (N·m)"], "{n}");
        } else {
            let (x, y) = (classed("xlabel"), classed("ylabel"));
            assert!(x.len() == 1 && x[0].contains('('), "{n}: {x:?}");
            assert!(y.len() == 1 && y[0].contains('('), "{n}: {y:?}");
        }
        let drawn = if n == "action_surface.svg" {
            classed("face").len()
        } else {
            doc.descendants().filter(|e| e.has_tag_name("path")).count()
        };
        assert!(drawn >= 3, "{n}: {drawn} lines or faces");
    }
}
