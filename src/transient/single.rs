//! The single-contact-point transient models (sect. 11.8.1): only the carcass deflection
//! is transient (e_{,t} = 0), so the force is the steady-state function of the transient
//! slip ρ (11.126), and ρ obeys a first-order ODE in the rolling distance s.

use super::{Direction, Input, Model, Trace};
use crate::analytic::{linear_stiffness, rect_ft, rect_ft_prime};
use crate::error::Result;
use crate::model::{Shape, Tire};
use crate::slip::Slip;
use crate::steady::{solve_unchecked, Discretization};

/// The steady force as a function of the transient slip: F(ρ) = F_t(ρ, φ = 0) (11.126).
/// Closed form (11.99) with (11.107) (= (11.125) for χ ≠ 0) on an isotropic rectangle, the
/// field solver otherwise.
pub fn steady_force(tire: &Tire, disc: &Discretization, rho: [f64; 2]) -> [f64; 2] {
    if tire.shape == Shape::Rectangle && tire.is_isotropic() {
        let r = rho[0].hypot(rho[1]);
        if r == 0.0 {
            return [0.0, 0.0];
        }
        let ft = rect_ft(tire, r);
        return [-rho[0] / r * ft, -rho[1] / r * ft];
    }
    let res = solve_unchecked(tire, &Slip::new(rho[0], rho[1], 0.0), disc);
    [res.fx, res.fy]
}

