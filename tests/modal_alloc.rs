//! Proves the modal step allocates nothing: a counting global allocator counts the
//! allocations of the measuring thread only (a global counter would race with parallel tests).

use catenary::modal::short_case::short_double_case;
use catenary::modal::step::ModalStepper;

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

fn allocations_in<F: FnOnce()>(f: F) -> u64 {
    counting::allocations_in(f).0
}

#[test]
fn counter_sees_allocations() {
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 10]))) > 0);
}

#[test]
fn modal_step_allocates_nothing_with_two_pantographs_and_slack_droppers() {
    let case = short_double_case();
    let mut sim = ModalStepper::new(&case.model, &case.starts, &[], case.settings).unwrap();
    let mut result = Ok(0);
    let n = allocations_in(|| {
        for _ in 0..2500 {
            result = sim.step();
            if result.is_err() {
                break;
            }
        }
    });
    result.unwrap();
    assert!(
        sim.counters().max_slack_droppers > 0,
        "exercise slack droppers"
    );
    assert_eq!(n, 0, "{n} allocations in 2500 steps");
}
