//! The tire: contact-patch shape, pressure, friction, stiffnesses, and the
//! parameter file that sets them (docs/parameters.md, a contract).

mod params;
mod shape;

pub use params::{Tire, DEFAULT_PARAMS_TOML};
pub use shape::Shape;
