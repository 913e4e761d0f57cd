//! Convergence under refinement for spin and combined slip (no closed form there):
//! the observed order of the sliding march, and the default discretization against an
//! 8× refined run.

mod common;
use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::{solve, Discretization, SteadyResult};

fn err(r: &SteadyResult, rr: &SteadyResult, a: f64) -> (f64, f64) {
    (
        (r.fx - rr.fx).abs().max((r.fy - rr.fy).abs()) / r.fz,
        (r.mz_d - rr.mz_d).abs() / (r.fz * a),
    )
}

fn cases() -> Vec<(&'static str, Tire, Slip)> {
    let ell = common::ellipse();
    vec![
        // Some lines slide from the leading edge, others adhere first; switch near y = 0.
        (
            "hard rectangle",
            common::hard_rect(),
            Slip::new(0.08, 0.02, -0.5),
        ),
        (
            "pure spin ellipse (Fig. 11.42d)",
            ell.clone(),
            Slip::new(0.0, 0.0, 3.33),
        ),
        (
            "pure spin ellipse, phi = 5",
            ell.clone(),
            Slip::new(0.0, 0.0, 5.0),
        ),
        (
            "ellipse Fig. 11.50b",
            ell.clone(),
            Slip::new(0.0, -0.02, 3.0),
        ),
        (
            "ellipse Fig. 11.52b",
            ell.clone(),
            Slip::new(0.0, -0.03, 0.7),
        ),
        ("ellipse Fig. 11.54c", ell, Slip::new(-0.15, 0.0, 2.0)),
        (
            "rectangle Fig. 11.47",
            common::rect(),
            Slip::new(0.0, -0.185, 0.21),
        ),
        (
            "rectangle Fig. 11.44",
            common::rect(),
            Slip::new(0.0, 0.0, 0.21),
        ),
        (
            "rectangle combined",
            common::rect(),
            Slip::new(0.1, -0.1, 1.0),
        ),
        (
            "rectangle full sliding + spin",
            common::rect(),
            Slip::new(0.5, 0.6, 4.0),
        ),
        (
            "anisotropic rectangle",
            Tire {
                ky: 1.5e7,
                ..Tire::default()
            },
            Slip::new(0.05, -0.1, 0.5),
        ),
        (
            "anisotropic ellipse",
            Tire {
                shape: Shape::Ellipse,
                kx: 2e7,
                ky: 4e7,
                ..Tire::default()
            },
            Slip::new(0.0, 0.03, 2.5),
        ),
        (
            "superellipse n = 4",
            Tire {
                shape: Shape::Superellipse { n: 4.0 },
                ..Tire::default()
            },
            Slip::new(0.02, -0.05, 1.5),
        ),
    ]
}

#[test]
fn default_is_within_2e_5_of_8x_refined() {
    let d = Discretization::default();
    let mut worst = (0.0f64, 0.0f64);
    for (name, tire, slip) in cases() {
        let r = solve(&tire, &slip, &d).unwrap();
        let rr = solve(&tire, &slip, &d.refined(8)).unwrap();
        let (ef, em) = err(&r, &rr, tire.a);
        println!(
            "{name:34} |dF| = {ef:.2e} Fz, |dMzD| = {em:.2e} Fz·a, splits {}",
            r.splits
        );
        assert!(ef <= 2e-5, "{name}: |dF| = {ef:e} Fz");
        assert!(em <= 2e-5, "{name}: |dMzD| = {em:e} Fz·a");
        worst = (worst.0.max(ef), worst.1.max(em));
    }
    println!("worst: {:.2e} Fz, {:.2e} Fz·a", worst.0, worst.1);
}

#[test]
fn sliding_march_converges_at_high_order() {
    // Lines fixed (converged); steps 8, 16, 32 against a 96× finer reference (3072): the
    // extrapolated step is third order (fourth-order Runge–Kutta for anisotropic K).
    for (name, tire, slip) in cases() {
        let base = Discretization {
            panels: 16,
            nodes: 8,
            ..Discretization::default()
        };
        let reference = solve(
            &tire,
            &slip,
            &Discretization {
                steps: 3072,
                ..base
            },
        )
        .unwrap();
        let errs: Vec<f64> = [8, 16, 32]
            .iter()
            .map(|&steps| {
                let r = solve(&tire, &slip, &Discretization { steps, ..base }).unwrap();
                err(&r, &reference, tire.a).0
            })
            .collect();
        let order = (errs[0] / errs[2]).log2() / 2.0;
        println!("{name}: errors {errs:?}, observed order over 8 -> 32 steps {order:.2}");
        // At least second order over a 4x refinement (third on most cases: the extrapolated
        // step), down to the floor of 2e-7·Fz that the jump location (1e-7 of the width) and
        // the pieces touching the edges leave; printed above.
        assert!(
            order >= 1.9 || errs[2] <= 2e-7,
            "{name}: observed order {order:.2} < 1.9 ({errs:?})"
        );
    }
}

#[test]
fn lines_converge_fast_once_split_at_jumps() {
    // The hard case has a leading-edge switch near y = 0: with the split, refining the
    // lines 10× changes the answer by < 1e-7·Fz. (What remains is the sliding march's own
    // error, which varies in small steps with y as ⌈steps·ℓ/2x0⌉ changes.)
    let tire = common::hard_rect();
    let slip = Slip::new(0.08, 0.02, -0.5);
    let steps = 48;
    let a = solve(
        &tire,
        &slip,
        &Discretization {
            panels: 4,
            nodes: 6,
            steps,
            ..Default::default()
        },
    )
    .unwrap();
    let b = solve(
        &tire,
        &slip,
        &Discretization {
            panels: 32,
            nodes: 8,
            steps,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(a.splits >= 1);
    let (ef, em) = err(&a, &b, tire.a);
    assert!(ef < 1e-7 && em < 1e-7, "lines: {ef:e} {em:e}");
}
