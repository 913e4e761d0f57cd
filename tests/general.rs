//! The general transient (sect. 11.2, (11.49)–(11.51)): its steady limit against the steady
//! solver, the full-patch model as its special case, the mirror symmetry, convergence.

mod common;

use bristle::model::Tire;
use bristle::steady::{solve, Discretization};
use bristle::transient::general::{self, general, History, Start};
use bristle::transient::{full_patch, Direction, Input};
use common::Rng;

fn step(v: f64) -> Option<Input> {
    Some(Input::Step { sigma: v })
}

/// The longer relaxation length max(C_σ/w_x, C_σy/w_y) (11.133), m, with the linear slip
/// stiffness C = k ∫ 2 x0(y)² dy (4 k a² b on the rectangle).
fn relaxation(t: &Tire) -> f64 {
    let n = 2000;
    let int: f64 = (0..n)
        .map(|i| {
            let y = -t.b + (i as f64 + 0.5) * 2.0 * t.b / n as f64;
            2.0 * t.shape.x0(t.a, t.b, y).powi(2) * 2.0 * t.b / n as f64
        })
        .sum();
    (t.kx * int / t.wx).max(t.ky * int / t.wy)
}

/// The seeded cases of the steady limit: random tires (every shape, anisotropic K, μ0 > μ1)
/// at random slips with spin, plus the book tire in full sliding and in pure spin.
fn cases(n: usize) -> Vec<(Tire, f64, f64, f64)> {
    let mut rng = Rng(20261215);
    let mut v = vec![
        (Tire::default(), 0.4, -0.3, 1.0),
        (Tire::default(), 0.0, 0.0, 4.0),
        (common::ellipse(), -0.1, 0.05, -2.0),
    ];
    while v.len() < n {
        let t = common::random_tire(&mut rng);
        let (sx, sy, phi) = (
            rng.range(-0.25, 0.25),
            rng.range(-0.25, 0.25),
            rng.range(-4.0, 4.0),
        );
        v.push((t, sx, sy, phi));
    }
    v
}

fn steps(sx: f64, sy: f64, phi: f64) -> History {
    History {
        sx: step(sx),
        sy: step(sy),
        phi: step(phi),
    }
}

/// A constant slip held for 10 relaxation lengths from the undeformed tire gives the
/// steady solver's forces and moment (at the default grid: 24 lines, 200 cells).
///
/// Open (issue 10): on 20 seeded cases the book tire's cases and most isotropic ones hold,
/// but (a) where the zone sequence changes across the width the uniform Gauss lines
/// integrate a jump (the steady solver splits its panels there): up to 1e-3·Fz at 24 lines,
/// converging slowly and not monotonically in the lines; (b) the anisotropic sliding return
/// is first order (≈ 3e-4·Fz at 200 cells); (c) one anisotropic case with χ = 0.37 and
/// φ = 2.8 never settles: it keeps oscillating (F_y between 3.39 and 4.05 kN, the adhesion
/// fraction between 0.24 and 0.50), a stick–slip cycle of the carcass with μ0 > μ1 or a
/// numerical one — to be told apart before this holds.
#[test]
#[ignore = "open acceptance of issue 10: y-quadrature across zone jumps, the anisotropic return's order, a stick-slip case"]
fn steady_limit_on_seeded_cases() {
    use rayon::prelude::*;
    let disc = Discretization {
        panels: general::DEFAULT_PANELS,
        ..Discretization::default()
    };
    let fine = Discretization {
        panels: 16,
        ..Discretization::default()
    };
    let rows: Vec<String> = cases(20)
        .par_iter()
        .map(|(tire, sx, sy, phi)| {
            let hist = steps(*sx, *sy, *phi);
            let dist = 10.0 * relaxation(tire);
            let g = general(tire, &disc, &hist, dist, 200, Start::Undeformed, &[]).unwrap();
            let st = solve(tire, &bristle::slip::Slip::new(*sx, *sy, *phi), &fine).unwrap();
            let n = g.s.len() - 1;
            let fz = tire.fz();
            let d = [
                (g.f[n][0] - st.fx) / fz,
                (g.f[n][1] - st.fy) / fz,
                (g.mz_d[n] - st.mz_d) / (fz * tire.a),
            ];
            let line = format!(
                "{} kx/ky {:.2} chi {:.2} σ ({sx:.3}, {sy:.3}) φ {phi:.2}: ΔFx/Fz {:.1e} ΔFy/Fz {:.1e} ΔMz/(Fz a) {:.1e}, {:.2} Newton iterations a step, {} snapped",
                tire.shape.name(),
                tire.kx / tire.ky,
                tire.chi,
                d[0],
                d[1],
                d[2],
                g.iterations.iter().sum::<u32>() as f64 / n as f64,
                g.snapped_steps
            );
            assert!(d.iter().all(|v| v.abs() <= 5e-4), "{line}");
            line
        })
        .collect();
    for r in rows {
        eprintln!("{r}");
    }
}

