//! EN 50318:2018 reference model: the shipped configs (embedded) and the targets.
//!
//! Sources: `shared/reference/en50318-2018.md` and `en50318-2018-sources.toml` (the study's
//! tables, public code that hard-codes the benchmark, and consistency checks). The standard's
//! own tables were not available; every target here carries that caveat.

use crate::model::{Line, Pantograph};
use crate::spec::{ConfigError, LineSpec, PantographSpec, Run, RunSpec};
use std::path::Path;

/// The shipped line config, embedded.
pub const LINE_TOML: &str = include_str!("../../configs/lines/en50318-2018.toml");
/// The shipped pantograph config, embedded.
pub const PANTOGRAPH_TOML: &str = include_str!("../../configs/pantographs/en50318-2018.toml");

/// The four reference cases: (name, embedded run file).
pub const CASES: [(&str, &str); 4] = [
    (
        "single_275",
        include_str!("../../configs/runs/en50318-single-275.toml"),
    ),
    (
        "single_320",
        include_str!("../../configs/runs/en50318-single-320.toml"),
    ),
    (
        "double_275",
        include_str!("../../configs/runs/en50318-double-275.toml"),
    ),
    (
        "double_320",
        include_str!("../../configs/runs/en50318-double-320.toml"),
    ),
];

/// A reference case as a validated run, from the embedded configs.
pub fn case(name: &str) -> Result<Run, ConfigError> {
    let Some((_, text)) = CASES.iter().find(|(n, _)| *n == name) else {
        return Err(ConfigError::new(
            Path::new("<built-in>"),
            "case",
            format!(
                "expected one of single_275, single_320, double_275, double_320, found `{name}`"
            ),
        ));
    };
    let file = Path::new("<built-in>/configs/runs/case.toml");
    RunSpec::parse_with(file, text, &|p: &Path| {
        let s = p.to_string_lossy();
        if s.ends_with("lines/en50318-2018.toml") {
            Ok(LINE_TOML.to_string())
        } else if s.ends_with("pantographs/en50318-2018.toml") {
            Ok(PANTOGRAPH_TOML.to_string())
        } else {
            Err(ConfigError::new(p, "", "not a built-in file"))
        }
    })
}

/// An acceptance range [low, high] of one statistic.
pub type Range = (f64, f64);

/// The six double-pantograph ranges of one pantograph: F_m, σ, σ(0–5 Hz), σ(5–20 Hz), F_max,
/// F_min \[N\] (\[STUDY\] Table III, EN 50318:2018 as quoted; pantograph 1 leads).
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct DoubleRanges {
    /// Mean.
    pub mean_n: Range,
    /// Standard deviation.
    pub std_n: Range,
    /// σ over 0–5 Hz.
    pub std_0_5hz_n: Range,
    /// σ over 5–20 Hz.
    pub std_5_20hz_n: Range,
    /// Maximum of the filtered force.
    pub max_n: Range,
    /// Minimum of the filtered force.
    pub min_n: Range,
}

/// Acceptance ranges of the double-pantograph cases: `(case, [leading, trailing])`.
pub const DOUBLE_RANGES: [(&str, [DoubleRanges; 2]); 2] = [
    (
        "double_275",
        [
            DoubleRanges {
                mean_n: (141.5, 146.5),
                std_n: (31.9, 34.8),
                std_0_5hz_n: (26.4, 28.9),
                std_5_20hz_n: (16.2, 22.4),
                max_n: (211.9, 244.0),
                min_n: (71.0, 86.0),
            },
            DoubleRanges {
                mean_n: (141.5, 146.5),
                std_n: (50.0, 54.5),
                std_0_5hz_n: (41.2, 45.4),
                std_5_20hz_n: (25.2, 34.7),
                max_n: (241.0, 290.0),
                min_n: (14.0, 50.0),
            },
        ],
    ),
    (
        "double_320",
        [
            DoubleRanges {
                mean_n: (166.5, 171.5),
                std_n: (49.5, 62.9),
                std_0_5hz_n: (38.7, 44.4),
                std_5_20hz_n: (29.0, 46.2),
                max_n: (295.0, 343.0),
                min_n: (55.0, 82.0),
            },
            DoubleRanges {
                mean_n: (166.5, 171.5),
                std_n: (30.2, 43.8),
                std_0_5hz_n: (14.3, 23.3),
                std_5_20hz_n: (29.0, 46.2),
                max_n: (252.0, 317.0),
                min_n: (51.0, 86.0),
            },
        ],
    ),
];

/// The reference line, parsed from the embedded config.
pub fn line() -> Result<Line, ConfigError> {
    LineSpec::parse(
        Path::new("<built-in>/configs/lines/en50318-2018.toml"),
        LINE_TOML,
    )
}

/// The reference pantograph, parsed from the embedded config.
pub fn pantograph() -> Result<Pantograph, ConfigError> {
    PantographSpec::parse(
        Path::new("<built-in>/configs/pantographs/en50318-2018.toml"),
        PANTOGRAPH_TOML,
    )
}

/// Static targets at the 11 points of a span (support, droppers 1–9, support).
/// Pre-sag \[mm\]: the design parabola (0 at droppers 1 and 9, 55 mm at mid-span) and 0 at the
/// supports. Elasticity [mm/N] under 200 N: the study's "standard values" (positions inferred).
pub const STATIC_POINTS: [&str; 11] = [
    "support",
    "dropper 1",
    "dropper 2",
    "dropper 3",
    "dropper 4",
    "dropper 5 (mid-span)",
    "dropper 6",
    "dropper 7",
    "dropper 8",
    "dropper 9",
    "support",
];
/// Pre-sag targets \[mm\].
pub const PRESAG_MM: [f64; 11] = [0.0, 0.0, 24.0, 41.0, 52.0, 55.0, 52.0, 41.0, 24.0, 0.0, 0.0];
/// Elasticity targets [mm/N].
pub const ELASTICITY_MM_PER_N: [f64; 11] = [
    0.206, 0.165, 0.273, 0.345, 0.388, 0.400, 0.388, 0.345, 0.273, 0.165, 0.206,
];
/// Pre-sag tolerance: 1 % of the target or 0.5 mm, whichever is larger (the project's criterion;
/// the study reached 0.96 %).
pub const PRESAG_TOLERANCE_MM: f64 = 0.5;
/// Pre-sag relative tolerance.
pub const PRESAG_TOLERANCE_REL: f64 = 0.01;
/// Elasticity relative tolerance (project criterion; the study reached 3.22 %, the standard's
/// is understood to be 10 %).
pub const ELASTICITY_TOLERANCE_REL: f64 = 0.03;
/// Nominal dropper lengths of droppers 1–9 \[m\] (\[CODE\]\[CHECK\]), reported for comparison.
pub const NOMINAL_DROPPER_LENGTHS_M: [f64; 9] = [
    1.017, 0.896, 0.810, 0.758, 0.741, 0.758, 0.810, 0.896, 1.017,
];
