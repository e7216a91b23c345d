//! Statics: shape finding under gravity, nonlinear static solves with tension-only droppers,
//! and the elasticity report.

pub mod nonlinear;
pub mod report;
pub mod shape;
pub mod wire;

pub use nonlinear::{NonlinearStatic, solve_static};
pub use report::{DEFAULT_ELASTICITY_FORCE_N, Prepared, SpanPoint, StaticReport, analyse, prepare};
pub use shape::{DropperState, StaticState, find_shape};
