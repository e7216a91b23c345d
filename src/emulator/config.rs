//! `configs/emulate/*.toml`: what to emulate (a run: line, pantograph, speed, start), against
//! which rig, at which rate, with which causality, compensation, limits and supervisor. Same
//! conventions as [`crate::spec`]: `deny_unknown_fields`, unit-suffixed keys, `schema_version`,
//! errors that name the file and the key. Every key has a default: an empty config (or none)
//! is the main job, the EN 50318 single-pantograph case at 320 km/h against the reference rig.

use super::cycle::Causality;
use super::limits::CommandLimits;
use super::predictor::PredictorModel;
use super::speed::SpeedPoint;
use super::supervisor::SupervisorConfig;
use crate::rig::{ActuatorDynamics, RigConfig};
use crate::spec::{ConfigError, Run, RunSpec, check_schema, parse_toml, read_referenced};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Schema version of emulation configs.
pub const EMULATE_SCHEMA_VERSION: u32 = 1;

/// Delay compensation settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompensationSpec {
    /// Compensate (true) or send the model's output as it is.
    pub enabled: bool,
    /// The actuator model to cancel; default: the rig's own (a perfectly known actuator).
    pub actuator: Option<ActuatorDynamics>,
    /// Delay of the link and the cycle to cancel on top of the actuator's \[s\]; default one
    /// period (the measurement reaches the model one cycle late).
    pub extra_delay_s: Option<f64>,
    /// Force in: invert the actuator's second-order lag as well (the set-point leads the
    /// predicted CW height by 2ζ/ω·ẏ + ÿ/ω²). Default off: the set-point then needs
    /// accelerations far above the reference rig's 200 m/s², and clipped it makes the coupling
    /// ring (docs/hil.md).
    pub invert_lag: bool,
}

impl Default for CompensationSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            actuator: None,
            extra_delay_s: None,
            invert_lag: false,
        }
    }
}

/// An emulation config as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmulateSpec {
    /// Must be [`EMULATE_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Run config (line, pantograph, speed, start, section), relative to this file; default the
    /// built-in EN 50318 single-pantograph case at 320 km/h.
    #[serde(default)]
    pub run: Option<PathBuf>,
    /// Rig config, relative to this file; default the reference rig.
    #[serde(default)]
    pub rig: Option<PathBuf>,
    /// Loop rate \[Hz\].
    #[serde(default = "default_rate_hz")]
    pub rate_hz: f64,
    /// Running time \[s\]; default the run's duration (its section plus run-out), at most 10 s.
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// Cut-off of the modal model \[Hz\].
    #[serde(default = "default_max_hz")]
    pub max_hz: f64,
    /// Add one pseudo-mode per dropper to the model (modal truncation augmentation,
    /// `catenary::modal::augment`). Off by default here: at the emulator's 50 Hz the single
    /// pseudo-mode per dropper (105–126 Hz) deepens the dips (offline F_min −28 % against the
    /// full model, +14 % without), and the emulation's fidelity tables (docs/hil.md) are
    /// measured without it. It pays at 60 Hz and above (docs/validation.md).
    #[serde(default)]
    pub augment_droppers: bool,
    /// Causality.
    #[serde(default)]
    pub causality: Causality,
    /// Delay compensation.
    #[serde(default)]
    pub compensation: CompensationSpec,
    /// Command limits; default from the rig (stroke, velocity, force) with 200 m/s² and
    /// 200 kN/s.
    #[serde(default)]
    pub limits: Option<CommandLimits>,
    /// Supervisor thresholds.
    #[serde(default)]
    pub supervisor: SupervisorConfig,
    /// Cycles armed before running.
    #[serde(default = "default_arm_cycles")]
    pub arm_cycles: u64,
    /// Speed profile; default the run's constant speed.
    #[serde(default)]
    pub speed_profile: Vec<SpeedPoint>,
    /// Safe CW height \[m\]; default the static height where the train stands.
    #[serde(default)]
    pub safe_cw_height_m: Option<f64>,
    /// Safe force (displacement-in causality) \[N\].
    #[serde(default = "default_safe_force_n")]
    pub safe_force_n: f64,
}

