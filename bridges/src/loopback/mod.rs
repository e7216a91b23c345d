//! In-process loopback link with deterministic fault injection.
//!
//! [`pair`] returns the two connected ends: an [`EmulatorEnd`] and a
//! [`RigEnd`]. Each direction is a pre-allocated bounded lock-free queue
//! ([`crossbeam_queue::ArrayQueue`]) of encoded frames, so messages go
//! through the real wire encoding and an injected corruption is caught by
//! the real decoder. Faults ([`FaultSpec`]) are applied by the sending end,
//! deterministically from [`FaultConfig::seed`], and counted
//! ([`LoopbackEnd::injected`]). The ends are `Send` and may live on
//! different threads.
//!
//! # Real-time
//!
//! [`pair`] and `open`/`close` allocate or drain; `send`, `poll`,
//! `poll_latest`, `stats` and `injected` are real-time safe: no blocking, no
//! allocation (checked by the `alloc` test).

mod end;
mod fault;
mod rng;

pub use end::LoopbackEnd;
pub use fault::{FaultConfig, FaultCounts, FaultSpec, MAX_DELAY_MESSAGES};

use std::sync::Arc;

use crossbeam_queue::ArrayQueue;

use crate::link::LinkError;
use crate::receiver::DEFAULT_STALE_AFTER_CYCLES;
use crate::{RigCommand, RigMeasurement};

/// The emulator's end: sends [`RigCommand`], receives [`RigMeasurement`].
pub type EmulatorEnd = LoopbackEnd<RigCommand, RigMeasurement>;
/// The rig's end: sends [`RigMeasurement`], receives [`RigCommand`].
pub type RigEnd = LoopbackEnd<RigMeasurement, RigCommand>;

/// Largest accepted queue capacity, in frames.
pub const MAX_CAPACITY: usize = 1 << 20;

/// Full configuration of a loopback pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopbackConfig {
    /// Frames each direction's queue holds (1 to [`MAX_CAPACITY`]).
    pub capacity: usize,
    /// Empty polls before the peer is reported stale (both ends).
    pub stale_after_cycles: u64,
    /// Faults per direction.
    pub faults: FaultConfig,
}

impl LoopbackConfig {
    /// `capacity` frames per direction, default staleness, no faults.
    pub const fn new(capacity: usize) -> Self {
        Self {
            capacity,
            stale_after_cycles: DEFAULT_STALE_AFTER_CYCLES,
            faults: FaultConfig::NONE,
        }
    }
}

/// A connected, unopened pair with `capacity` frames per direction and the
/// given faults.
///
/// ```
/// use catenary_bridges::loopback::{self, FaultConfig};
/// let (emulator, rig) = loopback::pair(16, FaultConfig::NONE)?;
/// # drop((emulator, rig));
/// # Ok::<(), catenary_bridges::LinkError>(())
/// ```
///
/// # Errors
///
/// [`LinkError::InvalidConfig`] for a capacity of 0 or above
/// [`MAX_CAPACITY`], or an invalid [`FaultSpec`].
///
/// # Real-time
///
/// Set-up time: allocates both queues.
pub fn pair(capacity: usize, faults: FaultConfig) -> Result<(EmulatorEnd, RigEnd), LinkError> {
    pair_with(LoopbackConfig {
        faults,
        ..LoopbackConfig::new(capacity)
    })
}

/// Like [`pair`], with the full configuration.
///
/// # Errors
///
/// As [`pair`].
///
/// # Real-time
///
/// Set-up time: allocates both queues.
pub fn pair_with(config: LoopbackConfig) -> Result<(EmulatorEnd, RigEnd), LinkError> {
    if config.capacity == 0 || config.capacity > MAX_CAPACITY {
        return Err(LinkError::InvalidConfig(format!(
            "capacity {} is not in 1..={MAX_CAPACITY}",
            config.capacity
        )));
    }
    let f = config.faults;
    for (direction, spec) in [("to_rig", f.to_rig), ("to_emulator", f.to_emulator)] {
        spec.validate()
            .map_err(|e| LinkError::InvalidConfig(format!("{direction}: {e}")))?;
    }
    let commands = Arc::new(ArrayQueue::new(config.capacity));
    let measurements = Arc::new(ArrayQueue::new(config.capacity));
    let emulator = LoopbackEnd::new(
        Arc::clone(&commands),
        Arc::clone(&measurements),
        f.to_rig,
        f.seed,
        config.stale_after_cycles,
    );
    let rig = LoopbackEnd::new(
        measurements,
        commands,
        f.to_emulator,
        f.seed ^ 0xA5A5_5A5A_C3C3_3C3C,
        config.stale_after_cycles,
    );
    Ok((emulator, rig))
}
