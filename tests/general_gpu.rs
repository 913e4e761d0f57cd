//! The general transient's GPU kernel (shaders/general.wgsl) held to the CPU reference
//! (src/transient/general.rs) at every s. Runs on any adapter wgpu finds (lavapipe in CI);
//! reported as skipped when there is none, unless BRISTLE_REQUIRE_GPU=1.

mod common;
use common::cli::words;

use bristle::gpu::general::GeneralKernel;
use bristle::gpu::steady::Precision;
use bristle::gpu::GpuContext;
use bristle::model::Tire;
use bristle::steady::Discretization;
use bristle::transient::engine::cpu_general_batch;
use bristle::transient::general::{GeneralTrace, History, Span, Start};
use bristle::transient::Input;
use common::{random_tire, Need, Rng};

fn span(distance: f64, cells: usize, start: Start, snapshots: &[f64]) -> Span<'_> {
    Span {
        distance,
        cells,
        start,
        snapshots,
        max_memory: bristle::limits::DEFAULT_MAX_MEMORY,
    }
}

fn kernel(precision: Precision) -> Option<GeneralKernel> {
    let need = match precision {
        Precision::F32 => Need::Adapter,
        Precision::F64 => Need::F64,
    };
    let got = GpuContext::open(true, precision == Precision::F64);
    let ctx = common::gpu_or_skip(need, &format!("the general kernel in {precision:?}"), got)?;
    let k = GeneralKernel::new(ctx, precision).expect("the general pipeline builds");
    eprintln!("general kernel on {}", k.device());
    Some(k)
}

/// The largest difference of Fx, Fy (N) and M_z^D (N·m) between two traces over every s.
fn max_diff(a: &GeneralTrace, b: &GeneralTrace) -> (f64, f64) {
    assert_eq!(a.s.len(), b.s.len());
    let mut df: f64 = 0.0;
    let mut dm: f64 = 0.0;
    for k in 0..a.s.len() {
        df = df
            .max((a.f[k][0] - b.f[k][0]).abs())
            .max((a.f[k][1] - b.f[k][1]).abs());
        dm = dm.max((a.mz_d[k] - b.mz_d[k]).abs());
    }
    (df, dm)
}

fn sine(amplitude: f64, wavelength: f64, offset: f64) -> Option<Input> {
    Some(Input::Sine {
        amplitude,
        wavelength,
        offset,
    })
}

/// The histories of one tire: steps in all three inputs together, a sine in σy with a spin
/// step, a sine in spin with a σx step, and an ABS-like braking cycle in σx with σy and φ.
fn histories(rng: &mut Rng) -> Vec<History> {
    let step = |v: f64| Some(Input::Step { sigma: v });
    vec![
        History {
            sx: step(rng.range(-0.15, 0.15)),
            sy: step(rng.range(-0.15, 0.15)),
            phi: step(rng.range(-4.0, 4.0)),
        },
        History {
            sx: None,
            sy: sine(rng.range(0.02, 0.1), rng.range(0.1, 0.4), 0.0),
            phi: step(rng.range(-3.0, 3.0)),
        },
        History {
            sx: step(rng.range(-0.1, 0.1)),
            sy: None,
            phi: sine(rng.range(1.0, 4.0), rng.range(0.1, 0.4), 0.0),
        },
        History {
            sx: sine(0.08, 0.15, -0.1),
            sy: step(rng.range(-0.05, 0.05)),
            phi: step(rng.range(-2.0, 2.0)),
        },
        History {
            sx: Some(Input::Table {
                s: vec![0.0, 0.05, 0.1, 0.15, 0.2],
                sigma: vec![0.0, -0.15, -0.02, -0.2, -0.05],
            }),
            sy: step(0.03),
            phi: step(rng.range(-1.0, 1.0)),
        },
    ]
}

