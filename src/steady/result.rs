//! The steady answer for one slip point and its one row schema: [`STEADY_COLUMNS`] names
//! the columns (with units and nullability) and [`SteadyResult::row`] gives their values, in
//! that order, for every output that writes steady rows — the surface CSV and Parquet,
//! `solve --format json`, TYDEX's and the Python dicts.

use crate::error::{Error, Result};
use crate::number::num;
use crate::schema::Column;
use crate::slip::Slip;

/// The trail is reported where |F_y| ≥ this fraction of F_z.
pub const TRAIL_MIN_FY: f64 = 1e-5;

/// The steady-state answer for one slip point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SteadyResult {
    /// Longitudinal force F_x (11.72), N.
    pub fx: f64,
    /// Lateral force F_y (11.72), N.
    pub fy: f64,
    /// Vertical moment about the patch centre M_z^D (11.74), N·m.
    pub mz_d: f64,
    /// Vertical moment about O, M_z (11.75), N·m.
    pub mz: f64,
    /// Vertical load F_z, N.
    pub fz: f64,
    /// F_x / F_z (11.73).
    pub fx_n: f64,
    /// F_y / F_z (11.73).
    pub fy_n: f64,
    /// Pneumatic trail t_c = −M_z^D / F_y (11.103), m; `None` where |F_y| < 1e−5 F_z, where
    /// F_y is at the level of the discretization error and the ratio means nothing.
    pub trail: Option<f64>,
    /// Fraction of the patch area in adhesion, in [0, 1].
    pub adhesion_fraction: f64,
    /// Whether the error estimate was made ([`Discretization::estimate`]); where not, the
    /// four `err_*` fields are 0 and the outputs leave them empty.
    pub estimated: bool,
    /// Estimated discretization error of the forces, N: an estimate of
    /// max(|ΔF_x|, |ΔF_y|) against the converged solution of the same model, the sum of
    /// [`err_steps`](Self::err_steps) and [`err_lines`](Self::err_lines) (per component).
    pub err_est: f64,
    /// Estimated discretization error of M_z^D (and so of M_z), N·m.
    pub err_est_mz: f64,
    /// The sliding march's part of the force error estimate, N: the same lines marched with
    /// half the steps; the difference over 3 (the march is third order, ≥ 2 near edges).
    pub err_steps: f64,
    /// The quadrature's part across the lines, N: the march companion's half steps on half
    /// the uniform panels (the splits kept), against the march companion; the difference
    /// over 3.
    pub err_lines: f64,
    /// Uniform panels across the width used for this point (after `--tol` refinement).
    pub panels: usize,
    /// Sliding steps per line length used for this point (after `--tol` refinement).
    pub steps: usize,
    /// Number of line solves used (including those of the jump search).
    pub lines: usize,
    /// Number of jump points at which the y-integral was split.
    pub splits: usize,
}

impl SteadyResult {
    /// An error naming the slip point if any force, moment or fraction is not finite (a bug:
    /// inputs are range-checked so that this cannot happen).
    pub fn check_finite(&self, slip: &Slip) -> Result<()> {
        let ok = [self.fx, self.fy, self.mz_d, self.mz, self.adhesion_fraction]
            .iter()
            .all(|v| v.is_finite())
            && self.trail.is_none_or(f64::is_finite);
        if ok {
            Ok(())
        } else {
            Err(Error::NonFinite(format!(
                "(sx, sy, phi) = ({}, {}, {})",
                num(slip.sx),
                num(slip.sy),
                num(slip.phi)
            )))
        }
    }
}

/// The columns of a steady row, in their order: the slip, the forces and moments, the
/// trail, the adhesion fraction and the error estimate (the surface CSV's first 14 columns).
pub const STEADY_COLUMNS: [Column; 14] = [
    Column::new("sx", "1", "longitudinal theoretical slip σx (11.23)"),
    Column::new("sy", "1", "lateral theoretical slip σy (11.23)"),
    Column::new("phi", "1/m", "spin slip φ (11.23)"),
    Column::new("fx", "N", "longitudinal force F_x (11.72)"),
    Column::new("fy", "N", "lateral force F_y (11.72)"),
    Column::new(
        "mz_d",
        "N·m",
        "vertical moment about the patch centre M_z^D (11.74)",
    ),
    Column::new("mz", "N·m", "vertical moment about O, M_z (11.75)"),
    Column::new("fz", "N", "vertical load F_z"),
    Column::new("fx_n", "1", "F_x / F_z (11.73)"),
    Column::new("fy_n", "1", "F_y / F_z (11.73)"),
    Column::nullable(
        "trail",
        "m",
        "pneumatic trail −M_z^D / F_y (11.103); empty where |F_y| < 1e-5·F_z",
    ),
    Column::new(
        "adhesion_fraction",
        "1",
        "fraction of the patch area in adhesion",
    ),
    Column::nullable(
        "err_est",
        "N",
        "estimated discretization error of F_x, F_y; empty without the estimate",
    ),
    Column::nullable(
        "err_est_mz",
        "N·m",
        "estimated discretization error of M_z^D; empty without the estimate",
    ),
];

impl SteadyResult {
    /// The values of the steady row of this result at `slip`, in the order of
    /// [`STEADY_COLUMNS`]; `None` where the column is empty (the trail without a lateral
    /// force, the estimates where none was made).
    pub fn row(&self, slip: &Slip) -> [Option<f64>; 14] {
        let est = |v: f64| self.estimated.then_some(v);
        [
            Some(slip.sx),
            Some(slip.sy),
            Some(slip.phi),
            Some(self.fx),
            Some(self.fy),
            Some(self.mz_d),
            Some(self.mz),
            Some(self.fz),
            Some(self.fx_n),
            Some(self.fy_n),
            self.trail,
            Some(self.adhesion_fraction),
            est(self.err_est),
            est(self.err_est_mz),
        ]
    }
}
