//! Shared shape of JSON reports, and writing them.

use std::io::{self, Write};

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
/// `stop_speed_kmh`, `slip_window_ticks`, `mismatches` and `warnings` (1), then `log_path`,
/// `log_dropped` and `log_lost` (2), then `law_invalid_ticks`, `longest_release_s` and
/// `supervised` (3); `compare` added `scenarios[].reachability` and `checks[].status` (1),
/// then the runs' keys of `run`'s minor 3 (2).
fn schema_minor(command: &str) -> u32 {
    match command {
        "run" => 3,
        "compare" => 2,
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

/// A number in its shortest form for messages and text summaries ([`rig_loop::fmt::number`],
/// the one rule the engine's messages use too).
pub fn fmt_number(x: f64) -> String {
    rig_loop::fmt::number(x)
}

/// `x` with `decimals` digits after the point, as `{:.N}` prints it, or `n/a` for NaN (a
/// figure without a value, `null` in the JSON).
pub fn fmt_fixed(x: f64, decimals: usize) -> String {
    if x.is_nan() {
        "n/a".to_string()
    } else {
        format!("{x:.decimals$}")
    }
}

/// Writing the program's output to stdout failed. Displayed as `stdout: <reason>`; the
/// binary ends quietly with status 0 when the reason is a closed pipe
/// ([`StdoutError::is_broken_pipe`]) and reports any other reason with status 1.
#[derive(Debug, thiserror::Error)]
#[error("stdout: {0}")]
pub struct StdoutError(pub io::Error);

impl StdoutError {
    /// The reader of the pipe went away (`absrig ... | head`).
    pub fn is_broken_pipe(&self) -> bool {
        self.0.kind() == io::ErrorKind::BrokenPipe
    }
}

impl From<io::Error> for StdoutError {
    fn from(e: io::Error) -> Self {
        Self(e)
    }
}

/// Write a report as one JSON object on one line.
pub fn print_json<T: Serialize>(out: &mut impl Write, report: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string(report)?;
    writeln!(out, "{text}").map_err(StdoutError)?;
    Ok(())
}

/// A run that finished but whose figures are not all finite (other than the documented
/// `null`s): the report is printed, and the program exits with status 3 naming the figures.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("not finite: {}; the run's result is incomplete (exit status 3)", .0.join(", "))]
pub struct NonFiniteFigures(pub Vec<&'static str>);

/// Exit status of a run whose result is incomplete (figures or log).
pub const EXIT_INCOMPLETE: u8 = 3;

/// Exit status of a run interrupted by Ctrl-C (128 + SIGINT, as shells report it).
pub const EXIT_INTERRUPTED: u8 = 130;

/// The run's MCAP log is incomplete (a write error, or records a paced run could not queue):
/// the report is printed, and the program exits with status 3.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the log is incomplete: {0} (exit status 3)")]
pub struct LogIncomplete(pub String);

/// The run was interrupted (Ctrl-C): its report and log are complete up to the interrupt,
/// and the program exits with status 130.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted: the run, its summary and its log end at the interrupt (exit status 130)")]
pub struct Interrupted;

#[cfg(test)]
mod tests {
    use super::{fmt_fixed, fmt_number};

    #[test]
    fn numbers_are_short() {
        for (x, text) in [
            (0.0, "0"),
            (-0.0, "-0"),
            (0.25, "0.25"),
            (200.0, "200"),
            (-1.5, "-1.5"),
            (1e-6, "0.000001"),
            (9.99e-7, "9.99e-7"),
            (5e-324, "5e-324"),
            (1e300, "1e300"),
            (-1.5e200, "-1.5e200"),
            (1e16, "1e16"),
            (9999999999999998.0, "9999999999999998"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "NaN"),
        ] {
            assert_eq!(fmt_number(x), text);
        }
        assert_eq!(fmt_fixed(0.00059, 4), "0.0006");
        assert_eq!(fmt_fixed(f64::NAN, 4), "n/a");
    }
}
