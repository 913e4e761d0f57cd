//! The line marcher: one longitudinal line of the patch, steady state (sect. 11.3).
//!
//! This is the readable f64 reference that the GPU shader will mirror. On the line at
//! lateral position y, with half-length x0 = x0(y), the bristle deflection e(x) is marched
//! from the leading edge x0 to the trailing edge −x0 through a state machine:
//!
//! * **Adhesion** (11.56): e' = λ, λ(x) = (σx + φy, σy − φx) (11.53), integrated in closed
//!   form from where adhesion began (11.58): e is a quadratic in x.
//! * **Adhesion → sliding** where |K e| = μ0 p (11.60): a root of a polynomial of degree ≤ 4,
//!   located to machine precision; then e jumps to (μ1/μ0) e (11.61).
//! * **Sliding** (11.62): K e = −μ1 p s with the unit sliding direction s = (cos θ, sin θ)
//!   obeying, isotropic, dθ/dx = −(λ·s⊥)/m with m = μ1 p/k; anisotropic K = diag(kx, ky),
//!   dθ/dx = −(λ·s⊥ + μ1 p' s⊥ᵀK⁻¹s)/(μ1 p s⊥ᵀK⁻¹s⊥). The stiffness 1/p blows up at both
//!   edges; the direction is marched in τ = ∫dξ/p (ξ = −x), exact for the parabolic
//!   pressure (x0/p0 · artanh(x/x0)):
//!   isotropic, each step is two half steps of the update exact for λ frozen at the step
//!   midpoint, tan((θ−θ_λ)/2) ← tan((θ−θ_λ)/2) · exp(−k|λ| Δτ/μ1) (second order, L-stable),
//!   and one whole step; the end is extrapolated (fine + (fine − whole)/3: third order), and
//!   the stress of the step is integrated with s the cubic Hermite interpolant in
//!   v = artanh(x/x0) (near an edge s relaxes like a power of the distance, smooth in v);
//!   anisotropic, classical fourth-order Runge–Kutta pieces in τ, halved where the direction
//!   turns by more than 0.2 rad or the step nears the method's stability limit, graded 8
//!   times into each edge, exponential Rosenbrock pieces (with the variation of F along the
//!   piece) where still stiff, the stress integrated piece by piece.
//!   Steps into an edge are split at a quarter of a step.
//! * **Sliding → adhesion** (11.68) where the sliding speed (λ − e')·s reaches zero
//!   (isotropic: k λ·s + μ1 p' = 0); decided and located inside the step by a bracketed
//!   secant on the step map itself, so that the state at x_r is the one whose speed vanishes
//!   there; the line then adheres again from the current e, the friction margin starting at
//!   (μ0² − μ1²) p² exactly (with χ = 0 the margin's round-off would otherwise decide).
//!   Any number of zones is allowed.
//! * **Full sliding from the leading edge** when |K λ(x0)| ≥ 2 μ0 p0/x0: the line starts
//!   sliding with s along λ(x0) and the stiff update relaxes it at once.
//!
//! Stresses are integrated exactly on adhesion pieces (Gauss, the integrand is a
//! polynomial) and with the exact pressure weight times a linearly interpolated direction
//! on sliding steps.

use crate::math::poly::{roots_in, Poly};
use crate::math::quad::{GL3_W, GL3_X};
use crate::math::roots::{illinois, Bracket};
use nalgebra::{Matrix2, Vector2};

type V2 = Vector2<f64>;

/// The sliding model: the exact DAE (11.62) or one of the chapter's
/// approximations. All three coincide when φ = 0 on an isotropic tire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SlidingModel {
    /// The differential–algebraic sliding equations (11.62)–(11.63).
    #[default]
    Exact,
    /// The "fictitious" linear deflection e_f of (11.69), direction taken from e_f.
    FictitiousLinear,
    /// The algebraic approximation (11.70): the stress opposes λ pointwise.
    Algebraic,
}

impl SlidingModel {
    /// Every model, the exact one first.
    pub const ALL: [SlidingModel; 3] = [
        SlidingModel::Exact,
        SlidingModel::FictitiousLinear,
        SlidingModel::Algebraic,
    ];

    /// Parses `exact`, `fictitious` (or `fictitious-linear`), `algebraic`.
    pub fn parse(s: &str) -> Option<SlidingModel> {
        match s {
            "exact" => Some(SlidingModel::Exact),
            "fictitious" | "fictitious-linear" => Some(SlidingModel::FictitiousLinear),
            "algebraic" => Some(SlidingModel::Algebraic),
            _ => None,
        }
    }

    /// The name `parse` accepts.
    pub fn name(&self) -> &'static str {
        match self {
            SlidingModel::Exact => "exact",
            SlidingModel::FictitiousLinear => "fictitious-linear",
            SlidingModel::Algebraic => "algebraic",
        }
    }
}

/// One longitudinal line and the tire/slip data it needs (SI units).
#[derive(Debug, Clone, Copy)]
pub struct Line {
    /// Lateral position y, m.
    pub y: f64,
    /// Half-length x0(y), m.
    pub x0: f64,
    /// Peak pressure p0, Pa (11.3).
    pub p0: f64,
    /// Static friction μ0.
    pub mu0: f64,
    /// Kinetic friction μ1.
    pub mu1: f64,
    /// Bristle stiffness k_xx, N/m³.
    pub kx: f64,
    /// Bristle stiffness k_yy, N/m³.
    pub ky: f64,
    /// σx.
    pub sx: f64,
    /// σy.
    pub sy: f64,
    /// φ, 1/m.
    pub phi: f64,
    /// Sliding model.
    pub model: SlidingModel,
    /// Sliding steps per line length 2 x0 (a sliding zone of length ℓ gets ⌈steps·ℓ/2x0⌉).
    pub steps: usize,
    /// Use the anisotropic integrator even when kx = ky (for testing the two against each other).
    pub force_general: bool,
}

/// What a line contributes, per unit width (integrate over y for the patch).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LineForces {
    /// ∫ t_x dx, N/m.
    pub fx: f64,
    /// ∫ t_y dx, N/m.
    pub fy: f64,
    /// ∫ (x t_y − y t_x) dx, N·m/m (integrand of (11.74)).
    pub mz: f64,
    /// Total length of adhesion zones, m.
    pub adhesion_length: f64,
    /// The first adhesion → sliding point x_s (x0 if the line slides from the leading
    /// edge, −x0 if it never slides), m.
    pub xs: f64,
    /// Whether the line slides from its leading edge.
    pub leading_slide: bool,
    /// Number of zones.
    pub zones: u32,
    /// A hash of the zone sequence (and of which root ended each adhesion zone): where it
    /// changes between neighbouring lines, the line force may jump.
    pub signature: u32,
}

