//! The transient models of sect. 11.8 against their closed forms, the steady state, and
//! each other.

use bristle::analytic::{
    linear_stiffness, relaxation_lengths, transient_sine_gain, transient_step,
};
use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::{solve, Discretization};
use bristle::transient::full_patch::{full_patch, DEFAULT_CELLS};
use bristle::transient::single::Slips;
use bristle::transient::{single, Direction, Input, Trace};

fn tire0() -> Tire {
    // The data set (11.52) with χ = 0 (sect. 11.8.3).
    Tire {
        chi: 0.0,
        ..Tire::default()
    }
}

fn dirs() -> [(Direction, usize); 2] {
    [(Direction::X, 0), (Direction::Y, 1)]
}

#[test]
fn linear_step_is_11_137_and_the_63_percent_point_is_the_relaxation_length() {
    let t = tire0();
    let c = linear_stiffness(&t);
    let (sx, sy) = relaxation_lengths(&t);
    assert!((sx - 0.0756).abs() < 1e-12 && (sy - 0.3024).abs() < 1e-12); // 7.56 cm, 30.2 cm
    for ((dir, i), (cs, si)) in dirs()
        .into_iter()
        .zip([(c.c_sigma_x, sx), (c.c_sigma_y, sy)])
    {
        let sig = -0.07;
        let tr = single::linear(
            &t,
            Slips::one(dir, &Input::Step { sigma: sig }),
            8.0 * si,
            1e-5,
        );
        let mut worst = 0.0f64;
        for (s, f) in tr.s.iter().zip(&tr.f) {
            let want = transient_step(cs, si, sig, *s);
            worst = worst.max((f[i] - want).abs() / (cs * sig.abs()));
        }
        assert!(worst < 1e-6, "{dir:?}: {worst:e}");
        // The 63 % point (Fig. 11.55).
        let target = (1.0 - (-1f64).exp()) * (-cs * sig);
        let k = tr.f.iter().position(|f| f[i] >= target).unwrap();
        let (s0, s1, f0, f1) = (tr.s[k - 1], tr.s[k], tr.f[k - 1][i], tr.f[k][i]);
        let s63 = s0 + (target - f0) / (f1 - f0) * (s1 - s0);
        assert!(
            (s63 / si - 1.0).abs() < 1e-6,
            "{dir:?}: s63 = {s63}, s_i = {si}"
        );
    }
}

/// First harmonic (gain N per unit slip, phase lag rad) of the force over the last
/// `periods` full periods of a sine input.
fn first_harmonic(tr: &Trace, i: usize, wavelength: f64, amp: f64, periods: usize) -> (f64, f64) {
    let h = tr.s[1] - tr.s[0];
    let n = (periods as f64 * wavelength / h).round() as usize;
    let end = tr.s.len() - 1;
    let (mut a, mut b) = (0.0, 0.0);
    for k in end - n..end {
        let th = 2.0 * std::f64::consts::PI * tr.s[k] / wavelength;
        a += tr.f[k][i] * th.sin();
        b += tr.f[k][i] * th.cos();
    }
    a *= 2.0 / n as f64;
    b *= 2.0 / n as f64;
    (a.hypot(b) / amp, b.atan2(-a))
}

#[test]
fn linear_sine_is_11_138() {
    let t = tire0();
    let c = linear_stiffness(&t);
    let (sx, sy) = relaxation_lengths(&t);
    for ((dir, i), (cs, si)) in dirs()
        .into_iter()
        .zip([(c.c_sigma_x, sx), (c.c_sigma_y, sy)])
    {
        for wl in [0.3, 1.0, 4.0] {
            let amp = 0.01;
            // Exactly 400 samples per wavelength; run long enough for e^{-s/s_i} to vanish.
            let h = wl / 400.0;
            let periods = 4;
            let dist = (40.0 * si / wl).ceil() * wl + periods as f64 * wl;
            let inp = Input::Sine {
                amplitude: amp,
                wavelength: wl,
                offset: 0.0,
            };
            let tr = single::linear(&t, Slips::one(dir, &inp), dist, h);
            let (g, ph) = first_harmonic(&tr, i, wl, amp, periods);
            let (ga, pa) = transient_sine_gain(cs, si, amp, wl);
            assert!(
                (g * amp / ga - 1.0).abs() < 1e-6,
                "{dir:?} L={wl}: gain {} vs {ga}",
                g * amp
            );
            assert!(
                (ph / pa - 1.0).abs() < 1e-6,
                "{dir:?} L={wl}: phase {ph} vs {pa}"
            );
        }
    }
}

