//! The nonlinear full-contact-patch transient model (sect. 11.8.2): bristles and carcass
//! both transient, (11.146) / (11.153)–(11.154).
//!
//! Assumptions of the chapter, checked: rectangular patch, φ = 0, one direction at a
//! time, μ0 = μ1 (χ = 0). The bristle deflection e(x, s) obeys the transport equation
//! e_{,x} − e_{,s} = ρ in the adhesion zone (x_s(s), a) with e(a, s) = 0; in the sliding zone
//! k e = μ p sign(e_a(x_s)) (11.142); and the carcass closes the system:
//! F = w q with q' = ρ − σ (11.46), which is the third line of (11.153).
//!
//! Discretization: N cells along x, nodes x_j = a − jΔx, and Δs = Δx, so that advection is an
//! exact shift along the characteristics: e_{j+1}(s + Δs) = e_j(s) − ρ Δs. Each step solves
//! one scalar equation for ρ — the carcass balance F(ρ) − F(s) = w (ρ − σ) Δs — whose left
//! side is continuous and decreasing in ρ (μ0 = μ1 makes the stress continuous at x_s), by a
//! bracketed secant. x_s is located between nodes by linear interpolation of k|e| − μp, the
//! adhesion stress is integrated by the trapezoid rule (exact for the piecewise-linear
//! profile of a step) and the sliding stress exactly.

use super::{Direction, Input, Model, Trace};
use crate::error::{Error, Result};
use crate::math::roots::{illinois, Bracket};
use crate::model::{Shape, Tire};

/// Receives (s, node positions x_j, deflections e_j) after every step.
pub type Observer<'a> = &'a mut dyn FnMut(f64, &[f64], &[f64]);

/// Cells along the patch length by default (Δs = 2a/200 = 0.75 mm for the data set).
pub const DEFAULT_CELLS: usize = 200;

/// The chapter's assumptions for this model (sect. 11.8.2), with the violated one named.
pub fn check_assumptions(tire: &Tire) -> Result<()> {
    if tire.shape != Shape::Rectangle {
        return Err(Error::InvalidInput {
            name: format!("patch.shape = {}", tire.shape.name()),
            value: f64::NAN,
            allowed: "\"rectangle\": the full-patch model assumes a rectangular patch (sect. 11.8.2, assumption 1)",
        });
    }
    if tire.chi != 0.0 {
        return Err(Error::InvalidInput {
            name: "friction.chi".into(),
            value: tire.chi,
            allowed: "0: the full-patch model assumes mu0 = mu1 (sect. 11.8.2, assumption 4)",
        });
    }
    Ok(())
}

/// One full-patch case in the marching state.
pub struct PatchState {
    /// Bristle deflection at the nodes x_j = a − jΔx, m (along the input direction).
    pub e: Vec<f64>,
    /// Current tangential force (along the direction), N.
    pub f: f64,
    /// Transition point x_s, m.
    pub xs: f64,
}

struct Geometry {
    a: f64,
    dx: f64,
    n: usize,
    k: f64,
    mu_p0: f64,
    two_b: f64,
    w: f64,
}

impl Geometry {
    fn p(&self, x: f64) -> f64 {
        let r = x / self.a;
        (1.0 - r * r).max(0.0)
    }
    fn x(&self, j: usize) -> f64 {
        if j == self.n {
            -self.a
        } else {
            self.a - j as f64 * self.dx
        }
    }
    /// ∫_{-a}^{xs} μ p dx.
    fn slide_integral(&self, xs: f64) -> f64 {
        let prim = |x: f64| x - x * x * x / (3.0 * self.a * self.a);
        self.mu_p0 * (prim(xs) - prim(-self.a))
    }

