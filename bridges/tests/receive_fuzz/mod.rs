//! The harness of the receive-path fuzz tests (`iceoryx2_fuzz.rs`,
//! `wire_fuzz.rs`): payloads of every bit pattern, an independent model of
//! what the receiver must do with them, and a proptest runner with a fixed
//! seed.
//!
//! A case is a few cycles of one link end: each cycle queues a batch of
//! payloads (at most the end's buffer holds) and polls once or twice with
//! `poll` or `poll_latest`; sometimes the end is reopened. Payloads are
//! built field by field at the offsets the docs give (`docs/transports/
//! iceoryx2.md`, the wire layout in `bridges/src/wire.rs`), from values
//! that reach every branch (NaN with any payload, ±∞, subnormals, extremes,
//! unknown modes and status bits, repeated, late, far and wrapping
//! sequence numbers, any pantograph index), then sometimes damaged (bytes
//! flipped, replaced by random bytes, wrong version or kind, no CRC).
//!
//! The [`Oracle`] decodes the bytes from the documented layout and keeps
//! the receiver's counters from their definitions (a set of seen sequence
//! numbers, not a bit window). After every poll the receiver under test
//! must return exactly the oracle's result, its delivered message must
//! satisfy the invariants, and its [`LinkStats`] must equal the oracle's:
//! every rejection counted under its cause.

// Each test binary uses the layouts of its own transport only.
#![allow(dead_code)]

use std::cell::RefCell;
use std::collections::{HashSet, VecDeque};
use std::time::Instant;

use catenary_bridges::wire::WIRE_VERSION;
use catenary_bridges::{
    CommandMode, DecodeError, LinkStats, Message, Poll, Received, RigCommand, RigMeasurement,
    SEQ_WINDOW, SeqClass, StatusFlags, crc32c,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};

/// Where the fields of a payload are, in bytes.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Payload size.
    pub size: usize,
    /// `Some(kind)`: a wire frame (little-endian, version and kind header,
    /// CRC-32C trailer). `None`: a shared-memory struct (native endianness,
    /// no header, no CRC).
    pub framed: Option<u8>,
    /// Offset of `seq` (u64).
    pub seq: usize,
    /// Offset of `timestamp_ns` (u64).
    pub timestamp_ns: usize,
    /// Offset of `status` (u32).
    pub status: usize,
    /// Offset of `pantograph` (u32).
    pub pantograph: usize,
    /// Offset of the command's `mode` (u32).
    pub mode: Option<usize>,
    /// Offset of the command's reserved u32 (ignored on receipt).
    pub reserved: Option<usize>,
    /// Name and offset of every `f64`, in the order the decoder checks them.
    pub floats: &'static [(&'static str, usize)],
}

/// The fields of a payload, as raw values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fields {
    /// `seq`.
    pub seq: u64,
    /// `timestamp_ns`.
    pub timestamp_ns: u64,
    /// Status bits.
    pub status: u32,
    /// Pantograph index.
    pub pantograph: u32,
    /// Raw mode (0 for a measurement).
    pub mode: u32,
    /// The floats, in layout order (unused ones zero).
    pub floats: [f64; 5],
}

/// A message type under test.
pub trait Fuzzed: Message + PartialEq {
    /// Its layout on the wire (byte-frame transports: loopback, ROS 2, CAN).
    const WIRE: Layout;
    /// Its layout in shared memory (iceoryx2).
    const SHM: Layout;
    /// The message of fields the oracle has validated: status bits kept as
    /// received (unknown ones included), the sequence number, timestamp and
    /// pantograph index passed on unchecked.
    fn from_fields(f: &Fields) -> Self;
    /// Panics unless the documented invariants of an accepted message hold:
    /// every float finite, a known mode.
    fn check_invariants(&self);
}

impl Fuzzed for RigMeasurement {
    const WIRE: Layout = Layout {
        size: RigMeasurement::WIRE_SIZE,
        framed: Some(RigMeasurement::KIND),
        seq: 4,
        timestamp_ns: 12,
        status: 20,
        pantograph: 24,
        mode: None,
        reserved: None,
        floats: &[
            ("head_displacement_m", 28),
            ("head_velocity_mps", 36),
            ("contact_force_n", 44),
            ("actuator_position_m", 52),
            ("actuator_acceleration_mps2", 60),
        ],
    };
    const SHM: Layout = Layout {
        size: 64,
        framed: None,
        seq: 0,
        timestamp_ns: 8,
        status: 16,
        pantograph: 20,
        mode: None,
        reserved: None,
        floats: &[
            ("head_displacement_m", 24),
            ("head_velocity_mps", 32),
            ("contact_force_n", 40),
            ("actuator_position_m", 48),
            ("actuator_acceleration_mps2", 56),
        ],
    };

