//! Steady state (sect. 11.3): the line marcher, patch integration and the field.

pub mod engine;
pub mod field;
pub mod line;
pub mod patch;
pub mod result;

pub use line::{solve_line, Line, LineForces, LineObserver, NoObserver, SlidingModel};
pub use patch::{make_line, solve, solve_unchecked, Discretization};
pub use result::{SteadyResult, STEADY_COLUMNS};
