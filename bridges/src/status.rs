//! Status bits carried by every message.

use bitflags::bitflags;

bitflags! {
    /// Status bits of a [`RigMeasurement`](crate::RigMeasurement) or
    /// [`RigCommand`](crate::RigCommand), 32 bits on the wire.
    ///
    /// Unknown bits are preserved by decoding (forward compatible).
    #[repr(transparent)]
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    pub struct StatusFlags: u32 {
        /// The sender vouches for the values in this message.
        const VALID = 1 << 0;
        /// Emergency stop is active on the sender's side.
        const ESTOP = 1 << 1;
        /// The actuator reports a fault.
        const ACTUATOR_FAULT = 1 << 2;
        /// A value was clipped to its admissible range.
        const SATURATED = 1 << 3;
        /// A sensor reports a fault or out-of-range reading.
        const SENSOR_FAULT = 1 << 4;
        /// A force limit was reached.
        const FORCE_LIMIT = 1 << 5;
        /// The sender sees its link degraded (stale peer, back-pressure).
        const LINK_DEGRADED = 1 << 6;
        /// The sender is in a warm-up / homing phase, not yet in closed loop.
        const NOT_READY = 1 << 7;
    }
}
