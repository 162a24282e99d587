//! `absrig compare`: every controller on every built-in scenario (or on the scenarios given),
//! with the ideal stop of holding slip 0.2 exactly without actuator lag
//! (`rig_loop::run_ideal_slip`) as reference, and the acceptance criteria evaluated on the
//! results.
//!
//! Which criteria apply is decided from the plant, never from a scenario's name
//! ([`rig_loop::reachability`]): where the brake cannot reach the target slip, slip RMSE does
//! not rank controllers (it only measures how late full duty came, `tests/dry_saturation.rs`)
//! and the criterion is the stop distance against full braking; where it can, `gs` must have
//! the smallest slip RMSE of the ABS controllers, and stops without road changes are judged
//! against the ideal stop, stops with road changes by their recovery.
//!
//! JSON (schema 1): `version`, `schema_version`, `command` = "compare", `scenarios`: a list
//! of `{scenario, ideal_stop_distance_m, reachability, runs}`, where `reachability` is the
//! verdict on the target slip (`reachable`, the range of equilibrium torques, the brake's
//! maximum) and `runs` holds one `absrig run --json` summary per controller; and `checks`,
//! the criteria (`name`, `status` = "pass" | "fail" | "not-ranked", `pass` (false only for
//! "fail"), `detail`).

use std::io::{self, Write};

use abs_rt::controller::{ControllerKind, ControllerParams};
use anyhow::Context;
use rig_loop::reachability::{Reachability, target_slip_reachability};
use rig_loop::{ClosedLoop, RunOptions, run_ideal_slip};
use rig_sim::{BUILTIN_SCENARIOS, Scenario};
use serde::Serialize;

use crate::commands::run::RunReport;
use crate::report::{Header, fmt_fixed, fmt_number};

/// Schema version of the `compare` report.
pub const SCHEMA_VERSION: u32 = 1;

/// One scenario of the scorecard.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioScore {
    /// Scenario name.
    pub scenario: String,
    /// Stop distance of ideal slip control at lambda* (m).
    pub ideal_stop_distance_m: f64,
    /// Whether the plant's brake can hold the target slip over the stop.
    pub reachability: Reachability,
    /// One summary per controller.
    pub runs: Vec<RunReport>,
}

/// The outcome of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// The criterion holds.
    Pass,
    /// It does not.
    Fail,
    /// The criterion does not apply here (slip RMSE where the target slip is unreachable).
    NotRanked,
}

/// One acceptance check.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// Its outcome.
    pub status: Status,
    /// `false` only for a failed check.
    pub pass: bool,
    /// The numbers.
    pub detail: String,
}

impl Check {
    fn new(name: String, status: Status, detail: String) -> Self {
        Self {
            name,
            pass: status != Status::Fail,
            status,
            detail,
        }
    }

    fn holds(name: String, holds: bool, detail: String) -> Self {
        let status = if holds { Status::Pass } else { Status::Fail };
        Self::new(name, status, detail)
    }
}

/// The scorecard.
#[derive(Debug, Clone, Serialize)]
pub struct CompareReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// Per scenario.
    pub scenarios: Vec<ScenarioScore>,
    /// Acceptance criteria.
    pub checks: Vec<Check>,
}

/// ABS controllers compared on slip RMSE (not `oracle`, not `none`).
const ABS_CONTROLLERS: [ControllerKind; 4] = [
    ControllerKind::GainScheduled,
    ControllerKind::LqrFixed,
    ControllerKind::Pi,
    ControllerKind::BangBang,
];

/// The scorecard of the built-in scenarios.
pub fn run_builtin() -> anyhow::Result<CompareReport> {
    let scenarios = BUILTIN_SCENARIOS
        .iter()
        .map(|name| Scenario::builtin(name).context("a built-in scenario"))
        .collect::<anyhow::Result<Vec<_>>>()?;
    run(&scenarios)
}

/// The scorecard of `scenarios` (valid ones).
pub fn run(scenarios: &[Scenario]) -> anyhow::Result<CompareReport> {
    let target = ControllerParams::DEFAULT.target_slip;
    let mut scores = Vec::new();
    for scenario in scenarios {
        let ideal = run_ideal_slip(scenario, target).summary.stop_distance_m;
        let mut runs = Vec::new();
        for kind in ControllerKind::ALL {
            let options = RunOptions::new(scenario.clone())?.kind(kind)?;
            let summary = ClosedLoop::new(options)?.run(&mut ());
            runs.push(RunReport::new(summary));
        }
        scores.push(ScenarioScore {
            scenario: scenario.name.clone(),
            ideal_stop_distance_m: ideal,
            reachability: target_slip_reachability(scenario, target),
            runs,
        });
    }
    let checks = scores
        .iter()
        .zip(scenarios)
        .flat_map(|(score, scenario)| checks(score, !scenario.road.changes.is_empty()))
        .collect();
    Ok(CompareReport {
        header: Header::new("compare", SCHEMA_VERSION),
        scenarios: scores,
        checks,
    })
}