/// Receives the solution along a line (for the field output); every method defaults to no-op.
pub trait LineObserver {
    /// An adhesion zone from `x_start` down to `x_end` (< x_start) that began with deflection `e0`.
    fn adhesion(&mut self, _x_start: f64, _x_end: f64, _e0: [f64; 2]) {}
    /// A node of a sliding zone, at x, with sliding direction s (stress = −μ1 p s).
    fn sliding_node(&mut self, _x: f64, _s: [f64; 2]) {}
    /// The sliding zone whose nodes were just reported has ended.
    fn sliding_end(&mut self) {}
}

/// An observer that records nothing (the fast path).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoObserver;
impl LineObserver for NoObserver {}

const MAX_ZONES: u32 = 64;

/// Sliding state: unit direction s and, for (11.69), the fictitious deflection.
#[derive(Clone, Copy)]
struct Slide {
    s: V2,
    ef: V2,
}

struct Ctx<'a> {
    l: &'a Line,
    lx: f64,
    kinv: Matrix2<f64>,
    k: Matrix2<f64>,
    iso: bool,
}

impl Ctx<'_> {
    #[inline]
    fn p(&self, x: f64) -> f64 {
        let r = x / self.l.x0;
        (self.l.p0 * (1.0 - r * r)).max(0.0)
    }
    #[inline]
    fn dp(&self, x: f64) -> f64 {
        -2.0 * self.l.p0 * x / (self.l.x0 * self.l.x0)
    }
    #[inline]
    fn lam(&self, x: f64) -> V2 {
        V2::new(self.lx, self.l.sy - self.l.phi * x)
    }
    /// τ(x) = ∫^x dx/p = (x0/p0) artanh(x/x0); ±∞ at the edges.
    #[inline]
    fn tau(&self, x: f64) -> f64 {
        let u = (x / self.l.x0).clamp(-1.0, 1.0);
        self.l.x0 / self.l.p0 * u.atanh()
    }

    /// Deflection of an adhesion zone started at `xa` with `e0`, at x (11.58).
    #[inline]
    fn e_adh(&self, xa: f64, e0: V2, x: f64) -> V2 {
        let d = x - xa;
        V2::new(
            e0.x + self.lx * d,
            e0.y + self.l.sy * d - 0.5 * self.l.phi * (x * x - xa * xa),
        )
    }

    /// Unit direction of −K e (the sliding direction at the onset (11.61)).
    fn dir_from_e(&self, e: V2, x: f64) -> V2 {
        let ke = self.k * e;
        let n = ke.norm();
        if n > 0.0 {
            -ke / n
        } else {
            unit_or(self.lam(x), V2::new(1.0, 0.0))
        }
    }

    /// First down-crossing of μ0² p² − |K e_a|² below `xa` (11.60): Some((x_end, branch)),
    /// or None when the zone adheres to the trailing edge.
    fn transition(&self, xa: f64, e0: V2, leading: bool) -> Option<(f64, u64)> {
        let l = self.l;
        let x0 = l.x0;
        let iq = 1.0 / (x0 * x0);
        let lay = l.sy - l.phi * xa;
        let (kx2, ky2, mu02) = (l.kx * l.kx, l.ky * l.ky, l.mu0 * l.mu0);
        let h = if leading {
            // e = t ẽ, p = t p̃: H = μ0² p̃² − |K ẽ|², a quadratic in t = x0 − x.
            let pt = Poly::new(&[2.0 * l.p0 / x0, -l.p0 * iq]);
            let ey = Poly::new(&[-lay, -0.5 * l.phi]);
            let ex2 = kx2 * self.lx * self.lx;
            pt.mul(&pt)
                .scale(mu02)
                .sub(&ey.mul(&ey).scale(ky2))
                .sub(&Poly::new(&[ex2]))
        } else {
            let pa = self.p(xa);
            let pt = Poly::new(&[pa, 2.0 * l.p0 * xa * iq, -l.p0 * iq]);
            let ex = Poly::new(&[e0.x, -self.lx]);
            let ey = Poly::new(&[e0.y, -lay, -0.5 * l.phi]);
            let mut h = pt
                .mul(&pt)
                .scale(mu02)
                .sub(&ex.mul(&ex).scale(kx2))
                .sub(&ey.mul(&ey).scale(ky2));
            // The zone starts from a sliding state, K e0 = −μ1 p s with |s| = 1: the margin
            // at the start is (μ0² − μ1²) p² exactly (0 when χ = 0, where the computed value
            // would be round-off of either sign and decide the zone by chance).
            h.c[0] = (mu02 - l.mu1 * l.mu1) * pa * pa;
            // Likewise the slope at the start is round-off when the zone starts where the
            // sliding speed vanishes (a re-adhesion): below the rounding of its terms it is 0,
            // and the curvature decides (else a spurious root at t ~ 1e-19 ends the zone).
            let c1_scale = 2.0
                * (mu02 * (pt.c[0] * pt.c[1]).abs()
                    + kx2 * (ex.c[0] * ex.c[1]).abs()
                    + ky2 * (ey.c[0] * ey.c[1]).abs());
            if h.c[1].abs() <= 64.0 * f64::EPSILON * c1_scale {
                h.c[1] = 0.0;
            }
            h
        };
        let tmax = xa + x0;
        let roots = roots_in(&h, 0.0, tmax);
        let r = roots.as_slice();
        // Already violated right at the start (only possible with χ = 0 or on the boundary).
        let probe = (1e-9 * x0).min(r.first().map_or(tmax, |&f| 0.5 * f));
        if h.eval(probe) < 0.0 {
            return Some((xa, 0));
        }
        for (i, &t) in r.iter().enumerate() {
            let next = r.get(i + 1).copied().unwrap_or(tmax);
            if h.eval(0.5 * (t + next)) < 0.0 {
                return Some(((xa - t).max(-x0), i as u64 + 1));
            }
        }
        None
    }

    /// The normal s⊥ of the unit vector s and K⁻¹'s quadratic forms there: (s⊥, s·K⁻¹s,
    /// s⊥·K⁻¹s, s⊥·K⁻¹s⊥) (the anisotropic sliding direction's terms, (11.62)–(11.67)).
    fn forms(&self, s: V2) -> (V2, f64, f64, f64) {
        let sp = V2::new(-s.y, s.x);
        let ks = self.kinv * s;
        let ksp = self.kinv * sp;
        (sp, s.dot(&ks), sp.dot(&ks), sp.dot(&ksp))
    }

    /// Sliding speed (λ − e')·s along s (11.67); sliding lasts while it is > 0 (11.68).
    fn speed(&self, x: f64, s: V2) -> f64 {
        let lam = self.lam(x);
        let mu1dp = self.l.mu1 * self.dp(x);
        if self.iso {
            return lam.dot(&s) + mu1dp * self.kinv[(0, 0)];
        }
        let (sp, a, b, d) = self.forms(s);
        match self.l.model {
            SlidingModel::Algebraic => {
                // θ' is that of λ's direction.
                let n2 = lam.norm_squared();
                let th_x = if n2 > 0.0 {
                    -self.l.phi * self.lx / n2
                } else {
                    0.0
                };
                lam.dot(&s) + mu1dp * a + self.l.mu1 * self.p(x) * th_x * b
            }
            _ => lam.dot(&s) + mu1dp * a - (lam.dot(&sp) + mu1dp * b) * b / d,
        }
    }

    /// Advances the sliding state from xn to xn1 < xn, with Δτ = τ(xn) − τ(xn1).
    fn advance_dt(&self, st: Slide, xn: f64, xn1: f64, dtau: f64) -> Slide {
        let xm = 0.5 * (xn + xn1);
        let lam = self.lam(xm);
        match self.l.model {
            SlidingModel::Algebraic => Slide {
                s: unit_or(self.lam(xn1), st.s),
                ef: st.ef,
            },
            SlidingModel::FictitiousLinear => {
                // (11.69): K e_f = −μ1 p (λ − e_f')/|λ|, i.e. de_f/dτ = −α e_f − p λ with
                // α_i = k_i |λ|/μ1, integrated exactly for λ and p frozen at the midpoint.
                let ln = lam.norm();
                if ln == 0.0 {
                    return st;
                }
                let pm = self.p(xm);
                let mut ef = st.ef;
                for i in 0..2 {
                    let ki = if i == 0 { self.l.kx } else { self.l.ky };
                    let alpha = ki * ln / self.l.mu1;
                    let e = (-alpha * dtau).exp();
                    ef[i] = e * ef[i] - lam[i] * pm * (1.0 - e) / alpha;
                }
                let s = self.dir_from_e(ef, xn1);
                Slide { s, ef }
            }
            // Anisotropic exact steps are marched (and integrated) by `ere_int`, never here.
            SlidingModel::Exact => {
                debug_assert!(self.iso);
                let ln = lam.norm();
                if ln == 0.0 {
                    return st;
                }
                let c = (self.l.kx * ln / self.l.mu1) * dtau;
                let e = (-c).exp();
                // The target direction θ_λ moves along the step (dθ_λ/dξ = φ λx/|λ|²):
                // relax towards the lagged target of the linearized problem,
                // θ_λ(mid) + β h g(C), g = 1/2 − 1/C + 1/(e^C − 1) (0 when C → 0, 1/2 when C → ∞).
                let il = 1.0 / ln;
                let beta = self.l.phi * lam.x * (il * il);
                // g by its Bernoulli series below 1 (no cancellation; truncation < 6e-13 at
                // C = 1), above from e = exp(−C) already at hand: 1/(e^C − 1) = e/(1 − e).
                let g = if c < 1.0 {
                    let c2 = c * c;
                    c * (1.0 / 12.0
                        - c2 * (1.0 / 720.0
                            - c2 * (1.0 / 30240.0 - c2 * (1.0 / 1209600.0 - c2 / 47900160.0))))
                } else if c.is_finite() {
                    0.5 - 1.0 / c + e / (1.0 - e)
                } else {
                    0.5
                };
                let psi = beta * (xn - xn1) * g;
                let (sp, cp) = if psi.abs() < 0.05 {
                    // Taylor to O(ψ⁶) ≈ 2e-11: well inside the step's own error.
                    let p2 = psi * psi;
                    (
                        psi * (1.0 - p2 / 6.0 * (1.0 - p2 / 20.0)),
                        1.0 - 0.5 * p2 * (1.0 - p2 / 12.0),
                    )
                } else {
                    psi.sin_cos()
                };
                let u0 = lam * il;
                let u = V2::new(u0.x * cp - u0.y * sp, u0.x * sp + u0.y * cp);
                Slide {
                    s: relax_half_angle(st.s, u, e),
                    ef: st.ef,
                }
            }
        }
    }

    /// dθ/dτ = F(θ) for the anisotropic DAE with λ, p' frozen at `xm`, at the direction
    /// s0 turned by δ (θ = θ0 + δ: an unturned direction is s0 exactly, so that a line with
    /// λ_y ≡ 0 keeps s_y = 0 exactly); returns (F, F').
    fn f_aniso(&self, s0: V2, d: f64, xm: f64) -> (f64, f64) {
        let (f, df, _) = self.f_aniso_x(s0, d, xm);
        (f, df)
    }

    /// [`Ctx::f_aniso`] and ∂F/∂x at fixed θ (λ_y and p' vary along the line).
    fn f_aniso_x(&self, s0: V2, d: f64, xm: f64) -> (f64, f64, f64) {
        let lam = self.lam(xm);
        let mu1 = self.l.mu1;
        let mu1dp = mu1 * self.dp(xm);
        let s = rotate(s0, d);
        let (sp, a, b, d) = self.forms(s);
        let n = lam.dot(&sp) + mu1dp * b;
        let dn = -lam.dot(&s) + mu1dp * (d - a);
        let f = n / (mu1 * d);
        let df = (dn * d + 2.0 * n * b) / (mu1 * d * d);
        let ddp = -2.0 * self.l.p0 / (self.l.x0 * self.l.x0);
        let fx = (-self.l.phi * sp.y + mu1 * ddp * b) / (mu1 * d);
        (f, df, fx)
    }

    /// The anisotropic march of dθ/dτ = F(θ, x) from xn to xn1: fourth-order Runge–Kutta
    /// pieces, bisected where they turn fast or near the stability limit (up to 16 levels,
    /// walked left to right without recursion, as the shader does), pieces into an edge
    /// halved 8 times, pieces still stiff after 6 halvings exponential Rosenbrock; an
    /// infinite τ-piece into an edge ends on the equilibrium there. Marches the turn δ from
    /// `s0` and returns the new direction, integrating the stress of every piece into `part`
    /// (piecewise cubic Hermite in x from the pieces' end directions and turning rates: the
    /// pieces are what resolves the direction, the outer step may be coarse).
    fn ere_int(&self, s0: V2, xn: f64, xn1: f64, part: &mut Part) -> V2 {
        let mut th = 0.0;
        let len = xn - xn1;
        let (mut depth, mut k) = (0u32, 0u64);
        loop {
            let scale = 1.0 / (1u64 << depth) as f64;
            let xa = xn - len * (k as f64) * scale;
            let xb = if k + 1 == 1u64 << depth {
                xn1
            } else {
                xn - len * ((k + 1) as f64) * scale
            };
            // Runge–Kutta where it is accurate; pieces into an edge are halved 8 times
            // (a graded approach to the singular end, whose last piece has negligible
            // weight); pieces still stiff after 6 halvings take the exponential step.
            let edge = xb <= -self.l.x0 || xa >= self.l.x0;
            let (next, ok) = if edge && depth < 8 {
                (th, false)
            } else if depth < 6 || edge {
                self.rk4_piece(s0, th, xa, xb)
            } else {
                self.ere_piece(s0, th, xa, xb)
            };
            if !ok && depth < 16 {
                depth += 1;
                k *= 2;
                continue;
            }
            // Still turning too fast after 16 bisections: the stiff limit, where the
            // direction has reached the stable equilibrium of the frozen F within the piece
            // (an unstable exponential would otherwise overflow).
            let th_b = if ok {
                next
            } else {
                self.equilibrium(s0, th, 0.5 * (xa + xb))
            };
            self.integrate_turn(s0, th, th_b, xa, xb, part);
            th = th_b;
            k += 1;
            while depth > 0 && k % 2 == 0 {
                k /= 2;
                depth -= 1;
            }
            if depth == 0 && k == 1 {
                return rotate(s0, th);
            }
        }
    }

    /// ∫ −μ1 p s dx over a piece [xb, xa] that turned s0 by th_a at xa to th_b at xb: s is
    /// the cubic Hermite interpolant with ds/dx = s⊥ dθ/dx, dθ/dx = −F/p, where the piece is
    /// inside the line and turns slowly enough; linear in between otherwise.
    fn integrate_turn(&self, s0: V2, th_a: f64, th_b: f64, xa: f64, xb: f64, part: &mut Part) {
        let (sa, sb) = (rotate(s0, th_a), rotate(s0, th_b));
        let len = xa - xb;
        let (pa, pb) = (self.p(xa), self.p(xb));
        let (mut da, mut db) = (V2::zeros(), V2::zeros());
        let mut hermite = pa > 0.0 && pb > 0.0;
        if hermite {
            let ra = -self.f_at(s0, th_a, xa) / pa;
            let rb = -self.f_at(s0, th_b, xb) / pb;
            hermite = ra.abs() * len <= 1.0 && rb.abs() * len <= 1.0;
            da = V2::new(-sa.y, sa.x) * ra;
            db = V2::new(-sb.y, sb.x) * rb;
        }
        let half = 0.5 * len;
        let mid = 0.5 * (xa + xb);
        let dl = -len;
        for g in 0..3 {
            let x = mid + half * GL3_X[g];
            let w = 0.5 * (1.0 - GL3_X[g]);
            let s = if hermite {
                let [h00, h10, h01, h11] = hermite_basis(w);
                sa * h00 + da * (h10 * dl) + sb * h01 + db * (h11 * dl)
            } else {
                sa * (1.0 - w) + sb * w
            };
            let t = s * (-self.l.mu1 * self.p(x) * GL3_W[g] * half);
            part.f += t;
            part.xty += x * t.y;
        }
    }

    /// The stable equilibrium of the frozen dθ/dτ = F(θ) at `xm` reached from `th`
    /// (damped Newton where F' < 0, half-radian steps along F elsewhere).
    fn equilibrium(&self, s0: V2, th: f64, xm: f64) -> f64 {
        let mut th = th;
        for _ in 0..60 {
            let (f, df) = self.f_aniso(s0, th, xm);
            if f == 0.0 {
                break; // an equilibrium, stable or not (a symmetric line stays symmetric)
            }
            let d = if df < 0.0 {
                (-f / df).clamp(-0.5, 0.5)
            } else {
                0.5 * f.signum()
            };
            th += d;
            if d.abs() < 1e-15 {
                break;
            }
        }
        th
    }

    /// dθ/dτ = F(θ, x) of the anisotropic exact model at x (λ and p' there, not frozen).
    #[inline]
    fn f_at(&self, s0: V2, th: f64, x: f64) -> f64 {
        self.f_aniso_x(s0, th, x).0
    }

    /// One classical Runge–Kutta piece in τ (fourth order, the stages at the τ-midpoint
    /// x = x0 tanh((artanh(xa/x0) + artanh(xb/x0))/2)); `false` when it should be bisected
    /// (the direction turns by more than 0.2 rad, or |∂F/∂θ| Δτ > 1.5, near the edge of the
    /// method's stability). A piece into an edge (Δτ = ∞) ends on the equilibrium there.
    fn rk4_piece(&self, s0: V2, th: f64, xa: f64, xb: f64) -> (f64, bool) {
        let dtau = dtau(self.tau(xa), self.tau(xb));
        if !dtau.is_finite() {
            return (self.equilibrium(s0, th, xb), true);
        }
        let (k1, df, _) = self.f_aniso_x(s0, th, xa);
        if (df * dtau).abs() > 1.5 || (k1 * dtau).abs() > 0.2 {
            return (th, false);
        }
        let (ua, ub) = (xa / self.l.x0, xb / self.l.x0);
        let xh = self.l.x0 * (ua + ub) / tanh_mean_den(ua, ub, 1.0 - ua * ua, 1.0 - ub * ub);
        let k2 = self.f_at(s0, th + 0.5 * dtau * k1, xh);
        let k3 = self.f_at(s0, th + 0.5 * dtau * k2, xh);
        let k4 = self.f_at(s0, th + dtau * k3, xb);
        let d = dtau * (k1 + 2.0 * (k2 + k3) + k4) / 6.0;
        (th + d, d.abs() <= 0.3)
    }

    /// One exponential Rosenbrock–Euler piece; `false` when it should be bisected.
    fn ere_piece(&self, s0: V2, th: f64, xn: f64, xn1: f64) -> (f64, bool) {
        let xm = 0.5 * (xn + xn1);
        let dtau = dtau(self.tau(xn), self.tau(xn1));
        if !dtau.is_finite() {
            // An infinite τ-step into an edge, where p → 0 slaves the direction to the
            // equilibrium of F: the one at the edge itself (with λ and p' there).
            return (self.equilibrium(s0, th, xn1), true);
        }
        let (f, df, fx) = self.f_aniso_x(s0, th, xm);
        let z = df * dtau;
        // φ1(z) = (e^z − 1)/z and w(z) = φ2(z) − φ1(z)/2, φ2(z) = (e^z − 1 − z)/z²: the
        // frozen F is that of the midpoint, and w carries its variation along the step
        // (F + ∂F/∂x (x − x_m)), so that a stiff step lands on the equilibrium at its end
        // rather than at its middle (w → 0 as z → 0: the plain midpoint step).
        let (phi1, w) = if z.abs() < 0.1 {
            (
                1.0 + z * (0.5 + z * (1.0 / 6.0 + z * (1.0 / 24.0 + z / 120.0))),
                -z * (1.0 / 12.0
                    + z * (1.0 / 24.0 + z * (1.0 / 80.0 + z * (1.0 / 360.0 + z / 2016.0)))),
            )
        } else {
            let e1 = z.exp_m1();
            (e1 / z, (e1 - z) / (z * z) - 0.5 * e1 / z)
        };
        let d = dtau * (phi1 * f + w * (xn1 - xn) * fx);
        (th + d, !(d.abs() > 0.3 || z > 1.0))
    }

    /// One sliding step from xa down to xb (τ values given): two half steps, and one whole
    /// step that the end is extrapolated with (local Richardson extrapolation: the second-order
    /// update's h³ local error cancels, the step is third order). The midpoint is the plain
    /// half step's (only the stiff-step quadrature reads it).
    fn step_tau(&self, st: Slide, xa: f64, xb: f64, ta: f64, tm: f64, tb: f64) -> Step {
        let xm = 0.5 * (xa + xb);
        if self.l.model == SlidingModel::Exact && !self.iso {
            // Fourth-order Runge–Kutta pieces, refined where needed, integrated piece by
            // piece: nothing to extrapolate.
            let mut part = Part::default();
            let sm = self.ere_int(st.s, xa, xm, &mut part);
            let sb = self.ere_int(sm, xm, xb, &mut part);
            return Step {
                mid: Slide { s: sm, ef: st.ef },
                end: Slide { s: sb, ef: st.ef },
                part: Some(part),
            };
        }
        if self.l.model == SlidingModel::Exact {
            let mut part = Part::default();
            let (mid, end) = self.iso_step(st, xa, xb, ta, tm, tb, &mut part);
            return Step {
                mid,
                end,
                part: Some(part),
            };
        }
        let mid = self.advance_dt(st, xa, xm, dtau(ta, tm));
        let fine = self.advance_dt(mid, xm, xb, dtau(tm, tb));
        let whole = self.advance_dt(st, xa, xb, dtau(ta, tb));
        Step {
            mid,
            end: extrapolate(fine, whole),
            part: None,
        }
    }

    /// An isotropic exact step from xa down to xb: two half steps and the extrapolated end,
    /// the stress integrated into `part`. Returns the states at the middle and at the end.
    #[allow(
        clippy::too_many_arguments,
        reason = "the step, its τ values and the sum"
    )]
    fn iso_step(
        &self,
        st: Slide,
        xa: f64,
        xb: f64,
        ta: f64,
        tm: f64,
        tb: f64,
        part: &mut Part,
    ) -> (Slide, Slide) {
        let xm = 0.5 * (xa + xb);
        let mid = self.advance_dt(st, xa, xm, dtau(ta, tm));
        let fine = self.advance_dt(mid, xm, xb, dtau(tm, tb));
        let whole = self.advance_dt(st, xa, xb, dtau(ta, tb));
        let end = extrapolate(fine, whole);
        let p = self.integrate_smooth(xa, xb, ta, tb, st, mid, end);
        part.f += p.f;
        part.xty += p.xty;
        (mid, end)
    }

    /// ∫ −μ1 p s dx over [xb, xa] from the states at xa, the middle and xb: cubic Hermite
    /// (with the model's ds/dx) inside the line where the direction turns by less than a
    /// radian, else the quadratic through the three states. `ta`, `tb` are τ at the ends.
    #[allow(
        clippy::too_many_arguments,
        reason = "the step's ends in x and τ and its three states"
    )]
    fn integrate_smooth(
        &self,
        xa: f64,
        xb: f64,
        ta: f64,
        tb: f64,
        st: Slide,
        mid: Slide,
        end: Slide,
    ) -> Part {
        if self.p(xa) > 0.0 && self.p(xb) > 0.0 {
            // In v = artanh(x/x0) = τ p0/x0 (dx/dv = x0 (1 − u²)): near an edge the direction
            // relaxes like a power of the distance, a smooth exponential in v.
            let x0 = self.l.x0;
            let (ua, ub) = (xa / x0, xb / x0);
            let to_v = self.l.p0 / x0;
            let (va, vb) = (ta * to_v, tb * to_v);
            let hv = va - vb;
            let da = self.dsdx(xa, st.s) * (x0 * (1.0 - ua * ua));
            let db = self.dsdx(xb, end.s) * (x0 * (1.0 - ub * ub));
            if da.norm() * hv <= 1.0 && db.norm() * hv <= 1.0 {
                return self.integrate_hermite_v(xa, xb, va, vb, st.s, da, end.s, db);
            }
        }
        self.integrate_piece(xa, xb, st.s, mid.s, end.s)
    }

    /// [`Ctx::step_tau`] computing the τ values.
    fn step(&self, st: Slide, xa: f64, xb: f64) -> Step {
        let xm = 0.5 * (xa + xb);
        self.step_tau(st, xa, xb, self.tau(xa), self.tau(xm), self.tau(xb))
    }

    /// ds/dx of the isotropic exact sliding model at x with direction s (11.62): s⊥ dθ/dx,
    /// dθ/dx = −k λ·s⊥/(μ1 p) (the anisotropic march has its own turning rates).
    fn dsdx(&self, x: f64, s: V2) -> V2 {
        let sp = V2::new(-s.y, s.x);
        sp * (-self.l.kx * self.lam(x).dot(&sp) / (self.l.mu1 * self.p(x)))
    }

    /// Integrates the stress of a step from xa down to xb that began at `st`: with the exact
    /// model on a step that does not touch an edge and where the direction turns by less
    /// than a radian, s is the cubic Hermite interpolant of the end values and slopes (fourth
    /// order); otherwise (edges, stiff turns, the approximate models) the quadratic through
    /// the ends and the midpoint.
    fn integrate_step(&self, xa: f64, xb: f64, st: Slide, step: &Step, acc: &mut Acc) {
        let part = step
            .part
            .unwrap_or_else(|| self.integrate_piece(xa, xb, st.s, step.mid.s, step.end.s));
        acc.add(part.f, part.xty, self.l.y);
    }

    /// ∫ −μ1 p s dx (and its x-moment) over [xb, xa], s the cubic Hermite interpolant in
    /// v = artanh(x/x0) of (sa, ds/dv = da) at va and (sb, db) at vb (near an edge the
    /// direction relaxes like a power of the distance, smooth in v): the part s_a exactly
    /// (p is a parabola), the rest s − s_a by 3-point Gauss in v with the weight
    /// p dx/dv = p0 x0 (1 − u²)² (smooth in v).
    #[allow(
        clippy::too_many_arguments,
        reason = "both ends in x and v, values and slopes"
    )]
    fn integrate_hermite_v(
        &self,
        xa: f64,
        xb: f64,
        va: f64,
        vb: f64,
        sa: V2,
        da: V2,
        sb: V2,
        db: V2,
    ) -> Part {
        let (x0, p0, mu1) = (self.l.x0, self.l.p0, self.l.mu1);
        // ∫ p dx and ∫ x p dx over [xb, xa].
        let i2 = 1.0 / (x0 * x0);
        let prim = |x: f64| x - x * x * x * i2 / 3.0;
        let primx = |x: f64| 0.5 * x * x - 0.25 * x * x * x * x * i2;
        let w0 = p0 * (prim(xa) - prim(xb));
        let w1 = p0 * (primx(xa) - primx(xb));
        let mut f = sa * (-mu1 * w0);
        let mut m = -mu1 * w1 * sa.y;
        let half = 0.5 * (va - vb);
        let dl = vb - va;
        // u = tanh(v) at the Gauss points v_mid + half·g, from the ends' u = x/x0 without a
        // tanh each: tanh(v_mid) by `tanh_mean_den`, and tanh(v_mid ± d) = (t_m ± t_d)/(1 ±
        // t_m t_d) with t_d = tanh(half·√(3/5)).
        let qa = ((x0 - xa) * (x0 + xa)) * i2;
        let qb = ((x0 - xb) * (x0 + xb)) * i2;
        let (ua, ub) = (xa / x0, xb / x0);
        let tmid = (ua + ub) / tanh_mean_den(ua, ub, qa, qb);
        let td = tanh_small(half * GL3_X[2]);
        // GL3_X = (−g, 0, g).
        let us = [
            (tmid - td) / (1.0 - tmid * td),
            tmid,
            (tmid + td) / (1.0 + tmid * td),
        ];
        for g in 0..3 {
            let u = us[g];
            let [_, h10, h01, h11] = hermite_basis(0.5 * (1.0 - GL3_X[g]));
            let ds = da * (h10 * dl) + (sb - sa) * h01 + db * (h11 * dl);
            let q = 1.0 - u * u;
            let t = ds * (-mu1 * p0 * x0 * q * q * GL3_W[g] * half);
            f += t;
            m += x0 * u * t.y;
        }
        Part { f, xty: m }
    }

    /// ∫ −μ1 p s dx (and its x-moment) over [xb, xa], s quadratic through its values at
    /// xa, the midpoint and xb (exact 3-point Gauss: the integrand has degree ≤ 5).
    #[inline]
    fn integrate_piece(&self, xa: f64, xb: f64, sa: V2, sm: V2, sb: V2) -> Part {
        let half = 0.5 * (xa - xb);
        let mid = 0.5 * (xa + xb);
        let mut f = V2::zeros();
        let mut m = 0.0;
        for g in 0..3 {
            let x = mid + half * GL3_X[g];
            let s = if self.l.model == SlidingModel::Algebraic {
                unit_or(self.lam(x), sa)
            } else {
                // w = (xa − x)/(xa − xb) ∈ [0, 1]; Lagrange basis on 0, ½, 1.
                let w = 0.5 * (1.0 - GL3_X[g]);
                let l0 = 2.0 * (w - 0.5) * (w - 1.0);
                let l1 = -4.0 * w * (w - 1.0);
                let l2 = 2.0 * w * (w - 0.5);
                sa * l0 + sm * l1 + sb * l2
            };
            let t = s * (-self.l.mu1 * self.p(x) * GL3_W[g] * half);
            f += t;
            m += x * t.y;
        }
        Part { f, xty: m }
    }

    /// ∫ K e_a dx and its x-moment over the adhesion piece [xe, xa] (exact: polynomial).
    fn adh_integral(&self, xa: f64, e0: V2, xe: f64, acc: &mut Acc) {
        let half = 0.5 * (xa - xe);
        let mid = 0.5 * (xa + xe);
        let mut f = V2::zeros();
        let mut m = 0.0;
        for g in 0..3 {
            let x = mid + half * GL3_X[g];
            let t = self.k * self.e_adh(xa, e0, x) * (GL3_W[g] * half);
            f += t;
            m += x * t.y;
        }
        acc.add(f, m, self.l.y);
    }
}

