//! The closed-loop figures of `absrig run --json`.
//!
//! * `stop_distance_m`, `stop_time_s`: road-surface distance and time from brake onset to the
//!   stop condition (the cut-off speed, 10 km/h unless the scenario says otherwise).
//! * Brake onset is the start of the first tick with a brake request (time 0 for a run that
//!   brakes from its first tick); the ticks before it (free rolling) are in no figure.
//! * `slip_rmse`, `slip_within_002`: the true slip against the target from
//!   [`SETTLE_WINDOW_S`] after the latest engagement (onset, or a new request after the
//!   driver let go) to the stop, leaving out [`CHANGE_EXCLUSION_S`] after each road change
//!   and the ticks without a request; `slip_within_002` is the share of those ticks with
//!   `|slip - target| <= SLIP_BAND`. NaN (`null`) when no tick is in the window.
//! * `max_slip`; `wheel_lock_s`, the time with true slip above [`LOCK_SLIP`].
//! * `recovery_s`: after the last road change, [`recovery_time`] (`null` without a change).
//! * `alpha_settle_s`: [`abs_rt::AlphaSettle`] of the controller's `alpha_hat`, counted from
//!   the last road change where there is one.
//! * `mu_hat_abs_err_rms`: the controller's scheduling friction against the true
//!   `mu(lambda*, v, alpha)`, over every tick from onset; `steps` counts those ticks.
//! * `saturated_frac`: the share of braking controller steps with the torque command at a
//!   limit; `faults`: controller steps with a fault flag; `law_invalid_ticks`: controller
//!   steps whose law gave an invalid command (answered by the safe action).
//! * `longest_release_s`: the longest stretch with braking requested, the road faster than
//!   the stop speed and the brake's torque capacity below [`RELEASED_TORQUE_NM`]: the rig
//!   coasting under a brake request (at least [`COAST_S`]: it let go for good).
//! * `supervised`: `false` for a law declared an unsupervised baseline (`none`).

use abs_rt::AlphaSettle;
use abs_rt::controller::{ControllerParams, Phase};
use rig_sim::Scenario;

use super::{
    BandSample, CHANGE_EXCLUSION_S, LOCK_SLIP, SETTLE_WINDOW_S, SLIP_BAND, SlipWindow, StepTimes,
    recovery_time,
};
use crate::clock::RealtimeReport;
use crate::observer::Observer;
use crate::record::{Event, EventKind, TickRecord};
use crate::summary::RunSummary;

/// Brake torque capacity (the actuator's state, `Truth::brake_capacity_nm`) below which the
/// brake counts as released (N m), for `longest_release_s`.
pub const RELEASED_TORQUE_NM: f64 = 0.05;

/// A release at least this long while braking is requested counts as coasting (s): the
/// controller let go of the wheel for good (`longest_release_s`; the campaign's `coast_runs`,
/// the law conformance check).
pub const COAST_S: f64 = 1.0;

/// A release of `released_s` (s, a whole number of ticks) under the request counts as
/// coasting: at least [`COAST_S`] (up to the ticks' rounding).
pub fn coasts(released_s: f64) -> bool {
    released_s >= COAST_S - 1e-9
}

/// Brake onset: where the times and distances of the summary start.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Onset {
    /// The tick before the first one with a brake request (0 when braking from the start).
    tick_before: u64,
    /// Road distance at the end of that tick (m).
    distance_m: f64,
}

/// Accumulates the deterministic figures of a closed-loop run.
#[derive(Debug, Clone)]
pub struct RunMetrics {
    scenario: Scenario,
    controller: String,
    /// The law declared itself an unsupervised baseline.
    unsupervised: bool,
    target: f64,
    period_s: f64,
    onset: Option<Onset>,
    /// The tick before the latest rising edge of the brake request.
    engaged_tick_before: u64,
    prev_request: bool,
    prev_distance_m: f64,
    changes: Vec<f64>,
    in_band: Vec<BandSample>,
    window: SlipWindow,
    settle: AlphaSettle,
    max_slip: f64,
    lock_ticks: u64,
    mu_sq: f64,
    braking: u64,
    saturated: u64,
    faults: u64,
    law_invalid: u64,
    /// Ticks in a row (up to this one) with the rig coasting under a brake request.
    released_run: u64,
    longest_release: u64,
    last: Option<TickRecord>,
    warnings: Vec<String>,
    mismatches: Vec<crate::mismatch::Mismatch>,
}

