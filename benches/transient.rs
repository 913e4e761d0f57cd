//! Criterion benchmark of the full-patch transient model: a batch of 256 sine cases
//! (wavelengths 0.1–2 m, amplitude 0.1, σx), data set (11.52) with χ = 0, 200 cells,
//! 50 steps each (one third of a patch length), on the CPU (rayon across cases) and on the
//! GPU engine (whatever adapter wgpu finds). Throughput in case-steps per second.
#![allow(missing_docs, reason = "criterion macros generate undocumented items")]

use bristle::model::Tire;
use bristle::transient::full_patch::full_patch;
use bristle::transient::Engine as _;
use bristle::transient::{Direction, Input};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rayon::prelude::*;

fn transient(c: &mut Criterion) {
    let tire = Tire {
        chi: 0.0,
        ..Tire::default()
    };
    let cells = 200;
    let steps = 50;
    let dist = steps as f64 * 2.0 * tire.a / cells as f64;
    let inputs: Vec<Input> = (0..256)
        .map(|i| Input::Sine {
            amplitude: 0.1,
            wavelength: 0.1 + 1.9 * i as f64 / 255.0,
            offset: 0.0,
        })
        .collect();
    let mut g = c.benchmark_group("full_patch_256_sine_cases");
    g.sample_size(10);
    g.throughput(Throughput::Elements((inputs.len() * steps) as u64));
    g.bench_function("cpu_all_threads", |b| {
        b.iter(|| {
            inputs
                .par_iter()
                .map(|i| full_patch(&tire, Direction::X, i, dist, cells).unwrap())
                .collect::<Vec<_>>()
        })
    });
    match bristle::gpu::transient::open(true) {
        Ok(mut k) => {
            g.bench_function("gpu", |b| {
                b.iter(|| {
                    k.full_patch_batch(&tire, Direction::X, &inputs, dist, cells)
                        .unwrap()
                })
            });
        }
        Err(e) => eprintln!("no GPU adapter, GPU transient batch not measured: {e}"),
    }
    g.finish();
}

criterion_group!(benches, transient);
criterion_main!(benches);
