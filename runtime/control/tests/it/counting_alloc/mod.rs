//! A counting global allocator for the no-allocation tests: it counts the allocations (and
//! reallocations) made by a thread while that thread is armed, and forwards every call to the
//! system allocator. Other threads (a virtual robot, a log writer) are not counted.
#![allow(unsafe_code, reason = "a counting #[global_allocator] must implement the unsafe GlobalAlloc trait")]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Const-initialised and without destructors, so the allocator can touch them at any time.
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    if ARMED.with(Cell::get) {
        COUNT.with(|c| c.set(c.get() + 1));
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is a side effect.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Starts counting this thread's allocations from zero.
pub fn arm() {
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
}

/// Stops counting and returns how many allocations this thread made since [`arm`].
pub fn disarm() -> usize {
    ARMED.with(|a| a.set(false));
    COUNT.with(Cell::get)
}

/// Checks that the counter works at all: one armed `Box` must be seen.
pub fn assert_counter_sees_allocations() {
    arm();
    let b = std::hint::black_box(Box::new([0u8; 64]));
    let seen = disarm();
    drop(b);
    assert_eq!(seen, 1, "the counting allocator must see an armed allocation");
}
