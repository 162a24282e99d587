//! [`LogReport`]: what a log sink did, returned after the run.

use std::fmt;
use std::path::PathBuf;

use crate::LogError;

/// Counts of the items a sink handles: tick records and events.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ItemCounts {
    /// Tick records (one message on each group channel).
    pub records: u64,
    /// Events (one message on `/events`).
    pub events: u64,
}

impl ItemCounts {
    /// Records and events together.
    pub fn total(&self) -> u64 {
        self.records + self.events
    }
}

/// Messages written on one channel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelCount {
    /// The channel's topic.
    pub topic: String,
    /// Messages in the file, in chunks that reached the destination whole. After a write
    /// error a streaming reader may decode a few more, from the part of the chunk that was
    /// being written when it failed ([`crate::reader`]).
    pub messages: u64,
}

/// What a sink or a writer did with a run.
///
/// For every group channel, `messages = pushed.records - dropped.records - lost.records`; for
/// `/events`, `messages = pushed.events - dropped.events - lost.events`.
#[derive(Debug)]
pub struct LogReport {
    /// The file written (`None` for a writer over a stream given by the caller).
    pub path: Option<PathBuf>,
    /// Messages in the file per channel, in the order of [`crate::channels::channels`].
    pub channels: Vec<ChannelCount>,
    /// Items the run handed to the sink.
    pub pushed: ItemCounts,
    /// Items not queued because the queue was full (dropping mode only).
    pub dropped: ItemCounts,
    /// Items that reached the writer but are not in the file because writing failed: those
    /// received after the first error, and those of the chunk that was open when it happened.
    pub lost: ItemCounts,
    /// Bytes the destination accepted.
    pub bytes: u64,
    /// The file ends with its summary and footer (seekable, indexed). False after a write
    /// error.
    pub finalized: bool,
    /// The first write error, reported once; the writer wrote nothing after it.
    pub error: Option<LogError>,
}

impl LogReport {
    /// Every item pushed is in a finalized file: nothing dropped, nothing lost, no error.
    pub fn complete(&self) -> bool {
        self.finalized
            && self.error.is_none()
            && self.dropped.total() == 0
            && self.lost.total() == 0
    }

    /// Messages in the file on `topic`.
    pub fn messages(&self, topic: &str) -> Option<u64> {
        self.channels
            .iter()
            .find(|c| c.topic == topic)
            .map(|c| c.messages)
    }
}

impl fmt::Display for LogReport {
    /// One line: `log out/run.mcap: 2205 records and 9 events, 1234567 bytes, finalized;
    /// dropped 0, lost 0`, then the error if there is one.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = self
            .path
            .as_ref()
            .map_or_else(|| "(stream)".into(), |p| p.display().to_string());
        let written = |total: u64, dropped: u64, lost: u64| {
            total.saturating_sub(dropped).saturating_sub(lost)
        };
        write!(
            f,
            "log {path}: {} records and {} events, {} bytes, {}; dropped {}, lost {}",
            written(self.pushed.records, self.dropped.records, self.lost.records),
            written(self.pushed.events, self.dropped.events, self.lost.events),
            self.bytes,
            if self.finalized {
                "finalized"
            } else {
                "not finalized"
            },
            self.dropped.total(),
            self.lost.total(),
        )?;
        if let Some(e) = &self.error {
            write!(f, "; {e}")?;
        }
        Ok(())
    }
}
