//! Shared shape of JSON reports.

use serde::Serialize;

/// Every `--json` report starts with these keys.
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// Package version (`CARGO_PKG_VERSION`).
    pub version: &'static str,
    /// Version of this report's key set; bumped when a key changes meaning or disappears.
    pub schema_version: u32,
    /// Subcommand that produced the report.
    pub command: &'static str,
}

impl Header {
    /// Header for `command` with its schema version.
    pub fn new(command: &'static str, schema_version: u32) -> Self {
        Self {
            version: crate::VERSION,
            schema_version,
            command,
        }
    }
}

/// Print a report as one JSON object on stdout.
pub fn print_json<T: Serialize>(report: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string(report)?;
    println!("{text}");
    Ok(())
}
