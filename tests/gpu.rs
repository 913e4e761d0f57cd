//! The GPU engine (f32) held to the CPU reference (f64). Runs on any adapter wgpu finds
//! (lavapipe in CI); reported as skipped when there is none, unless BRISTLE_REQUIRE_GPU=1,
//! where a missing adapter is a failure.

mod common;
use bristle::engine::{CpuSolver, GpuSolver, Solver};
use bristle::model::Tire;
use bristle::slip::Slip;
use bristle::steady::{Discretization, SlidingModel, SteadyResult};
use bristle::transient::Engine as _;
use common::{random_tire, Need, Rng};

/// The GPU engine on any adapter, or a return from the test ([`common::gpu_or_skip`]).
macro_rules! gpu {
    () => {{
        let g = require_gpu!(Need::Adapter, GpuSolver::new(true));
        eprintln!("GPU engine on {}", g.device());
        g
    }};
}

/// |σ| up to 1 (denser near 0), any direction, |φ| up to 5 (every fifth point φ = 0).
fn random_slips(rng: &mut Rng, n: usize) -> Vec<Slip> {
    (0..n)
        .map(|i| {
            let s = rng.range(0.0, 1.0f64).powi(2);
            let th = rng.range(-3.2, 3.2);
            let phi = if i % 5 == 0 {
                0.0
            } else {
                rng.range(-5.0, 5.0)
            };
            Slip::new(s * th.cos(), s * th.sin(), phi)
        })
        .collect()
}

/// 50 random slip points on `tire` with the sliding model `model`, solved by the GPU engine
/// `g` and by the CPU reference: (the discretization, the points, GPU results, CPU results).
fn both_engines(
    g: &mut GpuSolver,
    tire: &Tire,
    model: SlidingModel,
    rng: &mut Rng,
) -> (
    Discretization,
    Vec<Slip>,
    Vec<SteadyResult>,
    Vec<SteadyResult>,
) {
    let disc = Discretization {
        model,
        ..Discretization::default()
    };
    let slips = random_slips(rng, 50);
    let a = g.solve_batch(tire, &disc, &slips).unwrap();
    let b = CpuSolver.solve_batch(tire, &disc, &slips).unwrap();
    (disc, slips, a, b)
}

