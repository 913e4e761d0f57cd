//! Helpers shared by the integration tests.
#![allow(dead_code, reason = "each test binary uses a different subset")]

use bristle::model::{Shape, Tire};

pub(crate) mod cli;

/// A small deterministic RNG (SplitMix64) so tests need no extra crate and print seeds.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

pub(crate) fn rect() -> Tire {
    Tire::default()
}

pub(crate) fn ellipse() -> Tire {
    Tire {
        shape: Shape::Ellipse,
        ..Tire::default()
    }
}

/// The falling-friction rectangle of the general-transient issue (μ0 = 1.1, χ = 0.3), held at
/// (σx, σy) = (0.03, −0.12) by the tests: it settles or cycles.
pub(crate) fn falling_rect() -> Tire {
    Tire {
        a: 0.06,
        b: 0.08,
        p0: 2.5e5,
        mu0: 1.1,
        chi: 0.3,
        kx: 4.5e7,
        ky: 4.5e7,
        ..Tire::default()
    }
}

/// The rectangle of the issue where some lines slide from the leading edge and others
/// adhere first (the switch near y = 0).
pub(crate) fn hard_rect() -> Tire {
    Tire {
        a: 0.1,
        b: 0.04,
        mu0: 0.8,
        chi: 0.25,
        kx: 60e6,
        ky: 60e6,
        p0: 0.4e6,
        ..Tire::default()
    }
}

/// A random tire across the parameter space: all shapes, χ from 0 to 0.5, isotropic and
/// anisotropic K (ky/kx from 0.5 to 2).
pub(crate) fn random_tire(rng: &mut Rng) -> Tire {
    let shape = match rng.next_u64() % 3 {
        0 => Shape::Rectangle,
        1 => Shape::Ellipse,
        _ => Shape::Superellipse {
            n: rng.range(2.5, 8.0),
        },
    };
    let k = rng.range(2e7, 6e7);
    let aniso = rng.next_u64().is_multiple_of(2);
    Tire {
        shape,
        a: rng.range(0.04, 0.1),
        b: rng.range(0.03, 0.08),
        p0: rng.range(2e5, 5e5),
        mu0: rng.range(0.5, 1.5),
        chi: rng.range(0.0, 0.5),
        kx: k,
        ky: if aniso { k * rng.range(0.5, 2.0) } else { k },
        ..Tire::default()
    }
}

/// What a GPU test needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Need {
    /// Any adapter (software ones included).
    Adapter,
    /// An adapter with SHADER_F64.
    F64,
}

/// Whether this run requires the GPU tests to run (`BRISTLE_REQUIRE_GPU=1`, as CI sets it).
pub(crate) fn gpu_required() -> bool {
    std::env::var("BRISTLE_REQUIRE_GPU").is_ok_and(|v| v == "1")
}

/// The GPU requirement of a test, declared once: the resource `got` gave, or `None` after
/// saying on stderr that the test (or its part `what`) is skipped. Where `gpu_required()`, a
/// missing adapter fails the test instead — but [`Need::F64`] on adapters that all lack
/// SHADER_F64 is still a skip (the adapter is there; f64 is an optional capability).
pub(crate) fn gpu_or_skip<T, E: std::fmt::Display>(
    need: Need,
    what: &str,
    got: Result<T, E>,
) -> Option<T> {
    match got {
        Ok(v) => Some(v),
        Err(e) => {
            let adapter_there = need == Need::F64 && !bristle::engine::list_adapters().is_empty();
            if gpu_required() && !adapter_there {
                panic!("BRISTLE_REQUIRE_GPU=1 but no GPU adapter for {what}: {e}");
            }
            eprintln!("SKIPPED {what}: no {need:?} ({e})");
            None
        }
    }
}

/// `require_gpu!(need, expr)`: the value of `expr` (a `Result`), or a return from the test
/// where [`gpu_or_skip`] skips it.
#[macro_export]
macro_rules! require_gpu {
    ($need:expr, $e:expr) => {
        match $crate::common::gpu_or_skip($need, stringify!($e), $e) {
            Some(v) => v,
            None => return,
        }
    };
}