fn default_rate_hz() -> f64 {
    2000.0
}
fn default_max_hz() -> f64 {
    50.0
}
fn default_arm_cycles() -> u64 {
    200
}
fn default_safe_force_n() -> f64 {
    0.0
}

impl Default for EmulateSpec {
    fn default() -> Self {
        Self {
            schema_version: EMULATE_SCHEMA_VERSION,
            run: None,
            rig: None,
            rate_hz: default_rate_hz(),
            duration_s: None,
            max_hz: default_max_hz(),
            augment_droppers: false,
            causality: Causality::default(),
            compensation: CompensationSpec::default(),
            limits: None,
            supervisor: SupervisorConfig::default(),
            arm_cycles: default_arm_cycles(),
            speed_profile: Vec::new(),
            safe_cw_height_m: None,
            safe_force_n: default_safe_force_n(),
        }
    }
}

/// A resolved emulation: the spec with its run and rig loaded.
#[derive(Debug, Clone)]
pub struct Emulation {
    /// The spec, with `run` and `rig` made absolute (as recorded for replay).
    pub spec: EmulateSpec,
    /// The run.
    pub run: Run,
    /// The rig.
    pub rig: RigConfig,
}

/// Reads a config file from disk, for [`EmulateSpec::resolve_with`].
///
/// # Errors
/// The file named, when it cannot be read.
pub fn read_config_file(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path)
        .map_err(|e| ConfigError::new(path, "", format!("cannot read file: {e}")))
}

impl EmulateSpec {
    /// Parses TOML text said to come from `path` (relative paths resolve against its folder).
    ///
    /// # Errors
    /// [`ConfigError`] naming the file and key.
    pub fn parse(path: &Path, text: &str) -> Result<Self, ConfigError> {
        let mut spec: Self = parse_toml(path, text)?;
        check_schema(path, spec.schema_version, EMULATE_SCHEMA_VERSION)?;
        for (key, p) in [("run", &spec.run), ("rig", &spec.rig)] {
            if p.as_ref().is_some_and(|p| p.as_os_str().is_empty()) {
                return Err(ConfigError::new(
                    path,
                    key,
                    "expected the path of a file, found an empty string",
                ));
            }
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let abs = |p: &PathBuf| {
            let j = dir.join(p);
            std::fs::canonicalize(&j).unwrap_or(j)
        };
        spec.run = spec.run.as_ref().map(abs);
        spec.rig = spec.rig.as_ref().map(abs);
        Ok(spec)
    }

    /// Loads `path`.
    ///
    /// # Errors
    /// [`ConfigError`] naming the file and key.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError::new(path, "", format!("cannot read file: {e}")))?;
        Self::parse(path, &text)
    }

    /// Loads the run and the rig and checks every value; `file` names the source in errors.
    ///
    /// # Errors
    /// [`ConfigError`] naming the file and key.
    pub fn resolve(&self, file: &Path) -> Result<Emulation, ConfigError> {
        let emulation = self.resolve_with(file, &read_config_file)?;
        self.check_new_run(&emulation, file)?;
        Ok(emulation)
    }

    /// The checks of a run about to start that a recorded one is not held to: a replay
    /// re-runs what was recorded, so a recording made before a check existed still replays
    /// (`resolve_with` alone).
    fn check_new_run(&self, emulation: &Emulation, file: &Path) -> Result<(), ConfigError> {
        let bad = |key: &str, msg: String| ConfigError::new(file, key, msg);
        check_arm_cycles(self.arm_cycles, self.rate_hz).map_err(|m| bad("arm_cycles", m))?;
        if self.compensation.invert_lag && self.causality == Causality::DisplacementIn {
            return Err(bad(
                "compensation.invert_lag",
                "expected false with causality = \"displacement_in\": the lag is inverted in the \
                 height set-point of force-in only"
                    .into(),
            ));
        }
        if self.duration_s.is_some() || !self.speed_profile.is_empty() {
            let key = if self.duration_s.is_some() {
                "duration_s"
            } else {
                "speed_profile"
            };
            emulation.check_stays_on_line().map_err(|m| bad(key, m))?;
        }
        Ok(())
    }

