//! [`Emulator`]: the reduced catenary model in the cycle, with the supervisor, the delay
//! compensation, the command limits and the energy monitor of each rig channel.
//!
//! The cycle is a pure function of the emulator's state and the cycle's inputs (the time and,
//! per channel, the link's poll result and counters): nothing reads a clock or a socket here,
//! so a recording of the inputs re-runs bit-exactly ([`super::replay`]).

use super::energy::{CreatedPowerWatch, EnergyMonitor};
use super::lifecycle::{Reason, State};
use super::limits::{CommandLimiter, CommandLimits};
use super::predictor::{Predictor, PredictorModel};
use super::record::{ChannelInput, CycleRecord};
use super::speed::SpeedProfile;
use super::supervisor::{Supervisor, SupervisorConfig, Verdict};
use crate::dynamics::SimulationError;
use crate::modal::step::{ContactReadout, Coupling, ModalStepper};
use catenary_bridges::{CommandMode, RigCommand, StatusFlags};

/// Which quantity the rig measures and which the emulator returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Causality {
    /// Force in, displacement out (default): the rig measures the contact force, the emulator
    /// commands the CW height and velocity at the contact point.
    #[default]
    ForceIn,
    /// Displacement in, force out: the rig measures the head displacement, the emulator
    /// commands the penalty contact force.
    DisplacementIn,
}

impl Causality {
    /// The modal stepper's coupling for this causality.
    pub fn coupling(self) -> Coupling {
        match self {
            Self::ForceIn => Coupling::Force,
            Self::DisplacementIn => Coupling::Head,
        }
    }
}

/// Validated emulator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct EmulatorSettings {
    /// Loop period \[ns\] (the model's time step).
    pub period_ns: u64,
    /// Causality of every channel.
    pub causality: Causality,
    /// Command limits.
    pub limits: CommandLimits,
    /// Supervisor thresholds.
    pub supervisor: SupervisorConfig,
    /// Delay compensation: the actuator (and link) model to cancel, or `None` for none.
    pub compensation: Option<PredictorModel>,
    /// Running time after which the emulator stops \[s\].
    pub duration_s: f64,
    /// CW height the safe state ramps to \[m\]; `None`: the static height where the train
    /// stands.
    pub safe_cw_height_m: Option<f64>,
    /// Force the safe state ramps to (displacement-in causality) \[N\].
    pub safe_force_n: f64,
}

struct Channel {
    supervisor: Supervisor,
    predictor: Option<Predictor>,
    limiter: CommandLimiter,
    energy: EnergyMonitor,
    power: CreatedPowerWatch,
    input: f64,
    last_command: f64,
    /// The predicted CW height and its rate of the previous cycle (force in, lag inversion).
    lag_state: Option<(f64, f64)>,
    prev_output: f64,
    seq: u64,
    held: bool,
}

/// An operator's lifecycle request, applied at the start of a cycle (and recorded with it, so
/// a replay applies it at the same cycle).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Control {
    /// Nothing.
    #[default]
    None,
    /// Configured → Armed.
    Arm,
    /// Armed → Running.
    Start,
    /// Any → Stopped.
    Stop,
    /// Any → Stopped with [`Reason::NoRig`]: the session gave up waiting for a rig's first
    /// measurement (not an operator's stop).
    GiveUp,
}

/// The emulator: model + supervisor + compensation + limits, one channel per pantograph.
pub struct Emulator<'m> {
    stepper: ModalStepper<'m>,
    settings: EmulatorSettings,
    profile: SpeedProfile,
    channels: Vec<Channel>,
    state: State,
    reason: Reason,
    cycle: u64,
    run_cycles: u64,
    dt_s: f64,
    /// The contact points' readouts of this cycle, one per pantograph.
    readouts: Vec<ContactReadout>,
}

