//! Plausible ranges of the physical magnitudes a line, pantograph, run or rig file sets.
//!
//! Each range holds every real overhead line, pantograph and test rig with orders of magnitude
//! to spare, and refuses what no real one has (a probe had `tension_n = 1e300` and spans of
//! 10⁹ m accepted). The positivity and finiteness checks come first; a value that passes them
//! but lies outside its range is refused with
//! `FILE: key `x.y`: expected <what> between A and B <unit>, found V`.
//! Every range is in the unit of the key it bounds (`speed_kmh` in km/h, the rest SI).
//! `docs/configs.md` lists them; `tests/configs.rs` checks that the list matches [`ALL`].

/// A plausible range of one magnitude, in the unit of the key it bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plausible {
    /// What the value is, for the message (`a wire tension`).
    pub what: &'static str,
    /// Smallest plausible value (inclusive).
    pub min: f64,
    /// Largest plausible value (inclusive).
    pub max: f64,
    /// Unit of the key as written (`N`, `kg/m`; empty for a pure number).
    pub unit: &'static str,
}

impl Plausible {
    /// `value` is finite and within the range.
    pub fn contains(&self, value: f64) -> bool {
        value.is_finite() && (self.min..=self.max).contains(&value)
    }

    /// What an error expects: `a wire tension between 1 and 1e6 N`.
    pub fn expectation(&self) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!(
            "{} between {} and {}{unit}",
            self.what,
            readable(self.min),
            readable(self.max)
        )
    }
}

/// A number as the messages print it: nine significant digits (the binary noise of a computed
/// value, `0.30000000000000004`, goes), plain from 0.001 to below 10⁵ (`22000`, `0.25`), in
/// exponent form outside (`1e5`, `1e300`, `1e-4`).
pub fn readable(value: f64) -> String {
    crate::display::significant(value, 9, -3..5)
}

// --- lines ---------------------------------------------------------------------------------

/// `contact_wire.tension_n`, `messenger_wire.tension_n`: real wires are tensioned to 8–40 kN
/// (EN 50318: 22 and 16 kN; high-speed lines up to 33 kN); below 1 N a wire is slack, above a
/// meganewton it would break (a 150 mm² copper wire breaks at some 50–60 kN).
pub const WIRE_TENSION_N: Plausible = Plausible {
    what: "a wire tension",
    min: 1.0,
    max: 1e6,
    unit: "N",
};

/// `contact_wire.line_density_kg_per_m`, `messenger_wire.line_density_kg_per_m`: real wires
/// weigh 0.4–1.5 kg/m (EN 50318: 1.35 and 1.08 kg/m); a hundredth of that is a thread, a
/// hundred times it a rail.
pub const WIRE_LINE_DENSITY_KG_PER_M: Plausible = Plausible {
    what: "a mass per length",
    min: 1e-2,
    max: 100.0,
    unit: "kg/m",
};

/// `contact_wire.axial_stiffness_n`, `messenger_wire.axial_stiffness_n`: EA of real wires is
/// 5·10⁶–2·10⁷ N (E ≈ 100 GPa on 50–200 mm²).
pub const WIRE_AXIAL_STIFFNESS_N: Plausible = Plausible {
    what: "an axial stiffness EA",
    min: 1e4,
    max: 1e10,
    unit: "N",
};

/// `contact_wire.bending_stiffness_n_m2`, `messenger_wire.bending_stiffness_n_m2`: EI of real
/// wires is 50–250 N·m² (EN 50318: 195 and 131.7); 0 is a taut string.
pub const WIRE_BENDING_STIFFNESS_N_M2: Plausible = Plausible {
    what: "a bending stiffness EI",
    min: 0.0,
    max: 1e5,
    unit: "N·m²",
};

/// `spans.length_m`, `spans.lengths_m[i]`: real spans are 40–70 m (tramways from 20 m).
pub const SPAN_LENGTH_M: Plausible = Plausible {
    what: "a span length",
    min: 1.0,
    max: 1000.0,
    unit: "m",
};

