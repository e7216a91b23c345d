//! Bad input on the iceoryx2 link's receive side. A peer in another
//! language can write any bits into the shared-memory payloads; whatever it
//! writes, the end never panics, delivers only valid fresh messages
//! (finite floats, known mode) and counts every rejection under its cause.
//!
//! - `*_payloads_of_any_bits`: ≥ 10⁶ payloads per message type, arbitrary
//!   bytes reinterpreted as `MeasurementSample` / `CommandSample`, through
//!   the functions the link's `poll` and `poll_latest` run on the copied
//!   payloads (`iceoryx2::poll_samples`, `poll_latest_samples`), compared
//!   poll by poll with an independent model (`receive_fuzz::Oracle`).
//!   Fixed seed; the totals are printed (`-- --nocapture`).
//! - `malformed_*_through_shared_memory`: a few thousand such payloads
//!   published into real iceoryx2 shared memory by a raw publisher of the
//!   link's service type; the link end's own `poll`/`poll_latest` and
//!   counters must agree with the model.
#![cfg(feature = "iceoryx2")]

mod iceoryx2_common;
mod receive_fuzz;

use std::collections::VecDeque;

use ::iceoryx2::port::publisher::Publisher;
use ::iceoryx2::prelude::{NodeBuilder, ServiceName, SignalHandlingMode};
use ::iceoryx2::service::ipc_threadsafe;
use catenary_bridges::conformance::Probe;
use catenary_bridges::iceoryx2::{
    self, CommandSample, Iceoryx2Config, Iceoryx2Link, MeasurementSample, ShmMessage,
    poll_latest_samples, poll_samples, qos,
};
use catenary_bridges::{
    FrameReceiver, Link, LinkStats, Poll, RigCommand, RigMeasurement, SeqClass,
};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngSeed, TestRunner};
use receive_fuzz::{Case, Fuzzed, Subject, Tally, case, run, run_case};

/// Cases per message type: about 29 payloads each, ≥ 10⁶ in all.
const CASES: u32 = 40_000;
/// Payloads per message type the run must have fed.
const MIN_PAYLOADS: u64 = 1_000_000;

/// A shared-memory payload type: `#[repr(C)]` of `u64`, `u32` and `f64`
/// fields only, no padding (asserted in `payload.rs`), so every bit
/// pattern of its size is a valid value.
trait AnyBits: Copy {
    fn from_bytes(bytes: &[u8]) -> Self;
}

macro_rules! any_bits {
    ($t:ty) => {
        impl AnyBits for $t {
            fn from_bytes(bytes: &[u8]) -> Self {
                assert_eq!(bytes.len(), size_of::<$t>());
                // SAFETY: `bytes` has the size of `$t`, read unaligned; `$t`
                // is `#[repr(C)]` of integers and floats without padding, for
                // which every bit pattern is valid.
                unsafe { bytes.as_ptr().cast::<$t>().read_unaligned() }
            }
        }
    };
}
any_bits!(MeasurementSample);
any_bits!(CommandSample);

/// The link's receive path without shared memory: a payload queue (the
/// subscriber's buffer) drained by `poll_samples`/`poll_latest_samples`.
struct InMemory<T: ShmMessage> {
    receiver: FrameReceiver<T>,
    queue: VecDeque<T::Sample>,
    buffer: usize,
}