impl<'m> Emulator<'m> {
    /// Builds the emulator around a stepper whose slots use `settings.causality`'s coupling.
    ///
    /// # Errors
    /// A message naming the setting that is invalid.
    pub fn new(
        stepper: ModalStepper<'m>,
        settings: EmulatorSettings,
        profile: SpeedProfile,
    ) -> Result<Self, String> {
        settings.limits.validate()?;
        settings.supervisor.validate()?;
        if settings.period_ns == 0 {
            return Err("period: expected > 0 ns".into());
        }
        if !(settings.duration_s.is_finite() && settings.duration_s > 0.0) {
            return Err(format!(
                "duration_s = {}: expected > 0",
                settings.duration_s
            ));
        }
        let coupling = settings.causality.coupling();
        for i in 0..stepper.pantograph_count() {
            if stepper.coupling(i) != coupling {
                return Err(format!(
                    "pantograph {i}: the model's coupling {:?} does not match the causality {:?}",
                    stepper.coupling(i),
                    settings.causality
                ));
            }
        }
        let dt_s = settings.period_ns as f64 * 1e-9;
        let mut stepper = stepper;
        if let (Some(m), Causality::ForceIn) = (settings.compensation, settings.causality) {
            stepper.set_prediction_horizon_s(m.delay_s);
        }
        let channels = (0..stepper.pantograph_count())
            .map(|i| {
                let (input, output) = match settings.causality {
                    Causality::ForceIn => (
                        stepper.static_force_n(i),
                        stepper.cw_height_at_pantograph_m(i),
                    ),
                    Causality::DisplacementIn => (0.0, stepper.contact_force_n(i)),
                };
                let mut limiter = CommandLimiter::new(settings.limits, dt_s);
                limiter.reset(output);
                Channel {
                    supervisor: Supervisor::new(settings.supervisor, settings.period_ns),
                    predictor: settings.compensation.map(|m| Predictor::new(m, dt_s)),
                    limiter,
                    energy: EnergyMonitor::default(),
                    power: CreatedPowerWatch::new(settings.supervisor.created_power_window_s, dt_s),
                    input,
                    last_command: output,
                    lag_state: None,
                    prev_output: output,
                    seq: 0,
                    held: false,
                }
            })
            .collect();
        let readouts = vec![ContactReadout::default(); stepper.pantograph_count()];
        Ok(Self {
            stepper,
            settings,
            profile,
            channels,
            readouts,
            state: State::Configured,
            reason: Reason::None,
            cycle: 0,
            run_cycles: 0,
            dt_s,
        })
    }

    /// Lifecycle state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Why the emulator left `Running`.
    pub fn reason(&self) -> Reason {
        self.reason
    }

