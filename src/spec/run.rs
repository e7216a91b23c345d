//! `configs/runs/*.toml`: a simulation run (line, pantographs, speed, section, time step).
//! Paths inside a run file are relative to the run file.

use super::error::{Checker, ConfigError, check_schema, read_referenced, read_toml};
use super::plausible;
use super::{LineSpec, PantographSpec};
use crate::model::{Line, Pantograph, kmh_to_mps};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Schema version of run files this build reads.
pub const RUN_SCHEMA_VERSION: u32 = 1;

/// Most time steps a run may take: a history of some gigabytes (5 000 s simulated at the
/// default 0.5 ms; the EN 50318 cases take 18 000–20 000).
pub const MAX_STEPS: usize = 10_000_000;

/// Longest time step of a run \[s\]: the statistics low-pass at 20 Hz, which wants at least
/// 100 samples per second (the default is 0.5 ms).
pub const MAX_TIME_STEP_S: f64 = 0.01;

/// Smallest distance between two pantographs of a run \[m\]. Pantographs of a train stand
/// metres apart; two heads closer than this would act as one collector with twice the uplift.
pub const MIN_SPACING_M: f64 = 1.0;

/// Fraction of the contact wire's wave speed c = √(T/ρ) from which a run is warned about
/// ([`Run::wave_speed_warning`]); at c itself it is refused. Near c the wire's uplift ahead of
/// the pantograph piles up (Doppler), the contact force's variation grows sharply and contact
/// is lost; the usual design rule keeps the running speed at most 70 % of c (e.g. Kiessling
/// et al., *Contact Lines for Electric Railways*). The EN 50318 cases run at up to 320 km/h,
/// 69.6 % of their 459.6 km/h.
pub const WAVE_SPEED_WARNING_FRACTION: f64 = 0.7;

/// The warning for a train at `speed_mps` on a contact wire of wave speed `wave_speed_mps`,
/// from [`WAVE_SPEED_WARNING_FRACTION`] of it on (`None` below); the caller names the key.
pub fn wave_speed_warning(speed_mps: f64, wave_speed_mps: f64) -> Option<String> {
    let ratio = speed_mps / wave_speed_mps;
    (ratio >= WAVE_SPEED_WARNING_FRACTION).then(|| {
        format!(
            "{} km/h is {:.0} % of the contact wire's wave speed \
             √(T/ρ) = {:.1} km/h; from {:.0} % on the dynamic behaviour degrades sharply \
             (growing force variation, contact loss), so the results are of little use",
            plausible::readable(speed_mps * 3.6),
            100.0 * ratio,
            wave_speed_mps * 3.6,
            100.0 * WAVE_SPEED_WARNING_FRACTION
        )
    })
}

/// A run as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Must equal [`RUN_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Name.
    pub name: String,
    /// Line config, relative to the run file.
    pub line: PathBuf,
    /// Train speed [km/h].
    pub speed_kmh: f64,
    /// Pantographs, leading first.
    pub pantographs: Vec<RunPantographSpec>,
    /// Evaluation section.
    pub section: SectionSpec,
    /// Integration settings.
    #[serde(default)]
    pub simulation: SimulationSpec,
}

/// One pantograph of a run.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RunPantographSpec {
    /// Pantograph config, relative to the run file.
    pub config: PathBuf,
    /// Distance behind the leading pantograph \[m\] (0 for the leading one).
    #[serde(default)]
    pub behind_leading_m: f64,
}

/// Evaluation section (positions along the line).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// First support of the section (index; 0 = start of the line).
    pub first_support: usize,
    /// Last support of the section (index).
    pub last_support: usize,
}

/// Integration settings.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Time step \[s\] (default 0.5 ms).
    #[serde(default = "default_dt")]
    pub time_step_s: f64,
    /// Newmark γ: 0.5 = average acceleration (default), > 0.5 adds numerical damping.
    #[serde(default = "default_gamma")]
    pub newmark_gamma: f64,
    /// Contact-point position of the TRAILING pantograph at t = 0 \[m\]; default: one span
    /// from the start of the line.
    pub trailing_start_m: Option<f64>,
    /// Distance the last pantograph runs past the end of the section \[m\] (default 30 m), so the
    /// zero-phase filters see the section's end.
    #[serde(default = "default_run_out")]
    pub run_out_m: f64,
    /// Maximum active-set iterations per step (default 100).
    #[serde(default = "default_iter")]
    pub max_iterations: usize,
    /// Target element length override \[m\].
    pub element_length_m: Option<f64>,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            time_step_s: default_dt(),
            newmark_gamma: default_gamma(),
            trailing_start_m: None,
            run_out_m: default_run_out(),
            max_iterations: default_iter(),
            element_length_m: None,
        }
    }
}

