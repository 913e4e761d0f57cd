//! The Magic Formula 5.2 / 6.1 coefficient set of a brush tire, fitted by least squares
//! (Levenberg–Marquardt, the `levenberg-marquardt` crate) to the field solver's F_x, F_y and
//! M_z at the parameter file's load (FNOMIN = F_z; load and pressure dependence neutral), in
//! stages: pure F_x(SL), pure F_y(α), pure M_z(α), the combined-slip weighting functions
//! G_xα, G_yκ and the moment arm s of F_x over a (SL, α) grid, and camber over an (α, γ)
//! grid through φ = −sin γ (1 − ε_r)/r_r. Each stage fits its own coefficients with the
//! earlier ones held. Relaxation lengths and carcass stiffnesses are the brush model's
//! (11.133).
//!
//! Each channel's residual is measured on a check grid twice as fine as the fitted one (the
//! points between the samples included), and reported with its range.

use super::{Characteristics, Residual};
use crate::error::{Error, Result};
use crate::mf::{Coefficients, MfForces, Version, K};
use crate::model::Tire;
use crate::slip::{phi_from_camber, sigma_from_practical, sigma_y_from_slip_angle, Slip};
use crate::steady::{solve, Discretization};

/// The fitted range: |SL| ≤ 0.5, |α| ≤ atan(3 σ_s), |γ| ≤ 0.1 rad.
pub const FIT_SL: f64 = 0.5;
/// See [`FIT_SL`].
pub const FIT_GAMMA: f64 = 0.1;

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
    /// The check grid.
    pub points: Vec<MfPoint>,
    /// The residual MF − brush on the check grid (N or N·m).
    pub residual: Residual,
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
}

fn linspace(m: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| m * (2.0 * i as f64 / (n - 1) as f64 - 1.0))
        .collect()
}

/// The residuals MF − `target` of `output` at `pts`.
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

/// The least-squares problem of one stage: the coefficients `keys` of `base` against
/// `target` at `pts` (numerical Jacobian: central differences).
struct Stage<'a> {
    base: Coefficients,
    keys: &'a [K],
    pts: &'a [MfPoint],
    target: &'a [f64],
    output: Output,
    fz: f64,
    p: nalgebra::DVector<f64>,
}

impl Stage<'_> {
    fn with(&self, p: &nalgebra::DVector<f64>) -> Coefficients {
        let mut c = self.base.clone();
        for (k, v) in self.keys.iter().zip(p.iter()) {
            c.set(*k, *v);
        }
        c
    }

    fn residual_of(&self, p: &nalgebra::DVector<f64>) -> nalgebra::DVector<f64> {
        let c = self.with(p);
        nalgebra::DVector::from_iterator(
            self.pts.len(),
            // A trial step off the formula's domain (D = 0, …): a large residual, so that
            // the solver steps back.
            residuals(&c, self.pts, self.target, self.output, self.fz).map(|r| {
                if r.is_finite() {
                    r
                } else {
                    1e12
                }
            }),
        )
    }
}

impl levenberg_marquardt::LeastSquaresProblem<f64, nalgebra::Dyn, nalgebra::Dyn> for Stage<'_> {
    type ResidualStorage = nalgebra::VecStorage<f64, nalgebra::Dyn, nalgebra::U1>;
    type JacobianStorage = nalgebra::VecStorage<f64, nalgebra::Dyn, nalgebra::Dyn>;
    type ParameterStorage = nalgebra::VecStorage<f64, nalgebra::Dyn, nalgebra::U1>;

    fn set_params(&mut self, p: &nalgebra::DVector<f64>) {
        self.p.copy_from(p);
    }
    fn params(&self) -> nalgebra::DVector<f64> {
        self.p.clone()
    }
    fn residuals(&self) -> Option<nalgebra::DVector<f64>> {
        Some(self.residual_of(&self.p))
    }
    fn jacobian(&self) -> Option<nalgebra::DMatrix<f64>> {
        let n = self.p.len();
        let mut j = nalgebra::DMatrix::zeros(self.pts.len(), n);
        for i in 0..n {
            let h = 1e-6 * (1.0 + self.p[i].abs());
            let mut up = self.p.clone();
            up[i] += h;
            let mut dn = self.p.clone();
            dn[i] -= h;
            let d = (self.residual_of(&up) - self.residual_of(&dn)) / (2.0 * h);
            j.set_column(i, &d);
        }
        Some(j)
    }
}

