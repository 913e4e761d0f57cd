//! The validation set of the steady accuracy: 60 seeded cases (every shape, isotropic and
//! anisotropic K, χ = 0 and > 0, spin up to 20 1/m, combined slip, full sliding) against
//! references converged by refinement. Checks the default discretization, `--tol`, and the
//! error estimate `err_est` against the true error.

mod common;
use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::{solve, Discretization, SteadyResult};
use common::Rng;
use rayon::prelude::*;

/// The seeded cases: every fourth with χ = 0, every seventh far into full sliding, every
/// third with a small spin (|φ| ≤ 2 1/m), the rest up to 20 1/m.
fn cases() -> Vec<(Tire, Slip)> {
    let mut rng = Rng(0xB415_7E57);
    (0..60)
        .map(|i| {
            let mut tire = common::random_tire(&mut rng);
            if i % 4 == 0 {
                tire.chi = 0.0;
            }
            let s = if i % 7 == 0 { 0.6 } else { 0.12 };
            let spin = if i % 3 == 0 { 2.0 } else { 20.0 };
            let slip = Slip::new(rng.range(-s, s), rng.range(-s, s), rng.range(-spin, spin));
            (tire, slip)
        })
        .collect()
}

/// (force error / Fz, moment error / (Fz a)).
fn err(r: &SteadyResult, q: &SteadyResult, a: f64) -> (f64, f64) {
    (
        (r.fx - q.fx).abs().max((r.fy - q.fy).abs()) / r.fz,
        (r.mz_d - q.mz_d).abs() / (r.fz * a),
    )
}

struct Row {
    tire: Tire,
    slip: Slip,
    def: SteadyResult,
    tol: SteadyResult,
    /// The reference (16× refined) and its distance to the 8× refined solution.
    reference: SteadyResult,
    ref_conv: (f64, f64),
}

fn rows() -> Vec<Row> {
    let d = Discretization::default();
    let t = Discretization {
        tol: Some(1e-6),
        ..d
    };
    cases()
        .into_par_iter()
        .map(|(tire, slip)| {
            let r8 = solve(&tire, &slip, &d.refined(8)).unwrap();
            let reference = solve(&tire, &slip, &d.refined(16)).unwrap();
            Row {
                def: solve(&tire, &slip, &d).unwrap(),
                tol: solve(&tire, &slip, &t).unwrap(),
                ref_conv: err(&r8, &reference, tire.a),
                reference,
                tire,
                slip,
            }
        })
        .collect()
}

