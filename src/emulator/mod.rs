//! The hardware-in-the-loop catenary emulator: the reduced modal model in a fixed-rate cycle,
//! exchanging the contact force and the CW height (or the head displacement and the contact
//! force) with a test rig over a [`catenary_bridges::Link`].
//!
//! * [`Emulator`]: one cycle = supervisor verdicts, the model step, delay compensation,
//!   command limits, energy balance, a [`CycleRecord`] per channel. A pure function of its
//!   inputs (no clock, no I/O), hence [`replay`] is bit-exact.
//! * [`Causality`]: force in / displacement out (default) or displacement in / force out.
//! * [`Supervisor`](supervisor::Supervisor): stale, late, degraded, non-finite, implausible
//!   or faulty rig data, and model divergence → safe state or fault.
//! * [`State`]: configure → arm → run → stop, safe state and fault, in every record.
//! * [`CommandLimiter`](limits::CommandLimiter): the rig is never commanded outside its
//!   position, velocity, acceleration, force and force-rate limits.
//! * [`Predictor`](predictor::Predictor): cancels a delay + second-order actuator model.
//! * [`EnergyMonitor`](energy::EnergyMonitor): the energy the interface creates.
//! * [`session`]: the fixed-rate loop around it, with the link and an in-process peer.
//! * [`rig_session`]: simulated rigs in a fixed-rate loop of their own, as a remote peer.
//! * [`config`] / [`setup`]: `configs/emulate/*.toml` and the emulator and rigs built from it.

pub mod config;
pub mod cycle;
pub mod energy;
pub mod lifecycle;
pub mod limits;
pub mod predictor;
pub mod record;
pub mod replay;
pub mod rig_session;
pub mod session;
pub mod setup;
pub mod speed;
pub mod supervisor;

pub use cycle::{Causality, Control, Emulator, EmulatorSettings};
pub use lifecycle::{Reason, State};
pub use record::{ChannelInput, CycleRecord};
