//! Shared shape of JSON reports.

use serde::Serialize;

/// Every `--json` report starts with these keys. Each command's keys are described by a JSON
/// Schema, `schemas/<command>.schema.json`, which the tests check the real outputs against.
///
/// The rule: `schema_version` is bumped when a key is removed, renamed, or changes meaning
/// or type (a consumer must check it); `schema_minor` is bumped when keys are added, and
/// reset to 0 with a new `schema_version` (a consumer may ignore keys it does not know).
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// Package version (`CARGO_PKG_VERSION`).
    pub version: &'static str,
    /// Version of this report's key set: changed or removed keys.
    pub schema_version: u32,
    /// Keys added since `schema_version` was last bumped.
    pub schema_minor: u32,
    /// Subcommand that produced the report.
    pub command: &'static str,
}

/// `schema_minor` of each command's report (see [`Header`]): `run` added `stop_reason`,
/// `stop_speed_kmh`, `slip_window_ticks`, `mismatches` and `warnings`; `compare` added
/// `scenarios[].reachability` and `checks[].status`.
fn schema_minor(command: &str) -> u32 {
    match command {
        "run" | "compare" => 1,
        _ => 0,
    }
}

impl Header {
    /// Header for `command` with its schema version.
    pub fn new(command: &'static str, schema_version: u32) -> Self {
        Self {
            version: crate::VERSION,
            schema_version,
            schema_minor: schema_minor(command),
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

/// A run that finished but whose figures are not all finite (other than the documented
/// `null`s): the report is printed, and the program exits with status 3 naming the figures.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("not finite: {}; the run's result is incomplete (exit status 3)", .0.join(", "))]
pub struct NonFiniteFigures(pub Vec<&'static str>);

/// Exit status of a run whose result is incomplete.
pub const EXIT_INCOMPLETE: u8 = 3;
