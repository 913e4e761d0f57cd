//! How a general-transient run ends where its input is held: on a steady state, on a limit
//! cycle, or still moving. With falling friction (μ0 > μ1) the held patch need not come to
//! rest: the adhesion zone grows, collapses within a step (the cascade of breaks), and grows
//! again — stick-slip, a limit cycle of the forces whose period is a fraction of the patch
//! length. The run's last stretch of constant input is examined: its second half (the
//! first is left to the transient) gives the envelope of F_x, F_y, M_z and the adhesion
//! fraction, and the upward crossings of its mean by the channel that moves most give the
//! period.

use super::general::GeneralTrace;
use crate::model::Tire;

/// The range [min, max] of each channel over a stretch of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// The stretch examined, [s0, s1], m.
    pub over: [f64; 2],
    /// F_x, N.
    pub fx: [f64; 2],
    /// F_y, N.
    pub fy: [f64; 2],
    /// M_z (11.75), N·m.
    pub mz: [f64; 2],
    /// The adhesion fraction.
    pub adhesion: [f64; 2],
}

/// How the run ends where its input is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Settling {
    /// The forces are steady: every channel within 1e-4·F_z (F_z·a for M_z) over the stretch.
    Steady(Envelope),
    /// A limit cycle: the forces repeat with `period` (m; the mean of `periods` periods,
    /// each within 10 % of it).
    Cycle {
        /// The period, m.
        period: f64,
        /// Periods seen in the stretch.
        periods: usize,
        /// The cycle's envelope.
        envelope: Envelope,
    },
    /// The forces still move without repeating (a transient not yet settled, or an
    /// irregular oscillation): the envelope only.
    Moving(Envelope),
    /// The input is not held long enough to tell (fewer than 50 samples in the second half
    /// of its last constant stretch).
    NotHeld,
}

/// Samples a stretch needs to be examined.
const MIN_SAMPLES: usize = 50;

/// Where the forces of `tr` (a run of `tire`) settle: see the module docs.
pub fn settling(tr: &GeneralTrace, tire: &Tire) -> Settling {
    let n = tr.s.len();
    if n < 2 * MIN_SAMPLES {
        return Settling::NotHeld;
    }
    let last = tr.input[n - 1];
    let held = (0..n)
        .rev()
        .take_while(|&k| tr.input[k] == last)
        .last()
        .unwrap_or(n - 1);
    let start = tr.s[held] + 0.5 * (tr.s[n - 1] - tr.s[held]);
    let k0 = (held..n).find(|&k| tr.s[k] >= start).unwrap_or(n - 1);
    if n - k0 < MIN_SAMPLES {
        return Settling::NotHeld;
    }
    let range = |f: &dyn Fn(usize) -> f64| {
        (k0..n).fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], k| {
            [lo.min(f(k)), hi.max(f(k))]
        })
    };
    let env = Envelope {
        over: [tr.s[k0], tr.s[n - 1]],
        fx: range(&|k| tr.f[k][0]),
        fy: range(&|k| tr.f[k][1]),
        mz: range(&|k| tr.mz[k]),
        adhesion: range(&|k| tr.adhesion_fraction[k]),
    };
    let (fz, a) = (tire.fz(), tire.a);
    // Each channel's swing relative to its scale; the one that moves most gives the period.
    let swings = [
        (env.fx[1] - env.fx[0]) / fz,
        (env.fy[1] - env.fy[0]) / fz,
        (env.mz[1] - env.mz[0]) / (fz * a),
    ];
    if swings.iter().all(|&w| w <= 1e-4) {
        return Settling::Steady(env);
    }
    let c = (0..3).fold(0, |b, i| if swings[i] > swings[b] { i } else { b });
    let value = |k: usize| match c {
        0 => tr.f[k][0],
        1 => tr.f[k][1],
        _ => tr.mz[k],
    };
    let mean = (k0..n).map(value).sum::<f64>() / (n - k0) as f64;
    // Upward crossings of the mean, located by linear interpolation between samples.
    let ups: Vec<f64> = (k0 + 1..n)
        .filter(|&k| value(k - 1) < mean && value(k) >= mean)
        .map(|k| {
            let (v0, v1) = (value(k - 1), value(k));
            tr.s[k - 1] + (mean - v0) / (v1 - v0) * (tr.s[k] - tr.s[k - 1])
        })
        .collect();
    if ups.len() < 4 {
        return Settling::Moving(env);
    }
    let periods: Vec<f64> = ups.windows(2).map(|w| w[1] - w[0]).collect();
    let period = (ups[ups.len() - 1] - ups[0]) / periods.len() as f64;
    if periods.iter().all(|p| (p - period).abs() <= 0.1 * period) {
        Settling::Cycle {
            period,
            periods: periods.len(),
            envelope: env,
        }
    } else {
        Settling::Moving(env)
    }
}