/// The discrete steady state (`Start::Steady`) converges to the steady solver as the cells
/// are refined: first order where K is anisotropic (the implicit return), faster on the
/// isotropic tire (the exact relaxation of the stress direction).
///
/// Open (issue 10): the cells converge, but the lines' quadrature error (see
/// `steady_limit_on_seeded_cases`) stays: the book tire in pure spin φ = 4 sits at
/// 2.3e-4·Fz from the steady solver at every number of cells with 24 lines (9e-5 with 96).
#[test]
#[ignore = "open acceptance of issue 10: the lines' quadrature across zone jumps"]
fn steady_state_converges_under_refinement() {
    let disc = Discretization::default();
    let fine = Discretization {
        panels: 16,
        ..Discretization::default()
    };
    for (tire, sx, sy, phi) in cases(12) {
        let st = solve(&tire, &bristle::slip::Slip::new(sx, sy, phi), &fine).unwrap();
        let fz = tire.fz();
        let err = |cells: usize| {
            let g = general(
                &tire,
                &disc,
                &steps(sx, sy, phi),
                2.0 * tire.a,
                cells,
                Start::Steady,
                &[],
            )
            .unwrap();
            ((g.f[0][0] - st.fx).abs().max((g.f[0][1] - st.fy).abs()) / fz)
                .max((g.mz_d[0] - st.mz_d).abs() / (fz * tire.a))
        };
        let e: Vec<f64> = [100, 200, 400, 800].iter().map(|&c| err(c)).collect();
        let order = (e[1] / e[3]).log2() / 2.0;
        eprintln!(
            "{} kx/ky {:.2}: errors at 100..800 cells {:.1e} {:.1e} {:.1e} {:.1e}, order {order:.2}",
            tire.shape.name(),
            tire.kx / tire.ky,
            e[0],
            e[1],
            e[2],
            e[3]
        );
        // Down to the steady reference's own error (~1e-5), the error falls.
        assert!(e[3] <= 2e-5 || order >= 0.8, "order {order:.2}: {e:?}");
        assert!(e[3] <= e[0], "{e:?}");
    }
}

/// A constant slip started from its steady state stays there (to round-off).
#[test]
fn steady_start_is_stationary() {
    for (tire, sx, sy, phi) in cases(6) {
        let g = general(
            &tire,
            &Discretization::default(),
            &steps(sx, sy, phi),
            0.05,
            200,
            Start::Steady,
            &[],
        )
        .unwrap();
        let fz = tire.fz();
        for k in 0..g.s.len() {
            for i in 0..2 {
                assert!((g.f[k][i] - g.f[0][i]).abs() <= 1e-9 * fz, "s = {}", g.s[k]);
            }
            assert!((g.mz_d[k] - g.mz_d[0]).abs() <= 1e-9 * fz * tire.a);
        }
    }
}

/// The mirror (σy, φ) → (−σy, −φ): Fx equal, Fy and M_z negated at every s.
#[test]
fn mirrored_inputs_mirror_the_response() {
    for (tire, sx, sy, phi) in cases(8) {
        let hist = History {
            sx: Some(Input::Sine {
                amplitude: sx,
                wavelength: 0.3,
                offset: 0.0,
            }),
            sy: step(sy),
            phi: step(phi),
        };
        let mirror = History {
            sy: step(-sy),
            phi: step(-phi),
            ..hist.clone()
        };
        let disc = Discretization::default();
        let a = general(&tire, &disc, &hist, 0.3, 120, Start::Undeformed, &[]).unwrap();
        let b = general(&tire, &disc, &mirror, 0.3, 120, Start::Undeformed, &[]).unwrap();
        let fz = tire.fz();
        for k in 0..a.s.len() {
            assert!(
                (a.f[k][0] - b.f[k][0]).abs() <= 1e-9 * fz,
                "Fx at s = {}",
                a.s[k]
            );
            assert!(
                (a.f[k][1] + b.f[k][1]).abs() <= 1e-9 * fz,
                "Fy at s = {}",
                a.s[k]
            );
            assert!(
                (a.mz_d[k] + b.mz_d[k]).abs() <= 1e-9 * fz * tire.a,
                "Mz at s = {}",
                a.s[k]
            );
        }
    }
}

