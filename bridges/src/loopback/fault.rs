//! Fault injection for one direction of the loopback link.

use super::rng::XorShift64;
use crate::wire::{Wire, reseal};

/// Largest supported [`FaultSpec::delay_messages`].
pub const MAX_DELAY_MESSAGES: usize = 32;

/// Faults injected on one direction. Probabilities are per message, in
/// `[0, 1]`; all zero (the default) is a perfect link.
///
/// Per message, in this order: drop; replace a float field with NaN/±inf
/// and recompute the CRC (only the finiteness check can catch it); flip one
/// byte (the CRC catches it); hold it back and send it after the next one
/// (swap adjacent); send it twice; then every frame goes through a fixed
/// delay line of `delay_messages` frames.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FaultSpec {
    /// Probability that a message is silently lost.
    pub drop_probability: f64,
    /// Probability that a float field is made NaN or infinite (CRC valid).
    pub non_finite_probability: f64,
    /// Probability that one byte of the frame is flipped (CRC invalid).
    pub corrupt_probability: f64,
    /// Probability that a message is swapped with the next one.
    pub reorder_probability: f64,
    /// Probability that a message is delivered twice.
    pub duplicate_probability: f64,
    /// Every frame is held back until this many later frames were sent
    /// (a fixed latency in messages); at most [`MAX_DELAY_MESSAGES`].
    pub delay_messages: u32,
}

impl FaultSpec {
    /// No faults.
    pub const NONE: Self = Self {
        drop_probability: 0.0,
        non_finite_probability: 0.0,
        corrupt_probability: 0.0,
        reorder_probability: 0.0,
        duplicate_probability: 0.0,
        delay_messages: 0,
    };

    /// Checks ranges; the message names the offending field.
    ///
    /// # Errors
    ///
    /// A probability outside `[0, 1]` (or NaN), or a delay above
    /// [`MAX_DELAY_MESSAGES`].
    pub fn validate(&self) -> Result<(), String> {
        let probabilities = [
            ("drop_probability", self.drop_probability),
            ("non_finite_probability", self.non_finite_probability),
            ("corrupt_probability", self.corrupt_probability),
            ("reorder_probability", self.reorder_probability),
            ("duplicate_probability", self.duplicate_probability),
        ];
        for (name, p) in probabilities {
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("{name} = {p} is not in [0, 1]"));
            }
        }
        if self.delay_messages as usize > MAX_DELAY_MESSAGES {
            return Err(format!(
                "delay_messages = {} exceeds {MAX_DELAY_MESSAGES}",
                self.delay_messages
            ));
        }
        Ok(())
    }
}

/// Faults for both directions, deterministic from `seed`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FaultConfig {
    /// Seed of the fault generators (each direction derives its own).
    pub seed: u64,
    /// Faults on emulator → rig ([`RigCommand`](crate::RigCommand)s).
    pub to_rig: FaultSpec,
    /// Faults on rig → emulator ([`RigMeasurement`](crate::RigMeasurement)s).
    pub to_emulator: FaultSpec,
}

impl FaultConfig {
    /// No faults in either direction.
    pub const NONE: Self = Self {
        seed: 0,
        to_rig: FaultSpec::NONE,
        to_emulator: FaultSpec::NONE,
    };

    /// The same faults in both directions.
    pub const fn symmetric(seed: u64, spec: FaultSpec) -> Self {
        Self {
            seed,
            to_rig: spec,
            to_emulator: spec,
        }
    }
}

/// Faults injected so far on one direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FaultCounts {
    /// Messages dropped.
    pub dropped: u64,
    /// Messages given a non-finite float (CRC recomputed).
    pub non_finite: u64,
    /// Messages with one byte flipped.
    pub corrupted: u64,
    /// Messages swapped with their successor.
    pub reordered: u64,
    /// Messages sent twice.
    pub duplicated: u64,
    /// Frames that went through the delay line.
    pub delayed: u64,
    /// Extra frames (duplicates, released ones) lost to a full queue.
    pub overflow: u64,
}

