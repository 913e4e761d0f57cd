//! The general transient (sect. 11.2, (11.49)–(11.51)): its steady limit against the steady
//! solver, the full-patch model as its special case, the mirror symmetry, convergence.

mod common;
use common::cli::words;

use bristle::model::Tire;
use bristle::steady::{solve, Discretization};
use bristle::transient::general::{self, general, History, Span, Start};
use bristle::transient::{full_patch, Direction, Input};
use common::Rng;

fn step(v: f64) -> Option<Input> {
    Some(Input::Step { sigma: v })
}

/// The longer relaxation length max(C_σx/w_x, C_σy/w_y) (11.133), m.
fn relaxation(t: &Tire) -> f64 {
    let c = bristle::analytic::linear_stiffness(t);
    (c.c_sigma_x / t.wx).max(c.c_sigma_y / t.wy)
}

/// The general transient's default grid across the width, and the steady solver's fine one
/// the tests compare with.
fn grids() -> (Discretization, Discretization) {
    let with = |panels| Discretization {
        panels,
        ..Discretization::default()
    };
    (with(general::DEFAULT_PANELS), with(16))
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

/// Whether the steady state at (σx, σy, φ) is a stable equilibrium of the carcass: with
/// J = ∂F/∂σ of the steady solver (central differences), the linearized transient
/// W (ρ − σ) = J ρ' must decay, i.e. J⁻¹W has eigenvalues with negative real parts
/// (trace < 0 and determinant > 0). Where J has a direction of positive slope (a force that
/// grows with the slip against it, as μ0 > μ1 can make it under spin) the tire cannot rest
/// there: the transient moves away from it, whatever the numerics.
fn stable(tire: &Tire, sx: f64, sy: f64, phi: f64) -> bool {
    let d = Discretization {
        panels: 16,
        ..Discretization::default()
    };
    let f = |a: f64, b: f64| {
        let r = solve(tire, &bristle::slip::Slip::new(a, b, phi), &d).unwrap();
        [r.fx, r.fy]
    };
    let h = 1e-4;
    let (xp, xm, yp, ym) = (f(sx + h, sy), f(sx - h, sy), f(sx, sy + h), f(sx, sy - h));
    let j = [
        [(xp[0] - xm[0]) / (2.0 * h), (yp[0] - ym[0]) / (2.0 * h)],
        [(xp[1] - xm[1]) / (2.0 * h), (yp[1] - ym[1]) / (2.0 * h)],
    ];
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let a = [
        [j[1][1] * tire.wx / det, -j[0][1] * tire.wy / det],
        [-j[1][0] * tire.wx / det, j[0][0] * tire.wy / det],
    ];
    let (tr, dt) = (a[0][0] + a[1][1], a[0][0] * a[1][1] - a[0][1] * a[1][0]);
    tr < 0.0 && dt > 0.0
}

/// A constant slip held for 10 relaxation lengths from the undeformed tire gives the
/// steady solver's forces and moment within 5e-4·Fz (5e-4·Fz·a) at the default grid
/// (48 lines, 200 cells), on 20 seeded cases: every shape, anisotropic K, μ0 > μ1, spin,
/// full sliding (measured: worst 1.4e-4·Fz). A case whose steady state is not a stable
/// equilibrium of the carcass ([`stable`]) has no steady limit to reach and is only reported
/// (one of the seeded cases keeps oscillating, F_y between 3.40 and 4.05 kN at 200 and at 400
/// cells: the model's stick–slip, not the numerics). Not held here: the long narrow
/// rectangle of the issue (a = 0.1, b = 0.04, μ0 = 0.8, χ = 0.25 at (−0.08, 0.02, 1.2)),
/// whose lines switch between sliding from the leading edge and adhering first near y = 0:
/// it settles 6.0e-4·Fz off at 48 lines, first order in the lines (2.5e-4 at 96, 7e-5 at 192)
/// — the width grid does not yet follow the zones as the steady solver's does.
#[test]
fn steady_limit_on_seeded_cases() {
    use rayon::prelude::*;
    let (disc, fine) = grids();
    let rows: Vec<(bool, String)> = cases(20)
        .into_iter()
        .enumerate()
        .collect::<Vec<_>>()
        .par_iter()
        .map(|(i, (tire, sx, sy, phi))| {
            let hist = steps(*sx, *sy, *phi);
            let dist = 10.0 * relaxation(tire);
            let t0 = std::time::Instant::now();
            let g = general(tire, &disc, &hist, Span::new(dist, 200)).unwrap();
            let secs = t0.elapsed().as_secs_f64();
            let st = solve(tire, &bristle::slip::Slip::new(*sx, *sy, *phi), &fine).unwrap();
            let n = g.s.len() - 1;
            let fz = tire.fz();
            let d = [
                (g.f[n][0] - st.fx) / fz,
                (g.f[n][1] - st.fy) / fz,
                (g.mz_d[n] - st.mz_d) / (fz * tire.a),
            ];
            let close = d.iter().all(|v| v.abs() <= 5e-4);
            let is_stable = stable(tire, *sx, *sy, *phi);
            let line = format!(
                "{i}: {} kx/ky {:.2} chi {:.2} σ ({sx:.3}, {sy:.3}) φ {phi:.2}: ΔFx/Fz {:.1e} ΔFy/Fz {:.1e} ΔMz/(Fz a) {:.1e}, {:.2} Newton iterations a step, {} steps unbalanced (residual up to {:.1e} Fz), {secs:.1} s{}",
                tire.shape.name(),
                tire.kx / tire.ky,
                tire.chi,
                d[0],
                d[1],
                d[2],
                g.iterations.iter().sum::<u32>() as f64 / n as f64,
                g.unbalanced_steps,
                g.worst_residual / fz,
                match (is_stable, close) {
                    (true, _) => "",
                    (false, true) => " — not a stable equilibrium by the linearization (near saturation J is all but singular and its sign means little); it settled",
                    (false, false) => " — UNSTABLE equilibrium: it does not settle there",
                }
            );
            (!is_stable || close, line)
        })
        .collect();
    for (_, r) in &rows {
        eprintln!("{r}");
    }
    let bad: Vec<&String> = rows.iter().filter(|r| !r.0).map(|r| &r.1).collect();
    assert!(bad.is_empty(), "{bad:#?}");
    assert!(rows.iter().filter(|r| !r.1.contains("UNSTABLE")).count() >= 18);
}

/// Falling friction (μ0 > μ1) on ten seeded cases — the stick-slip rectangle, then
/// random tires of every shape, anisotropic K, spin, χ ≥ 0.15 — held from rest for 15
/// relaxation lengths (at most 4 m) on the default grid: each settles on the grid's steady
/// state (`Start::Steady`: within 1e-8·Fz, 1e-8·Fz·a; measured ≤ 8.5e-10) or on a limit
/// cycle the run reports, whose envelope contains that state's values (the cycle swings about the steady state it
/// cannot rest in); no step ends with its balance off. The grid's steady state against the
/// steady solver is printed: the grid's own error (measured ≤ 1.7e-5·Fz on all ten; 5.1e-4
/// on the anisotropic heavy-sliding ellipse 8 before the break points were placed on the
/// bristles' paths) is the steady limit's subject (`steady_limit_on_seeded_cases`), and
/// the ff cases hold it too: within 5e-4·Fz.
#[test]
fn falling_friction_settles_or_cycles() {
    use bristle::transient::cycle::{settling, Settling};
    use rayon::prelude::*;
    struct Steady {
        fx: f64,
        fy: f64,
        mz: f64,
        mz_d: f64,
    }
    let mut rng = Rng(20261224);
    let mut cases = vec![(common::falling_rect(), 0.03, -0.12, 0.8)];
    while cases.len() < 10 {
        let t = Tire {
            chi: rng.range(0.15, 0.5),
            ..common::random_tire(&mut rng)
        };
        let slip = (
            rng.range(-0.2, 0.2),
            rng.range(-0.2, 0.2),
            rng.range(-3.0, 3.0),
        );
        cases.push((t, slip.0, slip.1, slip.2));
    }
    let (disc, fine) = grids();
    let rows: Vec<(bool, String)> = cases
        .par_iter()
        .enumerate()
        .map(|(i, (tire, sx, sy, phi))| {
            let dist = (15.0 * relaxation(tire)).min(4.0);
            let g = general(tire, &disc, &steps(*sx, *sy, *phi), Span::new(dist, general::DEFAULT_CELLS)).unwrap();
            let solver = solve(tire, &bristle::slip::Slip::new(*sx, *sy, *phi), &fine).unwrap();
            let grid = general(
                tire,
                &disc,
                &steps(*sx, *sy, *phi),
                Span::new(1e-3, general::DEFAULT_CELLS).from(Start::Steady),
            )
            .unwrap();
            let st = Steady {
                fx: grid.f[0][0],
                fy: grid.f[0][1],
                mz: grid.mz[0],
                mz_d: grid.mz_d[0],
            };
            let (fz, a) = (tire.fz(), tire.a);
            let set = settling(&g, tire);
            let within = |r: [f64; 2], v: f64, tol: f64| r[0] - tol <= v && v <= r[1] + tol;
            let n = g.s.len() - 1;
            let near_solver = (st.fx - solver.fx).abs() <= 5e-4 * fz
                && (st.fy - solver.fy).abs() <= 5e-4 * fz
                && (st.mz_d - solver.mz_d).abs() <= 5e-4 * fz * a;
            let ok = g.unbalanced_steps == 0
                && near_solver
                && match &set {
                    Settling::Steady(_) => {
                        (g.f[n][0] - st.fx).abs() <= 1e-8 * fz
                            && (g.f[n][1] - st.fy).abs() <= 1e-8 * fz
                            && (g.mz_d[n] - st.mz_d).abs() <= 1e-8 * fz * a
                    }
                    Settling::Cycle { envelope: e, .. } => {
                        within(e.fx, st.fx, 0.0)
                            && within(e.fy, st.fy, 0.0)
                            && within(e.mz, st.mz, 0.0)
                    }
                    Settling::Moving(_) => false,
                    Settling::NotHeld => false,
                };
            let line = format!(
                "{i}: {} kx/ky {:.2} chi {:.2} σ ({sx:.3}, {sy:.3}) φ {phi:.2}, {:.2} m: the grid's steady state Fx {:.1} Fy {:.1} Mz {:.2} (ΔF/Fz from the steady solver ({:.1e}, {:.1e})); {}; {} steps unbalanced; at the end ΔF/Fz ({:.1e}, {:.1e}) ΔMz^D/(Fz a) {:.1e}",
                tire.shape.name(),
                tire.kx / tire.ky,
                tire.chi,
                dist,
                st.fx,
                st.fy,
                st.mz,
                (st.fx - solver.fx) / fz,
                (st.fy - solver.fy) / fz,
                set.describe().unwrap_or_default(),
                g.unbalanced_steps,
                (g.f[n][0] - st.fx) / fz,
                (g.f[n][1] - st.fy) / fz,
                (g.mz_d[n] - st.mz_d) / (fz * a),
            );
            (ok, line)
        })
        .collect();
    for (_, r) in &rows {
        eprintln!("{r}");
    }
    let bad: Vec<&String> = rows.iter().filter(|r| !r.0).map(|r| &r.1).collect();
    assert!(bad.is_empty(), "{bad:#?}");
    // The rectangle is a cycle.
    assert!(rows[0].1.contains("limit cycle"), "{}", rows[0].1);
}

/// The seeded case whose steady state is an unstable equilibrium (∂F_y/∂σ_y > 0 there):
/// F_y over the last tenth of 10 relaxation lengths at 200 and 400 cells, 48 and 96 lines —
/// the same band each time, so the oscillation is the model's, not the grid's.
#[test]
#[ignore = "measurement: cargo test --release --test general measure_the_oscillating_case -- --ignored --nocapture"]
fn measure_the_oscillating_case() {
    let (tire, sx, sy, phi) = cases(20).swap_remove(8);
    let dist = 10.0 * relaxation(&tire);
    for (panels, cells) in [(8, 200), (8, 400), (16, 200)] {
        let d = Discretization {
            panels,
            ..Discretization::default()
        };
        let g = general(&tire, &d, &steps(sx, sy, phi), Span::new(dist, cells)).unwrap();
        let n = g.s.len();
        let tail = &g.f[n - n / 10..];
        let (lo, hi) = tail
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), f| (a.min(f[1]), b.max(f[1])));
        // Period from the upward crossings of the mean.
        let mean = 0.5 * (lo + hi);
        let ups: Vec<f64> = (1..tail.len())
            .filter(|&k| tail[k - 1][1] < mean && tail[k][1] >= mean)
            .map(|k| g.s[n - n / 10 + k])
            .collect();
        let period = if ups.len() > 1 {
            (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64
        } else {
            f64::NAN
        };
        eprintln!(
            "{panels} panels, {cells} cells: Fy over the last tenth {lo:.1} to {hi:.1} N, period {period:.4} m, {} steps unbalanced",
            g.unbalanced_steps
        );
    }
}