#[test]
fn gpu_matches_cpu_on_random_inputs() {
    let mut g = gpu!();
    let seed = 0x6e11_0003;
    let mut rng = Rng(seed);
    let mut worst_f = (0.0f64, String::new());
    let mut worst_m = (0.0f64, String::new());
    let mut total = 0;
    let (mut full_sliding, mut readhesion) = (0, 0);
    let mut diffs = Vec::new();
    let mut est_ratio = Vec::new();
    for t in 0..48 {
        let tire = random_tire(&mut rng);
        let model = if t % 8 == 7 {
            SlidingModel::FictitiousLinear
        } else if t % 8 == 6 {
            SlidingModel::Algebraic
        } else {
            SlidingModel::Exact
        };
        let (disc, slips, a, b) = both_engines(&mut g, &tire, model, &mut rng);
        for ((s, ra), rb) in slips.iter().zip(&a).zip(&b) {
            total += 1;
            if rb.adhesion_fraction == 0.0 {
                full_sliding += 1;
            }
            if rb.lines > (disc.panels * disc.nodes) {
                readhesion += 1;
            }
            let ef = (ra.fx - rb.fx).abs().max((ra.fy - rb.fy).abs()) / rb.fz;
            let em = (ra.mz_d - rb.mz_d).abs() / (rb.fz * tire.a);
            diffs.push(ef);
            // The GPU's estimate: its own companions plus the f32 rounding floor.
            assert!(ra.err_est >= bristle::engine::GPU_F32_FLOOR * rb.fz);
            // The estimates compared where the CPU's is above the f32 rounding of the sums
            // (below, both are noise under the floor that the GPU adds).
            if rb.err_est >= 1e-6 * rb.fz {
                est_ratio.push((ra.err_est - bristle::engine::GPU_F32_FLOOR * rb.fz) / rb.err_est);
            }
            let what =
                format!("seed {seed:#x} tire {t} {tire:?} {model:?} {s:?}: gpu {ra:?} cpu {rb:?}");
            if ef > worst_f.0 {
                worst_f = (ef, what.clone());
            }
            if em > worst_m.0 {
                worst_m = (em, what);
            }
        }
    }
    println!("{total} points ({full_sliding} fully sliding, {readhesion} with jump searches)");
    diffs.sort_by(f64::total_cmp);
    let q = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p) as usize];
    println!(
        "|dF|/Fz quantiles: 50 % {:.1e}, 90 % {:.1e}, 99 % {:.1e}, 99.9 % {:.1e}, max {:.1e}",
        q(&diffs, 0.5),
        q(&diffs, 0.9),
        q(&diffs, 0.99),
        q(&diffs, 0.999),
        diffs[diffs.len() - 1]
    );
    est_ratio.sort_by(f64::total_cmp);
    println!(
        "GPU err_est (less the floor) / CPU err_est quantiles ({} points): 5 % {:.2}, 50 % {:.2}, 95 % {:.2}",
        est_ratio.len(),
        q(&est_ratio, 0.05),
        q(&est_ratio, 0.5),
        q(&est_ratio, 0.95)
    );
    // The GPU's companions are the CPU's, on its own (f32) lines and splits (measured on the
    // points whose CPU estimate is at least 1e-6·F_z: 5 % 0.98, median 1.00, 95 % 1.02; the
    // companions solved from scratch before, each with its own search, gave 0.98, 1.00, 1.03:
    // in f32 the two agree alike). In f64 they agree to round-off
    // (gpu_f64_matches_cpu_to_1e_9).
    assert!(
        est_ratio.len() >= 1000,
        "{} estimates compared",
        est_ratio.len()
    );
    let (lo, hi) = (q(&est_ratio, 0.05), q(&est_ratio, 0.95));
    assert!(
        lo >= 0.9 && hi <= 1.1,
        "estimate ratio quantiles 5 % {lo}, 95 % {hi}"
    );
    println!("worst |dF| = {:.3e} Fz at {}", worst_f.0, worst_f.1);
    println!("worst |dM| = {:.3e} Fz·a at {}", worst_m.0, worst_m.1);
    assert!(total >= 2000);
    assert!(
        worst_f.0 <= 2e-4,
        "worst |dF| {:e} at {}",
        worst_f.0,
        worst_f.1
    );
    assert!(
        worst_m.0 <= 2e-4,
        "worst |dM| {:e} at {}",
        worst_m.0,
        worst_m.1
    );
}

/// σx, σy uniform in ±`s`, φ uniform in ±`spin`.
fn box_slips(rng: &mut Rng, n: usize, s: f64, spin: f64) -> Vec<Slip> {
    (0..n)
        .map(|_| Slip::new(rng.range(-s, s), rng.range(-s, s), rng.range(-spin, spin)))
        .collect()
}

#[test]
fn results_do_not_depend_on_the_chunk_size() {
    let mut g = gpu!();
    let tire = common::ellipse();
    let disc = Discretization::default();
    let mut rng = Rng(7);
    let slips = box_slips(&mut rng, 301, 0.3, 4.0);
    let whole = g.solve_batch(&tire, &disc, &slips).unwrap();
    g.set_chunk(7);
    let chunked = g.solve_batch(&tire, &disc, &slips).unwrap();
    for (a, b) in whole.iter().zip(&chunked) {
        assert_eq!(a.fx.to_bits(), b.fx.to_bits());
        assert_eq!(a.fy.to_bits(), b.fy.to_bits());
        assert_eq!(a.mz_d.to_bits(), b.mz_d.to_bits());
    }
}

#[test]
fn chapter_cases_on_the_gpu() {
    let mut g = gpu!();
    let ell = common::ellipse();
    let d = Discretization::default();
    for (tire, s, fy_n) in [
        (common::rect(), [0.0, -0.185, 0.21], 0.84),
        (ell.clone(), [0.0, 0.0, 3.33], 0.61),
        (ell, [0.0, -0.02, 3.0], 0.65),
    ] {
        let r = g
            .solve_batch(&tire, &d, &[Slip::new(s[0], s[1], s[2])])
            .unwrap();
        assert!((r[0].fy_n - fy_n).abs() <= 0.005, "{s:?}: {}", r[0].fy_n);
    }
}