    fn from_fields(f: &Fields) -> Self {
        Self {
            seq: f.seq,
            timestamp_ns: f.timestamp_ns,
            status: StatusFlags::from_bits_retain(f.status),
            pantograph: f.pantograph,
            head_displacement_m: f.floats[0],
            head_velocity_mps: f.floats[1],
            contact_force_n: f.floats[2],
            actuator_position_m: f.floats[3],
            actuator_acceleration_mps2: f.floats[4],
        }
    }

    fn check_invariants(&self) {
        let values = [
            self.head_displacement_m,
            self.head_velocity_mps,
            self.contact_force_n,
            self.actuator_position_m,
            self.actuator_acceleration_mps2,
        ];
        assert!(values.iter().all(|v| v.is_finite()), "{self:?}");
    }
}

impl Fuzzed for RigCommand {
    const WIRE: Layout = Layout {
        size: RigCommand::WIRE_SIZE,
        framed: Some(RigCommand::KIND),
        seq: 4,
        timestamp_ns: 12,
        status: 20,
        pantograph: 24,
        mode: Some(28),
        reserved: Some(32),
        floats: &[
            ("cw_height_m", 36),
            ("cw_velocity_mps", 44),
            ("contact_force_n", 52),
        ],
    };
    const SHM: Layout = Layout {
        size: 56,
        framed: None,
        seq: 0,
        timestamp_ns: 8,
        status: 16,
        pantograph: 20,
        mode: Some(24),
        reserved: Some(28),
        floats: &[
            ("cw_height_m", 32),
            ("cw_velocity_mps", 40),
            ("contact_force_n", 48),
        ],
    };

    fn from_fields(f: &Fields) -> Self {
        let mode = match f.mode {
            1 => CommandMode::CwHeight,
            2 => CommandMode::ContactForce,
            other => panic!("the oracle let mode {other} through"),
        };
        Self {
            seq: f.seq,
            timestamp_ns: f.timestamp_ns,
            status: StatusFlags::from_bits_retain(f.status),
            pantograph: f.pantograph,
            mode,
            cw_height_m: f.floats[0],
            cw_velocity_mps: f.floats[1],
            contact_force_n: f.floats[2],
        }
    }

    fn check_invariants(&self) {
        let values = [self.cw_height_m, self.cw_velocity_mps, self.contact_force_n];
        assert!(values.iter().all(|v| v.is_finite()), "{self:?}");
        assert!(matches!(self.mode.to_raw(), 1 | 2), "{self:?}");
    }
}

fn read<const N: usize>(bytes: &[u8], at: usize) -> [u8; N] {
    let mut out = [0u8; N];
    out.copy_from_slice(&bytes[at..at + N]);
    out
}

fn write(bytes: &mut [u8], at: usize, value: &[u8]) {
    bytes[at..at + value.len()].copy_from_slice(value);
}

impl Layout {
    fn u32(&self, bytes: &[u8], at: usize) -> u32 {
        let b = read(bytes, at);
        if self.framed.is_some() {
            u32::from_le_bytes(b)
        } else {
            u32::from_ne_bytes(b)
        }
    }

    fn u64(&self, bytes: &[u8], at: usize) -> u64 {
        let b = read(bytes, at);
        if self.framed.is_some() {
            u64::from_le_bytes(b)
        } else {
            u64::from_ne_bytes(b)
        }
    }

    fn put_u32(&self, bytes: &mut [u8], at: usize, v: u32) {
        let b = if self.framed.is_some() {
            v.to_le_bytes()
        } else {
            v.to_ne_bytes()
        };
        write(bytes, at, &b);
    }

    fn put_u64(&self, bytes: &mut [u8], at: usize, v: u64) {
        let b = if self.framed.is_some() {
            v.to_le_bytes()
        } else {
            v.to_ne_bytes()
        };
        write(bytes, at, &b);
    }

