//! [`LogWriter`]: the MCAP file of one run, written synchronously. The sink's writer thread
//! drives one; a caller that wants no thread (a benchmark, a tool converting records) can
//! drive one directly.
//!
//! File layout (mcap crate 0.26): header, the schemas and channels of
//! [`crate::channels::channels`], the start metadata and the gain table attachment, then the
//! messages in zstd-compressed chunks of [`WriterOptions::chunk_ticks`] ticks each (the
//! messages of one tick never straddle two chunks), with a message index after each chunk;
//! at [`LogWriter::finish`] the `absrig.summary` metadata, then the summary section
//! (schemas, channels, statistics, chunk, metadata and attachment indexes) and the footer,
//! so that readers can seek.
//!
//! Chunks are built in memory and written whole (the mcap writer's non-seeking mode), so
//! the destination only ever receives complete records, needs no `Seek` (a pipe works), and a
//! failed write leaves every earlier chunk intact. Compression runs on the calling thread.
//!
//! A write error is kept (the first one only), every later item is counted as lost and
//! nothing more is written: the file ends at the failure.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use mcap::records::{MessageHeader, Metadata};
use mcap::write::NoSeek;
use mcap::{Compression, WriteOptions};
use rig_loop::fields::Group;
use rig_loop::{Event, TickRecord};

use crate::LogError;
use crate::channels::{CHANNEL_COUNT, MESSAGE_ENCODING, SCHEMA_ENCODING, channels};
use crate::dest::Destination;
use crate::encode::{TickEncoder, encode_event, log_time_ns, period_ns};
use crate::metadata::{StartMetadata, gain_table_attachment};
use crate::report::{ChannelCount, ItemCounts, LogReport};

/// How the file is chunked and compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriterOptions {
    /// Ticks per chunk (at least 1). A chunk is the unit of compression and of loss: a write
    /// error loses the chunk being written. Default 500 (0.5 s of simulation at 1 kHz).
    pub chunk_ticks: u64,
    /// zstd compression level (0: zstd's default, 3).
    pub compression_level: u32,
}

impl Default for WriterOptions {
    fn default() -> Self {
        Self {
            chunk_ticks: 500,
            compression_level: 0,
        }
    }
}

type Mcap<W> = mcap::Writer<NoSeek<BufWriter<Destination<W>>>>;

/// Writes one run's MCAP file.
pub struct LogWriter<W: Write> {
    /// `None` once writing failed or the file was finished.
    mcap: Option<Mcap<W>>,
    encoder: TickEncoder,
    /// MCAP channel ids, in channel order.
    ids: [u16; CHANNEL_COUNT],
    channel_topics: Vec<String>,
    period_ns: u64,
    chunk_ticks: u64,
    buf: Vec<u8>,
    event_sequence: u32,
    bytes: Arc<AtomicU64>,
    received: ItemCounts,
    /// Messages per channel in chunks that reached the destination.
    written: [u64; CHANNEL_COUNT],
    /// Messages per channel in the open chunk.
    pending: [u64; CHANNEL_COUNT],
    /// Items in the open chunk.
    pending_items: ItemCounts,
    lost: ItemCounts,
    error: Option<LogError>,
    finalized: bool,
}

impl<W: Write> std::fmt::Debug for LogWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogWriter")
            .field("period_ns", &self.period_ns)
            .field("received", &self.received)
            .field("written", &self.written)
            .field("lost", &self.lost)
            .field("error", &self.error)
            .finish_non_exhaustive()
    }
}

impl LogWriter<File> {
    /// A writer to a new file at `path` (created or truncated).
    ///
    /// # Errors
    /// [`LogError::Create`] if the file cannot be created; [`LogError::Write`] if the
    /// header cannot be written.
    pub fn create(path: &Path, options: &WriterOptions) -> Result<Self, LogError> {
        let file = File::create(path).map_err(|source| LogError::Create {
            path: path.to_path_buf(),
            source,
        })?;
        Self::new(file, options)
    }
}