#[test]
fn unsupported_discretization_is_an_error() {
    let mut g = gpu!();
    let d = Discretization {
        panels: 64,
        ..Discretization::default()
    };
    let e = g
        .solve_batch(&common::rect(), &d, &[Slip::new(0.0, 0.1, 1.0)])
        .unwrap_err();
    assert!(e.to_string().contains("panels"), "{e}");
}

#[test]
fn gpu_full_patch_matches_cpu() {
    use bristle::transient::full_patch::full_patch;
    use bristle::transient::{single::steady_force, Direction, Input};
    let mut k = require_gpu!(
        Need::Adapter,
        bristle::gpu::transient::open(true, bristle::gpu::steady::Precision::F32)
    );
    let mut rng = Rng(0x7a11_0005);
    let mut worst = (0.0f64, String::new());
    let mut n = 0;
    for t in 0..6 {
        let tire = Tire {
            a: rng.range(0.05, 0.1),
            b: rng.range(0.04, 0.07),
            p0: rng.range(2e5, 4e5),
            mu0: rng.range(0.8, 1.2),
            chi: 0.0,
            kx: rng.range(2e7, 5e7),
            ky: rng.range(2e7, 5e7),
            wx: rng.range(2e5, 8e5),
            wy: rng.range(1e5, 3e5),
            ..Tire::default()
        };
        let dir = if t % 2 == 0 {
            Direction::X
        } else {
            Direction::Y
        };
        let inputs: Vec<Input> = (0..9)
            .map(|c| {
                if c % 2 == 0 {
                    Input::Step {
                        sigma: rng.range(-0.35, 0.35),
                    }
                } else {
                    Input::Sine {
                        amplitude: rng.range(0.02, 0.25),
                        wavelength: rng.range(0.1, 1.0),
                        offset: rng.range(-0.05, 0.05),
                    }
                }
            })
            .collect();
        let (dist, cells) = (0.3, 80);
        let gpu = k
            .full_patch_batch(&tire, dir, &inputs, dist, cells)
            .unwrap();
        // The Illinois iteration stops once the root is resolved in f32: 2 bracket ends, the
        // iterations and the final evaluation (it was 43 fixed; measured 9.0–10.5, the issue asks
        // for at most 12).
        eprintln!(
            "tire {t}: {:.2} evaluations of F a step",
            k.evaluations_per_step
        );
        assert!(
            k.evaluations_per_step > 3.0 && k.evaluations_per_step <= 12.0,
            "{}",
            k.evaluations_per_step
        );
        let d = bristle::steady::Discretization::default();
        for (inp, g) in inputs.iter().zip(&gpu) {
            n += 1;
            let c = full_patch(&tire, dir, inp, dist, cells).unwrap();
            let scale = match inp {
                Input::Step { sigma } => *sigma,
                Input::Sine { amplitude, .. } => *amplitude,
                Input::Table { .. } => unreachable!(),
            };
            let i = dir.index();
            let mut sv = [0.0; 2];
            sv[i] = scale;
            let fs = steady_force(&tire, &d, sv)[i].abs();
            assert_eq!(g.s.len(), c.s.len());
            for (kk, (fg, fc)) in g.f.iter().zip(&c.f).enumerate() {
                let e = (fg[i] - fc[i]).abs() / fs;
                if e > worst.0 {
                    worst = (
                        e,
                        format!(
                            "tire {t} {tire:?} {dir:?} {inp:?} at s = {}: gpu {} cpu {}",
                            c.s[kk], fg[i], fc[i]
                        ),
                    );
                }
            }
            assert!((g.rho[0][i] - c.rho[0][i]).abs() <= 1e-6 * c.rho[0][i].abs().max(1e-9));
        }
    }
    println!(
        "{n} full-patch cases: worst |dF| = {:.3e} of |F_steady| at {}",
        worst.0, worst.1
    );
    assert!(n >= 50);
    assert!(worst.0 <= 5e-4, "worst {:e} at {}", worst.0, worst.1);
}

