//! The sampled field: the separation line, bounds on the stress, consistency with the
//! patch totals.

mod common;
use bristle::analytic::rect_xs;
use bristle::slip::Slip;
use bristle::steady::field::{field, ZoneState};
use bristle::steady::Discretization;

#[test]
fn separation_line_of_a_rectangle_is_11_104() {
    let tire = common::rect();
    for s in [0.04, 0.08, 0.2] {
        let slip = Slip::new(0.0, -s, 0.0);
        let f = field(&tire, &slip, &Discretization::default(), 21, 9).unwrap();
        for &(_, xs) in &f.separation {
            assert!((xs - rect_xs(&tire, s)).abs() < 1e-12, "{s}: {xs}");
        }
        // Points ahead of x_s adhere, behind slide.
        for p in &f.points {
            let want = if p.x > rect_xs(&tire, s) {
                ZoneState::Adhesion
            } else {
                ZoneState::Sliding
            };
            assert_eq!(p.state, want, "{p:?}");
        }
    }
}

#[test]
fn stress_within_friction_limits() {
    let tire = common::ellipse();
    let f = field(
        &tire,
        &Slip::new(0.0, -0.02, 3.0),
        &Discretization::default(),
        30,
        20,
    )
    .unwrap();
    for p in &f.points {
        let x0 = tire.shape.x0(tire.a, tire.b, p.y);
        let pr = tire.p0 * (1.0 - (p.x / x0).powi(2));
        let t = p.t[0].hypot(p.t[1]);
        match p.state {
            ZoneState::Adhesion => assert!(t <= tire.mu0 * pr * (1.0 + 1e-9), "{p:?}"),
            ZoneState::Sliding => assert!((t - tire.mu1() * pr).abs() <= 1e-6 * tire.p0, "{p:?}"),
        }
    }
    // Pure spin: adhesion along the whole central line (Fig. 11.42).
    let f = field(
        &tire,
        &Slip::new(0.0, 0.0, 3.33),
        &Discretization::default(),
        40,
        21,
    )
    .unwrap();
    let centre: Vec<_> = f.points.iter().filter(|p| p.y.abs() < 1e-12).collect();
    assert!(!centre.is_empty());
    assert!(centre.iter().all(|p| p.state == ZoneState::Adhesion));
}

#[test]
fn grid_sums_approach_the_patch_force() {
    // A fine display grid, summed as a midpoint rule, reproduces the solver's force.
    let tire = common::rect();
    let slip = Slip::new(0.05, -0.1, 0.3);
    let (nx, ny) = (400, 200);
    let f = field(&tire, &slip, &Discretization::default(), nx, ny).unwrap();
    let da = (2.0 * tire.a / nx as f64) * (2.0 * tire.b / ny as f64);
    let fx: f64 = f.points.iter().map(|p| p.t[0] * da).sum();
    let fy: f64 = f.points.iter().map(|p| p.t[1] * da).sum();
    let r = f.result;
    println!(
        "midpoint-rule sums: dFx = {:e} Fz, dFy = {:e} Fz",
        (fx - r.fx).abs() / r.fz,
        (fy - r.fy).abs() / r.fz
    );
    // Measured 7.0e-5 and 3.3e-5: the midpoint rule is O(h) across the stress jump at x_s.
    assert!((fx - r.fx).abs() < 3e-4 * r.fz, "{fx} vs {}", r.fx);
    assert!((fy - r.fy).abs() < 3e-4 * r.fz, "{fy} vs {}", r.fy);
}