/// A sliding step's states: after the first half step, and at the end (extrapolated);
/// with the anisotropic exact model also the stress it integrated on the way.
#[derive(Clone, Copy)]
struct Step {
    mid: Slide,
    end: Slide,
    part: Option<Part>,
}

/// ∫ t dx and ∫ x t_y dx of part of a line.
#[derive(Clone, Copy, Default)]
struct Part {
    f: V2,
    xty: f64,
}

/// The denominator of tanh((artanh u_a + artanh u_b)/2) = (u_a + u_b)/(1 + u_a u_b +
/// √(q_a q_b)), q = 1 − u² (given: the caller knows it best, e.g. from x exactly): the mean
/// in artanh without transcendental functions.
#[inline]
fn tanh_mean_den(ua: f64, ub: f64, qa: f64, qb: f64) -> f64 {
    1.0 + ua * ub + (qa * qb).max(0.0).sqrt()
}

/// tanh(z), by its Taylor series to z⁹ where |z| < 0.05 (truncation below 1e-15 relative).
#[inline]
fn tanh_small(z: f64) -> f64 {
    if z.abs() < 0.05 {
        let z2 = z * z;
        z * (1.0
            - z2 * (1.0 / 3.0 - z2 * (2.0 / 15.0 - z2 * (17.0 / 315.0 - z2 * (62.0 / 2835.0)))))
    } else {
        z.tanh()
    }
}

