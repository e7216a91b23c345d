//! `configs/pantographs/*.toml`: the pantograph config and its validation into [`Pantograph`].

use super::error::{Checker, ConfigError, check_schema, parse_toml, read_toml};
use super::plausible as p;
use crate::model::{LumpedMass, Pantograph, StaticUplift};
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
                stiffness_below_n_per_m: c.non_negative_in(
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
        })
    }
}