/// The f64 build of the same shader (own f64 transcendental functions) against the CPU:
/// the same discretized problem to 1e-9·Fz.
#[test]
fn gpu_f64_matches_cpu_to_1e_9() {
    use bristle::gpu::steady::Precision;
    let mut g = require_gpu!(Need::F64, GpuSolver::with_precision(true, Precision::F64));
    let mut c = CpuSolver;
    let mut rng = Rng(0xf64_0007);
    let (mut worst_f, mut worst_m, mut worst_e, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
    for t in 0..24 {
        let tire = random_tire(&mut rng);
        let model = SlidingModel::ALL[t % 3];
        let (_, slips, a, b) = both_engines(&mut g, &tire, model, &mut rng);
        for ((ra, rb), s) in a.iter().zip(&b).zip(&slips) {
            n += 1;
            let ef = (ra.fx - rb.fx).abs().max((ra.fy - rb.fy).abs()) / rb.fz;
            if ef > 1e-9 {
                eprintln!("MISMATCH {ef:e} {model:?} {tire:?} {s:?}: gpu {ra:?} cpu {rb:?}");
            }
            worst_f = worst_f.max(ef);
            worst_m = worst_m.max((ra.mz_d - rb.mz_d).abs() / (rb.fz * tire.a));
            worst_e = worst_e.max(estimate_gap(ra, rb, tire.a));
        }
    }
    // Pure spin on the ellipse (the spin centre, leading-edge switches and re-adhesions
    // born inside sliding lines: 5 splits a point, most found by the search): the second
    // pass solves only the pieces that held a change and keeps the others; none of these
    // points may leave the GPU.
    let ell = Tire {
        shape: bristle::model::Shape::Ellipse,
        ..Tire::default()
    };
    let spin: Vec<Slip> = (0..64)
        .map(|i| {
            let t = f64::from(i) * 0.7;
            let phi = if i % 2 == 0 { 5.0 } else { -3.33 };
            Slip::new(0.03 * t.cos() * (i % 7) as f64 / 6.0, 0.03 * t.sin(), phi)
        })
        .collect();
    let disc = Discretization::default();
    let a = g.solve_batch(&ell, &disc, &spin).unwrap();
    assert_eq!(g.fallbacks(), 0, "pure-spin points went to the CPU");
    let b = c.solve_batch(&ell, &disc, &spin).unwrap();
    let mut searched = 0;
    for ((ra, rb), s) in a.iter().zip(&b).zip(&spin) {
        n += 1;
        let ef = (ra.fx - rb.fx).abs().max((ra.fy - rb.fy).abs()) / rb.fz;
        if ef > 1e-9 {
            eprintln!("MISMATCH {ef:e} pure spin {s:?}: gpu {ra:?} cpu {rb:?}");
        }
        // The CPU's lines beyond its first pass: a search and the pieces it split.
        if rb.lines > 2 * (disc.panels * disc.nodes + 12) {
            searched += 1;
        }
        worst_f = worst_f.max(ef);
        worst_m = worst_m.max((ra.mz_d - rb.mz_d).abs() / (rb.fz * ell.a));
        worst_e = worst_e.max(estimate_gap(ra, rb, ell.a));
    }
    assert!(
        searched >= 48,
        "only {searched} of 64 pure-spin points searched"
    );
    println!(
        "f64 GPU vs CPU on {n} points: worst |dF| = {worst_f:.3e} Fz, |dM| = {worst_m:.3e} Fz·a, \
         error estimates within {worst_e:.3e} Fz"
    );
    assert!(
        worst_f <= 1e-9 && worst_m <= 1e-9,
        "{worst_f:e} {worst_m:e}"
    );
    // The GPU's companions are the CPU's (the same lines at half the steps, the solution's
    // edges on half the panels; a closed form's half the Gauss nodes): its estimates are the
    // CPU's plus the f64 rounding floor, to round-off (measured 6.1e-16·F_z).
    assert!(worst_e <= 1e-13, "error estimates differ by {worst_e:e} Fz");
}

/// The largest difference between an f64 GPU result's error estimates (less the rounding
/// floor, which a point the shader handed to the CPU does not carry) and the CPU's, relative
/// to F_z (M_z^D's over F_z·a).
fn estimate_gap(
    g: &bristle::steady::SteadyResult,
    c: &bristle::steady::SteadyResult,
    a: f64,
) -> f64 {
    let gap = |floor: f64| {
        [
            (g.err_est - floor - c.err_est) / c.fz,
            (g.err_est_mz - floor * a - c.err_est_mz) / (c.fz * a),
            (g.err_steps - c.err_steps) / c.fz,
            (g.err_lines - c.err_lines) / c.fz,
        ]
        .into_iter()
        .fold(0.0f64, |m, d| m.max(d.abs()))
    };
    gap(bristle::engine::GPU_F64_FLOOR * c.fz).min(gap(0.0))
}

/// A fine discretization (200 steps) with much stick-slip (χ ≈ 0.03, anisotropic, the
/// algebraic model): on llvmpipe this exceeds the driver's per-invocation work cap, the
/// shader flags the points it could not finish and the host solves them on the CPU — either
/// way the answers agree with the CPU.
#[test]
fn unfinished_points_fall_back_to_the_cpu() {
    let mut g = gpu!();
    let tire = Tire {
        shape: bristle::model::Shape::Ellipse,
        a: 0.076_145_510_195_241_02,
        b: 0.072_109_935_550_351_61,
        p0: 368_606.220_196_873_3,
        mu0: 0.730_509_423_581_283_9,
        chi: 0.033_692_082_573_944_57,
        kx: 23_415_319.346_943_468,
        ky: 40_287_741.584_692_07,
        ..Tire::default()
    };
    let disc = Discretization {
        model: SlidingModel::Algebraic,
        steps: 200,
        ..Discretization::default()
    };
    let slips: Vec<Slip> = (0..20)
        .map(|i| {
            let f = i as f64;
            Slip::new(
                0.3 * (f * 0.7).sin(),
                0.3 * (f * 1.3).cos(),
                4.0 * (f * 0.37).sin(),
            )
        })
        .collect();
    let a = g.solve_batch(&tire, &disc, &slips).unwrap();
    let b = CpuSolver.solve_batch(&tire, &disc, &slips).unwrap();
    println!("{} of {} points ran on the CPU", g.fallbacks(), slips.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.fx - y.fx).abs().max((x.fy - y.fy).abs()) <= 2e-4 * y.fz,
            "{x:?} vs {y:?}"
        );
    }
}

