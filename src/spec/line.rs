//! `configs/lines/*.toml`: the line config and its validation into [`Line`].

use super::error::{Checker, ConfigError, check_schema, parse_toml, read_toml};
use super::plausible::{self as p, readable};
use crate::model::{
    Anchoring, DropperStiffness, Line, MessengerSupport, SteadyArm, SteadyArmStatic, Wire,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Schema version of line files this build reads.
pub const LINE_SCHEMA_VERSION: u32 = 1;

/// A line config as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// Must equal [`LINE_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Human-readable name.
    pub name: String,
    /// Contact wire.
    pub contact_wire: WireSpec,
    /// Messenger wire.
    pub messenger_wire: WireSpec,
    /// Spans.
    pub spans: SpansSpec,
    /// Droppers, the same in every span.
    pub droppers: DroppersSpec,
    /// Steady arms.
    pub steady_arm: SteadyArmSpec,
    /// Messenger supports.
    pub messenger_support: MessengerSupportSpec,
    /// Geometry.
    pub geometry: GeometrySpec,
    /// Structural damping.
    pub damping: DampingSpec,
    /// End anchoring.
    #[serde(default)]
    pub ends: EndsSpec,
    /// Mesh.
    #[serde(default)]
    pub mesh: MeshSpec,
}

/// A wire as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WireSpec {
    /// Tension \[N\].
    pub tension_n: f64,
    /// Mass per length [kg/m].
    pub line_density_kg_per_m: f64,
    /// EA \[N\].
    pub axial_stiffness_n: f64,
    /// EI [N·m²].
    pub bending_stiffness_n_m2: f64,
}

/// Spans: either `count` spans of `length_m`, or explicit `lengths_m`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpansSpec {
    /// Number of spans (with `length_m`).
    pub count: Option<usize>,
    /// Uniform span length \[m\] (with `count`).
    pub length_m: Option<f64>,
    /// Explicit span lengths \[m\] (instead of `count` and `length_m`). Every span takes the
    /// same `droppers.positions_m` from its first support (not scaled to its length), so in a
    /// longer span the gap after the last dropper grows.
    pub lengths_m: Option<Vec<f64>>,
}

/// Droppers as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DroppersSpec {
    /// Positions from the span's first support \[m\].
    pub positions_m: Vec<f64>,
    /// Design pre-sag of the contact wire at each dropper \[m\].
    pub presag_m: Vec<f64>,
    /// Axial rigidity EA \[N\] (stiffness EA / length); exclusive with `stiffness_n_per_m`.
    pub axial_stiffness_n: Option<f64>,
    /// Fixed axial stiffness [N/m]; exclusive with `axial_stiffness_n`.
    pub stiffness_n_per_m: Option<f64>,
    /// Mass per length [kg/m].
    pub line_density_kg_per_m: f64,
    /// Clamp mass on the contact wire \[kg\].
    pub clamp_mass_contact_kg: f64,
    /// Clamp mass on the messenger wire \[kg\].
    pub clamp_mass_messenger_kg: f64,
}

/// Static role of the steady arm, as written in TOML.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SteadyArmStaticSpec {
    /// See [`SteadyArmStatic::NoLoad`].
    NoLoad,
    /// See [`SteadyArmStatic::HoldsDesignHeight`].
    HoldsDesignHeight,
}

/// Steady arm as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SteadyArmSpec {
    /// Length \[m\].
    pub length_m: f64,
    /// Mass \[kg\]; exclusive with `line_density_kg_per_m`.
    pub mass_kg: Option<f64>,
    /// Mass per length [kg/m]; exclusive with `mass_kg`.
    pub line_density_kg_per_m: Option<f64>,
    /// Vertical stiffness [N/m]. When absent it is derived from the stagger pull:
    /// k = (4·T_cw·stagger / span) / length.
    pub vertical_stiffness_n_per_m: Option<f64>,
    /// Optional vertical damper [N·s/m].
    #[serde(default)]
    pub vertical_damping_n_s_per_m: f64,
    /// Static role (default `no_load`).
    #[serde(default = "default_static_load")]
    pub static_load: SteadyArmStaticSpec,
}