    /// As [`Self::resolve`], reading the run, the rig and the files the run names with
    /// `read` (a replay reads the copies its recording keeps), without the checks that only
    /// a new run is held to (the arming time, `invert_lag` with displacement-in, the running
    /// time on the line): a recording made before them still replays.
    ///
    /// # Errors
    /// [`ConfigError`] naming the file and key.
    pub fn resolve_with(
        &self,
        file: &Path,
        read: &dyn Fn(&Path) -> Result<String, ConfigError>,
    ) -> Result<Emulation, ConfigError> {
        let bad = |key: &str, msg: String| ConfigError::new(file, key, msg);
        if !(self.rate_hz.is_finite() && (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&self.rate_hz)) {
            return Err(bad(
                "rate_hz",
                format!(
                    "expected {MIN_RATE_HZ}–{MAX_RATE_HZ} Hz, found {}",
                    self.rate_hz
                ),
            ));
        }
        if !(self.max_hz.is_finite() && self.max_hz > 0.0 && self.max_hz <= MAX_CUT_OFF_HZ) {
            return Err(bad(
                "max_hz",
                format!(
                    "expected a cut-off above 0 and at most {MAX_CUT_OFF_HZ} Hz, found {}",
                    self.max_hz
                ),
            ));
        }
        if let Some(d) = self.duration_s {
            check_duration(d, self.rate_hz).map_err(|m| bad("duration_s", m))?;
        }
        if let Some(l) = &self.limits {
            l.validate().map_err(|m| bad("limits", m))?;
        }
        self.supervisor
            .validate()
            .map_err(|m| bad("supervisor", m))?;
        super::speed::SpeedProfile::from_points(&self.speed_profile)
            .map(|_| ())
            .or_else(|m| {
                if self.speed_profile.is_empty() {
                    Ok(())
                } else {
                    Err(m)
                }
            })
            .map_err(|m| bad("speed_profile", m))?;
        let mut run = match &self.run {
            Some(p) => RunSpec::parse_with(p, &read_referenced(file, "run", p, p, read)?, read)?,
            None => crate::reference::en50318::case("single_320")?,
        };
        run.time_step_s = 1.0 / self.rate_hz;
        let rig = match &self.rig {
            Some(p) => RigConfig::parse(p, &read_referenced(file, "rig", p, p, read)?)?,
            None => RigConfig::default(),
        };
        let emulation = Emulation {
            spec: self.clone(),
            run,
            rig,
        };
        emulation.check_against_rig(file)?;
        emulation.check_profile_speeds(file)?;
        self.check_rates(file)?;
        Ok(emulation)
    }

    /// The compensation's values and the supervisor's times at this rate.
    fn check_rates(&self, file: &Path) -> Result<(), ConfigError> {
        let bad = |key: &str, msg: String| ConfigError::new(file, key, msg);
        if let Some(a) = self.compensation.actuator {
            crate::rig::config::check_actuator(
                &crate::spec::Checker { file },
                "compensation.actuator",
                &a,
            )?;
        }
        if let Some(d) = self.compensation.extra_delay_s
            && !(d.is_finite() && (0.0..=MAX_DELAY_S).contains(&d))
        {
            return Err(bad(
                "compensation.extra_delay_s",
                format!("expected a delay of 0 to {MAX_DELAY_S} s, found {d}"),
            ));
        }
        // A watchdog or window longer than this is no watchdog: a rig silent for a second
        // must not be driven on (at low rates, 100 cycles: the defaults hold at any rate).
        let s = &self.supervisor;
        let second = (self.rate_hz.round() as u64).max(100);
        for (key, cycles) in [
            ("stale_after_cycles", s.stale_after_cycles),
            ("max_input_age_cycles", s.max_input_age_cycles),
        ] {
            if cycles > second {
                return Err(bad(
                    &format!("supervisor.{key}"),
                    format!(
                        "expected at most one second of cycles, or 100 ({second} at {} Hz), found {cycles}",
                        self.rate_hz
                    ),
                ));
            }
        }
        if s.anomaly_window_cycles > 60 * second {
            return Err(bad(
                "supervisor.anomaly_window_cycles",
                format!(
                    "expected at most a minute of cycles ({} at {} Hz), found {}",
                    60 * second,
                    self.rate_hz,
                    s.anomaly_window_cycles
                ),
            ));
        }
        let w = s.created_power_window_s;
        if !(1.0 / self.rate_hz..=MAX_CREATED_POWER_WINDOW_S).contains(&w) {
            return Err(bad(
                "supervisor.created_power_window_s",
                format!(
                    "expected one period ({} s) to {MAX_CREATED_POWER_WINDOW_S} s, found {w} s",
                    1.0 / self.rate_hz
                ),
            ));
        }
        Ok(())
    }
}