#[test]
fn bad_runs_are_refused() {
    let t = Tire::default();
    let d = Discretization::default();
    let h = steps(0.1, 0.0, 0.0);
    let err = |r: bristle::error::Result<_>| r.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(err(general(&t, &d, &h, 0.1, 200, Start::Undeformed, &[0.2])).contains("snapshot"));
    assert!(err(general(&t, &d, &h, 0.1, 4, Start::Undeformed, &[])).contains("cells"));
    let huge = Discretization {
        panels: 4096,
        nodes: 64,
        ..d
    };
    assert!(err(general(&t, &huge, &h, 0.1, 100_000, Start::Undeformed, &[])).contains("memory"));
    let nan = History {
        sy: Some(Input::Step { sigma: f64::NAN }),
        ..h.clone()
    };
    assert!(!err(general(&t, &d, &nan, 0.1, 200, Start::Undeformed, &[])).is_empty());
    assert!(!err(general(&t, &d, &h, f64::NAN, 200, Start::Undeformed, &[])).is_empty());
}

#[test]
fn one_direction_case_is_the_full_patch_model() {
    let tire = Tire {
        chi: 0.0,
        ..Tire::default()
    };
    let disc = Discretization {
        panels: 1,
        nodes: 2,
        ..Discretization::default()
    };
    for (dir, input) in [
        (Direction::X, Input::Step { sigma: 0.1 }),
        // Below σ_s = 0.267: beyond it the full-patch model forces one sliding zone behind
        // the first sliding node while the patch snaps to full sliding, where the general
        // model lets a bristle in the front half adhere again (its state machine).
        (Direction::X, Input::Step { sigma: -0.2 }),
        (Direction::Y, Input::Step { sigma: 0.05 }),
        (
            Direction::Y,
            Input::Table {
                s: vec![0.0, 0.05, 0.3],
                sigma: vec![0.0, -0.2, -0.05],
            },
        ),
    ] {
        let fp = full_patch::full_patch(&tire, dir, &input, 0.4, 200).unwrap();
        let hist = match dir {
            Direction::X => History {
                sx: Some(input.clone()),
                ..History::default()
            },
            Direction::Y => History {
                sy: Some(input.clone()),
                ..History::default()
            },
        };
        let g = general(&tire, &disc, &hist, 0.4, 200, Start::Undeformed, &[]).unwrap();
        assert_eq!(g.s.len(), fp.s.len());
        let i = dir.index();
        let scale = fp.f.iter().map(|f| f[i].abs()).fold(0.0, f64::max);
        let mut worst: f64 = 0.0;
        for k in 0..g.s.len() {
            worst = worst.max((g.f[k][i] - fp.f[k][i]).abs());
            assert!(
                g.f[k][1 - i].abs() <= 1e-9 * scale,
                "cross force at s = {}",
                g.s[k]
            );
        }
        eprintln!(
            "{dir:?} {input:?}: max |F_general − F_full_patch| = {worst:.3e} N of {scale:.1} N"
        );
        assert!(worst <= 1e-6 * scale, "{worst} vs {scale}");
    }
}

#[test]
#[ignore]
fn diag_lines() {
    let fine = Discretization {
        panels: 16,
        ..Discretization::default()
    };
    for (i, (tire, sx, sy, phi)) in cases(20).into_iter().enumerate() {
        let st = solve(&tire, &bristle::slip::Slip::new(sx, sy, phi), &fine).unwrap();
        let fz = tire.fz();
        let mut row = format!(
            "{i:2} {} kx/ky {:.2} chi {:.2}:",
            tire.shape.name(),
            tire.kx / tire.ky,
            tire.chi
        );
        for (panels, cells) in [(4, 200), (8, 200), (16, 200), (32, 200), (16, 800)] {
            let d = Discretization {
                panels,
                ..Discretization::default()
            };
            let g = general(
                &tire,
                &d,
                &steps(sx, sy, phi),
                2.0 * tire.a,
                cells,
                Start::Steady,
                &[],
            )
            .unwrap();
            let e = ((g.f[0][0] - st.fx).abs().max((g.f[0][1] - st.fy).abs()) / fz)
                .max((g.mz_d[0] - st.mz_d).abs() / (fz * tire.a));
            row += &format!(" {panels}/{cells} {e:.1e}");
        }
        eprintln!("{row}");
    }
}

