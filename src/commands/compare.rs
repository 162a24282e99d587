//! `absrig compare`: every built-in controller on every built-in scenario (or on the
//! scenarios given): the scorecard of `studies::compare`, printed as a Markdown table and the
//! checks, or as one JSON object (its module docs list the keys).

use std::io::{self, Write};

use rig_loop::Contender;
use rig_sim::Scenario;

use crate::report::fmt_fixed;

pub use studies::compare::{
    Check, CompareReport, Ranked, SCHEMA_VERSION, ScenarioScore, Status, checks, percent,
};

/// The scorecard of the built-in scenarios.
pub fn run_builtin() -> anyhow::Result<CompareReport> {
    Ok(studies::compare::run_builtin()?)
}

/// The scorecard of `scenarios` (valid ones), the six built-ins on each.
pub fn run(scenarios: &[Scenario]) -> anyhow::Result<CompareReport> {
    Ok(studies::compare::run(scenarios, &Contender::builtins())?)
}

/// Print the scorecard as a Markdown table (the README's scorecard), then the checks.
pub fn print_text(out: &mut impl Write, r: &CompareReport) -> io::Result<()> {
    writeln!(
        out,
        "| scenario | controller | stop distance (m) | vs ideal | slip RMSE | within 0.02 | max slip | lock (s) | recovery (s) | alpha settle (s) | saturated |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    for s in &r.scenarios {
        writeln!(
            out,
            "| {} | ideal (slip 0.2, no lag) | {:.3} | | | | | | | | |",
            s.scenario, s.ideal_stop_distance_m
        )?;
        for run in s.runs.iter().map(|r| &r.summary) {
            let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
            writeln!(
                out,
                "| {} | {} | {:.3} | {:+.1}% | {} | {} | {:.3} | {:.3} | {} | {} | {:.2} |",
                s.scenario,
                run.controller,
                run.stop_distance_m,
                percent(run.stop_distance_m, s.ideal_stop_distance_m),
                fmt_fixed(run.slip_rmse, 5),
                fmt_fixed(run.slip_within_002, 3),
                run.max_slip,
                run.wheel_lock_s,
                opt(run.recovery_s),
                opt(run.alpha_settle_s),
                run.saturated_frac
            )?;
        }
    }
    writeln!(out)?;
    for c in &r.checks {
        let word = match c.status {
            Status::Pass => "PASS",
            Status::Fail => "FAIL",
            Status::NotRanked => "NOT RANKED",
        };
        writeln!(out, "{word} {} ({})", c.name, c.detail)?;
    }
    Ok(())
}
