//! The general transient step by step (`GeneralState`): the same bits as the whole run when
//! stepped a cell at a time, the same continuation after a clone, the documented rule for
//! steps that are not whole cells (and its convergence), bad input refused by name.

mod common;

use bristle::model::Tire;
use bristle::steady::Discretization;
use bristle::transient::general::{self, drive, general, GeneralState, History, Span, Start};
use bristle::transient::Input;
use common::Rng;

fn lines() -> Discretization {
    general::lines_for(&Discretization::default())
}

fn sine(amplitude: f64, wavelength: f64, offset: f64) -> Option<Input> {
    Some(Input::Sine {
        amplitude,
        wavelength,
        offset,
    })
}

fn step(v: f64) -> Option<Input> {
    Some(Input::Step { sigma: v })
}

/// A row's outputs after its input (ρ, F, M_z^D, M_z, adhesion, iterations): a run's row has
/// the history's value at s where the state has the cell's input (its midpoint's).
fn outputs(row: [f64; 11]) -> [f64; 8] {
    row[3..].try_into().unwrap()
}

/// Five histories (a lateral step; a longitudinal sine with spin; an ABS-like braking table;
/// combined slip with spin from the steady state; the falling-friction rectangle's step)
/// stepped one cell at a time with the history's midpoint inputs: every output the same
/// bits as the whole run (`--history`).
#[test]
fn stepping_a_history_cell_by_cell_is_the_same_bits_as_the_run() {
    let falling = common::falling_rect();
    let abs = Input::Table {
        s: vec![0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06],
        sigma: vec![0.0, 0.12, 0.03, 0.15, 0.02, 0.13, 0.05],
    };
    let cases: Vec<(Tire, History, Start, f64)> = vec![
        (
            Tire::default(),
            History {
                sy: step(-0.15),
                ..History::default()
            },
            Start::Undeformed,
            0.05,
        ),
        (
            Tire::default(),
            History {
                sx: sine(0.1, 0.04, 0.0),
                phi: step(2.0),
                ..History::default()
            },
            Start::Undeformed,
            0.06,
        ),
        (
            Tire::default(),
            History {
                sx: Some(abs),
                ..History::default()
            },
            Start::Undeformed,
            0.06,
        ),
        (
            common::ellipse(),
            History {
                sx: step(0.05),
                sy: sine(0.05, 0.05, -0.02),
                phi: step(-3.0),
            },
            Start::Steady,
            0.05,
        ),
        (
            falling,
            History {
                sx: step(0.03),
                sy: step(-0.12),
                ..History::default()
            },
            Start::Undeformed,
            0.04,
        ),
    ];
    for (i, (tire, hist, start, distance)) in cases.iter().enumerate() {
        let disc = lines();
        let cells = 200;
        let tr = general(tire, &disc, hist, Span::new(*distance, cells).from(*start)).unwrap();
        let mut st = GeneralState::new(tire, &disc, cells, *start, hist.at(0.0)).unwrap();
        let h = st.cell();
        assert_eq!(
            outputs(st.output().row()),
            outputs(tr.row(0)),
            "case {i}: s = 0"
        );
        let mids = drive(hist, *distance, h);
        for (k, mid) in mids.iter().enumerate().skip(1) {
            // Every other cell through `step` (its remainder logic), the rest directly.
            let o = if k % 2 == 0 {
                st.step(h, *mid).unwrap()
            } else {
                st.advance_cell(*mid)
            };
            assert_eq!(st.cells_advanced(), k, "case {i}");
            assert_eq!(outputs(o.row()), outputs(tr.row(k)), "case {i}: cell {k}");
            assert_eq!(o.s, tr.s[k], "case {i}: cell {k}");
        }
        assert_eq!(mids.len(), tr.s.len());
    }
}

/// A clone is a saved state: continued with the same inputs it gives the same bits as the
/// original, and assigned back after the original went elsewhere it restores the run.
#[test]
fn a_cloned_state_continues_with_the_same_bits() {
    let tire = Tire::default();
    let disc = lines();
    let mut st = GeneralState::new(&tire, &disc, 120, Start::Undeformed, [0.0; 3]).unwrap();
    let h = st.cell();
    for k in 0..40 {
        st.step(h, [0.1, -0.05 * (k as f64 * 0.2).sin(), 1.0])
            .unwrap();
    }
    let saved = st.clone();
    let inputs: Vec<[f64; 3]> = (0..40)
        .map(|k| [0.12, 0.03 * k as f64 / 40.0, 1.5])
        .collect();
    let first: Vec<[f64; 8]> = inputs
        .iter()
        .map(|&v| outputs(st.step(h * 1.5, v).unwrap().row()))
        .collect();
    // The original goes elsewhere; the restored state gives the first continuation again.
    for _ in 0..10 {
        st.step(h, [-0.2, 0.2, 0.0]).unwrap();
    }
    st = saved.clone();
    let again: Vec<[f64; 8]> = inputs
        .iter()
        .map(|&v| outputs(st.step(h * 1.5, v).unwrap().row()))
        .collect();
    assert_eq!(first, again);
    assert_eq!(st.field(), {
        let mut other = saved;
        for &v in &inputs {
            other.step(h * 1.5, v).unwrap();
        }
        other.field()
    });
}

