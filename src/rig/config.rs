//! `configs/rigs/*.toml`: the simulated test rig (actuator, limits, load cell), and its
//! validation. Same conventions as [`crate::spec`]: `deny_unknown_fields`, unit-suffixed keys,
//! `schema_version`, errors that name the file and the key.

use super::actuator::{ActuatorDynamics, ActuatorError};
use crate::model::Pantograph;
use crate::spec::plausible as p;
use crate::spec::{Checker, ConfigError, check_schema, parse_toml, read_toml};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Schema version of rig files this build reads.
pub const RIG_SCHEMA_VERSION: u32 = 1;

/// A test rig. Every key but `schema_version` may be left out of a file and then takes the
/// value of [`RigConfig::default`] (the reference rig); an `[actuator]` table, if present,
/// must give all three of its fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigConfig {
    /// Must equal [`RIG_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Lower stop of the actuator tip, absolute height above rail \[m\].
    #[serde(default = "defaults::stroke_min_m")]
    pub stroke_min_m: f64,
    /// Upper stop of the actuator tip, absolute height above rail \[m\].
    #[serde(default = "defaults::stroke_max_m")]
    pub stroke_max_m: f64,
    /// Largest tip speed of the position actuator [m/s].
    #[serde(default = "defaults::max_velocity_mps")]
    pub max_velocity_mps: f64,
    /// Largest set-point acceleration the position actuator accepts [m/s²]: the emulator's
    /// default limit on the second difference of its CW height command.
    #[serde(default = "defaults::max_acceleration_mps2")]
    pub max_acceleration_mps2: f64,
    /// Largest force magnitude of the force actuator (displacement-in causality) \[N\].
    #[serde(default = "defaults::max_force_n")]
    pub max_force_n: f64,
    /// Mass between the load cell and the contact with the head (the tip) \[kg\].
    #[serde(default = "defaults::interface_mass_kg")]
    pub interface_mass_kg: f64,
    /// Add interface mass × measured tip acceleration to the load-cell force.
    #[serde(default = "defaults::inertia_correction")]
    pub inertia_correction: bool,
    /// Standard deviation of the Gaussian load-cell noise \[N\].
    #[serde(default = "defaults::load_cell_noise_std_n")]
    pub load_cell_noise_std_n: f64,
    /// Seed of the load-cell noise (same seed, same noise).
    #[serde(default = "defaults::noise_seed")]
    pub noise_seed: u64,
    /// Penalty contact stiffness between tip and head [N/m]; default: the pantograph's
    /// `contact_stiffness_n_per_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_stiffness_n_per_m: Option<f64>,
    /// Actuator dynamics (delay and low-pass), for either causality.
    #[serde(default = "defaults::actuator")]
    pub actuator: ActuatorDynamics,
}

/// The reference rig's values (see `configs/rigs/reference-rig.toml` for their sources).
mod defaults {
    use super::ActuatorDynamics;

    pub fn stroke_min_m() -> f64 {
        5.0
    }
    pub fn stroke_max_m() -> f64 {
        5.6
    }
    pub fn max_velocity_mps() -> f64 {
        1.0
    }
    pub fn max_acceleration_mps2() -> f64 {
        200.0
    }
    pub fn max_force_n() -> f64 {
        1000.0
    }
    pub fn interface_mass_kg() -> f64 {
        1.0
    }
    pub fn inertia_correction() -> bool {
        true
    }
    pub fn load_cell_noise_std_n() -> f64 {
        0.5
    }
    pub fn noise_seed() -> u64 {
        1
    }
    pub fn actuator() -> ActuatorDynamics {
        ActuatorDynamics {
            delay_s: 2e-3,
            bandwidth_hz: 40.0,
            damping_ratio: 0.7,
        }
    }
}

