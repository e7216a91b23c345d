//! [`SimulatedRig`]: a pantograph on a simulated test bench, one cycle per
//! [`SimulatedRig::step`].
//!
//! Heights are absolute (above rail). The pantograph chain moves about its static pose; its
//! head height is the static head height plus the head displacement.
//!
//! **Force in / displacement out** ([`Causality::ForceInDisplacementOut`], command mode
//! [`CommandMode::CwHeight`]): a position actuator tracks the commanded CW height; its tip, an
//! interface mass m_i on a load cell, touches the head through the penalty spring k_c: contact
//! force F_c = k_c·max(0, head − tip). F_c at n+1 is solved implicitly with the chain's Newmark
//! step (the tip at n+1 is known from the actuator; the equation is piecewise linear and
//! monotone in F_c, so its solution is exact, with F_c = 0 when the head would stay below the
//! tip). The load cell carries F_lc = F_c − m_i·a_tip; the rig reports F_lc + m_i·a_tip when
//! inertia correction is on (the measured acceleration is the true one, so the correction is
//! exact), plus load-cell noise.
//!
//! **Displacement in / force out** ([`Causality::DisplacementInForceOut`], command mode
//! [`CommandMode::ContactForce`]): a force actuator, attached to the head, applies the
//! commanded force after the same delay and low-pass, clipped to ±`max_force_n`. The interface
//! mass plays no part here; the reported force is the applied one plus load-cell noise.

use super::actuator::{Actuator, ActuatorLimits};
use super::chain::Chain;
use super::config::RigConfig;
use super::error::RigError;
use super::noise::GaussianNoise;
use crate::model::Pantograph;
use catenary_bridges::{CommandMode, RigCommand, RigMeasurement, StatusFlags};
use std::path::Path;

/// Which quantity the emulator sends and which the rig measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Causality {
    /// The emulator takes the measured contact force and commands the CW height
    /// ([`CommandMode::CwHeight`]): position-controlled actuator. The default.
    #[default]
    ForceInDisplacementOut,
    /// The emulator takes the measured head displacement and commands the contact force
    /// ([`CommandMode::ContactForce`]): force-controlled actuator.
    DisplacementInForceOut,
}

impl Causality {
    /// The command mode the rig accepts in this causality.
    pub const fn command_mode(self) -> CommandMode {
        match self {
            Self::ForceInDisplacementOut => CommandMode::CwHeight,
            Self::DisplacementInForceOut => CommandMode::ContactForce,
        }
    }
}

/// A pantograph on a simulated test rig. Built at set-up time (allocates);
/// [`step`](Self::step) allocates nothing.
#[derive(Debug, Clone)]
pub struct SimulatedRig {
    config: RigConfig,
    causality: Causality,
    chain: Chain,
    /// Position actuator (tip height \[m\]) or force actuator (force \[N\]).
    actuator: Actuator,
    noise: GaussianNoise,
    dt_s: f64,
    contact_stiffness_n_per_m: f64,
    initial_cw_height_m: f64,
    static_head_height_m: f64,
    /// Set-point in effect: the last accepted command's CW height \[m\] or force \[N\].
    set_point: f64,
    steps: u64,
    /// True contact force at the end of the last cycle \[N\].
    contact_force_n: f64,
    pantograph_index: u32,
    rejected_commands: u64,
}

fn setup_error(argument: &'static str, expected: &'static str, found: f64) -> RigError {
    RigError::Setup {
        argument,
        expected,
        found,
    }
}