    /// The raw fields of `bytes`, whatever they are.
    pub fn fields(&self, bytes: &[u8]) -> Fields {
        let mut floats = [0.0; 5];
        for (v, &(_, at)) in floats.iter_mut().zip(self.floats) {
            *v = f64::from_bits(self.u64(bytes, at));
        }
        Fields {
            seq: self.u64(bytes, self.seq),
            timestamp_ns: self.u64(bytes, self.timestamp_ns),
            status: self.u32(bytes, self.status),
            pantograph: self.u32(bytes, self.pantograph),
            mode: self.mode.map_or(0, |at| self.u32(bytes, at)),
            floats,
        }
    }

    /// What the receiver must make of `bytes`, from the documented checks
    /// in their documented order: length, CRC, version, kind (frames only),
    /// then mode, then the floats in field order.
    pub fn decode(&self, bytes: &[u8]) -> Result<Fields, DecodeError> {
        if bytes.len() != self.size {
            return Err(DecodeError::WrongLength {
                expected: self.size,
                actual: bytes.len(),
            });
        }
        if let Some(kind) = self.framed {
            let body = self.size - 4;
            let expected = u32::from_le_bytes(read(bytes, body));
            let computed = crc32c(&bytes[..body]);
            if expected != computed {
                return Err(DecodeError::BadCrc { expected, computed });
            }
            if bytes[0] != WIRE_VERSION {
                return Err(DecodeError::BadVersion { found: bytes[0] });
            }
            if bytes[1] != kind {
                return Err(DecodeError::WrongKind {
                    expected: kind,
                    found: bytes[1],
                });
            }
        }
        let f = self.fields(bytes);
        if self.mode.is_some() && !matches!(f.mode, 1 | 2) {
            return Err(DecodeError::UnknownMode { found: f.mode });
        }
        for (v, &(field, _)) in f.floats.iter().zip(self.floats) {
            if !v.is_finite() {
                return Err(DecodeError::NonFinite { field });
            }
        }
        Ok(f)
    }
}

/// One generated field: a class (which kind of value, weighted by how
/// many class numbers map to it; shrinks towards 0, the plain value) and
/// random bits for the value within the class. Two integers per field keep
/// proptest's value trees small: a million payloads generate in seconds.
type Drawn<T> = (u8, T);

/// One payload as generated.
#[derive(Debug, Clone)]
pub struct Payload {
    seq: Drawn<u64>,
    timestamp_ns: u64,
    status: Drawn<u32>,
    pantograph: Drawn<u32>,
    mode: Drawn<u32>,
    reserved: u32,
    floats: [Drawn<u64>; 5],
    damage: Drawn<u64>,
}

/// One cycle of a case.
#[derive(Debug, Clone)]
pub struct Step {
    reopen: bool,
    payloads: Vec<Payload>,
    latest: bool,
    polls: u8,
}

/// One case: an end's set-up and its cycles.
#[derive(Debug, Clone)]
pub struct Case {
    /// Polled at most this many payloads per poll, and buffers as many.
    pub buffer: usize,
    /// The end's `stale_after_cycles`.
    pub stale_after: u64,
    first_seq: u64,
    steps: Vec<Step>,
}

impl Case {
    /// The cycles of `cases` one after the other, on one end with `buffer`
    /// slots and `stale_after` cycles of silence before it reports stale
    /// (a long case for a real link, which is costly to set up).
    pub fn concat(cases: &[Case], buffer: usize, stale_after: u64) -> Self {
        Self {
            buffer,
            stale_after,
            first_seq: cases.first().map_or(0, |c| c.first_seq),
            steps: cases.iter().flat_map(|c| c.steps.clone()).collect(),
        }
    }

    /// Payloads generated (a full buffer refuses some of them).
    pub fn payloads(&self) -> usize {
        self.steps.iter().map(|s| s.payloads.len()).sum()
    }
}

/// Classes of a float: 0–17 finite in ±10³, then ±0, subnormal, an
/// extreme (±MAX, ±MIN_POSITIVE), ±∞, NaN (any sign and payload, quiet or
/// signalling), arbitrary bits.
const FLOAT_CLASSES: u8 = 24;

/// The float of class `class` and bits `bits`.
pub fn float((class, bits): Drawn<u64>) -> f64 {
    const EXP: u64 = 0x7FF0_0000_0000_0000;
    const MANTISSA: u64 = (1 << 52) - 1;
    let sign = bits & (1 << 63);
    let mantissa = (bits & MANTISSA).max(1);
    match class {
        0..=17 => (bits >> 11) as f64 / (1u64 << 53) as f64 * 2.0e3 - 1.0e3,
        18 => f64::from_bits(sign),
        19 => f64::from_bits(sign | mantissa),
        20 => [f64::MAX, f64::MIN, f64::MIN_POSITIVE, -f64::MIN_POSITIVE][(bits % 4) as usize],
        21 => f64::from_bits(sign | EXP),
        22 => f64::from_bits(sign | EXP | mantissa),
        _ => f64::from_bits(bits),
    }
}