/// `spans.count`, the number of `spans.lengths_m`: a tension section has 20–30 spans (the
/// EN 50318 line 20, our longest config 29); 10 000 spans are 500 km of line, and the count is
/// checked before the spans are allocated.
pub const SPAN_COUNT: Plausible = Plausible {
    what: "a number of spans",
    min: 1.0,
    max: 10_000.0,
    unit: "",
};

/// The distance between neighbouring `droppers.positions_m`: real droppers hang 4–12 m apart;
/// two droppers closer than 10 cm would act as one.
pub const DROPPER_SPACING_M: Plausible = Plausible {
    what: "a dropper spacing",
    min: 0.1,
    max: 1000.0,
    unit: "m",
};

/// `droppers.axial_stiffness_n`: EA of real droppers is 10⁵–2·10⁶ N (EN 50318: 2·10⁵ N).
pub const DROPPER_AXIAL_STIFFNESS_N: Plausible = Plausible {
    what: "a dropper axial stiffness EA",
    min: 1e3,
    max: 1e9,
    unit: "N",
};

/// `droppers.stiffness_n_per_m`: real droppers are 10⁵–10⁶ N/m (EA over 0.3–1.5 m; the
/// Beijing–Tianjin study: 10⁵ N/m).
pub const DROPPER_STIFFNESS_N_PER_M: Plausible = Plausible {
    what: "a dropper stiffness",
    min: 100.0,
    max: 1e9,
    unit: "N/m",
};

/// `droppers.line_density_kg_per_m`: real droppers weigh about 0.1 kg/m (EN 50318: 0.117);
/// 0 is a massless dropper.
pub const DROPPER_LINE_DENSITY_KG_PER_M: Plausible = Plausible {
    what: "a dropper mass per length",
    min: 0.0,
    max: 10.0,
    unit: "kg/m",
};

/// `droppers.clamp_mass_contact_kg`, `droppers.clamp_mass_messenger_kg`: real clamps weigh
/// 0.1–0.3 kg (EN 50318: 0.165 and 0.195 kg).
pub const CLAMP_MASS_KG: Plausible = Plausible {
    what: "a clamp mass",
    min: 0.0,
    max: 10.0,
    unit: "kg",
};

/// `steady_arm.length_m`: real steady arms are 0.8–1.5 m long (EN 50318: 1.2 m).
pub const STEADY_ARM_LENGTH_M: Plausible = Plausible {
    what: "a steady-arm length",
    min: 0.1,
    max: 10.0,
    unit: "m",
};

/// `steady_arm.mass_kg`: the mass a real steady arm puts on the wire is 0.3–2 kg (EN 50318:
/// 0.887 kg).
pub const STEADY_ARM_MASS_KG: Plausible = Plausible {
    what: "a steady-arm mass",
    min: 0.0,
    max: 100.0,
    unit: "kg",
};

/// `steady_arm.line_density_kg_per_m`: real arms weigh about 0.7 kg/m (EN 50318: 0.739).
pub const STEADY_ARM_LINE_DENSITY_KG_PER_M: Plausible = Plausible {
    what: "a steady-arm mass per length",
    min: 0.0,
    max: 100.0,
    unit: "kg/m",
};

/// `steady_arm.vertical_stiffness_n_per_m`, `messenger_support.stiffness_n_per_m`: real
/// steady arms resist with a few hundred N/m (the stagger pull over the arm's length), messenger
/// supports with 10⁵–10⁸ N/m (EN 50318: 5·10⁵; Beijing–Tianjin: 10⁸, a rigid support). Above
/// 10¹⁰ N/m a support is rigid for every purpose and only spoils the conditioning of K.
pub const SUPPORT_STIFFNESS_N_PER_M: Plausible = Plausible {
    what: "a support stiffness",
    min: 0.0,
    max: 1e10,
    unit: "N/m",
};

/// `steady_arm.vertical_damping_n_s_per_m`, `messenger_support.damping_n_s_per_m`: real
/// supports damp with 0–10³ N·s/m (EN 50318: 1000; the damper study sweeps 0–250).
pub const SUPPORT_DAMPING_N_S_PER_M: Plausible = Plausible {
    what: "a support damping",
    min: 0.0,
    max: 1e5,
    unit: "N·s/m",
};

