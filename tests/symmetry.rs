//! The mirror y → −y maps the problem (σx, σy, φ) onto (σx, −σy, −φ) with
//! (Fx, Fy, M_z^D) → (Fx, −Fy, −M_z^D): the discretization respects it by construction
//! (mirror-symmetric lines and edges, a search of the zone-sequence changes that does not
//! depend on which end is left, sums taken in mirrored pairs), so mirrored points agree to
//! round-off and problems symmetric in y give Fy = M_z^D = 0.

mod common;
use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::{solve, Discretization, SlidingModel};
use common::Rng;

/// A random tire over the whole tested range: all shapes, ky/kx from 0.3 to 3 (half the
/// cases isotropic), χ = 0 in a third of the cases, μ0 from 0.05 to 3.
fn wide_tire(rng: &mut Rng) -> Tire {
    let shape = match rng.next_u64() % 3 {
        0 => Shape::Rectangle,
        1 => Shape::Ellipse,
        _ => Shape::Superellipse {
            n: rng.range(2.5, 8.0),
        },
    };
    let k = 10f64.powf(rng.range(6.5, 8.0));
    let ky = if rng.next_u64().is_multiple_of(2) {
        k
    } else {
        k * 10f64.powf(rng.range(-0.5, 0.5))
    };
    Tire {
        shape,
        a: rng.range(0.02, 0.15),
        b: rng.range(0.02, 0.12),
        p0: rng.range(1e5, 8e5),
        mu0: 10f64.powf(rng.range(0.05f64.log10(), 3f64.log10())),
        chi: if rng.next_u64().is_multiple_of(3) {
            0.0
        } else {
            rng.range(0.0, 0.5)
        },
        kx: k,
        ky,
        ..Tire::default()
    }
}

/// A random slip: combined slip up to full sliding, small σy, spin |φ| up to 200 1/m
/// (log-uniform from 0.01), a tenth of the cases without spin.
fn wide_slip(rng: &mut Rng) -> Slip {
    let sx = rng.range(-1.0, 1.0) * 10f64.powf(rng.range(-3.0, 0.7));
    let sy = match rng.next_u64() % 4 {
        0 => rng.range(-1e-3, 1e-3),
        _ => rng.range(-1.0, 1.0) * 10f64.powf(rng.range(-3.0, 0.3)),
    };
    let phi = if rng.next_u64().is_multiple_of(10) {
        0.0
    } else {
        let m = 10f64.powf(rng.range(-2.0, 200f64.log10()));
        if rng.next_u64().is_multiple_of(2) {
            m
        } else {
            -m
        }
    };
    Slip::new(sx, sy, phi)
}

/// 10⁴ random mirror pairs agree bit for bit, for every sliding model (the construction
/// guarantees it; the issue asks for 1e-12·Fz).
#[test]
fn mirrored_points_agree_bit_for_bit() {
    let mut rng = Rng(0x6d69_7272_6f72_0001);
    let models = SlidingModel::ALL;
    let mut chi0 = 0usize;
    const N: usize = 10_000;
    for i in 0..N {
        let tire = wide_tire(&mut rng);
        let slip = wide_slip(&mut rng);
        // Mostly the exact model; every fifth case one of the approximations.
        let model = if i % 5 == 0 {
            models[1 + (i / 5) % 2]
        } else {
            models[0]
        };
        let disc = Discretization {
            model,
            ..Discretization::default()
        };
        let r = solve(&tire, &slip, &disc).unwrap();
        let m = solve(&tire, &slip.mirrored(), &disc).unwrap();
        assert!(
            r.fx == m.fx
                && r.fy == -m.fy
                && r.mz_d == -m.mz_d
                && r.adhesion_fraction == m.adhesion_fraction,
            "case {i}: {tire:?} {slip:?} {model:?}: {r:?} vs mirror {m:?}"
        );
        chi0 += usize::from(tire.chi == 0.0);
    }
    println!("{N} mirror pairs ({chi0} with chi = 0) agree bit for bit");
    assert!(chi0 > N / 4, "the set must exercise chi = 0");
}

/// Problems symmetric in y — no lateral slip and no spin, on every shape, isotropic or not,
/// χ = 0 or not — give Fy = M_z^D = 0 exactly.
#[test]
fn symmetric_problems_have_no_lateral_force() {
    let mut rng = Rng(0x6d69_7272_6f72_0002);
    for i in 0..2_000 {
        let tire = wide_tire(&mut rng);
        let sx = rng.range(-1.0, 1.0) * 10f64.powf(rng.range(-3.0, 0.7));
        for slip in [Slip::new(sx, 0.0, 0.0), Slip::new(sx, -0.0, -0.0)] {
            let r = solve(&tire, &slip, &Discretization::default()).unwrap();
            assert!(
                r.fy == 0.0 && r.mz_d == 0.0,
                "case {i}: {tire:?} {slip:?}: {r:?}"
            );
            assert!(r.fx.abs() > 0.0);
        }
    }
}
