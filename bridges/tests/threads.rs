//! The loopback ends are `Send` and work across threads.

use std::time::{Duration, Instant};

use catenary_bridges::loopback::{self, EmulatorEnd, FaultConfig, RigEnd};
use catenary_bridges::{Link, Poll, RigMeasurement, SendError};

const N: u64 = 10_000;

#[test]
fn rig_on_another_thread_delivers_everything_in_order() {
    fn assert_send<T: Send>() {}
    assert_send::<EmulatorEnd>();
    assert_send::<RigEnd>();

    let (mut emulator, mut rig) = loopback::pair(8, FaultConfig::NONE).unwrap();
    emulator.open().unwrap();
    rig.open().unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let producer = std::thread::spawn(move || {
        let mut pressured = 0u64;
        for seq in 1..=N {
            let m = RigMeasurement {
                seq,
                ..RigMeasurement::default()
            };
            loop {
                match rig.send(&m) {
                    Ok(()) => break,
                    Err(SendError::BackPressure) => {
                        pressured += 1;
                        assert!(Instant::now() < deadline, "consumer stalled");
                        std::thread::yield_now();
                    }
                    Err(e) => panic!("{e}"),
                }
            }
        }
        (pressured, rig.stats().back_pressure)
    });
    let mut next = 1;
    while next <= N {
        match emulator.poll() {
            Poll::Ready(r) => {
                assert_eq!(r.msg.seq, next);
                next += 1;
            }
            Poll::Empty { .. } => {
                assert!(Instant::now() < deadline, "producer stalled");
                std::thread::yield_now();
            }
            Poll::Closed => panic!("closed"),
        }
    }
    let (pressured, counted) = producer.join().unwrap();
    assert_eq!(pressured, counted);
    let s = emulator.stats();
    assert_eq!(s.received, N);
    assert_eq!(
        s.dropped + s.duplicates + s.out_of_order + s.rejected.total(),
        0
    );
}