/// `geometry.encumbrance_m`: real system heights are 0.3 m (low tramway systems) to 2 m
/// (EN 50318: 1.2 m). It also bounds every pre-sag (`droppers.presag_m`).
pub const ENCUMBRANCE_M: Plausible = Plausible {
    what: "an encumbrance",
    min: 0.1,
    max: 10.0,
    unit: "m",
};

/// `geometry.stagger_m`: real staggers are ±0.2–0.4 m; the pantograph head is 1.6–2 m wide.
pub const STAGGER_M: Plausible = Plausible {
    what: "a stagger",
    min: 0.0,
    max: 2.0,
    unit: "m",
};

/// `geometry.contact_wire_height_m`, the rig's `stroke_min_m` and `stroke_max_m`: heights
/// above rail; real contact wires hang at 4–7.5 m (the rig's stroke holds the wire).
pub const HEIGHT_ABOVE_RAIL_M: Plausible = Plausible {
    what: "a height above rail",
    min: 0.0,
    max: 20.0,
    unit: "m",
};

/// `damping.rayleigh_alpha_per_s`: the customary value is 0.0125 1/s; at 10 1/s the lowest
/// modes (about 1 Hz) would be damped nearly critically (ζ = α/2ω ≈ 0.8).
pub const RAYLEIGH_ALPHA_PER_S: Plausible = Plausible {
    what: "a Rayleigh alpha",
    min: 0.0,
    max: 10.0,
    unit: "1/s",
};

/// `damping.rayleigh_beta_s`: the customary value is 10⁻⁴ s; at 0.01 s the modes at 20 Hz
/// would have ζ = βω/2 ≈ 0.63, where measured catenaries have a few per cent.
pub const RAYLEIGH_BETA_S: Plausible = Plausible {
    what: "a Rayleigh beta",
    min: 0.0,
    max: 0.01,
    unit: "s",
};

/// `mesh.target_element_length_m`, a run's `simulation.element_length_m`: 0.25 m is the
/// default (halving it moves the statistics < 1 %); 10 m elements no longer resolve droppers
/// 5–10 m apart, and a mesh far below a millimetre is refused by its size anyway.
pub const ELEMENT_LENGTH_M: Plausible = Plausible {
    what: "an element length",
    min: 1e-3,
    max: 10.0,
    unit: "m",
};

// --- pantographs ---------------------------------------------------------------------------

/// `contact_stiffness_n_per_m` of a pantograph, and of a rig: the customary penalty value is
/// 5·10⁴ N/m (EN 50318); published models use 10⁴–2·10⁵.
pub const CONTACT_STIFFNESS_N_PER_M: Plausible = Plausible {
    what: "a contact stiffness",
    min: 1e3,
    max: 1e8,
    unit: "N/m",
};

/// `masses[i].mass_kg`: the lumped masses of real pantograph models are 5–20 kg (EN 50318:
/// 7.5, 9 and 6 kg); a whole pantograph weighs 100–200 kg.
pub const PANTOGRAPH_MASS_KG: Plausible = Plausible {
    what: "a pantograph mass",
    min: 0.01,
    max: 1000.0,
    unit: "kg",
};

/// `masses[i].stiffness_below_n_per_m`: real values are 0.5 N/m (a frame on its spring) to
/// 2·10⁴ N/m (EN 50318's head: 7000, upper frame: 15 500).
pub const PANTOGRAPH_STIFFNESS_N_PER_M: Plausible = Plausible {
    what: "a pantograph stiffness",
    min: 0.0,
    max: 1e7,
    unit: "N/m",
};

/// `masses[i].damping_below_n_s_per_m`: real values are 0–350 N·s/m.
pub const PANTOGRAPH_DAMPING_N_S_PER_M: Plausible = Plausible {
    what: "a pantograph damping",
    min: 0.0,
    max: 1e5,
    unit: "N·s/m",
};

/// `masses[i].aero_coefficient_n_s2_per_m2` (force c·v², v in m/s): real values are about
/// 0.006–0.013 (some 60–130 N at 100 m/s); at 1, 10 kN would act at 100 m/s. Negative values
/// pull down.
pub const AERO_COEFFICIENT_N_S2_PER_M2: Plausible = Plausible {
    what: "an aerodynamic coefficient",
    min: -1.0,
    max: 1.0,
    unit: "N·s²/m²",
};

