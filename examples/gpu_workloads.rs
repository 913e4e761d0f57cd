//! The steady GPU kernel on the four workloads of the GPU throughput issue (61 × 61 grids,
//! data set (11.52)): rectangle φ = 0.5 1/m, σ ∈ [−0.3, 0.3]²; ellipse φ = 3 1/m, the same σ;
//! ellipse φ = 3.33 1/m and ellipse φ = 5 1/m with |σ| ≤ 0.03 (pure spin). For each: the lane
//! efficiency of the counting build (useful lane work over lock-step lane capacity, marched
//! points only), the kernel time (GPU timestamps where the adapter has them, else the
//! solve's wall clock), the line solves per point, the points the CPU would take over, and
//! points/s.
//!
//! With `--transient`, also the transient batches of `benches/transient.rs` (both from
//! `benches/batches/`) on the GPU and the CPU engines: the full patch (256 sine cases, 50
//! steps, χ = 0) and the general transient (1024 sine cases with spin, 10 steps from the
//! steady state), case-steps/s, and the full-patch kernel's evaluations of F(ρ) per step.
//!
//! `cargo run --release --example gpu_workloads [-- --f64] [-- --repeat N] [-- --transient]
//! [-- --estimate]` (N timed runs of the engine's build, best of; 0: the counting build alone,
//! no time; `--estimate`: with the error estimate's two companion dispatches, as the engine's
//! default)
//! (a software adapter counts: on lavapipe this measures the balance, not the hardware)

#[path = "../benches/batches/mod.rs"]
mod batches;

use bristle::gpu::steady::{Precision, SteadyKernel};
use bristle::gpu::GpuContext;
use bristle::model::{Shape, Tire};
use bristle::slip::Slip;
use bristle::steady::Discretization;

/// The four workloads: name, tire, φ, σ half-range.
fn workloads() -> Vec<(&'static str, Tire, f64, f64)> {
    let rect = Tire::default();
    let ell = Tire {
        shape: Shape::Ellipse,
        ..Tire::default()
    };
    vec![
        ("rectangle phi=0.5", rect, 0.5, 0.3),
        ("ellipse phi=3", ell.clone(), 3.0, 0.3),
        ("ellipse phi=3.33 |s|<=0.03", ell.clone(), 3.33, 0.03),
        ("ellipse phi=5 |s|<=0.03", ell, 5.0, 0.03),
    ]
}