/// The cubic Hermite basis (h00, h10, h01, h11) at w ∈ [0, 1] (values at 0 and 1, slopes
/// at 0 and 1).
#[inline]
fn hermite_basis(w: f64) -> [f64; 4] {
    let (w2, w3) = (w * w, w * w * w);
    [
        2.0 * w3 - 3.0 * w2 + 1.0,
        w3 - 2.0 * w2 + w,
        3.0 * w2 - 2.0 * w3,
        w3 - w2,
    ]
}

/// Local Richardson extrapolation of the end of a step: fine (two half steps) + (fine −
/// whole)/3, the direction renormalized.
#[inline]
fn extrapolate(fine: Slide, whole: Slide) -> Slide {
    let v = fine.s + (fine.s - whole.s) / 3.0;
    let n = v.norm();
    Slide {
        s: if n > 0.0 { v / n } else { fine.s },
        ef: fine.ef + (fine.ef - whole.ef) / 3.0,
    }
}

struct Acc {
    f: V2,
    m: f64,
}
impl Acc {
    #[inline]
    fn add(&mut self, f: V2, xty: f64, y: f64) {
        self.f += f;
        self.m += xty - y * f.x;
    }
}

/// τ(xa) − τ(xb), 0 for a piece of zero length (also where both ends are the same edge,
/// τ = ±∞, whose difference would be NaN).
#[inline]
fn dtau(ta: f64, tb: f64) -> f64 {
    if ta == tb {
        0.0
    } else {
        ta - tb
    }
}