/// Runs the 55 seeded cases with spin — 11 tires (the book's, then random: every shape,
/// anisotropic K, μ0 > μ1), five histories each, from the undeformed tire and (every third
/// tire) from the steady state — on the default grid in `precision`, and returns the largest
/// |ΔF|/Fz and |ΔM_z^D|/(Fz a) against the CPU reference at any s.
fn compare(
    g: &mut GeneralKernel,
    tol: f64,
    tires: usize,
    skip_unbalanced: bool,
) -> (usize, f64, f64) {
    let mut rng = Rng(20261215);
    let disc = Discretization {
        panels: bristle::transient::general::DEFAULT_PANELS,
        ..Discretization::default()
    };
    let cells = bristle::transient::general::DEFAULT_CELLS;
    let distance = 0.25;
    let snaps = [0.01, 0.2];
    let (mut worst_f, mut worst_m, mut cases) = (0.0f64, 0.0f64, 0);
    for i in 0..tires {
        let tire = if i == 0 {
            Tire::default()
        } else {
            random_tire(&mut rng)
        };
        let hists = histories(&mut rng);
        let start = if i % 3 == 2 {
            Start::Steady
        } else {
            Start::Undeformed
        };
        let gpu = g
            .run(&tire, &disc, &hists, span(distance, cells, start, &snaps))
            .expect("the GPU batch runs");
        assert_eq!(g.fallbacks, 0, "cases ran on the CPU");
        let cpu =
            cpu_general_batch(&tire, &disc, &hists, span(distance, cells, start, &snaps)).unwrap();
        let fz = tire.fz();
        for ((h, tg), tc) in hists.iter().zip(&gpu).zip(&cpu) {
            if skip_unbalanced && (tg.unbalanced_steps > 0 || tc.unbalanced_steps > 0) {
                eprintln!("tire {i}: a step whose balance missed its tolerance, left out ({h:?})");
                continue;
            }
            let (df, dm) = max_diff(tg, tc);
            worst_f = worst_f.max(df / fz);
            worst_m = worst_m.max(dm / (fz * tire.a));
            cases += 1;
            assert!(
                df <= tol * fz && dm <= tol * fz * tire.a,
                "tire {i} {h:?}: |dF| {df:.3e} N, |dMz| {dm:.3e} N m (Fz {fz:.0} N)"
            );
            assert_eq!(tg.s, tc.s);
            // The field snapshots: the same nodes, states nearly everywhere, e close.
            assert_eq!(tg.snapshots.len(), 2);
            for (a, b) in tg.snapshots.iter().zip(&tc.snapshots) {
                assert_eq!(a.s, b.s);
                assert_eq!(a.points.len(), b.points.len());
                let same = a
                    .points
                    .iter()
                    .zip(&b.points)
                    .filter(|(p, q)| p.state == q.state && p.x == q.x && p.y == q.y)
                    .count();
                assert!(same as f64 >= 0.99 * a.points.len() as f64, "{same}");
            }
            assert!(tg.adhesion_fraction.iter().all(|a| (0.0..=1.0).contains(a)));
        }
    }
    (cases, worst_f, worst_m)
}

/// f32: ≤ 5e-4·Fz (forces) and 5e-4·Fz·a (M_z^D) at every s on the 55 cases (measured on
/// lavapipe: 8.8e-5 Fz, 1.2e-4 Fz·a; the f32 rounding of a node near its switching threshold
/// moves it — with falling friction a bristle at the static limit breaks in one precision and
/// not the other — and coarser grids amplify that: 1.1e-4 Fz at 24 lines × 60 cells).
#[test]
fn gpu_f32_agrees_with_cpu_on_seeded_cases() {
    let Some(mut g) = kernel(Precision::F32) else {
        return;
    };
    let (n, f, m) = compare(&mut g, 5e-4, 11, false);
    assert_eq!(n, 55);
    eprintln!("f32, {n} cases: max |dF|/Fz {f:.2e}, max |dMz|/(Fz a) {m:.2e}");
}

/// The f32 stepping batch from the undeformed tire on the default grid (48 lines × 200
/// cells), held to 1e-4·Fz: measured 3.3e-8·Fz and 1.4e-8·Fz·a (f32 rounding, no bristle
/// switched differently); the bar leaves room for three bristles that f32 rounding puts on
/// the other side of the static limit (one moves F by ~3e-5·Fz on this grid; the batch runs
/// above measured up to 8.8e-5·Fz from such switches). (On 12 lines × 40 cells f32 moves
/// M_z^D by up to 1e-3·Fz·a: the coarse grid amplifies a node's f32 switch, as the batch
/// runs note.) Two calls (the second with 70 cells for 20 tires): llvmpipe takes 24–28 s a
/// call for the 1000 tires, the CPU batch 1.3 s on 2 threads.
#[test]
fn gpu_f32_stepping_batch_agrees_with_cpu_states() {
    let Some(g) = kernel(Precision::F32) else {
        return;
    };
    let (f, m) = stepping_batch_agrees(g, Start::Undeformed, 1e-4, (8, 200), 2);
    eprintln!("f32 stepping batch of 1000 tires: max |dF|/Fz {f:.2e}, max |dMz|/(Fz a) {m:.2e}");
}