    /// Candidate state after a step with slip ρ: (force, x_s, index of the first sliding
    /// node, sign of the sliding stress). `prev` is the state before the step.
    fn evaluate(&self, prev: &[f64], rho: f64, out: Option<&mut Vec<f64>>) -> (f64, f64) {
        let n = self.n;
        let lim = |j: usize| self.mu_p0 / self.k * self.p(self.x(j));
        let cand = |j: usize| {
            if j == 0 {
                0.0
            } else {
                prev[j - 1] - rho * self.dx
            }
        };
        // First node (j ≥ 1) where k|e| ≥ μ p.
        let mut js = n + 1;
        for j in 1..=n {
            if cand(j).abs() >= lim(j) {
                js = j;
                break;
            }
        }
        let mut adh = 0.0;
        let (xs, sign);
        if js == n + 1 {
            // Adhesion everywhere (only possible when e vanishes at the trailing edge).
            for j in 0..n {
                adh += 0.5 * (cand(j) + cand(j + 1)) * self.dx;
            }
            xs = -self.a;
            sign = 1.0;
        } else {
            for j in 0..js - 1 {
                adh += 0.5 * (cand(j) + cand(j + 1)) * self.dx;
            }
            // Interpolate g = |e| − lim between nodes js−1 (g < 0 or node 0) and js (g ≥ 0).
            let (j0, j1) = (js - 1, js);
            let (e0, e1) = (cand(j0), cand(j1));
            let g0 = e0.abs() - lim(j0);
            let g1 = e1.abs() - lim(j1);
            let t = if g1 - g0 > 0.0 {
                (-g0 / (g1 - g0)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (x0, x1) = (self.x(j0), self.x(j1));
            xs = x0 + t * (x1 - x0);
            sign = if e1 != 0.0 { e1.signum() } else { e0.signum() };
            let exs = sign * self.mu_p0 / self.k * self.p(xs);
            adh += 0.5 * (e0 + exs) * (x0 - xs);
        }
        let f = self.two_b * (self.k * adh + sign * self.slide_integral(xs));
        if let Some(e) = out {
            for (j, v) in e.iter_mut().enumerate() {
                *v = if j < js.min(n + 1) {
                    cand(j)
                } else {
                    sign * lim(j)
                };
            }
        }
        (f, xs)
    }
}

/// Runs one case: the input drives `dir`; output at s = 0, Δs, 2Δs, … with Δs = 2a/cells.
pub fn full_patch(
    tire: &Tire,
    dir: Direction,
    input: &Input,
    distance: f64,
    cells: usize,
) -> Result<Trace> {
    full_patch_observed(tire, dir, input, distance, cells, &mut |_, _, _| {})
}

/// [`full_patch`], calling `obs(s, x, e)` after every step with the node positions x_j (m)
/// and the deflections e_j (m) there (the stress is k e), e.g. for Figs. 11.57 and 11.59.
pub fn full_patch_observed(
    tire: &Tire,
    dir: Direction,
    input: &Input,
    distance: f64,
    cells: usize,
    obs: Observer<'_>,
) -> Result<Trace> {
    check_assumptions(tire)?;
    if !(8..=100_000).contains(&cells) {
        return Err(Error::InvalidDiscretization {
            name: "cells",
            value: cells,
            allowed: "8 to 100000",
        });
    }
    let (k, w) = match dir {
        Direction::X => (tire.kx, tire.wx),
        Direction::Y => (tire.ky, tire.wy),
    };
    let g = Geometry {
        a: tire.a,
        dx: 2.0 * tire.a / cells as f64,
        n: cells,
        k,
        mu_p0: tire.mu1() * tire.p0,
        two_b: 2.0 * tire.b,
        w,
    };
    super::single::check(input, distance, g.dx)?;
    let s = super::single::grid(distance, g.dx);
    let mut e = vec![0.0; cells + 1];
    let mut scratch = vec![0.0; cells + 1];
    let mut f = 0.0;
    // s = 0: the algebraic third line of (11.153) with the initial state e = 0, x_s = −a:
    // ρ(0) = w σ(0) / (w + 2bk·2a) (11.147).
    let rho0 = w * input.at(0.0) / (w + g.two_b * k * 2.0 * g.a);
    let idx = dir.index();
    let pack = |v: f64| {
        let mut r = [0.0; 2];
        r[idx] = v;
        r
    };
    let mut rho_t = vec![pack(rho0)];
    let mut f_t = vec![[0.0; 2]];
    let xs_nodes: Vec<f64> = (0..=cells).map(|j| g.x(j)).collect();
    obs(0.0, &xs_nodes, &e);
    for step in 1..s.len() {
        let sig = input.at(s[step - 1] + 0.5 * g.dx);
        let resid = |rho: f64| g.evaluate(&e, rho, None).0 - f - g.w * (rho - sig) * g.dx;
        let rho = solve_decreasing(resid, rho_t[step - 1][idx], sig);
        g.evaluate(&e, rho, Some(&mut scratch));
        std::mem::swap(&mut e, &mut scratch);
        // The carcass update F = w q, q' = ρ − σ: equal to the stress integral of the new
        // state wherever the balance has a root, and the consistent value at a step where the
        // patch snaps to full sliding (there F(ρ) jumps and the secant converges to the jump).
        f += g.w * (rho - sig) * g.dx;
        rho_t.push(pack(rho));
        f_t.push(pack(f));
        obs(s[step], &xs_nodes, &e);
    }
    let q = f_t
        .iter()
        .map(|v| [v[0] / tire.wx, v[1] / tire.wy])
        .collect();
    Ok(Trace {
        model: Model::FullPatch,
        s,
        rho: rho_t,
        f: f_t,
        q,
    })
}

/// Root of a continuous decreasing function by bracketing and the Illinois secant.
fn solve_decreasing(r: impl Fn(f64) -> f64, guess: f64, sigma: f64) -> f64 {
    let span = 1.0 + guess.abs() + sigma.abs();
    let (mut a, mut b) = (-span, span);
    let (mut fa, mut fb) = (r(a), r(b));
    // Widen until the bracket holds (fa > 0 > fb).
    let mut widen = 0;
    while !(fa >= 0.0 && fb <= 0.0) && widen < 60 {
        a *= 2.0;
        b *= 2.0;
        fa = r(a);
        fb = r(b);
        widen += 1;
    }
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let mut br = Bracket {
        pos: a,
        fpos: fa,
        neg: b,
        fneg: fb,
    };
    let tol = |br: &Bracket| br.width() <= 4.0 * f64::EPSILON * br.pos.abs().max(br.neg.abs());
    match illinois(r, &mut br, 200, tol) {
        (Some(x), true) => x,
        _ => br.mid(),
    }
}