impl SimulatedRig {
    /// A rig carrying `pantograph` at train speed `speed_mps` (for the uplift and aerodynamic
    /// forces), stepped every `dt_s`, with `config`, in `causality`, the contact wire at
    /// `initial_cw_height_m` above rail at the contact point.
    ///
    /// It starts in static equilibrium: contact force F0 =
    /// [`Pantograph::mean_contact_force_n`], the tip (and every set-point in the actuator's
    /// delay line) at `initial_cw_height_m`, the head at `initial_cw_height_m` + F0/k_c, every
    /// mass at its static pose, all at rest. In displacement-in causality there is no tip; the
    /// head starts at the same height (so that the emulator's penalty law at the initial CW
    /// height gives F0) and the force actuator at F0. The pantograph index is 0
    /// ([`with_pantograph_index`](Self::with_pantograph_index)).
    ///
    /// # Errors
    ///
    /// [`RigError`]: an invalid config, `dt_s` or `speed_mps`; a pantograph whose chain is not
    /// held or whose static force is not > 0; an initial CW height outside the stroke
    /// (force-in causality) or a static force above `max_force_n` (displacement-in).
    pub fn new(
        pantograph: &Pantograph,
        speed_mps: f64,
        dt_s: f64,
        config: &RigConfig,
        causality: Causality,
        initial_cw_height_m: f64,
    ) -> Result<Self, RigError> {
        config.validate(Path::new("<built-in>"))?;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(setup_error("dt_s", "a finite number > 0", dt_s));
        }
        if !speed_mps.is_finite() {
            return Err(setup_error("speed_mps", "a finite number", speed_mps));
        }
        if !initial_cw_height_m.is_finite() {
            return Err(setup_error(
                "initial_cw_height_m",
                "a finite number",
                initial_cw_height_m,
            ));
        }
        let chain = Chain::new(pantograph, speed_mps, dt_s)?;
        let f0 = chain.static_force_n();
        if !(f0.is_finite() && f0 > 0.0) {
            return Err(setup_error(
                "speed_mps",
                "a speed at which the pantograph's static force is > 0",
                f0,
            ));
        }
        let k_c = config.contact_stiffness_for(pantograph);
        let actuator = match causality {
            Causality::ForceInDisplacementOut => {
                if !(config.stroke_min_m..=config.stroke_max_m).contains(&initial_cw_height_m) {
                    return Err(setup_error(
                        "initial_cw_height_m",
                        "a height within [stroke_min_m, stroke_max_m]",
                        initial_cw_height_m,
                    ));
                }
                Actuator::new(
                    config.actuator,
                    ActuatorLimits::stroke(
                        config.stroke_min_m,
                        config.stroke_max_m,
                        config.max_velocity_mps,
                    ),
                    dt_s,
                    initial_cw_height_m,
                )?
            }
            Causality::DisplacementInForceOut => {
                if f0 > config.max_force_n {
                    return Err(setup_error(
                        "speed_mps",
                        "a speed at which the static force is within max_force_n",
                        f0,
                    ));
                }
                Actuator::new(
                    config.actuator,
                    ActuatorLimits::force(config.max_force_n),
                    dt_s,
                    f0,
                )?
            }
        };
        let set_point = actuator.output().value;
        Ok(Self {
            config: config.clone(),
            causality,
            chain,
            actuator,
            noise: GaussianNoise::new(config.noise_seed, config.load_cell_noise_std_n),
            dt_s,
            contact_stiffness_n_per_m: k_c,
            initial_cw_height_m,
            static_head_height_m: initial_cw_height_m + f0 / k_c,
            set_point,
            steps: 0,
            contact_force_n: f0,
            pantograph_index: 0,
            rejected_commands: 0,
        })
    }

    /// Sets the pantograph index the measurements carry.
    pub fn with_pantograph_index(mut self, index: u32) -> Self {
        self.pantograph_index = index;
        self
    }

    /// One cycle: applies `command` (or, for `None`, holds the last accepted one), advances
    /// the actuator and the pantograph by `dt_s` and returns the measurement at the end of
    /// the cycle.
    ///
    /// A command is accepted when its mode is this causality's
    /// ([`Causality::command_mode`]) and its set-point is finite; any other command is
    /// counted ([`rejected_commands`](Self::rejected_commands)) and the last one held. The
    /// command's status bits, sequence number, pantograph index and `cw_velocity_mps` (the
    /// actuator model tracks position only) are not used.
    ///
    /// The measurement carries `seq` = the cycle count (1 for the first), `timestamp_ns` =
    /// cycle count × `dt_s` (the rig's own clock), status [`StatusFlags::VALID`], plus
    /// [`StatusFlags::ACTUATOR_FAULT`] when this cycle's command was refused (another
    /// causality's, or not finite), [`StatusFlags::SATURATED`] when an actuator limit
    /// clipped this cycle (and
    /// [`StatusFlags::FORCE_LIMIT`] for the force actuator), and the pantograph index.
    ///
    /// # Real-time
    ///
    /// No allocation, no I/O.
    pub fn step(&mut self, command: Option<&RigCommand>) -> RigMeasurement {
        let refused = command.is_some_and(|c| !self.accept(c));
        let out = self.actuator.step(self.set_point);
        let q_bar_head = self.chain.predict();
        let mut status = StatusFlags::VALID;
        if refused {
            // The actuator cannot follow this command (another causality's, or not finite): a
            // rig fault the emulator must see, not a silently held set-point.
            status |= StatusFlags::ACTUATOR_FAULT;
        }
        if out.saturated {
            status |= StatusFlags::SATURATED;
        }
        let f0 = self.chain.static_force_n();
        let m = match self.causality {
            Causality::ForceInDisplacementOut => {
                let tip = out.value;
                let k = self.contact_stiffness_n_per_m;
                let g = self.chain.head_flexibility_m_per_n();
                // Penetration head − tip at n+1 if the contact force were zero (the head moves
                // by −g per newton above f0). Differences of nearby heights first.
                let d = (self.initial_cw_height_m - tip) + (f0 / k + q_bar_head) + g * f0;
                // k·max(0, d − g·F) = F  ⇒  F = k·d/(1 + k·g) for d > 0, else 0.
                let force = if d > 0.0 { k * d / (1.0 + k * g) } else { 0.0 };
                self.chain.finish(force);
                self.contact_force_n = force;
                let m_i = self.config.interface_mass_kg;
                let a_tip = out.acceleration;
                let load_cell = force - m_i * a_tip;
                let correction = if self.config.inertia_correction {
                    m_i * a_tip
                } else {
                    0.0
                };
                RigMeasurement {
                    contact_force_n: load_cell + correction + self.noise.sample(),
                    actuator_position_m: tip,
                    actuator_acceleration_mps2: a_tip,
                    ..RigMeasurement::default()
                }
            }
            Causality::DisplacementInForceOut => {
                let force = out.value;
                if out.saturated {
                    status |= StatusFlags::FORCE_LIMIT;
                }
                self.chain.finish(force);
                self.contact_force_n = force;
                RigMeasurement {
                    contact_force_n: force + self.noise.sample(),
                    actuator_position_m: self.head_height_m(),
                    actuator_acceleration_mps2: self.chain.head_acceleration_mps2(),
                    ..RigMeasurement::default()
                }
            }
        };
        self.steps += 1;
        RigMeasurement {
            seq: self.steps,
            timestamp_ns: self.timestamp_ns(),
            status,
            pantograph: self.pantograph_index,
            head_displacement_m: self.chain.head_displacement_m(),
            head_velocity_mps: self.chain.head_velocity_mps(),
            ..m
        }
    }

    /// Takes `c` as the set-point; false (counted, the last set-point held) when it is of the
    /// other causality or not finite.
    fn accept(&mut self, c: &RigCommand) -> bool {
        let value = match (self.causality, c.mode) {
            (Causality::ForceInDisplacementOut, CommandMode::CwHeight) => c.cw_height_m,
            (Causality::DisplacementInForceOut, CommandMode::ContactForce) => c.contact_force_n,
            _ => f64::NAN,
        };
        if value.is_finite() {
            self.set_point = value;
            true
        } else {
            self.rejected_commands += 1;
            false
        }
    }

    /// True contact force at the end of the last cycle, without load-cell noise or inertia
    /// effects (the applied force in displacement-in causality) \[N\].
    pub fn contact_force_n(&self) -> f64 {
        self.contact_force_n
    }

    /// Absolute head height \[m\].
    pub fn head_height_m(&self) -> f64 {
        self.static_head_height_m + self.chain.head_displacement_m()
    }

    /// Head velocity [m/s].
    pub fn head_velocity_mps(&self) -> f64 {
        self.chain.head_velocity_mps()
    }

    /// Absolute tip height \[m\]: the position actuator's output; in displacement-in causality
    /// the force actuator moves with the head, and this is the head height.
    pub fn tip_height_m(&self) -> f64 {
        match self.causality {
            Causality::ForceInDisplacementOut => self.actuator.output().value,
            Causality::DisplacementInForceOut => self.head_height_m(),
        }
    }

    /// Head height in the static pose \[m\]: initial CW height + F0/k_c.
    pub fn static_head_height_m(&self) -> f64 {
        self.static_head_height_m
    }

    /// Static contact force F0 at the rig's speed \[N\].
    pub fn static_contact_force_n(&self) -> f64 {
        self.chain.static_force_n()
    }

    /// Penalty contact stiffness in use [N/m].
    pub fn contact_stiffness_n_per_m(&self) -> f64 {
        self.contact_stiffness_n_per_m
    }

    /// The rig's time: cycles stepped × `dt_s` \[s\].
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }

    /// The rig's time in nanoseconds, rounded (the measurements' `timestamp_ns`).
    pub fn timestamp_ns(&self) -> u64 {
        (self.steps as f64 * self.dt_s * 1e9).round() as u64
    }

    /// Cycles stepped.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Cycle period \[s\].
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The causality.
    pub fn causality(&self) -> Causality {
        self.causality
    }

    /// The config.
    pub fn config(&self) -> &RigConfig {
        &self.config
    }

    /// The actuator (its dynamics, limits and last output).
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// Commands rejected so far (wrong mode or non-finite set-point).
    pub fn rejected_commands(&self) -> u64 {
        self.rejected_commands
    }

    /// The set-point the actuator tracks: last accepted CW height \[m\] or force \[N\].
    pub fn set_point(&self) -> f64 {
        self.set_point
    }
}
