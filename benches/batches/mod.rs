//! The transient benchmark batches, one definition for `benches/transient.rs` and
//! `examples/gpu_workloads.rs` (included by both with `#[path]`).

use bristle::model::Tire;
use bristle::steady::Discretization;
use bristle::transient::general::{History, Span, Start, DEFAULT_PANELS};
use bristle::transient::Input;

/// The full-patch batch: 256 sine inputs of σx (amplitude 0.1, wavelengths 0.1–2 m), data
/// set (11.52) with χ = 0, 200 cells, 50 steps each.
pub(crate) struct FullPatchBatch {
    pub(crate) tire: Tire,
    pub(crate) inputs: Vec<Input>,
    pub(crate) cells: usize,
    pub(crate) steps: usize,
    /// The distance rolled, m: `steps` cells.
    pub(crate) dist: f64,
}

pub(crate) fn full_patch_batch() -> FullPatchBatch {
    let tire = Tire {
        chi: 0.0,
        ..Tire::default()
    };
    let (cells, steps) = (200, 50);
    let dist = steps as f64 * 2.0 * tire.a / cells as f64;
    let inputs = (0..256)
        .map(|i| Input::Sine {
            amplitude: 0.1,
            wavelength: 0.1 + 1.9 * i as f64 / 255.0,
            offset: 0.0,
        })
        .collect();
    FullPatchBatch {
        tire,
        inputs,
        cells,
        steps,
        dist,
    }
}

/// The general-transient batch: 1024 cases, σx = 0.03 a step, σy a sine (amplitude 0.05,
/// wavelengths 0.1–2 m), φ = 1 1/m a step, data set (11.52), the default grid of the general
/// model (`DEFAULT_PANELS` panels × 6 lines × 200 cells), 10 steps each, from the steady
/// state at the first input (every step measured is a step of a deformed, partly sliding
/// patch, not the cheap first steps of an undeformed one).
pub(crate) struct GeneralBatch {
    pub(crate) tire: Tire,
    pub(crate) disc: Discretization,
    pub(crate) cases: Vec<History>,
    pub(crate) steps: usize,
    /// The distance rolled (m: `steps` cells), the cells, the start.
    pub(crate) span: Span<'static>,
}

pub(crate) fn general_batch() -> GeneralBatch {
    let tire = Tire::default();
    let disc = Discretization {
        panels: DEFAULT_PANELS,
        ..Discretization::default()
    };
    let (cells, steps, n) = (200, 10, 1024);
    let dist = steps as f64 * 2.0 * tire.a / cells as f64;
    let cases = (0..n)
        .map(|i| History {
            sx: Some(Input::Step { sigma: 0.03 }),
            sy: Some(Input::Sine {
                amplitude: 0.05,
                wavelength: 0.1 + 1.9 * i as f64 / (n - 1) as f64,
                offset: 0.0,
            }),
            phi: Some(Input::Step { sigma: 1.0 }),
        })
        .collect();
    GeneralBatch {
        tire,
        disc,
        cases,
        steps,
        span: Span::new(dist, cells).from(Start::Steady),
    }
}
