//! The Magic Formula 5.2 / 6.1 coefficient set of a brush tire, fitted by bounded least
//! squares (Levenberg–Marquardt, the `levenberg-marquardt` crate, on coefficients mapped into
//! their bounds: [`bounds`]) to the field solver's F_x, F_y and M_z, in stages: pure F_x(SL),
//! pure F_y(α), pure M_z(α), the combined-slip weighting functions G_xα, G_yκ and the moment
//! arm s of F_x over a (SL, α) grid, and camber over an (α, γ) grid through
//! φ = −sin γ (1 − ε_r)/r_r. Each stage fits its own coefficients with the earlier ones held.
//! Relaxation lengths and carcass stiffnesses are the brush model's (11.133).
//!
//! At one load (FNOMIN = F_z) the load coefficients are neutral. Across loads
//! ([`fit_mf_at_loads`], a tire with a load model: [`Tire::at_load`]) every stage fits at
//! every load at once, each load's residuals divided by its F_z so that every load counts
//! alike, and the stages fit their load coefficients too ([`LOAD_KEYS`]); FNOMIN is the
//! tire's own load F_z0.
//!
//! Each channel's residual is measured on a check grid twice as fine as the fitted one (the
//! points between the samples included), per load, and reported with the peak |output| of
//! the brush model on that grid.

use super::{Characteristics, Residual};
use crate::error::{Error, Result};
use crate::mf::{Coefficients, MfForces, Version, K};
use crate::model::Tire;
use crate::slip::{phi_from_camber, sigma_from_practical, sigma_y_from_slip_angle, Slip};
use crate::steady::{solve, Discretization};

/// The fitted range: |SL| ≤ 0.3, |α| ≤ min(12°, atan(3 σ_s)), |γ| ≤ 4° (0.0698 rad): the
/// range a vehicle model drives a tire in, where the fit's residuals are measured.
pub const FIT_SL: f64 = 0.3;
/// The largest fitted slip angle, degrees (less where 3 σ_s is a smaller angle).
pub const FIT_ALPHA_DEG: f64 = 12.0;
/// See [`FIT_SL`]: 4°, rad.
pub const FIT_GAMMA: f64 = 4.0 * std::f64::consts::PI / 180.0;

/// A point of the fit: ISO longitudinal slip, slip angle (rad), camber (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MfPoint {
    /// ISO longitudinal slip SL (> 0 driving; bristle's κx = −SL).
    pub sl: f64,
    /// Slip angle α, rad.
    pub alpha: f64,
    /// Camber γ, rad.
    pub gamma: f64,
}

/// The brush model's F_x, F_y (N) and M_z about O (11.75, N·m) at an [`MfPoint`].
pub fn brush_at(tire: &Tire, disc: &Discretization, p: &MfPoint) -> Result<MfForces> {
    let (sx, _) = sigma_from_practical(-p.sl, 0.0)?;
    let slip = Slip::new(
        sx,
        sigma_y_from_slip_angle(p.alpha, sx)?,
        phi_from_camber(p.gamma, tire.eps_r, tire.rr)?,
    );
    let r = solve(tire, &slip, disc)?;
    Ok(MfForces {
        fx: r.fx,
        fy: r.fy,
        mz: r.mz,
    })
}

/// Which output a channel compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// F_x, N.
    Fx,
    /// F_y, N.
    Fy,
    /// M_z, N·m.
    Mz,
}

impl Output {
    fn of(self, f: &MfForces) -> f64 {
        match self {
            Output::Fx => f.fx,
            Output::Fy => f.fy,
            Output::Mz => f.mz,
        }
    }

    /// "N" or "N·m".
    pub fn unit(self) -> &'static str {
        match self {
            Output::Mz => "N·m",
            _ => "N",
        }
    }
}

/// One fitted channel: its check points, the brush values there and the residual
/// MF − brush on them.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelFit {
    /// e.g. `fy_camber`.
    pub name: &'static str,
    /// The output compared.
    pub output: Output,
    /// The coefficients this stage fitted.
    pub fitted: Vec<K>,
    /// The check grid (the same at every load).
    pub points: Vec<MfPoint>,
    /// The residual MF − brush on the check grid at every load (N or N·m).
    pub residual: Residual,
    /// The residual at each fitted load, in the order of [`MfFit::loads`].
    pub per_load: Vec<LoadResidual>,
}

/// A channel's residual at one load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadResidual {
    /// The load, N.
    pub fz: f64,
    /// MF − brush on the check grid (N or N·m).
    pub residual: Residual,
    /// The largest |brush output| on the check grid (N or N·m): the scale of the bars.
    pub peak: f64,
}

impl LoadResidual {
    /// The largest residual in percent of the peak.
    pub fn max_percent(&self) -> f64 {
        100.0 * self.residual.max / self.peak.max(f64::MIN_POSITIVE)
    }
}