/// `static_uplift.constant_n`, `static_uplift.a_n`: real static uplifts are 40–120 N
/// (EN 50318: 70 N). A negative value is allowed here: a run refuses a pantograph that does
/// not push up at its speed.
pub const UPLIFT_FORCE_N: Plausible = Plausible {
    what: "an uplift force",
    min: -1000.0,
    max: 1000.0,
    unit: "N",
};

/// `static_uplift.b_n_per_kmh2` (F = a + b·v², v in km/h): EN 50318 has 0.00097 (some
/// 100 N at 320 km/h); at 0.1, 10 kN would act at 320 km/h.
pub const UPLIFT_SPEED_COEFFICIENT_N_PER_KMH2: Plausible = Plausible {
    what: "an uplift speed coefficient",
    min: -0.1,
    max: 0.1,
    unit: "N/(km/h)²",
};

// --- runs ----------------------------------------------------------------------------------

/// `speed_kmh` of a run (the key is in km/h): service runs at up to 350–380 km/h, the rail
/// speed record is 574.8 km/h; 720 km/h is 200 m/s. A run is also refused at or above the
/// contact wire's wave speed, and warned about from 70 % of it
/// ([`crate::spec::run::WAVE_SPEED_WARNING_FRACTION`]).
pub const TRAIN_SPEED_KMH: Plausible = Plausible {
    what: "a train speed",
    min: 0.0,
    max: 720.0,
    unit: "km/h",
};

/// `pantographs[i].behind_leading_m`: the pantographs of a train stand 0–400 m apart
/// (double-traction sets); distributed-power freight trains are up to some 3 km long.
pub const PANTOGRAPH_SPACING_M: Plausible = Plausible {
    what: "a distance behind the leading pantograph",
    min: 0.0,
    max: 5000.0,
    unit: "m",
};

// --- rigs ----------------------------------------------------------------------------------

/// `max_velocity_mps` of a rig: servo-hydraulic rigs reach 0.5–2 m/s (the reference rig
/// 1 m/s), linear motors some 5 m/s.
pub const RIG_VELOCITY_MPS: Plausible = Plausible {
    what: "an actuator velocity",
    min: 1e-3,
    max: 100.0,
    unit: "m/s",
};

/// `max_acceleration_mps2` of a rig: the reference rig takes 200 m/s², electrodynamic shakers
/// some 10³ m/s².
pub const RIG_ACCELERATION_MPS2: Plausible = Plausible {
    what: "an actuator acceleration",
    min: 0.1,
    max: 1e5,
    unit: "m/s²",
};

/// `max_force_n` of a rig: contact forces stay below some 400 N; real force actuators give
/// 1–10 kN (the reference rig 1 kN).
pub const RIG_FORCE_N: Plausible = Plausible {
    what: "an actuator force",
    min: 1.0,
    max: 1e6,
    unit: "N",
};

/// `interface_mass_kg` of a rig: the tip between load cell and head is about 1 kg.
pub const INTERFACE_MASS_KG: Plausible = Plausible {
    what: "an interface mass",
    min: 0.0,
    max: 100.0,
    unit: "kg",
};

/// `load_cell_noise_std_n` of a rig: load cells are quiet to 0.1–1 N; a noise of 100 N is as
/// large as the mean contact force.
pub const LOAD_CELL_NOISE_STD_N: Plausible = Plausible {
    what: "a load-cell noise",
    min: 0.0,
    max: 100.0,
    unit: "N",
};

/// `actuator.bandwidth_hz` (a rig's, or the emulator's `compensation.actuator`):
/// servo-hydraulic position loops have a few tens of Hz (the reference rig 40 Hz), fast
/// electric ones a few kHz; 10⁵ Hz is the highest loop rate.
pub const ACTUATOR_BANDWIDTH_HZ: Plausible = Plausible {
    what: "an actuator bandwidth",
    min: 0.1,
    max: 1e5,
    unit: "Hz",
};