fn default_static_load() -> SteadyArmStaticSpec {
    SteadyArmStaticSpec::NoLoad
}

/// Messenger support as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MessengerSupportSpec {
    /// Stiffness [N/m].
    pub stiffness_n_per_m: f64,
    /// Damping [N·s/m].
    #[serde(default)]
    pub damping_n_s_per_m: f64,
}

/// Geometry as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// System height at the supports \[m\].
    pub encumbrance_m: f64,
    /// Stagger \[m\].
    pub stagger_m: f64,
    /// Design contact-wire height \[m\] (default 5.3 m).
    #[serde(default = "default_cw_height")]
    pub contact_wire_height_m: f64,
}

fn default_cw_height() -> f64 {
    5.3
}

/// Rayleigh damping as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// α [1/s].
    pub rayleigh_alpha_per_s: f64,
    /// β \[s\].
    pub rayleigh_beta_s: f64,
}

/// End anchoring, as written in TOML.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum AnchoringSpec {
    /// Vertical displacement fixed (default).
    #[default]
    Pinned,
    /// Displacement and rotation fixed.
    Clamped,
}

/// Ends as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct EndsSpec {
    /// Anchoring of both wires at both ends.
    #[serde(default)]
    pub anchoring: AnchoringSpec,
}

/// Mesh as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Target element length \[m\] (default 0.25 m).
    #[serde(default = "default_element_length")]
    pub target_element_length_m: f64,
}

impl Default for MeshSpec {
    fn default() -> Self {
        Self {
            target_element_length_m: default_element_length(),
        }
    }
}

fn default_element_length() -> f64 {
    0.25
}

impl LineSpec {
    /// Reads and validates a line file.
    pub fn load(path: &Path) -> Result<Line, ConfigError> {
        let spec: LineSpec = read_toml(path)?;
        spec.validate(path)
    }

    /// Parses and validates line TOML text said to come from `path`.
    pub fn parse(path: &Path, text: &str) -> Result<Line, ConfigError> {
        let spec: LineSpec = parse_toml(path, text)?;
        spec.validate(path)
    }

