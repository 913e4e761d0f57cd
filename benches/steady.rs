#![allow(missing_docs, reason = "criterion macros generate undocumented items")]
//! Criterion benchmarks of the steady-state CPU engine: one slip point, single thread,
//! at the default discretization. Results and the machine go to BENCHMARKS.md.

use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::{solve_unchecked, Discretization};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn cases() -> Vec<(&'static str, Tire, Slip)> {
    let rect = Tire::default();
    let ell = Tire {
        shape: Shape::Ellipse,
        ..Tire::default()
    };
    vec![
        (
            "rect_phi0_(0.05,-0.05,0)",
            rect.clone(),
            Slip::new(0.05, -0.05, 0.0),
        ),
        (
            "ellipse_phi0_(0.05,-0.15,0)",
            ell.clone(),
            Slip::new(0.05, -0.15, 0.0),
        ),
        (
            "rect_spin_(0,-0.185,0.21)",
            rect,
            Slip::new(0.0, -0.185, 0.21),
        ),
        (
            "ellipse_spin_(0,-0.02,3.0)",
            ell,
            Slip::new(0.0, -0.02, 3.0),
        ),
    ]
}

fn steady_cpu(c: &mut Criterion) {
    let disc = Discretization::default();
    let mut g = c.benchmark_group("steady_cpu_one_point");
    for (name, tire, slip) in cases() {
        g.bench_function(name, |b| {
            b.iter(|| solve_unchecked(black_box(&tire), black_box(&slip), &disc))
        });
    }
    g.finish();
}

criterion_group!(benches, steady_cpu);
criterion_main!(benches);
