//! The scorecard: every contender on every scenario, with the ideal stop of holding slip
//! 0.2 exactly without actuator lag (`rig_loop::run_ideal_slip`) as reference, the
//! acceptance criteria of the paper's controller evaluated on the results, and a ranking of
//! the contenders by slip RMSE.
//!
//! Which criteria apply is decided from the plant, never from a scenario's name
//! ([`rig_loop::reachability`]): where the brake cannot reach the target slip, slip RMSE does
//! not rank controllers (it only measures how late full duty came, `tests/dry_saturation.rs`)
//! and the criterion is the stop distance against full braking; where it can, `gs` must have
//! the smallest slip RMSE of the ABS built-ins (`lqr-fixed`, `pi`, `bang-bang`), and stops
//! without road changes are judged against the ideal stop, stops with road changes by their
//! recovery. The checks are about the built-in `gs` and compare it with built-ins only; a
//! check whose built-ins are not all among the contenders is left out.
//!
//! ## The ranking
//!
//! On a scenario where the scorecard ranks, every ranked contender gets a `rank`, 1 for the
//! smallest slip RMSE (equal figures share a rank, the next rank counting them all; a run
//! without a finite slip RMSE ranks after every run with one). Ranked are the contenders
//! that could run on a rig as they are: supervised ([`LawPolicy::supervised`]) and on the
//! estimated friction ([`MuSource::Estimated`]); so not `oracle` (the true friction), not
//! `none` (the unsupervised no-ABS baseline), and not a user law that declares either. The
//! scorecard ranks where the target slip is reachable and the slip window is not empty (some
//! ranked contender's stop lasts into it); elsewhere every `rank` is `null`.
//!
//! JSON (schema 1): `version`, `schema_version`, `schema_minor`, `command` = "compare",
//! `scenarios`: a list of `{scenario, ideal_stop_distance_m, reachability, runs, ranking}`,
//! where `reachability` is the verdict on the target slip (`reachable`, the range of
//! equilibrium torques, the brake's maximum), `runs` holds one `absrig run --json` summary
//! per contender, and `ranking` one `{controller, rank}` per contender in the same order
//! (`rank` null where not ranked); and `checks`, the criteria (`name`, `status` = "pass" |
//! "fail" | "not-ranked", `pass` (false only for "fail"), `detail`).

use std::collections::HashSet;

use abs_rt::controller::{
    Controller, ControllerKind, ControllerParams, LawPolicy, MuSource, SlipLaw,
};
use rig_loop::reachability::{Reachability, target_slip_reachability};
use rig_loop::{Contender, RunSummary, SetupError, run_ideal_slip};
use rig_sim::{BUILTIN_SCENARIOS, Scenario};
use serde::Serialize;

use crate::report::{Header, fmt_fixed, fmt_number};
use crate::run::RunReport;

/// Schema version of the `compare` report.
pub const SCHEMA_VERSION: u32 = 1;

/// Why a scorecard cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// A run cannot be set up (the scenario, the controller's configuration, the budget).
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// Two contenders have the same name.
    #[error("controllers: {0:?} is given twice (each controller needs a name of its own)")]
    DuplicateName(String),
    /// No contender.
    #[error("controllers: none given (give at least one)")]
    NoContender,
}

/// One scenario of the scorecard.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioScore {
    /// Scenario name.
    pub scenario: String,
    /// Stop distance of ideal slip control at lambda* (m).
    pub ideal_stop_distance_m: f64,
    /// Whether the plant's brake can hold the target slip over the stop.
    pub reachability: Reachability,
    /// One summary per contender.
    pub runs: Vec<RunReport>,
    /// One entry per contender, in the order of `runs`.
    pub ranking: Vec<Ranked>,
}

