//! MCAP recording and reading: JSON messages with JSON Schemas, readable by
//! Foxglove and the Python `mcap` package, read back bit-exactly for replay.
//!
//! * [`McapWriter`] / [`TypedChannel`]: channels by topic, typed messages,
//!   file-level metadata, [`McapWriter::finish`];
//! * [`McapReader`]: channels, metadata, and one topic's messages decoded
//!   as `T` in log-time order ([`Recorded`]);
//! * [`record_to_mcap`] / [`record_channel_to_mcap`]: the telemetry
//!   recorder thread writing into a file, with a `recording` metadata
//!   record of received/dropped/written counts;
//! * errors [`McapWriteError`] / [`McapReadError`] name file, topic and
//!   message index.
//!
//! Floats: written as the shortest decimal that reads back to the same bits;
//! NaN and ±∞ are rejected at write ([`McapWriteError::NonFinite`]), since
//! JSON cannot hold them.
//!
//! # Real-time
//! Nothing here is cycle-safe: the cycle only sends `Copy` samples through
//! [`telemetry::TelemetrySender::try_send`](crate::telemetry::TelemetrySender::try_send).
//!
//! # Example
//!
//! ```
//! use catenary_realtime::recording::{self, McapReader, McapWriter, Stamp};
//! use catenary_realtime::telemetry;
//! use serde::{Deserialize, Serialize};
//!
//! #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
//! struct Sample { cycle: u32, t_ns: u64, force: f64 }
//!
//! const SCHEMA: &str = r#"{"type":"object","properties":{
//!     "cycle":{"type":"integer"},"t_ns":{"type":"integer"},"force":{"type":"number"}}}"#;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let path = std::env::temp_dir().join(format!("doc-{}.mcap", std::process::id()));
//! let mut writer = McapWriter::create(&path)?;
//! let channel = writer.add_channel::<Sample>("/samples", "Sample", SCHEMA)?;
//! let (tx, rx) = telemetry::channel::<Sample>(64)?;
//! let recorder = recording::record_channel_to_mcap(rx, writer, Default::default(), channel,
//!     |s: &Sample| Stamp { log_time_ns: s.t_ns, publish_time_ns: s.t_ns, sequence: s.cycle })?;
//! for cycle in 0..10 { // the cycle: never blocks
//!     while !tx.try_send(Sample { cycle, t_ns: 1_000 * u64::from(cycle), force: 0.1 }) {
//!         std::thread::yield_now(); // a doc test wants every sample; a cycle would drop it
//!     }
//! }
//! drop(tx);
//! let counts = recorder.finish()?;
//! assert_eq!((counts.written, counts.dropped), (10, 0));
//!
//! let reader = McapReader::open(&path)?;
//! let back = reader.read_all::<Sample>("/samples")?;
//! assert_eq!(back.len(), 10);
//! assert_eq!(back[3].value.force.to_bits(), 0.1f64.to_bits());
//! assert_eq!(reader.metadata_named("recording").unwrap()["written"], "10");
//! # std::fs::remove_file(&path)?;
//! # Ok(())
//! # }
//! ```

mod error;
mod finite;
mod reader;
mod recorder;
mod validate;
mod writer;

pub use error::{McapCause, McapReadError, McapWriteError};
pub use reader::{ChannelInfo, McapReader, Messages, MetadataRecord, Recorded};
pub use recorder::{
    McapRecorder, RECORDING_METADATA, RecordingCounts, Stamp, record_channel_to_mcap,
    record_to_mcap,
};
pub use validate::RecordAt;
pub use writer::{ChunkCompression, MESSAGE_ENCODING, McapWriter, SCHEMA_ENCODING, TypedChannel};
