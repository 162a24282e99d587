//! `absrig curves`: the steady-state mu-lambda curve of the distributed LuGre model.
//!
//! JSON keys (schema 1): `version`, `schema_version`, `command` = "curves", `alpha`,
//! `speed_kmh`, `model` = "lugre-distributed-steady-state", `lambda` (slip grid from 0 to 1),
//! `mu` (friction coefficient at each slip), `peak_lambda`, `peak_mu` (the maximum found by
//! golden-section search, not restricted to the grid).

use std::io::{self, Write};

use crate::cli::CurvesArgs;
use crate::report::{Header, fmt_number};
use lugre::{LugreParams, fill_curve, find_peak};
use serde::Serialize;

/// Schema version of the `curves` report.
pub const SCHEMA_VERSION: u32 = 1;

/// The `curves` report.
#[derive(Debug, Clone, Serialize)]
pub struct CurvesReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// Road parameter alpha.
    pub alpha: f64,
    /// Road speed (km/h).
    pub speed_kmh: f64,
    /// Friction model used.
    pub model: &'static str,
    /// Slip grid.
    pub lambda: Vec<f64>,
    /// mu at each slip.
    pub mu: Vec<f64>,
    /// Slip of the peak.
    pub peak_lambda: f64,
    /// mu at the peak.
    pub peak_mu: f64,
}

/// Compute the curve for validated arguments.
pub fn run(args: &CurvesArgs) -> anyhow::Result<CurvesReport> {
    let params = LugreParams::RIG;
    let v = args.speed_kmh * crate::KMH_TO_M_S;
    let n = args.points as usize;
    let lambda: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let mut mu = vec![0.0; n];
    fill_curve(&params, args.alpha, v, &lambda, &mut mu);
    let peak = find_peak(&params, args.alpha, v).ok_or_else(|| {
        anyhow::anyhow!(
            "the curve is not finite at alpha = {}",
            fmt_number(args.alpha)
        )
    })?;
    Ok(CurvesReport {
        header: Header::new("curves", SCHEMA_VERSION),
        alpha: args.alpha,
        speed_kmh: args.speed_kmh,
        model: "lugre-distributed-steady-state",
        lambda,
        mu,
        peak_lambda: peak.slip,
        peak_mu: peak.mu,
    })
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
