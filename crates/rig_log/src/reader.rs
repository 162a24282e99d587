//! Reading a log back: [`read_log`] and [`read_log_bytes`], for the tests, `absrig replay` and
//! `absrig log-info`.
//!
//! This is a separate code path from the writer: it knows nothing of the field table or the
//! encoder, only the mcap crate's reader (`mcap::read::ChunkFlattener`: every record of the
//! data section in file order, chunks decompressed and their CRCs checked) and JSON.
//! Channels, schemas, metadata and attachments come from the data section itself, so a file
//! without its summary can be read as far as it goes. A finalized file's summary section is
//! read too ([`Log::summary`]), to cross-check the counts.
//!
//! **A truncated file** (writing failed, the process was killed): the mcap reader streams the
//! data section and decompresses chunks as it goes, so it yields every message of every
//! complete chunk, then the messages of the chunk cut short whose records are complete in the
//! part that was written (the chunk's CRC, checked at its end, cannot be checked for those),
//! then fails with `McapError::UnexpectedEof` ("MCAP file ended in the middle of a record").
//! [`read_log`] returns all those messages, in order, with the error's message in
//! [`Log::truncated`]; [`Log::summary`] is `None` (no footer). The messages of one tick are
//! written one channel after the other, so after a cut the last tick may be on some channels
//! and not on the others. Only a file whose very start is not MCAP (no magic, no header) is
//! an `Err`.

use std::collections::BTreeMap;
use std::path::Path;

use mcap::read::{ChunkFlattener, Options};
use mcap::records::Record;

use crate::LogError;

/// One message of a channel.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedMessage {
    /// The message's log time (ns of simulation time for absrig's logs).
    pub log_time_ns: u64,
    /// Its publish time (the same for absrig's logs).
    pub publish_time_ns: u64,
    /// Its sequence number (the tick modulo 2^32 on the group channels, a counter on
    /// `/events`).
    pub sequence: u32,
    /// The decoded JSON payload. Reals: see [`crate::real::decode_real`].
    pub value: serde_json::Value,
}

/// One channel of a log.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedChannel {
    /// MCAP channel id.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Message encoding (`json`).
    pub message_encoding: String,
    /// Schema name (`absrig.abs.control`, `foxglove.Log`).
    pub schema_name: String,
    /// Schema encoding (`jsonschema`).
    pub schema_encoding: String,
    /// The schema, parsed (`Null` if the channel has no schema).
    pub schema: serde_json::Value,
    /// Its messages, in file order (which for absrig's logs is log-time order).
    pub messages: Vec<LoggedMessage>,
}

impl LoggedChannel {
    /// Messages read.
    pub fn message_count(&self) -> usize {
        self.messages.len()
    }

    /// First and last log time (ns), `None` without messages.
    pub fn time_range_ns(&self) -> Option<(u64, u64)> {
        let first = self.messages.first()?.log_time_ns;
        let last = self.messages.last()?.log_time_ns;
        Some((first, last))
    }
}

/// An attachment of a log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoggedAttachment {
    /// Name (`gain_table.json`).
    pub name: String,
    /// Media type.
    pub media_type: String,
    /// Log time (ns).
    pub log_time_ns: u64,
    /// The bytes.
    pub data: Vec<u8>,
}

/// What a finalized file's summary section says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SummaryInfo {
    /// Messages per topic, from the statistics record.
    pub message_counts: BTreeMap<String, u64>,
    /// First and last message log time (ns).
    pub time_range_ns: (u64, u64),
    /// Chunks indexed.
    pub chunks: usize,
}

/// A log, read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    /// Every channel, in the order of their channel records.
    pub channels: Vec<LoggedChannel>,
    /// Metadata records by name (for absrig's logs see [`crate::metadata`]).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments, in file order.
    pub attachments: Vec<LoggedAttachment>,
    /// The summary section, if the file has one (it was finalized).
    pub summary: Option<SummaryInfo>,
    /// Why reading stopped before the end of the data section (a truncated or damaged file):
    /// the mcap reader's error. Everything before it was read.
    pub truncated: Option<String>,
    /// The file is damaged, not merely cut short: what is wrong and where (bytes that are
    /// there but wrong: a chunk's CRC or compression, a record's length, a footer or summary
    /// that cannot be read in a file that ends with the MCAP magic). `None` for a complete
    /// file and for one that was only cut short.
    pub damaged: Option<String>,
}

impl Log {
    /// The channel on `topic`.
    pub fn channel(&self, topic: &str) -> Option<&LoggedChannel> {
        self.channels.iter().find(|c| c.topic == topic)
    }

    /// The value of `key` in the metadata record `name`.
    pub fn metadata_value(&self, name: &str, key: &str) -> Option<&str> {
        self.metadata.get(name)?.get(key).map(String::as_str)
    }

    /// The attachment called `name`.
    pub fn attachment(&self, name: &str) -> Option<&LoggedAttachment> {
        self.attachments.iter().find(|a| a.name == name)
    }

    /// The file was read to its end and has its summary and footer.
    pub fn finalized(&self) -> bool {
        self.truncated.is_none() && self.summary.is_some()
    }

    /// Messages read, over every channel.
    pub fn message_count(&self) -> usize {
        self.channels.iter().map(LoggedChannel::message_count).sum()
    }
}