/// A contender's place on one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ranked {
    /// The contender's name.
    pub controller: String,
    /// 1 for the smallest slip RMSE; `None` where the scorecard does not rank, or for a
    /// contender it does not rank (module docs).
    pub rank: Option<u32>,
    /// The built-in it is, if it is one (the checks look the built-ins up by it).
    #[serde(skip)]
    pub builtin: Option<ControllerKind>,
    /// What its law declared.
    #[serde(skip)]
    pub policy: LawPolicy,
}

impl ScenarioScore {
    /// The summary of the built-in `kind`, if it is among the contenders.
    pub fn builtin(&self, kind: ControllerKind) -> Option<&RunSummary> {
        self.ranking
            .iter()
            .zip(&self.runs)
            .find(|(r, _)| r.builtin == Some(kind))
            .map(|(_, run)| &run.summary)
    }

    /// The rank of the contender named `name` (`None` if not ranked or not there).
    pub fn rank_of(&self, name: &str) -> Option<u32> {
        self.ranking
            .iter()
            .find(|r| r.controller == name)
            .and_then(|r| r.rank)
    }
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

/// ABS controllers compared on slip RMSE by the checks (not `oracle`, not `none`).
const ABS_CONTROLLERS: [ControllerKind; 4] = [
    ControllerKind::GainScheduled,
    ControllerKind::LqrFixed,
    ControllerKind::Pi,
    ControllerKind::BangBang,
];

/// The five built-in scenarios.
pub fn builtin_scenarios() -> Vec<Scenario> {
    BUILTIN_SCENARIOS
        .iter()
        .filter_map(|name| Scenario::builtin(name))
        .collect()
}

/// The scorecard of the six built-ins on the built-in scenarios (`absrig compare`).
pub fn run_builtin() -> Result<CompareReport, CompareError> {
    run(&builtin_scenarios(), &Contender::builtins())
}

/// What a contender's law declares about itself.
fn policy(contender: &Contender) -> Result<LawPolicy, SetupError> {
    Ok(match contender {
        Contender::Builtin(kind) => Controller::new(ControllerParams {
            kind: *kind,
            ..ControllerParams::DEFAULT
        })?
        .policy(),
        Contender::Law(factory) => factory.make().policy(),
    })
}

/// The scorecard of `contenders` on `scenarios` (valid ones): each contender runs each
/// scenario as `absrig run` runs it ([`Contender::run`]), its summary labelled with its name.
pub fn run(
    scenarios: &[Scenario],
    contenders: &[Contender],
) -> Result<CompareReport, CompareError> {
    if contenders.is_empty() {
        return Err(CompareError::NoContender);
    }
    let mut names = HashSet::new();
    for c in contenders {
        if !names.insert(c.name()) {
            return Err(CompareError::DuplicateName(c.name().to_string()));
        }
    }
    let policies = contenders
        .iter()
        .map(policy)
        .collect::<Result<Vec<_>, _>>()?;
    let target = ControllerParams::DEFAULT.target_slip;
    let mut scores = Vec::new();
    for scenario in scenarios {
        let ideal = run_ideal_slip(scenario, target).summary.stop_distance_m;
        let mut runs = Vec::new();
        for contender in contenders {
            let mut summary = contender.run(scenario, &mut ())?;
            summary.controller = contender.name().to_string();
            runs.push(RunReport::new(summary));
        }
        let reachability = target_slip_reachability(scenario, target);
        let ranking = rank(&runs, contenders, &policies, reachability.reachable);
        scores.push(ScenarioScore {
            scenario: scenario.name.clone(),
            ideal_stop_distance_m: ideal,
            reachability,
            runs,
            ranking,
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

/// A law the scorecard ranks: one that could run on a rig as it is (module docs).
pub fn ranks(policy: &LawPolicy) -> bool {
    policy.supervised && policy.mu_source == MuSource::Estimated
}

/// The ranking of one scenario's runs (module docs).
fn rank(
    runs: &[RunReport],
    contenders: &[Contender],
    policies: &[LawPolicy],
    reachable: bool,
) -> Vec<Ranked> {
    let ranked: Vec<bool> = policies.iter().map(ranks).collect();
    let window = runs
        .iter()
        .zip(&ranked)
        .any(|(r, &ranked)| ranked && r.summary.slip_window_ticks > 0);
    let here = reachable && window;
    // a run without a finite slip RMSE after every run with one
    let key = |r: &RunReport| {
        let x = r.summary.slip_rmse;
        if x.is_finite() { x } else { f64::INFINITY }
    };
    runs.iter()
        .zip(contenders)
        .zip(policies)
        .zip(&ranked)
        .map(|(((run, contender), policy), &is_ranked)| Ranked {
            controller: contender.name().to_string(),
            rank: (here && is_ranked).then(|| {
                let better = runs
                    .iter()
                    .zip(&ranked)
                    .filter(|(other, r)| **r && key(other) < key(run))
                    .count();
                u32::try_from(better + 1).unwrap_or(u32::MAX)
            }),
            builtin: contender.kind(),
            policy: *policy,
        })
        .collect()
}

/// `100 (a / b - 1)`: `a` against `b`, in percent.
pub fn percent(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

/// The criteria of one scenario: the ranking of `gs` (or why there is none), against
/// `oracle`, no lock, and the stop (against the ideal, or full braking where the target is
/// out of reach) or the recovery after road changes. Each needs `gs`; the ranking also needs
/// the other ABS built-ins (and `none` where the target is unreachable), the comparison with
/// `oracle` needs `oracle`: a check whose built-ins are not among the contenders is left out.
pub fn checks(s: &ScenarioScore, road_changes: bool) -> Vec<Check> {
    let name = &s.scenario;
    let Some(gs) = s.builtin(ControllerKind::GainScheduled) else {
        return Vec::new();
    };
    let mut out: Vec<Check> = ranking(s, gs).into_iter().collect();
    if let Some(oracle) = s.builtin(ControllerKind::Oracle) {
        let rel = percent(gs.stop_distance_m, oracle.stop_distance_m);
        out.push(Check::holds(
            format!("{name}: gs stop distance within 1% of oracle"),
            rel.abs() <= 1.0,
            format!(
                "gs {:.3} m, oracle {:.3} m ({rel:+.2}%)",
                gs.stop_distance_m, oracle.stop_distance_m
            ),
        ));
    }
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

/// `gs` has the smallest slip RMSE of the ABS built-ins; where the target slip is out of
/// reach, not ranked, and the stop against full braking (`none`) within 3% instead. `None`
/// without the built-ins it compares.
fn ranking(s: &ScenarioScore, gs: &RunSummary) -> Option<Check> {
    let name = &s.scenario;
    let others = ABS_CONTROLLERS[1..]
        .iter()
        .map(|k| s.builtin(*k).map(|r| r.slip_rmse))
        .collect::<Option<Vec<f64>>>()?;
    let best_other = others.into_iter().fold(f64::INFINITY, f64::min);
    let r = &s.reachability;
    if gs.slip_window_ticks == 0 {
        return Some(Check::new(
            format!("{name}: the stop ends before the slip window begins"),
            Status::NotRanked,
            format!(
                "slip_rmse counts from {} s after onset; gs stops after {} s",
                rig_loop::metrics::SETTLE_WINDOW_S,
                fmt_number(gs.stop_time_s)
            ),
        ));
    }
    if r.reachable {
        return Some(Check::holds(
            format!("{name}: gs has the smallest slip_rmse of the ABS controllers"),
            gs.slip_rmse <= best_other,
            format!(
                "gs {}, best other {}",
                fmt_fixed(gs.slip_rmse, 5),
                fmt_fixed(best_other, 5)
            ),
        ));
    }
    let none = s.builtin(ControllerKind::None)?;
    let rel = percent(gs.stop_distance_m, none.stop_distance_m);
    let status = if rel <= 3.0 {
        Status::NotRanked
    } else {
        Status::Fail
    };
    Some(Check::new(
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
    ))
}
