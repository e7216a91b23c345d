//! [`record_to_mcap`]: a telemetry [`Recorder`] thread whose sink writes the
//! queued samples into an [`McapWriter`], and [`McapRecorder::finish`],
//! which adds the `recording` metadata record and completes the file.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, PoisonError};

use serde::Serialize;

use super::error::McapWriteError;
use super::writer::{McapWriter, TypedChannel};
use crate::telemetry::{Recorder, RecorderConfig, TelemetryReceiver};

/// Name of the metadata record written by [`McapRecorder::finish`].
pub const RECORDING_METADATA: &str = "recording";

/// Header fields of one message, taken from a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stamp {
    /// Log time (readers order by it), e.g. the cycle's deadline.
    pub log_time_ns: u64,
    /// Publish time, e.g. the end of the cycle's compute.
    pub publish_time_ns: u64,
    /// Sequence number, e.g. the cycle index (wrapping to `u32`).
    pub sequence: u32,
}

/// What [`McapRecorder::finish`] counted; also written, as decimal strings
/// under the same names, in the file's `recording` metadata record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct RecordingCounts {
    /// Samples the queue accepted and the recorder took.
    pub received: u64,
    /// Samples the cycle could not queue (queue full); never in the file.
    pub dropped: u64,
    /// Samples fully written (every message of the sample).
    pub written: u64,
    /// Samples whose write failed (see [`McapWriteError::SamplesFailed`]).
    pub failed: u64,
}

struct SinkState {
    writer: McapWriter,
    written: u64,
    failed: u64,
    first_error: Option<McapWriteError>,
}

/// A recorder thread writing samples into an MCAP file; finish it with
/// [`finish`](Self::finish) once the cycle's sender is dropped.
///
/// # Real-time
/// NOT cycle-safe: keep it on the set-up/tear-down side; the cycle holds
/// only the [`TelemetrySender`](crate::telemetry::TelemetrySender).
#[derive(Debug)]
pub struct McapRecorder {
    path: PathBuf,
    recorder: Recorder,
    state: Arc<Mutex<Option<SinkState>>>,
}

impl std::fmt::Debug for SinkState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SinkState")
            .field("written", &self.written)
            .field("failed", &self.failed)
            .finish_non_exhaustive()
    }
}

/// Spawn a recorder thread that drains `receiver` and passes every sample,
/// with the writer, to `write_sample` (which may write one sample to one or
/// several channels). A failed sample is counted, the first error kept, and
/// recording goes on.
///
/// The cycle only calls [`TelemetrySender::try_send`](crate::telemetry::TelemetrySender::try_send)
/// with a `Copy` sample; everything else happens on this thread.
///
/// # Real-time
/// NOT cycle-safe: spawns a thread; the thread allocates and does file I/O.
/// (The writer is behind a mutex that only this thread takes until
/// [`McapRecorder::finish`], so it is never contended.)
pub fn record_to_mcap<T, F>(
    receiver: TelemetryReceiver<T>,
    writer: McapWriter,
    config: RecorderConfig,
    mut write_sample: F,
) -> Result<McapRecorder, McapWriteError>
where
    T: Copy + Send + 'static,
    F: FnMut(&mut McapWriter, &T) -> Result<(), McapWriteError> + Send + 'static,
{
    let path = writer.path().to_path_buf();
    let state = Arc::new(Mutex::new(Some(SinkState {
        writer,
        written: 0,
        failed: 0,
        first_error: None,
    })));
    let sink_state = Arc::clone(&state);
    let recorder = Recorder::spawn(receiver, config, move |sample: &T| {
        let mut guard = sink_state.lock().unwrap_or_else(PoisonError::into_inner);
        let Some(s) = guard.as_mut() else { return };
        match write_sample(&mut s.writer, sample) {
            Ok(()) => s.written += 1,
            Err(e) => {
                s.failed += 1;
                s.first_error.get_or_insert(e);
            }
        }
    })
    .map_err(|source| McapWriteError::Recorder {
        path: path.clone(),
        source,
    })?;
    Ok(McapRecorder {
        path,
        recorder,
        state,
    })
}

/// [`record_to_mcap`] for the common case: each sample is one message on
/// `channel`, with its header fields from `stamp`.
///
/// # Real-time
/// NOT cycle-safe (see [`record_to_mcap`]).
pub fn record_channel_to_mcap<T, S>(
    receiver: TelemetryReceiver<T>,
    writer: McapWriter,
    config: RecorderConfig,
    channel: TypedChannel<T>,
    stamp: S,
) -> Result<McapRecorder, McapWriteError>
where
    T: Copy + Send + Serialize + 'static,
    S: Fn(&T) -> Stamp + Send + 'static,
{
    record_to_mcap(receiver, writer, config, move |w, sample| {
        let s = stamp(sample);
        w.write(
            &channel,
            s.log_time_ns,
            s.publish_time_ns,
            s.sequence,
            sample,
        )
    })
}

impl McapRecorder {
    /// True once the thread has ended (the sender was dropped and the queue
    /// drained).
    pub fn is_finished(&self) -> bool {
        self.recorder.is_finished()
    }

    /// Wait for the thread (drop the sender first, or this waits forever),
    /// write the `recording` metadata record (`received`, `dropped`,
    /// `written`, `failed`, and `first_error` if any) and finish the file.
    ///
    /// Returns [`McapWriteError::SamplesFailed`] if any sample failed, or
    /// [`McapWriteError::Recorder`] if the sample closure panicked (the file
    /// is completed all the same, with `recorder_panicked = true`).
    ///
    /// # Real-time
    /// NOT cycle-safe.
    pub fn finish(self) -> Result<RecordingCounts, McapWriteError> {
        let joined = self.recorder.join();
        let state = self
            .state
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        let Some(mut state) = state else {
            unreachable!("the sink state is taken only here, once");
        };
        let mut entries = BTreeMap::from([
            ("written".to_owned(), state.written.to_string()),
            ("failed".to_owned(), state.failed.to_string()),
        ]);
        if let Some(e) = &state.first_error {
            entries.insert("first_error".to_owned(), e.to_string());
        }
        let queue = match joined {
            Ok(queue) => queue,
            Err(source) => {
                // The sink panicked: still complete the file with what was
                // written, and say so; the panic is the error reported.
                entries.insert("recorder_panicked".to_owned(), "true".to_owned());
                let _ = state.writer.add_metadata(RECORDING_METADATA, entries);
                let _ = state.writer.finish();
                return Err(McapWriteError::Recorder {
                    path: self.path,
                    source,
                });
            }
        };
        let counts = RecordingCounts {
            received: queue.received,
            dropped: queue.dropped,
            written: state.written,
            failed: state.failed,
        };
        entries.insert("received".to_owned(), counts.received.to_string());
        entries.insert("dropped".to_owned(), counts.dropped.to_string());
        let SinkState {
            mut writer,
            first_error,
            ..
        } = state;
        let completed = writer
            .add_metadata(RECORDING_METADATA, entries)
            .and_then(|()| writer.finish());
        // A failed sample is the first cause (a full disk, a file-size limit): completing the
        // file then fails for the same reason, and that later error would hide it.
        match (first_error, completed) {
            (Some(first), _) => Err(McapWriteError::SamplesFailed {
                failed: counts.failed,
                first: Box::new(first),
            }),
            (None, Err(e)) => Err(e),
            (None, Ok(())) => Ok(counts),
        }
    }
}
