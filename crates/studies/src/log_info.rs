//! What an MCAP log holds (`absrig log-info FILE.mcap`), in the spirit of `mcap info`: its
//! channels (topic, schema, message count, time range), whether it is finalized, its
//! metadata records and its attachments.
//!
//! JSON (schema 1): `version`, `schema_version`, `schema_minor`, `command` = "log-info",
//! `file`, `finalized`, `truncated` (the reader's error where the data stops early, or
//! `null`), `channels` (`{topic, schema, messages, first_time_s, last_time_s}`),
//! `metadata` (`{name: {key: value}}`, values longer than 200 characters cut, with their
//! length), `attachments` (`{name, media_type, bytes}`).

use std::collections::BTreeMap;

use rig_log::Log;
use serde::Serialize;

use crate::report::Header;

/// Schema version of the `log-info` report.
pub const SCHEMA_VERSION: u32 = 1;

/// Longest metadata value shown whole (characters).
const VALUE_SHOWN: usize = 200;

/// One channel.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Messages.
    pub messages: u64,
    /// First message's log time (s), `None` without messages.
    pub first_time_s: Option<f64>,
    /// Last message's log time (s).
    pub last_time_s: Option<f64>,
}

/// One attachment.
#[derive(Debug, Clone, Serialize)]
pub struct AttachmentInfo {
    /// Name.
    pub name: String,
    /// Media type.
    pub media_type: String,
    /// Size (bytes).
    pub bytes: u64,
}

/// The `log-info` report.
#[derive(Debug, Clone, Serialize)]
pub struct LogInfoReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// The log.
    pub file: String,
    /// Read to its end, with its summary and footer.
    pub finalized: bool,
    /// Why the data stops early, if it does.
    pub truncated: Option<String>,
    /// The log is damaged, not merely cut short: what and where (`null` otherwise).
    pub damaged: Option<String>,
    /// Channels, in the file's order.
    pub channels: Vec<ChannelInfo>,
    /// Metadata records.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments.
    pub attachments: Vec<AttachmentInfo>,
}

fn shown(value: &str) -> String {
    if value.chars().count() <= VALUE_SHOWN {
        value.to_string()
    } else {
        let head: String = value.chars().take(VALUE_SHOWN).collect();
        format!("{head}… ({} characters)", value.chars().count())
    }
}

/// Describe `log`, read from `file`.
pub fn describe(log: &Log, file: &str) -> LogInfoReport {
    let seconds = |ns: u64| ns as f64 * 1e-9;
    LogInfoReport {
        header: Header::new("log-info", SCHEMA_VERSION),
        file: file.to_string(),
        finalized: log.finalized(),
        truncated: log.truncated.clone(),
        damaged: log.damaged.clone(),
        channels: log
            .channels
            .iter()
            .map(|c| ChannelInfo {
                topic: c.topic.clone(),
                schema: c.schema_name.clone(),
                messages: c.message_count() as u64,
                first_time_s: c.time_range_ns().map(|(a, _)| seconds(a)),
                last_time_s: c.time_range_ns().map(|(_, b)| seconds(b)),
            })
            .collect(),
        metadata: log
            .metadata
            .iter()
            .map(|(name, record)| {
                let record = record.iter().map(|(k, v)| (k.clone(), shown(v))).collect();
                (name.clone(), record)
            })
            .collect(),
        attachments: log
            .attachments
            .iter()
            .map(|a| AttachmentInfo {
                name: a.name.clone(),
                media_type: a.media_type.clone(),
                bytes: a.data.len() as u64,
            })
            .collect(),
    }
}
