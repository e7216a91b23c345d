//! `configs/pantographs/*.toml`: the pantograph config and its validation into [`Pantograph`].

use super::error::{Checker, ConfigError, check_schema, parse_toml, read_toml};
use super::plausible as p;
use crate::model::{ContactForceControl, LumpedMass, Pantograph, StaticUplift};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Schema version of pantograph files this build reads.
pub const PANTOGRAPH_SCHEMA_VERSION: u32 = 1;

/// A pantograph config as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PantographSpec {
    /// Must equal [`PANTOGRAPH_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Human-readable name.
    pub name: String,
    /// Penalty contact stiffness [N/m].
    pub contact_stiffness_n_per_m: f64,
    /// Masses from the head downwards.
    pub masses: Vec<MassSpec>,
    /// Static uplift.
    pub static_uplift: UpliftSpec,
    /// Active contact-force control (absent: a passive pantograph).
    #[serde(default)]
    pub control: Option<ControlSpec>,
}

/// An active pantograph's contact-force controller as written in TOML (`[control]`; see
/// [`ContactForceControl`] for the law).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// Name of the mass the actuator pushes.
    pub acts_on: String,
    /// Contact force to hold \[N\] (default: the static contact force at the run's speed).
    pub reference_n: Option<f64>,
    /// Proportional gain (N of actuator force per N of force error).
    pub proportional: f64,
    /// Integral gain [1/s].
    #[serde(default)]
    pub integral_per_s: f64,
    /// Derivative gain \[s\].
    #[serde(default)]
    pub derivative_s: f64,
    /// Cut-off of the first-order low-pass on the measured contact force \[Hz\].
    pub measurement_cutoff_hz: f64,
    /// Time constant of the actuator's first-order lag \[s\] (default 0: ideal).
    #[serde(default)]
    pub actuator_time_constant_s: f64,
    /// Largest actuator force, up or down \[N\].
    pub max_force_n: f64,
}

/// One mass as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MassSpec {
    /// Name.
    pub name: String,
    /// Mass \[kg\].
    pub mass_kg: f64,
    /// Spring to the next mass below (or the roof) [N/m].
    pub stiffness_below_n_per_m: f64,
    /// Damper to the next mass below (or the roof) [N·s/m].
    #[serde(default)]
    pub damping_below_n_s_per_m: f64,
    /// Aerodynamic coefficient [N·s²/m²] (force c·v², v in m/s).
    #[serde(default)]
    pub aero_coefficient_n_s2_per_m2: f64,
}

/// Static uplift as written in TOML: `constant_n` alone, or `a_n` and `b_n_per_kmh2`
/// (F = a + b·v², v in km/h).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct UpliftSpec {
    /// Constant uplift \[N\].
    pub constant_n: Option<f64>,
    /// a of F = a + b·v² \[N\].
    pub a_n: Option<f64>,
    /// b of F = a + b·v² [N/(km/h)²].
    pub b_n_per_kmh2: Option<f64>,
    /// Name of the mass it acts on (default: the lowest mass).
    pub applied_to: Option<String>,
}

impl PantographSpec {
    /// Reads and validates a pantograph file.
    pub fn load(path: &Path) -> Result<Pantograph, ConfigError> {
        let spec: PantographSpec = read_toml(path)?;
        spec.validate(path)
    }

    /// Parses and validates pantograph TOML text said to come from `path`.
    pub fn parse(path: &Path, text: &str) -> Result<Pantograph, ConfigError> {
        let spec: PantographSpec = parse_toml(path, text)?;
        spec.validate(path)
    }

