//! [`LogError`]: everything that can go wrong while writing or reading a log.

use std::path::PathBuf;

/// Why a log could not be created, written, finalized or read.
///
/// While a run is logged, a write error never reaches the control loop: the sink keeps the
/// first one and returns it in [`crate::LogReport::error`] after the run.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The log file could not be created (a missing directory, no permission): returned by
    /// [`crate::McapSink::create`] before the run starts.
    #[error("cannot create the MCAP log {}: {source}", path.display())]
    Create {
        /// The path asked for.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// Writing to the log failed (disk full, a closed pipe, a failing device); what was
    /// written before stays readable ([`crate::reader`]).
    #[error("writing the MCAP log failed: {}", with_sources(.0))]
    Write(#[source] mcap::McapError),
    /// A message or a metadata value could not be encoded (serde's message).
    #[error("cannot encode {what} for the MCAP log: {message}")]
    Encode {
        /// What was being encoded.
        what: &'static str,
        /// The serializer's message.
        message: String,
    },
    /// The writer thread could not be started.
    #[error("cannot start the MCAP writer thread: {0}")]
    Spawn(#[source] std::io::Error),
    /// The writer thread panicked (a bug): its counts are lost, the file may lack its summary.
    #[error("the MCAP writer thread panicked")]
    WriterPanicked,
    /// The log file could not be read.
    #[error("cannot read the MCAP log {}: {source}", path.display())]
    Read {
        /// The path given.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file is not an MCAP file at all (no MCAP magic at its start), or its first records
    /// cannot be parsed.
    #[error("not an MCAP log: {}", with_sources(.0))]
    NotMcap(#[source] mcap::McapError),
    /// The file holds no MCAP record at all (empty, or nothing after the magic).
    #[error("not an MCAP log: the file holds no MCAP record (it is empty or ends after the magic)")]
    Empty,
    /// A message's payload is not the JSON its channel declares.
    #[error("message {sequence} on {topic} is not valid JSON: {source}")]
    Decode {
        /// The channel's topic.
        topic: String,
        /// The message's sequence number.
        sequence: u32,
        /// The JSON parser's error.
        source: serde_json::Error,
    },
}

/// An error's message followed by those of its sources (the mcap crate's I/O variant says
/// only "I/O error ..." and keeps the operating system's message as its source).
fn with_sources(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}