/// The GPU engine respects the mirror y → −y as the CPU does: mirrored points agree to
/// round-off in f32 and f64 (the same symmetric line placement, jump search and paired sums),
/// and a problem symmetric in y has Fy = M_z^D = 0.
#[test]
fn gpu_mirrored_points_agree() {
    use bristle::gpu::steady::Precision;
    for precision in [Precision::F32, Precision::F64] {
        let need = match precision {
            Precision::F32 => Need::Adapter,
            Precision::F64 => Need::F64,
        };
        let got = GpuSolver::with_precision(true, precision);
        let Some(mut g) = common::gpu_or_skip(need, &format!("{precision:?}"), got) else {
            continue;
        };
        let mut rng = Rng(0x6d69_7272_6f72_0003);
        let (mut worst, mut n, mut fell_back) = (0.0f64, 0, 0);
        for t in 0..16 {
            let mut tire = random_tire(&mut rng);
            if t % 3 == 0 {
                tire.chi = 0.0;
            }
            let mut slips = random_slips(&mut rng, 40);
            // A problem symmetric in y.
            slips.push(Slip::new(rng.range(-0.5, 0.5), 0.0, 0.0));
            let disc = Discretization::default();
            let mut last = None;
            for s in &slips {
                // Each pair in its own batch: a point that llvmpipe cuts short is solved on
                // the CPU, and a pair with one such point compares two engines, not a mirror.
                let r = g.solve_batch(&tire, &disc, &[*s, s.mirrored()]).unwrap();
                let (ra, rb) = (&r[0], &r[1]);
                last = Some(*ra);
                if g.fallbacks() > 0 {
                    fell_back += 1;
                    continue;
                }
                n += 1;
                let e = ((ra.fx - rb.fx).abs() / ra.fz)
                    .max((ra.fy + rb.fy).abs() / ra.fz)
                    .max((ra.mz_d + rb.mz_d).abs() / (ra.fz * tire.a));
                assert!(
                    e <= 1e-12,
                    "{precision:?} {tire:?} {s:?}: {ra:?} vs mirror {rb:?}"
                );
                worst = worst.max(e);
            }
            let sym = last.unwrap();
            assert!(
                sym.fy.abs() <= 1e-12 * sym.fz && sym.mz_d.abs() <= 1e-12 * sym.fz * tire.a,
                "{precision:?} {tire:?}: {sym:?}"
            );
        }
        println!("{precision:?}: {n} mirror pairs on the GPU ({fell_back} left to the CPU), worst {worst:e}");
        assert!(
            fell_back * 10 <= n,
            "{fell_back} of {n} pairs were not solved on the GPU"
        );
    }
}

