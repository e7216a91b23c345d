//! EN 50318:2018 reference model: the shipped configs (embedded) and the targets.
//!
//! Sources: `shared/reference/en50318-2018.md` and `en50318-2018-sources.toml` (the study's
//! tables, public code that hard-codes the benchmark, and consistency checks). The standard's
//! own tables were not available; every target here carries that caveat.

use crate::model::{Line, Pantograph};
use crate::spec::{ConfigError, LineSpec, PantographSpec};
use std::path::Path;

/// The shipped line config, embedded.
pub const LINE_TOML: &str = include_str!("../../configs/lines/en50318-2018.toml");
/// The shipped pantograph config, embedded.
pub const PANTOGRAPH_TOML: &str = include_str!("../../configs/pantographs/en50318-2018.toml");

/// The reference line, parsed from the embedded config.
pub fn line() -> Result<Line, ConfigError> {
    LineSpec::parse(Path::new("<built-in>/configs/lines/en50318-2018.toml"), LINE_TOML)
}

/// The reference pantograph, parsed from the embedded config.
pub fn pantograph() -> Result<Pantograph, ConfigError> {
    PantographSpec::parse(Path::new("<built-in>/configs/pantographs/en50318-2018.toml"), PANTOGRAPH_TOML)
}

/// Static targets at the 11 points of a span (support, droppers 1–9, support).
/// Pre-sag [mm]: the design parabola (0 at droppers 1 and 9, 55 mm at mid-span) and 0 at the
/// supports. Elasticity [mm/N] under 200 N: the study's "standard values" (positions inferred).
pub const STATIC_POINTS: [&str; 11] = [
    "support", "dropper 1", "dropper 2", "dropper 3", "dropper 4", "dropper 5 (mid-span)",
    "dropper 6", "dropper 7", "dropper 8", "dropper 9", "support",
];
/// Pre-sag targets [mm].
pub const PRESAG_MM: [f64; 11] = [0.0, 0.0, 24.0, 41.0, 52.0, 55.0, 52.0, 41.0, 24.0, 0.0, 0.0];
/// Elasticity targets [mm/N].
pub const ELASTICITY_MM_PER_N: [f64; 11] =
    [0.206, 0.165, 0.273, 0.345, 0.388, 0.400, 0.388, 0.345, 0.273, 0.165, 0.206];
/// Pre-sag tolerance: 1 % of the target or 0.5 mm, whichever is larger (the project's criterion;
/// the study reached 0.96 %).
pub const PRESAG_TOLERANCE_MM: f64 = 0.5;
/// Pre-sag relative tolerance.
pub const PRESAG_TOLERANCE_REL: f64 = 0.01;
/// Elasticity relative tolerance (project criterion; the study reached 3.22 %, the standard's
/// is understood to be 10 %).
pub const ELASTICITY_TOLERANCE_REL: f64 = 0.03;
/// Nominal dropper lengths of droppers 1–9 [m] ([CODE][CHECK]), reported for comparison.
pub const NOMINAL_DROPPER_LENGTHS_M: [f64; 9] = [1.017, 0.896, 0.810, 0.758, 0.741, 0.758, 0.810, 0.896, 1.017];
