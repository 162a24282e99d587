//! The sink's writer thread: takes items off the queue, encodes and writes them with a
//! [`LogWriter`], and finishes the file when the sink closes.
//!
//! Ordering: the loop sends a run's start metadata on the control channel before it pushes
//! the run's first item, and the thread drains the control channel after each item it pops
//! and before it writes it, so the start (and the period that dates every message) is always
//! written first. The sink sends [`Control::Close`] after its last push; the thread then
//! empties the queue and finishes.

use std::fs::File;
use std::sync::mpsc::{Receiver, TryRecvError};
use std::thread::JoinHandle;
use std::time::Duration;

use mcap::records::Metadata;
use rig_loop::{Event, TickRecord};
use rtrb::Consumer;

use crate::LogError;
use crate::hooks::WriterGate;
use crate::metadata::StartMetadata;
use crate::report::LogReport;
use crate::writer::LogWriter;

/// What goes through the queue: plain `Copy` data, so pushing never allocates.
// Boxing the record would allocate on the loop's thread, which is what the queue avoids; its
// slots are preallocated at the size of the largest variant anyway.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
pub(crate) enum Item {
    /// One tick.
    Record(TickRecord),
    /// One event.
    Event(Event),
}

/// What goes beside the queue, outside the loop's ticks (allocated data).
#[derive(Debug)]
pub(crate) enum Control {
    /// The run's start metadata (from `on_start`).
    Start(Box<StartMetadata>),
    /// The run's summary record (from `on_finish`).
    Finish(Box<Metadata>),
    /// No item follows: empty the queue and finish the file.
    Close,
}

/// The writer thread's state.
pub(crate) struct WriterThread {
    pub writer: LogWriter<File>,
    pub queue: Consumer<Item>,
    pub control: Receiver<Control>,
    pub gate: Option<WriterGate>,
    pub poll_interval: Duration,
}

impl WriterThread {
    /// Starts the thread; it returns the writer's report when it finishes.
    pub fn spawn(self) -> Result<JoinHandle<LogReport>, LogError> {
        std::thread::Builder::new()
            .name("rig_log writer".into())
            .spawn(move || self.run())
            .map_err(LogError::Spawn)
    }

    fn run(mut self) -> LogReport {
        if let Some(gate) = &self.gate {
            gate.wait();
        }
        let mut summary = None;
        let mut closing = false;
        loop {
            match self.queue.pop() {
                Ok(item) => {
                    self.take_control(&mut summary, &mut closing);
                    match item {
                        Item::Record(r) => self.writer.record(&r),
                        Item::Event(e) => self.writer.event(&e),
                    }
                }
                // Close came after the last push: the queue is empty for good
                Err(_) if closing => break,
                Err(_) => {
                    self.take_control(&mut summary, &mut closing);
                    if !closing {
                        std::thread::sleep(self.poll_interval);
                    }
                }
            }
        }
        self.writer.finish(summary.as_ref())
    }

    fn take_control(&mut self, summary: &mut Option<Metadata>, closing: &mut bool) {
        loop {
            match self.control.try_recv() {
                Ok(Control::Start(start)) => self.writer.start(&start),
                Ok(Control::Finish(record)) => *summary = Some(*record),
                Ok(Control::Close) | Err(TryRecvError::Disconnected) => {
                    *closing = true;
                    return;
                }
                Err(TryRecvError::Empty) => return,
            }
        }
    }
}
