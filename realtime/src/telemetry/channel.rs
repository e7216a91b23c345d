//! Bounded lock-free telemetry queue: [`channel`], [`TelemetrySender`],
//! [`TelemetryReceiver`].

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crossbeam_queue::ArrayQueue;

use crate::error::ConfigError;

#[derive(Debug)]
struct Shared<T> {
    queue: ArrayQueue<T>,
    sent: AtomicU64,
    dropped: AtomicU64,
    sender_alive: AtomicBool,
}

/// Cycle side of the queue. Not `Clone`: one producer.
#[derive(Debug)]
pub struct TelemetrySender<T> {
    shared: Arc<Shared<T>>,
}

/// Recorder side of the queue.
#[derive(Debug)]
pub struct TelemetryReceiver<T> {
    shared: Arc<Shared<T>>,
}

/// Create a queue holding up to `capacity` samples (allocated here, once).
///
/// # Real-time
/// Not real-time safe (allocates); call at set-up.
pub fn channel<T: Copy + Send>(
    capacity: usize,
) -> Result<(TelemetrySender<T>, TelemetryReceiver<T>), ConfigError> {
    if capacity == 0 {
        return Err(ConfigError::ZeroCapacity);
    }
    let shared = Arc::new(Shared {
        queue: ArrayQueue::new(capacity),
        sent: AtomicU64::new(0),
        dropped: AtomicU64::new(0),
        sender_alive: AtomicBool::new(true),
    });
    Ok((
        TelemetrySender {
            shared: Arc::clone(&shared),
        },
        TelemetryReceiver { shared },
    ))
}

impl<T: Copy + Send> TelemetrySender<T> {
    /// Queue `sample`; when the queue is full, drop it, count the drop and
    /// return `false`.
    ///
    /// # Real-time
    /// Real-time safe: never blocks, never allocates (atomics only).
    pub fn try_send(&self, sample: T) -> bool {
        match self.shared.queue.push(sample) {
            Ok(()) => {
                self.shared.sent.fetch_add(1, Ordering::Relaxed);
                true
            }
            Err(_) => {
                self.shared.dropped.fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Samples dropped so far because the queue was full.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn dropped(&self) -> u64 {
        self.shared.dropped.load(Ordering::Relaxed)
    }

    /// Queue capacity.
    pub fn capacity(&self) -> usize {
        self.shared.queue.capacity()
    }
}

impl<T> Drop for TelemetrySender<T> {
    fn drop(&mut self) {
        self.shared.sender_alive.store(false, Ordering::Release);
    }
}

impl<T: Copy + Send> TelemetryReceiver<T> {
    /// Take one sample, if any.
    ///
    /// # Real-time
    /// Real-time safe (lock-free pop).
    pub fn try_recv(&self) -> Option<T> {
        self.shared.queue.pop()
    }

    /// Pass every queued sample to `sink`; returns how many.
    ///
    /// # Real-time
    /// Lock-free; as real-time safe as `sink`.
    pub fn drain<F: FnMut(&T)>(&self, mut sink: F) -> u64 {
        let mut n = 0;
        while let Some(sample) = self.shared.queue.pop() {
            sink(&sample);
            n += 1;
        }
        n
    }

    /// True once the sender has been dropped (samples may still be queued).
    pub fn is_sender_dropped(&self) -> bool {
        !self.shared.sender_alive.load(Ordering::Acquire)
    }

    /// Samples accepted by the queue so far.
    pub fn sent(&self) -> u64 {
        self.shared.sent.load(Ordering::Relaxed)
    }

    /// Samples dropped so far because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.shared.dropped.load(Ordering::Relaxed)
    }

    /// Samples currently queued.
    pub fn len(&self) -> usize {
        self.shared.queue.len()
    }

    /// True when nothing is queued.
    pub fn is_empty(&self) -> bool {
        self.shared.queue.is_empty()
    }
}
