//! Errors of the MCAP writer ([`McapWriteError`]) and reader ([`McapReadError`]).
//!
//! Every variant names the file; message-level variants also name the topic
//! and the message index (0-based, in log-time order for the reader, in
//! write order for the writer).

use std::path::PathBuf;

use thiserror::Error;

use super::validate::RecordAt;
use crate::error::TelemetryError;

/// Failure while writing an MCAP recording.
#[derive(Debug, Error)]
pub enum McapWriteError {
    /// The file could not be created.
    #[error("{}: cannot create the recording: {source}", path.display())]
    Create {
        /// File being written.
        path: PathBuf,
        /// Operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP library refused an operation (I/O failure underneath, too
    /// many channels, write after an earlier failure…).
    #[error("{}: cannot {action}: {source}", path.display())]
    Mcap {
        /// File being written.
        path: PathBuf,
        /// What was being done, e.g. "write the metadata record `run`".
        action: String,
        /// Error of the `mcap` crate.
        #[source]
        source: mcap::McapError,
    },
    /// Flushing the file after the summary failed.
    #[error("{}: cannot flush the finished recording: {source}", path.display())]
    Flush {
        /// File being written.
        path: PathBuf,
        /// Operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A second channel was registered on a topic (topics are unique here:
    /// the reader looks channels up by topic).
    #[error("{}: topic `{topic}` is already registered", path.display())]
    DuplicateTopic {
        /// File being written.
        path: PathBuf,
        /// The topic.
        topic: String,
    },
    /// The JSON Schema given for a channel is not valid JSON.
    #[error("{}: the JSON Schema of topic `{topic}` is not valid JSON: {source}", path.display())]
    InvalidSchema {
        /// File being written.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Parser error.
        #[source]
        source: serde_json::Error,
    },
    /// A value could not be serialised to JSON.
    #[error("{}: topic `{topic}` message {index}: cannot encode as JSON: {source}", path.display())]
    Serialize {
        /// File being written.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Index of the message on its channel (write order).
        index: u64,
        /// Serialiser error.
        #[source]
        source: serde_json::Error,
    },
    /// A float in the value is NaN or infinite: JSON cannot hold it, and
    /// turning it into `null` would break replay, so it is rejected.
    #[error(
        "{}: topic `{topic}` message {index}: field `{field}` is {value}; JSON has no \
         non-finite numbers (record it as an Option or a flag instead)",
        path.display()
    )]
    NonFinite {
        /// File being written.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Index of the message on its channel (write order).
        index: u64,
        /// Path of the field inside the value, e.g. `outputs.force[2]`.
        field: String,
        /// The offending value (`NaN`, `inf` or `-inf`).
        value: f64,
    },
    /// A [`TypedChannel`](super::TypedChannel) was used with a writer that
    /// did not register it.
    #[error("{}: channel `{topic}` belongs to another McapWriter", path.display())]
    ForeignChannel {
        /// File being written.
        path: PathBuf,
        /// Topic of the foreign channel.
        topic: String,
    },
    /// The recorder thread could not be spawned or panicked.
    #[error("{}: recorder thread: {source}", path.display())]
    Recorder {
        /// File being written.
        path: PathBuf,
        /// Telemetry error.
        #[source]
        source: TelemetryError,
    },
    /// Some samples could not be written by the recorder thread (the file
    /// was still finished; its `recording` metadata counts the failures).
    #[error("{failed} sample(s) could not be recorded; first: {first}")]
    SamplesFailed {
        /// Number of samples whose write failed.
        failed: u64,
        /// The first failure.
        #[source]
        first: Box<McapWriteError>,
    },
}

/// Failure while reading an MCAP recording.
#[derive(Debug, Error)]
pub enum McapReadError {
    /// The file could not be read.
    #[error("{}: cannot read the recording", path.display())]
    Read {
        /// File being read.
        path: PathBuf,
        /// Operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a complete MCAP file (truncated, unfinished, or
    /// damaged), or one of its records is corrupt. The message says what
    /// failed and, where known, at which record and byte offset; the mcap
    /// crate's error is the source (not repeated in the message).
    #[error("{}: damaged recording: {what}{}", path.display(), location(at, *file_len))]
    Corrupt {
        /// File being read.
        path: PathBuf,
        /// What failed, e.g. "a chunk does not decompress".
        what: String,
        /// The top-level record the check failed in, when known (boxed: errors stay small).
        at: Option<Box<RecordAt>>,
        /// Size of the file \[bytes\].
        file_len: u64,
        /// Error of the `mcap` crate.
        #[source]
        source: McapCause,
    },
    /// The file has no summary section (written without one, or the
    /// writer was never finished).
    #[error("{}: no summary section (the recording was not finished?)", path.display())]
    NoSummary {
        /// File being read.
        path: PathBuf,
    },
    /// No channel has this topic.
    #[error("{}: no topic `{topic}` (topics: {available:?})", path.display())]
    UnknownTopic {
        /// File being read.
        path: PathBuf,
        /// Requested topic.
        topic: String,
        /// Topics present in the file.
        available: Vec<String>,
    },
    /// The topic's messages are not JSON.
    #[error("{}: topic `{topic}` has message encoding `{encoding}`, expected `json`", path.display())]
    Encoding {
        /// File being read.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its message encoding.
        encoding: String,
    },
    /// A message record of the topic could not be read.
    #[error("{}: topic `{topic}` message {index} cannot be read", path.display())]
    Message {
        /// File being read.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Index of the message in log-time order (0-based).
        index: u64,
        /// Error of the `mcap` crate.
        #[source]
        source: McapCause,
    },
    /// A message does not decode into the requested type.
    #[error("{}: topic `{topic}` message {index}: cannot decode as {type_name}", path.display())]
    Decode {
        /// File being read.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Index of the message in log-time order (0-based).
        index: u64,
        /// Requested Rust type.
        type_name: &'static str,
        /// Deserialiser error.
        #[source]
        source: serde_json::Error,
    },
    /// The summary's message count for the topic differs from the messages
    /// found (damaged indexes).
    #[error("{}: topic `{topic}`: summary counts {expected} messages, found {found}", path.display())]
    CountMismatch {
        /// File being read.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Count in the summary statistics.
        expected: u64,
        /// Messages found.
        found: u64,
    },
}

/// ` (in record 2 (chunk, bytes 863 to 138527) of the 205305-byte file)`, or the file size
/// alone.
fn location(at: &Option<Box<RecordAt>>, file_len: u64) -> String {
    match at {
        Some(a) => format!(" (in {a} of the {file_len}-byte file)"),
        None => format!(" (a {file_len}-byte file)"),
    }
}

/// An error of the `mcap` crate as a cause, on one line: a record that does not parse ends the
/// chain at "Record parse failed" (the parser's own error below it is a multi-line,
/// terminal-coloured trace of its fields, not a message).
#[derive(Debug)]
pub struct McapCause(pub mcap::McapError);

impl std::fmt::Display for McapCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for McapCause {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.0 {
            mcap::McapError::Parse(_) => None,
            other => std::error::Error::source(other),
        }
    }
}

impl From<mcap::McapError> for McapCause {
    fn from(e: mcap::McapError) -> Self {
        Self(e)
    }
}
