//! The load model (an extension beyond the chapter): the patch, pressure and friction at a
//! load, checked by hand against its relations and the closed forms; the load axis of the
//! surface; bad load models and loads refused.

mod common;

use bristle::analytic;
use bristle::characterize::characterize;
use bristle::engine::{CpuSolver, Solver};
use bristle::model::{Shape, Tire, DEFAULT_PARAMS_LOAD_TOML, DEFAULT_PARAMS_TOML};
use bristle::slip::Slip;
use bristle::steady::Discretization;
use bristle::surface::{Grid, Range, Request, XAxis, YAxis, ZAxis};
use common::cli::{run_in, stderr, tmpdir};
use std::sync::atomic::AtomicBool;

fn loaded(shape: &str) -> Tire {
    let text = DEFAULT_PARAMS_LOAD_TOML.replace("shape = \"rectangle\"", shape);
    Tire::from_toml_str(&text, "<test>").unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Without a `[load]` table the tire is the chapter's; with one, at its own load, the very
/// same numbers (the load model changes nothing there).
#[test]
fn without_a_load_table_nothing_changes_and_fz0_is_the_file() {
    let plain = Tire::from_toml_str(DEFAULT_PARAMS_TOML, "<t>").unwrap();
    assert_eq!(plain, Tire::default());
    assert!(plain.load.is_none());
    let t = loaded("shape = \"rectangle\"");
    let l = t.load.unwrap();
    assert_eq!(l.fz0, plain.fz());
    let at = t.at_load(t.fz()).unwrap();
    assert_eq!(
        (at.a, at.b, at.p0, at.mu0, at.chi),
        (plain.a, plain.b, plain.p0, plain.mu0, plain.chi)
    );
    let disc = Discretization::default();
    let slips = [Slip::new(0.05, -0.1, 2.0), Slip::new(-0.2, 0.03, 0.0)];
    let mut cpu = CpuSolver;
    let a = cpu.solve_batch(&plain, &disc, &slips).unwrap();
    let b = cpu.solve_batch(&at, &disc, &slips).unwrap();
    for (a, b) in a.iter().zip(&b) {
        assert_eq!(
            (a.fx, a.fy, a.mz_d, a.mz, a.fz),
            (b.fx, b.fy, b.mz_d, b.mz, b.fz)
        );
    }
}

/// At 0.5 and 1.5 F_z0, by hand: a = a0 (Fz/Fz0)^na, b = b0 (Fz/Fz0)^nb, p0 from
/// F_z = (2/3) p0 · area ((11.6) rectangle: area 4ab; (11.9) ellipse: π a b), μ0 scaled by
/// 1 + p_μ df_z; and the characteristic numbers at that load are the closed forms at the
/// load's patch: C_σ (11.84)/(11.89), the rectangle's μ_p (11.113), to 1e-6.
#[test]
fn patch_pressure_and_closed_forms_at_half_and_one_and_a_half_fz0() {
    for (shape, area) in [
        ("shape = \"rectangle\"", 4.0),
        ("shape = \"ellipse\"", std::f64::consts::PI),
    ] {
        let t = loaded(shape);
        let (fz0, na, nb, p_mu) = {
            let l = t.load.unwrap();
            (l.fz0, l.na, l.nb, l.p_mu)
        };
        assert_eq!((na, nb, p_mu), (0.63, 0.11, -0.08));
        for ratio in [0.5, 1.5] {
            let fz = ratio * fz0;
            let at = t.at_load(fz).unwrap();
            let a = 0.075 * ratio.powf(0.63);
            let b = 0.056 * ratio.powf(0.11);
            let p0 = 1.5 * fz / (area * a * b);
            let mu0 = 1.0 * (1.0 - 0.08 * (ratio - 1.0));
            assert!(rel(at.a, a) < 1e-14, "{shape} {ratio}: a {}", at.a);
            assert!(rel(at.b, b) < 1e-14, "{shape} {ratio}: b {}", at.b);
            assert!(rel(at.p0, p0) < 1e-14, "{shape} {ratio}: p0 {}", at.p0);
            assert!(rel(at.mu0, mu0) < 1e-14, "{shape} {ratio}: mu0 {}", at.mu0);
            // The load solved is the load asked, to the last bit where p0 can reach it.
            assert!(
                rel(at.fz(), fz) <= f64::EPSILON,
                "{shape}: {} vs {fz}",
                at.fz()
            );
            assert_eq!((at.chi, at.kx, at.wx, at.rr), (t.chi, t.kx, t.wx, t.rr));
            let c = characterize(&at, &Discretization::default()).unwrap();
            let closed = analytic::c_sigma(&at);
            // The closed forms written out at the hand's a, b: rectangle 4 k a² b (11.84),
            // ellipse (8/3) k a² b (11.89).
            let by_hand = if at.shape == Shape::Rectangle {
                4.0 * at.kx * a * a * b
            } else {
                8.0 / 3.0 * at.kx * a * a * b
            };
            assert!(
                rel(closed, by_hand) < 1e-12,
                "{shape}: {closed} vs {by_hand}"
            );
            assert!(
                rel(c.c_sigma, closed) < 1e-6,
                "{shape} {ratio}: C_sigma {}",
                c.c_sigma
            );
            if at.shape == Shape::Rectangle {
                let mu_p = analytic::rect_mu_peak(&at);
                assert!(
                    rel(c.mu_p, mu_p) < 1e-6,
                    "{ratio}: mu_p {} vs {mu_p}",
                    c.mu_p
                );
            }
        }
    }
}

fn grid(fz: Option<Range>) -> Grid {
    Grid {
        x: XAxis::Sigma(Range::parse("sx", "-0.2:0.2:5").unwrap()),
        y: YAxis::AlphaDeg(Range::parse("alpha-deg", "-8:8:5").unwrap()),
        z: ZAxis::Phi(Range::single(0.5)),
        fz,
    }
}

/// Rows of a surface over `grid` (every column but the inputs), with each chunk's tire's load.
fn rows(tire: &Tire, grid: Grid, chunk: usize) -> Vec<(f64, [f64; 5])> {
    let req = Request::new(grid, Discretization::default(), chunk);
    let mut out = Vec::new();
    req.run(
        tire,
        &mut CpuSolver,
        &AtomicBool::new(false),
        |c| {
            for r in c.res {
                out.push((c.tire.fz(), [r.fx, r.fy, r.mz_d, r.mz, r.fz]));
            }
            Ok(())
        },
        |_| {},
    )
    .unwrap();
    out
}

/// The load axis is outermost; each load's rows are the surface of the tire at that load,
/// whatever the chunk; a single load equal to the tire's own gives the rows without an axis,
/// bit for bit.
#[test]
fn the_load_axis_of_a_surface() {
    let t = loaded("shape = \"rectangle\"");
    let plain = rows(&t, grid(None), 7);
    let own = rows(&t, grid(Some(Range::single(t.fz()))), 7);
    assert_eq!(plain, own);
    let loads = Range::parse("fz", "1680:5040:3").unwrap();
    let all = rows(&t, grid(Some(loads)), 11);
    assert_eq!(all, rows(&t, grid(Some(loads)), 1000));
    assert_eq!(all.len(), 3 * 25);
    for (l, fz) in loads.values().into_iter().enumerate() {
        let one = rows(&t.at_load(fz).unwrap(), grid(None), 25);
        assert_eq!(&all[l * 25..(l + 1) * 25], &one[..], "load {fz}");
        assert!(all[l * 25..(l + 1) * 25].iter().all(|r| r.1[4] == fz));
    }
    // More load, more cornering force at the same slip angle (α = 8°, σx = 0): row 14.
    let fy: Vec<f64> = (0..3).map(|l| all[l * 25 + 14].1[1].abs()).collect();
    assert!(fy[0] < fy[1] && fy[1] < fy[2], "{fy:?}");
}

/// Non-physical load models and loads are refused naming the key or the option and the
/// allowed range, with no output file.
#[test]
fn bad_load_models_and_loads_are_refused_with_no_output() {
    let dir = tmpdir("load", "bad");
    let base = DEFAULT_PARAMS_LOAD_TOML;
    let cases = [
        (
            base.replace("cz = 1.24e5", "cz = -1.24e5"),
            "--fz 3000",
            "load.cz",
        ),
        (
            base.replace("na = 0.63", "na = -0.2"),
            "--fz 3000",
            "load.na",
        ),
        (
            base.replace("na = 0.63", "na = 0.0"),
            "--fz 3000",
            "load.na",
        ),
        (
            base.replace("p_mu = -0.08", "p_mu = 3"),
            "--fz 3000",
            "load.p_mu",
        ),
        (base.replace("nb = 0.11", "nbb = 0.11"), "--fz 3000", "nbb"),
        (base.to_string(), "--fz 0:3000:3", "fz"),
        (base.to_string(), "--fz -100:3000:3", "fz"),
        (base.to_string(), "--fz nan", "fz"),
        (
            DEFAULT_PARAMS_TOML.to_string(),
            "--fz 1000:3000:3",
            "[load]",
        ),
    ];
    for (n, (params, fz, key)) in cases.iter().enumerate() {
        let p = dir.join(format!("p{n}.toml"));
        std::fs::write(&p, params).unwrap();
        let out = format!("s{n}.csv");
        let mut args = vec!["surface", "--params", p.to_str().unwrap()];
        args.extend(fz.split(' '));
        args.extend([
            "--sx", "0:0.1:3", "--sy", "0", "--engine", "cpu", "--out", &out,
        ]);
        let o = run_in(&dir, &args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{fz} {key}: {e}");
        assert!(e.contains(key), "{key}: {e}");
        assert!(!dir.join(&out).exists(), "{key}: output left behind");
        // The same refusal from solve.
        let mut args = vec!["solve", "--params", p.to_str().unwrap()];
        args.extend(fz.split(' '));
        args.extend(["--sx", "0.1", "--sy", "0", "--engine", "cpu"]);
        let o = run_in(&dir, &args);
        assert!(
            !o.status.success() && stderr(&o).contains(key),
            "solve {key}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `field --fz A:B:N`: a leading fz column, each load's rows those of `field --fz F` at that
/// load byte for byte, a picture per load; `--svg -` with several loads refused before
/// anything is written.
#[test]
fn the_field_across_loads() {
    let dir = tmpdir("load", "field");
    std::fs::write(dir.join("l.toml"), DEFAULT_PARAMS_LOAD_TOML).unwrap();
    let field = |fz: &str, out: &str, svg: &str| {
        run_in(
            &dir,
            &[
                "field", "--params", "l.toml", "--sx", "0.05", "--sy", "0.1", "--phi", "1", "--fz",
                fz, "--nx", "7", "--ny", "5", "--out", out, "--svg", svg,
            ],
        )
    };
    let o = field("1680:5040:3", "all.csv", "f.svg");
    assert!(o.status.success(), "{}", stderr(&o));
    let all = std::fs::read_to_string(dir.join("all.csv")).unwrap();
    let mut lines = all.lines();
    assert_eq!(lines.next(), Some("fz,x,y,state,ex,ey,tx,ty"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 3 * 7 * 5);
    for (l, fz) in ["1680", "3360", "5040"].iter().enumerate() {
        let o = field(fz, "one.csv", "one.svg");
        assert!(o.status.success(), "{}", stderr(&o));
        let one = std::fs::read_to_string(dir.join("one.csv")).unwrap();
        let mut want = one.lines();
        assert_eq!(want.next(), Some("x,y,state,ex,ey,tx,ty"));
        for (got, want) in rows[l * 35..(l + 1) * 35].iter().zip(want) {
            assert_eq!(*got, format!("{fz},{want}"));
        }
        let picture = std::fs::read(dir.join(format!("f_fz{fz}.svg"))).unwrap();
        assert_eq!(picture, std::fs::read(dir.join("one.svg")).unwrap());
    }
    let o = field("1680:5040:3", "none.csv", "-");
    assert!(
        !o.status.success() && stderr(&o).contains("--svg"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("none.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `bristle params --load` prints the default with the `[load]` table the tests use, and
/// `characterize --fz` gives one object per load whose numbers are the load's.
#[test]
fn params_load_and_characterize_per_load() {
    let dir = tmpdir("load", "params");
    let o = run_in(&dir, &["params", "--load"]);
    assert!(o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stdout), DEFAULT_PARAMS_LOAD_TOML);
    std::fs::write(dir.join("l.toml"), &o.stdout).unwrap();
    let o = run_in(
        &dir,
        &[
            "characterize",
            "--params",
            "l.toml",
            "--fz",
            "1680:5040:3",
            "--engine",
            "cpu",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let loads = v["loads"].as_array().unwrap();
    assert_eq!(loads.len(), 3);
    let t = loaded("shape = \"rectangle\"");
    for (l, fz) in loads.iter().zip([1680.0, 3360.0, 5040.0]) {
        let at = t.at_load(fz).unwrap();
        assert_eq!(l["fz"].as_f64().unwrap(), at.fz());
        assert_eq!(l["a"].as_f64().unwrap(), at.a);
        assert!(rel(l["c_sigma"].as_f64().unwrap(), analytic::c_sigma(&at)) < 1e-6);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The Magic Formula fitted across loads (both versions): the load coefficients move, every
/// fitted coefficient lies within its bounds, each channel's reported residual per load is
/// the residual there, and at the loads between the fitted ones (midpoints) the file
/// reproduces the brush model about as well as at the fitted loads. The residual table is
/// printed (README's).
#[test]
fn magic_formula_across_loads() {
    use bristle::characterize::mf_fit::{bounds, brush_at, fit_mf_at_loads, Output};
    use bristle::mf::{Version, K};
    let t = loaded("shape = \"rectangle\"");
    let d = Discretization {
        estimate: false,
        panels: 16,
        ..Discretization::default()
    };
    let c = characterize(&t, &d).unwrap();
    let fz0 = t.fz();
    let loads: Vec<f64> = [0.5, 0.75, 1.0, 1.25, 1.5]
        .iter()
        .map(|r| r * fz0)
        .collect();
    for version in [Version::V52, Version::V61] {
        let fit = fit_mf_at_loads(&t, &d, &c, version, &loads).unwrap();
        let m = &fit.coefficients;
        assert_eq!(m.get(K::FNOMIN), fz0);
        for k in [K::PDX2, K::PKX2, K::PDY2, K::PKY2, K::QDZ2] {
            assert_ne!(m.get(k), k.def().neutral, "{} stayed neutral", k.def().name);
        }
        // The friction falls with load (p_mu < 0), in both directions.
        assert!(m.get(K::PDX2) < 0.0 && m.get(K::PDY2) < 0.0);
        // Its property file reads back to the same coefficients, with the load model's
        // vertical stiffness and every line inside Chrono's 200-byte buffer.
        let header = bristle::characterize::mf_fit::tir_header(&t, &fit);
        let notes = bristle::characterize::mf_fit::tir_notes(&fit);
        let text = bristle::mf::tir::write(
            m,
            &bristle::mf::tir::TirText {
                header: &header,
                notes: &notes,
            },
        );
        assert!(text.lines().all(|l| l.len() + 2 <= 199), "a line too long");
        let back = bristle::mf::tir::parse(&text, "fit").unwrap();
        assert_eq!(&back.coefficients, m);
        assert_eq!(m.get(K::VERTICAL_STIFFNESS), 1.24e5);
        if version == Version::V61 {
            // a = R0 (Q_RA2 x + Q_RA1 √x), x = Fz/(Cz R0): the load model's a at every load
            // within 1 % (the power law and the MF relation differ in form).
            let (r0, cz) = (m.get(K::UNLOADED_RADIUS), 1.24e5);
            for &fz in &loads {
                let x = fz / (cz * r0);
                let a = r0 * (m.get(K::Q_RA2) * x + m.get(K::Q_RA1) * x.sqrt());
                let want = t.at_load(fz).unwrap().a;
                assert!(rel(a, want) < 0.01, "a({fz}) = {a} vs {want}");
            }
        }
        let mids: Vec<f64> = loads.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        println!(
            "MF {}: max residual, % of peak, at the fitted loads | at the midpoints",
            version.name()
        );
        for ch in &fit.channels {
            for k in &ch.fitted {
                let (lo, hi) = bounds(*k);
                assert!(
                    (lo..=hi).contains(&m.get(*k)),
                    "{} = {}",
                    k.def().name,
                    m.get(*k)
                );
            }
            let of = |f: &bristle::mf::MfForces| match ch.output {
                Output::Fx => f.fx,
                Output::Fy => f.fy,
                Output::Mz => f.mz,
            };
            let percent = |fz: f64| -> (f64, f64) {
                let at = t.at_load(fz).unwrap();
                let (mut worst, mut peak) = (0.0_f64, 0.0_f64);
                for p in &ch.points {
                    let b = of(&brush_at(&at, &d, p).unwrap());
                    let v = of(&m.eval(p.sl, p.alpha, p.gamma, fz));
                    worst = worst.max((v - b).abs());
                    peak = peak.max(b.abs());
                }
                (worst, 100.0 * worst / peak)
            };
            for l in &ch.per_load {
                let (worst, _) = percent(l.fz);
                assert_eq!(worst, l.residual.max, "{} at {}", ch.name, l.fz);
            }
            let fitted = ch
                .per_load
                .iter()
                .fold(0.0_f64, |a, l| a.max(l.max_percent()));
            let between: Vec<f64> = mids.iter().map(|&f| percent(f).1).collect();
            println!(
                "  {:<12} {} | {}",
                ch.name,
                ch.per_load
                    .iter()
                    .map(|l| format!("{:6.2}", l.max_percent()))
                    .collect::<Vec<_>>()
                    .join(" "),
                between
                    .iter()
                    .map(|v| format!("{v:6.2}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            // Between the fitted loads no worse than at the worst of them (measured: every
            // midpoint below it, by 0.4 % of the peak at least).
            for v in between {
                assert!(v <= fitted, "{}: midpoint {v} % vs {fitted} %", ch.name);
            }
        }
    }
}