/// The status word of class `class`: VALID alone or with a known or an
/// unknown bit, E-stop, sensor fault; none; all; any.
fn status((class, bits): Drawn<u32>) -> u32 {
    match class {
        0 => 1,
        1 => 1 | 1 << 3,
        2 => 1 | 1 << 31,
        3 => 1 << 1,
        4 => 1 << 4,
        5 => 0,
        6 => u32::MAX,
        _ => bits,
    }
}

/// The pantograph index of class `class`: ours (0, 1) and others, any.
fn pantograph((class, bits): Drawn<u32>) -> u32 {
    match class {
        0..=3 => u32::from(class),
        4 => u32::MAX,
        _ => bits,
    }
}

/// The raw mode of class `class`: 1 or 2 (known) most of the time, then
/// 0, 3–10, `u32::MAX`, any.
fn mode((class, bits): Drawn<u32>) -> u32 {
    match class {
        0..=6 => 1,
        7..=13 => 2,
        14 => 0,
        15 => 3 + bits % 8,
        16 => u32::MAX,
        _ => bits,
    }
}

/// The sequence number of class `class` after the sender's `sender`
/// (updated): +1 (wrapping) most of the time, the previous one again, an
/// older one (late or replayed; the sender goes on from where it was), a
/// jump within two windows or anywhere ahead (a gap, or a wrap), anything.
fn seq((class, bits): Drawn<u64>, sender: &mut u64) -> u64 {
    let window = 2 * SEQ_WINDOW;
    match class {
        0..=11 => *sender = sender.wrapping_add(1),
        12 => {}
        13 => return sender.wrapping_sub(1 + bits % window),
        14 => *sender = sender.wrapping_add(2 + bits % window),
        15 => *sender = sender.wrapping_add(bits),
        _ => *sender = bits,
    }
    *sender
}

/// splitmix64: random bytes from one seed.
fn random_bytes(mut seed: u64, out: &mut [u8]) {
    for chunk in out.chunks_mut(8) {
        seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        chunk.copy_from_slice(&z.to_le_bytes()[..chunk.len()]);
    }
}

fn payload(layout: Layout) -> impl Strategy<Value = Payload> {
    // Damage classes: 0–11 none; 12 1–3 bytes flipped after the CRC; 13
    // random bytes; frames only: 14 another version byte, 15 another kind
    // byte (both with a valid CRC), 16 no CRC.
    let damage_classes: u8 = if layout.framed.is_some() { 17 } else { 14 };
    let float = || (0..FLOAT_CLASSES, any::<u64>());
    (
        (0..17u8, any::<u64>()),
        any::<u64>(),
        (0..8u8, any::<u32>()),
        (0..6u8, any::<u32>()),
        (0..18u8, any::<u32>()),
        any::<u32>(),
        [float(), float(), float(), float(), float()],
        (0..damage_classes, any::<u64>()),
    )
        .prop_map(
            |(seq, timestamp_ns, status, pantograph, mode, reserved, floats, damage)| Payload {
                seq,
                timestamp_ns,
                status,
                pantograph,
                mode,
                reserved,
                floats,
                damage,
            },
        )
}

fn step(layout: Layout) -> impl Strategy<Value = Step> {
    (
        prop::bool::weighted(1.0 / 32.0),
        prop::collection::vec(payload(layout), 0..=8),
        any::<bool>(),
        1..=2u8,
    )
        .prop_map(|(reopen, payloads, latest, polls)| Step {
            reopen,
            payloads,
            latest,
            polls,
        })
}

/// A case on `layout`: a buffer of 1, 2, 8 or 64 payloads, staleness after
/// 1, 3 or 10 silent polls, a first sequence number anywhere (0, 1, just
/// below the wrap, any), 1–15 cycles.
pub fn case(layout: Layout) -> impl Strategy<Value = Case> {
    (
        prop_oneof![1 => Just(1usize), 1 => Just(2), 3 => Just(8), 3 => Just(64)],
        prop_oneof![Just(1u64), Just(3), Just(10)],
        prop_oneof![
            Just(0u64),
            Just(1),
            (u64::MAX - 2 * SEQ_WINDOW)..=u64::MAX,
            any::<u64>()
        ],
        prop::collection::vec(step(layout), 1..16),
    )
        .prop_map(|(buffer, stale_after, first_seq, steps)| Case {
            buffer,
            stale_after,
            first_seq,
            steps,
        })
}

