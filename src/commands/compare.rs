//! `absrig compare`: every controller on every built-in scenario, with the ideal stop of
//! holding slip 0.2 exactly without actuator lag (`rig_sim::run_ideal_slip`) as reference.
//!
//! JSON (schema 1): `version`, `schema_version`, `command` = "compare", `scenarios`: a list
//! of `{scenario, ideal_stop_distance_m, runs}`, where `runs` holds one `absrig run --json`
//! summary per controller; and `checks`, the acceptance criteria evaluated on the
//! results (`name`, `pass`, `detail`).

use abs_rt::controller::{ControllerKind, ControllerParams};
use rig_sim::{BUILTIN_SCENARIOS, Scenario, run_ideal_slip};
use serde::Serialize;

use crate::commands::run::{RunReport, controller_params, run_closed_loop};
use crate::report::Header;

/// Schema version of the `compare` report.
pub const SCHEMA_VERSION: u32 = 1;

/// One scenario of the scorecard.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioScore {
    /// Scenario name.
    pub scenario: String,
    /// Stop distance of ideal slip control at lambda* (m).
    pub ideal_stop_distance_m: f64,
    /// One summary per controller.
    pub runs: Vec<RunReport>,
}

/// One acceptance check.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// Whether it holds.
    pub pass: bool,
    /// The numbers.
    pub detail: String,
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

/// Run the scorecard.
pub fn run() -> anyhow::Result<CompareReport> {
    let mut scenarios = Vec::new();
    for name in BUILTIN_SCENARIOS {
        let scenario =
            Scenario::builtin(name).ok_or_else(|| anyhow::anyhow!("missing built-in {name}"))?;
        let ideal = run_ideal_slip(&scenario, ControllerParams::DEFAULT.target_slip)
            .summary
            .stop_distance_m;
        let mut runs = Vec::new();
        for kind in ControllerKind::ALL {
            runs.push(
                run_closed_loop(&scenario, controller_params(kind, &scenario)?, false, false)?
                    .report,
            );
        }
        scenarios.push(ScenarioScore {
            scenario: name.to_string(),
            ideal_stop_distance_m: ideal,
            runs,
        });
    }
    let checks = checks(&scenarios);
    Ok(CompareReport {
        header: Header::new("compare", SCHEMA_VERSION),
        scenarios,
        checks,
    })
}

fn get(s: &ScenarioScore, kind: ControllerKind) -> &RunReport {
    s.runs
        .iter()
        .find(|r| r.controller == kind.name())
        .expect("every controller ran")
}

/// Above this fraction of saturated ticks `gs` cannot reach the target slip (dry), and the
/// slip-RMSE check says so in its detail.
const SATURATED_TARGET_OUT_OF_REACH: f64 = 0.9;