/// `--tol` on the GPU: refined on the GPU down to what f32 supports (each result then meets
/// its estimate and the true error is within the tolerance), handed to the CPU below that
/// (counted; the answers are the CPU's), and in f64 on the GPU again.
#[test]
fn gpu_tol_refines_on_the_gpu_or_hands_to_the_cpu() {
    let mut g = gpu!();
    let mut rng = Rng(0x7010_0001);
    let tire = Tire {
        shape: bristle::model::Shape::Ellipse,
        ..Tire::default()
    };
    let slips = box_slips(&mut rng, 24, 0.15, 6.0);
    let coarse = Discretization {
        panels: 2,
        steps: 6,
        ..Discretization::default()
    };
    let reference = CpuSolver
        .solve_batch(&tire, &Discretization::default().refined(8), &slips)
        .unwrap();

    // f32, tol 1e-4: refined on the GPU.
    let d = Discretization {
        tol: Some(1e-4),
        ..coarse
    };
    let a = g.solve_batch(&tire, &d, &slips).unwrap();
    assert_eq!(g.tol_fallbacks(), 0);
    let refined = a
        .iter()
        .filter(|r| r.steps > coarse.steps || r.panels > coarse.panels)
        .count();
    println!(
        "f32, tol 1e-4: {refined} of {} points refined on the GPU",
        a.len()
    );
    assert!(refined > 0, "nothing refined: the test checks nothing");
    for (r, q) in a.iter().zip(&reference) {
        assert!(d.meets_tol(&tire, r), "{r:?}");
        let e = (r.fx - q.fx).abs().max((r.fy - q.fy).abs()) / q.fz;
        assert!(e <= 1e-4, "error {e:e} above the tolerance: {r:?}");
    }

    // f32, tol 1e-6: below f32's floor; the points that miss it go to the CPU.
    let d = Discretization {
        tol: Some(1e-6),
        ..coarse
    };
    let a = g.solve_batch(&tire, &d, &slips).unwrap();
    let c = CpuSolver.solve_batch(&tire, &d, &slips).unwrap();
    println!(
        "f32, tol 1e-6: {} of {} points to the CPU",
        g.tol_fallbacks(),
        a.len()
    );
    assert!(g.tol_fallbacks() > 0);
    let same = a.iter().zip(&c).filter(|(x, y)| x == y).count();
    assert!(
        same >= g.tol_fallbacks(),
        "{same} CPU answers for {} fallbacks",
        g.tol_fallbacks()
    );
    for (r, q) in a.iter().zip(&reference) {
        let e = (r.fx - q.fx).abs().max((r.fy - q.fy).abs()) / q.fz;
        assert!(e <= 1e-6, "error {e:e} above the tolerance: {r:?}");
    }

    // f64, tol 1e-6: on the GPU again, where the adapter has f64.
    let mut g64 = require_gpu!(
        Need::F64,
        GpuSolver::with_precision(true, bristle::engine::Precision::F64)
    );
    let a = g64.solve_batch(&tire, &d, &slips).unwrap();
    println!(
        "f64, tol 1e-6: {} of {} points to the CPU ({} for the tolerance); {:?}",
        g64.fallbacks(),
        a.len(),
        g64.tol_fallbacks(),
        a.iter().map(|r| (r.steps, r.panels)).collect::<Vec<_>>()
    );
    // Handed over for the tolerance only where the refinement outgrew the shader's 16 panels;
    // the rest of the CPU's share are points llvmpipe cut short at the finer steps.
    let beyond = a.iter().filter(|r| r.panels > 16).count();
    assert!(
        g64.tol_fallbacks() <= beyond,
        "{} > {beyond}",
        g64.tol_fallbacks()
    );
    assert!(g64.fallbacks() <= a.len() / 2, "most points left the GPU");
    for (r, q) in a.iter().zip(&reference) {
        assert!(d.meets_tol(&tire, r), "{r:?}");
        let e = (r.fx - q.fx).abs().max((r.fy - q.fy).abs()) / q.fz;
        assert!(e <= 1e-6, "error {e:e} above the tolerance: {r:?}");
    }
}