fn default_dt() -> f64 {
    5e-4
}
fn default_gamma() -> f64 {
    0.5
}
fn default_run_out() -> f64 {
    30.0
}
fn default_iter() -> usize {
    100
}

/// A validated run.
#[derive(Debug, Clone)]
pub struct Run {
    /// Name.
    pub name: String,
    /// The line.
    pub line: Line,
    /// Train speed [m/s].
    pub speed_mps: f64,
    /// Pantographs and their distance behind the leading one \[m\], leading first.
    pub pantographs: Vec<(Pantograph, f64)>,
    /// Evaluation section \[m\].
    pub section_m: (f64, f64),
    /// Time step \[s\].
    pub time_step_s: f64,
    /// Newmark γ.
    pub newmark_gamma: f64,
    /// Trailing pantograph start \[m\].
    pub trailing_start_m: f64,
    /// Run-out past the section \[m\].
    pub run_out_m: f64,
    /// Active-set iteration limit.
    pub max_iterations: usize,
}

impl Run {
    /// Start positions of the pantographs (leading first) \[m\].
    pub fn start_positions_m(&self) -> Vec<f64> {
        let max_behind = self.pantographs.iter().map(|p| p.1).fold(0.0, f64::max);
        self.pantographs
            .iter()
            .map(|p| self.trailing_start_m + max_behind - p.1)
            .collect()
    }

    /// Simulated duration: until the last pantograph is `run_out_m` past the section \[s\].
    pub fn duration_s(&self) -> f64 {
        (self.section_m.1 + self.run_out_m - self.trailing_start_m) / self.speed_mps
    }

    /// Checks that the pantographs are listed leading first at distinct positions and that
    /// every one stays on the line; `file` names the source in errors.
    pub fn check_geometry(&self, file: &Path) -> Result<(), ConfigError> {
        let c = Checker { file };
        self.check_order(&c)?;
        let len = self.line.length_m();
        let starts = self.start_positions_m();
        let lead_start = starts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lead_end = lead_start + self.speed_mps * self.duration_s();
        if lead_end > len - 1.0 {
            return Err(c.fail(
                "section.last_support",
                format!("expected the leading pantograph to stay on the line: it would reach {lead_end:.1} m of a {len:.1} m line (shorten the section or lengthen the line)"),
            ));
        }
        let steps = self.duration_s() / self.time_step_s;
        if steps.is_nan() || steps > MAX_STEPS as f64 {
            return Err(c.fail(
                "simulation.time_step_s",
                format!(
                    "expected at most {MAX_STEPS} steps: {:.4e} s simulated ({:.1} m at {} km/h) in steps of {} s is {steps:.3e} steps (raise the time step or the speed, or shorten the section)",
                    self.duration_s(),
                    self.speed_mps * self.duration_s(),
                    self.speed_mps * 3.6,
                    self.time_step_s
                ),
            ));
        }
        if self.trailing_start_m >= self.section_m.0 {
            return Err(c.fail(
                "simulation.trailing_start_m",
                format!(
                    "expected a start before the section ({:.1} m), found {:.1} m",
                    self.section_m.0, self.trailing_start_m
                ),
            ));
        }
        // Every pantograph runs in from before the section: one that starts inside it would
        // be evaluated over part of the section only, start-up transient included.
        if lead_start >= self.section_m.0 {
            let spread_m = lead_start - self.trailing_start_m;
            return Err(c.fail(
                "section.first_support",
                format!(
                    "expected every pantograph to start before the section ({:.1} m): the leading one starts at {lead_start:.1} m, {spread_m:.1} m ahead of the trailing one's start at {:.1} m (start the section later, the trailing pantograph earlier, or space the pantographs closer)",
                    self.section_m.0, self.trailing_start_m
                ),
            ));
        }
        Ok(())
    }