/// The discrete steady state (`Start::Steady`) converges as the cells are refined (48
/// lines): the differences between successive refinements 200 → 400 → 800 → 1600 cells
/// fall over the range (or are below 5e-6·Fz) and end below 5e-5·Fz, a tenth of the steady
/// limit's tolerance; second order on every shape, curved and anisotropic ones included
/// (measured over the range, printed: 1.84–2.03; the book rectangle in pure spin, whose
/// differences are below 5e-7·Fz, is noise), at least 1.5 held where the differences are
/// above the noise. (Before the switching points were placed on the bristles' paths, the
/// orders on curved and anisotropic patches were 0.3–1.2.)
#[test]
fn steady_state_converges_under_refinement() {
    let disc = Discretization {
        panels: general::DEFAULT_PANELS,
        ..Discretization::default()
    };
    for (tire, sx, sy, phi) in cases(12) {
        if !stable(&tire, sx, sy, phi) {
            // Not a state the tire can rest in (see `steady_limit_on_seeded_cases`).
            eprintln!(
                "{} kx/ky {:.2}: unstable equilibrium, left out",
                tire.shape.name(),
                tire.kx / tire.ky
            );
            continue;
        }
        let fz = tire.fz();
        let at = |cells: usize| {
            let h = 2.0 * tire.a / cells as f64;
            let g = general(
                &tire,
                &disc,
                &steps(sx, sy, phi),
                Span::new(h, cells).from(Start::Steady),
            )
            .unwrap();
            [g.f[0][0] / fz, g.f[0][1] / fz, g.mz_d[0] / (fz * tire.a)]
        };
        let v: Vec<[f64; 3]> = [200, 400, 800, 1600].iter().map(|&c| at(c)).collect();
        let diff =
            |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
        let d = [diff(v[0], v[1]), diff(v[1], v[2]), diff(v[2], v[3])];
        // The order over the whole range (the switching points, located to a node, make
        // single refinements noisy below ~1e-5·Fz).
        let order = (d[0] / d[2]).log2() / 2.0;
        eprintln!(
            "{} kx/ky {:.2}: successive differences {:.1e} {:.1e} {:.1e}, order {order:.2}",
            tire.shape.name(),
            tire.kx / tire.ky,
            d[0],
            d[1],
            d[2]
        );
        assert!(d[2] <= 5e-5, "{d:?}");
        assert!(d[2] <= 5e-6 || d[2] < d[0], "order {order:.2}: {d:?}");
        assert!(d[0] <= 2e-6 || order >= 1.5, "order {order:.2}: {d:?}");
    }
}

