//! In dropping mode the sink's `on_tick` and `on_event` never allocate: a counting global
//! allocator sees 0 allocations on the loop's thread over a wet stop's records and events
//! pushed twice (once while the writer drains the queue, once with the writer parked, so that
//! most pushes find the queue full and drop). The writer thread allocates on its own thread.
//!
//! Like the workspace's `tests/no_alloc.rs`, this test holds unsafe code: `GlobalAlloc` is an
//! unsafe trait.
#![allow(unsafe_code)]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use common::{run_info, scratch};
use rig_log::{McapSink, QueueMode, SinkOptions, TestHooks, WriterGate};
use rig_loop::{ClosedLoop, Observer, Recorder, RunOptions};
use rig_sim::Scenario;

struct Counting;

// Only the test's own thread counts. A const-initialized thread local needs no allocation.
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
fn pushing_records_and_events_does_not_allocate() {
    let mut recorder = Recorder::default();
    let options = RunOptions::new(Scenario::builtin("wet").unwrap()).unwrap();
    ClosedLoop::new(options).unwrap().run(&mut recorder);
    for parked in [false, true] {
        let gate = WriterGate::closed();
        let hooks = TestHooks {
            park_writer: parked.then(|| gate.clone()),
            fail_after_bytes: None,
        };
        let path = scratch(&format!("no-alloc-{parked}.mcap"));
        let mut sink = McapSink::create(
            SinkOptions::new(&path, run_info("wet"))
                .queue(QueueMode::Dropping)
                .capacity(256)
                .test_hooks(hooks),
        )
        .unwrap();
        let mut events = recorder.events.iter().peekable();
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.with(|c| c.set(true));
        for r in &recorder.records {
            while let Some(e) = events.next_if(|e| e.tick == r.tick) {
                sink.on_event(e);
            }
            sink.on_tick(r);
        }
        COUNTING.with(|c| c.set(false));
        assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0, "parked: {parked}");
        let report = sink.finish().unwrap();
        assert_eq!(report.pushed.records, recorder.records.len() as u64);
        if parked {
            assert_eq!(report.dropped.total(), report.pushed.total() - 256);
        }
        assert!(report.finalized, "{report}");
    }
}