/// The fitted coefficient set and its residuals.
#[derive(Debug, Clone, PartialEq)]
pub struct MfFit {
    /// Every key of the version, fitted or neutral or from the brush model.
    pub coefficients: Coefficients,
    /// The channels, in the order fitted.
    pub channels: Vec<ChannelFit>,
    /// Keys set from the brush model's parameters (not fitted), with where from.
    pub from_brush: Vec<(K, String)>,
    /// Fitted |α| range, rad.
    pub alpha_max: f64,
    /// The loads fitted, N (one: the tire's own, with neutral load coefficients).
    pub loads: Vec<f64>,
}

/// The load coefficients each stage fits across loads (none at one load), as the version
/// defines them (PKY4, the curvature of K_y(F_z), is 6.1's).
pub fn load_keys(stage: &str, version: Version) -> Vec<K> {
    match stage {
        "fx_pure" => vec![K::PDX2, K::PEX2, K::PEX3, K::PKX2, K::PKX3],
        "fy_pure" if version == Version::V61 => vec![K::PDY2, K::PEY2, K::PKY2, K::PKY4],
        "fy_pure" => vec![K::PDY2, K::PEY2, K::PKY2],
        "mz_pure" => vec![K::QBZ2, K::QBZ3, K::QDZ2, K::QEZ2, K::QEZ3],
        "fx_combined" => vec![K::REX2],
        "fy_combined" => vec![K::REY2],
        _ => vec![],
    }
}

/// [`load_keys`] of every stage (5.2 and 6.1 alike but PKY4), for the documentation.
pub const LOAD_KEYS: &[&str] = &[
    "PDX2 PEX2 PEX3 PKX2 PKX3",
    "PDY2 PEY2 PKY2 (PKY4 in 6.1)",
    "QBZ2 QBZ3 QDZ2 QEZ2 QEZ3",
    "REX2 REY2",
];

/// The bounds of a fitted coefficient: within the ranges of published passenger-car and
/// truck files (so that no coefficient runs away where the data do not hold it, as the trail
/// curvature QEZ1 = −505 of an unbounded fit did), and inside the formulas' domains (C > 0,
/// D > 0, E ≤ 1, K_y < 0 in ISO signs).
pub fn bounds(k: K) -> (f64, f64) {
    use K::*;
    match k {
        PCX1 | PCY1 => (0.8, 2.5),
        PDX1 | PDY1 => (0.1, 4.0),
        PDX2 | PDY2 => (-1.0, 0.5),
        PEX1 | PEY1 | REX1 | REY1 => (-10.0, 1.0),
        PEX2 | PEX3 | PEY2 | REX2 | REY2 => (-5.0, 5.0),
        PEX4 => (-1.0, 1.0),
        PKX1 => (1.0, 200.0),
        PKX2 => (-50.0, 50.0),
        PKX3 => (-5.0, 5.0),
        PKY1 => (-200.0, -1.0),
        PKY2 => (0.3, 20.0),
        PKY4 => (1.0, 2.5),
        QBZ1 => (0.5, 40.0),
        QBZ2 | QBZ3 => (-10.0, 10.0),
        QCZ1 => (0.5, 2.5),
        QDZ1 => (0.0, 1.0),
        QDZ2 => (-0.5, 0.5),
        QEZ1 => (-10.0, 1.0),
        QEZ2 | QEZ3 => (-10.0, 10.0),
        RBX1 | RBY1 => (0.0, 100.0),
        RBX2 | RBY2 => (0.0, 100.0),
        RCX1 | RCY1 => (0.5, 2.0),
        SSZ1 | SSZ2 => (-1.0, 1.0),
        PHY3 => (-1.0, 1.0),
        PKY6 => (-10.0, 10.0),
        PVY3 | PKY3 => (-5.0, 5.0),
        PDY3 => (-20.0, 20.0),
        PEY4 => (-50.0, 50.0),
        QHZ3 | QDZ8 => (-1.0, 1.0),
        QDZ3 | QEZ5 | QBZ5 => (-20.0, 20.0),
        _ => (-1e3, 1e3),
    }
}

fn linspace(m: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| m * (2.0 * i as f64 / (n - 1) as f64 - 1.0))
        .collect()
}

/// The residuals MF − `target` of `output` at `pts` at the load `fz`.
fn residuals<'a>(
    c: &'a Coefficients,
    pts: &'a [MfPoint],
    target: &'a [f64],
    output: Output,
    fz: f64,
) -> impl Iterator<Item = f64> + 'a {
    pts.iter()
        .zip(target)
        .map(move |(q, t)| output.of(&c.eval(q.sl, q.alpha, q.gamma, fz)) - t)
}

/// One load's part of a stage: the load, the points and the brush values there, the scale
/// its residuals are divided by (the load in a stage, the peak |target| in the final joint
/// fit of an output) and a weight per point (1, or the minimax reweighting's).
struct Set<'a> {
    fz: f64,
    pts: &'a [MfPoint],
    target: Vec<f64>,
    scale: f64,
    weight: Vec<f64>,
}