/// The unit vector s turned by the angle d (counter-clockwise).
#[inline]
fn rotate(s: V2, d: f64) -> V2 {
    if d == 0.0 {
        return s;
    }
    let (sn, c) = d.sin_cos();
    V2::new(c * s.x - sn * s.y, sn * s.x + c * s.y)
}

#[inline]
fn unit_or(v: V2, fallback: V2) -> V2 {
    let n = v.norm();
    if n > 0.0 {
        v / n
    } else {
        fallback
    }
}

/// Rotates unit s towards unit u so that tan(δ/2) is multiplied by `e` ∈ [0, 1],
/// δ the angle from u to s: the exact solution of dδ/dτ = −c sin δ.
#[inline]
fn relax_half_angle(s: V2, u: V2, e: f64) -> V2 {
    let c = s.dot(&u);
    let sn = u.x * s.y - u.y * s.x;
    let t = if c >= 0.0 {
        e * sn / (1.0 + c)
    } else if sn != 0.0 {
        e * (1.0 - c) / sn
    } else {
        return s; // exactly opposite: the unstable equilibrium
    };
    let up = V2::new(-u.y, u.x);
    if t.abs() > 1e100 {
        return -u + up * (2.0 / t);
    }
    let t2 = t * t;
    let inv = 1.0 / (1.0 + t2);
    let cd = (1.0 - t2) * inv;
    let sd = 2.0 * t * inv;
    let r = u * cd + up * sd;
    // |r| = 1 up to rounding (cd² + sd² = 1, u ⟂ up unit): one Newton step for 1/|r| instead
    // of a square root and a division (the hot spot of the march).
    r * (1.5 - 0.5 * r.norm_squared())
}

