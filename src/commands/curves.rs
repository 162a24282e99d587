//! `absrig curves`: the steady-state mu-lambda curve of the distributed LuGre model
//! (`studies::curves`, whose module docs list the JSON keys), printed.

use std::io::{self, Write};

use crate::cli::CurvesArgs;
use crate::report::fmt_number;

pub use studies::curves::{CurvesReport, SCHEMA_VERSION};

/// Compute the curve for validated arguments.
pub fn run(args: &CurvesArgs) -> anyhow::Result<CurvesReport> {
    Ok(studies::curves::curve(
        args.alpha,
        args.speed_kmh,
        args.points,
    )?)
}

/// Human-readable table.
pub fn print_text(out: &mut impl Write, report: &CurvesReport) -> io::Result<()> {
    writeln!(
        out,
        "LuGre steady-state mu-lambda curve (rig parameter set), alpha = {}, road speed = {} km/h",
        fmt_number(report.alpha),
        fmt_number(report.speed_kmh)
    )?;
    writeln!(out, "{:>8}  {:>8}", "lambda", "mu")?;
    for (l, m) in report.lambda.iter().zip(&report.mu) {
        writeln!(out, "{l:>8.4}  {m:>8.5}")?;
    }
    writeln!(
        out,
        "peak: mu = {:.5} at lambda = {:.5}",
        report.peak_mu, report.peak_lambda
    )?;
    Ok(())
}