impl<W: Write> LogWriter<W> {
    /// A writer to `destination`: writes the header, schemas and channels (buffered).
    ///
    /// # Errors
    /// [`LogError::Write`] if the mcap writer refuses the schemas or channels.
    pub fn new(destination: W, options: &WriterOptions) -> Result<Self, LogError> {
        Self::with_failure_after(destination, options, None)
    }

    /// As [`LogWriter::new`], failing every write once `fail_after_bytes` bytes were written
    /// (the test hook of [`crate::TestHooks::fail_after_bytes`]).
    pub(crate) fn with_failure_after(
        destination: W,
        options: &WriterOptions,
        fail_after_bytes: Option<u64>,
    ) -> Result<Self, LogError> {
        let bytes = Arc::new(AtomicU64::new(0));
        let dest = Destination::new(destination, bytes.clone(), fail_after_bytes);
        let mut mcap = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_level(options.compression_level)
            // one thread: compression must not compete with the control loop for cores
            .compression_threads(0)
            // chunks close only where flush_chunk closes them, between ticks
            .chunk_size(None)
            .disable_seeking(true)
            .library(concat!("absrig rig_log ", env!("CARGO_PKG_VERSION")))
            .create(NoSeek::new(BufWriter::new(dest)))
            .map_err(LogError::Write)?;
        let specs = channels();
        let mut ids = [0; CHANNEL_COUNT];
        for (id, spec) in ids.iter_mut().zip(&specs) {
            let schema = serde_json::to_vec(&spec.schema).expect("a schema is JSON");
            let schema_id = mcap
                .add_schema(&spec.schema_name, SCHEMA_ENCODING, &schema)
                .map_err(LogError::Write)?;
            *id = mcap
                .add_channel(
                    schema_id,
                    &spec.topic,
                    MESSAGE_ENCODING,
                    &Default::default(),
                )
                .map_err(LogError::Write)?;
        }
        Ok(Self {
            mcap: Some(mcap),
            encoder: TickEncoder::new(),
            ids,
            channel_topics: specs.into_iter().map(|s| s.topic).collect(),
            period_ns: period_ns(rig_sim::PlantParams::default().period_s),
            chunk_ticks: options.chunk_ticks.max(1),
            buf: Vec::with_capacity(4096),
            event_sequence: 0,
            bytes,
            received: ItemCounts::default(),
            written: [0; CHANNEL_COUNT],
            pending: [0; CHANNEL_COUNT],
            pending_items: ItemCounts::default(),
            lost: ItemCounts::default(),
            error: None,
            finalized: false,
        })
    }

    /// The run's start: its period (log times are `tick * period_ns`; before a start, the
    /// documented rig's 1 ms), its metadata records and the gain table attachment.
    pub fn start(&mut self, start: &StartMetadata) {
        self.period_ns = start.period_ns;
        let Some(mcap) = self.mcap.as_mut() else {
            return;
        };
        let result = start
            .records
            .iter()
            .try_for_each(|m| mcap.write_metadata(m))
            .and_then(|()| mcap.attach(&gain_table_attachment()));
        if let Err(e) = result {
            self.fail(e);
        }
    }

    /// One tick: a message on every group channel.
    pub fn record(&mut self, record: &TickRecord) {
        self.received.records += 1;
        let log_time = log_time_ns(record.tick, self.period_ns);
        let Some(mcap) = self.mcap.as_mut() else {
            self.lost.records += 1;
            return;
        };
        let mut result = Ok(());
        for (i, &group) in Group::ALL.iter().enumerate() {
            self.buf.clear();
            self.encoder.encode(group, record, &mut self.buf);
            let header = MessageHeader {
                channel_id: self.ids[i],
                // the tick (modulo 2^32): a gap in a channel's sequence is a lost tick
                sequence: record.tick as u32,
                log_time,
                publish_time: log_time,
            };
            result = mcap.write_to_known_channel(&header, &self.buf);
            if result.is_err() {
                break;
            }
            self.pending[i] += 1;
        }
        self.pending_items.records += 1;
        match result {
            Err(e) => self.fail(e),
            Ok(()) if self.pending_items.records >= self.chunk_ticks => self.flush_chunk(),
            Ok(()) => {}
        }
    }

