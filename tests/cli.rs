//! The command line, run as a binary: its contract (README.md, --help) and bad input.

mod common;

use common::cli::{run_in as in_dir, stderr, words};
use std::path::Path;
use std::process::Output;

fn bristle(args: &[&str]) -> Output {
    common::cli::bin().args(args).output().expect("run bristle")
}

/// Runs the command line `line` (its words) in `dir` and checks that it succeeded.
fn ok_in(dir: &Path, line: &str) -> Output {
    let o = in_dir(dir, &words(line));
    assert!(o.status.success(), "{line}: {}", stderr(&o));
    o
}

fn tmpdir(name: &str) -> common::cli::TestDir {
    common::cli::tmpdir("cli", name)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn solve_json_contract() {
    let o = bristle(&["solve", "--sx", "0.05", "--sy", "-0.05", "--engine", "cpu"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in words("fx fy mz_d mz fz fx_n fy_n adhesion_fraction engine") {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["engine"], "cpu");
    assert!((v["fx_n"].as_f64().unwrap() + 0.406).abs() < 1e-3);
    assert!((v["fy_n"].as_f64().unwrap() - 0.406).abs() < 1e-3);
    // The error estimate, and --tol: refined until err_est ≤ tol·Fz/3.
    let args = [
        "solve", "--sx", "0.3", "--sy", "0.05", "--phi", "3", "--engine", "cpu",
    ];
    let v: serde_json::Value = serde_json::from_slice(&bristle(&args).stdout).unwrap();
    let (e, fz) = (v["err_est"].as_f64().unwrap(), v["fz"].as_f64().unwrap());
    assert!(e > 0.0 && e < 2e-5 * fz, "err_est {e}");
    assert!(v["err_est_mz"].as_f64().unwrap() > 0.0);
    assert_eq!(v["discretization"]["steps"], 24);
    let mut tight = args.to_vec();
    tight.extend(["--tol", "1e-7"]);
    let t: serde_json::Value = serde_json::from_slice(&bristle(&tight).stdout).unwrap();
    assert!(t["err_est"].as_f64().unwrap() <= 1e-7 * fz / 3.0);
    assert!(t["discretization"]["steps"].as_u64().unwrap() > 24);
    assert_eq!(t["discretization"]["tol"], 1e-7);
    let moved = (t["fx"].as_f64().unwrap() - v["fx"].as_f64().unwrap()).abs();
    assert!(moved <= 10.0 * e, "moved {moved} N, err_est was {e} N");
}

#[test]
fn negative_values_as_typed() {
    for args in [
        vec!["solve", "--sx", "-0.1", "--sy", "-0.05", "--phi", "-2.5"],
        vec!["solve", "--sx=-0.1", "--sy=-0.05", "--phi=-2.5"],
    ] {
        let o = bristle(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        // Driving (σx < 0) gives Fx > 0; σy < 0 gives Fy > 0.
        assert!(v["fx"].as_f64().unwrap() > 0.0);
        assert_eq!(v["phi"].as_f64().unwrap(), -2.5);
    }
}

#[test]
fn auto_engine_says_which_on_stderr_and_table_format() {
    let o = bristle(&["solve", "--sx", "0", "--sy", "-0.1", "--format", "table"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("cpu"));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("fy_n") && out.contains("engine      cpu"));
}

/// With the Vulkan drivers hidden, `--engine gpu` fails clearly and `auto` runs the CPU.
#[test]
fn gpu_engine_without_adapter() {
    let hide = |args: &[&str]| {
        common::cli::bin()
            .args(args)
            .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
            .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
            .env_remove("VK_ADD_DRIVER_FILES")
            .output()
            .unwrap()
    };
    let o = hide(&["solve", "--sx", "0", "--sy", "0.1", "--engine", "gpu"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("no GPU adapter"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
    assert!(o.stdout.is_empty());
    let o = hide(&["solve", "--sx", "0", "--sy", "0.1", "--engine", "auto"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("engine auto -> cpu"), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["engine"], "cpu");
}

/// With an adapter (lavapipe in CI), `--engine gpu` runs the shader and says so.
#[test]
fn gpu_engine_with_adapter() {
    let o = bristle(&[
        "solve", "--sx", "0", "--sy", "-0.185", "--phi", "0.21", "--engine", "gpu",
    ]);
    let ran = o.status.success().then_some(()).ok_or_else(|| stderr(&o));
    require_gpu!(common::Need::Adapter, ran);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["engine"], "gpu");
    assert!(v["device"].as_str().is_some_and(|d| !d.is_empty()));
    assert!((v["fy_n"].as_f64().unwrap() - 0.8442).abs() < 1e-4);
    let o = bristle(&["info"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("engine auto ->"));
}

/// The GPU pipeline cache: the first run writes one file for the kernel into
/// BRISTLE_CACHE_DIR (Vulkan), the next run reads it and gives the same forces; a cache
/// that cannot be written is said once and the run goes on. On a software adapter the
/// compile is announced first, with how long it takes.
#[test]
fn the_pipeline_cache_and_the_software_compile_notice() {
    let d = tmpdir("pipeline-cache");
    let cache = d.join("cache");
    let run = |dir: &Path| {
        common::cli::bin()
            .args(["solve", "--sx", "0.05", "--sy", "0.1", "--engine", "gpu"])
            .env("BRISTLE_CACHE_DIR", dir)
            .output()
            .unwrap()
    };
    let first = run(&cache);
    let ran = first
        .status
        .success()
        .then_some(())
        .ok_or_else(|| stderr(&first));
    require_gpu!(common::Need::Adapter, ran);
    let v: serde_json::Value = serde_json::from_slice(&first.stdout).unwrap();
    let software = bristle(&["info"]);
    let software = String::from_utf8_lossy(&software.stdout).contains("software");
    let notice = "compiling the steady kernel (f32) for";
    assert_eq!(
        stderr(&first).contains(notice),
        software,
        "software adapter: {software}\n{}",
        stderr(&first)
    );
    let files = |dir: &Path| -> Vec<String> {
        std::fs::read_dir(dir).map_or(Vec::new(), |r| {
            r.map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect()
        })
    };
    let written = files(&cache);
    if v["device"].as_str().is_some_and(|d| d.contains("Vulkan")) {
        assert_eq!(written.len(), 1, "{written:?}");
        assert!(
            written[0].contains("_steady_f32_") && written[0].ends_with(".bin"),
            "{written:?}"
        );
    }
    let second = run(&cache);
    assert!(second.status.success(), "{}", stderr(&second));
    let w: serde_json::Value = serde_json::from_slice(&second.stdout).unwrap();
    for k in ["fx", "fy", "mz"] {
        assert_eq!(v[k], w[k], "{k} with the cache read back");
    }
    assert_eq!(files(&cache), written, "the second run adds no file");
    // A cache directory that is a file: told once, the run still solves.
    let blocked = write(&d, "not-a-dir", "x");
    let o = run(Path::new(&blocked));
    assert!(o.status.success(), "{}", stderr(&o));
    if !written.is_empty() {
        assert!(
            stderr(&o).contains("pipeline cache not saved to")
                && stderr(&o).contains("BRISTLE_CACHE_DIR"),
            "{}",
            stderr(&o)
        );
    }
    let w: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["fy"], w["fy"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn params_roundtrip() {
    let o = bristle(&["params"]);
    assert!(o.status.success());
    let d = tmpdir("params");
    let p = write(&d, "p.toml", &String::from_utf8_lossy(&o.stdout));
    let a = bristle(&["solve", "--sx", "0.1", "--sy", "0.0", "--params", &p]);
    let b = bristle(&["solve", "--sx", "0.1", "--sy", "0.0"]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn bad_parameters_are_refused_naming_the_cause() {
    let d = tmpdir("badparams");
    let cases: &[(&str, &str)] = &[
        ("[patch]\na = -0.1\n", "patch.a"),
        ("[patch]\nb = 0.0\n", "patch.b"),
        ("[tread]\nk = -3e7\n", "tread.k"),
        ("[tread]\nk = 0\n", "tread.k"),
        ("[tread]\nkx = 3e7\nky = -1\n", "tread.ky"),
        ("[carcass]\nwx = -5e5\n", "carcass.wx"),
        ("[wheel]\nrr = 0.0\n", "wheel.rr"),
        ("[friction]\nchi = -0.2\n", "friction.chi"),
        ("[friction]\nmu0 = 0.0\n", "friction.mu0"),
        ("[pressure]\np0 = 3e5\nfz = 3000.0\n", "pressure.fz"),
        ("[pressure]\nfz = -3000.0\n", "pressure.fz"),
        ("[patch]\nsize = 0.1\n", "size"),
        ("[tyre]\nk = 1.0\n", "tyre"),
        ("[patch]\nshape = \"triangle\"\n", "triangle"),
        ("[patch]\nshape = \"superellipse\"\nn = 1.5\n", "patch.n"),
        ("[patch]\na = \"long\"\n", "a"),
        ("[patch\n", "parameter file"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let p = write(&d, &format!("p{i}.toml"), text);
        let out = d.join(format!("f{i}.csv"));
        let o = bristle(&[
            "field",
            "--sx",
            "0.1",
            "--sy",
            "0",
            "--params",
            &p,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "{text:?} accepted");
        assert!(stderr(&o).contains(needle), "{text:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{text:?}: {}", stderr(&o));
        assert!(!out.exists(), "{text:?}: output file left behind");
    }
}

#[test]
fn missing_or_unreadable_file_refused() {
    let d = tmpdir("missing");
    let o = bristle(&words("solve --sx 0 --sy 0 --params /nonexistent/p.toml"));
    assert!(!o.status.success());
    assert!(stderr(&o).contains("/nonexistent/p.toml"), "{}", stderr(&o));
    // A directory is not a readable file.
    let o = bristle(&[
        "solve",
        "--sx",
        "0",
        "--sy",
        "0",
        "--params",
        d.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot access"), "{}", stderr(&o));
}

#[test]
fn non_finite_slips_refused() {
    let d = tmpdir("nan");
    for (flag, v) in [
        ("--sx", "NaN"),
        ("--sy", "inf"),
        ("--phi", "-inf"),
        ("--sx", "abc"),
    ] {
        let out = d.join("f.csv");
        let mut args = vec![
            "field",
            "--sx",
            "0.1",
            "--sy",
            "0",
            "--out",
            out.to_str().unwrap(),
        ];
        let pos = args.iter().position(|a| *a == flag).map(|p| p + 1);
        match pos {
            Some(p) => args[p] = v,
            None => {
                args.push(flag);
                args.push(v);
            }
        }
        let o = bristle(&args);
        assert!(!o.status.success(), "{flag} {v} accepted");
        let name = flag.trim_start_matches("--");
        assert!(stderr(&o).contains(name), "{flag} {v}: {}", stderr(&o));
        assert!(!out.exists());
    }
}

#[test]
fn bad_discretization_refused() {
    for args in [
        vec!["solve", "--sx", "0", "--sy", "0", "--steps", "0"],
        vec!["solve", "--sx", "0", "--sy", "0", "--panels", "100000"],
        words("solve --sx 0 --sy 0 --sliding-model magic"),
        vec!["solve", "--sx", "0", "--sy", "0", "--nodes", "-3"],
    ] {
        let o = bristle(&args);
        assert!(!o.status.success(), "{args:?}");
        assert!(!stderr(&o).contains("panicked"));
    }
}

#[test]
fn field_csv_and_svg() {
    let d = tmpdir("field");
    let csv = d.join("f.csv");
    let svg = d.join("f.svg");
    let p = write(&d, "e.toml", "[patch]\nshape = \"ellipse\"\n");
    let o = bristle(&[
        "field",
        "--params",
        &p,
        "--sx",
        "0",
        "--sy",
        "0",
        "--phi",
        "3.33",
        "--out",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--nx",
        "20",
        "--ny",
        "10",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "x,y,state,ex,ey,tx,ty");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 200);
    let mut states = std::collections::HashSet::new();
    for r in &rows {
        let c: Vec<&str> = r.split(',').collect();
        assert_eq!(c.len(), 7);
        states.insert(c[2]);
        for v in [c[0], c[1], c[3], c[4], c[5], c[6]] {
            assert!(v.parse::<f64>().unwrap().is_finite());
        }
    }
    assert!(states.contains("adhesion") && states.contains("sliding"));
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
    assert!(s.contains("0.61")); // Fy/Fz of Fig. 11.42d in the title
    assert!(s.contains("separation line"));
    // No temporary files left.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty());
}

#[test]
fn transient_single_model_contract() {
    let d = tmpdir("transient");
    write(&d, "chi0.toml", "[friction]\nchi = 0.0\n");
    ok_in(&d, "transient --model full-patch --sx -0.21 --input step --distance 0.3 --out fp.csv --params chi0.toml --svg fp.svg");
    let text = std::fs::read_to_string(d.join("fp.csv")).unwrap();
    let head = text.lines().next().unwrap();
    assert_eq!(head, "s,sigma_x,sigma_y,rho_x,rho_y,fx,fy,qx,qy");
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(last[5] > 3000.0, "{last:?}"); // Fx > 0 for a driving step
    for f in ["fp.svg", "fp_pattern.svg"] {
        let s = std::fs::read_to_string(d.join(f)).unwrap();
        roxmltree::Document::parse(&s).unwrap();
    }
    // All four side by side.
    ok_in(
        &d,
        "transient --model all --sy=-0.07 --distance 0.2 --out all.csv --params chi0.toml",
    );
    let text = std::fs::read_to_string(d.join("all.csv")).unwrap();
    let head = text.lines().next().unwrap();
    for m in ["linear", "semi-nonlinear", "nonlinear", "full-patch"] {
        for c in ["rho_x", "rho_y", "fx", "fy"] {
            assert!(head.contains(&format!("{c}_{m}")), "{head}");
        }
    }
    // Sine and table inputs.
    ok_in(&d, "transient --model nonlinear --sy 0.05 --input sine --wavelength 0.5 --distance 1 --out sine.csv");
    write(&d, "tab.csv", "s,sigma\n0,0\n0.1,-0.1\n0.2,-0.1\n0.3,0\n");
    ok_in(&d, "transient --model semi-nonlinear --sx 1 --input table --table tab.csv --distance 0.4 --out tab_out.csv");
}

#[test]
fn transient_sine_sweep() {
    let d = tmpdir("sweep");
    ok_in(
        &d,
        "transient --model linear --sy 0.01 --input sine --wavelength 0.5:2:3 --out sw.csv",
    );
    let text = std::fs::read_to_string(d.join("sw.csv")).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    for r in &rows {
        // The linear model's harmonic is (11.138).
        let (g, p, gl, pl): (f64, f64, f64, f64) = (
            r[4].parse().unwrap(),
            r[5].parse().unwrap(),
            r[6].parse().unwrap(),
            r[7].parse().unwrap(),
        );
        // Measured: gain within 4e-10, phase within 4e-5 degrees.
        assert!((g / gl - 1.0).abs() < 1e-8, "{r:?}");
        assert!((p - pl).abs() < 2e-4, "{r:?}");
    }
}

#[test]
fn transient_bad_input_refused() {
    let d = tmpdir("transient-bad");
    write(
        &d,
        "ell.toml",
        "[patch]\nshape = \"ellipse\"\n[friction]\nchi = 0.0\n",
    );
    write(&d, "chi0.toml", "[friction]\nchi = 0.0\n");
    for (args, needle) in [
        (
            vec!["transient", "--model", "linear", "--out", "x.csv"],
            "--sx V or --sy V",
        ),
        (
            words("transient --model full-patch --sx -0.1 --out x.csv"),
            "mu0 = mu1",
        ),
        (
            words("transient --model full-patch --sx -0.1 --params ell.toml --out x.csv"),
            "rectangular",
        ),
        (
            words("transient --model linear --sx 0.1 --input sine --wavelength -1 --out x.csv"),
            "wavelength",
        ),
        (
            words("transient --model linear --sx 0.1 --input table --out x.csv"),
            "--table",
        ),
        (
            words("transient --model linear --sx 0.1 --distance 0 --out x.csv"),
            "distance",
        ),
        (
            words("transient --model magic --sx 0.1 --out x.csv"),
            "unknown transient model `magic`",
        ),
        (
            words("transient --model full-patch --sx 0.1 --sy 0.1 --params chi0.toml --out x.csv"),
            "one direction",
        ),
        (words("transient --model linear --sx NaN --out x.csv"), "sx"),
    ] {
        let o = in_dir(&d, &args);
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
        assert!(!d.join("x.csv").exists());
    }
}

#[test]
fn transient_time_domain_convenience() {
    let d = tmpdir("time");
    // σx(t): 0 until 0.1 s, then −0.1, at V_r = 20 m/s: the step sits at s = 2 m.
    write(
        &d,
        "sig_t.csv",
        "t,sigma\n0,0\n0.1,0\n0.10001,-0.1\n10,-0.1\n",
    );
    ok_in(&d, "transient --model linear --sx 1 --input table --table sig_t.csv --table-time --speed 20 --distance 3 --out t.csv");
    let text = std::fs::read_to_string(d.join("t.csv")).unwrap();
    assert!(text.starts_with("s,t,sigma_x,sigma_y,rho_x"));
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert!((v[1] - v[0] / 20.0).abs() < 1e-12);
        if v[0] < 1.99 {
            assert_eq!(v[2], 0.0);
        }
        if v[0] > 2.01 {
            assert!((v[2] + 0.1).abs() < 1e-12);
        }
    }
    let o = in_dir(
        &d,
        &words("transient --model linear --sx 1 --input table --table sig_t.csv --table-time --out x.csv"),
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--speed"), "{}", stderr(&o));
    assert!(!d.join("x.csv").exists());
}

#[test]
fn transient_batches_of_step_heights_and_amplitudes() {
    let d = tmpdir("batch");
    write(&d, "chi0.toml", "[friction]\nchi = 0.0\n");
    ok_in(&d, "transient --model all --sx 1 --values=-0.21:-0.07:3 --distance 0.1 --params chi0.toml --out steps.csv --engine cpu");
    let text = std::fs::read_to_string(d.join("steps.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "value,model,s,sigma_x,sigma_y,rho_x,rho_y,fx,fy,qx,qy"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    // 3 heights × 5 models (the general transient with the four) × (samples of 0.1 m at Δs = 0.75 mm).
    let per = rows.len() / 15;
    assert_eq!(rows.len(), 15 * per);
    let mut seen = std::collections::HashSet::new();
    for r in &rows {
        seen.insert((r[0].clone(), r[1].clone()));
        assert_eq!(r[0], r[3]); // the step height is σx
    }
    assert_eq!(seen.len(), 15);
    // Amplitudes × wavelengths.
    ok_in(&d, "transient --model linear --sy 1 --input sine --values 0.01:0.03:3 --wavelength 0.5:1:2 --out amps.csv --svg amps.svg");
    let text = std::fs::read_to_string(d.join("amps.csv")).unwrap();
    assert_eq!(text.lines().count(), 1 + 3 * 2);
    // A sweep's pictures: gain and phase against the wavelength, with (11.138).
    for (f, y) in [("amps.svg", "gain"), ("amps_phase.svg", "phase lag")] {
        let s = std::fs::read_to_string(d.join(f)).unwrap();
        let doc = roxmltree::Document::parse(&s).unwrap();
        let legend: String = doc
            .descendants()
            .filter(|e| e.attribute("class") == Some("legend"))
            .filter_map(|e| e.text())
            .collect::<Vec<_>>()
            .join(" ");
        assert!(
            legend.contains("(11.138)") && legend.contains("σ0 ="),
            "{f}: {legend}"
        );
        assert!(s.contains(y) && s.contains("wavelength L (m)"), "{f}");
    }
    // --values with a table is refused.
    write(&d, "tab.csv", "0,0\n1,0.1\n");
    let o = in_dir(
        &d,
        &words("transient --model linear --sx 1 --input table --table tab.csv --values 0:1:2 --out x.csv"),
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--values"));
    assert!(!d.join("x.csv").exists());
}

/// The steady parts of `transient` (the force of the transient slip, (11.126)) take `--tol`:
/// an anisotropic tread, where the steady force is marched.
#[test]
fn transient_steady_parts_take_tol() {
    let d = tmpdir("transient-tol");
    write(&d, "aniso.toml", "[tread]\nkx = 3.0e7\nky = 1.5e7\n");
    let run = |out: &str, tol: Option<&str>| {
        let mut a = vec![
            "transient",
            "--model",
            "nonlinear",
            "--sx",
            "0.02",
            "--sy",
            "0.05",
            "--distance",
            "0.05",
            "--out",
            out,
            "--params",
            "aniso.toml",
        ];
        if let Some(t) = tol {
            a.extend(["--tol", t]);
        }
        in_dir(&d, &a)
    };
    let o = run("plain.csv", None);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run("tight.csv", Some("1e-7"));
    assert!(o.status.success(), "{}", stderr(&o));
    let last = |f: &str| -> Vec<f64> {
        let t = std::fs::read_to_string(d.join(f)).unwrap();
        t.lines()
            .last()
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (p, t) = (last("plain.csv"), last("tight.csv"));
    let fz = 3360.0;
    let moved = (p[5] - t[5]).abs().max((p[6] - t[6]).abs());
    // Refined: the force moved, by about the default's error (≤ 2e-5 Fz).
    assert!(moved > 0.0 && moved <= 2e-5 * fz, "moved {moved} N");
    let o = run("bad.csv", Some("1e-12"));
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--tol"), "{}", stderr(&o));
    assert!(!d.join("bad.csv").exists());
}

#[test]
fn characterize_json_contract() {
    let o = bristle(&["characterize"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in words("c_sigma c_phi c_gamma c_m_sigma c_m_phi sigma_s sigma_p mu_p relaxation_length_x relaxation_length_y magic_formula") {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    // Sect. 11.5.1 on the book tire: C_σ = 37.8 kN, σ_p = 0.2, μ_p F_z = 2.835 kN,
    // B = 12.1, C = 1.10, E = −3.63, with the warning about the initial stiffening.
    let f = |k: &str| v[k].as_f64().unwrap();
    assert!((f("c_sigma") - 37_800.0).abs() < 0.01);
    assert!((f("sigma_p") - 0.2).abs() < 1e-3);
    assert!((f("mu_p") * 3360.0 - 2835.0).abs() < 1.0);
    let m = &v["magic_formula"];
    assert!((m["b"].as_f64().unwrap() - 12.1).abs() < 0.05);
    assert!((m["c"].as_f64().unwrap() - 1.10).abs() < 0.005);
    assert!((m["e"].as_f64().unwrap() + 3.63).abs() < 0.05);
    assert!(stderr(&o).contains("y'''(0) > 0"), "{}", stderr(&o));
    // The asymptote lowered to 0.7 (Fig. 11.26): B = 8.81, C = 1.51, E = 0.1.
    let o = bristle(&["characterize", "--mf-asymptote", "0.7"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &v["magic_formula"];
    assert!((m["b"].as_f64().unwrap() - 8.81).abs() < 0.01, "{m}");
    assert!((m["c"].as_f64().unwrap() - 1.51).abs() < 0.005, "{m}");
    assert!((m["e"].as_f64().unwrap() - 0.1).abs() < 0.01, "{m}");
    // The least-squares fit is closer to the brush curve than either four-condition fit.
    let lsq = v["magic_formula_lsq"]["rms_residual"].as_f64().unwrap();
    assert!(lsq < m["rms_residual"].as_f64().unwrap());
    for bad in ["0", "1.5", "NaN", "-0.7"] {
        let o = bristle(&["characterize", "--mf-asymptote", bad]);
        assert!(
            !o.status.success() && stderr(&o).contains("--mf-asymptote"),
            "{bad}"
        );
    }
    // The picture of Figs. 11.25–11.26: valid SVG with the brush curve and both fits.
    let d = tmpdir("characterize-svg");
    let o = in_dir(
        &d,
        &["characterize", "--svg", "fit.svg", "--format", "table"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(d.join("fit.svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
    for needle in [
        "brush model",
        "four conditions",
        "least squares",
        "F_t (kN)",
    ] {
        assert!(svg.contains(needle), "{needle}");
    }
    // Without a peak (χ = 0) there is no fit, and the JSON says why.
    let d = tmpdir("characterize");
    write(&d, "chi0.toml", "[friction]\nchi = 0.0\n");
    let o = in_dir(&d, &["characterize", "--params", "chi0.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["magic_formula"].is_null() && v["sigma_p"].is_null());
    assert!(v["magic_formula_note"]
        .as_str()
        .unwrap()
        .contains("no peak"));
    let o = in_dir(
        &d,
        &["characterize", "--params", "chi0.toml", "--format", "table"],
    );
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("no peak"));
}

#[test]
fn tir_export_and_mf_eval() {
    // `characterize --tir` writes a complete property file; `mf-eval` reads it back and
    // reproduces the brush model's forces within the residual the fit reports; bristle's
    // signs on the command line (κx > 0 braking gives Fx < 0), the file's SL = −κx.
    let d = tmpdir("tir-export");
    for mf in ["5.2", "6.1"] {
        let o = in_dir(&d, &["characterize", "--tir", "book.tir", "--mf", mf]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let fit = &v["mf_fit"];
        assert_eq!(fit["version"], mf);
        let text = std::fs::read_to_string(d.join("book.tir")).unwrap();
        let fittyp = if mf == "5.2" { "6" } else { "61" };
        assert!(text.lines().any(|l| l
            .split('$')
            .next()
            .unwrap()
            .split_whitespace()
            .collect::<Vec<_>>()
            == ["FITTYP", "=", fittyp]));
        assert!(text.contains("brush tire model") && text.contains("FNOMIN"));
        let max = |name: &str| -> f64 {
            fit["channels"]
                .as_array()
                .unwrap()
                .iter()
                .find(|c| c["name"] == name)
                .unwrap()["max_residual"]
                .as_f64()
                .unwrap()
        };
        // κx = 0.1 (braking), on the fitted grid's range.
        let o = in_dir(&d, &["mf-eval", "--tir", "book.tir", "--kappa", "0.1"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout).to_string();
        let mut lines = out.lines();
        assert_eq!(
            lines.next().unwrap(),
            "kappa,sl,alpha_deg,gamma_deg,fz,fx,fy,mz"
        );
        let row: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!((row[0], row[1], row[4]), (0.1, -0.1, 3360.0));
        let sx = 0.1 / 0.9;
        let o = bristle(&[
            "solve",
            "--sx",
            &sx.to_string(),
            "--sy",
            "0",
            "--engine",
            "cpu",
            "--panels",
            "16",
        ]);
        let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let brush = s["fx"].as_f64().unwrap();
        assert!(brush < 0.0 && row[5] < 0.0, "braking: {brush} {}", row[5]);
        // A point of the fx_pure check grid, solved at the characterization's 16 panels
        // (the grid's SL differs from −0.1 in the last bits).
        assert!(
            (row[5] - brush).abs() <= max("fx_pure") + 1e-9 * 3360.0,
            "{} vs {brush}",
            row[5]
        );
        // A slip angle: Fy < 0 and Mz > 0 in both conventions.
        let o = in_dir(
            &d,
            &["mf-eval", "--tir", "book.tir", "--alpha-deg", "2:4:2"],
        );
        let out = String::from_utf8_lossy(&o.stdout).to_string();
        for l in out.lines().skip(1) {
            let r: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            assert!(r[6] < 0.0 && r[7] > 0.0, "{l}");
        }
    }
    // Bad input: a clear message naming the file or key, non-zero exit.
    let head = "[MODEL]\nFITTYP = 6\n[DIMENSION]\n";
    for (name, text, needle) in [
        ("nope.tir", None, "nope.tir"),
        (
            "v62.tir",
            Some("[MODEL]\nFITTYP = 62\n[DIMENSION]\nUNLOADED_RADIUS = 0.3\n[VERTICAL]\nFNOMIN = 4000\n".to_string()),
            "FITTYP",
        ),
        ("blank.tir", Some(format!("{head}UNLOADED_RADIUS =\n")), "UNLOADED_RADIUS"),
    ] {
        if let Some(t) = text {
            write(&d, name, &t);
        }
        let o = in_dir(&d, &["mf-eval", "--tir", name]);
        assert!(
            !o.status.success() && stderr(&o).contains(needle),
            "{name}: {}",
            stderr(&o)
        );
    }
    for (flag, bad) in [
        ("--kappa", "1.5"),
        ("--alpha-deg", "95"),
        ("--fz", "-1"),
        ("--kappa", "NaN"),
    ] {
        let o = in_dir(&d, &["mf-eval", "--tir", "book.tir", flag, bad]);
        assert!(
            !o.status.success() && stderr(&o).contains(flag.trim_start_matches('-')),
            "{flag} {bad}: {}",
            stderr(&o)
        );
    }
    // Coefficients that make the formulas degenerate somewhere on the grid (D = 0, an
    // overflowing stiffness, an absurd load): refused before the first row — stdout empty.
    let book = std::fs::read_to_string(d.join("book.tir")).unwrap();
    let with = |key: &str, value: &str| -> String {
        book.lines()
            .map(|l| match l.split_whitespace().next() {
                Some(k) if k == key => format!("{key} = {value}"),
                _ => l.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    for (name, text, extra) in [
        ("d0.tir", with("PDX1", "0"), None),
        ("k308.tir", with("PKX1", "1e308"), None),
        ("book.tir", book.clone(), Some("1e300")),
    ] {
        write(&d, name, &text);
        let mut args = vec!["mf-eval", "--tir", name, "--kappa", "-0.2:0.2:5"];
        if let Some(fz) = extra {
            args.extend(["--fz", fz]);
        }
        let o = in_dir(&d, &args);
        assert!(!o.status.success(), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains("not finite"), "{name}: {}", stderr(&o));
        assert!(
            o.stdout.is_empty(),
            "{name}: wrote {:?}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
    // A file without the force sections, or cut inside one, is refused naming them (its
    // neutral values would give plausible, wrong forces); one missing keys of a section
    // that is there evaluates with their neutral values and says which.
    write(
        &d,
        "part.tir",
        &format!("{head}UNLOADED_RADIUS = 0.3\n[VERTICAL]\nFNOMIN = 4000\n[LONGITUDINAL_COEFFICIENTS]\nPKX1 = 20\n"),
    );
    let o = in_dir(&d, &["mf-eval", "--tir", "part.tir", "--kappa", "-0.01"]);
    assert!(
        !o.status.success()
            && stderr(&o).contains("no [LATERAL_COEFFICIENTS], [ALIGNING_COEFFICIENTS] section"),
        "{}",
        stderr(&o)
    );
    let book = std::fs::read_to_string(d.join("book.tir")).unwrap();
    let lines: Vec<&str> = book.lines().collect();
    let cut = lines[..lines.len() * 2 / 3].join("\n");
    write(&d, "cut.tir", &cut);
    let o = in_dir(&d, &["mf-eval", "--tir", "cut.tir"]);
    assert!(
        !o.status.success() && stderr(&o).contains("section"),
        "{}",
        stderr(&o)
    );
    let fewer: String = book
        .lines()
        .filter(|l| !l.starts_with("PEY4"))
        .collect::<Vec<_>>()
        .join("\n");
    write(&d, "fewer.tir", &fewer);
    let o = in_dir(&d, &["mf-eval", "--tir", "fewer.tir", "--kappa", "-0.01"]);
    assert!(
        o.status.success() && stderr(&o).contains("missing") && stderr(&o).contains("PEY4"),
        "{}",
        stderr(&o)
    );
    let mm = book.replace("'meter'", "'mm'");
    write(&d, "mm.tir", &mm);
    let o = in_dir(&d, &["mf-eval", "--tir", "mm.tir"]);
    assert!(
        !o.status.success() && stderr(&o).contains("LENGTH = 'mm'"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn mf_eval_equals_mfpy_on_a_published_pac2002_file() {
    // Project Chrono's HMMWV_Pac02Tire.tir as published (no FITTYP; PROPERTY_FILE_FORMAT =
    // 'PAC2002'; LFZO = 0.58, camber, load and combined-slip coefficients all non-zero)
    // against MFPy's evaluation of the same file (tests/data/published/README.md: MFPy with
    // its three departures from the MF 5.2 equations corrected; scripts/mfpy-reference.py).
    // F_x and F_y at every camber, M_z at zero camber (MFPy evaluates M_z with the lateral
    // force at zero camber, PAC2002 readers and bristle at the actual camber).
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/published");
    let tir = data.join("HMMWV_Pac02Tire.tir");
    let reference = std::fs::read_to_string(data.join("HMMWV_Pac02Tire.mfpy.csv")).unwrap();
    let key = |sl: f64, alpha: f64, gamma: f64, fz: f64| {
        [sl, alpha, gamma, fz].map(|v| format!("{:.9}", v + 0.0))
    };
    let mut expected = std::collections::HashMap::new();
    for line in reference.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        expected.insert(key(v[0], v[1], v[2], v[3]), [v[4], v[5], v[6]]);
    }
    assert_eq!(expected.len(), 441);
    let (mut seen, mut worst) = (0, [0.0f64; 3]);
    for gamma in ["-3", "0", "3"] {
        for fz in ["17500", "35000", "52500"] {
            let o = bristle(&[
                "mf-eval",
                "--tir",
                tir.to_str().unwrap(),
                "--kappa",
                "-0.3:0.3:7",
                "--alpha-deg",
                "-12:12:7",
                "--gamma-deg",
                gamma,
                "--fz",
                fz,
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            let out = String::from_utf8_lossy(&o.stdout).to_string();
            let rows: Vec<Vec<f64>> = out
                .lines()
                .skip(1)
                .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
                .collect();
            assert_eq!(rows.len(), 49);
            let peaks: Vec<f64> = (0..3)
                .map(|c| rows.iter().fold(0.0f64, |m, r| m.max(r[5 + c].abs())))
                .collect();
            for r in &rows {
                let theirs = expected[&key(r[1], r[2], r[3], r[4])];
                seen += 1;
                let channels = if r[3] == 0.0 { 3 } else { 2 };
                for c in 0..channels {
                    let d = (r[5 + c] - theirs[c]).abs() / peaks[c];
                    worst[c] = worst[c].max(d);
                    assert!(d < 1e-9, "channel {c} at {r:?}: MFPy {}", theirs[c]);
                }
            }
        }
    }
    assert_eq!(seen, 441);
    println!(
        "largest |mf-eval - MFPy| / peak: fx {:.1e}, fy {:.1e}, mz {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn surface_tydex_round_trip() {
    // `surface --tydex` over a load sweep: the TYDEX file reads back with the surface's
    // numbers (each rounded to its 10-character field), ISO signs, FZW the load of each
    // point, every line at most 80 characters.
    let d = tmpdir("tydex");
    std::fs::write(
        d.join("load.toml"),
        bristle::model::DEFAULT_PARAMS_LOAD_TOML,
    )
    .unwrap();
    ok_in(&d, "surface --params load.toml --fz 1680:5040:3 --kappa -0.2:0.2:5 --alpha-deg -4:4:3 --gamma-deg 0:2:2 --tydex s.tdx --no-plots --quiet --engine cpu");
    let text = std::fs::read_to_string(d.join("s.tdx")).unwrap();
    assert!(text.lines().all(|l| l.len() <= 80));
    let t = bristle::io::tydex::Tydex::parse(&text, "s.tdx").unwrap();
    assert_eq!(
        t.write(),
        text,
        "written, read back, written again: the same file"
    );
    for block in words("**HEADER **COMMENTS **CONSTANTS **MEASURCHANNELS **MEASURDATA **END") {
        assert!(text.contains(block), "{block}");
    }
    let csv = std::fs::read_to_string(d.join("action_surface.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(t.data.len(), rows.len());
    assert_eq!(rows.len(), 3 * 30);
    let col = |n: &str| t.column(n).unwrap();
    let (sl, fx, fy, mz) = (col("LONGSLIP"), col("FXW"), col("FYW"), col("MZW"));
    let (alpha, fzw) = (col("SLIPANGL"), col("FZW"));
    let field = |v: f64| -> f64 {
        bristle::io::tydex::fit_number(v, bristle::io::tydex::FIELD)
            .parse()
            .unwrap()
    };
    for (i, r) in rows.iter().enumerate() {
        // CSV: sx,sy,phi,fx,fy,mz_d,mz,fz,...,kappa,alpha_deg,gamma_deg (the last three).
        let n = r.len();
        assert_eq!(
            (fx[i], fy[i], mz[i]),
            (field(r[3]), field(r[4]), field(r[6]))
        );
        assert_eq!((sl[i], alpha[i]), (-r[n - 3], r[n - 2]));
        assert_eq!(fzw[i], [1680.0, 3360.0, 5040.0][i / 30]);
        assert_eq!(fzw[i], r[7]);
        if sl[i] < 0.0 && alpha[i] == 0.0 {
            assert!(fx[i] < 0.0, "braking, ISO SL < 0: Fx < 0");
        }
    }
    // A spin slip with no camber angle: refused before anything is written.
    let o = in_dir(
        &d,
        &[
            "surface", "--phi", "10", "--tydex", "bad.tdx", "--out", "bad.csv", "--quiet",
        ],
    );
    assert!(
        !o.status.success() && stderr(&o).contains("INCLANGL"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("bad.tdx").exists() && !d.join("bad.csv").exists());
}

/// `bristle fmu`: the archive (its entries, a description whose value references are
/// unique and whose GUID the settings carry, the same bytes twice) from a stand-in library,
/// and the refusals — a bad parameter file, a grid out of range, a missing library — with
/// no file written.
#[test]
fn the_fmu_archive_and_its_refusals() {
    let dir = tmpdir("fmu");
    let lib = dir.join("libstand_in.so");
    std::fs::write(&lib, b"not a library: packed as it is").unwrap();
    let libarg = lib.to_str().unwrap();
    let ok = in_dir(
        &dir,
        &[
            "fmu",
            "--out",
            "a.fmu",
            "--library",
            libarg,
            "--inputs",
            "kinematics",
        ],
    );
    assert!(ok.status.success(), "{}", stderr(&ok));
    let again = in_dir(
        &dir,
        &[
            "fmu",
            "--out",
            "b.fmu",
            "--library",
            libarg,
            "--inputs",
            "kinematics",
        ],
    );
    assert!(again.status.success());
    let bytes = std::fs::read(dir.join("a.fmu")).unwrap();
    assert_eq!(
        bytes,
        std::fs::read(dir.join("b.fmu")).unwrap(),
        "deterministic"
    );
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut names: Vec<String> = z.file_names().map(|n| n.unwrap().to_string()).collect();
    names.sort();
    let so = format!(
        "binaries/linux64/bristle_tire{}",
        std::env::consts::DLL_SUFFIX
    );
    let mut want = vec![
        "documentation/index.html".to_string(),
        "modelDescription.xml".into(),
        "resources/fmu.toml".into(),
        "resources/params.toml".into(),
        so.clone(),
    ];
    want.sort();
    assert_eq!(names, want);
    let read = |z: &mut zip::ZipArchive<_>, n: &str| {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut z.by_name(n).unwrap(), &mut s).unwrap();
        s
    };
    let xml = read(&mut z, "modelDescription.xml");
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
    let guid = root.attribute("guid").unwrap();
    assert!(read(&mut z, "resources/fmu.toml").contains(&format!("guid = \"{guid}\"")));
    let vars: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .collect();
    let mut vrs: Vec<&str> = vars
        .iter()
        .map(|v| v.attribute("valueReference").unwrap())
        .collect();
    vrs.sort_unstable();
    vrs.dedup();
    assert_eq!(vrs.len(), vars.len());
    let inputs: Vec<&str> = vars
        .iter()
        .filter(|v| v.attribute("causality") == Some("input"))
        .map(|v| v.attribute("name").unwrap())
        .collect();
    assert_eq!(inputs, ["V_cx", "V_cy", "omega", "omega_z", "gamma"]);
    // Refusals: nothing written.
    std::fs::write(dir.join("bad.toml"), "[tread]\nk = -1\n").unwrap();
    for (args, says) in [
        (vec!["--params", "bad.toml"], "tread.k"),
        (vec!["--cells", "1"], "--cells"),
        (vec!["--panels", "0"], "--panels"),
        (vec!["--v-low", "-1"], "--v-low"),
        (vec!["--model", "steady", "--from-steady"], "--from-steady"),
    ] {
        let mut a = vec!["fmu", "--out", "no.fmu", "--library", libarg];
        a.extend(args);
        let o = in_dir(&dir, &a);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(says), "{}: {}", says, stderr(&o));
        assert!(!dir.join("no.fmu").exists());
    }
    let o = in_dir(&dir, &["fmu", "--out", "no.fmu", "--library", "missing.so"]);
    assert!(
        !o.status.success() && stderr(&o).contains("missing.so"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("no.fmu").exists());
    std::fs::remove_dir_all(dir).unwrap();
}
