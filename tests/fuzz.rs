//! Random input fuzz (fixed seed): parameter files and slips across the whole allowed range
//! and beyond it, all shapes, anisotropy, χ, μ0, the three sliding models. Every input is
//! either solved — finite forces within the friction limit — or refused with a message that
//! names the input; never a panic, never "internal error", never a NaN.

mod common;

use bristle::engine::{CpuSolver, Solver};
use bristle::model::Tire;
use bristle::slip::Slip;
use bristle::steady::{Discretization, SlidingModel};
use common::Rng;

/// Log-uniform magnitude in [10^lo, 10^hi] with a random sign when `signed`.
fn mag(rng: &mut Rng, lo: f64, hi: f64, signed: bool) -> f64 {
    let v = 10f64.powf(rng.range(lo, hi));
    if signed && rng.next_u64().is_multiple_of(2) {
        -v
    } else {
        v
    }
}

/// A parameter value: usually inside its range, sometimes far outside (or not finite).
fn param(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    match rng.next_u64() % 150 {
        0 => mag(rng, -300.0, 300.0, true),
        1 => f64::NAN,
        2 => 0.0,
        _ => 10f64.powf(rng.range(lo.log10(), hi.log10())),
    }
}

fn random_toml(rng: &mut Rng) -> String {
    let shape = ["rectangle", "ellipse", "superellipse"][(rng.next_u64() % 3) as usize];
    let mut t = format!(
        "[patch]\nshape = \"{shape}\"\na = {:e}\nb = {:e}\n",
        param(rng, 1e-4, 10.0),
        param(rng, 1e-4, 10.0)
    );
    if shape == "superellipse" {
        t += &format!("n = {:e}\n", 2.0 + param(rng, 1e-3, 998.0));
    }
    if rng.next_u64().is_multiple_of(2) {
        t += &format!("[pressure]\np0 = {:e}\n", param(rng, 1.0, 1e10));
    } else {
        t += &format!("[pressure]\nfz = {:e}\n", param(rng, 1e-3, 1e8));
    }
    let chi = if rng.next_u64().is_multiple_of(4) {
        0.0
    } else {
        param(rng, 1e-4, 10.0)
    };
    t += &format!(
        "[friction]\nmu0 = {:e}\nchi = {chi:e}\n",
        param(rng, 1e-3, 10.0)
    );
    if rng.next_u64().is_multiple_of(2) {
        t += &format!("[tread]\nk = {:e}\n", param(rng, 1e3, 1e13));
    } else {
        // Ratios up to 10^1.6, across the allowed 20.
        let kx = param(rng, 1e3, 1e13);
        let ky = kx * 10f64.powf(rng.range(-1.6, 1.6));
        t += &format!("[tread]\nkx = {kx:e}\nky = {ky:e}\n");
    }
    t += &format!(
        "[carcass]\nwx = {:e}\nwy = {:e}\n[wheel]\nrr = {:e}\nc_r = {:e}\n",
        param(rng, 1e2, 1e12),
        param(rng, 1e2, 1e12),
        param(rng, 1e-3, 10.0),
        param(rng, 1e-3, 10.0) - 5.0
    );
    // NaN is not TOML: spell it as TOML does.
    t.replace("NaN", "nan")
}

fn random_slip(rng: &mut Rng, tire: Option<&Tire>) -> (f64, f64, f64) {
    let a = tire.map_or(0.1, |t| t.a.max(t.b));
    let comp = |rng: &mut Rng, scale: f64| match rng.next_u64() % 10 {
        0 => 0.0,
        1 => mag(rng, -300.0, -5.0, true),
        2 => mag(rng, 5.0, 300.0, true) * scale,
        3 => f64::NAN,
        _ => mag(rng, -4.0, 1.0, true) * scale,
    };
    let sx = comp(rng, 1.0);
    let sy = comp(rng, 1.0);
    let phi = match rng.next_u64() % 5 {
        0 => 0.0,
        1 => mag(rng, 0.0, 4.5, true) / a,
        _ => comp(rng, 1.0 / a),
    };
    (sx, sy, phi)
}