#[test]
fn validation_set() {
    let rows = rows();
    assert!(rows.len() >= 50);
    let shapes = |f: fn(&Shape) -> bool| rows.iter().filter(|r| f(&r.tire.shape)).count();
    assert!(shapes(|s| *s == Shape::Rectangle) >= 10);
    assert!(shapes(|s| *s == Shape::Ellipse) >= 10);
    assert!(shapes(|s| matches!(s, Shape::Superellipse { .. })) >= 10);
    assert!(rows.iter().filter(|r| r.tire.ky != r.tire.kx).count() >= 10);
    assert!(rows.iter().filter(|r| r.tire.chi == 0.0).count() >= 10);
    assert!(
        rows.iter()
            .filter(|r| r.def.adhesion_fraction == 0.0)
            .count()
            >= 3
    );

    let mut good = 0;
    let (mut good_m, mut not_below_m) = (0, 0);
    let mut worst = [0.0f64; 4];
    for (i, r) in rows.iter().enumerate() {
        let a = r.tire.a;
        // The references converged: 8x and 16x refined agree to 2e-7 (third order: the
        // 16x one is within ~3e-8 of the limit).
        assert!(
            r.ref_conv.0 <= 2e-7 && r.ref_conv.1 <= 2e-7,
            "case {i}: reference not converged {:?}",
            r.ref_conv
        );
        let (ef, em) = err(&r.def, &r.reference, a);
        let (tf, tm) = err(&r.tol, &r.reference, a);
        let est = r.def.err_est / r.def.fz;
        let est_m = r.def.err_est_mz / (r.def.fz * a);
        // Below the references' resolution the ratio means nothing: a case agrees there if
        // the estimate is down there too.
        let ok = |e: f64, t: f64| {
            if t <= 3e-8 {
                e <= 3e-7
            } else {
                (t / 3.0..=10.0 * t).contains(&e)
            }
        };
        let agree = ok(est, ef);
        good += usize::from(agree);
        good_m += usize::from(ok(est_m, em));
        not_below_m += usize::from(em <= 3e-8 || est_m >= em / 3.0);
        println!(
            "{i:2} {:<22} ky/kx {:.2} chi {:.2} ({:7.3}, {:7.3}, {:7.2}) default {ef:.1e} {em:.1e} \
             est {est:.1e} {est_m:.1e} ratio {:5.2} {:5.2}{} | tol 1e-6: {tf:.1e} {tm:.1e} \
             ({} steps, {} panels, est {:.1e}) | ref conv {:.0e}",
            r.tire.shape.to_string(),
            r.tire.ky / r.tire.kx,
            r.tire.chi,
            r.slip.sx,
            r.slip.sy,
            r.slip.phi,
            est / ef,
            est_m / em,
            if agree && ok(est_m, em) { "" } else { " <-" },
            r.tol.steps,
            r.tol.panels,
            r.tol.err_est / r.tol.fz,
            r.ref_conv.0.max(r.ref_conv.1)
        );
        assert!(ef <= 2e-5 && em <= 2e-5, "case {i}: default {ef:e} {em:e}");
        assert!(
            tf <= 1e-6 && tm <= 1e-6,
            "case {i}: --tol 1e-6 gave {tf:e} {tm:e}"
        );
        worst = [
            worst[0].max(ef),
            worst[1].max(em),
            worst[2].max(tf),
            worst[3].max(tm),
        ];
    }
    let n = rows.len();
    let share = |k: usize| 100.0 * k as f64 / n as f64;
    println!(
        "worst: default {:.1e} Fz, {:.1e} Fz·a; --tol 1e-6 {:.1e} Fz, {:.1e} Fz·a; err_est within \
         [1/3, 10] of the force error on {good}/{n} ({:.0} %); err_est_mz within [1/3, 10] of \
         the moment error on {good_m}/{n} ({:.0} %), not below 1/3 of it on {not_below_m}/{n}",
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        share(good),
        share(good_m),
    );
    // err_est (the forces, N) and err_est_mz within a factor 10 and never below a third of
    // the true error on 95 % of the cases; the moment's never below a third on 95 % as well
    // (where it is off by more than 10 it is too large: printed above).
    assert!(share(good) >= 95.0, "err_est agrees on only {good}/{n}");
    assert!(
        share(good_m) >= 95.0,
        "err_est_mz agrees on only {good_m}/{n}"
    );
    assert!(
        share(not_below_m) >= 95.0,
        "err_est_mz below a third of the error on {} of {n}",
        n - not_below_m
    );
}

#[test]
fn the_estimate_does_not_change_the_answer() {
    // `--no-estimate` skips the companions only: the same numbers bit for bit.
    let d = Discretization::default();
    let off = Discretization {
        estimate: false,
        ..d
    };
    for (i, (tire, slip)) in cases().iter().enumerate() {
        let (a, b) = (
            solve(tire, slip, &d).unwrap(),
            solve(tire, slip, &off).unwrap(),
        );
        assert!(a.estimated && !b.estimated);
        assert_eq!(
            (a.fx, a.fy, a.mz_d, a.adhesion_fraction),
            (b.fx, b.fy, b.mz_d, b.adhesion_fraction),
            "case {i}"
        );
        assert!(a.lines > b.lines && b.err_est == 0.0);
    }
}