/// Applies a [`FaultSpec`] to the frames of one direction. Fixed-size
/// state: the reorder slot and the delay line are pre-allocated arrays.
#[derive(Debug, Clone)]
pub(crate) struct Injector<T: Wire> {
    spec: FaultSpec,
    rng: XorShift64,
    counts: FaultCounts,
    held: Option<T::Frame>,
    line: [T::Frame; MAX_DELAY_MESSAGES + 1],
    line_head: usize,
    line_len: usize,
}

impl<T: Wire> Injector<T> {
    /// Injector for `spec` (validated by the caller), seeded with `seed`.
    pub(crate) fn new(spec: FaultSpec, seed: u64) -> Self {
        Self {
            spec,
            rng: XorShift64::new(seed),
            counts: FaultCounts::default(),
            held: None,
            line: [T::ZERO_FRAME; MAX_DELAY_MESSAGES + 1],
            line_head: 0,
            line_len: 0,
        }
    }

    /// Changes the faults (validated by the caller); keeps frames in flight.
    pub(crate) fn set_spec(&mut self, spec: FaultSpec) {
        self.spec = spec;
    }

    /// Faults injected so far.
    pub(crate) const fn counts(&self) -> FaultCounts {
        self.counts
    }

    /// Discards frames held back (on close).
    pub(crate) fn clear(&mut self) {
        self.held = None;
        self.line_head = 0;
        self.line_len = 0;
    }

    /// Applies the faults to `frame`, handing every resulting frame to
    /// `emit` (which returns `false` when the queue is full).
    pub(crate) fn process(&mut self, mut frame: T::Frame, mut emit: impl FnMut(T::Frame) -> bool) {
        let spec = self.spec;
        if self.rng.chance(spec.drop_probability) {
            self.counts.dropped += 1;
            return;
        }
        if self.rng.chance(spec.non_finite_probability) && self.poison(&mut frame) {
            self.counts.non_finite += 1;
        }
        if self.rng.chance(spec.corrupt_probability) {
            let bytes = frame.as_mut();
            let at = self.rng.below(bytes.len());
            let flip = 1 + self.rng.below(255) as u8;
            if let Some(b) = bytes.get_mut(at) {
                *b ^= flip;
                self.counts.corrupted += 1;
            }
        }
        if let Some(earlier) = self.held.take() {
            self.delay(frame, &mut emit);
            self.delay(earlier, &mut emit);
        } else if self.rng.chance(spec.reorder_probability) {
            self.held = Some(frame);
            self.counts.reordered += 1;
            return;
        } else {
            self.delay(frame, &mut emit);
        }
        if self.rng.chance(spec.duplicate_probability) {
            self.counts.duplicated += 1;
            self.delay(frame, &mut emit);
        }
    }

    /// Writes NaN or ±inf into a random float field and reseals the frame.
    fn poison(&mut self, frame: &mut T::Frame) -> bool {
        let fields = T::FLOAT_FIELDS;
        let Some(&(_, offset)) = fields.get(self.rng.below(fields.len())) else {
            return false;
        };
        let value = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][self.rng.below(3)];
        let bytes = frame.as_mut();
        let Some(dst) = bytes.get_mut(offset..offset + 8) else {
            return false;
        };
        dst.copy_from_slice(&value.to_le_bytes());
        reseal(bytes);
        true
    }

    /// Passes `frame` through the delay line, emitting what falls out.
    fn delay(&mut self, frame: T::Frame, emit: &mut impl FnMut(T::Frame) -> bool) {
        let depth = (self.spec.delay_messages as usize).min(MAX_DELAY_MESSAGES);
        if depth == 0 && self.line_len == 0 {
            self.out(frame, emit);
            return;
        }
        if depth > 0 {
            self.counts.delayed += 1;
        }
        let cap = self.line.len();
        self.line[(self.line_head + self.line_len) % cap] = frame;
        self.line_len += 1;
        while self.line_len > depth {
            let oldest = self.line[self.line_head];
            self.line_head = (self.line_head + 1) % cap;
            self.line_len -= 1;
            self.out(oldest, emit);
        }
    }

    fn out(&mut self, frame: T::Frame, emit: &mut impl FnMut(T::Frame) -> bool) {
        if !emit(frame) {
            self.counts.overflow += 1;
        }
    }
}
