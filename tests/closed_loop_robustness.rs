//! Issue 13, the controller's findings, as regression tests on the engine (`ClosedLoop`) with
//! scenario files:
//!
//! * a controller whose speed estimate is wrong (its encoder resolution or its period set
//!   apart from the rig's with the estimator's own keys, `[estimator] encoder_counts_per_rev`
//!   and `[estimator] period_s`) keeps braking through the fallback: the fault is flagged
//!   within 0.1 s of brake onset, the stop is at most 1.3x that of the matched run, and the
//!   wheel never locks for more than 0.1 s (before: the controller read the cut-off speed at
//!   twice the true one, released the brake for good and coasted, exit 0, no fault);
//! * a brake twice as slow as the design model on frozen tracks the slip as the nominal one
//!   does (slip RMSE <= 0.003, the nominal bar, and no slip above 0.3; before: 0.0235 and
//!   0.345), and a brake twice as fast, on wet and frozen, too;
//! * a road-wheel encoder that stops counting mid-stop is flagged within 10 ms, and the
//!   open-loop fallback (released while the upper encoder shows a lock) stops without a lock
//!   longer than 0.1 s (before: no fault, a locked wheel for 0.97 s on wet).

use rig_loop::{ClosedLoop, RunOptions, RunSummary, on_tick};
use rig_sim::Scenario;

/// A 50 -> 10 km/h stop on `alpha` (0.5 wet, 1.0 frozen) with the TOML `extra` appended.
fn scenario(alpha: f64, extra: &str) -> Scenario {
    let text = format!(
        "name = \"robustness\"\ninitial_speed_kmh = 50.0\n[road]\ninitial_alpha = {alpha}\n\
         [stop]\nspeed_kmh = 10.0\ntime_limit_s = 30.0\n{extra}\n"
    );
    Scenario::from_toml_str(&text, "robustness.toml", true).unwrap()
}

/// What a run shows of the bounds.
#[derive(Debug)]
struct Outcome {
    summary: RunSummary,
    /// Time from brake onset of the first tick with a fault flag (s).
    first_fault_s: Option<f64>,
    /// Longest stretch with slip > 0.9 (s).
    longest_lock_s: f64,
    /// Largest true slip from 0.3 s after onset (s).
    max_slip_after_onset: f64,
}

fn run(scenario: Scenario) -> Outcome {
    let options = RunOptions::new(scenario).unwrap();
    let period_s = options.scenario.plant.period_s;
    let (mut first_fault, mut lock_run, mut longest, mut max_slip) = (None, 0u64, 0u64, 0.0f64);
    let summary = ClosedLoop::new(options).unwrap().run(&mut on_tick(|r| {
        let t = &r.sample.truth;
        if r.stepped() && r.outputs.flags.fault() && first_fault.is_none() {
            first_fault = Some(r.tick as f64 * period_s);
        }
        lock_run = if t.slip > 0.9 { lock_run + 1 } else { 0 };
        longest = longest.max(lock_run);
        if r.tick as f64 * period_s >= 0.3 {
            max_slip = max_slip.max(t.slip);
        }
    }));
    Outcome {
        summary,
        first_fault_s: first_fault,
        longest_lock_s: longest as f64 * period_s,
        max_slip_after_onset: max_slip,
    }
}

#[test]
fn a_wrong_speed_estimate_keeps_braking_through_the_fallback() {
    let mismatches = [
        // the estimator counts 8192 per revolution on the rig's 4096: speeds read half
        "[estimator]\nencoder_counts_per_rev = 8192",
        // the estimator's period is 2 ms on the rig's 1 ms: speeds read half, time double
        "[estimator]\nperiod_s = 0.002",
    ];
    for alpha in [0.5, 1.0] {
        let matched = run(scenario(alpha, ""));
        assert_eq!(
            matched.first_fault_s, None,
            "alpha {alpha}: matched run flagged"
        );
        for mismatch in mismatches {
            let r = run(scenario(alpha, mismatch));
            let what = format!("alpha {alpha}, {mismatch:?}: {r:?}");
            assert!(r.summary.stop_reason == "below-stop-speed", "{what}");
            let fault_s = r.first_fault_s.expect("the mismatch is flagged");
            println!(
                "alpha {alpha}, {mismatch:?}: fault at {fault_s} s, stop {:.3} m (matched {:.3} m), longest lock {} s",
                r.summary.stop_distance_m, matched.summary.stop_distance_m, r.longest_lock_s
            );
            assert!(fault_s <= 0.1, "{what}: fault at {fault_s} s");
            assert!(
                r.summary.stop_distance_m <= 1.3 * matched.summary.stop_distance_m,
                "{what}: stop {} m vs matched {} m",
                r.summary.stop_distance_m,
                matched.summary.stop_distance_m
            );
            assert!(r.longest_lock_s <= 0.1, "{what}");
        }
    }
}

