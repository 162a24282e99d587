//! One row per run: the draw, then every controller's figures on it, the bound, and the
//! ratios. Rows hold no wall-clock figure, so they are the same on every machine, with any
//! number of threads, and when a run is replayed alone.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};

use rig_loop::reachability::target_slip_reachability;
use rig_loop::{ClosedLoop, Contender, Observer, RunOptions, RunSummary, TickRecord};
use rig_sim::Scenario;
use serde::{Deserialize, Serialize};

use crate::bound::{LOCK_MARGIN_S, release_at_changes};
use crate::draw::DrawValue;
use crate::spec::Spec;

/// Brake torque capacity below which the brake counts as released, and the release that
/// counts as coasting: the run summary's definitions (`RunSummary::longest_release_s`).
pub use rig_loop::metrics::{COAST_S, RELEASED_TORQUE_NM};

/// How a controller's run on a draw went.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// It ran to a stop condition.
    Ok,
    /// It panicked (caught: `catch_unwind`); `error` has the message.
    Panic,
    /// It could not be set up (`rig_loop::SetupError`); `error` has the message.
    Error,
}

/// One controller's run on a draw. Figures that are not finite are `None` (`null`), and
/// named in `non_finite` unless they are one of the documented `null`s of `absrig run`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Controller name.
    pub controller: String,
    /// How the run went.
    pub status: Status,
    /// The panic's or the setup error's message.
    pub error: Option<String>,
    /// `below-stop-speed`, `locked`, `time-limit`.
    pub stop_reason: Option<String>,
    /// Brake onset to the stop (m).
    pub stop_distance_m: Option<f64>,
    /// Brake onset to the stop (s).
    pub stop_time_s: Option<f64>,
    /// RMS slip error over the window (`null` when the window is empty).
    pub slip_rmse: Option<f64>,
    /// Largest true slip.
    pub max_slip: Option<f64>,
    /// Time with true slip above 0.9 (s).
    pub wheel_lock_s: Option<f64>,
    /// After the last road change, back in the band for 50 ms (s); `null` without a change
    /// or without a recovery.
    pub recovery_s: Option<f64>,
    /// Estimated alpha at the stop.
    pub alpha_hat_final: Option<f64>,
    /// RMS error of the scheduling friction.
    pub mu_hat_abs_err_rms: Option<f64>,
    /// Controller steps with a fault flag.
    pub faults: u64,
    /// Controller steps with the estimator degraded (`Flags::estimator_degraded`).
    pub degraded_ticks: u64,
    /// The longest stretch (s) during which braking was requested, the road was faster than
    /// the stop speed and the brake's torque capacity was below [`RELEASED_TORQUE_NM`]: the
    /// rig coasting (a locked wheel held by the brake is not released). A run with `longest_release_s >= COAST_S` counts in `coast_runs`.
    pub longest_release_s: Option<f64>,
    /// The figures that are not finite although they should be
    /// (`RunSummary::non_finite_figures`).
    pub non_finite: Vec<String>,
    /// `stop_distance_m / oracle's - 1` (fraction).
    pub stop_vs_oracle: Option<f64>,
    /// `stop_distance_m / none's - 1` (fraction; `none` brakes at full duty).
    pub stop_vs_none: Option<f64>,
    /// `wheel_lock_s` above the bound's plus [`LOCK_MARGIN_S`].
    pub lock_beyond_bound: Option<bool>,
}

/// The bound's run on a draw (`crate::bound`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundResult {
    /// How the run went (the bound is `oracle` itself on a draw without road changes).
    pub status: Status,
    /// Its time with true slip above 0.9 (s).
    pub wheel_lock_s: Option<f64>,
    /// Its largest true slip.
    pub max_slip: Option<f64>,
    /// How long the brake was released at the changes (s).
    pub released_s: Option<f64>,
}

/// One run of the campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Run index.
    pub run: u64,
    /// The campaign's seed.
    pub seed: u64,
    /// The spec's name.
    pub spec: String,
    /// The brake can hold the target slip over the stop (`rig_loop::reachability`, from the
    /// plant); `null` for an invalid draw.
    pub reachable: Option<bool>,
    /// Road changes in the draw.
    pub road_changes: u64,
    /// The drawn values by key.
    pub draw: BTreeMap<String, DrawValue>,
    /// The draw's scenario file (`absrig run --scenario FILE` runs it).
    pub scenario_toml: String,
    /// Why the draw is not a valid scenario (then nothing ran).
    pub invalid_draw: Option<String>,
    /// The bound.
    pub bound: Option<BoundResult>,
    /// Each controller's run: the compared ones in the spec's order, then `oracle` and
    /// `none`.
    pub results: Vec<RunResult>,
}