fn grid(phi: f64, half: f64) -> Vec<Slip> {
    let n = 61;
    let v = |i: usize| -half + 2.0 * half * i as f64 / (n - 1) as f64;
    let mut out = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            out.push(Slip::new(v(i), v(j), phi));
        }
    }
    out
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let precision = if args.iter().any(|a| a == "--f64") {
        Precision::F64
    } else {
        Precision::F32
    };
    let repeat: usize = args
        .iter()
        .position(|a| a == "--repeat")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    let ctx = GpuContext::open(true, precision == Precision::F64)?;
    println!(
        "adapter: {} ({:?}); kernel time from {}",
        ctx.adapter.name,
        precision,
        if ctx.has_timestamps() {
            "GPU timestamps"
        } else {
            "the dispatch's wall clock (no timestamp queries)"
        }
    );
    let mut counting = SteadyKernel::counting(ctx.clone(), precision)?;
    let mut kernel = SteadyKernel::new(ctx, precision)?;
    println!("workgroup layout: {:?}", kernel.layout());
    // The kernel alone (the workloads), or with `--estimate` also the error estimate's
    // two companion dispatches (the default of the engine and the command line).
    let disc = Discretization {
        estimate: args.iter().any(|a| a == "--estimate"),
        ..Discretization::default()
    };
    println!(
        "{:<28} {:>7} {:>10} {:>11} {:>9} {:>8} {:>12} {:>11}",
        "workload",
        "points",
        "lane eff.",
        "kernel ms",
        "lines/pt",
        "cpu pts",
        "points/s",
        "1-core ms"
    );
    let mut first_cpu: Option<f64> = None;
    // One untimed point first: a driver may compile the pipeline at its first dispatch
    // (llvmpipe does, for some 15 s), which no timed run should hold.
    kernel.solve(&Tire::default(), &disc, &[Slip::new(0.1, 0.1, 0.5)])?;
    let mut first_ms = None;
    for (name, tire, phi, half) in workloads() {
        let slips = grid(phi, half);
        let c = counting.solve(&tire, &disc, &slips)?;
        let (useful, capacity) = c.iter().fold((0u64, 0u64), |(u, k), r| {
            (u + u64::from(r.useful), k + u64::from(r.capacity))
        });
        // No timed run (`--repeat 0`): no time.
        let mut best = if repeat == 0 { f64::NAN } else { f64::INFINITY };
        let mut res = c.clone();
        for _ in 0..repeat {
            res = kernel.solve(&tire, &disc, &slips)?;
            let t = kernel.timings;
            best = best.min(t.kernel.unwrap_or(t.upload + t.dispatch + t.readback));
        }
        let unfinished = res
            .iter()
            .filter(|r| r.splits == bristle::gpu::codes::STATUS_UNFINISHED)
            .count();
        let lines = res.iter().map(|r| f64::from(r.lines)).sum::<f64>() / res.len() as f64;
        let ms = best * 1e3;
        // The CPU reference on one thread, the same discretization: the work each workload
        // holds, whatever the adapter.
        let t = std::time::Instant::now();
        for s in &slips {
            std::hint::black_box(bristle::steady::patch::solve_unchecked(&tire, s, &disc));
        }
        let cpu_ms = t.elapsed().as_secs_f64() * 1e3;
        let rel = first_ms.map_or(String::new(), |f: f64| {
            format!(
                "  ({:.2}x the first; CPU {:.2}x)",
                ms / f,
                cpu_ms / first_cpu.unwrap_or(cpu_ms)
            )
        });
        first_ms.get_or_insert(ms);
        first_cpu.get_or_insert(cpu_ms);
        println!(
            "{name:<28} {:>7} {:>10.3} {:>11.2} {:>9.1} {:>8} {:>12.0} {:>11.1}{rel}",
            slips.len(),
            useful as f64 / capacity.max(1) as f64,
            ms,
            lines,
            unfinished,
            slips.len() as f64 / best,
            cpu_ms
        );
    }
    if args.iter().any(|a| a == "--transient") {
        transient_batches(precision)?;
    }
    Ok(())
}

/// Seconds of the fastest of `n` runs of `f` (after one warm-up run).
fn best_of<T>(n: usize, mut f: impl FnMut() -> T) -> f64 {
    f();
    (0..n.max(1))
        .map(|_| {
            let t = std::time::Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn transient_batches(precision: Precision) -> Result<(), Box<dyn std::error::Error>> {
    use bristle::transient::{CpuEngine, Direction, Engine};
    let mut gpu = bristle::gpu::transient::open(true, precision)?;
    let mut cpu = CpuEngine;
    println!(
        "{:<40} {:>12} {:>12} {:>9}",
        "transient batch", "GPU c-s/s", "CPU c-s/s", "GPU/CPU"
    );
    // The full patch: 256 sine cases in sigma_x, 50 steps.
    let fp = batches::full_patch_batch();
    let (tire, inputs, cells, steps, dist) = (&fp.tire, &fp.inputs, fp.cells, fp.steps, fp.dist);
    let work = (inputs.len() * steps) as f64;
    let g = best_of(2, || {
        gpu.full_patch_batch(tire, Direction::X, inputs, dist, cells)
    });
    let c = best_of(2, || {
        cpu.full_patch_batch(tire, Direction::X, inputs, dist, cells)
    });
    println!(
        "{:<40} {:>12.0} {:>12.0} {:>9.2}   F(rho) evaluations per step: {:.2}",
        "full patch, 256 sines x 50 steps (f32)",
        work / g,
        work / c,
        c / g,
        gpu.evaluations_per_step
    );
    // The general transient: 1024 sine cases with spin, 10 steps from the steady state.
    let b = batches::general_batch();
    let work = (b.cases.len() * b.steps) as f64;
    let run = |e: &mut dyn Engine| e.general_batch(&b.tire, &b.disc, &b.cases, b.span);
    let g = best_of(1, || run(&mut gpu));
    let c = best_of(1, || run(&mut cpu));
    println!(
        "{:<40} {:>12.0} {:>12.0} {:>9.2}",
        format!("general, 1024 sines x 10 steps ({precision:?})"),
        work / g,
        work / c,
        c / g
    );
    Ok(())
}
