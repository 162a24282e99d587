//! Faults injected between the simulated rig and the controller during a wet stop with `gs`:
//! the controller's documented safe actions (issue 6) flag the fault and keep the slip near
//! the clean run's (see `check`), and the stop is the clean one within 1e-3.
//!
//! On wet and frozen each fault starts at 1.0 s after onset (slip held at 0.2); on
//! wet-to-frozen at 0.5 s, when the road change reaches the patch:
//! * `spike`, `lower-spike`: one tick's upper (lower) encoder count is off by +1000 (-1000)
//!   counts;
//! * `backwards`: one tick's counts are 200 behind the previous ones (the wheels never turn
//!   backwards, so it is a glitch even where the step is within the speed limit);
//! * `dropped`: 5 samples never reach the controller (the brake keeps the last duty); the
//!   estimator propagates its model over the 6 elapsed periods before it uses the counts;
//! * `dropped-long`: 30 samples lost, more than `MAX_GAP_TICKS` (4): the estimator
//!   propagates 4 periods and re-anchors its angles to the measurement;
//! * `repeated`: the same sample arrives 3 times (the rig's clock stalls);
//! * `stalled`: the same sample arrives 20 times, longer than `stale_hold_ticks`, so the
//!   controller releases the brake;
//! * `nan-mu`: `true_mu` is NaN for 50 ticks (ignored by `gs`; an `oracle` input).

use rig_loop::{
    BrakeSchedule, ClosedLoop, Direct, Fault as LinkFault, FaultKind, Link, Observer, RunOptions,
    TickRecord,
};
use rig_sim::Scenario;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Fault {
    None,
    Spike,
    LowerSpike,
    Backwards,
    Dropped,
    DroppedLong,
    Repeated,
    Stalled,
    NanMu,
}

impl Fault {
    /// How many ticks the fault lasts.
    fn ticks(self) -> u64 {
        match self {
            Self::None => 0,
            Self::Spike | Self::LowerSpike | Self::Backwards => 1,
            Self::Repeated => 3,
            Self::Dropped => 5,
            Self::Stalled => 20,
            Self::DroppedLong => 30,
            Self::NanMu => 50,
        }
    }
}

impl Fault {
    /// The link that injects this fault from rig tick `start`.
    fn link(self, start: u64) -> Box<dyn Link> {
        let kind = match self {
            Self::None => return Box::new(Direct),
            Self::Spike => FaultKind::CountOffset {
                upper: 1000,
                lower: 0,
            },
            Self::LowerSpike => FaultKind::CountOffset {
                upper: 0,
                lower: -1000,
            },
            // one sample whose counts went back (a wrap or a reversed glitch)
            Self::Backwards => FaultKind::CountOffset {
                upper: -200,
                lower: -200,
            },
            Self::Dropped | Self::DroppedLong => FaultKind::Lost,
            Self::Repeated | Self::Stalled => FaultKind::Repeated,
            Self::NanMu => FaultKind::TrueMu(f64::NAN),
        };
        Box::new(LinkFault::new(kind, start, self.ticks()))
    }
}

#[derive(Debug)]
struct Outcome {
    stop_distance_m: f64,
    /// Largest |slip - 0.2| in the 0.3 s from the fault.
    max_error_after_fault: f64,
    flagged_ticks: u64,
    /// Time after the fault until |slip - 0.2| <= 0.02 holds for 50 ms (0 if never left).
    back_in_band_s: f64,
}

/// Watches the slip after the fault and the controller's flags.
struct AfterFault {
    fault_tick: u64,
    max_error: f64,
    flagged: u64,
    last_out_of_band: Option<u64>,
    in_band_run: u64,
    back: Option<f64>,
    stop_distance_m: f64,
}

impl AfterFault {
    fn new(fault_tick: u64) -> Self {
        Self {
            fault_tick,
            max_error: 0.0,
            flagged: 0,
            last_out_of_band: None,
            in_band_run: 0,
            back: None,
            stop_distance_m: f64::NAN,
        }
    }

    fn outcome(&self) -> Outcome {
        Outcome {
            stop_distance_m: self.stop_distance_m,
            max_error_after_fault: self.max_error,
            flagged_ticks: self.flagged,
            back_in_band_s: self.back.unwrap_or(f64::INFINITY),
        }
    }
}

impl Observer for AfterFault {
    fn on_tick(&mut self, r: &TickRecord) {
        let (t, k, fault_tick) = (r.sample.truth, r.tick, self.fault_tick);
        if r.stepped() {
            let duty = r.outputs.duty;
            assert!(duty.is_finite() && (0.0..=1.0).contains(&duty));
            self.flagged += u64::from(r.outputs.flags.fault());
        }
        if (fault_tick..fault_tick + 300).contains(&k) {
            self.max_error = self.max_error.max((t.slip - 0.2).abs());
        }
        if k >= fault_tick && self.back.is_none() {
            if (t.slip - 0.2).abs() > 0.02 {
                self.last_out_of_band = Some(k);
                self.in_band_run = 0;
            } else {
                self.in_band_run += 1;
                if self.in_band_run >= 50 {
                    self.back = Some(
                        self.last_out_of_band
                            .map_or(0.0, |o| (o + 1 - fault_tick) as f64 * 1e-3),
                    );
                }
            }
        }
        self.stop_distance_m = t.road_distance_m;
    }
}