/// The f64 stepping batch from the steady state (12 lines × 40 cells): the CPU's steps to
/// the rounding of the sums (measured 1.5e-15·Fz).
#[test]
fn gpu_f64_stepping_batch_is_the_cpu_states() {
    let Some(g) = kernel(Precision::F64) else {
        return;
    };
    let (f, m) = stepping_batch_agrees(g, Start::Steady, 1e-12, (2, 40), 6);
    eprintln!("f64 stepping batch of 1000 tires: max |dF|/Fz {f:.2e}, max |dMz|/(Fz a) {m:.2e}");
}

/// A GPU stepping batch of 1000 tires (the default tire on `panels` × 6 lines and `cells`
/// cells; every tire its own slips with spin and its own distance in each of `calls` calls
/// — from a fifth of a cell to 70 cells, beyond one round of the kernel) against 1000 CPU
/// states stepped alone, at every call: |dF| ≤ tol·Fz, |dM_z^D| ≤ tol·Fz·a, the same grid point and carried
/// distance.
fn stepping_batch_agrees(
    g: GeneralKernel,
    start: Start,
    tol: f64,
    (panels, cells): (usize, usize),
    calls: usize,
) -> (f64, f64) {
    use bristle::gpu::general_batch::GpuGeneralBatch;
    use bristle::transient::general::{GeneralBatch, GeneralState};
    let tire = Tire::default();
    let disc = Discretization {
        panels,
        ..Discretization::default()
    };
    let n = 1000;
    let mut rng = Rng(20261225);
    let slip = |rng: &mut Rng| {
        [
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
            rng.range(-3.0, 3.0),
        ]
    };
    let firsts: Vec<[f64; 3]> = (0..n).map(|_| slip(&mut rng)).collect();
    let mut gpu = GpuGeneralBatch::new(g, &tire, &disc, cells, start, &firsts).unwrap();
    // The CPU states in a GeneralBatch: tire i the bits of a state stepped alone
    // (tests/stepping.rs), the tires across the threads.
    let mut cpu = GeneralBatch::uniform(&tire, &disc, cells, start, &firsts).unwrap();
    let h = cpu.states()[0].cell();
    let (fz, a) = (tire.fz(), tire.a);
    let (mut worst_f, mut worst_m) = (0.0f64, 0.0f64);
    let mut check = |g: &[bristle::transient::general::GeneralOutput],
                     c: &[bristle::transient::general::GeneralOutput]| {
        for (i, (x, y)) in g.iter().zip(c).enumerate() {
            assert_eq!((x.s, x.lag, x.input), (y.s, y.lag, y.input), "tire {i}");
            let df = (x.f[0] - y.f[0]).abs().max((x.f[1] - y.f[1]).abs());
            let dm = (x.mz_d - y.mz_d).abs();
            worst_f = worst_f.max(df / fz);
            worst_m = worst_m.max(dm / (fz * a));
            assert!(
                df <= tol * fz && dm <= tol * fz * a,
                "tire {i}: dF {df:e} N, dMz {dm:e} N m"
            );
        }
    };
    let first: Vec<_> = cpu.states().iter().map(GeneralState::output).collect();
    check(gpu.outputs(), &first);
    for call in 0..calls {
        let ds: Vec<f64> = (0..n)
            .map(|i| match (i + call) % 5 {
                0 => 0.2 * h,
                1 => 1.0 * h,
                2 => 2.7 * h,
                3 => rng.range(0.1, 6.0) * h,
                _ if call == 1 && i % 50 == 4 => 70.0 * h,
                _ => 4.0 * h,
            })
            .collect();
        let slips: Vec<[f64; 3]> = (0..n).map(|_| slip(&mut rng)).collect();
        let t0 = std::time::Instant::now();
        let g = gpu.step(&ds, &slips).unwrap();
        let t1 = std::time::Instant::now();
        let c = cpu.step(&ds, &slips).unwrap();
        eprintln!(
            "call {call}: GPU {:.2} s, CPU {:.2} s",
            (t1 - t0).as_secs_f64(),
            t1.elapsed().as_secs_f64()
        );
        check(&g, &c);
    }
    // Refusals name the tire, and leave every state as it was.
    let mut ds = vec![h; n];
    ds[7] = f64::NAN;
    let e = gpu.step(&ds, &vec![[0.0; 3]; n]).unwrap_err().to_string();
    assert!(e.contains("tire 7"), "{e}");
    assert!(gpu.step(&ds[..3], &[[0.0; 3]; 3]).is_err());
    (worst_f, worst_m)
}