impl Row {
    /// The run of controller `name`.
    pub fn result(&self, name: &str) -> Option<&RunResult> {
        self.results.iter().find(|r| r.controller == name)
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Counts what the summary does not: degraded estimator ticks.
#[derive(Debug, Clone, Default)]
struct Watch {
    degraded: u64,
}

impl Observer for Watch {
    fn on_tick(&mut self, r: &TickRecord) {
        if r.stepped() && r.outputs.flags.estimator_degraded {
            self.degraded += 1;
        }
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

fn failed(name: &str, status: Status, error: String) -> RunResult {
    RunResult {
        controller: name.to_string(),
        status,
        error: Some(error),
        stop_reason: None,
        stop_distance_m: None,
        stop_time_s: None,
        slip_rmse: None,
        max_slip: None,
        wheel_lock_s: None,
        recovery_s: None,
        alpha_hat_final: None,
        mu_hat_abs_err_rms: None,
        faults: 0,
        degraded_ticks: 0,
        longest_release_s: None,
        non_finite: Vec::new(),
        stop_vs_oracle: None,
        stop_vs_none: None,
        lock_beyond_bound: None,
    }
}

fn result_of(summary: &RunSummary, watch: &Watch) -> RunResult {
    RunResult {
        controller: summary.controller.to_string(),
        status: Status::Ok,
        error: None,
        stop_reason: Some(summary.stop_reason.to_string()),
        stop_distance_m: finite(summary.stop_distance_m),
        stop_time_s: finite(summary.stop_time_s),
        slip_rmse: finite(summary.slip_rmse),
        max_slip: finite(summary.max_slip),
        wheel_lock_s: finite(summary.wheel_lock_s),
        recovery_s: summary.recovery_s.and_then(finite),
        alpha_hat_final: finite(summary.alpha_hat_final),
        mu_hat_abs_err_rms: finite(summary.mu_hat_abs_err_rms),
        faults: summary.faults,
        degraded_ticks: watch.degraded,
        longest_release_s: finite(summary.longest_release_s),
        non_finite: summary
            .non_finite_figures()
            .into_iter()
            .map(String::from)
            .collect(),
        stop_vs_oracle: None,
        stop_vs_none: None,
        lock_beyond_bound: None,
    }
}

/// One contender on `scenario`, under `catch_unwind`.
fn run_controller(scenario: &Scenario, contender: &Contender) -> RunResult {
    let name = contender.name();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let options = contender.options(scenario).map_err(|e| e.to_string())?;
        let mut watch = Watch::default();
        let summary = contender
            .run_with(options, rig_loop::Direct, &mut watch)
            .map_err(|e| e.to_string())?;
        Ok::<_, String>(result_of(&summary, &watch))
    }));
    match outcome {
        Ok(Ok(result)) => result,
        Ok(Err(message)) => failed(name, Status::Error, message),
        Err(payload) => failed(name, Status::Panic, panic_message(payload.as_ref())),
    }
}

/// The bound's run (`crate::bound`) on a draw with road changes, under `catch_unwind`.
fn run_bound(scenario: &Scenario) -> BoundResult {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let options = RunOptions::from_scenario(scenario.clone(), Some("oracle"))
            .map_err(|e| e.to_string())?;
        let target = options.controller.target_slip;
        let (link, mut watch) = release_at_changes(target);
        let summary = ClosedLoop::new(options)
            .map_err(|e| e.to_string())?
            .with_link(link)
            .run(&mut watch);
        Ok::<_, String>(BoundResult {
            status: Status::Ok,
            wheel_lock_s: finite(summary.wheel_lock_s),
            max_slip: finite(summary.max_slip),
            released_s: Some(watch.total_released_ticks() as f64 * scenario.plant.period_s),
        })
    }));
    let status = match outcome {
        Ok(Ok(result)) => return result,
        Ok(Err(_)) => Status::Error,
        Err(_) => Status::Panic,
    };
    BoundResult {
        status,
        wheel_lock_s: None,
        max_slip: None,
        released_s: None,
    }
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => finite(a / b - 1.0),
        _ => None,
    }
}

/// Run `index` of the campaign of `spec` with seed `seed`: the draw, each controller, the
/// bound.
pub fn run_draw(spec: &Spec, seed: u64, index: u64) -> Row {
    run_draw_with(spec, seed, index, &[])
}

/// [`run_draw`] with `extra` compared too: after the spec's controllers, before `oracle` and
/// `none` ([`Spec::contenders`]; a user law is made fresh for each run and its row named by
/// its factory).
pub fn run_draw_with(spec: &Spec, seed: u64, index: u64, extra: &[Contender]) -> Row {
    let draw = spec.draw(seed, index);
    let mut row = Row {
        run: index,
        seed,
        spec: spec.name.clone(),
        reachable: None,
        road_changes: 0,
        draw: draw.values,
        scenario_toml: draw.toml,
        invalid_draw: None,
        bound: None,
        results: Vec::new(),
    };
    let scenario = match draw.scenario {
        Ok(s) => s,
        Err(e) => {
            row.invalid_draw = Some(e);
            return row;
        }
    };
    let target = abs_rt::controller::ControllerParams::DEFAULT.target_slip;
    row.reachable = Some(target_slip_reachability(&scenario, target).reachable);
    row.road_changes = scenario.road.changes.len() as u64;
    row.results = spec
        .contenders(extra)
        .iter()
        .map(|c| run_controller(&scenario, c))
        .collect();
    let oracle = row.result("oracle").cloned();
    let bound = if scenario.road.changes.is_empty() {
        let o = oracle.as_ref();
        BoundResult {
            status: o.map_or(Status::Error, |o| o.status),
            wheel_lock_s: o.and_then(|o| o.wheel_lock_s),
            max_slip: o.and_then(|o| o.max_slip),
            released_s: Some(0.0),
        }
    } else {
        run_bound(&scenario)
    };
    let oracle_d = oracle.and_then(|o| o.stop_distance_m);
    let none_d = row.result("none").and_then(|o| o.stop_distance_m);
    for r in &mut row.results {
        r.stop_vs_oracle = ratio(r.stop_distance_m, oracle_d);
        r.stop_vs_none = ratio(r.stop_distance_m, none_d);
        r.lock_beyond_bound = match (r.wheel_lock_s, bound.wheel_lock_s) {
            (Some(lock), Some(b)) => Some(lock > b + LOCK_MARGIN_S + 1e-9),
            _ => None,
        };
    }
    row.bound = Some(bound);
    row
}