/// Reads the whole log at `path` into memory (a run's log is a few MB; its decoded messages
/// take several times that).
///
/// # Errors
/// [`LogError::Read`] if the file cannot be read; otherwise as [`read_log_bytes`].
pub fn read_log(path: &Path) -> Result<Log, LogError> {
    let bytes = std::fs::read(path).map_err(|source| LogError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    read_log_bytes(&bytes)
}

/// Reads a log from its bytes.
///
/// # Errors
/// [`LogError::NotMcap`] if the bytes do not start as an MCAP file; [`LogError::Decode`] if a
/// JSON channel's message is not JSON. A truncated or damaged tail is not an error
/// ([`Log::truncated`]).
pub fn read_log_bytes(bytes: &[u8]) -> Result<Log, LogError> {
    let records = ChunkFlattener::new_with_options(
        bytes,
        Options::IgnoreEndMagic | Options::ValidateChunkCrcs,
    )
    .map_err(LogError::NotMcap)?;
    let mut log = Log {
        channels: Vec::new(),
        metadata: BTreeMap::new(),
        attachments: Vec::new(),
        summary: None,
        truncated: None,
        damaged: None,
    };
    let mut schemas: BTreeMap<u16, (String, String, serde_json::Value)> = BTreeMap::new();
    let mut by_id: BTreeMap<u16, usize> = BTreeMap::new();
    let mut seen_header = false;
    let mut data_end = false;
    for record in records {
        let record = match record {
            Ok(r) => r,
            Err(e) if !seen_header => return Err(LogError::NotMcap(e)),
            Err(e) => {
                // the end of what was written is a cut; anything else is bytes gone wrong
                if !matches!(e, mcap::McapError::UnexpectedEof) {
                    log.damaged = Some(format!("{e}, after {} messages", log.message_count()));
                }
                log.truncated = Some(e.to_string());
                break;
            }
        };
        match record {
            Record::Header(_) => seen_header = true,
            Record::Schema { header, data } => {
                let schema = serde_json::from_slice(&data).unwrap_or(serde_json::Value::Null);
                schemas.insert(header.id, (header.name, header.encoding, schema));
            }
            Record::Channel(c) => {
                if by_id.contains_key(&c.id) {
                    continue;
                }
                let (schema_name, schema_encoding, schema) =
                    schemas.get(&c.schema_id).cloned().unwrap_or_default();
                by_id.insert(c.id, log.channels.len());
                log.channels.push(LoggedChannel {
                    id: c.id,
                    topic: c.topic,
                    message_encoding: c.message_encoding,
                    schema_name,
                    schema_encoding,
                    schema,
                    messages: Vec::new(),
                });
            }
            Record::Message { header, data } => {
                let Some(&i) = by_id.get(&header.channel_id) else {
                    log.truncated = Some(format!(
                        "message {} on unknown channel {}",
                        header.sequence, header.channel_id
                    ));
                    break;
                };
                let channel = &mut log.channels[i];
                let value = serde_json::from_slice(&data).map_err(|source| LogError::Decode {
                    topic: channel.topic.clone(),
                    sequence: header.sequence,
                    source,
                })?;
                channel.messages.push(LoggedMessage {
                    log_time_ns: header.log_time,
                    publish_time_ns: header.publish_time,
                    sequence: header.sequence,
                    value,
                });
            }
            Record::Metadata(m) => {
                log.metadata.insert(m.name, m.metadata);
            }
            Record::Attachment { header, data, .. } => log.attachments.push(LoggedAttachment {
                name: header.name,
                media_type: header.media_type,
                log_time_ns: header.log_time,
                data: data.into_owned(),
            }),
            // the summary section repeats schemas and channels; it is read below
            Record::DataEnd(_) => {
                data_end = true;
                break;
            }
            _ => {}
        }
    }
    if !seen_header {
        return Err(LogError::Empty);
    }
    if log.truncated.is_none() && !data_end {
        log.truncated = Some("the file ends before its data end record".into());
    }
    if log.truncated.is_none() {
        log.summary = read_summary(bytes);
    }
    // a file that ends with the magic was finished: a data section that stops early, or a
    // summary that cannot be read, is damage there, not a cut
    let ends_with_magic = bytes.len() >= 16 && bytes.ends_with(mcap::MAGIC);
    if ends_with_magic && log.damaged.is_none() {
        if let Some(why) = &log.truncated {
            log.damaged = Some(format!(
                "{why}, after {} messages, in a finished file",
                log.message_count()
            ));
        } else if log.summary.is_none() {
            log.damaged = Some("the summary section or the footer cannot be read".into());
        }
    }
    Ok(log)
}

/// The summary section's statistics and indexes, `None` if the file has no valid footer.
fn read_summary(bytes: &[u8]) -> Option<SummaryInfo> {
    let summary = mcap::Summary::read(bytes).ok()??;
    let stats = summary.stats.as_ref()?;
    let message_counts = stats
        .channel_message_counts
        .iter()
        .map(|(id, n)| {
            let topic = summary
                .channels
                .get(id)
                .map_or_else(|| format!("#{id}"), |c| c.topic.clone());
            (topic, *n)
        })
        .collect();
    Some(SummaryInfo {
        message_counts,
        time_range_ns: (stats.message_start_time, stats.message_end_time),
        chunks: summary.chunk_indexes.len(),
    })
}
