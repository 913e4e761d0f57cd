//! The tire: contact-patch shape, pressure, friction, stiffnesses, and the
//! parameter file that sets them (docs/parameters.md, a contract).

mod load;
mod params;
mod shape;

pub use load::{LoadDefaults, LoadModel, LOAD_DEFAULTS, MF61_SAMPLE_CONTACT_PATCH};
pub use params::{Tire, DEFAULT_PARAMS_LOAD_TOML, DEFAULT_PARAMS_TOML};
pub use shape::Shape;
