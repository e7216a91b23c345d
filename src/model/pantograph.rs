//! A lumped-mass pantograph: a chain of masses from the head down to the frame on the roof.

/// One mass of the chain and the spring–damper that connects it to the next mass below
/// (or to the roof, for the last one).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LumpedMass {
    /// Name for reports (`head`, `upper_frame`, …).
    pub name: String,
    /// Mass \[kg\].
    pub mass_kg: f64,
    /// Spring to the next mass below [N/m].
    pub stiffness_below_n_per_m: f64,
    /// Damper to the next mass below [N·s/m].
    pub damping_below_n_s_per_m: f64,
    /// Aerodynamic uplift coefficient: force c·v² upwards [N·s²/m²], v in m/s.
    pub aero_coefficient_n_s2_per_m2: f64,
}

/// Static uplift law F(v) = a + b·v², v in m/s.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StaticUplift {
    /// Constant part a \[N\].
    pub constant_n: f64,
    /// Speed-squared coefficient b [N·s²/m²].
    pub speed_coefficient_n_s2_per_m2: f64,
    /// Index of the mass the uplift acts on (0 = head).
    pub applied_to: usize,
}

impl StaticUplift {
    /// Uplift force at `speed_mps` \[N\].
    pub fn force_n(&self, speed_mps: f64) -> f64 {
        self.constant_n + self.speed_coefficient_n_s2_per_m2 * speed_mps * speed_mps
    }
}

/// An active pantograph's contact-force controller: a sampled PID on the measured contact
/// force, with a first-order measurement filter, a first-order actuator lag and a force limit;
/// the actuator pushes one mass of the chain up (positive) or down against the roof.
///
/// The controller samples the contact force at the end of each step and its actuator force
/// acts from the next step on (one step of computation delay), as a digital controller does.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ContactForceControl {
    /// Index of the mass the actuator acts on (0 = head).
    pub acts_on: usize,
    /// Contact force the controller holds \[N\]; `None`: the static contact force at the
    /// run's speed (uplift plus aerodynamics).
    pub reference_n: Option<f64>,
    /// Proportional gain (newtons of actuator force per newton of force error).
    pub proportional: f64,
    /// Integral gain [1/s] (actuator newtons per newton-second of force error).
    pub integral_per_s: f64,
    /// Derivative gain \[s\] (actuator newtons per newton-per-second of force error).
    pub derivative_s: f64,
    /// Cut-off of the first-order low-pass on the measured force \[Hz\].
    pub measurement_cutoff_hz: f64,
    /// Time constant of the actuator's first-order lag \[s\] (0: it follows at once).
    pub actuator_time_constant_s: f64,
    /// Largest actuator force, up or down \[N\].
    pub max_force_n: f64,
}

/// A pantograph: the validated form of a pantograph config.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Pantograph {
    /// Human-readable name.
    pub name: String,
    /// Masses from the head (index 0) downwards.
    pub masses: Vec<LumpedMass>,
    /// Static uplift.
    pub uplift: StaticUplift,
    /// Penalty contact stiffness between head and contact wire [N/m].
    pub contact_stiffness_n_per_m: f64,
    /// Active contact-force control, if the pantograph has it (`None`: passive).
    pub control: Option<ContactForceControl>,
}

impl Pantograph {
    /// Number of degrees of freedom (one vertical displacement per mass).
    pub fn dof_count(&self) -> usize {
        self.masses.len()
    }

    /// External upward force on each mass at `speed_mps`: uplift plus aerodynamics \[N\].
    pub fn external_forces_n(&self, speed_mps: f64) -> Vec<f64> {
        let mut f: Vec<f64> = self
            .masses
            .iter()
            .map(|m| m.aero_coefficient_n_s2_per_m2 * speed_mps * speed_mps)
            .collect();
        f[self.uplift.applied_to] += self.uplift.force_n(speed_mps);
        f
    }

    /// Mean contact force in steady running at `speed_mps`: the sum of the external forces
    /// (the springs to the roof carry no mean force once gravity is balanced by the preset) \[N\].
    pub fn mean_contact_force_n(&self, speed_mps: f64) -> f64 {
        self.external_forces_n(speed_mps).iter().sum()
    }

    /// Chain stiffness matrix (row-major, n×n).
    pub fn stiffness_matrix(&self) -> Vec<f64> {
        self.chain_matrix(|m| m.stiffness_below_n_per_m)
    }

    /// Chain damping matrix (row-major, n×n).
    pub fn damping_matrix(&self) -> Vec<f64> {
        self.chain_matrix(|m| m.damping_below_n_s_per_m)
    }

    fn chain_matrix(&self, value: impl Fn(&LumpedMass) -> f64) -> Vec<f64> {
        let n = self.masses.len();
        let mut k = vec![0.0; n * n];
        for (i, m) in self.masses.iter().enumerate() {
            let c = value(m);
            k[i * n + i] += c;
            if i + 1 < n {
                k[(i + 1) * n + (i + 1)] += c;
                k[i * n + i + 1] -= c;
                k[(i + 1) * n + i] -= c;
            }
        }
        k
    }
}