    /// Validates the spec into a [`Line`]; `file` names the source in errors.
    pub fn validate(&self, file: &Path) -> Result<Line, ConfigError> {
        check_schema(file, self.schema_version, LINE_SCHEMA_VERSION)?;
        let c = Checker { file };
        let contact = wire(&c, "contact_wire", &self.contact_wire)?;
        let messenger = wire(&c, "messenger_wire", &self.messenger_wire)?;

        let span_lengths_m = match (&self.spans.lengths_m, self.spans.count, self.spans.length_m) {
            (Some(list), None, None) => {
                if list.is_empty() {
                    return Err(c.fail("spans.lengths_m", "expected at least one span length"));
                }
                c.plausible("spans.lengths_m", list.len() as f64, &p::SPAN_COUNT)?;
                for (i, l) in list.iter().enumerate() {
                    c.positive_in(&format!("spans.lengths_m[{i}]"), *l, &p::SPAN_LENGTH_M)?;
                }
                list.clone()
            }
            (None, Some(n), Some(l)) => {
                if n == 0 {
                    return Err(c.fail("spans.count", "expected at least 1 span, found 0"));
                }
                c.plausible("spans.count", n as f64, &p::SPAN_COUNT)?;
                vec![c.positive_in("spans.length_m", l, &p::SPAN_LENGTH_M)?; n]
            }
            _ => {
                return Err(c.fail(
                    "spans",
                    "expected either `count` and `length_m`, or `lengths_m` alone",
                ));
            }
        };
        let shortest_span = span_lengths_m.iter().cloned().fold(f64::INFINITY, f64::min);

        let d = &self.droppers;
        if d.positions_m.is_empty() {
            return Err(c.fail(
                "droppers.positions_m",
                "expected at least one dropper per span",
            ));
        }
        if d.presag_m.len() != d.positions_m.len() {
            return Err(c.fail(
                "droppers.presag_m",
                format!(
                    "expected one pre-sag per dropper ({} values), found {}",
                    d.positions_m.len(),
                    d.presag_m.len()
                ),
            ));
        }
        let mut prev = 0.0;
        for (i, x) in d.positions_m.iter().enumerate() {
            let key = format!("droppers.positions_m[{i}]");
            c.positive(&key, *x)?;
            if *x <= prev && i > 0 {
                return Err(c.fail(
                    &key,
                    format!("expected positions in increasing order, found {x} after {prev}"),
                ));
            }
            if i > 0 && !p::DROPPER_SPACING_M.contains(x - prev) {
                return Err(c.fail(
                    &key,
                    format!(
                        "expected {} from the previous dropper, found {} ({x} after {prev})",
                        p::DROPPER_SPACING_M.expectation(),
                        readable(x - prev)
                    ),
                ));
            }
            if *x >= shortest_span {
                return Err(c.fail(&key, format!("expected a position inside the shortest span (< {shortest_span} m), found {x}")));
            }
            prev = *x;
        }
        c.positive_in(
            "geometry.encumbrance_m",
            self.geometry.encumbrance_m,
            &p::ENCUMBRANCE_M,
        )?;
        for (i, s) in d.presag_m.iter().enumerate() {
            let key = format!("droppers.presag_m[{i}]");
            let s = c.finite(&key, *s)?;
            if s.abs() >= self.geometry.encumbrance_m {
                return Err(c.fail(
                    &key,
                    format!(
                        "expected a pre-sag smaller than the encumbrance ({} m), found {s}",
                        self.geometry.encumbrance_m
                    ),
                ));
            }
        }
        let dropper_stiffness = match (d.axial_stiffness_n, d.stiffness_n_per_m) {
            (Some(ea), None) => DropperStiffness::AxialRigidity(c.positive_in(
                "droppers.axial_stiffness_n",
                ea,
                &p::DROPPER_AXIAL_STIFFNESS_N,
            )?),
            (None, Some(k)) => DropperStiffness::Fixed(c.positive_in(
                "droppers.stiffness_n_per_m",
                k,
                &p::DROPPER_STIFFNESS_N_PER_M,
            )?),
            _ => {
                return Err(c.fail(
                    "droppers",
                    "expected exactly one of `axial_stiffness_n` (EA) or `stiffness_n_per_m`",
                ));
            }
        };

        let stagger_m =
            c.non_negative_in("geometry.stagger_m", self.geometry.stagger_m, &p::STAGGER_M)?;
        let s = &self.steady_arm;
        let length_m = c.positive_in("steady_arm.length_m", s.length_m, &p::STEADY_ARM_LENGTH_M)?;
        let mass_kg = match (s.mass_kg, s.line_density_kg_per_m) {
            (Some(m), None) => {
                c.non_negative_in("steady_arm.mass_kg", m, &p::STEADY_ARM_MASS_KG)?
            }
            (None, Some(rho)) => {
                c.non_negative_in(
                    "steady_arm.line_density_kg_per_m",
                    rho,
                    &p::STEADY_ARM_LINE_DENSITY_KG_PER_M,
                )? * length_m
            }
            _ => {
                return Err(c.fail(
                    "steady_arm",
                    "expected exactly one of `mass_kg` or `line_density_kg_per_m`",
                ));
            }
        };
        let vertical_stiffness_n_per_m = match s.vertical_stiffness_n_per_m {
            Some(k) => c.non_negative_in(
                "steady_arm.vertical_stiffness_n_per_m",
                k,
                &p::SUPPORT_STIFFNESS_N_PER_M,
            )?,
            None => {
                // Lateral pull of the zig-zag: the wire turns by 2·(2·stagger/span) at each
                // support, so the arm pulls with T·4·stagger/span; a hinged arm of length l under
                // axial pull P resists vertical motion of its tip with P/l.
                contact.tension_n * 4.0 * stagger_m / shortest_span / length_m
            }
        };

        let line = Line {
            name: self.name.clone(),
            contact,
            messenger,
            span_lengths_m,
            dropper_positions_m: d.positions_m.clone(),
            dropper_presag_m: d.presag_m.clone(),
            dropper_stiffness,
            dropper_line_density_kg_per_m: c.non_negative_in(
                "droppers.line_density_kg_per_m",
                d.line_density_kg_per_m,
                &p::DROPPER_LINE_DENSITY_KG_PER_M,
            )?,
            clamp_mass_contact_kg: c.non_negative_in(
                "droppers.clamp_mass_contact_kg",
                d.clamp_mass_contact_kg,
                &p::CLAMP_MASS_KG,
            )?,
            clamp_mass_messenger_kg: c.non_negative_in(
                "droppers.clamp_mass_messenger_kg",
                d.clamp_mass_messenger_kg,
                &p::CLAMP_MASS_KG,
            )?,
            steady_arm: SteadyArm {
                length_m,
                mass_kg,
                vertical_stiffness_n_per_m,
                vertical_damping_n_s_per_m: c.non_negative_in(
                    "steady_arm.vertical_damping_n_s_per_m",
                    s.vertical_damping_n_s_per_m,
                    &p::SUPPORT_DAMPING_N_S_PER_M,
                )?,
                static_load: match s.static_load {
                    SteadyArmStaticSpec::NoLoad => SteadyArmStatic::NoLoad,
                    SteadyArmStaticSpec::HoldsDesignHeight => SteadyArmStatic::HoldsDesignHeight,
                },
            },
            messenger_support: MessengerSupport {
                stiffness_n_per_m: c.positive_in(
                    "messenger_support.stiffness_n_per_m",
                    self.messenger_support.stiffness_n_per_m,
                    &p::SUPPORT_STIFFNESS_N_PER_M,
                )?,
                damping_n_s_per_m: c.non_negative_in(
                    "messenger_support.damping_n_s_per_m",
                    self.messenger_support.damping_n_s_per_m,
                    &p::SUPPORT_DAMPING_N_S_PER_M,
                )?,
            },
            encumbrance_m: c.positive("geometry.encumbrance_m", self.geometry.encumbrance_m)?,
            stagger_m,
            contact_wire_height_m: c.finite_in(
                "geometry.contact_wire_height_m",
                self.geometry.contact_wire_height_m,
                &p::HEIGHT_ABOVE_RAIL_M,
            )?,
            rayleigh_alpha_per_s: c.non_negative_in(
                "damping.rayleigh_alpha_per_s",
                self.damping.rayleigh_alpha_per_s,
                &p::RAYLEIGH_ALPHA_PER_S,
            )?,
            rayleigh_beta_s: c.non_negative_in(
                "damping.rayleigh_beta_s",
                self.damping.rayleigh_beta_s,
                &p::RAYLEIGH_BETA_S,
            )?,
            anchoring: match self.ends.anchoring {
                AnchoringSpec::Pinned => Anchoring::Pinned,
                AnchoringSpec::Clamped => Anchoring::Clamped,
            },
            element_length_m: c.positive(
                "mesh.target_element_length_m",
                self.mesh.target_element_length_m,
            )?,
        };
        if line.element_length_m > shortest_span {
            return Err(c.fail(
                "mesh.target_element_length_m",
                format!(
                    "expected at most the shortest span ({shortest_span} m), found {}",
                    line.element_length_m
                ),
            ));
        }
        // After the span check, whose message says what the element must fit.
        c.plausible(
            "mesh.target_element_length_m",
            line.element_length_m,
            &p::ELEMENT_LENGTH_M,
        )?;
        Ok(line)
    }
}

fn wire(c: &Checker<'_>, key: &str, w: &WireSpec) -> Result<Wire, ConfigError> {
    Ok(Wire {
        tension_n: c.positive_in(&format!("{key}.tension_n"), w.tension_n, &p::WIRE_TENSION_N)?,
        line_density_kg_per_m: c.positive_in(
            &format!("{key}.line_density_kg_per_m"),
            w.line_density_kg_per_m,
            &p::WIRE_LINE_DENSITY_KG_PER_M,
        )?,
        axial_stiffness_n: c.positive_in(
            &format!("{key}.axial_stiffness_n"),
            w.axial_stiffness_n,
            &p::WIRE_AXIAL_STIFFNESS_N,
        )?,
        bending_stiffness_n_m2: c.non_negative_in(
            &format!("{key}.bending_stiffness_n_m2"),
            w.bending_stiffness_n_m2,
            &p::WIRE_BENDING_STIFFNESS_N_M2,
        )?,
    })
}