/// A coefficient from its unbounded parameter: p = lo + (hi − lo)(1 + sin u)/2.
fn bounded(u: f64, (lo, hi): (f64, f64)) -> f64 {
    lo + (hi - lo) * 0.5 * (1.0 + u.sin())
}

/// The parameter of a coefficient (clamped into its bounds): the inverse of [`bounded`].
/// A start on a bound is moved a thousandth of the range inside, where the map has a slope.
fn unbounded(p: f64, (lo, hi): (f64, f64)) -> f64 {
    let inset = 1e-3 * (hi - lo);
    (2.0 * (p.clamp(lo + inset, hi - inset) - lo) / (hi - lo) - 1.0).asin()
}

/// The least-squares problem of one stage: the coefficients `keys` of `base` against the
/// sets' targets (each load's residuals divided by its load), on parameters `u` that map
/// into the coefficients' [`bounds`] (numerical Jacobian: central differences).
struct Stage<'a> {
    base: Coefficients,
    keys: &'a [K],
    sets: &'a [Set<'a>],
    output: Output,
    u: nalgebra::DVector<f64>,
}

impl Stage<'_> {
    fn with(&self, u: &nalgebra::DVector<f64>) -> Coefficients {
        let mut c = self.base.clone();
        for (k, v) in self.keys.iter().zip(u.iter()) {
            c.set(*k, bounded(*v, bounds(*k)));
        }
        c
    }

    fn residual_of(&self, u: &nalgebra::DVector<f64>) -> nalgebra::DVector<f64> {
        let c = self.with(u);
        let n: usize = self.sets.iter().map(|s| s.pts.len()).sum();
        nalgebra::DVector::from_iterator(
            n,
            self.sets.iter().flat_map(|s| {
                // A trial step off the formula's domain: a large residual, so that the
                // solver steps back.
                residuals(&c, s.pts, &s.target, self.output, s.fz)
                    .zip(&s.weight)
                    .map(
                        move |(r, w)| {
                            if r.is_finite() {
                                r * w / s.scale
                            } else {
                                1e6
                            }
                        },
                    )
            }),
        )
    }
}

impl levenberg_marquardt::LeastSquaresProblem<f64, nalgebra::Dyn, nalgebra::Dyn> for Stage<'_> {
    type ResidualStorage = nalgebra::VecStorage<f64, nalgebra::Dyn, nalgebra::U1>;
    type JacobianStorage = nalgebra::VecStorage<f64, nalgebra::Dyn, nalgebra::Dyn>;
    type ParameterStorage = nalgebra::VecStorage<f64, nalgebra::Dyn, nalgebra::U1>;

    fn set_params(&mut self, u: &nalgebra::DVector<f64>) {
        self.u.copy_from(u);
    }
    fn params(&self) -> nalgebra::DVector<f64> {
        self.u.clone()
    }
    fn residuals(&self) -> Option<nalgebra::DVector<f64>> {
        Some(self.residual_of(&self.u))
    }
    fn jacobian(&self) -> Option<nalgebra::DMatrix<f64>> {
        use rayon::prelude::*;
        let n = self.u.len();
        let rows: usize = self.sets.iter().map(|s| s.pts.len()).sum();
        // The columns in parallel (each its own two evaluations: the same numbers whatever
        // the thread count).
        let columns: Vec<nalgebra::DVector<f64>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let h = 1e-6 * (1.0 + self.u[i].abs());
                let mut up = self.u.clone();
                up[i] += h;
                let mut dn = self.u.clone();
                dn[i] -= h;
                (self.residual_of(&up) - self.residual_of(&dn)) / (2.0 * h)
            })
            .collect();
        let mut j = nalgebra::DMatrix::zeros(rows, n);
        for (i, d) in columns.iter().enumerate() {
            j.set_column(i, d);
        }
        Some(j)
    }
}