/// ∂F_i/∂ρ_j: (11.101) on an isotropic rectangle, central differences of the field solver
/// otherwise (with a tolerance, at the discretization it chooses at ρ).
pub fn force_jacobian(tire: &Tire, disc: &Discretization, rho: [f64; 2]) -> [[f64; 2]; 2] {
    if tire.shape == Shape::Rectangle && tire.is_isotropic() {
        let r = rho[0].hypot(rho[1]);
        let c = crate::analytic::c_sigma(tire);
        if r < 1e-12 {
            return [[-c, 0.0], [0.0, -c]];
        }
        let (ft, fp) = (rect_ft(tire, r), rect_ft_prime(tire, r));
        let (ux, uy) = (rho[0] / r, rho[1] / r);
        let d = fp - ft / r;
        // (11.101): −∂Fx/∂ρx = (ρx/ρ)²(F' − F/ρ) + F/ρ, −∂Fx/∂ρy = (ρxρy/ρ²)(F' − F/ρ).
        return [
            [-(ux * ux * d + ft / r), -(ux * uy * d)],
            [-(ux * uy * d), -(uy * uy * d + ft / r)],
        ];
    }
    // With --tol, differentiate at the discretization chosen at ρ itself: a change of the
    // refinement between ρ ± h would be a jump, not a derivative.
    let disc = &match disc.tol {
        Some(_) => {
            let r = solve_unchecked(tire, &Slip::new(rho[0], rho[1], 0.0), disc);
            Discretization {
                steps: r.steps,
                panels: r.panels,
                tol: None,
                ..*disc
            }
        }
        None => *disc,
    };
    let h = 1e-6;
    let mut j = [[0.0; 2]; 2];
    for k in 0..2 {
        let mut p = rho;
        let mut m = rho;
        p[k] += h;
        m[k] -= h;
        let (fp, fm) = (steady_force(tire, disc, p), steady_force(tire, disc, m));
        for i in 0..2 {
            j[i][k] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    j
}

/// RK4 substeps per output step.
const SUB: usize = 4;

/// The output grid s_k = k h, k = 0..=K, with the largest K for which K h does not pass
/// `distance` (within rounding: K h ≤ distance (1 + 1e-9)); K ≥ 1.
pub(crate) fn grid(distance: f64, h: f64) -> Vec<f64> {
    (0..=grid_steps(distance, h))
        .map(|i| i as f64 * h)
        .collect()
}

/// The steps K of [`grid`] (its length less one), without building it.
pub(crate) fn grid_steps(distance: f64, h: f64) -> usize {
    (distance / h * (1.0 + 1e-9)).floor().max(1.0) as usize
}

fn finish(model: Model, tire: &Tire, s: Vec<f64>, rho: Vec<[f64; 2]>, f: Vec<[f64; 2]>) -> Trace {
    let q = f.iter().map(|f| [f[0] / tire.wx, f[1] / tire.wy]).collect();
    Trace {
        model,
        s,
        rho,
        f,
        q,
    }
}

fn rk4(mut y: [f64; 2], s0: f64, h: f64, rhs: &dyn Fn(f64, [f64; 2]) -> [f64; 2]) -> [f64; 2] {
    let hs = h / SUB as f64;
    let mut s = s0;
    for _ in 0..SUB {
        let add = |a: [f64; 2], b: [f64; 2], c: f64| [a[0] + c * b[0], a[1] + c * b[1]];
        // Inputs are sampled inside the substep (s + ε at a step discontinuity at 0).
        let k1 = rhs(s + 1e-15, y);
        let k2 = rhs(s + 0.5 * hs, add(y, k1, 0.5 * hs));
        let k3 = rhs(s + 0.5 * hs, add(y, k2, 0.5 * hs));
        let k4 = rhs(s + hs, add(y, k3, hs));
        for i in 0..2 {
            y[i] += hs / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        s += hs;
    }
    y
}

/// The slip input σ(s) as a vector: one [`Input`] per component (None: zero).
#[derive(Debug, Clone, Copy)]
pub struct Slips<'a> {
    /// σx(s).
    pub x: Option<&'a Input>,
    /// σy(s).
    pub y: Option<&'a Input>,
}

impl<'a> Slips<'a> {
    /// One direction.
    pub fn one(dir: Direction, input: &'a Input) -> Slips<'a> {
        match dir {
            Direction::X => Slips {
                x: Some(input),
                y: None,
            },
            Direction::Y => Slips {
                x: None,
                y: Some(input),
            },
        }
    }
    /// σ(s).
    pub fn at(&self, s: f64) -> [f64; 2] {
        [
            self.x.map_or(0.0, |i| i.at(s)),
            self.y.map_or(0.0, |i| i.at(s)),
        ]
    }
}

/// Linear single point (11.132): s_i ρ_i' + ρ_i = σ_i, s_i = C_σ/w_i (11.133), ρ(0) = 0,
/// and F_i = −C_σ ρ_i, i.e. (11.134); both components of σ(s) (`sig`; the two equations are
/// uncoupled).
pub fn linear(tire: &Tire, sig: Slips<'_>, distance: f64, h: f64) -> Trace {
    let c = linear_stiffness(tire);
    let (cx, cy) = (c.c_sigma_x, c.c_sigma_y);
    let (sx, sy) = (cx / tire.wx, cy / tire.wy);
    let s = grid(distance, h);
    let rhs = |si: f64, r: [f64; 2]| {
        let sg = sig.at(si);
        [(sg[0] - r[0]) / sx, (sg[1] - r[1]) / sy]
    };
    let mut rho = vec![[0.0; 2]];
    for k in 1..s.len() {
        let prev = rho[k - 1];
        rho.push(rk4(prev, s[k - 1], h, &rhs));
    }
    let f = rho.iter().map(|r| [-cx * r[0], -cy * r[1]]).collect();
    finish(Model::Linear, tire, s, rho, f)
}

/// Semi-nonlinear single point (11.149): ρ from the linear model, F = F(ρ) nonlinear
/// ((11.150), i.e. (11.125) with χ; the field solver for other shapes); under combined slip
/// F = −(ρ/|ρ|) F_t(|ρ|) (11.126).
pub fn semi_nonlinear(
    tire: &Tire,
    disc: &Discretization,
    sig: Slips<'_>,
    distance: f64,
    h: f64,
) -> Trace {
    let lin = linear(tire, sig, distance, h);
    let f = lin
        .rho
        .iter()
        .map(|r| steady_force(tire, disc, *r))
        .collect();
    finish(Model::SemiNonlinear, tire, lin.s, lin.rho, f)
}

/// Nonlinear single point (11.127)–(11.129): S(ρ) ρ' = σ − ρ with the generalized
/// relaxation lengths s_ij = −(∂F_i/∂ρ_j)/w_i (11.128). Where S is singular or not positive
/// (full sliding, or past the force peak when χ > 0) the model has no finite relaxation
/// length and ρ follows σ at once.
/// Under combined slip the full 2 × 2 system (11.129), coupled through s_xy and s_yx (from
/// (11.101) on the rectangle).
pub fn nonlinear(
    tire: &Tire,
    disc: &Discretization,
    sig: Slips<'_>,
    distance: f64,
    h: f64,
) -> Trace {
    let s = grid(distance, h);
    let rhs = |si: f64, r: [f64; 2]| -> [f64; 2] {
        let sg = sig.at(si);
        let j = force_jacobian(tire, disc, r);
        let m = [
            [-j[0][0] / tire.wx, -j[0][1] / tire.wx],
            [-j[1][0] / tire.wy, -j[1][1] / tire.wy],
        ];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let b = [sg[0] - r[0], sg[1] - r[1]];
        if !(det > 1e-18 && m[0][0] > 0.0 && m[1][1] > 0.0) {
            return [f64::NAN, f64::NAN];
        }
        [
            (m[1][1] * b[0] - m[0][1] * b[1]) / det,
            (m[0][0] * b[1] - m[1][0] * b[0]) / det,
        ]
    };
    let mut rho = vec![[0.0; 2]];
    for k in 1..s.len() {
        let prev = rho[k - 1];
        let mut next = rk4(prev, s[k - 1], h, &rhs);
        let sg = sig.at(s[k]);
        for i in 0..2 {
            // No relaxation length (or an overshoot past σ): ρ follows σ.
            if !next[i].is_finite() || (next[i] - sg[i]) * (prev[i] - sg[i]) < 0.0 {
                next[i] = sg[i];
            }
        }
        rho.push(next);
    }
    let f = rho.iter().map(|r| steady_force(tire, disc, *r)).collect();
    finish(Model::Nonlinear, tire, s, rho, f)
}

/// Checks the common inputs of the transient models.
pub fn check(input: &Input, distance: f64, h: f64) -> Result<()> {
    input.validate()?;
    let bad = |name: &str, v: f64, allowed: &'static str| crate::error::Error::InvalidInput {
        name: name.into(),
        value: v,
        allowed,
    };
    if !(distance.is_finite() && distance > 0.0 && distance <= 1e4) {
        return Err(bad("distance", distance, "a number in (0, 10000] m"));
    }
    if !(h.is_finite() && h > 0.0) || distance / h > 1e7 {
        return Err(bad(
            "distance/ds",
            distance / h,
            "at most 1e7 steps of ds = 2a/cells (shorten --distance or use fewer --cells)",
        ));
    }
    if distance < h * (1.0 - 1e-9) {
        return Err(crate::error::Error::InvalidInput {
            name: format!("distance (m; ds = 2a/cells = {} m)", crate::number::num(h)),
            value: distance,
            allowed: "at least one step ds",
        });
    }
    if let Input::Sine { wavelength, .. } = input {
        // A sine shorter than two steps cannot be carried by the grid: its samples alias to
        // a longer wave, and gain and phase would belong to an input nobody gave.
        if *wavelength < 2.0 * h * (1.0 - 1e-9) {
            return Err(crate::error::Error::InvalidInput {
                name: format!(
                    "wavelength (m; the grid needs >= 2 ds = {} m)",
                    crate::number::num(2.0 * h)
                ),
                value: *wavelength,
                allowed: "at least two steps ds = 2a/cells per period (use more --cells or a longer wavelength)",
            });
        }
    }
    Ok(())
}
