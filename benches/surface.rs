//! Criterion benchmark of the action-surface driver: a 256 × 256 grid of σx, σy ∈ [−0.3, 0.3]
//! at φ = 0 and φ = 0.5 1/m (the data set (11.52)), CSV rows formatted into a sink, on the CPU
//! engine with 1 thread and with all threads, and on the GPU engine (whatever adapter wgpu
//! finds). Results and the machine go to BENCHMARKS.md.
#![allow(missing_docs, reason = "criterion macros generate undocumented items")]

use bristle::engine::{CpuSolver, GpuSolver, Solver};
use bristle::model::Tire;
use bristle::steady::Discretization;
use bristle::surface::{format_rows, Grid, Range, Request, XAxis, YAxis, ZAxis};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::io::Write;

fn grid(phi: f64) -> Grid {
    let r = Range {
        from: -0.3,
        to: 0.3,
        n: 256,
    };
    Grid {
        x: XAxis::Sigma(r),
        y: YAxis::Sigma(r),
        z: ZAxis::Phi(Range::single(phi)),
        fz: None,
    }
}

fn drive(solver: &mut dyn Solver, g: &Grid) {
    let tire = Tire::default();
    let disc = Discretization::default();
    let mut sink = std::io::sink();
    Request::new(*g, disc, 65536)
        .run(
            &tire,
            solver,
            &std::sync::atomic::AtomicBool::new(false),
            |c| {
                sink.write_all(&format_rows(c.pts, c.res)).unwrap();
                Ok(())
            },
            |_| {},
        )
        .unwrap();
}

fn surface(c: &mut Criterion) {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut gpu = GpuSolver::new(true).ok();
    for phi in [0.0, 0.5] {
        let g = grid(phi);
        let mut group = c.benchmark_group(format!("surface_256x256_phi{phi}"));
        group.sample_size(10);
        group.throughput(Throughput::Elements(g.len() as u64));
        group.bench_function("cpu_1_thread", |b| {
            b.iter(|| one.install(|| drive(&mut CpuSolver, &g)))
        });
        group.bench_function(format!("cpu_{all}_threads"), |b| {
            b.iter(|| drive(&mut CpuSolver, &g))
        });
        if let Some(gs) = gpu.as_mut() {
            eprintln!("GPU: {}", gs.device());
            group.bench_function("gpu", |b| b.iter(|| drive(gs, &g)));
        }
        group.finish();
    }
}

/// The output alone: the 256 × 256 points at φ = 0 solved once, then written as CSV rows
/// (formatted in parallel, as the CLI does) and as one Parquet row group (Snappy), each into
/// memory; rows per second of each format beside the solver's.
fn output(c: &mut Criterion) {
    let g = grid(0.0);
    let tire = Tire::default();
    let disc = Discretization::default();
    let mut pts = Vec::new();
    let mut res = Vec::new();
    Request::new(g, disc, 65536)
        .run(
            &tire,
            &mut CpuSolver,
            &std::sync::atomic::AtomicBool::new(false),
            |c| {
                pts.extend_from_slice(c.pts);
                res.extend_from_slice(c.res);
                Ok(())
            },
            |_| {},
        )
        .unwrap();
    let mut group = c.benchmark_group("surface_output_256x256_phi0");
    group.sample_size(10);
    group.throughput(Throughput::Elements(pts.len() as u64));
    group.bench_function("csv", |b| {
        b.iter(|| {
            let mut sink = Vec::with_capacity(pts.len() * 200);
            sink.write_all(&format_rows(&pts, &res)).unwrap();
            sink.len()
        })
    });
    let columns = g.columns();
    group.bench_function("parquet", |b| {
        b.iter(|| {
            let mut sink: Vec<u8> = Vec::with_capacity(pts.len() * 60);
            let mut pq = bristle::io::columnar::SurfaceParquet::new(&mut sink, &columns).unwrap();
            pq.write_chunk(&pts, &res).unwrap();
            pq.finish(&[]).unwrap();
            sink.len()
        })
    });
    group.finish();
}

criterion_group!(benches, surface, output);
criterion_main!(benches);