#[test]
fn a_twice_slower_brake_tracks_the_slip_on_frozen() {
    // c31 = 20.37 / 2: a 98 ms lag on the controller's 49 ms model
    let r = run(scenario(1.0, "[plant.actuator]\nrate_per_s = 10.185"));
    assert!(r.summary.slip_rmse <= 0.003, "{r:?}");
    assert!(r.summary.max_slip <= 0.3, "{r:?}");
    assert_eq!(
        r.first_fault_s, None,
        "a slow brake within the spec is no fault"
    );
}

#[test]
fn the_actuator_lag_within_the_spec_keeps_the_nominal_bar() {
    for alpha in [0.5, 1.0] {
        for rate in [10.185, 40.74] {
            let r = run(scenario(
                alpha,
                &format!("[plant.actuator]\nrate_per_s = {rate}"),
            ));
            let what = format!("alpha {alpha}, rate {rate}: {r:?}");
            assert!(r.summary.slip_rmse <= 0.003, "{what}");
            assert!(r.max_slip_after_onset <= 0.25, "{what}");
            assert!(r.summary.max_slip <= 0.3, "{what}");
            assert_eq!(r.summary.wheel_lock_s, 0.0, "{what}");
            assert_eq!(r.first_fault_s, None, "{what}");
        }
    }
}

/// The road-wheel encoder stops counting from rig tick `from` (its count freezes).
struct LowerEncoderStops {
    from: u64,
    frozen: Option<i64>,
}

impl rig_loop::Link for LowerEncoderStops {
    fn to_controller(
        &mut self,
        tick: u64,
        inputs: Option<abs_rt::controller::Inputs>,
    ) -> Option<abs_rt::controller::Inputs> {
        let mut inputs = inputs?;
        if tick >= self.from {
            inputs.lower_counts = *self.frozen.get_or_insert(inputs.lower_counts);
        }
        Some(inputs)
    }
    fn reset(&mut self) {
        self.frozen = None;
    }
}

#[test]
fn a_road_wheel_encoder_that_stops_is_flagged_and_the_brake_holds() {
    for alpha in [0.5, 1.0] {
        let clean = run(scenario(alpha, ""));
        let options = RunOptions::new(scenario(alpha, "")).unwrap();
        let (mut first, mut lock_run, mut longest) = (None, 0u64, 0u64);
        let from = 1000;
        let summary = ClosedLoop::new(options)
            .unwrap()
            .with_link(LowerEncoderStops { from, frozen: None })
            .run(&mut on_tick(|r| {
                if r.stepped() && r.outputs.flags.encoder_stopped && first.is_none() {
                    first = Some(r.tick);
                }
                lock_run = if r.sample.truth.slip > 0.9 {
                    lock_run + 1
                } else {
                    0
                };
                longest = longest.max(lock_run);
            }));
        let what = format!("alpha {alpha}: {summary:?}");
        let first = first.expect("the stopped encoder is flagged");
        assert!(first <= from + 10, "{what}: flagged at tick {first}");
        assert_eq!(summary.stop_reason, "below-stop-speed", "{what}");
        assert!(
            summary.stop_distance_m <= 1.3 * clean.summary.stop_distance_m,
            "{what}: clean {}",
            clean.summary.stop_distance_m
        );
        assert!(longest <= 100, "{what}: locked {longest} ticks");
    }
}