#[inline]
fn mix(sig: u32, code: u32) -> u32 {
    // 32-bit FNV-1a, the shader's `mix_sig`: the jump search compares signatures, and the
    // CPU and the GPU must make the same choices.
    (sig ^ code).wrapping_mul(16_777_619)
}

/// Solves one line; see the module docs for the method.
pub fn solve_line<O: LineObserver>(l: &Line, obs: &mut O) -> LineForces {
    let x0 = l.x0;
    let mut out = LineForces {
        xs: -x0,
        signature: 0x811c_9dc5,
        ..Default::default()
    };
    if x0.is_nan() || x0 <= 0.0 {
        return out;
    }
    let ctx = Ctx {
        l,
        lx: l.sx + l.phi * l.y,
        k: Matrix2::new(l.kx, 0.0, 0.0, l.ky),
        kinv: Matrix2::new(1.0 / l.kx, 0.0, 0.0, 1.0 / l.ky),
        iso: l.kx == l.ky && !l.force_general,
    };
    let mut acc = Acc {
        f: V2::zeros(),
        m: 0.0,
    };

    enum State {
        Adh {
            xa: f64,
            e0: V2,
            leading: bool,
        },
        Slide {
            xs: f64,
            st: Slide,
            check_start: bool,
        },
    }

    // Leading edge: |K λ(x0)| x0 ≥ 2 μ0 p0 means sliding from the first point.
    let lam0 = ctx.lam(x0);
    let q = (ctx.k * lam0).norm();
    let mut state = if q * x0 > 2.0 * l.mu0 * l.p0 {
        out.leading_slide = true;
        out.xs = x0;
        let s = unit_or(lam0, V2::new(1.0, 0.0));
        State::Slide {
            xs: x0,
            st: Slide { s, ef: V2::zeros() },
            check_start: false,
        }
    } else {
        State::Adh {
            xa: x0,
            e0: V2::zeros(),
            leading: true,
        }
    };
    let mut first_transition = true;
    loop {
        out.zones += 1;
        let last_zone = out.zones >= MAX_ZONES;
        match state {
            State::Adh { xa, e0, leading } => {
                out.signature = mix(out.signature, 1);
                // At the zone cap (a pathological line that keeps sticking and slipping,
                // e.g. χ ≈ 0 with the algebraic model) the line slides to its end: sliding
                // respects the friction limit, adhesion would not.
                let end = if last_zone {
                    Some((xa, 0))
                } else {
                    ctx.transition(xa, e0, leading)
                };
                let xe = end.map_or(-x0, |(x, _)| x);
                ctx.adh_integral(xa, e0, xe, &mut acc);
                obs.adhesion(xa, xe, [e0.x, e0.y]);
                out.adhesion_length += xa - xe;
                match end {
                    None => break,
                    Some((xe, branch)) => {
                        out.signature = mix(out.signature, 16 + branch as u32);
                        if first_transition {
                            out.xs = xe;
                            first_transition = false;
                        }
                        let ea = ctx.e_adh(xa, e0, xe);
                        let mut s = ctx.dir_from_e(ea, xe);
                        if l.model == SlidingModel::Algebraic {
                            // (11.70) lets the direction jump to that of λ at the onset.
                            s = unit_or(ctx.lam(xe), s);
                        }
                        // (11.61): e_s = (μ1/μ0) e_a, i.e. K e_s = −μ1 p s.
                        let ef = ea * (l.mu1 / l.mu0);
                        state = State::Slide {
                            xs: xe,
                            st: Slide { s, ef },
                            // After a zero-length adhesion zone (a stick at the onset that
                            // slips again at once) the tip slides on: no second check here,
                            // so that the march always makes progress.
                            check_start: xe < xa,
                        };
                    }
                }
            }
            State::Slide {
                xs,
                st,
                check_start,
            } => {
                out.signature = mix(out.signature, 2);
                first_transition = false;
                if check_start && !last_zone && ctx.speed(xs, st.s) <= 0.0 {
                    // The tip sticks again at once (stick–slip at the onset).
                    out.signature = mix(out.signature, 7);
                    let e0 = -(ctx.kinv * st.s) * (l.mu1 * ctx.p(xs));
                    state = State::Adh {
                        xa: xs,
                        e0,
                        leading: false,
                    };
                    continue;
                }
                let readhere = ctx.slide_zone(xs, st, last_zone, &mut acc, obs);
                match readhere {
                    None => break,
                    Some((xr, sr)) => {
                        let e0 = -(ctx.kinv * sr.s) * (l.mu1 * ctx.p(xr));
                        state = State::Adh {
                            xa: xr,
                            e0,
                            leading: false,
                        };
                    }
                }
            }
        }
    }
    out.fx = acc.f.x;
    out.fy = acc.f.y;
    out.mz = acc.m;
    out
}

