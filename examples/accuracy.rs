//! Accuracy against cost of the steady CPU engine: for a few spin and combined-slip cases,
//! the error of `steps` = 8 … 48 (4 panels × 6 lines) and of `--tol` 1e-4 … 1e-7 against a
//! reference converged by refinement (64 panels, 3072 steps; its own change from 32 panels,
//! 1536 steps is printed), the error estimate `err_est`, and the time per point on one core
//! (estimate included).
//!
//! `cargo run --release --example accuracy`

use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::{solve, Discretization, SteadyResult};
use std::time::Instant;

fn err(r: &SteadyResult, rf: &SteadyResult, a: f64) -> (f64, f64) {
    (
        (r.fx - rf.fx).abs().max((r.fy - rf.fy).abs()) / rf.fz,
        (r.mz_d - rf.mz_d).abs() / (rf.fz * a),
    )
}

fn main() {
    let cases = [
        (
            "rectangle (0.3, 0.05, 3)",
            Tire::default(),
            Slip::new(0.3, 0.05, 3.0),
        ),
        (
            "rectangle chi = 0 (0.3, 0.01, 10)",
            Tire {
                chi: 0.0,
                ..Tire::default()
            },
            Slip::new(0.3, 0.01, 10.0),
        ),
        (
            "ellipse pure spin 5",
            Tire {
                shape: Shape::Ellipse,
                ..Tire::default()
            },
            Slip::new(0.0, 0.0, 5.0),
        ),
        (
            "anisotropic ellipse (0.1, 0.1, 5)",
            Tire {
                shape: Shape::Ellipse,
                ky: 1.5e7,
                ..Tire::default()
            },
            Slip::new(0.1, 0.1, 5.0),
        ),
    ];
    println!("| case | discretization | error F / Fz | err_est / Fz | error M_z^D / (Fz a) | time per point |");
    println!("|---|---|---|---|---|---|");
    for (name, tire, slip) in &cases {
        let fine = |steps, panels| Discretization {
            steps,
            panels,
            ..Discretization::default()
        };
        let rf = solve(tire, slip, &fine(3072, 64)).unwrap();
        let rf2 = solve(tire, slip, &fine(1536, 32)).unwrap();
        let (c, _) = err(&rf2, &rf, tire.a);
        eprintln!(
            "{name}: reference changes by {c:.1e} Fz from (32 panels, 1536 steps) to (64, 3072)"
        );
        let mut discs: Vec<(String, Discretization)> = [8, 12, 16, 24, 48]
            .iter()
            .map(|&steps| {
                (
                    format!("{steps} steps"),
                    Discretization {
                        steps,
                        ..Discretization::default()
                    },
                )
            })
            .collect();
        for tol in [1e-4, 1e-5, 1e-6, 1e-7] {
            discs.push((
                format!("--tol {tol:e}"),
                Discretization {
                    tol: Some(tol),
                    ..Discretization::default()
                },
            ));
        }
        for (label, d) in &discs {
            let n = 20;
            let t0 = Instant::now();
            let mut r = solve(tire, slip, d).unwrap();
            for _ in 1..n {
                r = solve(tire, slip, d).unwrap();
            }
            let us = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
            let (ef, em) = err(&r, &rf, tire.a);
            let label = if d.tol.is_some() {
                format!("{label} ({} panels, {} steps)", r.panels, r.steps)
            } else {
                label.clone()
            };
            println!(
                "| {name} | {label} | {ef:.1e} | {:.1e} | {em:.1e} | {us:.0} µs |",
                r.err_est / r.fz
            );
        }
    }
}
