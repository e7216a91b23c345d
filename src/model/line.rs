//! A catenary line: two tensioned wires, droppers, steady arms and messenger supports.

/// A tensioned wire (contact or messenger).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Wire {
    /// Mechanical tension \[N\].
    pub tension_n: f64,
    /// Mass per unit length [kg/m].
    pub line_density_kg_per_m: f64,
    /// Axial stiffness EA \[N\]. The vertical-plane model keeps the tension constant, so EA enters
    /// only through reports (wave speeds, stress-free lengths), not the stiffness matrix.
    pub axial_stiffness_n: f64,
    /// Bending stiffness EI [N·m²].
    pub bending_stiffness_n_m2: f64,
}

impl Wire {
    /// Transverse wave speed √(T/ρ) [m/s].
    pub fn wave_speed_mps(&self) -> f64 {
        (self.tension_n / self.line_density_kg_per_m).sqrt()
    }
}

/// How a dropper's axial stiffness is given.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum DropperStiffness {
    /// Axial rigidity EA \[N\]; stiffness EA / length follows from the found dropper length.
    AxialRigidity(f64),
    /// A fixed axial stiffness [N/m] for every dropper.
    Fixed(f64),
}

impl DropperStiffness {
    /// Axial stiffness [N/m] of a dropper of length `length_m`.
    pub fn stiffness_n_per_m(&self, length_m: f64) -> f64 {
        match *self {
            DropperStiffness::AxialRigidity(ea) => ea / length_m,
            DropperStiffness::Fixed(k) => k,
        }
    }
}

/// Whether the steady arm carries vertical load in the static state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SteadyArmStatic {
    /// The arm is preset so that it carries no static vertical force; the end droppers carry
    /// the contact wire out to the support, where the wire finds its own height.
    NoLoad,
    /// The arm holds the contact wire at its design height at the support and takes the
    /// reaction.
    HoldsDesignHeight,
}

/// The steady arm at each support, seen by the vertical-plane model as a tip mass, a spring and
/// an optional damper on the contact wire.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SteadyArm {
    /// Arm length \[m\].
    pub length_m: f64,
    /// Arm mass \[kg\].
    pub mass_kg: f64,
    /// Vertical stiffness at the contact wire [N/m].
    pub vertical_stiffness_n_per_m: f64,
    /// Vertical damper at the contact wire [N·s/m] (0 for none).
    pub vertical_damping_n_s_per_m: f64,
    /// Static role of the arm.
    pub static_load: SteadyArmStatic,
}

impl SteadyArm {
    /// Mass at the contact wire equivalent to a rigid arm hinged at its registration end:
    /// a uniform bar of mass m rotating about one end has the tip-equivalent mass m/3.
    pub fn tip_mass_kg(&self) -> f64 {
        self.mass_kg / 3.0
    }
}

/// The elastic support of the messenger wire at each mast.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MessengerSupport {
    /// Vertical stiffness [N/m].
    pub stiffness_n_per_m: f64,
    /// Vertical damping [N·s/m].
    pub damping_n_s_per_m: f64,
}

/// How both wires are held at the two ends of the modelled line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Anchoring {
    /// Vertical displacement fixed, rotation free.
    Pinned,
    /// Vertical displacement and rotation fixed.
    Clamped,
}

/// A catenary line: the validated form of a line config.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Line {
    /// Human-readable name.
    pub name: String,
    /// Contact wire.
    pub contact: Wire,
    /// Messenger wire.
    pub messenger: Wire,
    /// Span lengths, first to last \[m\].
    pub span_lengths_m: Vec<f64>,
    /// Dropper positions from the span's first support, same in every span \[m\].
    pub dropper_positions_m: Vec<f64>,
    /// Design pre-sag of the contact wire at each dropper \[m\] (positive downwards).
    pub dropper_presag_m: Vec<f64>,
    /// Dropper axial stiffness.
    pub dropper_stiffness: DropperStiffness,
    /// Dropper mass per unit length [kg/m].
    pub dropper_line_density_kg_per_m: f64,
    /// Clamp mass on the contact wire per dropper \[kg\].
    pub clamp_mass_contact_kg: f64,
    /// Clamp mass on the messenger wire per dropper \[kg\].
    pub clamp_mass_messenger_kg: f64,
    /// Steady arm at every support.
    pub steady_arm: SteadyArm,
    /// Messenger support at every mast.
    pub messenger_support: MessengerSupport,
    /// Height of the messenger above the contact wire at the supports \[m\].
    pub encumbrance_m: f64,
    /// Stagger (half the zig-zag amplitude) \[m\]; only used to derive the steady-arm stiffness.
    pub stagger_m: f64,
    /// Design contact-wire height at the supports (the datum of all heights) \[m\].
    pub contact_wire_height_m: f64,
    /// Rayleigh mass coefficient α [1/s].
    pub rayleigh_alpha_per_s: f64,
    /// Rayleigh stiffness coefficient β \[s\].
    pub rayleigh_beta_s: f64,
    /// End anchoring of both wires.
    pub anchoring: Anchoring,
    /// Target finite-element length \[m\].
    pub element_length_m: f64,
}

impl Line {
    /// Number of spans.
    pub fn span_count(&self) -> usize {
        self.span_lengths_m.len()
    }

    /// Support positions along the line, from 0 to the total length \[m\].
    pub fn support_positions_m(&self) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.span_lengths_m.len() + 1);
        let mut acc = 0.0;
        x.push(acc);
        for l in &self.span_lengths_m {
            acc += l;
            x.push(acc);
        }
        x
    }

    /// Total length of the modelled line \[m\].
    pub fn length_m(&self) -> f64 {
        self.span_lengths_m.iter().sum()
    }

    /// Length of the shortest span \[m\] (an element may not be longer).
    pub fn shortest_span_m(&self) -> f64 {
        self.span_lengths_m
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// Index of the span in the middle of the line (for elasticity and observation points).
    pub fn middle_span(&self) -> usize {
        self.span_count() / 2
    }

    /// A copy with another target element length (convergence studies).
    pub fn with_element_length(&self, element_length_m: f64) -> Line {
        Line {
            element_length_m,
            ..self.clone()
        }
    }

    /// A copy with `count` spans of the first span's length (line-length studies).
    pub fn with_span_count(&self, count: usize) -> Line {
        Line {
            span_lengths_m: vec![self.span_lengths_m[0]; count.max(1)],
            ..self.clone()
        }
    }

    /// A copy with a vertical damper of `damping_n_s_per_m` at every steady arm.
    pub fn with_steady_arm_damping(&self, damping_n_s_per_m: f64) -> Line {
        let mut l = self.clone();
        l.steady_arm.vertical_damping_n_s_per_m = damping_n_s_per_m;
        l
    }
}