impl Default for RigConfig {
    /// The reference rig (a typical servo-hydraulic rig; assumptions): 2 ms delay, 40 Hz,
    /// ζ = 0.7, stroke 5.0–5.6 m, 1 m/s, 200 m/s² set-point acceleration, 1 kN, 1 kg interface mass with inertia correction,
    /// 0.5 N load-cell noise (seed 1), the pantograph's contact stiffness.
    fn default() -> Self {
        Self {
            schema_version: RIG_SCHEMA_VERSION,
            stroke_min_m: defaults::stroke_min_m(),
            stroke_max_m: defaults::stroke_max_m(),
            max_velocity_mps: defaults::max_velocity_mps(),
            max_acceleration_mps2: defaults::max_acceleration_mps2(),
            max_force_n: defaults::max_force_n(),
            interface_mass_kg: defaults::interface_mass_kg(),
            inertia_correction: defaults::inertia_correction(),
            load_cell_noise_std_n: defaults::load_cell_noise_std_n(),
            noise_seed: defaults::noise_seed(),
            contact_stiffness_n_per_m: None,
            actuator: defaults::actuator(),
        }
    }
}

impl RigConfig {
    /// Reads and validates a rig file.
    ///
    /// # Errors
    ///
    /// [`ConfigError`] naming the file and the key: unreadable file, TOML syntax, unknown or
    /// mistyped key, wrong `schema_version`, or a value out of range.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let rig: Self = read_toml(path)?;
        rig.validate(path)?;
        Ok(rig)
    }

    /// Parses and validates rig TOML text said to come from `path`.
    ///
    /// # Errors
    ///
    /// As [`RigConfig::load`].
    pub fn parse(path: &Path, text: &str) -> Result<Self, ConfigError> {
        let rig: Self = parse_toml(path, text)?;
        rig.validate(path)?;
        Ok(rig)
    }

    /// Checks every value; `file` names the source in errors (`<built-in>` for a config
    /// built in code).
    ///
    /// # Errors
    ///
    /// [`ConfigError`] naming the first invalid key.
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        check_schema(file, self.schema_version, RIG_SCHEMA_VERSION)?;
        let c = Checker { file };
        c.finite_in("stroke_min_m", self.stroke_min_m, &p::HEIGHT_ABOVE_RAIL_M)?;
        c.finite_in("stroke_max_m", self.stroke_max_m, &p::HEIGHT_ABOVE_RAIL_M)?;
        if self.stroke_max_m <= self.stroke_min_m {
            return Err(c.fail(
                "stroke_max_m",
                format!(
                    "expected a height above stroke_min_m = {} m, found {} m",
                    self.stroke_min_m, self.stroke_max_m
                ),
            ));
        }
        c.positive_in(
            "max_velocity_mps",
            self.max_velocity_mps,
            &p::RIG_VELOCITY_MPS,
        )?;
        c.positive_in(
            "max_acceleration_mps2",
            self.max_acceleration_mps2,
            &p::RIG_ACCELERATION_MPS2,
        )?;
        c.positive_in("max_force_n", self.max_force_n, &p::RIG_FORCE_N)?;
        c.non_negative_in(
            "interface_mass_kg",
            self.interface_mass_kg,
            &p::INTERFACE_MASS_KG,
        )?;
        c.non_negative_in(
            "load_cell_noise_std_n",
            self.load_cell_noise_std_n,
            &p::LOAD_CELL_NOISE_STD_N,
        )?;
        if let Some(k) = self.contact_stiffness_n_per_m {
            c.positive_in(
                "contact_stiffness_n_per_m",
                k,
                &p::CONTACT_STIFFNESS_N_PER_M,
            )?;
        }
        check_actuator(&c, "actuator", &self.actuator)
    }

    /// The contact stiffness this rig uses with pantograph `p` [N/m].
    pub fn contact_stiffness_for(&self, p: &Pantograph) -> f64 {
        self.contact_stiffness_n_per_m
            .unwrap_or(p.contact_stiffness_n_per_m)
    }
}

