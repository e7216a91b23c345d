//! A counting global allocator for the zero-allocation tests: it counts the allocations of the
//! measuring thread only (a global counter would race with tests running in parallel).
//! Include with `#[path = "common/counting.rs"] mod counting;` and install with
//! `#[global_allocator] static GLOBAL: counting::Counting = counting::Counting;`.

#![allow(dead_code)] // each test binary uses part of it

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Forwards to the system allocator and counts, on threads that are measuring.
pub struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    static FREES: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

fn count_free() {
    if COUNTING.with(Cell::get) {
        FREES.with(|n| n.set(n.get() + 1));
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
        count_free();
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations (including reallocations) this thread makes while running `f`.
pub fn allocations_in<R, F: FnOnce() -> R>(f: F) -> (u64, R) {
    let ((allocations, _), r) = heap_calls_in(f);
    (allocations, r)
}

/// Allocations and frees this thread makes while running `f` (a free of something allocated
/// before is heap work on the cycle too).
pub fn heap_calls_in<R, F: FnOnce() -> R>(f: F) -> ((u64, u64), R) {
    let before = (ALLOCATIONS.with(Cell::get), FREES.with(Cell::get));
    COUNTING.with(|c| c.set(true));
    let r = f();
    COUNTING.with(|c| c.set(false));
    let after = (ALLOCATIONS.with(Cell::get), FREES.with(Cell::get));
    ((after.0 - before.0, after.1 - before.1), r)
}