/// The bytes of `p`, the sender's sequence number advanced by `sender`.
fn materialise(layout: &Layout, p: &Payload, sender: &mut u64) -> Vec<u8> {
    let mut b = vec![0u8; layout.size];
    layout.put_u64(&mut b, layout.seq, seq(p.seq, sender));
    layout.put_u64(&mut b, layout.timestamp_ns, p.timestamp_ns);
    layout.put_u32(&mut b, layout.status, status(p.status));
    layout.put_u32(&mut b, layout.pantograph, pantograph(p.pantograph));
    if let Some(at) = layout.mode {
        layout.put_u32(&mut b, at, mode(p.mode));
    }
    if let Some(at) = layout.reserved {
        layout.put_u32(&mut b, at, p.reserved);
    }
    for (&v, &(_, at)) in p.floats.iter().zip(layout.floats) {
        layout.put_u64(&mut b, at, float(v).to_bits());
    }
    let (damage, bits) = p.damage;
    // A byte from `bits` other than `not`.
    let other_than = |not: u8| {
        let b = (bits % 255) as u8;
        if b >= not { b + 1 } else { b }
    };
    if let Some(kind) = layout.framed {
        // Header: version, kind, two reserved bytes (ignored on receipt).
        let r = p.reserved.to_le_bytes();
        b[..4].copy_from_slice(&[WIRE_VERSION, kind, r[2], r[3]]);
        match damage {
            14 => b[0] = other_than(WIRE_VERSION),
            15 => b[1] = other_than(kind),
            _ => {}
        }
        let body = layout.size - 4;
        let trailer = if damage == 16 {
            p.reserved
        } else {
            crc32c(&b[..body])
        };
        b[body..].copy_from_slice(&trailer.to_le_bytes());
    }
    match damage {
        12 => {
            for i in 0..1 + bits % 3 {
                let at = (bits >> (8 + 16 * i)) as usize % layout.size;
                let mask = (bits >> (16 + 16 * i)) as u8;
                b[at] ^= if mask == 0 { 0x80 } else { mask };
            }
        }
        13 => random_bytes(bits, &mut b),
        _ => {}
    }
    b
}

/// A receive path under test: one link end, or the code it runs on
/// receipt with its inputs in memory.
pub trait Subject<T> {
    /// Queues one payload, as the transport would hand it over.
    fn push(&mut self, bytes: &[u8]);
    /// `poll` (`latest == false`) or `poll_latest`.
    fn poll(&mut self, latest: bool) -> Poll<T>;
    /// What `close` then `open` does to the receive side: pending payloads
    /// are dropped, sequence tracking and silence restart, the counters
    /// stay.
    fn reopen(&mut self);
    /// The end's counters.
    fn stats(&self) -> LinkStats;
}

/// The receiver as its documentation defines it.
pub struct Oracle<T> {
    layout: Layout,
    buffer: usize,
    stale_after: u64,
    queue: VecDeque<Vec<u8>>,
    newest: Option<u64>,
    seen: HashSet<u64>,
    silent: u64,
    stats: LinkStats,
    _msg: core::marker::PhantomData<T>,
}

impl<T: Fuzzed> Oracle<T> {
    /// An end with `buffer` slots (and as many payloads per poll) and
    /// `stale_after` cycles of silence before it reports the peer stale.
    pub fn new(layout: Layout, buffer: usize, stale_after: u64) -> Self {
        Self {
            layout,
            buffer,
            stale_after: stale_after.max(1),
            queue: VecDeque::new(),
            newest: None,
            seen: HashSet::new(),
            silent: 0,
            stats: LinkStats::default(),
            _msg: core::marker::PhantomData,
        }
    }

    /// Payloads waiting.
    pub fn pending(&self) -> usize {
        self.queue.len()
    }

