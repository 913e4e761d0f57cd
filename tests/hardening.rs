//! Outputs never destroy anything, signals leave nothing behind, bad input is refused with
//! its range, and the messages and numbers a user reads are clean. One test (or more) per
//! defect of the hardening issue; each reproduced the defect before the fix.

mod common;

use common::cli::{bin, run_in, stderr as err, words};
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn tmpdir(name: &str) -> common::cli::TestDir {
    common::cli::tmpdir("hard", name)
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

const SMALL: &[&str] = &["--sx", "0:0.1:3", "--sy", "-0.1:0.1:3", "--engine", "cpu"];

fn surface(dir: &Path, extra: &[&str]) -> Output {
    let mut a = vec!["surface"];
    a.extend_from_slice(SMALL);
    a.extend_from_slice(extra);
    run_in(dir, &a)
}

#[cfg(unix)]
#[test]
fn a_symlinked_output_is_followed_and_its_target_replaced() {
    let d = tmpdir("symlink");
    std::fs::create_dir(d.join("data")).unwrap();
    std::fs::write(d.join("data/real.csv"), "old").unwrap();
    std::os::unix::fs::symlink("data/real.csv", d.join("link.csv")).unwrap();
    std::fs::write(d.join("data/pic.svg"), "old").unwrap();
    std::os::unix::fs::symlink("data/pic.svg", d.join("pic.svg")).unwrap();
    let o = surface(&d, &["--out", "link.csv", "--no-plots"]);
    assert!(o.status.success(), "{}", err(&o));
    let link = std::fs::symlink_metadata(d.join("link.csv")).unwrap();
    assert!(link.file_type().is_symlink(), "the link was replaced");
    let text = std::fs::read_to_string(d.join("data/real.csv")).unwrap();
    assert!(text.starts_with("sx,sy,phi"), "{text}");
    let o = run_in(
        &d,
        &[
            "field", "--sx", "0.1", "--sy", "0", "--engine", "cpu", "--out", "f.csv", "--svg",
            "pic.svg",
        ],
    );
    assert!(o.status.success(), "{}", err(&o));
    assert!(std::fs::symlink_metadata(d.join("pic.svg"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(d.join("data/pic.svg"))
        .unwrap()
        .contains("<svg"));
    // No temporary file is left beside either.
    assert!(names(&d.join("data")).iter().all(|n| !n.ends_with(".tmp")));
    let _ = std::fs::remove_dir_all(&d);
}

#[cfg(unix)]
fn mkfifo(p: &Path) {
    let st = Command::new("mkfifo").arg(p).status().expect("mkfifo");
    assert!(st.success());
}

#[cfg(unix)]
#[test]
fn a_fifo_is_written_through_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let d = tmpdir("fifo");
    let fifo = d.join("out.csv");
    mkfifo(&fifo);
    // A second name of the FIFO outside the directory, to release a blocked reader.
    let keep = tmpdir("fifo-keep");
    std::fs::hard_link(&fifo, keep.join("fifo")).unwrap();
    let reader = {
        let f = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(f).unwrap())
    };
    let o = surface(&d, &["--out", "out.csv"]);
    assert!(o.status.success(), "{}", err(&o));
    // If bristle never opened the FIFO (it replaced it), release the reader instead of
    // hanging: it then reads nothing and the test fails.
    let t0 = std::time::Instant::now();
    while !reader.is_finished() && t0.elapsed().as_secs() < 10 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    if !reader.is_finished() {
        let _ = std::fs::OpenOptions::new()
            .write(true)
            .open(keep.join("fifo"));
    }
    let text = reader.join().unwrap();
    assert_eq!(text.lines().count(), 10, "{text}");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // A non-regular output has no sidecar or default plots beside it.
    assert_eq!(names(&d), vec!["out.csv"]);
    // `-` is standard output; /dev/null is written through and left a device.
    let o = surface(&d, &["--out", "-"]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("sx,sy,phi,"));
    let o = surface(&d, &["--out", "/dev/stdout"]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("sx,sy,phi,"));
    // /dev/stdout redirected to a regular file: written into, no sidecar or plots in /dev.
    let file = std::fs::File::create(d.join("redirected.csv")).unwrap();
    let o = bin()
        .current_dir(&d)
        .args(words("surface --sx 0:0.1:3 --sy -0.1:0.1:3 --engine cpu"))
        .args(["--out", "/dev/stdout"])
        .stdout(file)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let text = std::fs::read_to_string(d.join("redirected.csv")).unwrap();
    assert_eq!(text.lines().count(), 10, "{text}");
    assert!(!Path::new("/dev/stdout.json").exists() && !Path::new("/dev/stdout_plots").exists());
    std::fs::remove_file(d.join("redirected.csv")).unwrap();
    let o = surface(&d, &["--out", "/dev/null"]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    assert_eq!(names(&d), vec!["out.csv"]);
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&keep);
}

#[test]
fn an_output_equal_to_an_input_is_refused_and_the_input_kept() {
    let d = tmpdir("same");
    let params = "[friction]\nchi = 0.0\n";
    std::fs::write(d.join("p.toml"), params).unwrap();
    std::fs::write(d.join("t.csv"), "s,sigma\n0,0\n0.1,0.05\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "surface", "--params", "p.toml", "--out", "p.toml", "--engine", "cpu",
            ],
            "p.toml",
        ),
        (
            vec![
                "surface", "--params", "p.toml", "--out", "./p.toml", "--engine", "cpu", "--sx",
                "0",
            ],
            "p.toml",
        ),
        (
            vec![
                "field", "--params", "p.toml", "--sx", "0.1", "--sy", "0", "--out", "p.toml",
            ],
            "p.toml",
        ),
        (
            vec![
                "field", "--sx", "0.1", "--sy", "0", "--out", "f.csv", "--svg", "p.toml",
                "--params", "p.toml",
            ],
            "p.toml",
        ),
        (
            words("transient --params p.toml --sx 0.1 --out p.toml"),
            "p.toml",
        ),
        (
            words("transient --sx 1 --input table --table t.csv --out t.csv"),
            "t.csv",
        ),
        // The sidecar of `p.csv` is `p.json`: that too is an output.
        (
            vec![
                "surface", "--params", "p.json", "--out", "p.csv", "--engine", "cpu", "--sx", "0",
            ],
            "p.json",
        ),
    ];
    std::fs::write(d.join("p.json"), params).unwrap();
    for (args, input) in &cases {
        let before = std::fs::read(d.join(input)).unwrap();
        let o = run_in(&d, args);
        assert!(!o.status.success(), "{args:?} succeeded");
        let e = err(&o);
        assert!(
            e.contains("same file") && e.contains(input),
            "{args:?}: {e}"
        );
        assert_eq!(std::fs::read(d.join(input)).unwrap(), before, "{args:?}");
    }
    // Two outputs that are one file: refused before anything is written.
    let o = run_in(
        &d,
        &[
            "field", "--sx", "0.1", "--sy", "0", "--out", "f.svg", "--svg", "f.svg",
        ],
    );
    assert!(!o.status.success());
    assert!(err(&o).contains("same file"), "{}", err(&o));
    assert_eq!(names(&d), vec!["p.json", "p.toml", "t.csv"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_plot_directory_holds_exactly_the_plots_of_the_last_run() {
    let d = tmpdir("stale");
    // A full grid writes every plot; a single σy value supports fewer.
    let o = surface(&d, &["--out", "s.csv"]);
    assert!(o.status.success(), "{}", err(&o));
    let first = names(&d.join("s_plots"));
    std::fs::write(d.join("s_plots/notes.txt"), "mine").unwrap();
    let one_row = [
        "surface",
        "--sx",
        "-0.2:0.2:5",
        "--sy",
        "0.05",
        "--engine",
        "cpu",
    ];
    let o = run_in(&d, &[&one_row[..], &["--out", "s.csv"]].concat());
    assert!(o.status.success(), "{}", err(&o));
    // The same grid into an empty directory: the plots that run alone writes.
    let fresh = tmpdir("stale-fresh");
    let o = run_in(&fresh, &[&one_row[..], &["--out", "s.csv"]].concat());
    assert!(o.status.success());
    let mut expect = names(&fresh.join("s_plots"));
    assert!(expect.len() < first.len(), "{expect:?} vs {first:?}");
    expect.push("notes.txt".into()); // not a plot of ours: left alone
    expect.sort();
    assert_eq!(names(&d.join("s_plots")), expect);
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&fresh);
}

#[cfg(unix)]
#[test]
fn sigterm_and_sighup_leave_no_file() {
    // SIGINT is tested with the surface (tests/surface.rs).
    for sig in ["TERM", "HUP"] {
        let d = tmpdir(&format!("sig-{sig}"));
        let mut child = bin()
            .current_dir(&d)
            .args(words("surface --sx -0.3:0.3:400 --sy -0.3:0.3:400 --phi 0.5 --engine cpu --chunk 256 --out big.csv"))
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the run is under way (its temporary file and plot staging exist).
        let t0 = std::time::Instant::now();
        while names(&d).len() < 2 && t0.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        assert!(
            names(&d).len() >= 2,
            "the run did not start: {:?}",
            names(&d)
        );
        let st = Command::new("kill")
            .args([format!("-{sig}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(st.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "SIG{sig}");
        assert!(names(&d).is_empty(), "SIG{sig} left {:?}", names(&d));
        let _ = std::fs::remove_dir_all(&d);
    }
}

/// A general-transient run estimated at more than a minute on the CPU says so, with its
/// estimate, before it starts (`--cells 100000` over 0.3 m: about 2 days; it was accepted
/// without a word), and so does a long batch (16 step heights over 10 m); stopped at once,
/// they leave nothing.
#[cfg(unix)]
#[test]
fn a_long_general_run_says_its_estimate_first() {
    use std::io::Read;
    let runs = [
        (
            "transient --model general --sx 0.1 --distance 0.3 --cells 100000 --engine cpu --out g.csv",
            "days on one core",
        ),
        (
            "transient --model general --sy 0.1 --values 0.05:0.2:16 --distance 10 --engine cpu --out b.csv",
            "for its 16 cases",
        ),
    ];
    for (line, needle) in runs {
        let d = tmpdir("long-run");
        let mut child = bin()
            .current_dir(&d)
            .args(words(line))
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut err = child.stderr.take().unwrap();
        let mut seen = Vec::new();
        let mut buf = [0u8; 4096];
        let t0 = std::time::Instant::now();
        while !String::from_utf8_lossy(&seen).contains("Ctrl-C") && t0.elapsed().as_secs() < 60 {
            let n = err.read(&mut buf).unwrap();
            if n == 0 {
                break;
            }
            seen.extend_from_slice(&buf[..n]);
        }
        let _ = Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status();
        let _ = child.wait();
        let msg = String::from_utf8_lossy(&seen);
        assert!(
            msg.contains("estimated at about") && msg.contains(needle),
            "{line}: {msg}"
        );
        assert!(names(&d).is_empty(), "{line}: {:?}", names(&d));
        let _ = std::fs::remove_dir_all(&d);
    }
}

#[test]
fn concurrent_runs_leave_one_runs_complete_set() {
    let d = tmpdir("concurrent");
    for round in 0..8 {
        // Two runs of equal cost on one --out: the first supports every plot, the second
        // (one σy value) fewer.
        let spawn = |sx: &str, sy: &str| {
            bin()
                .current_dir(&d)
                .args([
                    "surface", "--sx", sx, "--sy", sy, "--engine", "cpu", "--out", "o.csv",
                ])
                .stderr(Stdio::null())
                .spawn()
                .unwrap()
        };
        let a = spawn("-0.3:0.3:31", "-0.3:0.3:31");
        let b = spawn("-0.3:0.3:962", "0.05");
        assert!(a.wait_with_output().unwrap().status.success());
        assert!(b.wait_with_output().unwrap().status.success());
        let rows = std::fs::read_to_string(d.join("o.csv"))
            .unwrap()
            .lines()
            .count()
            - 1;
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("o.json")).unwrap()).unwrap();
        assert_eq!(
            meta["rows"].as_u64().unwrap() as usize,
            rows,
            "round {round}"
        );
        let plots = names(&d.join("o_plots")).len();
        // The 31 x 31 grid supports all 7 plots, the single-σy one (as costly) fewer.
        if rows == 961 {
            assert_eq!(plots, 7, "round {round}");
        } else {
            assert_eq!(rows, 962);
            assert!(plots < 7, "round {round}: {plots}");
        }
        assert!(
            names(&d).iter().all(|n| !n.contains(".tmp")),
            "{:?}",
            names(&d)
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn inputs_that_would_overflow_are_refused_with_their_range() {
    let d = tmpdir("ranges");
    std::fs::write(d.join("cr.toml"), "[wheel]\nc_r = 1e308\n").unwrap();
    std::fs::write(d.join("w.toml"), "[carcass]\nwx = 1e-300\nwy = 1e-300\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["solve", "--sx", "1e154", "--sy", "1e154", "--phi", "1"],
            "`sx`",
        ),
        (
            vec!["solve", "--sx", "0", "--sy", "0", "--phi", "1e155"],
            "`phi",
        ),
        (
            vec!["solve", "--params", "cr.toml", "--sx", "0.1", "--sy", "0"],
            "wheel.c_r",
        ),
        (
            vec!["solve", "--params", "w.toml", "--sx", "0.1", "--sy", "0"],
            "carcass.wx",
        ),
        (
            words("surface --kappa 0:0.99999999:3 --sy 0 --out k.csv"),
            "`sx`",
        ),
        (vec!["transient", "--sx", "1e300", "--out", "t.csv"], "step"),
    ];
    for (args, name) in &cases {
        let mut a = args.clone();
        a.extend(["--engine", "cpu"]);
        let o = run_in(&d, &a);
        let e = err(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.contains(name) && e.contains("allowed"), "{args:?}: {e}");
        assert!(!e.contains("internal error"), "{args:?}: {e}");
        assert!(
            e.len() < 400,
            "{args:?}: the message is {} characters",
            e.len()
        );
    }
    assert_eq!(names(&d), vec!["cr.toml", "w.toml"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn aliased_sine_inputs_are_refused() {
    let d = tmpdir("alias");
    std::fs::write(d.join("chi0.toml"), "[friction]\nchi = 0.0\n").unwrap();
    for args in [
        words("transient --model nonlinear --sy 0.05 --input sine --wavelength 1e-9 --distance 1"),
        // ds = 2a/cells = 0.75 mm: the sweep's shortest wavelength is below two steps.
        words("transient --model linear --sy 0.05 --input sine --wavelength 0.001:1:5"),
        words("transient --model full-patch --params chi0.toml --sy 0.05 --input sine --wavelength 0.001:1:3"),
    ] {
        let mut a = args.clone();
        a.extend(["--engine", "cpu", "--out", "s.csv"]);
        let o = run_in(&d, &a);
        let e = err(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
        assert!(
            e.contains("wavelength") && e.contains("two steps"),
            "{args:?}: {e}"
        );
    }
    // A batch draws no picture: --svg is refused, not silently ignored.
    let o = run_in(
        &d,
        &words("transient --model linear --sx 0.05 --values 0.01:0.05:3 --svg b.svg --out b.csv"),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err(&o).contains("--svg and --report show one run"),
        "{}",
        err(&o)
    );
    // Two steps per period is the limit: 2 ds = 1.5 mm passes.
    let o = run_in(
        &d,
        &words("transient --model linear --sy 0.05 --input sine --wavelength 0.0015 --distance 0.01 --engine cpu --out s.csv"),
    );
    assert!(o.status.success(), "{}", err(&o));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn keys_required_together_say_so() {
    let d = tmpdir("keys");
    for (text, want) in [
        ("[tread]\nkx = 1e7\n", "tread.ky"),
        ("[tread]\nky = 1e7\n", "tread.kx"),
        ("[patch]\nn = 4\n", "superellipse"),
    ] {
        std::fs::write(d.join("p.toml"), text).unwrap();
        let o = run_in(
            &d,
            &["solve", "--params", "p.toml", "--sx", "0.1", "--sy", "0"],
        );
        let e = err(&o);
        assert!(!o.status.success());
        assert!(
            e.contains(want) && !e.contains("mutually exclusive"),
            "{text}: {e}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn gpu_fallbacks_are_reported() {
    // llvmpipe caps the work of one invocation: this point (the spin case of the GPU tests'
    // fallback test, algebraic sliding model, 200 steps) is beyond it and is handed to the
    // CPU. On hardware that finishes it there is nothing to report.
    let d = tmpdir("fallback");
    std::fs::write(
        d.join("p.toml"),
        "[patch]\nshape = \"ellipse\"\na = 0.07614551019524102\nb = 0.07210993555035161\n\
         [pressure]\np0 = 368606.2201968733\n[friction]\nmu0 = 0.7305094235812839\n\
         chi = 0.03369208257394457\n[tread]\nkx = 23415319.346943468\nky = 40287741.58469207\n",
    )
    .unwrap();
    let (sx, sy, phi) = (0.3 * 1.4f64.sin(), 0.3 * 2.6f64.cos(), 4.0 * 0.74f64.sin());
    let (sx, sy, phi) = (sx.to_string(), sy.to_string(), phi.to_string());
    let args = [
        "solve",
        "--params",
        "p.toml",
        "--sx",
        &sx,
        "--sy",
        &sy,
        "--phi",
        &phi,
        "--engine",
        "gpu",
        "--steps",
        "200",
        "--sliding-model",
        "algebraic",
    ];
    let o = run_in(&d, &args);
    let ran = o.status.success().then_some(()).ok_or_else(|| err(&o));
    require_gpu!(common::Need::Adapter, ran);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fb = v["cpu_fallback_points"].as_u64().unwrap();
    if v["device"].as_str().unwrap().contains("llvmpipe") {
        assert_eq!(fb, 1, "{v}");
        assert!(err(&o).contains("solved by the CPU engine"), "{}", err(&o));
    }
    assert_eq!(v["engine"], if fb > 0 { "cpu" } else { "gpu" }, "{v}");
    // The surface's sidecar counts them too.
    let mut a: Vec<&str> = args.to_vec();
    a[0] = "surface";
    a.extend(["--out", "s.csv", "--no-plots"]);
    let o = run_in(&d, &a);
    assert!(o.status.success(), "{}", err(&o));
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s.json")).unwrap()).unwrap();
    assert_eq!(meta["cpu_fallback_points"].as_u64().unwrap(), fb, "{meta}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn numbers_and_words_are_clean() {
    let d = tmpdir("format");
    let o = run_in(
        &d,
        &words("surface --sx 1e-300 --sy -0.3:0.3:61 --engine cpu --out a.csv --no-plots"),
    );
    assert!(o.status.success(), "{}", err(&o));
    let text = std::fs::read_to_string(d.join("a.csv")).unwrap();
    for line in text.lines().skip(1) {
        for f in line.split(',') {
            assert!(f.len() <= 24, "field `{f}`");
            assert!(f != "-0" && f != "-0.0", "negative zero in `{line}`");
        }
    }
    let sy: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(sy[2], "-0.28");
    assert_eq!(sy[36], "0.06");
    assert_eq!(sy[30], "0");
    let o = run_in(
        &d,
        &words("surface --sx 0.1 --sy 0 --engine cpu --out b.csv --no-plots"),
    );
    assert!(err(&o).contains("1 point on"), "{}", err(&o));
    assert!(!err(&o).contains("bristle: 1 points"));
    let o = run_in(
        &d,
        &words("surface --sx 0:0.1:2 --alpha-deg 0:2:2 --gamma-deg 0:5:2 --engine cpu --out c.csv --no-plots"),
    );
    assert!(o.status.success(), "{}", err(&o));
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("c.json")).unwrap()).unwrap();
    let head = std::fs::read_to_string(d.join("c.csv")).unwrap();
    for key in ["alpha_deg", "gamma_deg"] {
        assert!(meta["grid"].get(key).is_some(), "{}", meta["grid"]);
        assert!(head.lines().next().unwrap().contains(key));
    }
    // No trail where Fy is numerical noise (anisotropic tread, pure σx).
    std::fs::write(d.join("an.toml"), "[tread]\nkx = 3e7\nky = 1.5e7\n").unwrap();
    let o = run_in(
        &d,
        &[
            "solve", "--params", "an.toml", "--sx", "0.3", "--sy", "0", "--engine", "cpu",
        ],
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["trail"].is_null(), "{v}");
    let o = run_in(
        &d,
        &[
            "solve", "--sx", "0.1", "--sy", "0", "--engine", "cpu", "--format", "table",
        ],
    );
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(!t.contains("-0.000000"), "{t}");
    // A transient's last sample does not pass --distance.
    let o = run_in(
        &d,
        &words("transient --model linear --sx 0.1 --distance 0.5 --out t.csv"),
    );
    assert!(o.status.success(), "{}", err(&o));
    let t = std::fs::read_to_string(d.join("t.csv")).unwrap();
    let last: f64 = t
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(last <= 0.5 && last > 0.5 - 0.00075, "{last}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_driver_probe_prints_nothing_without_xdg_runtime_dir() {
    let o = bin()
        .arg("info")
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", err(&o));
    assert!(!err(&o).contains("XDG_RUNTIME_DIR"), "{}", err(&o));
    let o = bin()
        .args(["solve", "--sx", "0.1", "--sy", "0"])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    assert!(!err(&o).contains("XDG_RUNTIME_DIR"), "{}", err(&o));
}

#[test]
fn user_facing_text_points_only_at_files_in_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut texts = vec![std::fs::read_to_string(root.join("README.md")).unwrap()];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        texts.push(std::fs::read_to_string(e.unwrap().path()).unwrap());
    }
    for cmd in [
        "",
        "solve",
        "field",
        "surface",
        "transient",
        "params",
        "info",
        "fmu",
    ] {
        let mut c = bin();
        if !cmd.is_empty() {
            c.arg(cmd);
        }
        let o = c.arg("--help").output().unwrap();
        texts.push(String::from_utf8_lossy(&o.stdout).into_owned());
    }
    for t in &texts {
        assert!(
            !t.contains("DESIGN"),
            "a text cites DESIGN: {}",
            &t[..t.len().min(200)]
        );
        assert!(!t.contains("shared/"), "a text points at shared/");
    }
    // Every file a README example reads is made by an earlier line of the example.
    let readme = &texts[0];
    for (i, line) in readme.lines().enumerate() {
        for flag in ["--table ", "--params ", "--speed-table "] {
            if let Some(pos) = line.find(flag) {
                let file = line[pos + flag.len()..].split_whitespace().next().unwrap();
                if file.starts_with('F') || file.starts_with('<') {
                    continue; // a placeholder such as FILE
                }
                let before: String = readme.lines().take(i).collect::<Vec<_>>().join("\n");
                assert!(
                    before.contains(&format!("> {file}")),
                    "README line {}: `{file}` is read but never made",
                    i + 1
                );
            }
        }
    }
}

/// Writes that cannot succeed fail: with standard output closed (`>&-`; the standard library
/// then hands the process /dev/null, read-write, and would report every write done) or full
/// (/dev/full), every subcommand that writes there exits non-zero with a message naming
/// standard output, and leaves no file behind; a redirect to /dev/null is a normal run.
#[cfg(target_os = "linux")]
#[test]
fn writes_to_a_closed_or_full_stdout_fail() {
    let exe = env!("CARGO_BIN_EXE_bristle");
    let runs = [
        "params",
        "info",
        "solve --sx 0.1 --sy 0.05 --engine cpu",
        "characterize --engine cpu",
        "transient --model linear --sx 0.1 --distance 0.05 --out -",
        "field --sx 0.1 --sy 0.05 --engine cpu --out -",
        "surface --sx -0.1:0.1:3 --sy 0 --engine cpu --out -",
    ];
    for line in runs {
        let d = tmpdir(&format!("stdout-{}", line.split(' ').next().unwrap()));
        let closed = Command::new("sh")
            .current_dir(&d)
            .arg("-c")
            .arg("exec \"$0\" \"$@\" >&-")
            .arg(exe)
            .args(words(line))
            .output()
            .unwrap();
        // A refusal: non-zero, the message, no file.
        let refused = |o: &Output, how: &str, needle: &str| {
            let msg = err(o);
            assert_ne!(o.status.code(), Some(0), "{line} ({how}): {msg}");
            assert!(msg.contains(needle), "{line} ({how}): {msg}");
            assert!(names(&d).is_empty(), "{line} ({how}) left {:?}", names(&d));
        };
        // The run with its standard output on a device.
        let into = |dev: &str| {
            let f = std::fs::OpenOptions::new().write(true).open(dev).unwrap();
            let cmd = bin().current_dir(&d).args(words(line)).stdout(f).output();
            cmd.unwrap()
        };
        refused(&closed, "closed", "standard output is closed");
        refused(
            &into("/dev/full"),
            "full",
            "cannot write to standard output",
        );
        let o = into("/dev/null");
        assert_eq!(o.status.code(), Some(0), "{line} (/dev/null): {}", err(&o));
        let _ = std::fs::remove_dir_all(&d);
    }
}

/// A write that fails on the disk (here a file-size limit, `ulimit -f`, with SIGXFSZ ignored:
/// the write fails as on a full disk) names the user's file, never the hidden temporary or
/// plot staging it was going to — the CSV and a plot alike — and leaves nothing behind.
#[cfg(target_os = "linux")]
#[test]
fn a_failed_disk_write_names_the_users_file() {
    let exe = env!("CARGO_BIN_EXE_bristle");
    // Blocks of 512 (dash) or 1024 bytes (bash): 12 of them pass the 1.9 kB CSV and stop a
    // plot (the largest is 16 kB); 1 stops the 61 kB CSV.
    let runs = [
        (
            "12",
            "surface --sx=-0.1:0.1:4 --sy 0:0.1:3 --phi 0 --engine cpu --out s.csv --plots pl",
            "`pl/",
        ),
        (
            "1",
            "surface --sx=-0.1:0.1:20 --sy 0:0.1:20 --phi 0 --engine cpu --out s.csv --no-plots",
            "`s.csv`",
        ),
    ];
    for (blocks, line, named) in runs {
        let d = tmpdir("disk-write");
        let o = Command::new("sh")
            .current_dir(&d)
            .env("BRISTLE_CACHE_DIR", "")
            .arg("-c")
            .arg(format!(
                "trap '' XFSZ; ulimit -f {blocks}; exec \"$0\" \"$@\""
            ))
            .arg(exe)
            .args(words(line))
            .output()
            .unwrap();
        let msg = err(&o);
        assert_eq!(o.status.code(), Some(1), "{line}: {msg}");
        assert!(
            msg.contains(named) && !msg.contains(".tmp"),
            "{line}: {msg}"
        );
        assert!(names(&d).is_empty(), "{line} left {:?}", names(&d));
        let _ = std::fs::remove_dir_all(&d);
    }
}

/// The temporaries a killed run leaves (SIGKILL gives no chance to remove them) are removed by
/// the next run on the same target: the hidden `.NAME.PID.N.tmp` file and plot staging of a
/// process that no longer exists — and nothing else (a live process's, another name's, a
/// non-hidden or differently ended name, a symlink's target all stay).
#[cfg(target_os = "linux")]
#[test]
fn a_killed_runs_temporaries_are_removed_by_the_next_run() {
    let d = tmpdir("killed");
    // A process id that does not exist now (the highest below pid_max without /proc/PID).
    let max: u32 = std::fs::read_to_string("/proc/sys/kernel/pid_max")
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or(32768);
    let dead = (2..max)
        .rev()
        .find(|p| !Path::new(&format!("/proc/{p}")).exists())
        .unwrap();
    let stale = [
        format!(".s.csv.{dead}.0.tmp"),
        format!(".s.json.{dead}.1.tmp"),
    ];
    for f in &stale {
        std::fs::write(d.join(f), "half a run").unwrap();
    }
    let staging = d.join(format!(".s_plots.{dead}.2.tmp"));
    std::fs::create_dir(&staging).unwrap();
    std::fs::write(staging.join("fx_vs_sx.svg"), "<svg/>").unwrap();
    // Kept: init's (alive), another target's, not hidden, another ending, and a link whose
    // target is a file of the user's.
    let keep = [
        ".s.csv.1.0.tmp".to_string(),
        format!(".t.csv.{dead}.0.tmp"),
        format!("s.csv.{dead}.0.tmp"),
        format!(".s.csv.{dead}.0.tmp.bak"),
        format!(".s.csv.{dead}.x.tmp"),
        "mine.txt".to_string(),
    ];
    for f in &keep {
        std::fs::write(d.join(f), "keep").unwrap();
    }
    std::os::unix::fs::symlink("mine.txt", d.join(format!(".s.csv.{dead}.3.tmp"))).unwrap();
    let o = surface(&d, &["--out", "s.csv"]);
    assert!(o.status.success(), "{}", err(&o));
    let left = names(&d);
    for f in &stale {
        assert!(!left.contains(f), "{f} left: {left:?}");
    }
    assert!(
        !staging.exists(),
        "the plot staging of the killed run is left"
    );
    for f in &keep {
        assert!(left.contains(f), "{f} removed: {left:?}");
    }
    assert_eq!(std::fs::read_to_string(d.join("mine.txt")).unwrap(), "keep");
    assert!(
        left.contains(&format!(".s.csv.{dead}.3.tmp")),
        "the symlink was removed"
    );
    assert!(left.contains(&"s.csv".to_string()) && left.contains(&"s_plots".to_string()));
    let _ = std::fs::remove_dir_all(&d);
}

/// A signal after rows went to standard output says so (they cannot be taken back), where a
/// signal before them says that nothing was written.
#[cfg(unix)]
#[test]
fn an_interrupt_says_what_standard_output_already_has() {
    use std::io::Read;
    let d = tmpdir("interrupt-stdout");
    let o = run_in(&d, &["characterize", "--tir", "t.tir", "--engine", "cpu"]);
    assert!(o.status.success(), "{}", err(&o));
    let mut child = bin()
        .current_dir(&d)
        .args(words(
            "mf-eval --tir t.tir --kappa -0.9:0.9:100000 --alpha-deg -10:10:50",
        ))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The first bytes arrive once every point has been checked; the pipe then fills and
    // the run waits on it.
    let mut first = [0u8; 64];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    assert!(first.starts_with(b"kappa,sl,"));
    let st = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130));
    let msg = err(&o);
    assert!(
        msg.contains("lines already written to standard output")
            && !msg.contains("no output written"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Messages name the key the user wrote (`k = nan` is `tread.k`, not `tread.kx`) and quote
/// at most ~80 characters of a user's value (a 5 MB string in a parameter file, a 3 MB
/// number in a property file, a 200-character unknown key: a line of stderr each).
#[test]
fn messages_name_the_key_written_and_quote_little() {
    let d = tmpdir("messages");
    let params = run_in(&d, &["params"]);
    let text = String::from_utf8(params.stdout).unwrap();
    let k = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("k ") || l.starts_with("k=") {
                "k = nan".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(k.contains("k = nan"), "the default file has no `k`");
    std::fs::write(d.join("k.toml"), &k).unwrap();
    let huge = text.replacen(
        "[patch]",
        &format!("[patch]\ncomment = \"{}\"", "z".repeat(5_000_000)),
        1,
    );
    std::fs::write(d.join("huge.toml"), huge).unwrap();
    let key = text.replacen("[tread]", &format!("[tread]\n{} = 1", "q".repeat(200)), 1);
    std::fs::write(d.join("key.toml"), key).unwrap();
    let shape = text.replacen(
        "shape = \"rectangle\"",
        &format!("shape = \"{}\"", "x".repeat(300)),
        1,
    );
    std::fs::write(d.join("shape.toml"), shape).unwrap();
    for (file, needle) in [
        ("k.toml", "parameter `tread.k` = NaN"),
        ("huge.toml", "(5000012 characters)"),
        ("key.toml", "(200 characters)"),
        ("shape.toml", "(300 characters)"),
    ] {
        let o = run_in(&d, &["solve", "--params", file, "--sx", "0.1", "--sy", "0"]);
        let msg = err(&o);
        assert!(!o.status.success(), "{file}");
        assert!(msg.contains(needle), "{file}: {msg}");
        assert!(msg.len() < 1000, "{file}: {} bytes of stderr", msg.len());
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Snapshot distances that fall on one step are one snapshot (one field, one picture), and
/// a run whose snapshots would keep more than `--max-memory` (2 GB) is refused before it
/// allocates or writes anything, with its estimate.
#[test]
fn snapshots_are_merged_by_step_and_bounded() {
    let d = tmpdir("snapshots");
    // h = 2a/200 = 0.75 mm on the default tire: 0.015 and 0.0152 fall on step 20, 0.03 and
    // 0.0301 on step 40.
    let o = run_in(
        &d,
        &words("transient --model general --sx 0.1 --distance 0.04 --snapshots 0.015,0.0152,0.03,0.0301 --out t.csv --svg t.svg --engine cpu"),
    );
    assert!(o.status.success(), "{}", err(&o));
    let field = std::fs::read_to_string(d.join("t_field.csv")).unwrap();
    let mut steps: Vec<&str> = field
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    steps.dedup();
    assert_eq!(
        steps,
        ["0.015", "0.03"],
        "{:?}",
        &steps[..steps.len().min(5)]
    );
    let svgs: Vec<String> = names(&d)
        .into_iter()
        .filter(|n| n.starts_with("t_field_"))
        .collect();
    assert_eq!(svgs, ["t_field_1.svg", "t_field_2.svg"]);
    // 4001 distinct steps of 9648 nodes: refused, nothing written.
    let e = tmpdir("snapshots-many");
    let many: Vec<String> = (1..=10_000)
        .map(|i| format!("{:.4}", 0.0003 * i as f64))
        .collect();
    let o = run_in(
        &e,
        &[
            "transient",
            "--model",
            "general",
            "--sx",
            "0.1",
            "--distance",
            "3",
            "--snapshots",
            &many.join(","),
            "--out",
            "t.csv",
        ],
    );
    assert!(!o.status.success());
    assert!(
        err(&o).contains("field points") && err(&o).contains("over the limit of 2.0 GB"),
        "{}",
        err(&o)
    );
    assert!(names(&e).is_empty(), "{:?}", names(&e));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&e);
}

/// Every request that keeps its results is estimated before it runs and refused over
/// `--max-memory` (2 GB by default) with its estimate, writing nothing: a step batch (10^5
/// heights: 66.7e6 rows, 4.3 GB), a sine sweep (100 wavelengths to 100 m of the full patch:
/// 100 traces of 6.7e6 samples, 37.3 GB; it ran on for minutes, growing), every model on one
/// long history, a field over 100 loads. The flag moves the limit: a small batch that runs
/// by default is refused under 1 kB, with the same estimate; a bad limit is refused by name.
#[test]
fn requests_are_bounded_in_memory_before_they_run() {
    let d = tmpdir("memory-bound");
    std::fs::write(d.join("chi0.toml"), "[friction]\nchi = 0.0\n").unwrap();
    std::fs::write(
        d.join("load.toml"),
        run_in(&d, &["params", "--load"]).stdout,
    )
    .unwrap();
    let refused = [
        ("transient --model linear --sx 0.1 --values 0:0.1:100000 --out v.csv", "66700000 rows"),
        ("transient --params chi0.toml --model full-patch --input sine --sy 0.01 --wavelength 1:100:100 --cells 2000 --out s.csv", "100 traces at once of up to 6666667 samples"),
        ("transient --model all --sx 0.1 --distance 70 --cells 20000 --out a.csv", "4 models x 9333334 samples"),
        ("field --params load.toml --sx 0.1 --sy 0 --nx 2000 --ny 2000 --fz 1000:5000:100 --out f.csv", "400000000 field points"),
        ("transient --model linear --sx 0.1 --values 0:0.1:3 --distance 0.05 --out v.csv --max-memory 1e-6", "3 step heights x 1 models x 67 samples: 201 rows"),
        ("transient --model general --sx 0.1 --distance 0.05 --out g.csv --max-memory 1e-6", "trace of 67 samples"),
    ];
    for (line, needle) in refused {
        let o = run_in(&d, &words(line));
        assert!(!o.status.success(), "{line}");
        let m = err(&o);
        assert!(
            m.contains(needle)
                && m.contains("in memory, over the limit of")
                && m.contains("--max-memory"),
            "{line}: {m}"
        );
        assert!(!m.contains("panicked") && m.len() < 600, "{line}: {m}");
    }
    let o = run_in(
        &d,
        &words("transient --model linear --sx 0.1 --values 0:0.1:3 --distance 0.05 --out v.csv"),
    );
    assert!(o.status.success(), "{}", err(&o));
    for bad in ["0", "-3", "nan", "inf"] {
        let o = run_in(
            &d,
            &words(&format!(
                "transient --model linear --sx 0.1 --distance 0.05 --out w.csv --max-memory={bad}"
            )),
        );
        assert!(
            !o.status.success() && err(&o).contains("--max-memory"),
            "{bad}: {}",
            err(&o)
        );
    }
    let mut left = names(&d);
    left.sort();
    assert_eq!(
        left,
        ["chi0.toml", "load.toml", "v.csv"],
        "only the run that passed wrote"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// One reader for every table: a byte-order mark and CRLF accepted (`--history`, `--table`,
/// `--speed-table` alike); a duplicated column, a cell that is not a number, a row of the
/// wrong width refused naming the line and the column; speeds beyond 500 m/s refused;
/// `--table` without `--input table` refused instead of ignored. No output in any refusal.
#[test]
fn tables_are_read_alike_and_completely() {
    let d = tmpdir("tables");
    let put = |name: &str, bytes: &[u8]| std::fs::write(d.join(name), bytes).unwrap();
    put("bom_h.csv", b"\xef\xbb\xbfs,sx\r\n0,0\r\n0.1,0.1\r\n");
    put("bom_t.csv", b"\xef\xbb\xbfs,sigma\r\n0,0\r\n0.1,0.1\r\n");
    put("bom_v.csv", b"\xef\xbb\xbft,v\r\n0,10\r\n1,20\r\n");
    put("dup.csv", b"s,sy,sy\n0,0,0\n0.1,0.1,0.1\n");
    put("cell.csv", b"s,sigma\n0,0\n0.1,0.1\n0.2,abc\n");
    put("wide.csv", b"0,0\n0.1,0.1,7\n");
    put("fast.csv", b"t,v\n0,1e300\n");
    let ok = [
        "transient --model general --history bom_h.csv --distance 0.05 --engine cpu --out a.csv",
        "transient --model linear --sx 1 --input table --table bom_t.csv --distance 0.05 --out b.csv",
        "transient --model linear --sx 0.1 --speed-table bom_v.csv --distance 0.05 --out c.csv",
    ];
    for line in ok {
        let o = run_in(&d, &words(line));
        assert!(o.status.success(), "{line}: {}", err(&o));
    }
    let before = names(&d);
    let bad = [
        ("transient --model general --history dup.csv --distance 0.05 --out x.csv", "column `sy` given twice"),
        ("transient --model linear --sx 1 --input table --table cell.csv --distance 0.05 --out x.csv", "line 4, column `sigma`: `abc`"),
        ("transient --model linear --sx 1 --input table --table wide.csv --distance 0.05 --out x.csv", "line 2: 3 values"),
        ("transient --model linear --sx 0.1 --speed-table fast.csv --distance 0.05 --out x.csv", "at most 500 m/s"),
        ("transient --model linear --sx 1 --table cell.csv --distance 0.05 --out x.csv", "--input table"),
    ];
    for (line, needle) in bad {
        let o = run_in(&d, &words(line));
        assert!(!o.status.success(), "{line}");
        assert!(err(&o).contains(needle), "{line}: {}", err(&o));
    }
    assert_eq!(names(&d), before, "a refusal wrote something");
    let _ = std::fs::remove_dir_all(&d);
}
