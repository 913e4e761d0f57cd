//! The GPU engine (f32) held to the CPU reference (f64). Runs on any adapter wgpu finds
//! (lavapipe in CI); reported as skipped when there is none, unless BRISTLE_REQUIRE_GPU=1,
//! where a missing adapter is a failure.

mod common;
use bristle::engine::{CpuSolver, GpuSolver, Solver};
use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::{Discretization, SlidingModel};
use common::Rng;

fn gpu() -> Option<GpuSolver> {
    match GpuSolver::new(true) {
        Ok(g) => {
            eprintln!("GPU engine on {}", g.device());
            Some(g)
        }
        Err(e) => {
            if std::env::var("BRISTLE_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("BRISTLE_REQUIRE_GPU=1 but no GPU adapter: {e}");
            }
            eprintln!("SKIPPED: no GPU adapter ({e})");
            None
        }
    }
}

fn random_tire(rng: &mut Rng) -> Tire {
    let shape = match rng.next_u64() % 3 {
        0 => Shape::Rectangle,
        1 => Shape::Ellipse,
        _ => Shape::Superellipse {
            n: rng.range(2.5, 8.0),
        },
    };
    let k = rng.range(2e7, 6e7);
    let aniso = rng.next_u64() % 2 == 0;
    Tire {
        shape,
        a: rng.range(0.04, 0.1),
        b: rng.range(0.03, 0.08),
        p0: rng.range(2e5, 5e5),
        mu0: rng.range(0.6, 1.4),
        chi: rng.range(0.0, 0.5),
        kx: k,
        ky: if aniso { k * rng.range(0.5, 2.0) } else { k },
        ..Tire::default()
    }
}

#[test]
fn gpu_matches_cpu_on_random_inputs() {
    let Some(mut g) = gpu() else { return };
    let mut c = CpuSolver;
    let seed = 0x6e11_0003;
    let mut rng = Rng(seed);
    let mut worst_f = (0.0f64, String::new());
    let mut worst_m = (0.0f64, String::new());
    let mut total = 0;
    let (mut full_sliding, mut readhesion) = (0, 0);
    for t in 0..48 {
        let tire = random_tire(&mut rng);
        let model = if t % 8 == 7 {
            SlidingModel::FictitiousLinear
        } else if t % 8 == 6 {
            SlidingModel::Algebraic
        } else {
            SlidingModel::Exact
        };
        let disc = Discretization {
            model,
            ..Discretization::default()
        };
        let slips: Vec<Slip> = (0..50)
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
            .collect();
        let a = g.solve_batch(&tire, &disc, &slips).unwrap();
        let b = c.solve_batch(&tire, &disc, &slips).unwrap();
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

#[test]
fn results_do_not_depend_on_the_chunk_size() {
    let Some(mut g) = gpu() else { return };
    let tire = common::ellipse();
    let disc = Discretization::default();
    let mut rng = Rng(7);
    let slips: Vec<Slip> = (0..301)
        .map(|_| {
            Slip::new(
                rng.range(-0.3, 0.3),
                rng.range(-0.3, 0.3),
                rng.range(-4.0, 4.0),
            )
        })
        .collect();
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
    let Some(mut g) = gpu() else { return };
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
    let Some(mut g) = gpu() else { return };
    let d = Discretization {
        panels: 64,
        ..Discretization::default()
    };
    let e = g
        .solve_batch(&common::rect(), &d, &[Slip::new(0.0, 0.1, 1.0)])
        .unwrap_err();
    assert!(e.to_string().contains("panels"), "{e}");
}