/// Fits `keys` of `base` to the sets from `base`'s values (clamped into their bounds); the
/// best of the solver's answer and the start (a stage never makes the fit worse).
fn fit_stage(base: &Coefficients, keys: &[K], sets: &[Set<'_>], output: Output) -> Coefficients {
    fit_stage_with(base, keys, sets, output, 200)
}

/// [`fit_stage`] with at most `patience` · (parameters + 1) Levenberg–Marquardt iterations.
fn fit_stage_with(
    base: &Coefficients,
    keys: &[K],
    sets: &[Set<'_>],
    output: Output,
    patience: usize,
) -> Coefficients {
    let start = nalgebra::DVector::from_iterator(
        keys.len(),
        keys.iter().map(|k| unbounded(base.get(*k), bounds(*k))),
    );
    let stage = Stage {
        base: base.clone(),
        keys,
        sets,
        output,
        u: start.clone(),
    };
    let r0 = stage.residual_of(&start).norm();
    // Relative tolerances of 1e-10 (not the crate's 30 ε): the numerical Jacobian's noise
    // keeps the last digits from settling, and 1e-10 of the residual is far below any bar.
    let (stage, _report) = levenberg_marquardt::LevenbergMarquardt::new()
        .with_ftol(1e-10)
        .with_xtol(1e-10)
        .with_patience(patience)
        .minimize(stage);
    let r1 = stage.residual_of(&stage.u).norm();
    if r1.is_finite() && r1 <= r0 && stage.u.iter().all(|v| v.is_finite()) {
        stage.with(&stage.u)
    } else {
        stage.with(&start)
    }
}

/// The grids, fitted (n points an axis) and checked (2n − 1, the points between the samples
/// included): pure SL, pure α, combined (SL, α), camber (α, γ); indexed by the `grid` of a
/// [`ChannelPlan`].
const PURE_SL: usize = 0;
const PURE_ALPHA: usize = 1;
const COMBINED: usize = 2;
const CAMBER: usize = 3;

/// One channel's fit: the channel's name, its output, the coefficients it fits, its grid,
/// and the pair of coefficients a coarse scan starts (the combined weighting functions).
struct ChannelPlan {
    name: &'static str,
    output: Output,
    keys: Vec<K>,
    grid: usize,
    scan: Option<(K, K)>,
}

/// The coefficients `version` takes from the brush tire as they are (the load, the radius,
/// the width, the fitted ranges, the relaxation lengths, the carcass stiffnesses), each with
/// where it comes from.
fn from_brush(
    tire: &Tire,
    c: &Characteristics,
    version: Version,
    alpha_max: f64,
) -> (Coefficients, Vec<(K, String)>) {
    let (fz, r0) = (tire.fz(), tire.rr);
    let mut m = Coefficients::neutral(version);
    let mut from_brush = Vec::new();
    let mut brush_set = |m: &mut Coefficients, k: K, v: f64, why: String| {
        m.set(k, v);
        from_brush.push((k, why));
    };
    brush_set(&mut m, K::FNOMIN, fz, "the brush model's Fz".into());
    brush_set(
        &mut m,
        K::UNLOADED_RADIUS,
        r0,
        "the rolling radius r_r".into(),
    );
    brush_set(&mut m, K::WIDTH, 2.0 * tire.b, "the patch width 2b".into());
    if let Some(cz) = tire.load.and_then(|l| l.cz) {
        brush_set(
            &mut m,
            K::VERTICAL_STIFFNESS,
            cz,
            "the load model's C_z (load.cz)".into(),
        );
    }
    brush_set(
        &mut m,
        K::FZMAX,
        2.0 * fz,
        "2 FNOMIN; fitted at FNOMIN only".into(),
    );
    brush_set(&mut m, K::KPUMIN, -FIT_SL, "fitted range".into());
    brush_set(&mut m, K::KPUMAX, FIT_SL, "fitted range".into());
    brush_set(&mut m, K::ALPMIN, -alpha_max, "fitted range".into());
    brush_set(&mut m, K::ALPMAX, alpha_max, "fitted range".into());
    brush_set(&mut m, K::CAMMIN, -FIT_GAMMA, "fitted range".into());
    brush_set(&mut m, K::CAMMAX, FIT_GAMMA, "fitted range".into());
    if version == Version::V52 {
        // MF 5.2's relaxation lengths; 6.1 has none (its carcass stiffnesses below).
        brush_set(
            &mut m,
            K::PTX1,
            c.relaxation_length_x / r0,
            "relaxation length s_x/r_r (11.133)".into(),
        );
        brush_set(
            &mut m,
            K::PTY1,
            c.relaxation_length_y / r0,
            "relaxation length s_y/r_r (11.133)".into(),
        );
    }
    if version == Version::V61 {
        brush_set(
            &mut m,
            K::LONGITUDINAL_STIFFNESS,
            tire.wx,
            "carcass w_x".into(),
        );
        brush_set(&mut m, K::LATERAL_STIFFNESS, tire.wy, "carcass w_y".into());
    }
    (m, from_brush)
}

/// The fit's grids (`fine`: the check grids, 2n − 1 points an axis) up to the slip ratio
/// FIT_SL, the slip angle `alpha_max` (rad) and the camber FIT_GAMMA (rad).
fn grids(alpha_max: f64, fine: bool) -> [Vec<MfPoint>; 4] {
    let axis = |sls: &[f64], als: &[f64], gs: &[f64]| -> Vec<MfPoint> {
        let mut v = Vec::new();
        for &gamma in gs {
            for &sl in sls {
                for &alpha in als {
                    v.push(MfPoint { sl, alpha, gamma });
                }
            }
        }
        v
    };
    let cam_gammas = |n: usize| -> Vec<f64> {
        linspace(FIT_GAMMA, n)
            .into_iter()
            .filter(|g| g.abs() > 1e-12)
            .collect()
    };
    let (n_pure, n_comb, n_cam, n_gamma) = (41, 11, 21, 5);
    let f = |n: usize| if fine { 2 * n - 1 } else { n };
    [
        axis(&linspace(FIT_SL, f(n_pure)), &[0.0], &[0.0]),
        axis(&[0.0], &linspace(alpha_max, f(n_pure)), &[0.0]),
        axis(
            &linspace(FIT_SL, f(n_comb)),
            &linspace(alpha_max, f(n_comb)),
            &[0.0],
        ),
        axis(
            &[0.0],
            &linspace(alpha_max, f(n_cam)),
            &cam_gammas(f(n_gamma)),
        ),
    ]
}

/// Starting values from the characteristic numbers; returns the camber shift coefficient
/// of `version` (PHY3 in 5.2, PKY6 in 6.1).
fn start_values(m: &mut Coefficients, tire: &Tire, c: &Characteristics, version: Version) -> K {
    let (fz, r0) = (tire.fz(), tire.rr);
    m.set(K::PDX1, c.mu_p);
    m.set(K::PKX1, c.c_sigma / fz);
    m.set(K::PCX1, 1.4);
    m.set(K::PDY1, c.mu_p);
    m.set(K::PKY1, -c.c_sigma_y / fz);
    m.set(K::PCY1, 1.4);
    let trail0 = c.c_m_sigma / c.c_sigma_y;
    m.set(K::QDZ1, trail0 / r0);
    m.set(K::QCZ1, 1.2);
    m.set(
        K::QBZ1,
        (std::f64::consts::PI / 2.4).tan() / c.sigma_s.atan(),
    );
    let shift = match version {
        Version::V52 => (K::PHY3, c.c_gamma / (c.c_sigma_y)),
        Version::V61 => (K::PKY6, c.c_gamma / fz),
    };
    m.set(shift.0, shift.1);
    shift.0
}

/// The fit's stages in order (`shift`: the camber shift coefficient of the version).
fn stages(shift: K) -> Vec<ChannelPlan> {
    vec![
        ChannelPlan {
            name: "fx_pure",
            output: Output::Fx,
            keys: vec![K::PCX1, K::PDX1, K::PEX1, K::PEX4, K::PKX1],
            grid: PURE_SL,
            scan: None,
        },
        ChannelPlan {
            name: "fy_pure",
            output: Output::Fy,
            keys: vec![K::PCY1, K::PDY1, K::PEY1, K::PKY1],
            grid: PURE_ALPHA,
            scan: None,
        },
        ChannelPlan {
            name: "mz_pure",
            output: Output::Mz,
            keys: vec![K::QBZ1, K::QCZ1, K::QDZ1, K::QEZ1],
            grid: PURE_ALPHA,
            scan: None,
        },
        ChannelPlan {
            name: "fx_combined",
            output: Output::Fx,
            keys: vec![K::RBX1, K::RBX2, K::RCX1, K::REX1],
            grid: COMBINED,
            scan: Some((K::RBX1, K::RBX2)),
        },
        ChannelPlan {
            name: "fy_combined",
            output: Output::Fy,
            keys: vec![K::RBY1, K::RBY2, K::RCY1, K::REY1],
            grid: COMBINED,
            scan: Some((K::RBY1, K::RBY2)),
        },
        ChannelPlan {
            name: "mz_combined",
            output: Output::Mz,
            keys: vec![K::SSZ1, K::SSZ2],
            grid: COMBINED,
            scan: None,
        },
        ChannelPlan {
            name: "fy_camber",
            output: Output::Fy,
            keys: vec![shift, K::PVY3, K::PKY3, K::PDY3, K::PEY4],
            grid: CAMBER,
            scan: None,
        },
        ChannelPlan {
            name: "mz_camber",
            output: Output::Mz,
            keys: vec![K::QHZ3, K::QDZ8, K::QDZ3, K::QEZ5, K::QBZ5],
            grid: CAMBER,
            scan: None,
        },
    ]
}

/// The weighting functions' slope and its variation (`k`, `k2`) from a coarse scan, for a
/// start in the right basin (at RBX2 = 0 the fit cannot move RBX2: cos(atan(RBX2 κ)) is
/// even in it).
fn scan(m: &mut Coefficients, (k, k2): (K, K), sets: &[Set<'_>], out: Output) {
    let mut best = (f64::INFINITY, m.get(k), m.get(k2));
    for b in [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0] {
        for b2 in [1.0, 3.0, 10.0, 30.0] {
            let mut trial = m.clone();
            trial.set(k, b);
            trial.set(k2, b2);
            let r: f64 = sets
                .iter()
                .flat_map(|s| {
                    residuals(&trial, s.pts, &s.target, out, s.fz)
                        .map(move |r| (r / s.scale).powi(2))
                })
                .sum();
            if r < best.0 {
                best = (r, b, b2);
            }
        }
    }
    m.set(k, best.1);
    m.set(k2, best.2);
}

/// Fits the Magic Formula `version` to the brush tire at its own load: see the module docs.
/// `c` gives the starting values (stiffnesses, peak, trail) and the relaxation lengths.
pub fn fit_mf(
    tire: &Tire,
    disc: &Discretization,
    c: &Characteristics,
    version: Version,
) -> Result<MfFit> {
    fit_mf_at_loads(tire, disc, c, version, &[tire.fz()])
}

/// Fits the Magic Formula `version` to the brush tire at each of `loads` (N; the tire's own
/// load F_z0 = FNOMIN is the nominal of the load coefficients, and `c` its characteristic
/// numbers), by the tire's load model ([`Tire::at_load`]). At one load it is [`fit_mf`].
pub fn fit_mf_at_loads(
    tire: &Tire,
    disc: &Discretization,
    c: &Characteristics,
    version: Version,
    loads: &[f64],
) -> Result<MfFit> {
    if loads.is_empty() {
        return Err(Error::MagicFormula("no load to fit at".into()));
    }
    let tires = tire.at_loads(loads)?;
    let across = loads.len() > 1;
    let alpha_max = FIT_ALPHA_DEG
        .to_radians()
        .min((super::FIT_RANGE * c.sigma_s).atan());
    let (mut m, from_brush) = from_brush(tire, c, version, alpha_max);
    let (fit_pts, check_pts) = (grids(alpha_max, false), grids(alpha_max, true));
    // Each grid solved once at each load: [load][grid][point].
    let solve_all = |grids: &[Vec<MfPoint>; 4]| -> Result<Vec<Vec<Vec<MfForces>>>> {
        tires
            .iter()
            .map(|t| {
                grids
                    .iter()
                    .map(|pts| pts.iter().map(|p| brush_at(t, disc, p)).collect())
                    .collect()
            })
            .collect()
    };
    let (fit_brush, check_brush) = (solve_all(&fit_pts)?, solve_all(&check_pts)?);
    let shift = start_values(&mut m, tire, c, version);
    let mut plans = stages(shift);
    for plan in &mut plans {
        if across {
            plan.keys.extend(load_keys(plan.name, version));
        }
        let sets = sets_of(&fit_pts[plan.grid], &fit_brush, loads, plan);
        if let Some(pair) = plan.scan {
            scan(&mut m, pair, &sets, plan.output);
        }
        m = fit_stage(&m, &plan.keys, &sets, plan.output);
    }
    // The moment's channels share the trail's coefficients (a joint fit of the forces'
    // channels moved their largest residuals by less than 0.1 % of the peak, at 50 times
    // the cost).
    m = joint(&m, &plans, Output::Mz, &fit_pts, &fit_brush, loads);
    let mut channels = Vec::new();
    for plan in plans {
        let checks = sets_of(&check_pts[plan.grid], &check_brush, loads, &plan);
        let mut all = Vec::new();
        let mut per_load = Vec::new();
        for s in &checks {
            let res: Vec<f64> = residuals(&m, s.pts, &s.target, plan.output, s.fz).collect();
            if res.iter().any(|r| !r.is_finite()) {
                return Err(Error::MagicFormula(format!(
                    "the {} fit gives a non-finite value in the fitted range at Fz = {} N",
                    plan.name, s.fz
                )));
            }
            per_load.push(LoadResidual {
                fz: s.fz,
                residual: Residual::of_values(&res),
                peak: s.target.iter().fold(0.0, |a, v| a.max(v.abs())),
            });
            all.extend(res);
        }
        channels.push(ChannelFit {
            name: plan.name,
            output: plan.output,
            fitted: plan.keys,
            points: check_pts[plan.grid].clone(),
            residual: Residual::of_values(&all),
            per_load,
        });
    }
    if across {
        contact_patch(&mut m, tire, &tires, version);
    }
    Ok(MfFit {
        coefficients: m,
        channels,
        from_brush,
        alpha_max,
        loads: loads.to_vec(),
    })
}

/// The largest residual each channel aims at, as a fraction of its peak |brush| (the joint fit
/// of the moment minimizes the largest residual relative to these).
pub const BARS: [(&str, f64); 8] = [
    ("fx_pure", 0.02),
    ("fy_pure", 0.02),
    ("mz_pure", 0.05),
    ("fx_combined", 0.02),
    ("fy_combined", 0.02),
    ("mz_combined", 0.10),
    ("fy_camber", 0.02),
    ("mz_camber", 0.10),
];

/// The joint fit's bound on Levenberg–Marquardt iterations (times the parameters + 1): each
/// round starts from the last, so a few steps a round suffice, and a reweighted problem can
/// otherwise crawl for thousands of iterations.
const JOINT_PATIENCE: usize = 10;

/// Rounds of the minimax reweighting in the joint fit of an output.
const MINIMAX_ROUNDS: usize = 6;

/// The final joint fit of one output: every coefficient its stages fitted, over all their
/// grids at every load at once, each grid and load's residuals relative to its peak |brush|,
/// reweighted towards the smallest largest residual (Lawson's iteration: each point's weight
/// times its residual, renormalized). The stages fit one channel at a time, so a coefficient
/// of the pure slip (the trail's shape factor, say) never saw the combined slip that it also
/// shapes; here it does. Returns the best of the start and every round by the largest
/// relative residual.
fn joint(
    m: &Coefficients,
    plans: &[ChannelPlan],
    output: Output,
    fit_pts: &[Vec<MfPoint>; 4],
    fit_brush: &[Vec<Vec<MfForces>>],
    loads: &[f64],
) -> Coefficients {
    let mine: Vec<&ChannelPlan> = plans.iter().filter(|p| p.output == output).collect();
    let mut keys: Vec<K> = Vec::new();
    for k in mine.iter().flat_map(|p| &p.keys) {
        if !keys.contains(k) {
            keys.push(*k);
        }
    }
    let mut sets: Vec<Set<'_>> = mine
        .iter()
        .flat_map(|p| {
            sets_of(&fit_pts[p.grid], fit_brush, loads, p)
                .into_iter()
                .map(move |mut s| {
                    let peak = s.target.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
                    s.scale =
                        (BARS.iter().find(|b| b.0 == p.name).map_or(0.1, |b| b.1) * peak).max(1e-9);
                    s
                })
        })
        .collect();
    let n: usize = sets.iter().map(|s| s.pts.len()).sum();
    let worst = |c: &Coefficients, sets: &[Set<'_>]| -> f64 {
        sets.iter()
            .flat_map(|s| {
                residuals(c, s.pts, &s.target, output, s.fz).map(move |r| (r / s.scale).abs())
            })
            .fold(0.0, |a: f64, r| {
                if r.is_finite() {
                    a.max(r)
                } else {
                    f64::INFINITY
                }
            })
    };
    let mut best = (worst(m, &sets), m.clone());
    let mut current = m.clone();
    // Lawson's weights λ (their square roots multiply the residuals), summing to n.
    let mut lambda: Vec<Vec<f64>> = sets.iter().map(|s| vec![1.0; s.pts.len()]).collect();
    for _ in 0..MINIMAX_ROUNDS {
        for (s, l) in sets.iter_mut().zip(&lambda) {
            s.weight = l.iter().map(|v| v.sqrt()).collect();
        }
        current = fit_stage_with(&current, &keys, &sets, output, JOINT_PATIENCE);
        let w = worst(&current, &sets);
        if w < best.0 {
            best = (w, current.clone());
        }
        let mut total = 0.0;
        for (s, l) in sets.iter().zip(lambda.iter_mut()) {
            for (li, r) in l
                .iter_mut()
                .zip(residuals(&current, s.pts, &s.target, output, s.fz))
            {
                *li *= (r / s.scale).abs().max(1e-12);
                total += *li;
            }
        }
        for l in lambda.iter_mut().flatten() {
            *l = (*l * n as f64 / total).max(1e-3);
        }
    }
    best.1
}

/// The sets of a plan's stage: at each load, `pts` and the brush's output there
/// (`brush[load][grid][point]`).
fn sets_of<'p>(
    pts: &'p [MfPoint],
    brush: &[Vec<Vec<MfForces>>],
    loads: &[f64],
    plan: &ChannelPlan,
) -> Vec<Set<'p>> {
    loads
        .iter()
        .zip(brush)
        .map(|(&fz, b)| Set {
            fz,
            pts,
            target: b[plan.grid].iter().map(|f| plan.output.of(f)).collect(),
            scale: fz,
            weight: vec![1.0; pts.len()],
        })
        .collect()
}

/// MF 6.1's contact-patch relations a = R0 (Q_RA2 ρ/R0 + Q_RA1 √(ρ/R0)) and
/// b = w (Q_RB2 ρ/R0 + Q_RB1 (ρ/R0)^(1/3)), ρ = F_z/C_z, fitted by linear least squares to the
/// load model's a and b at the fitted loads (where the load model gives C_z).
fn contact_patch(m: &mut Coefficients, tire: &Tire, tires: &[Tire], version: Version) {
    let Some(cz) = tire.load.and_then(|l| l.cz) else {
        return;
    };
    if version != Version::V61 {
        return;
    }
    let (r0, w) = (m.get(K::UNLOADED_RADIUS), m.get(K::WIDTH));
    // min over (p, q) of Σ (p f(x) + q g(x) − y)²: the 2 × 2 normal equations.
    let fit2 = |f: &dyn Fn(f64) -> f64, g: &dyn Fn(f64) -> f64, y: &dyn Fn(&Tire) -> f64| {
        let (mut ff, mut fg, mut gg, mut fy, mut gy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for t in tires {
            let x = t.fz() / (cz * r0);
            let (a, b, v) = (f(x), g(x), y(t));
            ff += a * a;
            fg += a * b;
            gg += b * b;
            fy += a * v;
            gy += b * v;
        }
        let det = ff * gg - fg * fg;
        ((fy * gg - gy * fg) / det, (ff * gy - fg * fy) / det)
    };
    let (q_ra2, q_ra1) = fit2(&|x| x, &|x: f64| x.sqrt(), &|t| t.a / r0);
    let (q_rb2, q_rb1) = fit2(&|x| x, &|x: f64| x.cbrt(), &|t| t.b / w);
    for (k, v) in [
        (K::Q_RA1, q_ra1),
        (K::Q_RA2, q_ra2),
        (K::Q_RB1, q_rb1),
        (K::Q_RB2, q_rb2),
    ] {
        if v.is_finite() {
            m.set(k, v);
        }
    }
}

/// The header comments of the `.tir` of a fit: what the file is and the brush parameters.
pub fn tir_header(tire: &Tire, fit: &MfFit) -> Vec<String> {
    let mut h = vec![
        "Synthetic tyre: Magic Formula fitted by bristle to the brush tire model".to_string(),
        "(Guiggiani, The Science of Vehicle Dynamics, ch. 11), not to measurements.".into(),
        format!(
            "bristle {}; MF {} (FITTYP = {}), USE_MODE 4 (combined slip, steady state).",
            env!("CARGO_PKG_VERSION"),
            fit.coefficients.version.name(),
            fit.coefficients.version.fittyp()
        ),
        format!(
            "Brush parameters: shape {}, a = {} m, b = {} m, p0 = {} Pa, mu0 = {}, mu1 = {},",
            tire.shape.name(),
            tire.a,
            tire.b,
            tire.p0,
            tire.mu0,
            tire.mu1()
        ),
        format!(
            "  k_x = {} N/m^3, k_y = {} N/m^3, w_x = {} N/m, w_y = {} N/m, r_r = {} m, eps_r = {}.",
            tire.kx, tire.ky, tire.wx, tire.wy, tire.rr, tire.eps_r
        ),
    ];
    if fit.loads.len() > 1 {
        h.push(format!(
            "Fitted across {} loads, {} N, by the load model of the parameter file",
            fit.loads.len(),
            fit.loads
                .iter()
                .map(|f| format!("{f:.0}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        h.push(format!(
            "  (beyond the chapter), FNOMIN = {} N; bounded least squares. Pressure and",
            tire.fz()
        ));
    } else {
        h.push(format!(
            "Fitted at the brush model's load Fz = FNOMIN = {} N only (bounded least squares):",
            tire.fz()
        ));
        h.push("  the load, pressure and".into());
    }
    h.extend([
        "  turn-slip coefficients are neutral (no dependence), the rest not fitted are neutral"
            .to_string(),
        "  or placeholders where the brush model has nothing to say (marked so).".into(),
        "Signs ISO: SL > 0 driving (bristle's practical slip kappa_x = -SL); SA is the".into(),
        "  chapter's alpha (alpha > 0 gives Fy < 0); camber gamma through".into(),
        "  phi = -sin(gamma)(1 - eps_r)/r_r; forces and Mz are those of the road on the tyre."
            .into(),
        "Residuals MF - brush on the check grids (rms, max):".into(),
    ]);
    for ch in &fit.channels {
        h.push(format!(
            "  {:<12} rms {:.4e} {u}, max {:.4e} {u} ({} points)",
            ch.name,
            ch.residual.rms,
            ch.residual.max,
            ch.points.len(),
            // The file is ASCII.
            u = ch.output.unit().replace('·', "")
        ));
    }
    if fit.loads.len() > 1 {
        h.push("Max residual in % of the peak |brush| of each channel, per load (N):".into());
        h.push(format!(
            "  {:<12}{}",
            "",
            fit.loads
                .iter()
                .map(|f| format!(" {f:>8.0}"))
                .collect::<String>()
        ));
        for ch in &fit.channels {
            h.push(format!(
                "  {:<12}{}",
                ch.name,
                ch.per_load
                    .iter()
                    .map(|l| format!(" {:>8.2}", l.max_percent()))
                    .collect::<String>()
            ));
        }
    }
    h
}

/// The per-key notes of the `.tir` of a fit: "fitted: <channel>" or where a value came from.
pub fn tir_notes(fit: &MfFit) -> Vec<(K, String)> {
    let mut notes: Vec<(K, String)> = fit
        .from_brush
        .iter()
        .map(|(k, why)| (*k, format!("from the brush model: {why}")))
        .collect();
    for ch in &fit.channels {
        for k in &ch.fitted {
            notes.push((*k, format!("fitted: {}", ch.name)));
        }
    }
    notes
}