    /// The counters.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    fn push(&mut self, bytes: Vec<u8>) {
        self.queue.push_back(bytes);
    }

    fn reopen(&mut self) {
        self.queue.clear();
        self.newest = None;
        self.seen.clear();
        self.silent = 0;
    }

    /// Classifies `seq` against everything seen since the last reopen.
    fn classify(&mut self, seq: u64) -> SeqClass {
        let s = &mut self.stats;
        let Some(newest) = self.newest else {
            self.newest = Some(seq);
            self.seen.insert(seq);
            return SeqClass::First;
        };
        if seq > newest {
            self.newest = Some(seq);
            self.seen.insert(seq);
            let lost = seq - newest - 1;
            if lost == 0 {
                SeqClass::InOrder
            } else {
                s.gaps += 1;
                s.dropped = s.dropped.saturating_add(lost);
                SeqClass::Gap { lost }
            }
        } else if newest - seq >= SEQ_WINDOW {
            s.out_of_order += 1;
            SeqClass::OutOfOrder
        } else if !self.seen.insert(seq) {
            s.duplicates += 1;
            SeqClass::Duplicate
        } else {
            s.out_of_order += 1;
            s.dropped = s.dropped.saturating_sub(1);
            SeqClass::OutOfOrder
        }
    }

    /// The next payload, decoded and classified; `None` when the queue is
    /// empty, `Some(None)` when it was rejected or not fresh.
    fn pull(&mut self) -> Option<Option<Received<T>>> {
        let bytes = self.queue.pop_front()?;
        match self.layout.decode(&bytes) {
            Err(e) => {
                let r = &mut self.stats.rejected;
                *match e {
                    DecodeError::WrongLength { .. } => &mut r.wrong_length,
                    DecodeError::BadCrc { .. } => &mut r.bad_crc,
                    DecodeError::BadVersion { .. } => &mut r.bad_version,
                    DecodeError::WrongKind { .. } => &mut r.wrong_kind,
                    DecodeError::NonFinite { .. } => &mut r.non_finite,
                    DecodeError::UnknownMode { .. } => &mut r.unknown_mode,
                    _ => unreachable!("a DecodeError the oracle does not know: {e:?}"),
                } += 1;
                Some(None)
            }
            Ok(f) => {
                let class = self.classify(f.seq);
                let fresh = matches!(
                    class,
                    SeqClass::First | SeqClass::InOrder | SeqClass::Gap { .. }
                );
                Some(fresh.then(|| Received {
                    msg: T::from_fields(&f),
                    class,
                }))
            }
        }
    }

    fn poll(&mut self, latest: bool) -> Poll<T> {
        let mut newest = None;
        for _ in 0..self.buffer {
            let Some(pulled) = self.pull() else { break };
            if let Some(r) = pulled {
                if !latest {
                    newest = Some(r);
                    break;
                }
                if newest.is_some() {
                    self.stats.superseded += 1;
                }
                newest = Some(r);
            }
        }
        if let Some(r) = newest {
            self.stats.received += 1;
            self.silent = 0;
            return Poll::Ready(r);
        }
        self.silent = self.silent.saturating_add(1);
        self.stats.silent_cycles += 1;
        let stale = self.silent >= self.stale_after;
        if stale {
            self.stats.stale_cycles += 1;
        }
        Poll::Empty {
            silent_cycles: self.silent,
            stale,
        }
    }
}

/// Totals over a run.
#[derive(Debug, Default, Clone, Copy)]
pub struct Tally {
    /// Cases run (shrinking included, if a case failed).
    pub cases: u64,
    /// Payloads handed to the receiver.
    pub payloads: u64,
    /// Polls compared.
    pub polls: u64,
    /// The sum of the cases' final counters.
    pub stats: LinkStats,
}

impl Tally {
    fn add(&mut self, s: &LinkStats) {
        let t = &mut self.stats;
        t.received += s.received;
        t.superseded += s.superseded;
        t.rejected.wrong_length += s.rejected.wrong_length;
        t.rejected.bad_crc += s.rejected.bad_crc;
        t.rejected.bad_version += s.rejected.bad_version;
        t.rejected.wrong_kind += s.rejected.wrong_kind;
        t.rejected.non_finite += s.rejected.non_finite;
        t.rejected.unknown_mode += s.rejected.unknown_mode;
        t.duplicates += s.duplicates;
        t.out_of_order += s.out_of_order;
        t.gaps += s.gaps;
        // A case whose sequence numbers jump towards `u64::MAX` drops nearly that many.
        t.dropped = t.dropped.saturating_add(s.dropped);
        t.silent_cycles += s.silent_cycles;
        t.stale_cycles += s.stale_cycles;
    }