impl RunMetrics {
    /// For a run of `params` on `scenario`.
    pub fn new(scenario: &Scenario, params: &ControllerParams) -> Self {
        Self {
            scenario: scenario.clone(),
            controller: params.kind.name().to_string(),
            unsupervised: false,
            target: params.target_slip,
            period_s: scenario.plant.period_s,
            onset: None,
            engaged_tick_before: 0,
            prev_request: false,
            prev_distance_m: 0.0,
            changes: Vec::new(),
            in_band: Vec::new(),
            window: SlipWindow::default(),
            settle: AlphaSettle::new(AlphaSettle::DEFAULT_TOLERANCE),
            max_slip: 0.0,
            lock_ticks: 0,
            mu_sq: 0.0,
            braking: 0,
            saturated: 0,
            faults: 0,
            law_invalid: 0,
            released_run: 0,
            longest_release: 0,
            last: None,
            warnings: Vec::new(),
            mismatches: crate::mismatch::mismatches(&scenario.plant, &params.estimator),
        }
    }

    /// The same, for the controller named `name` with `policy` (by default the built-in of
    /// `params.kind`).
    pub fn labelled(mut self, name: &str, policy: abs_rt::controller::LawPolicy) -> Self {
        name.clone_into(&mut self.controller);
        self.unsupervised = !policy.supervised;
        self
    }

    /// The same, with warnings found before the run (they come first in the summary's).
    pub fn with_warnings(mut self, warnings: Vec<String>) -> Self {
        self.warnings = warnings;
        self
    }

    /// The slip statistics' window so far.
    pub fn window(&self) -> &SlipWindow {
        &self.window
    }

    /// The summary, with the wall-clock figures measured beside the run.
    pub fn summary(&self, timing: StepTimes, realtime: Option<RealtimeReport>) -> RunSummary {
        let (Some(onset), Some(last)) = (self.onset, &self.last) else {
            return self.empty_summary(timing, realtime);
        };
        let (t, out) = (last.sample.truth, last.outputs);
        let steps = last.tick - onset.tick_before;
        RunSummary {
            scenario: self.scenario.name.clone(),
            controller: self.controller.clone(),
            seed: self.scenario.plant.noise.seed,
            period_s: self.period_s,
            stop_distance_m: t.road_distance_m - onset.distance_m,
            stop_time_s: steps as f64 * self.period_s,
            stop_reason: self
                .last
                .and_then(|r| r.sample.stop)
                .map_or("none", |reason| reason.name()),
            stop_speed_kmh: self.scenario.stop.speed_kmh,
            slip_target: self.target,
            slip_rmse: self.window.rmse(),
            slip_within_002: self.window.within_band(),
            slip_window_ticks: self.window.ticks(),
            max_slip: self.max_slip,
            wheel_lock_s: self.lock_ticks as f64 * self.period_s,
            recovery_s: (!self.changes.is_empty())
                .then(|| recovery_time(&self.in_band, self.period_s))
                .flatten(),
            alpha_true_final: t.road_alpha,
            alpha_hat_final: out.alpha_hat,
            alpha_settle_s: self.settle.settle_time_s(),
            mu_hat_abs_err_rms: (self.mu_sq / steps as f64).sqrt(),
            steps,
            step_ns_p50: timing.p50_ns,
            step_ns_p99: timing.p99_ns,
            step_ns_max: timing.max_ns,
            saturated_frac: if self.braking > 0 {
                self.saturated as f64 / self.braking as f64
            } else {
                0.0
            },
            faults: self.faults,
            law_invalid_ticks: self.law_invalid,
            longest_release_s: self.longest_release as f64 * self.period_s,
            supervised: !self.unsupervised,
            mismatches: self.mismatches.clone(),
            realtime,
            warnings: self
                .warnings
                .iter()
                .cloned()
                .chain(self.unreached_changes(&t))
                .chain(self.coasting())
                .collect(),
        }
    }

    fn empty_summary(&self, timing: StepTimes, realtime: Option<RealtimeReport>) -> RunSummary {
        RunSummary {
            scenario: self.scenario.name.clone(),
            controller: self.controller.clone(),
            seed: self.scenario.plant.noise.seed,
            period_s: self.period_s,
            stop_distance_m: 0.0,
            stop_time_s: 0.0,
            stop_reason: "none",
            stop_speed_kmh: self.scenario.stop.speed_kmh,
            slip_target: self.target,
            slip_rmse: f64::NAN,
            slip_within_002: f64::NAN,
            slip_window_ticks: 0,
            max_slip: 0.0,
            wheel_lock_s: 0.0,
            recovery_s: None,
            alpha_true_final: self.scenario.road.initial_alpha,
            alpha_hat_final: f64::NAN,
            alpha_settle_s: None,
            mu_hat_abs_err_rms: f64::NAN,
            steps: 0,
            step_ns_p50: timing.p50_ns,
            step_ns_p99: timing.p99_ns,
            step_ns_max: timing.max_ns,
            saturated_frac: 0.0,
            faults: 0,
            law_invalid_ticks: 0,
            longest_release_s: 0.0,
            supervised: !self.unsupervised,
            mismatches: self.mismatches.clone(),
            realtime,
            warnings: self.warnings.clone(),
        }
    }