/// Round-off of a run, relative to Fz (Fz·a for the moment): the order in which ~10⁴ node
/// values are summed (measured: ≤ 4.1e-15 for the mirror, exactly 0 for the steady start).
const TOL_ROUND: f64 = 1e-13;

/// A constant slip started from its steady state stays there (to round-off).
#[test]
fn steady_start_is_stationary() {
    for (tire, sx, sy, phi) in cases(6) {
        let g = general(
            &tire,
            &Discretization::default(),
            &steps(sx, sy, phi),
            Span::new(0.05, 200).from(Start::Steady),
        )
        .unwrap();
        let fz = tire.fz();
        let worst = (0..g.s.len())
            .map(|k| {
                let f = (0..2).map(|i| (g.f[k][i] - g.f[0][i]).abs() / fz);
                f.fold((g.mz_d[k] - g.mz_d[0]).abs() / (fz * tire.a), f64::max)
            })
            .fold(0.0, f64::max);
        eprintln!(
            "{}: drift from the steady start {worst:.1e} of Fz",
            tire.shape.name()
        );
        assert!(worst <= TOL_ROUND, "{worst:e}");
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
        let a = general(&tire, &disc, &hist, Span::new(0.3, 120)).unwrap();
        let b = general(&tire, &disc, &mirror, Span::new(0.3, 120)).unwrap();
        let fz = tire.fz();
        let worst = (0..a.s.len())
            .map(|k| {
                [
                    (a.f[k][0] - b.f[k][0]).abs() / fz,
                    (a.f[k][1] + b.f[k][1]).abs() / fz,
                    (a.mz_d[k] + b.mz_d[k]).abs() / (fz * tire.a),
                ]
                .into_iter()
                .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        eprintln!("{}: mirror asymmetry {worst:.1e} of Fz", tire.shape.name());
        assert!(worst <= TOL_ROUND, "{worst:e}");
    }
}

#[test]
fn bad_runs_are_refused() {
    let t = Tire::default();
    let d = Discretization::default();
    let h = steps(0.1, 0.0, 0.0);
    let err = |r: bristle::error::Result<_>| r.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(err(general(
        &t,
        &d,
        &h,
        Span::new(0.1, 200).with_snapshots(&[0.2])
    ))
    .contains("snapshot"));
    assert!(err(general(&t, &d, &h, Span::new(0.1, 4))).contains("cells"));
    let huge = Discretization {
        panels: 4096,
        nodes: 64,
        ..d
    };
    assert!(err(general(&t, &huge, &h, Span::new(0.1, 100_000))).contains("memory"));
    let nan = History {
        sy: Some(Input::Step { sigma: f64::NAN }),
        ..h.clone()
    };
    assert!(!err(general(&t, &d, &nan, Span::new(0.1, 200))).is_empty());
    assert!(!err(general(&t, &d, &h, Span::new(f64::NAN, 200))).is_empty());
    let spin = History {
        phi: Some(Input::Step { sigma: 1e6 }),
        ..h.clone()
    };
    assert!(err(general(&t, &d, &spin, Span::new(0.1, 200))).contains("phi"));
    let short = History {
        sy: Some(Input::Sine {
            amplitude: 0.1,
            wavelength: 1e-3,
            offset: 0.0,
        }),
        ..h.clone()
    };
    assert!(err(general(&t, &d, &short, Span::new(0.1, 200))).contains("wavelength"));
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
        let g = general(&tire, &disc, &hist, Span::new(0.4, 200)).unwrap();
        assert_eq!(g.s.len(), fp.s.len());
        let i = dir.index();
        let scale = fp.f.iter().map(|f| f[i].abs()).fold(0.0, f64::max);
        let mut worst: f64 = 0.0;
        for k in 0..g.s.len() {
            worst = worst.max((g.f[k][i] - fp.f[k][i]).abs());
            // No input drives it: round-off of the 2 × 2 Newton (seen: 1e-17 N).
            assert!(
                g.f[k][1 - i].abs() <= 1e-12 * scale,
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

/// The discrete steady state's error against the steady solver for lines × cells on the
/// seeded cases (the measurements behind `DEFAULT_PANELS` and the order of the sliding step).
#[test]
#[ignore = "measurement: cargo test --release --test general measure_lines_and_cells -- --ignored --nocapture"]
fn measure_lines_and_cells() {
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
                Span::new(2.0 * tire.a, cells).from(Start::Steady),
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
    let run = |args: &[&str]| common::cli::outcome(&d, args);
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
        &words("--out g.csv --snapshots 0.01,0.04 --svg g.svg"),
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
    let (ok, err) = run(&words("transient --model general --history h.csv --distance 0.05 --cells 100 --panels 2 --out h_out.csv"));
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
        let (ok, err) = run(&words(
            "transient --model general --history bad.csv --distance 0.05 --out bad_out.csv",
        ));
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
    let (ok, err) = run(&words("transient --model nonlinear --sx 0.1 --phi 1"));
    assert!(!ok && err.contains("--model general"), "{err}");
}
