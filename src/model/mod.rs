//! Validated model types. A value of these types is valid by construction: it was built from a
//! spec by `crate::spec` (or in code through the same checks), so the physics never re-checks it.

pub mod line;
pub mod pantograph;

pub use line::{
    Anchoring, DropperStiffness, Line, MessengerSupport, SteadyArm, SteadyArmStatic, Wire,
};
pub use pantograph::{ContactForceControl, LumpedMass, Pantograph, StaticUplift};

/// Standard gravity [m/s²].
pub const GRAVITY_MPS2: f64 = 9.81;

/// Converts a speed in km/h (used only at the edges) to m/s.
pub fn kmh_to_mps(speed_kmh: f64) -> f64 {
    speed_kmh / 3.6
}