const NAMES: [&str; 19] = [
    "patch.a",
    "patch.b",
    "patch.n",
    "pressure.p0",
    "pressure.fz",
    "friction.mu0",
    "friction.chi",
    "tread.k",
    "tread.kx",
    "tread.ky",
    "carcass.wx",
    "carcass.wy",
    "wheel.rr",
    "wheel.c_r",
    "`sx`",
    "`sy`",
    "`phi",
    "patch.shape",
    "mutually exclusive",
];

#[test]
fn ten_thousand_random_inputs() {
    let mut rng = Rng(0xB415_71E0_0000_0008);
    let models = SlidingModel::ALL;
    let (mut solved, mut refused_tire, mut refused_slip) = (0, 0, 0);
    let t0 = std::time::Instant::now();
    // A watchdog names a case that runs for more than 20 s (a hang would otherwise be silent).
    let current = std::sync::Arc::new(std::sync::Mutex::new((
        0usize,
        std::time::Instant::now(),
        String::new(),
    )));
    {
        let c = current.clone();
        std::thread::spawn(move || loop {
            std::thread::sleep(std::time::Duration::from_secs(5));
            let g = c.lock().unwrap();
            if g.1.elapsed().as_secs() > 20 {
                eprintln!(
                    "case {} running for {} s: {}",
                    g.0,
                    g.1.elapsed().as_secs(),
                    g.2
                );
            }
        });
    }
    for case in 0..10_000 {
        let text = random_toml(&mut rng);
        let tire = Tire::from_toml_str(&text, "<fuzz>");
        let (sx, sy, phi) = random_slip(&mut rng, tire.as_ref().ok());
        let disc = Discretization {
            model: models[case % 3],
            ..Discretization::default()
        };
        // FUZZ_ONLY=N re-runs one case (the generator still draws every case before it).
        if let Some(only) = std::env::var("FUZZ_ONLY")
            .ok()
            .and_then(|v| v.parse::<usize>().ok())
        {
            if case != only {
                continue;
            }
            eprintln!(
                "case {case}: ({sx:e}, {sy:e}, {phi:e}) {:?}\n{text}",
                disc.model
            );
        }
        let tire = match tire {
            Ok(t) => t,
            Err(e) => {
                let m = e.to_string();
                assert!(
                    NAMES.iter().any(|n| m.contains(n)) && !m.contains("internal"),
                    "case {case}: refusal does not name the key: {m}\n{text}"
                );
                refused_tire += 1;
                continue;
            }
        };
        let tc = std::time::Instant::now();
        *current.lock().unwrap() = (
            case,
            tc,
            format!("({sx:e}, {sy:e}, {phi:e}) {:?}\n{text}", disc.model),
        );
        let res = std::panic::catch_unwind(|| {
            let slip = Slip::checked(sx, sy, phi)?;
            CpuSolver.solve_batch(&tire, &disc, &[slip])
        });
        let res = res.unwrap_or_else(|_| {
            panic!("case {case}: panic at (sx, sy, phi) = ({sx:e}, {sy:e}, {phi:e})\n{text}")
        });
        let dt = tc.elapsed().as_secs_f64();
        if dt > 0.2 {
            eprintln!("slow case {case}: {dt:.2} s at ({sx:e}, {sy:e}, {phi:e})\n{text}");
        }
        match res {
            Ok(r) => {
                let r = r[0];
                for v in [r.fx, r.fy, r.mz_d, r.mz, r.adhesion_fraction] {
                    assert!(
                        v.is_finite(),
                        "case {case}: non-finite {r:?} at ({sx:e}, {sy:e}, {phi:e})\n{text}"
                    );
                }
                let f = r.fx.hypot(r.fy);
                assert!(
                    f <= tire.mu0 * r.fz * (1.0 + 1e-6),
                    "case {case}: |F| = {f} > mu0 Fz at ({sx:e}, {sy:e}, {phi:e})\n{text}"
                );
                solved += 1;
            }
            Err(e) => {
                let m = e.to_string();
                assert!(
                    ["`sx`", "`sy`", "`phi"].iter().any(|n| m.contains(n))
                        && !m.contains("internal"),
                    "case {case}: refusal does not name the slip: {m}\n({sx:e}, {sy:e}, {phi:e})\n{text}"
                );
                refused_slip += 1;
            }
        }
    }
    eprintln!(
        "fuzz: {solved} solved, {refused_tire} tires and {refused_slip} slips refused, {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(solved > 3000, "the fuzz must mostly solve: {solved}");
}
