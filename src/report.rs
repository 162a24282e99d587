//! Writing reports (the header and number formats are `studies::report`'s), and the
//! errors that pick the exit status.

use std::io::{self, Write};

use serde::Serialize;

pub use studies::report::{Header, fmt_fixed, fmt_number};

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
