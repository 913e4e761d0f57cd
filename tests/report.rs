//! `--report FILE.html`: one self-contained page per run (surface and transient), checked as
//! text (no address, no external file, every part there, the CSV's rows as written) and in
//! a real headless browser (Debian's chromium, which `.ci/run` installs): no console errors,
//! every figure with a size, no sideways scrolling on a phone, printable; its screenshots go
//! to `target/tmp/report/`.

mod common;
use common::cli::words;

use std::path::{Path, PathBuf};

fn tmpdir(name: &str) -> common::cli::TestDir {
    common::cli::tmpdir("report", name)
}

/// Runs bristle in `dir`, expecting success.
fn ok(dir: &Path, args: &[&str]) {
    let o = common::cli::run_in(dir, args);
    assert!(o.status.success(), "{}", common::cli::stderr(&o));
}

/// Self-contained: nothing that names an address or another file.
fn assert_self_contained(html: &str) {
    assert!(!html.contains("http"), "an address in the report");
    for (attr, ok_prefix) in [("src=", "data:"), ("href=", "#")] {
        for part in html.split(attr).skip(1) {
            let v = part.trim_start_matches(['"', '\'']);
            assert!(v.starts_with(ok_prefix), "{attr}{}", &v[..v.len().min(40)]);
        }
    }
    for tag in [
        "<link", "<script", "<iframe", "<object", "<embed", "@import",
    ] {
        assert!(!html.contains(tag), "{tag} in the report");
    }
    for part in html.split("url(").skip(1) {
        assert!(part.starts_with('#'), "url({}", &part[..part.len().min(30)]);
    }
}

/// The cells of the report's CSV table, row by row.
fn table_rows(html: &str) -> Vec<Vec<String>> {
    let table = html
        .split("<table class=\"csv\">")
        .nth(1)
        .and_then(|t| t.split("</table>").next())
        .expect("the CSV table");
    table
        .split("<tr>")
        .skip(1)
        .map(|r| {
            r.split(['<', '>'])
                .collect::<Vec<_>>()
                .windows(2)
                .filter(|w| w[0] == "td" || w[0] == "th")
                .map(|w| w[1].to_string())
                .collect()
        })
        .collect()
}

/// The header and first 20 rows of a CSV, split into cells.
fn csv_head(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .take(21)
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

/// The browser, where there is one: `BRISTLE_CHROMIUM`, else /usr/bin/chromium.
fn chromium() -> Option<PathBuf> {
    let p = std::env::var_os("BRISTLE_CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"));
    p.is_file().then_some(p)
}

/// Opens the report in headless Chromium (tests/browser/check_report.py); without a
/// browser the check is skipped, unless BRISTLE_REQUIRE_BROWSER=1 (CI) makes it a failure.
fn browser_check(report: &Path, name: &str) {
    let Some(exe) = chromium() else {
        assert!(
            std::env::var_os("BRISTLE_REQUIRE_BROWSER").is_none(),
            "BRISTLE_REQUIRE_BROWSER is set and no chromium was found (apt-get install chromium)"
        );
        eprintln!("report: no chromium here: the browser check of {name} is skipped");
        return;
    };
    let out = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("report")
        .join(name);
    let _ = std::fs::remove_dir_all(&out);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser/check_report.py");
    let o = std::process::Command::new("python3")
        .arg(&script)
        .arg(&exe)
        .arg(report)
        .arg(&out)
        .output()
        .expect("run python3");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{name}: {stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!("report {name} in chromium: {stdout}");
    let m: serde_json::Value = serde_json::from_str(stdout.trim()).expect("the check's JSON");
    assert_eq!(m["console_problems"].as_array().map(Vec::len), Some(0));
    assert!(m["pdf_pages"].as_u64().unwrap() >= 1);
    for shot in ["report-desktop.png", "report-phone.png"] {
        let len = std::fs::metadata(out.join(shot))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 10_000, "{name}: {shot} is {len} bytes");
    }
    eprintln!("report {name}: screenshots in {}", out.display());
}

#[test]
fn surface_report_is_whole_self_contained_and_opens_in_a_browser() {
    let d = tmpdir("surface");
    ok(
        &d,
        &words("surface --sx -0.3:0.3:13 --sy -0.2:0.2:9 --phi 0.5 --out s.csv --report r.html --no-plots --engine cpu --quiet"),
    );
    let html = std::fs::read_to_string(d.join("r.html")).unwrap();
    assert_self_contained(&html);
    // Every part, the plots included (--no-plots only leaves out the plot directory).
    for h in [
        "Run",
        "Tire parameters",
        "Grid",
        "Characteristic numbers",
        "Pictures",
        "First rows of the CSV",
    ] {
        assert!(html.contains(&format!("<h2>{h}</h2>")), "section {h}");
    }
    assert!(!d.join("s_plots").exists());
    assert_eq!(html.matches("<figure").count(), 7);
    assert_eq!(html.matches("<svg").count(), 7);
    for s in [
        "cpu",
        "run time",
        "points/s",
        "3360",
        "C_σ, slip stiffness",
        "37800",
    ] {
        assert!(html.contains(s), "{s} missing from the report");
    }
    // The CSV's first rows, as written.
    assert_eq!(table_rows(&html), csv_head(&d.join("s.csv")));
    assert!(html.contains("The first 20 of 117 rows"));
    browser_check(&d.join("r.html"), "surface");
}

#[test]
fn transient_report_has_every_model_picture_and_the_csv() {
    let d = tmpdir("transient");
    // μ0 = μ1, so that the full patch (and its stress pattern) is in the run.
    let params = d.join("p.toml");
    let o = common::cli::run_in(&d, &["params"]);
    let text = String::from_utf8(o.stdout)
        .unwrap()
        .replace("chi = 0.2", "chi = 0.0");
    std::fs::write(&params, text).unwrap();
    ok(
        &d,
        &words("transient --sx 0.1 --model all --params p.toml --out t.csv --report t.html"),
    );
    let html = std::fs::read_to_string(d.join("t.html")).unwrap();
    assert_self_contained(&html);
    assert_eq!(html.matches("<figure").count(), 2, "comparison and pattern");
    for m in ["linear", "semi-nonlinear", "nonlinear", "full-patch"] {
        assert!(html.contains(m), "{m}");
    }
    assert_eq!(table_rows(&html), csv_head(&d.join("t.csv")));
    browser_check(&d.join("t.html"), "transient");
}

#[test]
fn bad_input_leaves_no_report() {
    let d = tmpdir("bad");
    let o = common::cli::run_in(
        &d,
        &words("surface --sx -0.3:0.3:3 --sy nan --out s.csv --report r.html"),
    );
    assert!(!o.status.success());
    assert!(!d.join("r.html").exists() && !d.join("s.csv").exists());
    // A batch has no single run to report.
    let o = common::cli::run_in(
        &d,
        &words("transient --sx 0.1 --values 0.05:0.1:2 --out t.csv --report t.html"),
    );
    assert!(!o.status.success());
    assert!(
        common::cli::stderr(&o).contains("--report"),
        "{}",
        common::cli::stderr(&o)
    );
    assert!(!d.join("t.html").exists() && !d.join("t.csv").exists());
}
