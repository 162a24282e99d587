//! The plant's reference runs: braking at a constant duty, the ideal slip-control stop, the
//! lock threshold. They go through [`OpenLoop`] like every other loop.

use serde::Serialize;

use rig_sim::{Command, Drive, Sample, Scenario, StopReason};

use crate::observer::{Observer, Recorder};
use crate::open_loop::{Constant, OpenLoop};
use crate::record::TickRecord;

/// Summary of an open-loop run (times from brake onset).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OpenLoopSummary {
    /// Brake duty applied; NaN for an ideal-slip run ([`run_ideal_slip`]; `null` in JSON).
    pub duty: f64,
    /// Slip held by the ideal brake ([`run_ideal_slip`]); `None` (omitted in JSON) for a
    /// constant-duty run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ideal_slip: Option<f64>,
    /// Why the run ended.
    pub stop_reason: &'static str,
    /// Time from brake onset to the stop (s).
    pub stop_time_s: f64,
    /// Road-surface distance from brake onset to the stop (m).
    pub stop_distance_m: f64,
    /// Slip at the stop.
    pub final_slip: f64,
    /// Largest slip during the run.
    pub max_slip: f64,
    /// Time the wheel spent locked (s).
    pub locked_s: f64,
    /// First time the wheel locked (s), if it did.
    pub lock_onset_s: Option<f64>,
    /// Ticks simulated.
    pub steps: u64,
    /// Kinetic energy at brake onset (J).
    pub initial_kinetic_energy_j: f64,
    /// Kinetic energy lost minus the integrated dissipation, relative to the loss.
    pub energy_balance_rel: f64,
}

/// A finished run: its summary and, if recorded, every sample.
#[derive(Debug, Clone)]
pub struct OpenLoopRun {
    /// The summary.
    pub summary: OpenLoopSummary,
    /// Samples, one per tick (empty unless recording was asked for).
    pub samples: Vec<Sample>,
}

/// The lock figures of an open-loop run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct LockWatch {
    max_slip: f64,
    locked_ticks: u64,
    lock_onset_s: Option<f64>,
}

impl Observer for LockWatch {
    fn on_tick(&mut self, r: &TickRecord) {
        let t = &r.sample.truth;
        self.max_slip = self.max_slip.max(t.slip);
        if t.locked {
            self.locked_ticks += 1;
            self.lock_onset_s.get_or_insert(t.time_s);
        }
    }
}

/// Brake with constant `duty` from the free-rolling equilibrium at the scenario's initial
/// speed (motor released at onset) until a stop condition holds, reporting every tick to
/// `observer` (`&mut ()` for none, a [`Recorder`] to keep the samples). The scenario must be
/// valid.
pub fn run_open_loop(
    scenario: &Scenario,
    duty: f64,
    observer: &mut impl Observer,
) -> OpenLoopSummary {
    run_constant(scenario, &Command::brake(duty), Keep::Nothing, observer).summary
}

/// [`run_open_loop`] keeping every sample.
pub fn record_open_loop(scenario: &Scenario, duty: f64) -> OpenLoopRun {
    run_constant(scenario, &Command::brake(duty), Keep::Samples, &mut ())
}

/// Whether a run keeps its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Keep {
    Nothing,
    Samples,
}

/// The ideal reference stop: hold the slip at exactly `slip` (clamped to `[0, 1]`) with an
/// ideal, lag-free brake (`Command::ideal_slip`, see the simulator docs) from brake onset
/// until a stop condition holds, the motor released. The run starts from the free-rolling
/// equilibrium at the scenario's initial speed, put on the constraint at onset by
/// `Simulator::engage_ideal_slip` (upper wheel snapped to the slip, its kinetic energy lost
/// booked as brake dissipation, bristle at its steady state: no onset transient). Every
/// sample is recorded. The summary is that of [`run_open_loop`], with `duty` NaN and
/// `ideal_slip = Some(slip)` (as given); its `initial_kinetic_energy_j` is the free-rolling
/// one, before the snap. The scenario must be valid.
pub fn run_ideal_slip(scenario: &Scenario, slip: f64) -> OpenLoopRun {
    let command = Command {
        brake_duty: 0.0,
        drive: Drive::Released,
        ideal_slip: Some(slip),
    };
    run_constant(scenario, &command, Keep::Samples, &mut ())
}

/// Run with `command` held from brake onset to the stop.
fn run_constant(
    scenario: &Scenario,
    command: &Command,
    keep: Keep,
    observer: &mut impl Observer,
) -> OpenLoopRun {
    let mut run = OpenLoop::new(scenario, Constant(*command));
    let ke0 = run.simulator().kinetic_energy_j();
    if let Some(slip) = command.ideal_slip {
        run.simulator_mut().engage_ideal_slip(slip);
    }
    let (duty, ideal_slip) = match command.ideal_slip {
        Some(slip) => (f64::NAN, Some(slip)),
        None => (command.brake_duty, None),
    };
    let mut lock = LockWatch::default();
    let mut recorder = Recorder::default();
    let (last, reason) = if keep == Keep::Samples {
        run.run(&mut (&mut lock, &mut recorder, observer))
    } else {
        run.run(&mut (&mut lock, observer))
    };
    let locked_s = lock.locked_ticks as f64 * scenario.plant.period_s;
    OpenLoopRun {
        summary: summarize(duty, ideal_slip, reason, &last, &lock, locked_s, ke0),
        samples: recorder.records.iter().map(|r| r.sample).collect(),
    }
}

fn summarize(
    duty: f64,
    ideal_slip: Option<f64>,
    reason: StopReason,
    last: &TickRecord,
    lock: &LockWatch,
    locked_s: f64,
    ke0: f64,
) -> OpenLoopSummary {
    let t = &last.sample.truth;
    let lost = ke0 - t.kinetic_energy_j;
    let dissipated =
        t.tire_dissipated_j + t.brake_dissipated_j + t.bearing_dissipated_j - t.motor_work_j;
    OpenLoopSummary {
        duty,
        ideal_slip,
        stop_reason: reason.name(),
        stop_time_s: t.time_s,
        stop_distance_m: t.road_distance_m,
        final_slip: t.slip,
        max_slip: lock.max_slip,
        locked_s,
        lock_onset_s: lock.lock_onset_s,
        steps: last.tick,
        initial_kinetic_energy_j: ke0,
        energy_balance_rel: (lost - dissipated) / lost,
    }
}

/// Smallest constant duty that locks the wheel before the stop speed, by bisection to
/// `tolerance` in duty (or to adjacent floats, if that is coarser); `None` if even full duty
/// does not lock it.
pub fn find_lock_threshold(scenario: &Scenario, tolerance: f64) -> Option<f64> {
    let locks = |duty: f64| {
        run_open_loop(scenario, duty, &mut ())
            .lock_onset_s
            .is_some()
    };
    if !locks(1.0) {
        return None;
    }
    let (mut lo, mut hi) = (scenario.plant.actuator.threshold_duty, 1.0);
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break; // adjacent floats, or a tolerance that is not a positive number
        }
        if locks(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}