    /// The brake released for good under the request ([`COAST_S`] or more): the law's
    /// choice, named.
    fn coasting(&self) -> Option<String> {
        let released_s = self.longest_release as f64 * self.period_s;
        coasts(released_s).then(|| {
            format!(
                "coasting: {} released the brake for {released_s:.3} s under the brake request \
                 while the road moved (longest_release_s; {COAST_S} s counts as coasting)",
                self.controller
            )
        })
    }

    /// The scenario's road changes that the run never reached (scheduled after its stop).
    fn unreached_changes(&self, last: &rig_sim::Truth) -> Vec<String> {
        let mut out = Vec::new();
        for (i, c) in self.scenario.road.changes.iter().enumerate() {
            if let Some(at) = c.at_time_s.filter(|at| *at >= last.time_s) {
                out.push(format!(
                    "road.changes[{i}].at_time_s = {}: after the stop at {:.3} s, the change never happened",
                    crate::fmt::number(at),
                    last.time_s
                ));
            }
            if let Some(at) = c.at_distance_m.filter(|at| *at >= last.road_distance_m) {
                out.push(format!(
                    "road.changes[{i}].at_distance_m = {}: beyond the stop at {:.3} m, the change never happened",
                    crate::fmt::number(at),
                    last.road_distance_m
                ));
            }
        }
        out
    }

    /// The slip statistics of a braking tick: the window from [`SETTLE_WINDOW_S`] after the
    /// latest engagement (the first onset, or a request after a release), leaving out
    /// [`CHANGE_EXCLUSION_S`] after each road change; released ticks are not in it.
    fn record_slip(&mut self, r: &TickRecord, since_onset_s: f64) {
        let t = &r.sample.truth;
        let time = t.time_s;
        let since_engaged_s = (r.tick - self.engaged_tick_before) as f64 * self.period_s;
        let excluded = self
            .changes
            .iter()
            .any(|c| time >= *c && time < c + CHANGE_EXCLUSION_S);
        if r.brake_request && since_engaged_s >= SETTLE_WINDOW_S && !excluded {
            self.window.record(t.slip - self.target);
        }
        let since_change = self.changes.last().map_or(since_onset_s, |c| time - c);
        self.settle
            .record(since_change, r.outputs.alpha_hat, t.road_alpha);
        if r.brake_request && !self.changes.is_empty() {
            self.in_band.push(BandSample {
                since_change_s: since_change,
                in_band: (t.slip - self.target).abs() <= SLIP_BAND,
            });
        }
    }

    fn record_controller(&mut self, r: &TickRecord) {
        if !r.stepped() {
            return;
        }
        let out = &r.outputs;
        self.braking += u64::from(matches!(out.phase, Phase::Braking | Phase::Fallback));
        self.saturated += u64::from(out.flags.saturated);
        self.faults += u64::from(out.flags.fault());
        self.law_invalid += u64::from(out.flags.law_invalid);
    }

    /// The rig coasting: braking requested, the road faster than the stop speed, and the
    /// brake's torque capacity below [`RELEASED_TORQUE_NM`] (a locked wheel held by the brake
    /// is not released).
    fn record_release(&mut self, r: &TickRecord) {
        let t = &r.sample.truth;
        let released = r.brake_request
            && t.road_speed_m_s > self.scenario.stop.speed_kmh / 3.6
            && t.brake_capacity_nm < RELEASED_TORQUE_NM;
        self.released_run = if released { self.released_run + 1 } else { 0 };
        self.longest_release = self.longest_release.max(self.released_run);
    }
}

impl Observer for RunMetrics {
    fn on_event(&mut self, event: &Event) {
        if let EventKind::RoadChange {
            boundary_time_s, ..
        } = event.kind
        {
            self.changes.push(boundary_time_s);
            self.settle = AlphaSettle::new(AlphaSettle::DEFAULT_TOLERANCE);
            self.in_band.clear();
        }
    }

    fn on_tick(&mut self, r: &TickRecord) {
        let t = &r.sample.truth;
        self.record_release(r);
        if r.brake_request && !self.prev_request {
            self.engaged_tick_before = r.tick - 1;
            self.onset.get_or_insert(Onset {
                tick_before: r.tick - 1,
                distance_m: self.prev_distance_m,
            });
        }
        self.prev_request = r.brake_request;
        self.prev_distance_m = t.road_distance_m;
        // everything before brake onset (free rolling) stays out of the figures
        let Some(onset) = self.onset else { return };
        self.record_slip(r, (r.tick - onset.tick_before) as f64 * self.period_s);
        self.max_slip = self.max_slip.max(t.slip);
        self.lock_ticks += u64::from(t.slip > LOCK_SLIP);
        self.mu_sq += (r.outputs.mu_hat - r.true_mu_sched).powi(2);
        self.record_controller(r);
        self.last = Some(*r);
    }
}
