//! Sine inputs over a range of wavelengths: gain and phase of the force's first harmonic,
//! the nonlinear counterpart of the linear model's (11.138).

use super::{general, Direction, Engine, Input, Model, Trace};
use crate::analytic::{linear_stiffness, transient_sine_gain};
use crate::error::Result;
use crate::model::Tire;
use crate::steady::Discretization;

/// One row of a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Wavelength L of the input σ = offset + σ0 sin(2π s/L), m.
    pub wavelength: f64,
    /// Amplitude of the force's first harmonic divided by σ0, N (per unit slip).
    pub gain: f64,
    /// Phase lag ψ of the force behind the input, rad: F1 = −gain σ0 sin(2πs/L − ψ).
    pub phase: f64,
    /// The linear model's gain C_σ/√(1 + (2π s_i/L)²) (11.138), N.
    pub gain_linear: f64,
    /// The linear model's phase lag atan(2π s_i/L) (11.138), rad.
    pub phase_linear: f64,
}

/// The sine input of a sweep: σ = offset + amplitude·sin(2π s/L) in one direction, with
/// the spin `phi` (1/m) held (the general transient only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// The direction.
    pub dir: Direction,
    /// The amplitude σ0.
    pub amplitude: f64,
    /// The mean value.
    pub offset: f64,
    /// The spin of the general transient, 1/m.
    pub phi: Option<f64>,
}

impl Sine {
    /// The input of this sine at the wavelength `wavelength` (m).
    pub fn at(&self, wavelength: f64) -> Input {
        Input::Sine {
            amplitude: self.amplitude,
            wavelength,
            offset: self.offset,
        }
    }
}

/// A sweep: the sine at each of the wavelengths (m), on `cells` cells along 2a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep<'a> {
    /// The sine of every case.
    pub sine: Sine,
    /// The wavelengths L, m.
    pub wavelengths: &'a [f64],
    /// Cells along 2a.
    pub cells: usize,
}

/// Least-squares fit F ≈ a sin θ + b cos θ + c over the samples with s ≥ `from`;
/// returns (gain, phase) as in [`Harmonic`].
pub fn first_harmonic(
    tr: &Trace,
    i: usize,
    wavelength: f64,
    amplitude: f64,
    from: f64,
) -> (f64, f64) {
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (s, f) in tr.s.iter().zip(&tr.f) {
        if *s < from {
            continue;
        }
        let th = 2.0 * std::f64::consts::PI * s / wavelength;
        let v = [th.sin(), th.cos(), 1.0];
        for p in 0..3 {
            for q in 0..3 {
                m[p][q] += v[p] * v[q];
            }
            r[p] += v[p] * f[i];
        }
    }
    let x = solve3(m, r);
    (x[0].hypot(x[1]) / amplitude.abs(), x[1].atan2(-x[0]))
}

fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> [f64; 3] {
    for c in 0..3 {
        let p = (c..3)
            .max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))
            .unwrap_or(c);
        m.swap(c, p);
        r.swap(c, p);
        let d = m[c][c];
        if d == 0.0 {
            return [0.0; 3];
        }
        for k in c + 1..3 {
            let f = m[k][c] / d;
            let row = m[c];
            for (mk, mc) in m[k].iter_mut().zip(row).skip(c) {
                *mk -= f * mc;
            }
            r[k] -= f * r[c];
        }
    }
    let mut x = [0.0; 3];
    for c in (0..3).rev() {
        let mut v = r[c];
        for q in c + 1..3 {
            v -= m[c][q] * x[q];
        }
        x[c] = v / m[c][c];
    }
    x
}

/// Distance to run for a wavelength: the transient of the slowest relaxation (10 s_i, at
/// least two patch lengths) rounded up to whole periods, then `periods` periods measured.
pub fn sweep_distance(tire: &Tire, wavelength: f64, periods: usize) -> (f64, f64) {
    let c = linear_stiffness(tire);
    let si = (c.c_sigma_x / tire.wx).max(c.c_sigma_y / tire.wy);
    let settle = (10.0 * si).max(4.0 * tire.a);
    let from = (settle / wavelength).ceil() * wavelength;
    (from + periods as f64 * wavelength, from)
}