/// Highest modal cut-off \[Hz\]: the 0.25 m mesh resolves the wires' bending waves to a few
/// hundred hertz; above that a cut-off only adds modes of the mesh.
pub const MAX_CUT_OFF_HZ: f64 = 1000.0;

/// Lowest loop rate \[Hz\].
pub const MIN_RATE_HZ: f64 = 10.0;

/// Highest loop rate \[Hz\].
pub const MAX_RATE_HZ: f64 = 100_000.0;

/// Most running cycles of an emulation: the report keeps each cycle's force (16 bytes per
/// pantograph), so 20 million cycles (10 000 s at 2 kHz) is some 300 MB per pantograph.
pub const MAX_RUN_CYCLES: f64 = 2.0e7;

/// Longest arming phase \[s\]: the loop holds the static command while armed, so a longer
/// one is a typo, not a procedure (a rig that needs longer to settle stays idle before
/// connecting).
pub const MAX_ARM_S: f64 = 60.0;

/// Checks the cycles armed before running at `rate_hz`: at most [`MAX_ARM_S`] of them.
///
/// # Errors
/// The message says what was expected.
pub fn check_arm_cycles(arm_cycles: u64, rate_hz: f64) -> Result<(), String> {
    let max = (MAX_ARM_S * rate_hz).floor();
    if arm_cycles as f64 > max {
        return Err(format!(
            "expected at most {max:.0} cycles ({MAX_ARM_S} s at {rate_hz} Hz), found {arm_cycles}"
        ));
    }
    Ok(())
}

/// Checks a running time at `rate_hz`; the message says what was expected.
///
/// # Errors
/// Not finite and positive, or more than [`MAX_RUN_CYCLES`] cycles.
pub fn check_duration(duration_s: f64, rate_hz: f64) -> Result<(), String> {
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(format!("expected > 0, found {duration_s}"));
    }
    if duration_s * rate_hz > MAX_RUN_CYCLES {
        return Err(format!(
            "expected at most {MAX_RUN_CYCLES:.0} cycles ({:.0} s at {rate_hz} Hz), found {duration_s} s",
            MAX_RUN_CYCLES / rate_hz
        ));
    }
    Ok(())
}

/// Longest delay a compensation may cancel \[s\] (the rig's own delay has the same bound).
pub const MAX_DELAY_S: f64 = crate::rig::MAX_DELAY_S;

/// Longest window of the created-power check \[s\].
pub const MAX_CREATED_POWER_WINDOW_S: f64 = 10.0;

