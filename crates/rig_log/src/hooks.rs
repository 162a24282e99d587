//! Test hooks of the sink: **for tests only** (the fault tests of the sink and of the
//! command line). Normal use leaves [`TestHooks::default`] in the options, which does nothing.

use std::sync::{Arc, Condvar, Mutex};

/// Faults to inject into a sink's writer thread. For tests.
#[derive(Debug, Clone, Default)]
pub struct TestHooks {
    /// The writer thread waits at this gate before it takes anything off the queue (so the
    /// queue fills up as if the disk stalled) until [`WriterGate::open`] is called.
    /// [`crate::McapSink::finish`] opens it too, so a forgotten gate cannot hang a test.
    pub park_writer: Option<WriterGate>,
    /// Every write to the file fails (`ErrorKind::StorageFull`) once this many bytes were
    /// written, as on a full disk. The first `n` bytes reach the file.
    pub fail_after_bytes: Option<u64>,
}

/// A gate the writer thread waits at. For tests.
#[derive(Debug, Clone, Default)]
pub struct WriterGate(Arc<(Mutex<bool>, Condvar)>);

impl WriterGate {
    /// A closed gate.
    pub fn closed() -> Self {
        Self::default()
    }

    /// Opens the gate: the writer thread goes on.
    pub fn open(&self) {
        let (open, wake) = &*self.0;
        *open.lock().unwrap_or_else(|e| e.into_inner()) = true;
        wake.notify_all();
    }

    /// Blocks until the gate is open.
    pub(crate) fn wait(&self) {
        let (open, wake) = &*self.0;
        let mut is_open = open.lock().unwrap_or_else(|e| e.into_inner());
        while !*is_open {
            is_open = wake.wait(is_open).unwrap_or_else(|e| e.into_inner());
        }
    }
}
