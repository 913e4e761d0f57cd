//! Criterion benchmark of the full-patch transient model: a batch of 256 sine cases
//! (wavelengths 0.1–2 m, amplitude 0.1, σx), data set (11.52) with χ = 0, 200 cells,
//! 50 steps each (one third of a patch length), on the CPU (rayon across cases) and on the
//! GPU engine (whatever adapter wgpu finds). Throughput in case-steps per second.
//!
//! And the general transient (the whole patch with spin, `transient::general`): a batch of
//! 1024 cases, σy a sine (amplitude 0.05, wavelengths 0.1–2 m) with a spin step φ = 1 1/m and
//! σx = 0.03, data set (11.52), 48 lines × 200 cells, 10 steps each from the steady state, on
//! the CPU with one thread and with all (rayon across cases), and on the GPU kernel
//! (`shaders/general.wgsl`) in f32 and, where the adapter has SHADER_F64, f64.
#![allow(missing_docs, reason = "criterion macros generate undocumented items")]

#[path = "batches/mod.rs"]
mod batches;

use bristle::transient::full_patch::full_patch;
use bristle::transient::Direction;
use bristle::transient::Engine as _;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rayon::prelude::*;

fn transient(c: &mut Criterion) {
    let fp = batches::full_patch_batch();
    let (tire, inputs, cells, steps, dist) = (&fp.tire, &fp.inputs, fp.cells, fp.steps, fp.dist);
    let mut g = c.benchmark_group("full_patch_256_sine_cases");
    g.sample_size(10);
    g.throughput(Throughput::Elements((inputs.len() * steps) as u64));
    g.bench_function("cpu_all_threads", |b| {
        b.iter(|| {
            inputs
                .par_iter()
                .map(|i| full_patch(tire, Direction::X, i, dist, cells).unwrap())
                .collect::<Vec<_>>()
        })
    });
    match bristle::gpu::transient::open(true, bristle::gpu::steady::Precision::F32) {
        Ok(mut k) => {
            g.bench_function("gpu", |b| {
                b.iter(|| {
                    k.full_patch_batch(tire, Direction::X, inputs, dist, cells)
                        .unwrap()
                })
            });
        }
        Err(e) => eprintln!("no GPU adapter, GPU transient batch not measured: {e}"),
    }
    g.finish();
}

fn general(c: &mut Criterion) {
    use bristle::transient::general::{general, History};
    let b = batches::general_batch();
    let run = |h: &History| general(&b.tire, &b.disc, h, b.span).unwrap();
    let mut g = c.benchmark_group("general_1024_sine_cases_with_spin");
    g.sample_size(10);
    g.throughput(Throughput::Elements((b.cases.len() * b.steps) as u64));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("cpu_one_thread", |bn| {
        bn.iter(|| one.install(|| b.cases.par_iter().map(run).collect::<Vec<_>>()))
    });
    g.bench_function("cpu_all_threads", |bn| {
        bn.iter(|| b.cases.par_iter().map(run).collect::<Vec<_>>())
    });
    for p in [
        bristle::gpu::steady::Precision::F32,
        bristle::gpu::steady::Precision::F64,
    ] {
        let ctx =
            match bristle::gpu::GpuContext::open(true, p == bristle::gpu::steady::Precision::F64) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("no adapter for {p:?}, the GPU general batch not measured: {e}");
                    continue;
                }
            };
        let mut k = bristle::gpu::general::GeneralKernel::new(ctx, p).unwrap();
        eprintln!("general kernel on {}", k.device());
        let name = format!("gpu_{p:?}").to_lowercase();
        g.bench_function(&name, |bn| {
            bn.iter(|| {
                let out = k.run(&b.tire, &b.disc, &b.cases, b.span).unwrap();
                assert_eq!(k.fallbacks, 0);
                out
            })
        });
    }
    g.finish();
}

/// One `fmi2DoStep` of the FMU's model (`bristle::fmi::Instance`, what the shared library
/// calls): the general transient at the default grid (48 lines × 200 cells) rolling at
/// 20 m/s with σx = 0.08, σy = −0.05, φ = 1 1/m (in its steady state after the first steps),
/// a step of 1 ms (26.7 cells) and of one cell (37.5 µs); and the steady model's step.
fn fmu(c: &mut Criterion) {
    use bristle::fmi::{FmuConfig, FmuInputs, FmuModel, Instance, Kind};
    use bristle::model::DEFAULT_PARAMS_TOML;
    let make = |model| {
        let mut inst =
            Instance::new(FmuConfig::new(model, FmuInputs::Slips), DEFAULT_PARAMS_TOML).unwrap();
        for (vr, v) in [(1, 0.08), (2, -0.05), (3, 1.0), (4, 20.0)] {
            inst.set(vr, Kind::Real, v).unwrap();
        }
        inst.enter_initialization().unwrap();
        inst.exit_initialization().unwrap();
        inst
    };
    let mut g = c.benchmark_group("fmu_do_step");
    g.sample_size(10);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for (name, model, dt) in [
        ("general_1ms_20mps", FmuModel::General, 1e-3),
        ("general_one_cell", FmuModel::General, 0.15 / 200.0 / 20.0),
        ("steady", FmuModel::Steady, 1e-3),
    ] {
        for (threads, pool) in [("one_thread", Some(&one)), ("all_threads", None)] {
            let mut inst = make(model);
            let mut t = 0.0;
            g.bench_function(format!("{name}_{threads}"), |bn| {
                bn.iter(|| {
                    let mut step = || inst.do_step(t, dt).unwrap();
                    match pool {
                        Some(p) => p.install(step),
                        None => step(),
                    }
                    t += dt;
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, transient, general, fmu);
criterion_main!(benches);
