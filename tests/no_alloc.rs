//! `Controller::step` never allocates: a counting global allocator sees 0 allocations over
//! 1e5 steps (the controller and its estimator are built before counting starts).
//!
//! This test is the only unsafe code in the workspace: `GlobalAlloc` is an unsafe trait.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use abs_rt::controller::{Controller, ControllerKind, ControllerParams, Inputs};

struct Counting;

// Only the test's own thread counts (the harness may allocate on its threads meanwhile).
// A const-initialized thread local needs no allocation to access.
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

fn counting() -> bool {
    COUNTING.try_with(Cell::get).unwrap_or(false)
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if counting() {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if counting() {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn controller_steps_do_not_allocate() {
    for kind in ControllerKind::ALL {
        // 1e5 steps of the paper's controller, 2e4 of each other
        let steps: u64 = if kind == ControllerKind::GainScheduled {
            100_000
        } else {
            20_000
        };
        let mut controller = Controller::new(ControllerParams::with_kind(kind)).unwrap();
        // synthetic encoder counts: the road wheel at 120 rad/s, the upper wheel slipping 10%
        let counts_per_rad = 4096.0 / std::f64::consts::TAU;
        let mut duty_sum = 0.0;
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.with(|c| c.set(true));
        for k in 0..steps {
            let t = k as f64 * 1e-3;
            let w2 = (120.0 - 300.0 * t).max(20.0);
            let inputs = Inputs {
                tick: k + 1,
                upper_counts: (0.9 * w2 * 0.099 / 0.0995 * t * counts_per_rad) as i64,
                lower_counts: (w2 * t * counts_per_rad) as i64,
                brake_request: k % 20_000 < 15_000,
                true_mu: 0.17,
            };
            duty_sum += controller.step(&inputs).duty;
        }
        COUNTING.with(|c| c.set(false));
        assert_eq!(
            ALLOCATIONS.load(Ordering::Relaxed),
            0,
            "{}: allocated",
            kind.name()
        );
        assert!(duty_sum.is_finite());
    }
}