/// `actuator.damping_ratio` (a rig's, or the emulator's `compensation.actuator`): real
/// position loops have ζ ≈ 0.5–1 (the reference rig 0.7).
pub const ACTUATOR_DAMPING_RATIO: Plausible = Plausible {
    what: "an actuator damping ratio",
    min: 0.01,
    max: 10.0,
    unit: "",
};

// --- active pantographs --------------------------------------------------------------------

/// `control.proportional` of an active pantograph (actuator newtons per newton of force
/// error): published contact-force controllers use gains of order 0.1–10; at 1000 the loop
/// would amplify the load cell's noise a thousandfold.
pub const CONTROL_PROPORTIONAL_GAIN: Plausible = Plausible {
    what: "a proportional gain",
    min: 0.0,
    max: 1000.0,
    unit: "",
};

/// `control.integral_per_s`: integral gains of order 1–100 1/s settle the mean force within
/// a second or less; 10⁵ 1/s would integrate faster than any loop samples.
pub const CONTROL_INTEGRAL_GAIN_PER_S: Plausible = Plausible {
    what: "an integral gain",
    min: 0.0,
    max: 1e5,
    unit: "1/s",
};

/// `control.derivative_s`: derivative gains of order 10⁻⁴–10⁻² s; 10 s would multiply a
/// 20 Hz force component by more than a thousand.
pub const CONTROL_DERIVATIVE_GAIN_S: Plausible = Plausible {
    what: "a derivative gain",
    min: 0.0,
    max: 10.0,
    unit: "s",
};

/// `control.measurement_cutoff_hz`: the force measurement of an active pantograph is filtered
/// at some 20–200 Hz; 10⁵ Hz is the highest loop rate.
pub const CONTROL_CUTOFF_HZ: Plausible = Plausible {
    what: "a measurement cut-off",
    min: 0.01,
    max: 1e5,
    unit: "Hz",
};

/// `control.actuator_time_constant_s`: pneumatic actuators lag by some 10–100 ms, electric
/// ones by a few ms; 0 is an ideal actuator.
pub const CONTROL_TIME_CONSTANT_S: Plausible = Plausible {
    what: "an actuator time constant",
    min: 0.0,
    max: 100.0,
    unit: "s",
};

/// `control.max_force_n` and `control.reference_n`: contact forces and the actuator forces
/// that correct them stay below some 400 N.
pub const CONTROL_FORCE_N: Plausible = Plausible {
    what: "a control force",
    min: 0.01,
    max: 1e4,
    unit: "N",
};