impl Emulation {
    /// The command limits and the safe values must lie within what the rig can do: the
    /// limiter is the last thing between the model and the actuator.
    fn check_against_rig(&self, file: &Path) -> Result<(), ConfigError> {
        let bad = |key: &str, msg: String| ConfigError::new(file, key, msg);
        let rig = &self.rig;
        let rig_file = self.spec.rig.as_ref().map_or_else(
            || "the built-in reference rig".to_string(),
            |p| p.display().to_string(),
        );
        // Force in, the actuator carries the contact wire: the line's height must be within
        // its stroke (the rig starts there).
        let h = self.run.line.contact_wire_height_m;
        if self.spec.causality == Causality::ForceIn
            && !(rig.stroke_min_m..=rig.stroke_max_m).contains(&h)
        {
            return Err(bad(
                "rig",
                format!(
                    "expected a rig whose stroke holds the line's contact-wire height {h} m: `stroke_min_m`…`stroke_max_m` = {}…{} m ({rig_file})",
                    rig.stroke_min_m, rig.stroke_max_m
                ),
            ));
        }
        let l = self.limits();
        for (key, value, rig_key, rig_value, above) in [
            (
                "cw_height_min_m",
                l.cw_height_min_m,
                "stroke_min_m",
                rig.stroke_min_m,
                false,
            ),
            (
                "cw_height_max_m",
                l.cw_height_max_m,
                "stroke_max_m",
                rig.stroke_max_m,
                true,
            ),
            (
                "velocity_max_mps",
                l.velocity_max_mps,
                "max_velocity_mps",
                rig.max_velocity_mps,
                true,
            ),
            (
                "acceleration_max_mps2",
                l.acceleration_max_mps2,
                "max_acceleration_mps2",
                rig.max_acceleration_mps2,
                true,
            ),
            (
                "force_max_n",
                l.force_max_n,
                "max_force_n",
                rig.max_force_n,
                true,
            ),
        ] {
            let outside = if above {
                value > rig_value
            } else {
                value < rig_value
            };
            if outside {
                return Err(bad(
                    &format!("limits.{key}"),
                    format!(
                        "expected a limit within the rig's `{rig_key}` = {rig_value} ({rig_file}), found {value}"
                    ),
                ));
            }
        }
        if let Some(h) = self.spec.safe_cw_height_m
            && !(h.is_finite() && (l.cw_height_min_m..=l.cw_height_max_m).contains(&h))
        {
            return Err(bad(
                "safe_cw_height_m",
                format!(
                    "expected a height within the command limits, {} to {} m, found {h}",
                    l.cw_height_min_m, l.cw_height_max_m
                ),
            ));
        }
        let f = self.spec.safe_force_n;
        if !(f.is_finite() && (0.0..=l.force_max_n).contains(&f)) {
            return Err(bad(
                "safe_force_n",
                format!(
                    "expected a force within the command limits, 0 to {} N, found {f}",
                    l.force_max_n
                ),
            ));
        }
        Ok(())
    }