fn get(s: &ScenarioScore, kind: ControllerKind) -> &rig_loop::RunSummary {
    s.runs
        .iter()
        .map(|r| &r.summary)
        .find(|r| r.controller == kind.name())
        .expect("every controller ran")
}

fn percent(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

/// The criteria of one scenario: the ranking (or why there is none), against `oracle`, no
/// lock, and the stop (against the ideal, or full braking where the target is out of reach)
/// or the recovery after road changes.
pub fn checks(s: &ScenarioScore, road_changes: bool) -> Vec<Check> {
    let name = &s.scenario;
    let gs = get(s, ControllerKind::GainScheduled);
    let mut out = vec![ranking(s)];
    let oracle = get(s, ControllerKind::Oracle);
    let rel = percent(gs.stop_distance_m, oracle.stop_distance_m);
    out.push(Check::holds(
        format!("{name}: gs stop distance within 1% of oracle"),
        rel.abs() <= 1.0,
        format!(
            "gs {:.3} m, oracle {:.3} m ({rel:+.2}%)",
            gs.stop_distance_m, oracle.stop_distance_m
        ),
    ));
    out.push(Check::holds(
        format!("{name}: no wheel lock with gs"),
        gs.wheel_lock_s == 0.0,
        format!("wheel_lock_s {}", fmt_number(gs.wheel_lock_s)),
    ));
    if road_changes {
        let rec = gs.recovery_s.unwrap_or(f64::INFINITY);
        let settle = gs.alpha_settle_s.unwrap_or(f64::INFINITY);
        out.push(Check::holds(
            format!("{name}: gs recovery_s <= 0.11 and alpha_settle_s <= 0.3 after the change"),
            rec <= 0.11 && settle <= 0.3,
            format!("recovery {rec:.3} s, alpha settle {settle:.3} s"),
        ));
    } else if s.reachability.reachable {
        let rel = percent(gs.stop_distance_m, s.ideal_stop_distance_m);
        out.push(Check::holds(
            format!("{name}: gs within 4% of the ideal stop"),
            rel <= 4.0,
            format!(
                "gs {:.3} m, ideal {:.3} m ({rel:+.2}%)",
                gs.stop_distance_m, s.ideal_stop_distance_m
            ),
        ));
        out.push(Check::holds(
            format!("{name}: gs slip_rmse <= 0.003 and slip_within_002 >= 0.99"),
            gs.slip_rmse <= 0.003 && gs.slip_within_002 >= 0.99,
            format!(
                "rmse {}, within {}",
                fmt_fixed(gs.slip_rmse, 4),
                fmt_fixed(gs.slip_within_002, 4)
            ),
        ));
    }
    out
}

/// `gs` has the smallest slip RMSE of the ABS controllers; where the target slip is out of
/// reach, not ranked, and the stop against full braking (`none`) within 3% instead.
fn ranking(s: &ScenarioScore) -> Check {
    let name = &s.scenario;
    let gs = get(s, ControllerKind::GainScheduled);
    let best_other = ABS_CONTROLLERS[1..]
        .iter()
        .map(|k| get(s, *k).slip_rmse)
        .fold(f64::INFINITY, f64::min);
    let r = &s.reachability;
    if gs.slip_window_ticks == 0 {
        return Check::new(
            format!("{name}: the stop ends before the slip window begins"),
            Status::NotRanked,
            format!(
                "slip_rmse counts from {} s after onset; gs stops after {} s",
                rig_loop::metrics::SETTLE_WINDOW_S,
                crate::report::fmt_number(gs.stop_time_s)
            ),
        );
    }
    if r.reachable {
        return Check::holds(
            format!("{name}: gs has the smallest slip_rmse of the ABS controllers"),
            gs.slip_rmse <= best_other,
            format!(
                "gs {}, best other {}",
                fmt_fixed(gs.slip_rmse, 5),
                fmt_fixed(best_other, 5)
            ),
        );
    }
    let none = get(s, ControllerKind::None);
    let rel = percent(gs.stop_distance_m, none.stop_distance_m);
    let status = if rel <= 3.0 {
        Status::NotRanked
    } else {
        Status::Fail
    };
    Check::new(
        format!(
            "{name}: target slip unreachable; criterion instead: gs stop within 3% of full brake (none)"
        ),
        status,
        format!(
            "holding slip {} takes {:.2} to {:.2} N m of brake torque over the stop (Eq. 15), the \
             brake gives at most {:.2} N m, so every controller brakes at full duty and slip_rmse \
             only ranks how late full duty came (tests/dry_saturation.rs; gs {}, best other \
             {}); stop: gs {:.3} m, none {:.3} m ({rel:+.2}%)",
            fmt_number(r.target_slip),
            r.min_equilibrium_torque_nm,
            r.max_equilibrium_torque_nm,
            r.brake_max_torque_nm,
            fmt_fixed(gs.slip_rmse, 5),
            fmt_fixed(best_other, 5),
            gs.stop_distance_m,
            none.stop_distance_m
        ),
    )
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