/// Every range, by its constant's name (the table of `docs/configs.md` is checked against it).
pub const ALL: &[(&str, Plausible)] = &[
    ("WIRE_TENSION_N", WIRE_TENSION_N),
    ("WIRE_LINE_DENSITY_KG_PER_M", WIRE_LINE_DENSITY_KG_PER_M),
    ("WIRE_AXIAL_STIFFNESS_N", WIRE_AXIAL_STIFFNESS_N),
    ("WIRE_BENDING_STIFFNESS_N_M2", WIRE_BENDING_STIFFNESS_N_M2),
    ("SPAN_LENGTH_M", SPAN_LENGTH_M),
    ("SPAN_COUNT", SPAN_COUNT),
    ("DROPPER_SPACING_M", DROPPER_SPACING_M),
    ("DROPPER_AXIAL_STIFFNESS_N", DROPPER_AXIAL_STIFFNESS_N),
    ("DROPPER_STIFFNESS_N_PER_M", DROPPER_STIFFNESS_N_PER_M),
    (
        "DROPPER_LINE_DENSITY_KG_PER_M",
        DROPPER_LINE_DENSITY_KG_PER_M,
    ),
    ("CLAMP_MASS_KG", CLAMP_MASS_KG),
    ("STEADY_ARM_LENGTH_M", STEADY_ARM_LENGTH_M),
    ("STEADY_ARM_MASS_KG", STEADY_ARM_MASS_KG),
    (
        "STEADY_ARM_LINE_DENSITY_KG_PER_M",
        STEADY_ARM_LINE_DENSITY_KG_PER_M,
    ),
    ("SUPPORT_STIFFNESS_N_PER_M", SUPPORT_STIFFNESS_N_PER_M),
    ("SUPPORT_DAMPING_N_S_PER_M", SUPPORT_DAMPING_N_S_PER_M),
    ("ENCUMBRANCE_M", ENCUMBRANCE_M),
    ("STAGGER_M", STAGGER_M),
    ("HEIGHT_ABOVE_RAIL_M", HEIGHT_ABOVE_RAIL_M),
    ("RAYLEIGH_ALPHA_PER_S", RAYLEIGH_ALPHA_PER_S),
    ("RAYLEIGH_BETA_S", RAYLEIGH_BETA_S),
    ("ELEMENT_LENGTH_M", ELEMENT_LENGTH_M),
    ("CONTACT_STIFFNESS_N_PER_M", CONTACT_STIFFNESS_N_PER_M),
    ("PANTOGRAPH_MASS_KG", PANTOGRAPH_MASS_KG),
    ("PANTOGRAPH_STIFFNESS_N_PER_M", PANTOGRAPH_STIFFNESS_N_PER_M),
    ("PANTOGRAPH_DAMPING_N_S_PER_M", PANTOGRAPH_DAMPING_N_S_PER_M),
    ("AERO_COEFFICIENT_N_S2_PER_M2", AERO_COEFFICIENT_N_S2_PER_M2),
    ("UPLIFT_FORCE_N", UPLIFT_FORCE_N),
    (
        "UPLIFT_SPEED_COEFFICIENT_N_PER_KMH2",
        UPLIFT_SPEED_COEFFICIENT_N_PER_KMH2,
    ),
    ("TRAIN_SPEED_KMH", TRAIN_SPEED_KMH),
    ("PANTOGRAPH_SPACING_M", PANTOGRAPH_SPACING_M),
    ("RIG_VELOCITY_MPS", RIG_VELOCITY_MPS),
    ("RIG_ACCELERATION_MPS2", RIG_ACCELERATION_MPS2),
    ("RIG_FORCE_N", RIG_FORCE_N),
    ("INTERFACE_MASS_KG", INTERFACE_MASS_KG),
    ("LOAD_CELL_NOISE_STD_N", LOAD_CELL_NOISE_STD_N),
    ("ACTUATOR_BANDWIDTH_HZ", ACTUATOR_BANDWIDTH_HZ),
    ("ACTUATOR_DAMPING_RATIO", ACTUATOR_DAMPING_RATIO),
    ("CONTROL_PROPORTIONAL_GAIN", CONTROL_PROPORTIONAL_GAIN),
    ("CONTROL_INTEGRAL_GAIN_PER_S", CONTROL_INTEGRAL_GAIN_PER_S),
    ("CONTROL_DERIVATIVE_GAIN_S", CONTROL_DERIVATIVE_GAIN_S),
    ("CONTROL_CUTOFF_HZ", CONTROL_CUTOFF_HZ),
    ("CONTROL_TIME_CONSTANT_S", CONTROL_TIME_CONSTANT_S),
    ("CONTROL_FORCE_N", CONTROL_FORCE_N),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_readably() {
        assert_eq!(readable(0.1 + 0.2), "0.3");
        assert_eq!(readable(22000.0), "22000");
        assert_eq!(readable(0.25), "0.25");
        assert_eq!(readable(1e6), "1e6");
        assert_eq!(readable(1e300), "1e300");
        assert_eq!(readable(1e-4), "1e-4");
        assert_eq!(readable(-1000.0), "-1000");
        assert_eq!(readable(0.0), "0");
        assert_eq!(readable(f64::NAN), "NaN");
        assert_eq!(readable(1_000_000.1), "1.0000001e6");
        assert_eq!(readable(1e5), "1e5");
        assert_eq!(readable(99_999.0), "99999");
    }

    #[test]
    fn every_range_is_ordered_and_finite() {
        for (name, r) in ALL {
            assert!(
                r.min.is_finite() && r.max.is_finite() && r.min < r.max,
                "{name}"
            );
        }
        assert_eq!(
            WIRE_TENSION_N.expectation(),
            "a wire tension between 1 and 1e6 N"
        );
        assert_eq!(
            SPAN_COUNT.expectation(),
            "a number of spans between 1 and 10000"
        );
    }
}