fn run(scenario: &str, fault_tick: u64, fault: Fault) -> Outcome {
    let options = RunOptions::new(Scenario::builtin(scenario).unwrap()).unwrap();
    let mut watch = AfterFault::new(fault_tick);
    ClosedLoop::new(options)
        .unwrap()
        .with_link(fault.link(fault_tick))
        .run(&mut watch);
    watch.outcome()
}

/// The faults, each on its own run.
const FAULTS: [Fault; 8] = [
    Fault::Spike,
    Fault::LowerSpike,
    Fault::Backwards,
    Fault::Dropped,
    Fault::DroppedLong,
    Fault::Repeated,
    Fault::Stalled,
    Fault::NanMu,
];

/// `blind_error`, `blind_delay_s`: what the long blind faults (30 lost samples, 20 stalled
/// ones) may add to the clean run's largest slip error and return to the band; the short
/// faults may add 0.01 and 0.01. Measured: short faults add at most 0.0007 (0.004 s at the
/// road change); the blind ones 0.014 on wet, 0.003 on frozen, 0.019 (0.069 s) at the change.
/// Stops: within 1.1e-4 of the clean run everywhere.
fn check(scenario: &str, fault_tick: u64, blind_error: f64, blind_delay_s: f64) {
    let clean = run(scenario, fault_tick, Fault::None);
    assert_eq!(clean.flagged_ticks, 0, "{scenario}");
    for fault in FAULTS {
        let r = run(scenario, fault_tick, fault);
        let blind = matches!(fault, Fault::DroppedLong | Fault::Stalled);
        let (extra_error, extra_delay) = if blind {
            (blind_error, blind_delay_s)
        } else {
            (0.01, 0.01)
        };
        // the slip stays near the clean run's: the estimate does not jump after a gap
        assert!(
            r.max_error_after_fault < clean.max_error_after_fault + extra_error,
            "{scenario} {fault:?}: slip error {} after the fault (clean {})",
            r.max_error_after_fault,
            clean.max_error_after_fault
        );
        assert!(
            r.back_in_band_s <= clean.back_in_band_s + extra_delay,
            "{scenario} {fault:?}"
        );
        let rel = r.stop_distance_m / clean.stop_distance_m - 1.0;
        assert!(
            rel.abs() < 1e-3,
            "{scenario} {fault:?}: stop {} ({rel:+.2e})",
            r.stop_distance_m
        );
        if fault == Fault::NanMu {
            // gs does not read true_mu: nothing to flag, nothing changes
            assert_eq!(r.flagged_ticks, 0, "{scenario} {fault:?}");
            assert_eq!(r.stop_distance_m, clean.stop_distance_m);
        } else {
            assert!(r.flagged_ticks > 0, "{scenario} {fault:?}: not flagged");
        }
    }
}

#[test]
fn injected_faults_on_wet_are_flagged_and_survived() {
    check("wet", 1000, 0.02, 0.01);
}

#[test]
fn injected_faults_on_frozen_are_flagged_and_survived() {
    check("frozen", 1000, 0.02, 0.01);
}

#[test]
fn injected_faults_at_the_road_change_are_flagged_and_survived() {
    // the change reaches the patch at 0.5 s; blind for 20-30 ms from then on, the brake holds
    // the wet duty on the frozen road
    check("wet-to-frozen", 500, 0.03, 0.1);
}

/// The driver releases the brake for 0.1 s mid-stop and brakes again: the controller goes
/// idle (duty 0, integral reset), and at the new request starts over (road estimate from
/// its prior, ramp). Returns the largest slip after the new request, and the largest
/// |slip - 0.2| from 0.3 s after it to the stop (measured: 0.230 / 0.0018 on wet, 0.212 /
/// 0.0027 on frozen).
fn release_and_reapply(scenario: &str) -> (f64, f64) {
    let (release, reapply) = (1000u64, 1100u64);
    let options = RunOptions::new(Scenario::builtin(scenario).unwrap())
        .unwrap()
        .brake(BrakeSchedule::from_start().with_release(release..reapply));
    let (mut max_slip, mut max_error) = (0.0f64, 0.0f64);
    ClosedLoop::new(options)
        .unwrap()
        .run(&mut rig_loop::on_tick(|r| {
            let (k, slip) = (r.tick, r.sample.truth.slip);
            if k >= reapply {
                max_slip = max_slip.max(slip);
            }
            if k >= reapply + 300 {
                max_error = max_error.max((slip - 0.2).abs());
            }
        }));
    (max_slip, max_error)
}

#[test]
fn brake_released_and_reapplied_mid_stop() {
    for scenario in ["wet", "frozen"] {
        let (max_slip, max_error) = release_and_reapply(scenario);
        assert!(max_slip < 0.3, "{scenario}: {max_slip}");
        assert!(max_error <= 0.02, "{scenario}: {max_error}");
    }
}
