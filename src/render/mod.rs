//! Pictures and reports: SVG line plots and the surface view ([`plot`]), the stress field
//! ([`svg`]), the action surface's pictures ([`surface_plots`]), PNG through resvg
//! ([`raster`], behind the `png` feature), the self-contained HTML report ([`report`]).

pub mod plot;
#[cfg(feature = "png")]
pub mod raster;
pub mod report;
pub mod surface_plots;
pub mod svg;