/// Steps that are not whole cells: the grid point plus the carried remainder is the distance
/// given (the remainder in [0, h)); with a constant input any split of the distance gives
/// the bits of cell-by-cell stepping; a simulator's held input converges to the history's
/// as its steps shrink (first order in the step, as a zero-order hold is).
#[test]
fn steps_that_are_not_whole_cells() {
    let tire = Tire::default();
    let disc = lines();
    let cells = 100;
    let input = [0.08, -0.06, 1.0];
    let mut whole = GeneralState::new(&tire, &disc, cells, Start::Undeformed, input).unwrap();
    let mut split = whole.clone();
    let h = whole.cell();
    let mut rng = Rng(0x57E9_0000_0029);
    let mut given = 0.0;
    for _ in 0..60 {
        let ds = h * rng.range(0.05, 3.5);
        given += ds;
        let o = split.step(ds, input).unwrap();
        assert!((0.0..h).contains(&o.lag), "lag {} of h {h}", o.lag);
        assert!(
            (o.s + o.lag - given).abs() < 1e-12,
            "{} + {} vs {given}",
            o.s,
            o.lag
        );
        assert_eq!(o.s, split.cells_advanced() as f64 * h);
        while whole.cells_advanced() < split.cells_advanced() {
            whole.advance_cell(input);
        }
        assert_eq!(outputs(o.row()), outputs(whole.output().row()));
    }
    // A sine through a simulator's steps of ds, the input held at each step's start, against
    // the history's run (its inputs at the cells' midpoints) at the common grid points.
    let hist = History {
        sy: sine(0.12, 0.08, 0.0),
        ..History::default()
    };
    let distance = 0.08;
    let tr = general(&tire, &disc, &hist, Span::new(distance, cells)).unwrap();
    let mut errs = Vec::new();
    for per_cell in [8.0, 4.0, 2.0, 1.0] {
        let ds = per_cell * h;
        let mut st =
            GeneralState::new(&tire, &disc, cells, Start::Undeformed, hist.at(0.0)).unwrap();
        let mut err: f64 = 0.0;
        let mut s = 0.0;
        while s + ds <= distance + 1e-12 {
            let o = st.step(ds, hist.at(s)).unwrap();
            s += ds;
            let k = st.cells_advanced();
            err = err.max((o.f[1] - tr.f[k][1]).abs());
        }
        errs.push(err / tire.fz());
    }
    eprintln!("held-input error / Fz at ds = 8, 4, 2, 1 cells: {errs:?}");
    for w in errs.windows(2) {
        assert!(w[1] < w[0] / 1.6, "not converging with the step: {errs:?}");
    }
}

/// Bad input is refused naming the field: a step that is not a distance > 0, a slip that is
/// not finite or out of range, a grid the run refuses.
#[test]
fn bad_steps_are_refused_by_name() {
    let tire = Tire::default();
    let disc = lines();
    let mut st = GeneralState::new(&tire, &disc, 100, Start::Undeformed, [0.0; 3]).unwrap();
    for ds in [0.0, -1e-3, f64::NAN, f64::INFINITY, 1e9] {
        let m = st.step(ds, [0.1, 0.0, 0.0]).unwrap_err().to_string();
        assert!(m.contains("ds (m)"), "{ds}: {m}");
    }
    for (v, name) in [
        ([f64::NAN, 0.0, 0.0], "sx"),
        ([0.0, 2e6, 0.0], "sy"),
        ([0.0, 0.0, f64::INFINITY], "phi"),
        ([0.0, 0.0, 1e6], "phi"),
    ] {
        let m = st.step(1e-3, v).unwrap_err().to_string();
        assert!(m.contains(name), "{v:?}: {m}");
    }
    assert_eq!(st.cells_advanced(), 0, "a refused step does not advance");
    let m = GeneralState::new(&tire, &disc, 3, Start::Undeformed, [0.0; 3])
        .unwrap_err()
        .to_string();
    assert!(m.contains("cells"), "{m}");
    let m = GeneralState::new(&tire, &disc, 100, Start::Undeformed, [f64::NAN, 0.0, 0.0])
        .unwrap_err()
        .to_string();
    assert!(m.contains("sx"), "{m}");
}

