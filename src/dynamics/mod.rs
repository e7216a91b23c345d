//! Dynamic simulation of the full nonlinear FEM with moving pantographs.

pub mod columns;
pub mod newmark;
pub mod run;
pub mod simulation;

pub use newmark::Newmark;
pub use simulation::{
    MovingForce, PantographPlacement, Simulation, SimulationCounters, SimulationError,
    SimulationSettings,
};
