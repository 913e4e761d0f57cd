//! # bristle
//!
//! The brush tire model of M. Guiggiani, *The Science of Vehicle Dynamics*, ch. 11
//! ("the chapter"; equations cited as (11.n)), solved on a discretized contact patch.
//!
//! * [`model`]: the tire and its parameter file (data set (11.52) by default);
//! * [`slip`]: slips σ, φ and the converters from practical slip, slip angle and camber;
//! * [`steady`]: the steady-state line marcher (f64 CPU reference), patch integration, field;
//! * [`analytic`]: the chapter's closed forms, the oracles of the tests;
//! * [`engine`]: the CPU and GPU engines behind one API, steady and transient;
//! * [`options`]: the options of every solve (engine, discretization, tolerance), typed;
//! * [`transient`]: the transient models of sect. 11.8;
//! * [`characterize`]: characteristic numbers and Magic Formula fits (sect. 11.5.1);
//! * [`mf`]: the Magic Formula 5.2 / 6.1 evaluator and `.tir` property files;
//! * [`fmi`]: the tire as an FMI 2.0 Co-Simulation unit (its variables, description, model);
//! * [`io`]: output files that never destroy anything, Parquet, TYDEX measurement files;
//! * [`render`]: SVG plots and fields, the surface's pictures, PNG, the HTML report;
//! * [`math`]: Gauss–Legendre quadrature, bracketed roots, polynomial roots;
//! * [`schema`]: the columns of each result kind.
//!
//! Cargo features (both default): `gpu` (the wgpu engines) and `cli` (the command line).
//! `cargo build --lib --no-default-features` gives the CPU library alone.
//!
//! SI units everywhere: m, N, Pa, N/m³, N·m, rad; slips dimensionless, φ in 1/m. Forces and
//! moments are those the road applies to the tire.
//!
//! ```
//! use bristle::{model::Tire, slip::Slip, steady::{solve, Discretization}};
//! let tire = Tire::default(); // data set (11.52)
//! let r = solve(&tire, &Slip::new(0.05, -0.05, 0.0), &Discretization::default()).unwrap();
//! assert!((r.fx_n + 0.41).abs() < 0.005 && (r.fy_n - 0.41).abs() < 0.005); // Fig. 11.19a
//! ```

pub mod adapter;
pub mod analytic;
pub mod characterize;
pub mod engine;
pub mod error;
pub mod fmi;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod io;
pub mod limits;
pub mod math;
pub mod mf;
pub mod model;
pub mod number;
pub mod options;
pub mod render;
pub mod schema;
pub mod slip;
pub mod steady;
pub mod surface;
pub mod transient;

pub use error::{Error, Result};