fn steady(t: &Tire, i: usize, sig: f64) -> f64 {
    let slip = if i == 0 {
        Slip::new(sig, 0.0, 0.0)
    } else {
        Slip::new(0.0, sig, 0.0)
    };
    let r = solve(t, &slip, &Discretization::default()).unwrap();
    [r.fx, r.fy][i]
}

#[test]
fn every_model_converges_to_the_steady_force() {
    let d = Discretization::default();
    for shape in [Shape::Rectangle, Shape::Ellipse] {
        let t = Tire { shape, ..tire0() };
        for (dir, i) in dirs() {
            for sig in [-0.21, -0.07, 0.05] {
                let inp = Input::Step { sigma: sig };
                let dist = 3.0;
                let h = 7.5e-4;
                let fz = t.fz();
                let want = steady(&t, i, sig);
                let mut traces = vec![
                    single::semi_nonlinear(&t, &d, Slips::one(dir, &inp), dist, h),
                    single::nonlinear(&t, &d, Slips::one(dir, &inp), dist, h),
                ];
                if shape == Shape::Rectangle {
                    traces.push(full_patch(&t, dir, &inp, dist, DEFAULT_CELLS).unwrap());
                }
                for tr in &traces {
                    let got = tr.f.last().unwrap()[i];
                    assert!(
                        (got - want).abs() <= 1e-4 * fz,
                        "{shape} {dir:?} {sig} {:?}: {got} vs steady {want}",
                        tr.model
                    );
                }
            }
            // The linear model is the steady force only in the linear range.
            let sig = 1e-3;
            let lin = single::linear(
                &t,
                Slips::one(dir, &Input::Step { sigma: sig }),
                3.0,
                7.5e-4,
            );
            let want = steady(&t, i, sig);
            assert!((lin.f.last().unwrap()[i] - want).abs() <= 1e-4 * t.fz());
        }
    }
}

#[test]
fn full_patch_rho0_is_11_147_and_signs_follow_the_steady_state() {
    let t = tire0();
    for (dir, i) in dirs() {
        let w = [t.wx, t.wy][i];
        for sig in [-0.21, -0.07, 0.1] {
            let tr = full_patch(&t, dir, &Input::Step { sigma: sig }, 0.3, DEFAULT_CELLS).unwrap();
            let want = w * sig / (w + 4.0 * t.a * t.b * t.kx);
            assert!(
                (tr.rho[0][i] - want).abs() <= 1e-14 * want.abs(),
                "{dir:?}: {}",
                tr.rho[0][i]
            );
            // The first step's ρ tends to ρ(0) as the cells shrink (O(Δs)).
            let fine = full_patch(
                &t,
                dir,
                &Input::Step { sigma: sig },
                0.01,
                4 * DEFAULT_CELLS,
            )
            .unwrap();
            let (e1, e4) = ((tr.rho[1][i] - want).abs(), (fine.rho[1][i] - want).abs());
            assert!(e4 < 0.3 * e1, "{e1:e} {e4:e}");
        }
    }
    // A step of −0.21 in σx (driving) gives a positive Fx, for every model.
    let d = Discretization::default();
    let inp = Input::Step { sigma: -0.21 };
    for tr in [
        single::linear(&t, Slips::one(Direction::X, &inp), 0.3, 7.5e-4),
        single::semi_nonlinear(&t, &d, Slips::one(Direction::X, &inp), 0.3, 7.5e-4),
        single::nonlinear(&t, &d, Slips::one(Direction::X, &inp), 0.3, 7.5e-4),
        full_patch(&t, Direction::X, &inp, 0.3, DEFAULT_CELLS).unwrap(),
    ] {
        assert!(tr.f[10..].iter().all(|f| f[0] > 0.0), "{:?}", tr.model);
    }
}