impl Settling {
    /// One sentence for the user (stderr, the report), or `None` where the input is not held.
    pub fn describe(&self) -> Option<String> {
        let f = |r: [f64; 2], unit: &str| format!("{:.1} to {:.1} {unit}", r[0], r[1]);
        let env = |e: &Envelope| {
            format!(
                "Fx {}, Fy {}, Mz {}, adhesion fraction {:.3} to {:.3}, over s = {:.3} to {:.3} m",
                f(e.fx, "N"),
                f(e.fy, "N"),
                f(e.mz, "N·m"),
                e.adhesion[0],
                e.adhesion[1],
                e.over[0],
                e.over[1]
            )
        };
        match self {
            Settling::Steady(e) => Some(format!(
                "the forces settle on a steady state (within 1e-4·Fz: Fx {:.1} N, Fy {:.1} N, Mz {:.2} N·m)",
                e.fx[1], e.fy[1], e.mz[1]
            )),
            Settling::Cycle {
                period,
                periods,
                envelope,
            } => Some(format!(
                "the forces settle on a limit cycle (stick-slip) of period {:.4} m ({periods} periods seen): {}",
                period,
                env(envelope)
            )),
            Settling::Moving(e) => Some(format!(
                "the forces have not settled where the input is held (neither steady nor periodic: a longer run tells which): {}",
                env(e)
            )),
            Settling::NotHeld => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace of `n` samples at spacing `h` with F_y(s) = `fy(s)` and a held input.
    fn trace(n: usize, h: f64, fy: impl Fn(f64) -> f64) -> GeneralTrace {
        let s: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
        GeneralTrace {
            input: vec![[0.0, 0.1, 0.0]; n],
            rho: vec![[0.0; 2]; n],
            f: s.iter().map(|&s| [0.0, fy(s)]).collect(),
            mz_d: vec![0.0; n],
            mz: vec![0.0; n],
            adhesion_fraction: s.iter().map(|&s| 0.5 + 0.1 * (fy(s) / 1e3).sin()).collect(),
            iterations: vec![0; n],
            unbalanced_steps: 0,
            worst_residual: 0.0,
            snapshots: Vec::new(),
            s,
        }
    }

    #[test]
    fn steady_cycle_and_moving_are_told_apart() {
        let t = Tire::default();
        let fz = t.fz();
        // A cycle of period 0.061 m about 2600 N: its period to the interpolation's accuracy,
        // its envelope the sine's.
        let tr = trace(4000, 1.2e-3, |s| {
            2600.0 + 30.0 * (std::f64::consts::TAU * s / 0.061).sin()
        });
        match settling(&tr, &t) {
            Settling::Cycle {
                period,
                periods,
                envelope,
            } => {
                assert!((period - 0.061).abs() < 1e-5, "{period}");
                assert!(periods > 30);
                assert!(
                    (envelope.fy[1] - 2630.0).abs() < 0.1 && (envelope.fy[0] - 2570.0).abs() < 0.1
                );
            }
            other => panic!("{other:?}"),
        }
        // Steady within 1e-4 Fz; a relaxation still under way; an input not held.
        let tr = trace(2000, 1e-3, |s| 1000.0 + 0.5e-4 * fz * (-s).exp());
        assert!(matches!(settling(&tr, &t), Settling::Steady(_)));
        let tr = trace(2000, 1e-3, |s| 1000.0 * (1.0 - (-s / 0.3).exp()));
        assert!(matches!(settling(&tr, &t), Settling::Moving(_)));
        let mut tr = trace(2000, 1e-3, |_| 1000.0);
        for (k, i) in tr.input.iter_mut().enumerate() {
            i[1] = k as f64;
        }
        assert_eq!(settling(&tr, &t), Settling::NotHeld);
        assert!(Settling::NotHeld.describe().is_none());
    }
}