/// f64 (where the adapter has SHADER_F64, as lavapipe does): the same discrete steps as the
/// CPU — the falling friction's cascade included, round for round — so the same result to the
/// rounding of the sums (measured: 1.5e-15 Fz; held to 1e-12) on every case. The first 6
/// tires (f64 is slow on lavapipe). A case with a step whose balance the CPU could not close
/// is left out (measured: one of 30, the spin sine on tire 1, whose cascade at s = 7.3 cm
/// has two balanced outcomes that the two precisions' last bits choose between; counted and
/// reported by both engines).
#[test]
fn gpu_f64_is_the_cpu_reference() {
    let Some(mut g) = kernel(Precision::F64) else {
        return;
    };
    let (n, f, m) = compare(&mut g, 1e-12, 6, true);
    assert!(n >= 29, "{n} of 30 cases compared");
    eprintln!("f64, {n} cases: max |dF|/Fz {f:.2e}, max |dMz|/(Fz a) {m:.2e}");
}

/// Reads a CSV's header and rows of numbers (non-numeric cells as NaN).
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (head, rows)
}

/// `bristle transient --model general --engine gpu`: one run with snapshots, a batch of step
/// heights with a spin and a sine sweep with a spin, each against `--engine cpu`: the same
/// columns and samples, forces within 5e-4·Fz, the same sweep harmonics within 1e-3.
#[test]
fn general_command_line_on_the_gpu() {
    if kernel(Precision::F32).is_none() {
        return;
    }
    let d = common::cli::tmpdir("general_gpu", "cli");
    let fz = Tire::default().fz();
    let runs: [&[&str]; 3] = [
        &words("--sx 0.05 --sy -0.03 --phi 1.5 --distance 0.06 --snapshots 0.01,0.05"),
        &words("--sy 0.05 --values 0.02:0.1:3 --phi 1 --distance 0.04"),
        &words("--input sine --sy 0.03 --wavelength 0.1:0.3:2 --phi 1"),
    ];
    for (i, extra) in runs.iter().enumerate() {
        let mut out = Vec::new();
        for engine in ["gpu", "cpu"] {
            let name = format!("r{i}_{engine}.csv");
            let args = [
                &words("transient --model general --cells 100 --panels 4")[..],
                extra,
                &["--engine", engine, "--out", &name],
            ]
            .concat();
            let (ok, err) = common::cli::outcome(&d, &args);
            assert!(ok, "{args:?}: {err}");
            assert!(
                engine == "cpu" || err.contains("gpu engine") || i == 0,
                "{err}"
            );
            out.push(read_csv(&d.join(&name)));
        }
        let ((hg, rg), (hc, rc)) = (&out[0], &out[1]);
        assert_eq!(hg, hc);
        assert_eq!(rg.len(), rc.len());
        let cols: Vec<usize> = hg
            .iter()
            .enumerate()
            .filter(|(_, h)| ["fx", "fy", "gain"].contains(&h.as_str()))
            .map(|(j, _)| j)
            .collect();
        assert!(!cols.is_empty());
        for (a, b) in rg.iter().zip(rc) {
            for &j in &cols {
                let tol = if hg[j] == "gain" {
                    1e-3 * b[j].abs()
                } else {
                    5e-4 * fz
                };
                assert!(
                    (a[j] - b[j]).abs() <= tol,
                    "{}: {} vs {}",
                    hg[j],
                    a[j],
                    b[j]
                );
            }
        }
        if i == 0 {
            let (fg, fc) = (
                std::fs::read_to_string(d.join("r0_gpu_field.csv")).unwrap(),
                std::fs::read_to_string(d.join("r0_cpu_field.csv")).unwrap(),
            );
            assert_eq!(fg.lines().count(), fc.lines().count());
        }
    }
}
