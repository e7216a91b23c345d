//! Bad input on the receive side of the byte-frame transports: ≥ 10⁶
//! wire frames per message type (`RigMeasurement`, `RigCommand`) of every
//! bit pattern through [`FrameReceiver::poll_from`] and
//! [`FrameReceiver::poll_latest_from`], the code the loopback, ROS 2 and
//! CAN links run on each received frame (CRC, version, kind, field checks,
//! sequence classification, staleness), compared poll by poll with an
//! independent model (`receive_fuzz::Oracle`): never a panic, only valid
//! fresh messages delivered, every rejection counted under its cause.
//!
//! Frames are built at the documented offsets with a valid CRC and then
//! sometimes damaged (bytes flipped after the CRC, random bytes, another
//! version or kind with a valid CRC, no CRC), so that every check is
//! reached. `codec.rs` fuzzes the decoder alone (10⁴ cases per property);
//! `can_fuzz.rs` and `ros2_decode_fuzz.rs` the transports' own decoding in
//! front of this. Fixed seed; the totals are printed (`-- --nocapture`).

mod receive_fuzz;

use std::collections::VecDeque;

use catenary_bridges::{
    DecodeError, FrameReceiver, LinkStats, Poll, RigCommand, RigMeasurement, Wire,
};
use receive_fuzz::{Fuzzed, Subject, case, run, run_case};

/// Cases per message type: about 26 frames each, ≥ 10⁶ in all.
const CASES: u32 = 40_000;
/// Frames per message type the run must have fed.
const MIN_FRAMES: u64 = 1_000_000;

/// A byte-frame link's receive side: its frame queue drained by the
/// [`FrameReceiver`].
struct Frames<T: Wire> {
    receiver: FrameReceiver<T>,
    queue: VecDeque<T::Frame>,
    buffer: usize,
}

impl<T: Wire> Subject<T> for Frames<T> {
    fn push(&mut self, bytes: &[u8]) {
        let mut frame = T::ZERO_FRAME;
        frame.as_mut().copy_from_slice(bytes);
        self.queue.push_back(frame);
    }

    fn poll(&mut self, latest: bool) -> Poll<T> {
        let queue = &mut self.queue;
        if latest {
            self.receiver
                .poll_latest_from(self.buffer, || queue.pop_front())
        } else {
            self.receiver.poll_from(self.buffer, || queue.pop_front())
        }
    }

    fn reopen(&mut self) {
        self.queue.clear();
        self.receiver.reset();
    }

    fn stats(&self) -> LinkStats {
        self.receiver.stats()
    }
}

fn frames_of_any_bits<T: Fuzzed + Wire>(name: &str, seed: u64) {
    let layout = T::WIRE;
    assert_eq!(layout.size, T::WIRE_SIZE);
    let tally = run(name, CASES, seed, case(layout), |c, tally| {
        let mut subject = Frames::<T> {
            receiver: FrameReceiver::new(c.stale_after),
            queue: VecDeque::new(),
            buffer: c.buffer,
        };
        let decode = |b: &[u8]| -> Result<T, DecodeError> { T::decode_frame(b) };
        run_case(layout, c, &mut subject, decode, tally);
    });
    assert!(tally.payloads >= MIN_FRAMES, "{}", tally.line());
    let s = &tally.stats;
    let r = &s.rejected;
    // Every path was taken.
    assert!(r.bad_crc > 0 && r.bad_version > 0 && r.wrong_kind > 0 && r.non_finite > 0);
    assert!(layout.mode.is_none() || r.unknown_mode > 0);
    assert!(s.received > 0 && s.superseded > 0 && s.duplicates > 0 && s.out_of_order > 0);
    assert!(s.gaps > 0 && s.stale_cycles > 0);
}

#[test]
fn measurement_frames_of_any_bits() {
    frames_of_any_bits::<RigMeasurement>("wire RigMeasurement", 0x317E_0001);
}

#[test]
fn command_frames_of_any_bits() {
    frames_of_any_bits::<RigCommand>("wire RigCommand", 0x317E_0002);
}
