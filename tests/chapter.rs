//! The chapter's printed values, within their printed precision
//! (transcribed in tests/data/chapter-values.toml, a copy of shared/data).

use bristle::analytic;
use bristle::model::{Shape, Tire};
use bristle::slip::{camber_from_phi, phi_from_camber};
use bristle::steady::{solve, Discretization};
use serde::Deserialize;

#[derive(Deserialize)]
struct Values {
    figure: Vec<Figure>,
    rectangle_translational: RectTrans,
    exercise_11_9_10: Ex10,
    exercise_11_9_12: Ex12,
    relaxation: Relax,
}

#[derive(Deserialize)]
struct Figure {
    id: String,
    shape: String,
    slip: [f64; 3],
    a: Option<f64>,
    b: Option<f64>,
    fx_n: Option<f64>,
    fy_n: Option<f64>,
    fy_n_corrected: Option<f64>,
    mz_d: Option<f64>,
}

#[derive(Deserialize)]
#[allow(
    dead_code,
    reason = "the Magic Formula fits are not a brush-model output"
)]
struct RectTrans {
    c_sigma: f64,
    sigma_s: f64,
    sigma_p: f64,
    ft_peak: f64,
    ft_sliding: f64,
    magic_formula_four_conditions: toml::Table,
    magic_formula_asymptote_0_7: toml::Table,
}

#[derive(Deserialize)]
struct Ex10 {
    chi_0_2: [f64; 3],
    chi_0_1: [f64; 3],
}

#[derive(Deserialize)]
struct Ex12 {
    phi: [f64; 3],
    gamma_deg: [f64; 3],
}

#[derive(Deserialize)]
struct Relax {
    s_x: f64,
    s_y: f64,
}

fn values() -> Values {
    let text = include_str!("data/chapter-values.toml");
    toml::from_str(text).expect("chapter-values.toml parses")
}

/// Half a unit of the last printed digit: forces are printed with two decimals.
const FORCE_TOL: f64 = 0.005;
/// Moments are printed to 0.1 N·m, and the slips of those figures are themselves rounded
/// (φ = 0.70, σy = ±0.03): one unit of the printed digit.
const MOMENT_TOL: f64 = 0.1;

#[test]
fn printed_figures() {
    let v = values();
    let disc = Discretization::default();
    let mut checked = 0;
    for f in &v.figure {
        let shape = match f.shape.as_str() {
            "rectangle" => Shape::Rectangle,
            "ellipse" => Shape::Ellipse,
            s => panic!("unknown shape {s}"),
        };
        let d = Tire::default();
        let tire = Tire {
            shape,
            a: f.a.unwrap_or(d.a),
            b: f.b.unwrap_or(d.b),
            ..d
        };
        let slip = bristle::slip::Slip::new(f.slip[0], f.slip[1], f.slip[2]);
        let r = solve(&tire, &slip, &disc).unwrap();
        if let Some(fx) = f.fx_n {
            assert!(
                (r.fx_n - fx).abs() <= FORCE_TOL,
                "{}: fx_n {} vs printed {fx}",
                f.id,
                r.fx_n
            );
            checked += 1;
        }
        // Fig. 11.20c prints Fy/Fz = 0.76, but (11.119) gives 0.736 and the printed
        // Fx/Fz = −0.25 is consistent with 0.736: the 0.76 is a misprint, test 0.736.
        let fy_want = f.fy_n_corrected.or(f.fy_n);
        if let Some(fy) = fy_want {
            assert!(
                (r.fy_n - fy).abs() <= FORCE_TOL,
                "{}: fy_n {} vs printed {fy}",
                f.id,
                r.fy_n
            );
            checked += 1;
        }
        if let Some(m) = f.mz_d {
            assert!(
                (r.mz_d - m).abs() <= MOMENT_TOL,
                "{}: mz_d {} vs printed {m}",
                f.id,
                r.mz_d
            );
            checked += 1;
        }
        if f.id == "11.20c" {
            // The misprinted value itself is *not* reproduced.
            assert!((r.fy_n - 0.76).abs() > 0.02);
        }
    }
    assert!(checked >= 25, "only {checked} values checked");
}

