//! The field solver against the chapter's closed forms: φ = 0 exactly, and the
//! linear-range stiffnesses.

mod common;
use bristle::analytic::{self, ellipse_ft, linear_stiffness, rect_ft, rect_mz_d, sigma_s};
use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::{make_line, solve, solve_line, Discretization, NoObserver, SlidingModel};
use common::Rng;

#[test]
fn phi0_rectangle_and_ellipse_equal_11_107_11_119_to_1e_9() {
    let disc = Discretization::default();
    let mut rng = Rng(0x5eed_0001);
    let mut worst = 0.0f64;
    for chi in [0.0, 0.2, 0.35] {
        for shape in [Shape::Rectangle, Shape::Ellipse] {
            let tire = Tire {
                shape,
                chi,
                ..Tire::default()
            };
            let ss = sigma_s(&tire);
            let smax = if shape == Shape::Rectangle {
                3.0 * ss
            } else {
                ss
            };
            for _ in 0..200 {
                let s = rng.range(0.0, smax);
                let th = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
                let slip = Slip::new(s * th.cos(), s * th.sin(), 0.0);
                let r = solve(&tire, &slip, &disc).unwrap();
                let ft = match shape {
                    Shape::Rectangle => rect_ft(&tire, s), // μ1 Fz beyond σ_s (11.110)
                    _ => ellipse_ft(&tire, s),
                };
                let (fx, fy) = if s > 0.0 {
                    (-slip.sx / s * ft, -slip.sy / s * ft)
                } else {
                    (0.0, 0.0)
                };
                let e = (r.fx - fx).abs().max((r.fy - fy).abs()) / r.fz;
                worst = worst.max(e);
                assert!(
                    e <= 1e-9,
                    "{shape} chi={chi} slip={slip:?}: ({}, {}) vs ({fx}, {fy}), err {e:e}·Fz",
                    r.fx,
                    r.fy
                );
                if shape == Shape::Rectangle {
                    let mz = rect_mz_d(&tire, slip.sx, slip.sy);
                    let em = (r.mz_d - mz).abs() / (r.fz * tire.a);
                    assert!(em <= 1e-9, "MzD {slip:?}: {} vs {mz}", r.mz_d);
                }
            }
        }
    }
    println!("worst |ΔF|/Fz vs closed forms: {worst:e}");
}

#[test]
fn full_sliding_phi0_gives_mu1_fz() {
    // Only the rectangle can slide everywhere: on the ellipse the short lines near ±b need
    // ever larger slip (sect. 11.5.2).
    let shape = Shape::Rectangle;
    for chi in [0.0, 0.2, 0.35] {
        let tire = Tire {
            chi,
            ..Tire::default()
        };
        let s = 1.01 * sigma_s(&tire);
        let r = solve(
            &tire,
            &Slip::new(0.6 * s, -0.8 * s, 0.0),
            &Discretization::default(),
        )
        .unwrap();
        let ft = r.fx.hypot(r.fy);
        assert!(
            (ft - tire.mu1() * r.fz).abs() <= 1e-9 * r.fz,
            "{shape}: {ft} vs {}",
            tire.mu1() * r.fz
        );
        assert_eq!(r.adhesion_fraction, 0.0);
    }
}

/// The marcher itself (not the φ = 0 fast path) is exact for φ = 0 on a line: constant
/// direction, exact transition, exact quadrature — for every sliding model and for the
/// anisotropic integrator run with kx = ky.
#[test]
fn marcher_is_exact_on_phi0_lines() {
    let tire = Tire::default();
    let disc = Discretization::default();
    for s in [0.01, 0.08, 0.15, 0.25, 0.4] {
        let slip = Slip::new(0.6 * s, -0.8 * s, 0.0);
        let (fx, fy) = analytic::rect_forces(&tire, slip.sx, slip.sy);
        for model in SlidingModel::ALL {
            for general in [false, true] {
                let mut line = make_line(&tire, &slip, &Discretization { model, ..disc }, 0.01);
                line.force_general = general;
                let lf = solve_line(&line, &mut NoObserver);
                let w = 2.0 * tire.b;
                let e = (lf.fx * w - fx).abs().max((lf.fy * w - fy).abs()) / tire.fz();
                assert!(e < 1e-11, "s={s} {model:?} general={general}: err {e:e}");
            }
        }
    }
}

/// Slopes at zero slip (central differences, O(h) from the |σ| term of (11.107)).
#[test]
fn linear_limit_slopes_equal_11_84_11_85_11_89() {
    let disc = Discretization::default();
    for shape in [Shape::Rectangle, Shape::Ellipse] {
        let tire = Tire {
            shape,
            ..Tire::default()
        };
        let c = linear_stiffness(&tire);
        let cs = analytic::c_sigma(&tire);
        let (cphi_closed, cmphi_closed) = match shape {
            Shape::Rectangle => (tire.a / 3.0 * cs, tire.b * tire.b / 3.0 * cs), // (11.85)
            _ => (3.0 * std::f64::consts::PI * tire.a / 32.0 * cs, c.c_m_phi),   // (11.89)
        };
        assert!((c.c_phi / cphi_closed - 1.0).abs() < 1e-12);
        assert!((c.c_m_phi / cmphi_closed - 1.0).abs() < 1e-12);
        let f = |sx: f64, sy: f64, phi: f64| solve(&tire, &Slip::new(sx, sy, phi), &disc).unwrap();
        let h = 1e-7;
        let d_sx = (f(h, 0.0, 0.0).fx - f(-h, 0.0, 0.0).fx) / (2.0 * h);
        let d_sy = (f(0.0, h, 0.0).fy - f(0.0, -h, 0.0).fy) / (2.0 * h);
        let d_msy = (f(0.0, h, 0.0).mz_d - f(0.0, -h, 0.0).mz_d) / (2.0 * h);
        let hp = 1e-5;
        let d_phi = (f(0.0, 0.0, hp).fy - f(0.0, 0.0, -hp).fy) / (2.0 * hp);
        let d_mphi = (f(0.0, 0.0, hp).mz_d - f(0.0, 0.0, -hp).mz_d) / (2.0 * hp);
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(rel(-d_sx, cs) < 1e-5, "{shape} C_sigma {} vs {cs}", -d_sx);
        assert!(
            rel(-d_sy, cs) < 1e-5,
            "{shape} C_sigma(y) {} vs {cs}",
            -d_sy
        );
        assert!(rel(d_msy, c.c_m_sigma) < 1e-5, "{shape} C_Msigma {d_msy}");
        assert!(
            rel(d_phi, cphi_closed) < 1e-4,
            "{shape} C_phi {d_phi} vs {cphi_closed}"
        );
        assert!(
            rel(d_mphi, cmphi_closed) < 1e-4,
            "{shape} C_Mphi {d_mphi} vs {cmphi_closed}"
        );
    }
}

#[test]
fn generalized_slip_stiffness_11_116_from_the_solver() {
    // −∂Fy/∂σy at σy = 0 from the solver equals (11.116), hence exercise 11.9.10.
    let tire = Tire::default();
    let disc = Discretization::default();
    for sx in [0.05, 0.1, 0.2] {
        let h = 1e-6;
        let fp = solve(&tire, &Slip::new(sx, h, 0.0), &disc).unwrap().fy;
        let fm = solve(&tire, &Slip::new(sx, -h, 0.0), &disc).unwrap().fy;
        let num = -(fp - fm) / (2.0 * h);
        let closed = analytic::rect_c_sigma_tilde(&tire, sx);
        assert!((num / closed - 1.0).abs() < 1e-6, "{sx}: {num} vs {closed}");
    }
}
