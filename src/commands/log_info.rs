//! `absrig log-info FILE.mcap`: what a log holds (`studies::log_info`, whose module docs
//! list the JSON keys), printed.

use std::io::{self, Write};
use std::path::Path;

use anyhow::Context;
use rig_log::read_log;

pub use studies::log_info::{AttachmentInfo, ChannelInfo, LogInfoReport, SCHEMA_VERSION};

/// Read the log at `path` and describe it.
pub fn run(path: &Path) -> anyhow::Result<LogInfoReport> {
    let log = read_log(path).with_context(|| format!("{}", path.display()))?;
    Ok(studies::log_info::describe(
        &log,
        &path.display().to_string(),
    ))
}

/// Human-readable summary.
pub fn print_text(out: &mut impl Write, r: &LogInfoReport) -> io::Result<()> {
    writeln!(out, "{}", r.file)?;
    match (&r.damaged, &r.truncated) {
        (Some(damage), _) => writeln!(out, "  damaged: {damage}")?,
        (None, None) if r.finalized => writeln!(out, "  finalized (summary and footer)")?,
        (None, None) => writeln!(out, "  no summary section")?,
        (None, Some(why)) => writeln!(out, "  truncated (cut short): {why}")?,
    }
    writeln!(out, "  channels:")?;
    for c in &r.channels {
        let range = match (c.first_time_s, c.last_time_s) {
            (Some(a), Some(b)) => format!("{a:.3} to {b:.3} s"),
            _ => "empty".to_string(),
        };
        writeln!(
            out,
            "    {:<18} {:>7} messages, {range} ({})",
            c.topic, c.messages, c.schema
        )?;
    }
    writeln!(out, "  metadata:")?;
    for (name, record) in &r.metadata {
        writeln!(out, "    {name}")?;
        for (key, value) in record {
            let one_line = value.replace('\n', " ");
            let text: String = one_line.chars().take(100).collect();
            let cut = if one_line.chars().count() > 100 {
                "…"
            } else {
                ""
            };
            writeln!(out, "      {key}: {text}{cut}")?;
        }
    }
    for a in &r.attachments {
        writeln!(
            out,
            "  attachment: {} ({}, {} bytes)",
            a.name, a.media_type, a.bytes
        )?;
    }
    Ok(())
}