    /// Validates the spec; `file` names the source in errors.
    pub fn validate(&self, file: &Path) -> Result<Pantograph, ConfigError> {
        check_schema(file, self.schema_version, PANTOGRAPH_SCHEMA_VERSION)?;
        let c = Checker { file };
        if self.masses.is_empty() {
            return Err(c.fail("masses", "expected at least one mass (the head)"));
        }
        let mut masses = Vec::with_capacity(self.masses.len());
        for (i, m) in self.masses.iter().enumerate() {
            let key = |k: &str| format!("masses[{i}].{k}");
            if masses.iter().any(|x: &LumpedMass| x.name == m.name) {
                return Err(c.fail(
                    &key("name"),
                    format!("expected a unique name, `{}` appears twice", m.name),
                ));
            }
            masses.push(LumpedMass {
                name: m.name.clone(),
                mass_kg: c.positive_in(&key("mass_kg"), m.mass_kg, &p::PANTOGRAPH_MASS_KG)?,
                // Zero anywhere leaves the masses above it without a static pose (the
                // chain's stiffness matrix is singular).
                stiffness_below_n_per_m: c.positive_in(
                    &key("stiffness_below_n_per_m"),
                    m.stiffness_below_n_per_m,
                    &p::PANTOGRAPH_STIFFNESS_N_PER_M,
                )?,
                damping_below_n_s_per_m: c.non_negative_in(
                    &key("damping_below_n_s_per_m"),
                    m.damping_below_n_s_per_m,
                    &p::PANTOGRAPH_DAMPING_N_S_PER_M,
                )?,
                aero_coefficient_n_s2_per_m2: c.finite_in(
                    &key("aero_coefficient_n_s2_per_m2"),
                    m.aero_coefficient_n_s2_per_m2,
                    &p::AERO_COEFFICIENT_N_S2_PER_M2,
                )?,
            });
        }
        let u = &self.static_uplift;
        let (constant_n, b_kmh) = match (u.constant_n, u.a_n, u.b_n_per_kmh2) {
            (Some(f), None, None) => (
                c.finite_in("static_uplift.constant_n", f, &p::UPLIFT_FORCE_N)?,
                0.0,
            ),
            (None, Some(a), Some(b)) => (
                c.finite_in("static_uplift.a_n", a, &p::UPLIFT_FORCE_N)?,
                c.finite_in(
                    "static_uplift.b_n_per_kmh2",
                    b,
                    &p::UPLIFT_SPEED_COEFFICIENT_N_PER_KMH2,
                )?,
            ),
            _ => {
                return Err(c.fail(
                    "static_uplift",
                    "expected either `constant_n` alone, or `a_n` and `b_n_per_kmh2` together",
                ));
            }
        };
        let applied_to = match &u.applied_to {
            None => masses.len() - 1,
            Some(name) => masses.iter().position(|m| &m.name == name).ok_or_else(|| {
                let names: Vec<&str> = masses.iter().map(|m| m.name.as_str()).collect();
                c.fail(
                    "static_uplift.applied_to",
                    format!("expected one of the mass names {names:?}, found `{name}`"),
                )
            })?,
        };
        let control = match &self.control {
            None => None,
            Some(k) => Some(ContactForceControl {
                acts_on: masses
                    .iter()
                    .position(|m| m.name == k.acts_on)
                    .ok_or_else(|| {
                        let names: Vec<&str> = masses.iter().map(|m| m.name.as_str()).collect();
                        c.fail(
                            "control.acts_on",
                            format!(
                                "expected one of the mass names {names:?}, found `{}`",
                                k.acts_on
                            ),
                        )
                    })?,
                reference_n: match k.reference_n {
                    None => None,
                    Some(f) => {
                        Some(c.positive_in("control.reference_n", f, &p::CONTROL_FORCE_N)?)
                    }
                },
                proportional: c.non_negative_in(
                    "control.proportional",
                    k.proportional,
                    &p::CONTROL_PROPORTIONAL_GAIN,
                )?,
                integral_per_s: c.non_negative_in(
                    "control.integral_per_s",
                    k.integral_per_s,
                    &p::CONTROL_INTEGRAL_GAIN_PER_S,
                )?,
                derivative_s: c.non_negative_in(
                    "control.derivative_s",
                    k.derivative_s,
                    &p::CONTROL_DERIVATIVE_GAIN_S,
                )?,
                measurement_cutoff_hz: c.positive_in(
                    "control.measurement_cutoff_hz",
                    k.measurement_cutoff_hz,
                    &p::CONTROL_CUTOFF_HZ,
                )?,
                actuator_time_constant_s: c.non_negative_in(
                    "control.actuator_time_constant_s",
                    k.actuator_time_constant_s,
                    &p::CONTROL_TIME_CONSTANT_S,
                )?,
                max_force_n: c.positive_in(
                    "control.max_force_n",
                    k.max_force_n,
                    &p::CONTROL_FORCE_N,
                )?,
            }),
        };
        Ok(Pantograph {
            name: self.name.clone(),
            masses,
            uplift: StaticUplift {
                constant_n,
                // b·v_kmh² = b·(3.6·v)²
                speed_coefficient_n_s2_per_m2: b_kmh * 3.6 * 3.6,
                applied_to,
            },
            contact_stiffness_n_per_m: c.positive_in(
                "contact_stiffness_n_per_m",
                self.contact_stiffness_n_per_m,
                &p::CONTACT_STIFFNESS_N_PER_M,
            )?,
            control,
        })
    }
}
