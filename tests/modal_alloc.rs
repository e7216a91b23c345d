//! Proves the modal step allocates nothing: a counting global allocator counts the
//! allocations of the measuring thread only (a global counter would race with parallel tests).

use catenary::dynamics::Newmark;
use catenary::modal::reduce;
use catenary::modal::step::{ModalSettings, ModalStepper};
use catenary::reference::en50318;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: forwards to the system allocator; only adds a counter.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in<F: FnOnce()>(f: F) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get) - before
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
