#![allow(missing_docs, reason = "criterion macros generate undocumented items")]
//! Criterion benchmarks of the steady-state CPU engine: one slip point, single thread,
//! at the default discretization. Results and the machine go to BENCHMARKS.md.

use bristle::engine::{CpuSolver, GpuSolver, Solver};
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
            ell.clone(),
            Slip::new(0.0, -0.02, 3.0),
        ),
        (
            "ellipse_pure_spin_3.33",
            ell.clone(),
            Slip::new(0.0, 0.0, 3.33),
        ),
        ("ellipse_pure_spin_5", ell, Slip::new(0.0, 0.0, 5.0)),
        (
            "rect_combined_spin_(0.3,0.05,3)",
            Tire::default(),
            Slip::new(0.3, 0.05, 3.0),
        ),
        (
            "rect_chi0_(0.3,0.01,10)",
            Tire {
                chi: 0.0,
                ..Tire::default()
            },
            Slip::new(0.3, 0.01, 10.0),
        ),
        (
            "ellipse_aniso_(0.1,0.1,5)",
            Tire {
                shape: Shape::Ellipse,
                ky: 1.5e7,
                ..Tire::default()
            },
            Slip::new(0.1, 0.1, 5.0),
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

/// The book's rectangle with φ = 0.21 1/m on a 100 × 100 grid of σx, σy ∈ [−0.3, 0.3]:
/// batch throughput of the CPU engine (all threads) and of the GPU engine on whatever
/// adapter wgpu finds (a software one included), with the GPU time split into upload,
/// dispatch and readback printed once.
fn batch(c: &mut Criterion) {
    let tire = Tire::default();
    let disc = Discretization::default();
    let n = 100;
    let slips: Vec<Slip> = (0..n * n)
        .map(|k| {
            let (i, j) = (k / n, k % n);
            let v = |i: usize| -0.3 + 0.6 * i as f64 / (n - 1) as f64;
            Slip::new(v(i), v(j), 0.21)
        })
        .collect();
    let mut g = c.benchmark_group("batch_10k_rect_phi0.21");
    g.sample_size(10);
    g.throughput(criterion::Throughput::Elements(slips.len() as u64));
    let mut cpu = CpuSolver;
    g.bench_function(format!("cpu_{}_threads", rayon_threads()), |b| {
        b.iter(|| cpu.solve_batch(&tire, &disc, black_box(&slips)).unwrap())
    });
    let quick = Discretization {
        estimate: false,
        ..disc
    };
    g.bench_function(
        format!("cpu_{}_threads_no_estimate", rayon_threads()),
        |b| b.iter(|| cpu.solve_batch(&tire, &quick, black_box(&slips)).unwrap()),
    );
    match GpuSolver::new(true) {
        Ok(mut gpu) => {
            let name = gpu.device();
            gpu.solve_batch(&tire, &disc, &slips).unwrap();
            let t = gpu.timings();
            eprintln!(
                "GPU {name}: upload {:.3} ms, dispatch {:.3} ms (kernels {}), readback {:.3} ms \
                 for {} points",
                t.upload * 1e3,
                t.dispatch * 1e3,
                t.kernel
                    .map_or("not timed: no timestamps".into(), |k| format!(
                        "{:.3} ms",
                        k * 1e3
                    )),
                t.readback * 1e3,
                slips.len()
            );
            g.bench_function("gpu", |b| {
                b.iter(|| gpu.solve_batch(&tire, &disc, black_box(&slips)).unwrap())
            });
            g.bench_function("gpu_no_estimate", |b| {
                b.iter(|| gpu.solve_batch(&tire, &quick, black_box(&slips)).unwrap())
            });
        }
        Err(e) => eprintln!("no GPU adapter, GPU batch not measured: {e}"),
    }
    g.finish();
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

criterion_group!(benches, steady_cpu, batch);
criterion_main!(benches);