/// `bristle transient --model general`: the CSV contract, the field of --snapshots, the
/// pictures, determinism; bad histories and snapshots refused with no output.
#[test]
fn general_command_line() {
    let d = common::cli::tmpdir("general", "cli");
    let run = |args: &[&str]| {
        let o = common::cli::run_in(&d, args);
        (o.status.success(), common::cli::stderr(&o))
    };
    let base = [
        "transient",
        "--model",
        "general",
        "--sx",
        "0.05",
        "--sy",
        "-0.03",
        "--phi",
        "1.5",
        "--distance",
        "0.05",
        "--cells",
        "100",
        "--panels",
        "2",
    ];
    let args = [
        &base[..],
        &[
            "--out",
            "g.csv",
            "--snapshots",
            "0.01,0.04",
            "--svg",
            "g.svg",
        ],
    ]
    .concat();
    let (ok, err) = run(&args);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(d.join("g.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "s,sigma_x,sigma_y,phi,rho_x,rho_y,fx,fy,mz_d,mz,adhesion_fraction,newton_iterations"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // 0.05 m at ds = 2a/100 = 1.5 mm: 33 steps and s = 0.
    assert_eq!(rows.len(), 34);
    assert_eq!(&rows[1][1..4], &[0.05, -0.03, 1.5]);
    assert!(rows.iter().all(|r| r.iter().all(|v| v.is_finite())));
    // σx > 0 brakes: Fx < 0; σy < 0 gives Fy > 0 (with the spin's push).
    let last = rows.last().unwrap();
    assert!(last[6] < 0.0 && last[7] > 0.0, "{last:?}");
    let field = std::fs::read_to_string(d.join("g_field.csv")).unwrap();
    assert!(field.starts_with("s,x,y,state,ex,ey,tx,ty\n"));
    let distances: std::collections::BTreeSet<&str> = field
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(distances.len(), 2, "{distances:?}");
    for f in ["g.svg", "g_field_1.svg", "g_field_2.svg"] {
        let s = std::fs::read_to_string(d.join(f)).unwrap();
        roxmltree::Document::parse(&s).unwrap();
    }
    // The same input twice: the same bytes.
    let again = [&base[..], &["--out", "g2.csv"]].concat();
    let (ok, err) = run(&again);
    assert!(ok, "{err}");
    assert_eq!(text, std::fs::read_to_string(d.join("g2.csv")).unwrap());
    // A whole history by table, named columns.
    std::fs::write(
        d.join("h.csv"),
        "s,phi,sx\n0,0,0\n0.02,3,0.05\n0.05,-3,0.05\n",
    )
    .unwrap();
    let (ok, err) = run(&[
        "transient",
        "--model",
        "general",
        "--history",
        "h.csv",
        "--distance",
        "0.05",
        "--cells",
        "100",
        "--panels",
        "2",
        "--out",
        "h_out.csv",
    ]);
    assert!(ok, "{err}");
    let h = std::fs::read_to_string(d.join("h_out.csv")).unwrap();
    for row in h.lines().skip(1) {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        let (phi, sx) = if v[0] <= 0.02 {
            (3.0 * v[0] / 0.02, 0.05 * v[0] / 0.02)
        } else {
            (3.0 - 6.0 * (v[0] - 0.02) / 0.03, 0.05)
        };
        assert!(
            (v[3] - phi).abs() < 1e-9 && (v[1] - sx).abs() < 1e-12,
            "{row}"
        );
        assert_eq!(v[2], 0.0);
    }
    // Refused, with no output.
    for (name, table, extra) in [
        ("s not ascending", "s,sx\n0,0\n0.02,0.1\n0.01,0.1\n", ""),
        ("a NaN", "s,sx\n0,0\n0.02,nan\n", ""),
        ("an unknown column", "s,sz\n0,0\n0.02,0.1\n", "sz"),
        ("no s", "sx,sy\n0,0\n", "first column"),
    ] {
        std::fs::write(d.join("bad.csv"), table).unwrap();
        let (ok, err) = run(&[
            "transient",
            "--model",
            "general",
            "--history",
            "bad.csv",
            "--distance",
            "0.05",
            "--out",
            "bad_out.csv",
        ]);
        assert!(!ok, "{name}");
        assert!(
            err.contains("bad.csv") && err.contains(extra),
            "{name}: {err}"
        );
        assert!(!d.join("bad_out.csv").exists(), "{name}");
    }
    let (ok, err) = run(&[&base[..], &["--out", "late.csv", "--snapshots", "0.5"]].concat());
    assert!(!ok && err.contains("snapshot"), "{err}");
    assert!(!d.join("late.csv").exists() && !d.join("late_field.csv").exists());
    let (ok, err) = run(&[
        "transient",
        "--model",
        "nonlinear",
        "--sx",
        "0.1",
        "--phi",
        "1",
    ]);
    assert!(!ok && err.contains("--model general"), "{err}");
}
