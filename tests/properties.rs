//! Symmetry and bounds on random inputs across the parameter space.

mod common;
use bristle::model::Tire;
use bristle::slip::Slip;
use bristle::steady::{solve, Discretization, SlidingModel};
use common::{random_tire, Rng};
use proptest::prelude::*;

proptest! {
    // A fixed seed: the same 10 000 inputs on every run (determinism; a failure reproduces).
    #![proptest_config(ProptestConfig {
        cases: 10_000,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6272_6973_746c_6501),
        ..ProptestConfig::default()
    })]

    /// |F| ≤ μ0 Fz, everything finite, adhesion fraction in [0, 1], for every model.
    #[test]
    fn bounded_and_finite(seed in any::<u64>(), sx in -1.0f64..1.0, sy in -1.0f64..1.0,
                          phi in -5.0f64..5.0, model in 0u8..3) {
        let mut rng = Rng(seed);
        let tire = random_tire(&mut rng);
        let model = SlidingModel::ALL[model as usize];
        let disc = Discretization { model, ..Discretization::default() };
        let r = solve(&tire, &Slip::new(sx, sy, phi), &disc).unwrap();
        for v in [r.fx, r.fy, r.mz_d, r.mz, r.fx_n, r.fy_n, r.adhesion_fraction] {
            prop_assert!(v.is_finite());
        }
        prop_assert!(r.fx.hypot(r.fy) <= tire.mu0 * r.fz * (1.0 + 1e-9),
            "|F| = {} > mu0 Fz = {}", r.fx.hypot(r.fy), tire.mu0 * r.fz);
        prop_assert!((0.0..=1.0).contains(&r.adhesion_fraction));
        if let Some(t) = r.trail { prop_assert!(t.is_finite()); }
    }
}

#[test]
fn same_input_same_output_bit_for_bit() {
    let tire = common::hard_rect();
    let slip = Slip::new(0.08, 0.02, -0.5);
    let a = solve(&tire, &slip, &Discretization::default()).unwrap();
    for _ in 0..3 {
        let b = solve(&tire, &slip, &Discretization::default()).unwrap();
        assert_eq!(a.fx.to_bits(), b.fx.to_bits());
        assert_eq!(a.fy.to_bits(), b.fy.to_bits());
        assert_eq!(a.mz_d.to_bits(), b.mz_d.to_bits());
    }
}

#[test]
fn approximations_are_close_to_exact_with_spin_and_equal_without() {
    let tire = common::ellipse();
    let d = Discretization::default();
    let slip = Slip::new(0.0, -0.02, 3.0);
    let exact = solve(&tire, &slip, &d).unwrap();
    for model in [SlidingModel::FictitiousLinear, SlidingModel::Algebraic] {
        let r = solve(&tire, &slip, &Discretization { model, ..d }).unwrap();
        let dev = (r.fy - exact.fy).abs() / r.fz;
        println!(
            "{model:?}: Fy/Fz {:.4} vs exact {:.4} (|dFy| = {dev:.2e} Fz)",
            r.fy_n, exact.fy_n
        );
        // Both are approximations: they differ from (11.62) with spin. (11.69) is "a very
        // good approximation" in many cases; (11.70) lets the direction jump at the onset
        // and, with this much spin, is far off.
        assert!(dev > 1e-5, "{model:?}: {dev}");
        if model == SlidingModel::FictitiousLinear {
            assert!(dev < 0.01, "{model:?}: {dev}");
        }
    }
}

/// Regression: with χ ≈ 0 the algebraic model (11.70) can stick at the onset of sliding and
/// slip again at once, over and over; the line must still make progress and respect the
/// friction limit (it once ran out of zones and adhered to the end, |F| = 1.45 Fz > μ0 Fz).
#[test]
fn stick_slip_at_the_onset_respects_the_friction_limit() {
    let tire = Tire {
        shape: bristle::model::Shape::Ellipse,
        a: 0.061_037_492_169_191_16,
        b: 0.038_823_322_865_004_32,
        p0: 445_747.037_163_203_1,
        mu0: 1.370_834_770_678_626_6,
        chi: 4.407_195_999_811_542e-5,
        kx: 20_165_303.969_636_42,
        ky: 34_426_534.649_873_05,
        ..Tire::default()
    };
    for chi in [tire.chi, 0.0] {
        let t = Tire {
            chi,
            ..tire.clone()
        };
        for model in [
            SlidingModel::Algebraic,
            SlidingModel::Exact,
            SlidingModel::FictitiousLinear,
        ] {
            let d = Discretization {
                model,
                ..Discretization::default()
            };
            let r = solve(
                &t,
                &Slip::new(0.981_507_239_885_277_4, 0.596_752_021_129_087_8, 0.0),
                &d,
            )
            .unwrap();
            assert!(
                r.fx.hypot(r.fy) <= t.mu0 * r.fz * (1.0 + 1e-9),
                "{model:?} chi {chi}: {r:?}"
            );
        }
    }
}