fn checks(scores: &[ScenarioScore]) -> Vec<Check> {
    let mut out = Vec::new();
    for s in scores {
        let gs = get(s, ControllerKind::GainScheduled);
        let best_other = ABS_CONTROLLERS[1..]
            .iter()
            .map(|k| get(s, *k).slip_rmse)
            .fold(f64::INFINITY, f64::min);
        out.push(Check {
            name: format!(
                "{}: gs has the smallest slip_rmse of the ABS controllers",
                s.scenario
            ),
            pass: gs.slip_rmse <= best_other,
            detail: if gs.saturated_frac > SATURATED_TARGET_OUT_OF_REACH {
                format!(
                    "gs {:.5}, best other {:.5}; the brake is saturated {:.0}% of the stop, so \
                     the target slip is out of reach and slip_rmse only ranks how late full \
                     duty came (README scorecard notes, tests/dry_saturation.rs)",
                    gs.slip_rmse,
                    best_other,
                    100.0 * gs.saturated_frac
                )
            } else {
                format!("gs {:.5}, best other {:.5}", gs.slip_rmse, best_other)
            },
        });
        let oracle = get(s, ControllerKind::Oracle);
        let rel = gs.stop_distance_m / oracle.stop_distance_m - 1.0;
        out.push(Check {
            name: format!("{}: gs stop distance within 1% of oracle", s.scenario),
            pass: rel.abs() <= 0.01,
            detail: format!(
                "gs {:.3} m, oracle {:.3} m ({:+.2}%)",
                gs.stop_distance_m,
                oracle.stop_distance_m,
                100.0 * rel
            ),
        });
        out.push(Check {
            name: format!("{}: no wheel lock with gs", s.scenario),
            pass: gs.wheel_lock_s == 0.0,
            detail: format!("wheel_lock_s {}", gs.wheel_lock_s),
        });
        match s.scenario.as_str() {
            "wet" | "frozen" => {
                let rel = gs.stop_distance_m / s.ideal_stop_distance_m - 1.0;
                out.push(Check {
                    name: format!("{}: gs within 4% of the ideal stop", s.scenario),
                    pass: rel <= 0.04,
                    detail: format!(
                        "gs {:.3} m, ideal {:.3} m ({:+.2}%)",
                        gs.stop_distance_m,
                        s.ideal_stop_distance_m,
                        100.0 * rel
                    ),
                });
                out.push(Check {
                    name: format!(
                        "{}: gs slip_rmse <= 0.003 and slip_within_002 >= 0.99",
                        s.scenario
                    ),
                    pass: gs.slip_rmse <= 0.003 && gs.slip_within_002 >= 0.99,
                    detail: format!("rmse {:.4}, within {:.4}", gs.slip_rmse, gs.slip_within_002),
                });
            }
            "dry" => {
                let none = get(s, ControllerKind::None);
                let rel = gs.stop_distance_m / none.stop_distance_m - 1.0;
                out.push(Check {
                    name: "dry: gs within 3% of full brake (none)".into(),
                    pass: rel <= 0.03,
                    detail: format!(
                        "gs {:.3} m, none {:.3} m ({:+.2}%)",
                        gs.stop_distance_m,
                        none.stop_distance_m,
                        100.0 * rel
                    ),
                });
            }
            _ => {
                let rec = gs.recovery_s.unwrap_or(f64::INFINITY);
                let settle = gs.alpha_settle_s.unwrap_or(f64::INFINITY);
                out.push(Check {
                    name: format!(
                        "{}: gs recovery_s <= 0.11 and alpha_settle_s <= 0.3 after the change",
                        s.scenario
                    ),
                    pass: rec <= 0.11 && settle <= 0.3,
                    detail: format!("recovery {rec:.3} s, alpha settle {settle:.3} s"),
                });
            }
        }
    }
    out
}

/// Print the scorecard as a Markdown table (the README's scorecard).
pub fn print_text(r: &CompareReport) {
    println!(
        "| scenario | controller | stop distance (m) | vs ideal | slip RMSE | within 0.02 | max slip | lock (s) | recovery (s) | alpha settle (s) | saturated |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for s in &r.scenarios {
        println!(
            "| {} | ideal (slip 0.2, no lag) | {:.3} | | | | | | | | |",
            s.scenario, s.ideal_stop_distance_m
        );
        for run in &s.runs {
            let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
            println!(
                "| {} | {} | {:.3} | {:+.1}% | {:.5} | {:.3} | {:.3} | {:.3} | {} | {} | {:.2} |",
                s.scenario,
                run.controller,
                run.stop_distance_m,
                100.0 * (run.stop_distance_m / s.ideal_stop_distance_m - 1.0),
                run.slip_rmse,
                run.slip_within_002,
                run.max_slip,
                run.wheel_lock_s,
                opt(run.recovery_s),
                opt(run.alpha_settle_s),
                run.saturated_frac
            );
        }
    }
    println!();
    for c in &r.checks {
        println!(
            "{} {} ({})",
            if c.pass { "PASS" } else { "FAIL" },
            c.name,
            c.detail
        );
    }
}