    /// One line for the test's output.
    pub fn line(&self) -> String {
        let s = &self.stats;
        let r = &s.rejected;
        format!(
            "{} cases, {} payloads, {} polls; delivered {} (+{} superseded); rejected {} \
             (bad_crc {}, bad_version {}, wrong_kind {}, unknown_mode {}, non_finite {}, \
             wrong_length {}); duplicates {}, out_of_order {}, gaps {}; stale polls {}",
            self.cases,
            self.payloads,
            self.polls,
            s.received,
            s.superseded,
            r.total(),
            r.bad_crc,
            r.bad_version,
            r.wrong_kind,
            r.unknown_mode,
            r.non_finite,
            r.wrong_length,
            s.duplicates,
            s.out_of_order,
            s.gaps,
            s.stale_cycles,
        )
    }
}

/// One poll of `subject` and of the oracle: the same result and counters;
/// a delivered message satisfies the invariants and is newer than every
/// one delivered since the last open.
fn compare<T: Fuzzed>(
    latest: bool,
    oracle: &mut Oracle<T>,
    subject: &mut impl Subject<T>,
    delivered: &mut Option<u64>,
    tally: &mut Tally,
) {
    let want = oracle.poll(latest);
    let got = subject.poll(latest);
    assert_eq!(got, want, "poll (latest: {latest})");
    assert_eq!(subject.stats(), oracle.stats(), "counters after the poll");
    if let Poll::Ready(r) = got {
        r.msg.check_invariants();
        if let Some(prev) = *delivered {
            assert!(r.msg.seq() > prev, "{r:?} delivered after {prev}");
        }
        *delivered = Some(r.msg.seq());
    }
    tally.polls += 1;
}

/// Runs `case` through `subject` (set up with `case.buffer` and
/// `case.stale_after`) and the oracle side by side; panics at the first
/// difference. `direct` is the subject's decoder of one payload, checked
/// against the oracle's decoding for the exact error (cause and field) or
/// message.
pub fn run_case<T: Fuzzed>(
    layout: Layout,
    case: &Case,
    subject: &mut impl Subject<T>,
    direct: impl Fn(&[u8]) -> Result<T, DecodeError>,
    tally: &mut Tally,
) {
    let mut oracle = Oracle::<T>::new(layout, case.buffer, case.stale_after);
    let mut sender = case.first_seq;
    let mut delivered = None;
    for step in &case.steps {
        if step.reopen {
            oracle.reopen();
            subject.reopen();
            delivered = None;
        }
        for p in &step.payloads {
            let bytes = materialise(&layout, p, &mut sender);
            match (direct(&bytes), layout.decode(&bytes)) {
                (Ok(m), Ok(f)) => {
                    m.check_invariants();
                    assert_eq!(m, T::from_fields(&f));
                }
                (got, want) => assert_eq!(
                    got.err(),
                    want.err(),
                    "decoding {bytes:02x?} ({:?})",
                    layout.fields(&bytes)
                ),
            }
            // A full buffer refuses the payload (the sender sees
            // back-pressure); it never reaches the receiver.
            if oracle.pending() < case.buffer {
                subject.push(&bytes);
                oracle.push(bytes);
                tally.payloads += 1;
            }
        }
        for _ in 0..step.polls {
            compare(step.latest, &mut oracle, subject, &mut delivered, tally);
        }
    }
    while oracle.pending() > 0 {
        compare(false, &mut oracle, subject, &mut delivered, tally);
    }
    tally.add(&subject.stats());
    tally.cases += 1;
}

/// Runs `cases` cases of `strategy` with a fixed seed, no failure file,
/// and prints the totals and the wall time under `name`.
pub fn run<S: Strategy>(
    name: &str,
    cases: u32,
    seed: u64,
    strategy: S,
    test: impl Fn(&S::Value, &mut Tally),
) -> Tally {
    let config = Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        max_shrink_iters: 2048,
        ..Config::default()
    };
    let tally = RefCell::new(Tally::default());
    let start = Instant::now();
    let mut runner = TestRunner::new(config);
    let result = runner.run(&strategy, |case| {
        test(&case, &mut tally.borrow_mut());
        Ok(())
    });
    let tally = tally.into_inner();
    println!(
        "{name}: {} in {:.1} s (seed {seed:#x})",
        tally.line(),
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    tally
}
