//! The simulated test rig: a pantograph on a bench under an actuator whose tip plays the
//! contact wire, speaking the rig link's messages ([`RigCommand`] in, [`RigMeasurement`] out)
//! once per cycle.
//!
//! - [`actuator`]: [`ActuatorDynamics`] (delay + second-order low-pass, the model the
//!   emulator's delay compensation shares) and the allocation-free [`Actuator`] with its
//!   stroke, velocity and force limits.
//! - [`config`]: [`RigConfig`], the `configs/rigs/*.toml` file.
//! - [`simulated`]: [`SimulatedRig`], one cycle per [`SimulatedRig::step`], in either
//!   [`Causality`].
//! - `chain` (private): the pantograph chain stepped in place (Newmark average acceleration);
//!   [`noise`]: the seeded Gaussian load-cell noise.
//!
//! Pure like the rest of the physics: the rig's time is its step count × period; no clocks,
//! threads or files (except [`RigConfig::load`]).
//!
//! [`RigCommand`]: catenary_bridges::RigCommand
//! [`RigMeasurement`]: catenary_bridges::RigMeasurement

pub mod actuator;
mod chain;
pub mod config;
mod error;
pub mod noise;
pub mod simulated;

pub use actuator::{
    Actuator, ActuatorDynamics, ActuatorError, ActuatorLimits, ActuatorOutput, MAX_DELAY_S,
};
pub use config::{RIG_SCHEMA_VERSION, RigConfig};
pub use error::RigError;
pub use noise::GaussianNoise;
pub use simulated::{Causality, SimulatedRig};