impl Ctx<'_> {
    /// A sliding zone from xs (the state `st` there) in steps of about 2x0/steps, each
    /// step that touches an edge graded: the forces into `acc`; the re-adhesion point and
    /// the state there, or None when the zone slides to the trailing edge (or `last_zone`:
    /// the zone cap reached, it slides on).
    fn slide_zone<O: LineObserver>(
        &self,
        xs: f64,
        mut st: Slide,
        last_zone: bool,
        acc: &mut Acc,
        obs: &mut O,
    ) -> Option<(f64, Slide)> {
        let l = self.l;
        let x0 = l.x0;
        let steps = l.steps.max(1) as f64;
        let len = xs + x0;
        // ⌈steps·ℓ/2x0⌉, tolerant of the rounding of ℓ/2x0 (a whole line is `steps`).
        let n = ((steps * len / (2.0 * x0) - 1e-9).ceil() as usize).max(1);
        let h = len / n as f64;
        let mut xn = xs;
        let mut tau_n = self.tau(xs);
        obs.sliding_node(xn, [st.s.x, st.s.y]);
        let mut readhere = None;
        // Both ends of the line are singular points (p → 0: the direction relaxes
        // there like a power of the distance): a step that touches an edge is split
        // into h/4 at the edge and 3h/4 (the anisotropic model grades inside its
        // Runge–Kutta march instead).
        let grade = self.iso || l.model != SlidingModel::Exact;
        let lead = usize::from(grade && xs >= x0);
        let tail = usize::from(grade);
        let total = n + lead + tail;
        for i in 0..total {
            let xn1 = if i + 1 == total {
                -x0
            } else if i < lead {
                x0 - 0.25 * h
            } else if i + 1 - lead < n {
                xs - (i + 1 - lead) as f64 * h
            } else {
                -x0 + 0.25 * h
            };
            if xn1 >= xn && xn1 > -x0 {
                // A graded node that rounds onto its neighbour (a zone of a few ulps).
                continue;
            }
            let xm = 0.5 * (xn + xn1);
            let (tm, tn1) = (self.tau(xm), self.tau(xn1));
            let step = self.step_tau(st, xn, xn1, tau_n, tm, tn1);
            let mid_stops = self.speed(xm, step.mid.s) <= 0.0;
            let end_speed = self.speed(xn1, step.end.s);
            let found = if !last_zone && (mid_stops || (xn1 > -x0 && end_speed <= 0.0)) {
                find_readhesion(self, st, xn, xm, xn1, end_speed, x0)
            } else {
                None
            };
            if let Some((xr, piece)) = found {
                self.integrate_step(xn, xr, st, &piece, acc);
                obs.sliding_node(xr, [piece.end.s.x, piece.end.s.y]);
                readhere = Some((xr, piece.end));
                break;
            }
            self.integrate_step(xn, xn1, st, &step, acc);
            let next = step.end;
            obs.sliding_node(xn1, [next.s.x, next.s.y]);
            st = next;
            xn = xn1;
            tau_n = tn1;
        }
        obs.sliding_end();
        readhere
    }
}