/// A batch of 1000 tires stepped together on the CPU threads gives, tire by tire, the bits
/// of 1000 single runs (random inputs and steps, a coarse grid to keep it short); a bad
/// input of one tire is refused naming it, and no tire moves.
#[test]
fn a_batch_of_a_thousand_tires_is_a_thousand_single_runs() {
    use bristle::transient::general::GeneralBatch;
    let tire = Tire::default();
    let disc = Discretization {
        panels: 2,
        nodes: 3,
        ..Discretization::default()
    };
    let cells = 16;
    let n = 1000;
    let mut rng = Rng(0xBA7C_0000_0029);
    let first: Vec<[f64; 3]> = (0..n)
        .map(|_| {
            [
                rng.range(-0.2, 0.2),
                rng.range(-0.2, 0.2),
                rng.range(-3.0, 3.0),
            ]
        })
        .collect();
    let singles: Vec<GeneralState> = first
        .iter()
        .map(|&f| GeneralState::new(&tire, &disc, cells, Start::Undeformed, f).unwrap())
        .collect();
    let mut batch = GeneralBatch::new(singles.clone());
    let mut singles = singles;
    let h = singles[0].cell();
    for _ in 0..12 {
        let ds: Vec<f64> = (0..n).map(|_| h * rng.range(0.3, 2.5)).collect();
        let slips: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                [
                    rng.range(-0.3, 0.3),
                    rng.range(-0.3, 0.3),
                    rng.range(-4.0, 4.0),
                ]
            })
            .collect();
        let got = batch.step(&ds, &slips).unwrap();
        for i in 0..n {
            let o = singles[i].step(ds[i], slips[i]).unwrap();
            assert_eq!(outputs(got[i].row()), outputs(o.row()), "tire {i}");
            assert_eq!((got[i].s, got[i].lag), (o.s, o.lag), "tire {i}");
        }
    }
    let before: Vec<usize> = batch.states().iter().map(|s| s.cells_advanced()).collect();
    let mut slips = vec![[0.1, 0.0, 0.0]; n];
    slips[617][1] = f64::NAN;
    let m = batch.step(&vec![h; n], &slips).unwrap_err().to_string();
    assert!(m.contains("tire 617") && m.contains("sy"), "{m}");
    let m = batch.step(&[h], &slips).unwrap_err().to_string();
    assert!(m.contains("1000 distances"), "{m}");
    let after: Vec<usize> = batch.states().iter().map(|s| s.cells_advanced()).collect();
    assert_eq!(before, after, "a refused batch step moves no tire");
}

/// A state saved as bytes and restored from them (the same tire, lines and cells) goes on
/// with the same bits; bytes of another grid, another format or a damaged copy are refused.
#[test]
fn a_state_saved_as_bytes_is_restored() {
    let tire = Tire::default();
    let disc = lines();
    let mut st = GeneralState::new(&tire, &disc, 80, Start::Steady, [0.1, -0.05, 1.0]).unwrap();
    let h = st.cell();
    for k in 0..30 {
        st.step(h * 1.3, [0.12, -0.1 + 0.005 * k as f64, 2.0])
            .unwrap();
    }
    let bytes = st.state_bytes();
    let mut back = GeneralState::restore(&tire, &disc, 80, &bytes).unwrap();
    assert_eq!(outputs(back.output().row()), outputs(st.output().row()));
    assert_eq!(
        (back.output().s, back.output().lag),
        (st.output().s, st.output().lag)
    );
    for k in 0..30 {
        let v = [0.05, 0.1 - 0.003 * k as f64, -1.0];
        assert_eq!(
            outputs(back.step(h * 0.7, v).unwrap().row()),
            outputs(st.step(h * 0.7, v).unwrap().row())
        );
    }
    assert_eq!(back.field(), st.field());
    let refused = |b: &[u8], cells: usize, needle: &str| {
        let m = GeneralState::restore(&tire, &disc, cells, b)
            .unwrap_err()
            .to_string();
        assert!(m.contains(needle), "{m}");
    };
    refused(&bytes, 81, "another patch");
    refused(&bytes[..bytes.len() - 3], 80, "damaged");
    refused(b"not a state", 80, "format");
    let mut nan = bytes.clone();
    let at = bytes.len() - 8 * 5;
    nan[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    refused(&nan, 80, "not finite");
}
