//! [`McapSink`]: the MCAP log as an observer of `rig_loop`.
//!
//! The loop's side only queues: `on_tick` and `on_event` push the `Copy` record or event
//! into a bounded single-producer, single-consumer queue (`rtrb`), and a writer thread
//! encodes and writes ([`crate::writer`]). `on_start` and `on_finish` build the metadata
//! (they allocate; the engine calls them outside the ticks: `on_start` before the pacing
//! clock starts, `on_finish` after the last tick).
//!
//! * [`QueueMode::Dropping`] (paced runs): a push that finds the queue full drops the item
//!   and counts it; `on_tick` never blocks, never allocates, never makes a system call.
//! * [`QueueMode::Blocking`] (unpaced runs): the loop waits (sleeping in short steps) until
//!   the writer makes room; nothing is dropped.
//!
//! A write error never reaches the loop: the writer keeps the first one, writes nothing
//! more, counts every later item as lost, and goes on emptying the queue, so neither mode
//! ever waits on a failed disk. [`McapSink::finish`] returns the counts and the error.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Sender};
use std::thread::JoinHandle;
use std::time::Duration;

use rig_loop::{Event, Observer, RunFinish, RunStart, TickRecord};
use rtrb::{Producer, PushError, RingBuffer};

use crate::LogError;
use crate::hooks::WriterGate;
use crate::metadata::{RunInfo, finish_metadata, start_metadata};
use crate::options::{QueueMode, SinkOptions};
use crate::report::{ItemCounts, LogReport};
use crate::thread::{Control, Item, WriterThread};
use crate::writer::LogWriter;

/// How long a blocking push sleeps before it looks for room again.
const BLOCKING_RETRY: Duration = Duration::from_micros(50);

/// An observer that writes the run to an MCAP file. One sink logs one run.
///
/// Dropping the sink finishes the file as [`McapSink::finish`] does, without the report.
#[derive(Debug)]
pub struct McapSink {
    path: PathBuf,
    run: RunInfo,
    mode: QueueMode,
    queue: Option<Producer<Item>>,
    control: Option<Sender<Control>>,
    thread: Option<JoinHandle<LogReport>>,
    gate: Option<WriterGate>,
    pushed: ItemCounts,
    dropped: ItemCounts,
    /// The start or summary metadata could not be encoded (kept for the report).
    metadata_error: Option<LogError>,
}

impl McapSink {
    /// Creates the file (truncating it), writes its header, schemas and channels (buffered),
    /// and starts the writer thread.
    ///
    /// # Errors
    /// [`LogError::Create`] if the file cannot be created (checked here, before any run);
    /// [`LogError::Write`] if the header cannot be encoded; [`LogError::Spawn`] if the
    /// thread cannot be started.
    pub fn create(options: SinkOptions) -> Result<Self, LogError> {
        let file = File::create(&options.path).map_err(|source| LogError::Create {
            path: options.path.clone(),
            source,
        })?;
        let hooks = options.test_hooks;
        let writer = LogWriter::with_failure_after(file, &options.writer, hooks.fail_after_bytes)?;
        let (producer, consumer) = RingBuffer::new(options.capacity.max(1));
        let (control, control_rx) = mpsc::channel();
        let thread = WriterThread {
            writer,
            queue: consumer,
            control: control_rx,
            gate: hooks.park_writer.clone(),
            poll_interval: options.poll_interval,
        }
        .spawn()?;
        Ok(Self {
            path: options.path,
            run: options.run,
            mode: options.queue,
            queue: Some(producer),
            control: Some(control),
            thread: Some(thread),
            gate: hooks.park_writer,
            pushed: ItemCounts::default(),
            dropped: ItemCounts::default(),
            metadata_error: None,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Items handed to the sink so far.
    pub fn pushed(&self) -> ItemCounts {
        self.pushed
    }

    /// Items dropped so far (queue full, dropping mode).
    pub fn dropped(&self) -> ItemCounts {
        self.dropped
    }

    /// Closes the queue, waits for the writer thread to write everything queued, and
    /// finishes the file (summary section and footer) unless writing failed. Opens the test
    /// gate if one is closed.
    ///
    /// # Errors
    /// [`LogError::WriterPanicked`] if the writer thread panicked. A write error is not an
    /// `Err`: it is [`LogReport::error`], beside what was written before it.
    pub fn finish(mut self) -> Result<LogReport, LogError> {
        self.close().unwrap_or(Err(LogError::WriterPanicked))
    }

    fn close(&mut self) -> Option<Result<LogReport, LogError>> {
        let thread = self.thread.take()?;
        self.queue = None;
        if let Some(control) = self.control.take() {
            // sent after the last push: the thread empties the queue, then finishes
            let _ = control.send(Control::Close);
        }
        if let Some(gate) = &self.gate {
            gate.open();
        }
        Some(match thread.join() {
            Ok(mut report) => {
                report.path = Some(self.path.clone());
                report.pushed = self.pushed;
                report.dropped = self.dropped;
                if report.error.is_none() {
                    report.error = self.metadata_error.take();
                }
                Ok(report)
            }
            Err(_) => Err(LogError::WriterPanicked),
        })
    }

    /// Queues `item`; false if it was dropped.
    fn push(&mut self, item: Item) -> bool {
        let Some(queue) = self.queue.as_mut() else {
            return false;
        };
        match self.mode {
            QueueMode::Dropping => queue.push(item).is_ok(),
            QueueMode::Blocking => {
                let mut item = item;
                loop {
                    match queue.push(item) {
                        Ok(()) => return true,
                        Err(PushError::Full(back)) => {
                            let writer_gone = self.thread.as_ref().is_none_or(|t| t.is_finished());
                            if writer_gone {
                                return false;
                            }
                            item = back;
                            std::thread::sleep(BLOCKING_RETRY);
                        }
                    }
                }
            }
        }
    }

    fn send(&mut self, control: Control) {
        if let Some(c) = &self.control {
            let _ = c.send(control);
        }
    }

    fn keep_metadata_error(&mut self, e: LogError) {
        self.metadata_error.get_or_insert(e);
    }
}

impl Observer for McapSink {
    fn on_start(&mut self, start: &RunStart<'_>) {
        match start_metadata(start, &self.run) {
            Ok(m) => self.send(Control::Start(Box::new(m))),
            Err(e) => self.keep_metadata_error(e),
        }
    }

    fn on_event(&mut self, event: &Event) {
        self.pushed.events += 1;
        if !self.push(Item::Event(*event)) {
            self.dropped.events += 1;
        }
    }

    fn on_tick(&mut self, record: &TickRecord) {
        self.pushed.records += 1;
        if !self.push(Item::Record(*record)) {
            self.dropped.records += 1;
        }
    }

    fn on_finish(&mut self, finish: &RunFinish<'_>) {
        match finish_metadata(finish) {
            Ok(m) => self.send(Control::Finish(Box::new(m))),
            Err(e) => self.keep_metadata_error(e),
        }
    }
}

impl Drop for McapSink {
    fn drop(&mut self) {
        let _ = self.close();
    }
}
