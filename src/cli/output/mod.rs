//! Figures and tables written to files: the output edge of the command line.
//!
//! - [`plot`]: [`plot::LinePlot`] (series drawn as lines, points or steps; vertical
//!   [`plot::Marker`]s; shaded x [`plot::Band`]s for the stages of a response or the evaluation
//!   section; a legend) and [`plot::MultiPanel`] (line plots stacked in one image, x shared or
//!   not).
//! - [`contour`]: [`contour::ContourPlot`], a heat map of a gridded field with a colour bar and
//!   overlay lines such as the pantograph's trajectory.
//! - [`csv`]: [`csv::write_columns`] for equal-length `f64` columns and [`csv::write_rows`] for
//!   serde records; numbers are written so that they parse back to the same value.
//! - [`stale`]: [`stale::remove_stale`], a command's earlier outputs it will not rewrite.
//!
//! Figures are PNG files drawn with plotters' bitmap backend and the system's sans-serif font
//! (through fontconfig). When no font can be loaded, a warning is printed once and figures are
//! written without text rather than failing.
//!
//! ```ignore
//! use crate::cli::output::{csv::write_columns, plot::{Band, LinePlot, LineSeries}};
//! let plot = LinePlot {
//!     series: vec![LineSeries::from_xy("uplift", &time_s, &uplift_m, 0)],
//!     bands: vec![Band { x0: 0.0, x1: 1.2, label: "run-in".into() }],
//!     ..LinePlot::new("Contact point uplift", "time \[s\]", "uplift \[m\]")
//! };
//! plot.write_png(Path::new("uplift.png"), 1200, 600)?;
//! write_columns(Path::new("uplift.csv"), &["time_s", "uplift_m"], &[&time_s, &uplift_m])?;
//! ```

mod colour;
pub mod contour;
pub mod csv;
pub mod plot;
mod record;
pub mod stale;
