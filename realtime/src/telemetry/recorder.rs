//! [`Recorder`]: a thread draining a [`TelemetryReceiver`] into a user sink.

use std::thread::JoinHandle;
use std::time::Duration;

use serde::Serialize;

use super::channel::TelemetryReceiver;
use crate::error::TelemetryError;

/// Recorder thread settings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecorderConfig {
    /// Sleep between polls when the queue is empty. Default 1 000 000 ns.
    pub poll_interval_ns: u64,
    /// Thread name. Default `telemetry-recorder`.
    pub thread_name: String,
}

impl Default for RecorderConfig {
    fn default() -> Self {
        Self {
            poll_interval_ns: 1_000_000,
            thread_name: "telemetry-recorder".to_owned(),
        }
    }
}

/// Counts returned by [`Recorder::join`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct RecorderCounts {
    /// Samples passed to the sink.
    pub received: u64,
    /// Samples dropped by the sender because the queue was full.
    pub dropped: u64,
}

/// A running recorder thread.
#[derive(Debug)]
pub struct Recorder {
    handle: JoinHandle<RecorderCounts>,
}

impl Recorder {
    /// Spawn a thread that passes every sample to `sink` until the sender is
    /// dropped and the queue is empty.
    ///
    /// # Real-time
    /// Not real-time safe (spawns a thread); the recorder thread is not
    /// real-time and may allocate in `sink`.
    pub fn spawn<T, F>(
        receiver: TelemetryReceiver<T>,
        config: RecorderConfig,
        mut sink: F,
    ) -> Result<Self, TelemetryError>
    where
        T: Copy + Send + 'static,
        F: FnMut(&T) + Send + 'static,
    {
        let poll = Duration::from_nanos(config.poll_interval_ns);
        let handle = std::thread::Builder::new()
            .name(config.thread_name)
            .spawn(move || {
                let mut received = 0u64;
                loop {
                    // Read the flag before draining: samples pushed before the
                    // drop are visible to the drain that follows.
                    let done = receiver.is_sender_dropped();
                    let n = receiver.drain(&mut sink);
                    received += n;
                    if done {
                        break;
                    }
                    if n == 0 {
                        std::thread::sleep(poll);
                    }
                }
                RecorderCounts {
                    received,
                    dropped: receiver.dropped(),
                }
            })
            .map_err(TelemetryError::Spawn)?;
        Ok(Self { handle })
    }

    /// Wait for the thread to finish (drop the sender first).
    pub fn join(self) -> Result<RecorderCounts, TelemetryError> {
        self.handle
            .join()
            .map_err(|_| TelemetryError::RecorderPanicked)
    }

    /// True once the thread has finished.
    pub fn is_finished(&self) -> bool {
        self.handle.is_finished()
    }
}