#[test]
fn full_patch_converges_under_refinement() {
    let t = tire0();
    for (dir, i) in dirs() {
        for sig in [-0.21, -0.07] {
            let inp = Input::Step { sigma: sig };
            let dist = 0.6;
            let reference = full_patch(&t, dir, &inp, dist, 16 * DEFAULT_CELLS).unwrap();
            let fs = steady(&t, i, sig).abs();
            let at = |tr: &Trace, s: f64| {
                // Linear interpolation of F at s.
                let h = tr.s[1];
                let k = ((s / h).floor() as usize).min(tr.s.len() - 2);
                let w = (s - tr.s[k]) / h;
                tr.f[k][i] * (1.0 - w) + tr.f[k + 1][i] * w
            };
            let checks: Vec<f64> = (1..=60).map(|m| m as f64 * 0.01).collect();
            let err = |cells: usize| {
                let tr = full_patch(&t, dir, &inp, dist, cells).unwrap();
                checks
                    .iter()
                    .map(|&s| (at(&tr, s) - at(&reference, s)).abs())
                    .fold(0.0, f64::max)
                    / fs
            };
            let (e1, e2, e4) = (
                err(DEFAULT_CELLS / 2),
                err(DEFAULT_CELLS),
                err(2 * DEFAULT_CELLS),
            );
            let order = (e2 / e4).log2();
            println!("{dir:?} {sig}: errors {e1:.2e} {e2:.2e} {e4:.2e}, order {order:.2}");
            assert!(e1 > e2 && e2 > e4, "not converging");
            assert!(order >= 0.9, "order {order}");
            // The default grid against a 4× refined one, at every output s.
            let d = full_patch(&t, dir, &inp, dist, DEFAULT_CELLS).unwrap();
            let r4 = full_patch(&t, dir, &inp, dist, 4 * DEFAULT_CELLS).unwrap();
            let worst =
                d.s.iter()
                    .zip(&d.f)
                    .map(|(s, f)| (f[i] - at(&r4, *s)).abs())
                    .fold(0.0, f64::max)
                    / fs;
            assert!(
                worst <= 2e-3,
                "{dir:?} {sig}: default vs 4x refined {worst:e}"
            );
        }
    }
}

#[test]
fn full_patch_assumptions_are_checked() {
    let e = full_patch(
        &Tire {
            shape: Shape::Ellipse,
            ..tire0()
        },
        Direction::X,
        &Input::Step { sigma: -0.1 },
        0.1,
        DEFAULT_CELLS,
    )
    .unwrap_err();
    assert!(e.to_string().contains("rectangular"), "{e}");
    let e = full_patch(
        &Tire::default(),
        Direction::X,
        &Input::Step { sigma: -0.1 },
        0.1,
        DEFAULT_CELLS,
    )
    .unwrap_err();
    assert!(e.to_string().contains("mu0 = mu1"), "{e}");
}