#[test]
fn rectangle_translational_numbers() {
    let v = values().rectangle_translational;
    let t = Tire::default();
    assert!((analytic::c_sigma(&t) - v.c_sigma).abs() <= 50.0); // 37.8 kN
    assert!((analytic::sigma_s(&t) - v.sigma_s).abs() <= 0.005); // printed 0.27
    assert!((analytic::rect_sigma_peak(&t) - v.sigma_p).abs() <= 0.005);
    let disc = Discretization::default();
    let peak = solve(&t, &bristle::slip::Slip::new(0.0, -v.sigma_p, 0.0), &disc).unwrap();
    assert!((peak.fy - v.ft_peak).abs() <= 5.0, "peak {}", peak.fy); // 2.84 kN
    assert!((analytic::rect_mu_peak(&t) * t.fz() - v.ft_peak).abs() <= 5.0);
    let slide = solve(&t, &bristle::slip::Slip::new(0.3, 0.0, 0.0), &disc).unwrap();
    assert!((slide.fx.abs() - v.ft_sliding).abs() <= 5.0); // 2.80 kN
                                                           // The peak of the solver's curve is at σ_p: F(σ_p) ≥ F(σ_p ± 0.01).
    for ds in [-0.01, 0.01] {
        let r = solve(
            &t,
            &bristle::slip::Slip::new(0.0, -(v.sigma_p + ds), 0.0),
            &disc,
        )
        .unwrap();
        assert!(r.fy < peak.fy);
    }
}

#[test]
fn exercise_11_9_10_generalized_slip_stiffness() {
    // The exercise evaluates (11.116) with the rounded σ_s = 0.27 ("we know from
    // Sect. 11.5.1 that in this case σ_s = 0.27"); with the exact σ_s = 0.2667 the same
    // formula gives values within 0.007 of the printed ones (0.625 for 0.63, 0.403 for 0.41).
    let v = values().exercise_11_9_10;
    let c116 = |sx: f64, ss: f64, chi: f64| {
        let r = sx / ss;
        1.0 - r * (1.0 + 2.0 * chi) / (1.0 + chi) + r * r * (1.0 + 3.0 * chi) / (3.0 * (1.0 + chi))
    };
    for (chi, want) in [(0.2, v.chi_0_2), (0.1, v.chi_0_1)] {
        let t = Tire {
            chi,
            ..Tire::default()
        };
        for (sx, w) in [0.05, 0.1, 0.2].into_iter().zip(want) {
            let printed_way = c116(sx, 0.27, chi);
            assert!(
                (printed_way - w).abs() <= 0.005,
                "chi {chi} sx {sx}: {printed_way} vs {w}"
            );
            let exact = analytic::rect_c_sigma_tilde(&t, sx) / analytic::c_sigma(&t);
            assert!((exact - c116(sx, analytic::sigma_s(&t), chi)).abs() < 1e-12);
            assert!(
                (exact - w).abs() <= 0.007,
                "chi {chi} sx {sx}: {exact} vs {w}"
            );
        }
    }
}

#[test]
fn exercise_11_9_12_camber_for_spin() {
    let v = values().exercise_11_9_12;
    for (phi, g) in v.phi.into_iter().zip(v.gamma_deg) {
        let got = camber_from_phi(phi, 0.0, 0.25).unwrap().to_degrees();
        assert!((got - g).abs() <= 0.05, "{phi}: {got} vs {g}");
        assert!((phi_from_camber(g.to_radians(), 0.0, 0.25).unwrap() - phi).abs() < 2e-3);
    }
}

#[test]
fn relaxation_lengths() {
    let v = values().relaxation;
    let (sx, sy) = analytic::relaxation_lengths(&Tire::default());
    assert!((sx - v.s_x).abs() < 1e-12 && (sy - v.s_y).abs() < 1e-12);
}