/// Without the estimate the GPU engine dispatches the solution only: the same forces.
#[test]
fn gpu_without_the_estimate_gives_the_same_forces() {
    let mut g = gpu!();
    let mut rng = Rng(0x7010_0002);
    let tire = random_tire(&mut rng);
    let slips = random_slips(&mut rng, 40);
    let d = Discretization::default();
    let off = Discretization {
        estimate: false,
        ..d
    };
    let a = g.solve_batch(&tire, &d, &slips).unwrap();
    let b = g.solve_batch(&tire, &off, &slips).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!(x.estimated && !y.estimated);
        assert_eq!((x.fx, x.fy, x.mz_d), (y.fx, y.fy, y.mz_d));
    }
}

/// The counting build of the steady kernel answers as the engine's build does and reports a
/// lane efficiency in (0, 1] for marched points (0/0 on the closed-form path of φ = 0); the
/// zone-change search on all lanes keeps pure-spin points above half the lanes (measured
/// 0.74 on the 61 × 61 workload of examples/gpu_workloads.rs). Where the adapter has
/// timestamps, the kernel time is reported.
#[test]
fn counting_build_matches_and_reports_lane_work() {
    use bristle::gpu::steady::{Precision, SteadyKernel};
    use bristle::gpu::GpuContext;
    let ctx = require_gpu!(Need::Adapter, GpuContext::open(true, false));
    let tire = Tire {
        shape: bristle::model::Shape::Ellipse,
        ..Tire::default()
    };
    let disc = Discretization {
        estimate: false,
        ..Discretization::default()
    };
    // Pure spin (φ = 5 1/m, |σ| <= 0.03), then a few φ = 0 points (closed form).
    let mut slips: Vec<Slip> = (0..7)
        .flat_map(|i| {
            (0..7).map(move |j| Slip::new(-0.03 + 0.01 * i as f64, -0.03 + 0.01 * j as f64, 5.0))
        })
        .collect();
    slips.extend((0..4).map(|i| Slip::new(0.05 * i as f64, 0.02, 0.0)));
    let mut plain = SteadyKernel::new(ctx.clone(), Precision::F32).unwrap();
    let mut counting = SteadyKernel::counting(ctx.clone(), Precision::F32).unwrap();
    let a = plain.solve(&tire, &disc, &slips).unwrap();
    let b = counting.solve(&tire, &disc, &slips).unwrap();
    let fz = tire.fz();
    let (mut useful, mut capacity) = (0u64, 0u64);
    for (k, (ra, rb)) in a.iter().zip(&b).enumerate() {
        assert_eq!(ra.splits, rb.splits, "point {k}");
        assert!(
            (ra.fx - rb.fx).abs().max((ra.fy - rb.fy).abs()) <= 1e-6 * fz,
            "point {k}"
        );
        assert_eq!(
            (ra.useful, ra.capacity),
            (0, 0),
            "the engine's build counts nothing"
        );
        assert!(
            rb.useful <= rb.capacity,
            "point {k}: {} > {}",
            rb.useful,
            rb.capacity
        );
        // Each workgroup's lane work on its first point.
        let pts = counting.layout().points as usize;
        if k % pts != 0 {
            assert_eq!((rb.useful, rb.capacity), (0, 0), "point {k}");
        } else if slips[k..(k + pts).min(slips.len())]
            .iter()
            .all(|s| s.phi == 0.0)
        {
            assert_eq!((rb.useful, rb.capacity), (0, 0), "closed forms, point {k}");
        } else {
            assert!(rb.useful > 0, "marched point {k}");
            useful += u64::from(rb.useful);
            capacity += u64::from(rb.capacity);
        }
    }
    let eff = useful as f64 / capacity as f64;
    println!(
        "pure-spin lane efficiency {eff:.3} over {} points",
        slips.len() - 4
    );
    assert!((0.5..=1.0).contains(&eff), "{eff}");
    if ctx.has_timestamps() {
        let k = plain
            .timings
            .kernel
            .expect("timestamps, but no kernel time");
        // The chunks are submitted in `upload` and run while the host waits and reads: the
        // kernel's time lies within the three.
        let t = plain.timings;
        assert!(
            k > 0.0 && k <= t.upload + t.dispatch + t.readback + 1e-3,
            "{k} vs {t:?}"
        );
    }
}