/// Checks an actuator model of a config under the key `prefix` (`actuator`, or the emulator's
/// `compensation.actuator`): [`ActuatorDynamics::validate`], then the plausible bandwidth and
/// damping ratio, so that both files refuse the same actuators.
///
/// # Errors
///
/// [`ConfigError`] naming `prefix.field`.
pub(crate) fn check_actuator(
    c: &Checker<'_>,
    prefix: &str,
    a: &ActuatorDynamics,
) -> Result<(), ConfigError> {
    a.validate().map_err(|e: ActuatorError| {
        c.fail(
            &format!("{prefix}.{}", e.field),
            format!("expected {}, found {}", e.expected, e.found),
        )
    })?;
    c.plausible(
        &format!("{prefix}.bandwidth_hz"),
        a.bandwidth_hz,
        &p::ACTUATOR_BANDWIDTH_HZ,
    )?;
    c.plausible(
        &format!("{prefix}.damping_ratio"),
        a.damping_ratio,
        &p::ACTUATOR_DAMPING_RATIO,
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<RigConfig, ConfigError> {
        RigConfig::parse(Path::new("rig.toml"), text)
    }

    #[test]
    fn shipped_reference_rig_is_the_default() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/rigs/reference-rig.toml");
        let rig = RigConfig::load(&path).unwrap();
        assert_eq!(rig, RigConfig::default());
    }

    #[test]
    fn omitted_keys_take_the_defaults() {
        assert_eq!(parse("schema_version = 1").unwrap(), RigConfig::default());
        let rig = parse(
            "schema_version = 1\ncontact_stiffness_n_per_m = 8e4\n\
             [actuator]\ndelay_s = 0.0\nbandwidth_hz = 1000.0\ndamping_ratio = 0.7\n",
        )
        .unwrap();
        assert_eq!(rig.contact_stiffness_n_per_m, Some(8e4));
        assert_eq!(rig.actuator.bandwidth_hz, 1000.0);
    }

    #[test]
    fn round_trips_through_toml() {
        let rig = RigConfig {
            contact_stiffness_n_per_m: Some(6e4),
            noise_seed: 42,
            ..RigConfig::default()
        };
        let text = toml::to_string(&rig).unwrap();
        assert_eq!(parse(&text).unwrap(), rig);
    }

    #[test]
    fn errors_name_file_and_key() {
        let cases = [
            ("schema_version = 2", "schema_version"),
            ("schema_version = 1\nstroke_max_m = 4.0", "stroke_max_m"),
            (
                "schema_version = 1\nmax_velocity_mps = 0.0",
                "max_velocity_mps",
            ),
            (
                "schema_version = 1\nmax_acceleration_mps2 = -5.0",
                "max_acceleration_mps2",
            ),
            (
                "schema_version = 1\nload_cell_noise_std_n = -1.0",
                "load_cell_noise_std_n",
            ),
            (
                "schema_version = 1\ncontact_stiffness_n_per_m = 0.0",
                "contact_stiffness_n_per_m",
            ),
            ("schema_version = 1\nstroke_min = 5.0", "stroke_min"),
            (
                "schema_version = 1\n[actuator]\ndelay_s = -0.001\nbandwidth_hz = 40.0\n\
                 damping_ratio = 0.7",
                "actuator.delay_s",
            ),
            (
                "schema_version = 1\n[actuator]\ndelay_s = 0.002\nbandwidth_hz = 40.0",
                "actuator.damping_ratio",
            ),
            ("stroke_min_m = 5.0", "schema_version"),
        ];
        for (text, key) in cases {
            let e = parse(text).unwrap_err();
            assert_eq!(e.key, key, "{text}: {e}");
            let shown = e.to_string();
            assert!(shown.starts_with("rig.toml: "), "{shown}");
        }
    }

    #[test]
    fn contact_stiffness_defaults_to_the_pantograph() {
        let p = crate::reference::en50318::pantograph().unwrap();
        let rig = RigConfig::default();
        assert_eq!(rig.contact_stiffness_for(&p), p.contact_stiffness_n_per_m);
        let rig = RigConfig {
            contact_stiffness_n_per_m: Some(1e5),
            ..rig
        };
        assert_eq!(rig.contact_stiffness_for(&p), 1e5);
    }
}