    /// Every speed of the profile below the contact wire's wave speed, as the run's own speed
    /// must be: at it the wire's response ahead of the head is unbounded (a moving load at the
    /// critical speed), and the model's results mean nothing.
    fn check_profile_speeds(&self, file: &Path) -> Result<(), ConfigError> {
        let c_mps = self.run.line.contact.wave_speed_mps();
        for (i, p) in self.spec.speed_profile.iter().enumerate() {
            if crate::model::kmh_to_mps(p.speed_kmh) >= c_mps {
                return Err(ConfigError::new(
                    file,
                    format!("speed_profile[{i}].speed_kmh"),
                    format!(
                        "expected a speed below the contact-wire wave speed ({:.1} km/h), found {}",
                        c_mps * 3.6,
                        p.speed_kmh
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks that every pantograph stays on the line for the running time
    /// ([`Self::duration_s`]) at the speed profile (or the run's constant speed), with the
    /// 1 m margin [`crate::spec::run::Run::check_geometry`] keeps: the loop would otherwise
    /// end the run early, at the line's end, instead of running the time asked for.
    ///
    /// # Errors
    /// The longest running time the line allows, and why.
    pub fn check_stays_on_line(&self) -> Result<(), String> {
        let profile = if self.spec.speed_profile.is_empty() {
            super::speed::SpeedProfile::constant(self.run.speed_mps)
        } else {
            super::speed::SpeedProfile::from_points(&self.spec.speed_profile)?
        };
        let lead_start_m = self
            .run
            .start_positions_m()
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        let length_m = self.run.line.length_m();
        let room_m = length_m - 1.0 - lead_start_m;
        let duration_s = self.duration_s();
        // One cycle more than the time asked: the last step moves the train once more.
        let end_s = duration_s + 1.0 / self.spec.rate_hz;
        if profile.distance_m(end_s) <= room_m {
            return Ok(());
        }
        // The distance is non-decreasing in time (speeds ≥ 0): bisect for the last time
        // that fits.
        let (mut lo, mut hi) = (0.0, end_s);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if profile.distance_m(mid) <= room_m {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let max_s = (lo - 1.0 / self.spec.rate_hz).max(0.0);
        Err(format!(
            "expected at most {max_s:.2} s: running {duration_s} s, the leading pantograph \
             (starting at {lead_start_m:.1} m) would reach {:.1} m of the {length_m:.1} m line \
             (shorten the run, slow the train, or lengthen the line)",
            lead_start_m + profile.distance_m(end_s)
        ))
    }

    /// The warning for the emulation's speed (the profile's fastest point, or the run's
    /// constant speed) at or above 70 % of the contact wire's wave speed
    /// ([`crate::spec::run::wave_speed_warning`]), naming the file and key; `file` names this
    /// config. (Speeds at or above the wave speed are refused: the run's by the run, the
    /// profile's by [`EmulateSpec::resolve`].)
    pub fn speed_warning(&self, file: &Path) -> Option<String> {
        // With a profile, its fastest point; else the run's constant speed.
        let fastest = (0..self.spec.speed_profile.len())
            .max_by(|&i, &j| {
                let v = |k: usize| self.spec.speed_profile[k].speed_kmh;
                v(i).total_cmp(&v(j))
            })
            .map(|i| {
                (
                    format!("{}: key `speed_profile[{i}].speed_kmh`", file.display()),
                    crate::model::kmh_to_mps(self.spec.speed_profile[i].speed_kmh),
                )
            });
        let (key, speed_mps) = fastest.unwrap_or_else(|| {
            let run = self
                .spec
                .run
                .as_ref()
                .map_or_else(|| "<built-in run>".to_string(), |p| p.display().to_string());
            (format!("{run}: key `speed_kmh`"), self.run.speed_mps)
        });
        let wave_speed_mps = self.run.line.contact.wave_speed_mps();
        crate::spec::run::wave_speed_warning(speed_mps, wave_speed_mps)
            .map(|w| format!("{key}: {w}"))
    }

    /// Loop period \[ns\].
    pub fn period_ns(&self) -> u64 {
        (1e9 / self.spec.rate_hz).round() as u64
    }

    /// Running time \[s\].
    pub fn duration_s(&self) -> f64 {
        self.spec
            .duration_s
            .unwrap_or_else(|| self.run.duration_s().min(10.0))
    }

    /// The command limits (the spec's, or the rig's).
    pub fn limits(&self) -> CommandLimits {
        self.spec.limits.unwrap_or(CommandLimits {
            cw_height_min_m: self.rig.stroke_min_m,
            cw_height_max_m: self.rig.stroke_max_m,
            velocity_max_mps: self.rig.max_velocity_mps,
            acceleration_max_mps2: self.rig.max_acceleration_mps2,
            force_max_n: self.rig.max_force_n,
            force_rate_max_n_per_s: 2e5,
        })
    }

    /// The predictor model, if compensation is on.
    pub fn compensation(&self) -> Option<PredictorModel> {
        let c = self.spec.compensation;
        if !c.enabled {
            return None;
        }
        let a = c.actuator.unwrap_or(self.rig.actuator);
        Some(PredictorModel {
            delay_s: a.delay_s + c.extra_delay_s.unwrap_or(1.0 / self.spec.rate_hz),
            bandwidth_hz: a.bandwidth_hz,
            damping_ratio: a.damping_ratio,
            invert_lag: c.invert_lag,
        })
    }
}