/// The longest of the wavelengths' run distances ([`sweep_distance`], 4 periods), m: the
/// distance a batch runs every case of a sweep to.
pub fn longest_distance(tire: &Tire, wavelengths: &[f64]) -> f64 {
    wavelengths
        .iter()
        .map(|&wl| sweep_distance(tire, wl, 4).0)
        .fold(0.0, f64::max)
}

/// Runs `model` for each wavelength of `sweep` (in parallel on the CPU) and returns the
/// harmonics.
pub fn sweep_cpu(
    tire: &Tire,
    disc: &Discretization,
    model: Model,
    sweep: Sweep<'_>,
) -> Result<Vec<Harmonic>> {
    use rayon::prelude::*;
    let Sweep { sine, cells, .. } = sweep;
    let h = 2.0 * tire.a / cells as f64;
    sweep
        .wavelengths
        .par_iter()
        .map(|&wl| {
            let (dist, from) = sweep_distance(tire, wl, 4);
            let grid = super::Grid {
                distance: dist,
                h,
                cells,
            };
            let tr = super::run(model, tire, disc, sine.dir, &sine.at(wl), grid)?;
            Ok(harmonic_row(tire, sine.dir, &tr, wl, sine.amplitude, from))
        })
        .collect()
}

/// The sweep row for a finished trace.
pub fn harmonic_row(
    tire: &Tire,
    dir: Direction,
    tr: &Trace,
    wl: f64,
    amplitude: f64,
    from: f64,
) -> Harmonic {
    let i = dir.index();
    let (gain, phase) = first_harmonic(tr, i, wl, amplitude, from);
    let c = linear_stiffness(tire);
    let (cs, w) = match dir {
        Direction::X => (c.c_sigma_x, tire.wx),
        Direction::Y => (c.c_sigma_y, tire.wy),
    };
    let (gl, pl) = transient_sine_gain(cs, cs / w, 1.0, wl);
    Harmonic {
        wavelength: wl,
        gain,
        phase,
        gain_linear: gl,
        phase_linear: pl,
    }
}

/// A sweep of the full-patch model or of the general transient (with the spin `phi`, 1/m,
/// held) as one batch of a transient [`Engine`] (on the GPU, one workgroup per wavelength),
/// every case run to the longest wavelength's distance; the fit window of each case is its
/// own. The general transient runs on [`general::lines_for`] `disc`.
pub fn sweep_batch(
    engine: &mut dyn Engine,
    tire: &Tire,
    disc: &Discretization,
    model: Model,
    sweep: Sweep<'_>,
) -> Result<Vec<Harmonic>> {
    let Sweep {
        sine,
        wavelengths,
        cells,
    } = sweep;
    let (dir, phi) = (sine.dir, sine.phi);
    let dist = longest_distance(tire, wavelengths);
    let inputs: Vec<Input> = wavelengths.iter().map(|&wl| sine.at(wl)).collect();
    let traces = match model {
        Model::FullPatch if phi.is_none() => engine.full_patch_batch(tire, dir, &inputs, dist, cells)?,
        Model::General => {
            let hists: Vec<general::History> = inputs
                .iter()
                .map(|i| general::History::along(dir, i.clone(), phi))
                .collect();
            engine
                .general_batch(
                    tire,
                    &general::lines_for(disc),
                    &hists,
                    general::Span::new(dist, cells),
                )?
                .into_iter()
                .map(|g| general::to_trace(tire, g))
                .collect()
        }
        _ => {
            return Err(crate::error::Error::Request(format!(
                "a batch sweep runs the full-patch model (without spin) or the general transient, not {}",
                model.name()
            )))
        }
    };
    Ok(wavelengths
        .iter()
        .zip(&traces)
        .map(|(&wl, tr)| {
            let (_, from) = sweep_distance(tire, wl, 4);
            harmonic_row(tire, dir, tr, wl, sine.amplitude, from)
        })
        .collect())
}
