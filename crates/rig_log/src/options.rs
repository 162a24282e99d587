//! [`SinkOptions`]: where a sink writes, how it queues, what it records about the run.

use std::path::PathBuf;
use std::time::Duration;

use rig_loop::Pacing;

use crate::hooks::TestHooks;
use crate::metadata::RunInfo;
use crate::writer::WriterOptions;

/// What the loop does when the sink's queue is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QueueMode {
    /// For runs paced to the wall clock: `on_tick` and `on_event` only try to push, never
    /// block and never allocate; an item that finds the queue full is dropped and counted
    /// ([`crate::LogReport::dropped`]).
    Dropping,
    /// For runs that are not paced: the loop waits for room, so nothing is dropped (the run
    /// goes at most as fast as the writer). Should the writer thread have died, the items
    /// are counted as dropped rather than waited for forever.
    Blocking,
}

impl QueueMode {
    /// The mode for a clock policy: [`QueueMode::Dropping`] for [`Pacing::WallClock`],
    /// [`QueueMode::Blocking`] otherwise.
    pub fn for_pacing(pacing: Pacing) -> Self {
        match pacing {
            Pacing::WallClock => Self::Dropping,
            Pacing::AsFastAsPossible => Self::Blocking,
        }
    }
}

/// How an [`crate::McapSink`] is set up.
#[derive(Debug, Clone)]
pub struct SinkOptions {
    /// The file to create (truncated if it exists). A path to a FIFO or `/dev/stdout` works
    /// too: the writer never seeks.
    pub path: PathBuf,
    /// What the program knows about the run (version, scenario text).
    pub run: RunInfo,
    /// Dropping or blocking. Default: blocking.
    pub queue: QueueMode,
    /// Queue capacity in items (a tick record or an event each; an item is about the size of
    /// a `TickRecord`, so the queue holds `capacity` times that). At least 1. Default 4096.
    pub capacity: usize,
    /// How long the writer thread sleeps when it finds the queue empty. Default 1 ms.
    pub poll_interval: Duration,
    /// Chunking and compression.
    pub writer: WriterOptions,
    /// Faults to inject, for tests only. Default: none.
    pub test_hooks: TestHooks,
}

impl SinkOptions {
    /// A blocking sink writing `path`, with the defaults above.
    pub fn new(path: impl Into<PathBuf>, run: RunInfo) -> Self {
        Self {
            path: path.into(),
            run,
            queue: QueueMode::Blocking,
            capacity: 4096,
            poll_interval: Duration::from_millis(1),
            writer: WriterOptions::default(),
            test_hooks: TestHooks::default(),
        }
    }

    /// This queue mode.
    pub fn queue(mut self, queue: QueueMode) -> Self {
        self.queue = queue;
        self
    }

    /// This queue capacity (items).
    pub fn capacity(mut self, capacity: usize) -> Self {
        self.capacity = capacity;
        self
    }

    /// These chunking and compression options.
    pub fn writer(mut self, writer: WriterOptions) -> Self {
        self.writer = writer;
        self
    }

    /// These test hooks (for tests only).
    pub fn test_hooks(mut self, hooks: TestHooks) -> Self {
        self.test_hooks = hooks;
        self
    }
}
