//! Criterion benchmark of the full-patch transient model: a batch of 256 sine cases
//! (wavelengths 0.1–2 m, amplitude 0.1, σx), data set (11.52) with χ = 0, 200 cells,
//! 50 steps each (one third of a patch length), on the CPU (rayon across cases) and on the
//! GPU engine (whatever adapter wgpu finds). Throughput in case-steps per second.
//!
//! And the general transient (the whole patch with spin, `transient::general`): a batch of
//! 16 cases, σy a sine (amplitude 0.05, wavelengths 0.1–2 m) with a spin step φ = 1 1/m and
//! σx = 0.03, data set (11.52), 48 lines × 200 cells, 40 steps each, on the CPU with one
//! thread and with all (rayon across cases).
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
    match bristle::gpu::transient::open(true, bristle::gpu::steady::Precision::F32) {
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

fn general(c: &mut Criterion) {
    use bristle::steady::Discretization;
    use bristle::transient::general::{general, History, Start, DEFAULT_PANELS};
    let tire = Tire::default();
    let disc = Discretization {
        panels: DEFAULT_PANELS,
        ..Discretization::default()
    };
    let cells = 200;
    let steps = 40;
    let dist = steps as f64 * 2.0 * tire.a / cells as f64;
    let cases: Vec<History> = (0..16)
        .map(|i| History {
            sx: Some(Input::Step { sigma: 0.03 }),
            sy: Some(Input::Sine {
                amplitude: 0.05,
                wavelength: 0.1 + 1.9 * i as f64 / 15.0,
                offset: 0.0,
            }),
            phi: Some(Input::Step { sigma: 1.0 }),
        })
        .collect();
    let run = |h: &History| general(&tire, &disc, h, dist, cells, Start::Undeformed, &[]).unwrap();
    let mut g = c.benchmark_group("general_16_sine_cases_with_spin");
    g.sample_size(10);
    g.throughput(Throughput::Elements((cases.len() * steps) as u64));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("cpu_one_thread", |b| {
        b.iter(|| one.install(|| cases.par_iter().map(run).collect::<Vec<_>>()))
    });
    g.bench_function("cpu_all_threads", |b| {
        b.iter(|| cases.par_iter().map(run).collect::<Vec<_>>())
    });
    g.finish();
}

criterion_group!(benches, transient, general);
criterion_main!(benches);
