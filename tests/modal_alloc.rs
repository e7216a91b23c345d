//! Proves the modal step allocates nothing: a counting global allocator counts the
//! allocations of the measuring thread only (a global counter would race with parallel tests).

use catenary::dynamics::Newmark;
use catenary::modal::reduce;
use catenary::modal::step::{ModalSettings, ModalStepper};
use catenary::reference::en50318;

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
    let mut line = en50318::line().unwrap();
    line.span_lengths_m = vec![55.0; 4];
    line.element_length_m = 1.0;
    let model = reduce(&line, 40.0).unwrap();
    let run = en50318::case("double_320").unwrap();
    let dt = run.time_step_s;
    let p = run.pantographs[0].0.clone();
    let settings =
        ModalSettings::for_run(run.speed_mps, dt, 55.0, Newmark::average_acceleration(dt));
    let mut sim =
        ModalStepper::new(&model, &[(p.clone(), 60.0), (p, 10.0)], &[], settings).unwrap();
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