impl<T: ShmMessage> Subject<T> for InMemory<T>
where
    T::Sample: AnyBits,
{
    fn push(&mut self, bytes: &[u8]) {
        self.queue.push_back(T::Sample::from_bytes(bytes));
    }

    fn poll(&mut self, latest: bool) -> Poll<T> {
        let queue = &mut self.queue;
        if latest {
            poll_latest_samples(&mut self.receiver, self.buffer, || queue.pop_front())
        } else {
            poll_samples(&mut self.receiver, self.buffer, || queue.pop_front())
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

fn decode<T: ShmMessage>(bytes: &[u8]) -> Result<T, catenary_bridges::DecodeError>
where
    T::Sample: AnyBits,
{
    T::from_sample(&T::Sample::from_bytes(bytes))
}

fn payloads_of_any_bits<T: Fuzzed + ShmMessage>(name: &str, seed: u64)
where
    T::Sample: AnyBits,
{
    let layout = T::SHM;
    assert_eq!(layout.size, size_of::<T::Sample>());
    let tally = run(name, CASES, seed, case(layout), |c, tally| {
        let mut subject = InMemory::<T> {
            receiver: FrameReceiver::new(c.stale_after),
            queue: VecDeque::new(),
            buffer: c.buffer,
        };
        run_case(layout, c, &mut subject, decode::<T>, tally);
    });
    assert!(tally.payloads >= MIN_PAYLOADS, "{}", tally.line());
    let s = &tally.stats;
    // Every path was taken.
    assert!(s.received > 0 && s.superseded > 0 && s.rejected.non_finite > 0);
    assert!(s.duplicates > 0 && s.out_of_order > 0 && s.gaps > 0 && s.stale_cycles > 0);
    assert!(layout.mode.is_none() || s.rejected.unknown_mode > 0);
}

#[test]
fn measurement_payloads_of_any_bits() {
    payloads_of_any_bits::<RigMeasurement>("iceoryx2 MeasurementSample", 0x1CE0_0001);
}

#[test]
fn command_payloads_of_any_bits() {
    payloads_of_any_bits::<RigCommand>("iceoryx2 CommandSample", 0x1CE0_0002);
}

/// A link end whose peer is a raw publisher of the service's payload type:
/// what it publishes is whatever bits the case says.
struct SharedMemory<Tx: ShmMessage, Rx: ShmMessage> {
    end: Iceoryx2Link<Tx, Rx>,
    publisher: Publisher<ipc_threadsafe::Service, Rx::Sample, ()>,
}

impl<Tx: ShmMessage, Rx: ShmMessage> Subject<Rx> for SharedMemory<Tx, Rx>
where
    Rx::Sample: AnyBits,
{
    fn push(&mut self, bytes: &[u8]) {
        let delivered = self.publisher.send_copy(Rx::Sample::from_bytes(bytes));
        assert!(matches!(delivered, Ok(1)), "{delivered:?}");
    }

    fn poll(&mut self, latest: bool) -> Poll<Rx> {
        if latest {
            self.end.poll_latest()
        } else {
            self.end.poll()
        }
    }

    fn reopen(&mut self) {
        self.end.close().unwrap();
        self.end.open().unwrap();
    }

    fn stats(&self) -> LinkStats {
        self.end.stats()
    }
}

/// The raw publisher on `service`, opened with the link's QoS (as a
/// foreign peer must).
fn raw_publisher<T: ShmMessage>(
    node: &::iceoryx2::node::Node<ipc_threadsafe::Service>,
    service: &str,
    buffer: usize,
) -> Publisher<ipc_threadsafe::Service, T::Sample, ()> {
    node.service_builder(&ServiceName::new(service).unwrap())
        .publish_subscribe::<T::Sample>()
        .enable_safe_overflow(qos::SAFE_OVERFLOW)
        .history_size(qos::HISTORY_SIZE)
        .subscriber_max_buffer_size(buffer)
        .subscriber_max_borrowed_samples(qos::SUBSCRIBER_MAX_BORROWED_SAMPLES)
        .max_publishers(qos::MAX_PUBLISHERS)
        .max_subscribers(qos::MAX_SUBSCRIBERS)
        .max_nodes(qos::MAX_NODES)
        .open()
        .unwrap()
        .publisher_builder()
        .create()
        .unwrap()
}

/// Payloads (≥ `at_least`) of cases drawn with a fixed seed, as one long
/// case for an end with `buffer` slots, stale after `stale_after` silent
/// polls.
fn long_case<T: Fuzzed>(seed: u64, buffer: usize, stale_after: u64, at_least: usize) -> Case {
    let config = Config {
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let strategy = case(T::SHM);
    let mut cases = Vec::new();
    let mut payloads = 0;
    while payloads < at_least {
        let c = strategy.new_tree(&mut runner).unwrap().current();
        payloads += c.payloads();
        cases.push(c);
    }
    Case::concat(&cases, buffer, stale_after)
}

fn through_shared_memory<Tx: ShmMessage, Rx: Fuzzed + ShmMessage + Probe>(
    what: &str,
    seed: u64,
    end: impl Fn(&Iceoryx2Config) -> Iceoryx2Link<Tx, Rx>,
) where
    Rx::Sample: AnyBits,
{
    let mut config = Iceoryx2Config::with_prefix(&iceoryx2_common::unique_prefix(what));
    config.stale_after_cycles = 3;
    let mut end = end(&config);
    end.open().unwrap();
    let node = NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc_threadsafe::Service>()
        .unwrap();
    let publisher = raw_publisher::<Rx>(&node, end.rx_service_name(), config.buffer_size);
    let case = long_case::<Rx>(seed, config.buffer_size, config.stale_after_cycles, 8_000);
    let mut subject = SharedMemory { end, publisher };
    let mut tally = Tally::default();
    run_case(Rx::SHM, &case, &mut subject, decode::<Rx>, &mut tally);
    println!("{what} through shared memory: {}", tally.line());
    let s = subject.end.stats();
    assert!(s.rejected.total() >= 2_000, "{s:?}");
    assert!(s.received > 0 && s.duplicates > 0 && s.out_of_order > 0);
    assert_eq!(subject.end.transport_errors(), 0);
    assert_eq!((s.sent, s.back_pressure), (0, 0));
    // Reopened, the end takes a well-formed message from the same peer.
    subject.reopen();
    let good = Rx::probe(1);
    assert_eq!(subject.publisher.send_copy(good.to_sample()), Ok(1));
    assert_eq!(
        subject.end.poll().received().map(|r| (r.msg, r.class)),
        Some((good, SeqClass::First))
    );
}

#[test]
fn malformed_measurements_through_shared_memory() {
    through_shared_memory("fuzz-measurement", 0x1CE0_0003, |c| {
        iceoryx2::emulator_link(c, 0).unwrap()
    });
}

#[test]
fn malformed_commands_through_shared_memory() {
    through_shared_memory("fuzz-command", 0x1CE0_0004, |c| {
        iceoryx2::rig_link(c, 0).unwrap()
    });
}