    /// The first pantograph leads (0 m behind); the others are behind it, no two at the same
    /// place: two heads on one point would each carry the other's force.
    fn check_order(&self, c: &Checker) -> Result<(), ConfigError> {
        let lead = self.pantographs[0].1;
        if lead != 0.0 {
            return Err(c.fail(
                "pantographs[0].behind_leading_m",
                format!("expected 0 (the first pantograph is the leading one), found {lead}"),
            ));
        }
        for (i, (_, behind)) in self.pantographs.iter().enumerate().skip(1) {
            if let Some(j) =
                (0..i).find(|&j| (self.pantographs[j].1 - behind).abs() < MIN_SPACING_M)
            {
                return Err(c.fail(
                    &format!("pantographs[{i}].behind_leading_m"),
                    format!(
                        "expected a position at least {MIN_SPACING_M} m from every other pantograph's, found {behind} m behind, {} m from pantographs[{j}]",
                        (self.pantographs[j].1 - behind).abs()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The warning for this run's speed, at or above [`WAVE_SPEED_WARNING_FRACTION`] of the
    /// contact wire's wave speed (it is refused at the wave speed itself), or `None`.
    pub fn wave_speed_warning(&self) -> Option<String> {
        wave_speed_warning(self.speed_mps, self.line.contact.wave_speed_mps())
            .map(|w| format!("key `speed_kmh`: {w}"))
    }

    /// A copy at another speed (sweeps).
    pub fn with_speed_mps(&self, speed_mps: f64) -> Run {
        Run {
            speed_mps,
            ..self.clone()
        }
    }

    /// A copy with pantograph `i` at `behind_m` behind the leading one (sweeps).
    pub fn with_spacing(&self, i: usize, behind_m: f64) -> Run {
        let mut r = self.clone();
        r.pantographs[i].1 = behind_m;
        r
    }
}

impl RunSpec {
    /// Reads and validates a run file and the files it names.
    pub fn load(path: &Path) -> Result<Run, ConfigError> {
        let spec: RunSpec = read_toml(path)?;
        spec.validate(path)
    }

    /// Validates; relative paths resolve against `file`'s directory and are read from disk.
    pub fn validate(&self, file: &Path) -> Result<Run, ConfigError> {
        self.validate_with(file, &|p: &Path| {
            std::fs::read_to_string(p)
                .map_err(|e| ConfigError::new(p, "", format!("cannot read file: {e}")))
        })
    }

    /// Parses run TOML text said to come from `file`, reading the files it names with `read`
    /// (the built-in reference cases read embedded text).
    pub fn parse_with(
        file: &Path,
        text: &str,
        read: &dyn Fn(&Path) -> Result<String, ConfigError>,
    ) -> Result<Run, ConfigError> {
        let spec: RunSpec = super::error::parse_toml(file, text)?;
        spec.validate_with(file, read)
    }

    /// Validates, reading the named line and pantograph files with `read`.
    pub fn validate_with(
        &self,
        file: &Path,
        read: &dyn Fn(&Path) -> Result<String, ConfigError>,
    ) -> Result<Run, ConfigError> {
        check_schema(file, self.schema_version, RUN_SCHEMA_VERSION)?;
        let c = Checker { file };
        let dir = file.parent().unwrap_or(Path::new("."));
        let line_path = dir.join(&self.line);
        let line_text = read_referenced(file, "line", &self.line, &line_path, read)?;
        let mut line = LineSpec::parse(&line_path, &line_text)?;
        if let Some(h) = self.simulation.element_length_m {
            let h = c.positive("simulation.element_length_m", h)?;
            let shortest = line.shortest_span_m();
            if h > shortest {
                return Err(c.fail(
                    "simulation.element_length_m",
                    format!("expected at most the shortest span ({shortest} m), found {h}"),
                ));
            }
            c.plausible(
                "simulation.element_length_m",
                h,
                &plausible::ELEMENT_LENGTH_M,
            )?;
            line = line.with_element_length(h);
        }
        let speed_kmh = c.positive_in("speed_kmh", self.speed_kmh, &plausible::TRAIN_SPEED_KMH)?;
        if self.pantographs.is_empty() {
            return Err(c.fail("pantographs", "expected at least one pantograph"));
        }
        let mut pantographs = Vec::new();
        for (i, p) in self.pantographs.iter().enumerate() {
            let pp = dir.join(&p.config);
            let text = read_referenced(
                file,
                &format!("pantographs[{i}].config"),
                &p.config,
                &pp,
                read,
            )?;
            let model = PantographSpec::parse(&pp, &text)?;
            let behind = c.non_negative_in(
                &format!("pantographs[{i}].behind_leading_m"),
                p.behind_leading_m,
                &plausible::PANTOGRAPH_SPACING_M,
            )?;
            // The chain pushes the head against the wire: a net force down (or none) at the
            // run's speed would have it fall away from the wire from the first step.
            let push_n = model.mean_contact_force_n(kmh_to_mps(speed_kmh));
            if !(push_n.is_finite() && push_n > 0.0) {
                return Err(c.fail(
                    &format!("pantographs[{i}].config"),
                    format!(
                        "expected a pantograph pushing up at {speed_kmh} km/h: {} gives a mean contact force (uplift plus aerodynamic forces) of {push_n:.1} N",
                        pp.display()
                    ),
                ));
            }
            pantographs.push((model, behind));
        }
        let supports = line.support_positions_m();
        let (a, b) = (self.section.first_support, self.section.last_support);
        if b >= supports.len() || a >= b {
            return Err(c.fail(
                "section",
                format!("expected 0 <= first_support < last_support <= {} (the line's supports), found {a} and {b}", supports.len() - 1),
            ));
        }
        let first_span = line.span_lengths_m[0];
        let run = Run {
            name: self.name.clone(),
            speed_mps: kmh_to_mps(speed_kmh),
            pantographs,
            section_m: (supports[a], supports[b]),
            time_step_s: {
                let dt = c.positive("simulation.time_step_s", self.simulation.time_step_s)?;
                if dt > MAX_TIME_STEP_S {
                    return Err(c.fail(
                        "simulation.time_step_s",
                        format!("expected at most {MAX_TIME_STEP_S} s (the 20 Hz statistics need 100 samples per second), found {dt}"),
                    ));
                }
                dt
            },
            newmark_gamma: {
                let g = c.finite("simulation.newmark_gamma", self.simulation.newmark_gamma)?;
                if !(0.5..=1.0).contains(&g) {
                    return Err(c.fail(
                        "simulation.newmark_gamma",
                        format!("expected 0.5 <= gamma <= 1, found {g}"),
                    ));
                }
                g
            },
            trailing_start_m: match self.simulation.trailing_start_m {
                Some(x) => c.non_negative("simulation.trailing_start_m", x)?,
                None => first_span,
            },
            run_out_m: c.non_negative("simulation.run_out_m", self.simulation.run_out_m)?,
            max_iterations: match self.simulation.max_iterations {
                0 => {
                    return Err(c.fail(
                        "simulation.max_iterations",
                        "expected at least 1 active-set iteration per step, found 0",
                    ));
                }
                n => n,
            },
            line,
        };
        if run.speed_mps >= run.line.contact.wave_speed_mps() {
            return Err(c.fail(
                "speed_kmh",
                format!("expected a speed below the contact-wire wave speed ({:.1} km/h), found {speed_kmh}", run.line.contact.wave_speed_mps() * 3.6),
            ));
        }
        if self.simulation.trailing_start_m.is_none() && run.trailing_start_m >= run.section_m.0 {
            // The start is the default, not in the file: name the key that is.
            return Err(c.fail(
                "section.first_support",
                format!(
                    "expected a section that starts after the trailing pantograph's default start (one span, {:.1} m), found support {} at {:.1} m (start the section later, or set simulation.trailing_start_m)",
                    run.trailing_start_m, self.section.first_support, run.section_m.0
                ),
            ));
        }
        run.check_geometry(file)?;
        Ok(run)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wave_speed_warning_starts_at_70_percent_of_the_wave_speed() {
        let run = crate::reference::en50318::case("single_320").unwrap();
        // 320 km/h is 69.6 % of the EN 50318 contact wire's 459.6 km/h.
        assert_eq!(run.wave_speed_warning(), None);
        let c = run.line.contact.wave_speed_mps();
        assert_eq!(run.with_speed_mps(0.699 * c).wave_speed_warning(), None);
        let w = run
            .with_speed_mps(WAVE_SPEED_WARNING_FRACTION * c)
            .wave_speed_warning()
            .expect("warns at 70 %");
        assert!(
            w.starts_with("key `speed_kmh`: 321.6955")
                && w.contains("is 70 % of")
                && w.contains("459.6 km/h"),
            "{w}"
        );
    }
}