    /// The model.
    pub fn stepper(&self) -> &ModalStepper<'m> {
        &self.stepper
    }

    /// The settings.
    pub fn settings(&self) -> &EmulatorSettings {
        &self.settings
    }

    /// Number of channels (pantographs).
    pub fn channel_count(&self) -> usize {
        self.channels.len()
    }

    /// Energy balance of channel `i`.
    pub fn energy(&self, i: usize) -> EnergyMonitor {
        self.channels[i].energy
    }

    /// The created-power watch of channel `i` (its largest power so far).
    pub fn created_power(&self, i: usize) -> &CreatedPowerWatch {
        &self.channels[i].power
    }

    /// Cycles spent running.
    pub fn run_cycles(&self) -> u64 {
        self.run_cycles
    }

    /// Applies a lifecycle request: Arm (Configured → Armed; the supervisors start from the
    /// links' counters of this cycle), Start (Armed → Running), Stop (any → Stopped, the
    /// command holds; from the safe or fault state the reason is kept), GiveUp (as Stop, with
    /// the reason `NoRig`). Requests that do not fit the state are ignored.
    fn control(&mut self, control: Control, inputs: &[ChannelInput]) {
        match control {
            Control::None => {}
            Control::Arm if self.state == State::Configured => {
                for (c, input) in self.channels.iter_mut().zip(inputs) {
                    c.supervisor.rebase(input.link);
                }
                self.state = State::Armed;
            }
            Control::Start if self.state == State::Armed => self.state = State::Running,
            // A stop from the safe or fault state keeps the reason the run ended for: the
            // report's final reason then says why, not who pressed stop afterwards.
            Control::Stop | Control::GiveUp if self.state.is_safe_or_fault() => {
                let reason = self.reason;
                self.enter(State::Stopped, reason);
            }
            Control::Stop => self.enter(State::Stopped, Reason::Operator),
            Control::GiveUp => self.enter(State::Stopped, Reason::NoRig),
            Control::Arm | Control::Start => {}
        }
    }

    fn enter(&mut self, state: State, reason: Reason) {
        // A fault is never downgraded to the safe state; a stop ends everything.
        if self.state == State::Fault && state == State::Safe {
            return;
        }
        if self.state == State::Stopped {
            return;
        }
        self.state = state;
        self.reason = reason;
    }

    /// One cycle at time `now_ns`: judges each channel's input, steps the model when running,
    /// and writes each channel's command and record.
    ///
    /// # Panics
    /// When the slices do not have one entry per channel.
    ///
    /// # Real-time
    /// Allocation-free: O(modes × interface forces) for the model step.
    pub fn cycle(
        &mut self,
        now_ns: u64,
        control: Control,
        inputs: &[ChannelInput],
        commands: &mut [RigCommand],
        records: &mut [CycleRecord],
    ) {
        let n = self.channels.len();
        assert!(inputs.len() == n && commands.len() == n && records.len() == n);
        self.control(control, inputs);
        for i in 0..n {
            self.channels[i].held = false;
            let verdict =
                self.channels[i]
                    .supervisor
                    .judge(now_ns, &inputs[i].poll, inputs[i].link);
            match verdict {
                Verdict::Fresh(m) => {
                    self.channels[i].input = match self.settings.causality {
                        // The catenary cannot be pulled down: a negative reading is noise.
                        Causality::ForceIn => m.contact_force_n.max(0.0),
                        Causality::DisplacementIn => m.head_displacement_m,
                    };
                }
                Verdict::Hold => self.channels[i].held = true,
                Verdict::Trip { reason, fault } => match self.state {
                    State::Running => {
                        self.enter(if fault { State::Fault } else { State::Safe }, reason)
                    }
                    // Before running, only a fault counts (the rig may not send yet).
                    State::Configured | State::Armed if fault => self.enter(State::Fault, reason),
                    _ => {}
                },
            }
        }
        let mut iterations = 0u32;
        // Whether the readouts were taken after a step of this cycle.
        let mut stepped = false;
        if self.state == State::Running {
            let t = self.run_cycles as f64 * self.dt_s;
            let speed = self.profile.speed_mps(t);
            self.stepper.set_speed_mps(speed);
            for (i, c) in self.channels.iter().enumerate() {
                match self.settings.causality {
                    Causality::ForceIn => self.stepper.set_force_input(i, c.input),
                    Causality::DisplacementIn => self.stepper.set_head_input(i, c.input),
                }
            }
            match self.stepper.step() {
                Ok(it) => {
                    iterations = it as u32;
                    self.run_cycles += 1;
                    let limit = self.settings.supervisor.divergence_limit_m;
                    for (i, r) in self.readouts.iter_mut().enumerate() {
                        *r = self.stepper.contact_readout(i);
                    }
                    stepped = true;
                    let diverged = self.readouts.iter().any(|r| {
                        let d = r.height_m - r.static_height_m;
                        d.is_nan() || d.abs() > limit
                    });
                    if diverged {
                        self.enter(State::Fault, Reason::ModelDivergence);
                    } else if self.run_cycles as f64 * self.dt_s >= self.settings.duration_s {
                        self.enter(State::Stopped, Reason::EndOfRun);
                    }
                }
                Err(SimulationError::OffLine { .. }) => {
                    self.enter(State::Stopped, Reason::EndOfRun)
                }
                Err(_) => self.enter(State::Fault, Reason::ModelDivergence),
            }
        }
        let state = self.state;
        // Whether an interface created more power than allowed (safe state after this cycle).
        let mut active = false;
        if !stepped {
            for (i, r) in self.readouts.iter_mut().enumerate() {
                *r = self.stepper.contact_readout(i);
            }
        }
        for i in 0..n {
            let readout = self.readouts[i];
            let (output, rate) = match self.settings.causality {
                Causality::ForceIn => (readout.height_m, readout.velocity_mps),
                Causality::DisplacementIn => {
                    let f = self.stepper.contact_force_n(i);
                    (f, (f - self.channels[i].prev_output) / self.dt_s)
                }
            };
            let safe_height = self.settings.safe_cw_height_m.unwrap_or_else(|| {
                self.stepper
                    .model()
                    .static_cw_height_m(self.stepper.pantograph_x_m(i))
            });
            let s = &self.settings;
            let c = &mut self.channels[i];
            c.prev_output = output;
            let wanted = match state {
                State::Running => match (c.predictor.as_mut(), s.causality) {
                    // Delay compensation: the command is the CW height predicted τ ahead
                    // (τ = the actuator's delay plus the cycle the measurement takes), in three
                    // parts: the static geometry where the contact point will be (exact); the
                    // modes propagated exactly over τ with their present force; the residual
                    // flexibility's part, the quasi-static answer to the measured force
                    // itself, as it is. The actuator's second-order lag is inverted on request
                    // (`invert_lag`): it needs a rig that accepts the set-point's accelerations,
                    // since the limiter clipping them made the coupling ring (docs/hil.md).
                    (Some(p), Causality::ForceIn) => {
                        let st = &self.stepper;
                        let modal = readout.modal_height_m;
                        let tau = p.model().delay_s;
                        let y = st.static_cw_height_ahead_m(i, tau)
                            + st.cw_modal_forecast_m(i)
                            + (output - modal);
                        if p.model().invert_lag {
                            // The set-point that makes the low-pass output y: u = y + 2ζ/ω·ẏ +
                            // ÿ/ω², the rates by backward differences of y. The limiter below
                            // still bounds u.
                            let dt = self.dt_s;
                            let (y0, v0) = c.lag_state.unwrap_or((y, 0.0));
                            let v = (y - y0) / dt;
                            let a = if c.lag_state.is_some() {
                                (v - v0) / dt
                            } else {
                                0.0
                            };
                            c.lag_state = Some((y, v));
                            let (lead_v, lead_a) = p.model().lag_lead();
                            y + lead_v * v + lead_a * a
                        } else {
                            y
                        }
                    }
                    (Some(p), Causality::DisplacementIn) => p.compensate(output, Some(rate)).0,
                    (None, _) => output,
                },
                State::Configured | State::Armed => output,
                State::Safe | State::Fault => {
                    if let Some(p) = c.predictor.as_mut() {
                        p.reset();
                    }
                    c.lag_state = None;
                    let (target, ramp) = match s.causality {
                        Causality::ForceIn => (safe_height, s.supervisor.safe_ramp_mps),
                        Causality::DisplacementIn => {
                            (s.safe_force_n, s.supervisor.safe_ramp_n_per_s)
                        }
                    };
                    let step = ramp * self.dt_s;
                    c.last_command + (target - c.last_command).clamp(-step, step)
                }
                State::Stopped => c.last_command,
            };
            let mut status = StatusFlags::VALID;
            let mut command = RigCommand {
                seq: c.seq + 1,
                timestamp_ns: now_ns,
                pantograph: i as u32,
                ..RigCommand::default()
            };
            let clipped = match s.causality {
                Causality::ForceIn => {
                    let (y, v, clipped) = c.limiter.position(wanted);
                    command.mode = CommandMode::CwHeight;
                    command.cw_height_m = y;
                    command.cw_velocity_mps = v;
                    c.last_command = y;
                    clipped
                }
                Causality::DisplacementIn => {
                    let (f, clipped) = c.limiter.force(wanted);
                    command.mode = CommandMode::ContactForce;
                    command.contact_force_n = f;
                    c.last_command = f;
                    clipped
                }
            };
            if clipped.any() {
                status |= StatusFlags::SATURATED;
            }
            if state.is_safe_or_fault() || state == State::Stopped {
                status |= StatusFlags::NOT_READY;
            }
            command.status = status;
            c.seq += 1;
            // Energy: force and positions of this cycle on both sides.
            let m = match inputs[i].poll {
                catenary_bridges::Poll::Ready(r) => Some(r.msg),
                _ => None,
            };
            if state == State::Running {
                match s.causality {
                    Causality::ForceIn => {
                        let y = m.map_or(output, |m| m.actuator_position_m);
                        c.energy.update(c.input, output, c.input, y);
                    }
                    Causality::DisplacementIn => {
                        let f = m.map_or(output, |m| m.contact_force_n);
                        c.energy.update(output, c.input, f, c.input);
                    }
                }
                let max_w = s.supervisor.max_created_power_w;
                if let Some(p) = c.power.push(c.energy.difference_j()) {
                    active |= max_w > 0.0 && p > max_w;
                }
            }
            commands[i] = command;
            let r = &mut records[i];
            r.set_input(&inputs[i]);
            r.cycle = self.cycle;
            r.now_ns = now_ns;
            r.pantograph = i as u32;
            r.state = state;
            r.reason = self.reason;
            r.applied_input = c.input;
            r.held = c.held;
            r.control = control;
            r.x_m = self.stepper.pantograph_x_m(i);
            r.speed_mps = self.stepper.speed_mps();
            r.model_output = output;
            r.model_output_rate = rate;
            r.command = command;
            r.clipped =
                clipped.range as u8 | (clipped.rate as u8) << 1 | (clipped.acceleration as u8) << 2;
            r.model_energy_j = c.energy.model_energy_j;
            r.rig_energy_j = c.energy.rig_energy_j;
            r.iterations = iterations;
        }
        if active {
            self.enter(State::Safe, Reason::ActiveInterface);
        }
        self.cycle += 1;
    }
}