/// Fits `keys` of `base` to `target` at `pts` from `base`'s values; the best of the
/// solver's answer and the start (a stage never makes the fit worse).
fn fit_stage(
    base: &Coefficients,
    keys: &[K],
    pts: &[MfPoint],
    target: &[f64],
    output: Output,
    fz: f64,
) -> Coefficients {
    let start = nalgebra::DVector::from_iterator(keys.len(), keys.iter().map(|k| base.get(*k)));
    let stage = Stage {
        base: base.clone(),
        keys,
        pts,
        target,
        output,
        fz,
        p: start.clone(),
    };
    let r0 = stage.residual_of(&start).norm();
    let (stage, _report) = levenberg_marquardt::LevenbergMarquardt::new()
        .with_patience(200)
        .minimize(stage);
    let r1 = stage.residual_of(&stage.p).norm();
    if r1.is_finite() && r1 <= r0 && stage.p.iter().all(|v| v.is_finite()) {
        stage.with(&stage.p)
    } else {
        base.clone()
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
fn scan(
    m: &mut Coefficients,
    (k, k2): (K, K),
    pts: &[MfPoint],
    target: &[f64],
    out: Output,
    fz: f64,
) {
    let mut best = (f64::INFINITY, m.get(k), m.get(k2));
    for b in [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0] {
        for b2 in [1.0, 3.0, 10.0, 30.0] {
            let mut trial = m.clone();
            trial.set(k, b);
            trial.set(k2, b2);
            let r: f64 = residuals(&trial, pts, target, out, fz).map(|r| r * r).sum();
            if r < best.0 {
                best = (r, b, b2);
            }
        }
    }
    m.set(k, best.1);
    m.set(k2, best.2);
}

/// Fits the Magic Formula `version` to the brush tire: see the module docs. `c` gives the
/// starting values (stiffnesses, peak, trail) and the relaxation lengths.
pub fn fit_mf(
    tire: &Tire,
    disc: &Discretization,
    c: &Characteristics,
    version: Version,
) -> Result<MfFit> {
    let fz = tire.fz();
    let alpha_max = (super::FIT_RANGE * c.sigma_s).atan();
    let (mut m, from_brush) = from_brush(tire, c, version, alpha_max);
    // Each grid solved once.
    let (fit_pts, check_pts) = (grids(alpha_max, false), grids(alpha_max, true));
    let solve_all = |grids: &[Vec<MfPoint>; 4]| -> Result<Vec<Vec<MfForces>>> {
        grids
            .iter()
            .map(|pts| pts.iter().map(|p| brush_at(tire, disc, p)).collect())
            .collect()
    };
    let (fit_brush, check_brush) = (solve_all(&fit_pts)?, solve_all(&check_pts)?);
    let shift = start_values(&mut m, tire, c, version);
    let mut channels = Vec::new();
    for plan in stages(shift) {
        let (pts, check) = (&fit_pts[plan.grid], &check_pts[plan.grid]);
        let target: Vec<f64> = fit_brush[plan.grid]
            .iter()
            .map(|f| plan.output.of(f))
            .collect();
        if let Some(pair) = plan.scan {
            scan(&mut m, pair, pts, &target, plan.output, fz);
        }
        m = fit_stage(&m, &plan.keys, pts, &target, plan.output, fz);
        let brush: Vec<f64> = check_brush[plan.grid]
            .iter()
            .map(|f| plan.output.of(f))
            .collect();
        let res: Vec<f64> = residuals(&m, check, &brush, plan.output, fz).collect();
        if res.iter().any(|r| !r.is_finite()) {
            return Err(Error::MagicFormula(format!(
                "the {} fit gives a non-finite value in the fitted range",
                plan.name
            )));
        }
        channels.push(ChannelFit {
            name: plan.name,
            output: plan.output,
            fitted: plan.keys,
            points: check.clone(),
            residual: Residual::of_values(&res),
        });
    }
    Ok(MfFit {
        coefficients: m,
        channels,
        from_brush,
        alpha_max,
    })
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
        format!(
            "Fitted at the brush model's load Fz = FNOMIN = {} N only: the load, pressure and",
            tire.fz()
        ),
        "  turn-slip coefficients are neutral (no dependence), the rest not fitted are neutral"
            .into(),
        "  or placeholders where the brush model has nothing to say (marked so).".into(),
        "Signs ISO: SL > 0 driving (bristle's practical slip kappa_x = -SL); SA is the".into(),
        "  chapter's alpha (alpha > 0 gives Fy < 0); camber gamma through".into(),
        "  phi = -sin(gamma)(1 - eps_r)/r_r; forces and Mz are those of the road on the tyre."
            .into(),
        "Residuals MF - brush on the check grids (rms, max):".into(),
    ];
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
