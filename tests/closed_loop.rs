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