    /// One event: a `foxglove.Log` message on `/events`.
    pub fn event(&mut self, event: &Event) {
        self.received.events += 1;
        let Some(mcap) = self.mcap.as_mut() else {
            self.lost.events += 1;
            return;
        };
        let log_time = log_time_ns(event.tick, self.period_ns);
        self.buf.clear();
        encode_event(event, log_time, &mut self.buf);
        self.event_sequence = self.event_sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id: self.ids[CHANNEL_COUNT - 1],
            sequence: self.event_sequence,
            log_time,
            publish_time: log_time,
        };
        self.pending_items.events += 1;
        match mcap.write_to_known_channel(&header, &self.buf) {
            Ok(()) => self.pending[CHANNEL_COUNT - 1] += 1,
            Err(e) => self.fail(e),
        }
    }

    /// Closes the open chunk and hands it to the destination.
    pub fn flush_chunk(&mut self) {
        let Some(mcap) = self.mcap.as_mut() else {
            return;
        };
        match mcap.flush() {
            Ok(()) => {
                for (w, p) in self.written.iter_mut().zip(&mut self.pending) {
                    *w += std::mem::take(p);
                }
                self.pending_items = ItemCounts::default();
            }
            Err(e) => self.fail(e),
        }
    }

    /// The first write error, if writing failed.
    pub fn error(&self) -> Option<&LogError> {
        self.error.as_ref()
    }

    /// Finishes the file: the open chunk, `summary` (the `absrig.summary` record, if given),
    /// the summary section and the footer; then flushes the destination. After a write
    /// error it writes nothing.
    pub fn finish(mut self, summary: Option<&Metadata>) -> LogReport {
        self.flush_chunk();
        if let Some(mcap) = self.mcap.as_mut() {
            let result = match summary {
                Some(m) => mcap.write_metadata(m),
                None => Ok(()),
            }
            .and_then(|()| mcap.finish().map(|_| ()));
            match result {
                Ok(()) => self.close(),
                Err(e) => self.fail(e),
            }
        }
        LogReport {
            path: None,
            channels: self
                .channel_topics
                .iter()
                .zip(self.written)
                .map(|(topic, messages)| ChannelCount {
                    topic: topic.clone(),
                    messages,
                })
                .collect(),
            pushed: self.received,
            dropped: ItemCounts::default(),
            lost: self.lost,
            bytes: self.bytes.load(Ordering::Relaxed),
            finalized: self.finalized,
            error: self.error.take(),
        }
    }

    /// Flushes a finished file down to the destination.
    fn close(&mut self) {
        let Some(mcap) = self.mcap.take() else {
            return;
        };
        match mcap.into_inner().into_inner().into_inner() {
            Ok(mut dest) => match dest.flush() {
                Ok(()) => self.finalized = true,
                Err(e) => self.keep_error(e.into()),
            },
            Err(e) => self.keep_error(e.into_error().into()),
        }
    }

    /// Writing failed: keep the first error, count the open chunk as lost, write nothing more.
    fn fail(&mut self, error: mcap::McapError) {
        self.keep_error(error);
        self.lost.records += self.pending_items.records;
        self.lost.events += self.pending_items.events;
        self.pending_items = ItemCounts::default();
        self.pending = [0; CHANNEL_COUNT];
        if let Some(mcap) = self.mcap.take() {
            // into_inner marks the writer finished, so that dropping it does not try to write
            // a summary after the failure
            drop(mcap.into_inner());
        }
    }

    fn keep_error(&mut self, error: mcap::McapError) {
        if self.error.is_none() {
            self.error = Some(LogError::Write(error));
        }
    }
}
