//! The closed loop (issue "abs_rt: the control loop"): slip tracking, road changes, stop
//! distances against the ideal and against full braking, the scorecard's ranking, no lock.

use abs_rt::controller::{ControllerKind, ControllerParams};
use absrig::commands::compare;
use absrig::commands::run::run_closed_loop;
use rig_sim::{BUILTIN_SCENARIOS, Scenario, run_ideal_slip};

fn gs(name: &str) -> absrig::commands::run::ClosedLoopRun {
    run_closed_loop(
        &Scenario::builtin(name).unwrap(),
        ControllerParams::DEFAULT,
        true,
        false,
    )
    .unwrap()
}

#[test]
fn slip_tracking_on_wet_and_frozen() {
    for name in ["wet", "frozen"] {
        let r = gs(name).report;
        assert!(r.slip_rmse <= 0.003, "{name}: rmse {}", r.slip_rmse);
        assert!(
            r.slip_within_002 >= 0.99,
            "{name}: within {}",
            r.slip_within_002
        );
        let ideal = run_ideal_slip(&Scenario::builtin(name).unwrap(), 0.2)
            .summary
            .stop_distance_m;
        assert!(
            r.stop_distance_m <= 1.04 * ideal,
            "{name}: {} vs ideal {ideal}",
            r.stop_distance_m
        );
        assert_eq!(r.faults, 0);
    }
}

#[test]
fn road_changes_recover_quickly() {
    for name in ["wet-to-frozen", "frozen-to-wet"] {
        let r = gs(name).report;
        let rec = r.recovery_s.expect("recovers");
        assert!(rec <= 0.11, "{name}: recovery {rec}");
        let settle = r.alpha_settle_s.expect("settles");
        assert!(settle <= 0.3, "{name}: alpha settle {settle}");
    }
}

#[test]
fn no_wheel_lock_anywhere() {
    for name in BUILTIN_SCENARIOS {
        let r = gs(name).report;
        assert_eq!(r.wheel_lock_s, 0.0, "{name}");
        assert!(r.max_slip < 0.5, "{name}: {}", r.max_slip);
    }
}

#[test]
fn dry_is_full_brake_without_wind_up() {
    let scenario = Scenario::builtin("dry").unwrap();
    let run = gs("dry");
    let none = run_closed_loop(
        &scenario,
        ControllerParams::with_kind(ControllerKind::None),
        false,
        false,
    )
    .unwrap();
    let rel = run.report.stop_distance_m / none.report.stop_distance_m - 1.0;
    assert!(
        rel <= 0.03,
        "dry: {:.3} vs none {:.3}",
        run.report.stop_distance_m,
        none.report.stop_distance_m
    );
    // the slip error stays negative (the target is out of reach) while the command is
    // saturated: the integral must not grow with it
    let worst = run
        .ticks
        .iter()
        .map(|t| t.out.integral_s.abs())
        .fold(0.0, f64::max);
    assert!(worst < 2e-3, "integral wound up to {worst}");
    assert!(run.report.saturated_frac > 0.9);
}

#[test]
fn scorecard_ranks_gs_first() {
    let card = compare::run().unwrap();
    for c in &card.checks {
        // On dry the target slip is out of reach (the brake saturates): every ABS controller
        // sits at full duty and slip_rmse only rewards a later stop. That one check is
        // reported, not required (see the README's scorecard notes).
        if c.name.starts_with("dry: gs has the smallest slip_rmse") {
            continue;
        }
        assert!(c.pass, "{}: {}", c.name, c.detail);
    }
}

/// What a brake request after `preroll_ticks` of free rolling (road wheel held at the initial
/// speed by its motor, no brake request) gives: alpha_hat on the last tick before onset and
/// at the first braking tick, slip RMSE and share within 0.02 from 0.3 s after onset, and the
/// stop distance from onset.
fn brake_after_free_rolling(name: &str, preroll_ticks: u64) -> (f64, f64, f64, f64, f64) {
    use abs_rt::controller::Controller;
    use rig_sim::{Command, Drive};
    let s = Scenario::builtin(name).unwrap();
    let mut sim = s.simulator();
    let mut c = Controller::new(ControllerParams::DEFAULT).unwrap();
    let hold = s.initial_speed_m_s() / s.plant.rig.lower_radius_m;
    let (mut duty, mut k) = (0.0, 0u64);
    let mut window = absrig::commands::run::SlipWindow::default();
    let (mut alpha_at_onset, mut onset_distance) = (f64::NAN, 0.0);
    let mut alpha_before_onset = f64::NAN;
    loop {
        let braking = k >= preroll_ticks;
        let sample = sim.step(&Command {
            brake_duty: duty,
            drive: if braking {
                Drive::Released
            } else {
                Drive::HoldSpeed { target_rad_s: hold }
            },
            ideal_slip: None,
        });
        let t = sample.truth;
        let out = c.step(&absrig::commands::run::controller_inputs(
            &sample,
            braking,
            f64::NAN,
        ));
        if k == preroll_ticks {
            (alpha_at_onset, onset_distance) = (out.alpha_hat, t.road_distance_m);
        } else if k + 1 == preroll_ticks {
            alpha_before_onset = out.alpha_hat;
        }
        duty = out.duty;
        let since_onset = (k + 1).saturating_sub(preroll_ticks) as f64 * s.plant.period_s;
        if braking && since_onset >= absrig::commands::run::SETTLE_WINDOW_S {
            window.record(t.slip - 0.2);
        }
        k += 1;
        if sample.stop.is_some() {
            return (
                alpha_before_onset,
                alpha_at_onset,
                window.rmse(),
                window.within_band(),
                t.road_distance_m - onset_distance,
            );
        }
    }
}

/// Engagement: 0.3 s and 1 s of driven free rolling before the request. During it alpha
/// drifts (from 0.5 to about 0.72 in 1 s: the slip is near zero, where friction does not
/// depend on alpha, and the estimator's model has no drive motor); at onset the controller
/// puts it back to its prior, and the stop is the one that starts at t = 0.
#[test]
fn brake_request_after_free_rolling() {
    for name in ["wet", "frozen"] {
        let (_, _, _, _, stop0) = brake_after_free_rolling(name, 0);
        for preroll in [300, 1000] {
            let (before, alpha, rmse, within, stop) = brake_after_free_rolling(name, preroll);
            if preroll == 1000 {
                // the drift the reset undoes did happen
                assert!(before - alpha > 0.1, "{name}: alpha {before} before onset");
            }
            // the road estimate starts from its prior at onset, whatever it did before
            assert_eq!(
                alpha,
                ControllerParams::DEFAULT.estimator.initial_alpha,
                "{name}"
            );
            assert!(
                rmse <= 0.003 && within >= 0.99,
                "{name} {preroll}: {rmse} {within}"
            );
            assert!(
                (stop / stop0 - 1.0).abs() < 1e-3,
                "{name} {preroll}: {stop} vs {stop0}"
            );
        }
    }
}