/// The re-adhesion (11.68) in the step from xn to xn1 (midpoint xm) that the plain half
/// step or the end flagged, decided and located with the step map itself (the state at x
/// carried there by one step from xn), so that the state at x_r is the one whose speed
/// vanishes there: None when that map keeps the speed positive through the step. When the
/// speed is not positive at xn itself (a zone that starts by sliding on after a stick that
/// failed at once) the step ends the zone at xn1 if its end speed is not positive.
fn find_readhesion(
    ctx: &Ctx<'_>,
    st: Slide,
    xn: f64,
    xm: f64,
    xn1: f64,
    end_speed: f64,
    x0: f64,
) -> Option<(f64, Step)> {
    let fa = ctx.speed(xn, st.s);
    let g = |x: f64| ctx.speed(x, ctx.step(st, xn, x).end.s);
    let end_stops = xn1 > -x0 && end_speed <= 0.0;
    if fa <= 0.0 {
        return end_stops.then(|| (xn1, ctx.step(st, xn, xn1)));
    }
    let fm = g(xm);
    if fm <= 0.0 {
        return Some(locate_readhesion(ctx, st, xn, xn, fa, xm, fm));
    }
    end_stops.then(|| locate_readhesion(ctx, st, xn, xm, fm, xn1, end_speed))
}

/// Bracketed secant (Illinois) on the sliding speed inside a step, the state at x carried
/// there by the step map from xn: returns x_r and the step to it (its end has speed ≤ 0 at
/// x_r unless the speed is still positive at xn1, where xn1 is returned).
fn locate_readhesion(
    ctx: &Ctx<'_>,
    st: Slide,
    xn: f64,
    pos: f64,
    fpos: f64,
    neg: f64,
    fneg: f64,
) -> (f64, Step) {
    // The step of the latest evaluation with speed ≤ 0: the bracket's new `neg` (kept, so
    // that x_r's step is not marched twice).
    let mut at_neg: Option<(f64, Step)> = None;
    let g = |x: f64| {
        let step = ctx.step(st, xn, x);
        let v = ctx.speed(x, step.end.s);
        if v <= 0.0 {
            at_neg = Some((x, step));
        }
        v
    };
    let mut b = Bracket {
        pos,
        fpos,
        neg,
        fneg,
    };
    let tol = 1e-14 * ctx.l.x0;
    illinois(g, &mut b, 60, |b| b.width() <= tol);
    match at_neg {
        Some((x, step)) if x == b.neg => (x, step),
        _ => (b.neg, ctx.step(st, xn, b.neg)),
    }
}