/// Points where the f32 search's edge lands within the merge tolerance of an old edge (a
/// piece narrower than the tolerance beside a leading-edge switch) and moves a piece the
/// second pass would keep: the kernel then solves every piece again rather than give up (they
/// went to the CPU, 4 of a 10⁶-point surface, before); the answers agree with the CPU.
#[test]
fn a_moved_kept_piece_is_solved_again_on_the_gpu() {
    let mut g = gpu!();
    let mut c = CpuSolver;
    let tire = Tire::default();
    let slips = [
        Slip::new(-0.266_366_366_366_366_35, 0.050_150_150_150_150_175, 0.5),
        Slip::new(0.266_366_366_366_366_3, 0.050_150_150_150_150_175, 0.5),
        Slip::new(-0.149_849_849_849_849_84, -0.199_699_699_699_699_7, 0.5),
        Slip::new(0.149_849_849_849_849_84, -0.199_699_699_699_699_7, 0.5),
    ];
    let disc = Discretization::default();
    let a = g.solve_batch(&tire, &disc, &slips).unwrap();
    assert_eq!(g.fallbacks(), 0);
    let b = c.solve_batch(&tire, &disc, &slips).unwrap();
    for ((ra, rb), s) in a.iter().zip(&b).zip(&slips) {
        let ef = (ra.fx - rb.fx).abs().max((ra.fy - rb.fy).abs()) / rb.fz;
        let em = (ra.mz_d - rb.mz_d).abs() / (rb.fz * tire.a);
        assert!(ef <= 2e-4 && em <= 2e-4, "{s:?}: {ef:e} {em:e}");
    }
}

/// A surface over several loads on the GPU: each chunk's tire is its load's (patch, pressure
/// and friction from the load model), and the GPU agrees with the CPU reference at every
/// load to the design's tolerance (2e-4 Fz, 2e-4 Fz·a for the moment).
#[test]
fn gpu_surface_across_loads_matches_cpu() {
    use bristle::surface::{Grid, Range, Request, XAxis, YAxis, ZAxis};
    let mut g = gpu!();
    let tire = Tire::from_toml_str(bristle::model::DEFAULT_PARAMS_LOAD_TOML, "<t>").unwrap();
    let grid = Grid {
        x: XAxis::Sigma(Range::parse("sx", "-0.3:0.3:7").unwrap()),
        y: YAxis::Sigma(Range::parse("sy", "-0.2:0.2:5").unwrap()),
        z: ZAxis::Phi(Range::single(1.5)),
        fz: Some(Range::parse("fz", "1680:5040:4").unwrap()),
    };
    let rows = |solver: &mut dyn Solver| {
        let mut out = Vec::new();
        Request::new(grid, Discretization::default(), 13)
            .run(
                &tire,
                solver,
                &std::sync::atomic::AtomicBool::new(false),
                |c| {
                    out.extend(c.res.iter().map(|r| (c.tire.a, *r)));
                    Ok(())
                },
                |_| {},
            )
            .unwrap();
        out
    };
    let (gpu, cpu) = (rows(&mut g), rows(&mut CpuSolver));
    assert_eq!(gpu.len(), 4 * 35);
    for (i, ((a, r), (_, c))) in gpu.iter().zip(&cpu).enumerate() {
        assert_eq!(r.fz, c.fz, "row {i}");
        let tol = 2e-4 * c.fz;
        assert!(
            (r.fx - c.fx).abs() <= tol && (r.fy - c.fy).abs() <= tol,
            "row {i}: GPU ({}, {}) CPU ({}, {})",
            r.fx,
            r.fy,
            c.fx,
            c.fy
        );
        assert!(
            (r.mz_d - c.mz_d).abs() <= tol * a,
            "row {i}: M_z^D {} vs {}",
            r.mz_d,
            c.mz_d
        );
    }
}
