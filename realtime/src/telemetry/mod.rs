//! Telemetry from the cycle to a recorder thread through a bounded
//! lock-free queue. The cycle side never blocks or allocates; a full queue
//! drops the sample and counts it.

mod channel;
mod recorder;

pub use channel::{TelemetryReceiver, TelemetrySender, channel};
pub use recorder::{Recorder, RecorderConfig, RecorderCounts};