/// The shapes of Figs. 11.56 and 11.58: the full patch builds up force more slowly at
/// first and reaches the steady state after about one patch length; the nonlinear single
/// point is faster than the semi-nonlinear one for the large step; changing the carcass
/// stiffness only rescales s for the single-point models, not for the full patch.
#[test]
fn shapes_of_figs_11_56_and_11_58() {
    let t = tire0();
    let d = Discretization::default();
    let h = 7.5e-4;
    for (dir, i) in dirs() {
        for sig in [-0.07, -0.21] {
            let inp = Input::Step { sigma: sig };
            let semi = single::semi_nonlinear(&t, &d, Slips::one(dir, &inp), 1.0, h);
            let non = single::nonlinear(&t, &d, Slips::one(dir, &inp), 1.0, h);
            let full = full_patch(&t, dir, &inp, 1.0, DEFAULT_CELLS).unwrap();
            let k = (0.01 / h).round() as usize; // s = 1 cm
            assert!(
                full.f[k][i] < semi.f[k][i] && full.f[k][i] < non.f[k][i],
                "{dir:?} {sig}"
            );
            assert!(non.f[k][i] >= semi.f[k][i]);
            let fs = steady(&t, i, sig);
            if dir == Direction::X && sig == -0.21 {
                // Fast in x (w_x = k_t): the large step is all but steady once the patch has
                // rolled a little more than its own length (every bristle renewed).
                let k2 = (0.2 / h).round() as usize;
                assert!(
                    (full.f[k2][i] - fs).abs() < 1e-3 * fs.abs(),
                    "{sig}: {}",
                    full.f[k2][i]
                );
                assert!((semi.f[k2][i] - fs).abs() > 5e-3 * fs.abs());
            }
        }
        // Horizontal scaling with the carcass stiffness (single-point models only).
        let inp = Input::Step { sigma: -0.21 };
        let stiff = Tire {
            wx: 2.0 * t.wx,
            wy: 2.0 * t.wy,
            ..t.clone()
        };
        let a = single::semi_nonlinear(&t, &d, Slips::one(dir, &inp), 0.6, h);
        let b = single::semi_nonlinear(&stiff, &d, Slips::one(dir, &inp), 0.3, h / 2.0);
        for k in 0..b.s.len() {
            assert!((a.f[k][i] - b.f[k][i]).abs() < 1e-6 * a.f[k][i].abs().max(1.0));
        }
        let fa = full_patch(&t, dir, &inp, 0.6, 100).unwrap();
        let fb = full_patch(&stiff, dir, &inp, 0.3, 200).unwrap();
        let dev = (0..fb.s.len())
            .map(|k| (fa.f[k][i] - fb.f[k][i]).abs())
            .fold(0.0, f64::max);
        assert!(
            dev > 0.01 * fa.f.last().unwrap()[i].abs(),
            "full patch scaled: {dev}"
        );
    }
}

#[test]
fn combined_slip_single_point_models() {
    use bristle::transient::single::{linear, nonlinear, semi_nonlinear};
    let t = tire0();
    let d = Discretization::default();
    let (ix, iy) = (Input::Step { sigma: 0.1 }, Input::Step { sigma: -0.08 });
    let both = Slips {
        x: Some(&ix),
        y: Some(&iy),
    };
    let r = solve(&t, &Slip::new(0.1, -0.08, 0.0), &d).unwrap();
    for tr in [
        semi_nonlinear(&t, &d, both, 3.0, 7.5e-4),
        nonlinear(&t, &d, both, 3.0, 7.5e-4),
    ] {
        let f = tr.f.last().unwrap();
        assert!((f[0] - r.fx).abs() <= 1e-4 * r.fz && (f[1] - r.fy).abs() <= 1e-4 * r.fz);
        // The force stays collinear with ρ (isotropic, φ = 0) throughout.
        for (rho, f) in tr.rho.iter().zip(&tr.f).skip(1) {
            assert!(
                (rho[0] * f[1] - rho[1] * f[0]).abs()
                    <= 1e-9 * f[0].hypot(f[1]) * rho[0].hypot(rho[1])
            );
        }
    }
    // With one component zero the combined models are the one-direction ones.
    let only_x = Slips {
        x: Some(&ix),
        y: None,
    };
    let a = nonlinear(&t, &d, only_x, 0.3, 7.5e-4);
    let b = single::nonlinear(&t, &d, Slips::one(Direction::X, &ix), 0.3, 7.5e-4);
    assert_eq!(a.f, b.f);
    // The linear model is uncoupled.
    let l = linear(&t, both, 0.3, 7.5e-4);
    let lx = single::linear(&t, Slips::one(Direction::X, &ix), 0.3, 7.5e-4);
    for (p, q) in l.f.iter().zip(&lx.f) {
        assert_eq!(p[0], q[0]);
    }
}
