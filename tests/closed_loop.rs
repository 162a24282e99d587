//! The closed loop (issue "abs_rt: the control loop"): slip tracking, road changes, stop
//! distances against the ideal and against full braking, the scorecard's ranking, no lock.

use abs_rt::controller::{ControllerKind, ControllerParams};
use absrig::commands::compare;
use rig_loop::{BrakeSchedule, ClosedLoop, Recorder, RunOptions, RunSummary, run_ideal_slip};
use rig_sim::{BUILTIN_SCENARIOS, Scenario};

/// A closed-loop run of `options` with every record kept.
fn run(options: RunOptions) -> (RunSummary, Recorder) {
    let mut recorder = Recorder::default();
    let summary = ClosedLoop::new(options).unwrap().run(&mut recorder);
    (summary, recorder)
}

fn gs(name: &str) -> RunSummary {
    run(RunOptions::new(Scenario::builtin(name).unwrap()).unwrap()).0
}

#[test]
fn slip_tracking_on_wet_and_frozen() {
    for name in ["wet", "frozen"] {
        let r = gs(name);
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
        let r = gs(name);
        let rec = r.recovery_s.expect("recovers");
        assert!(rec <= 0.11, "{name}: recovery {rec}");
        let settle = r.alpha_settle_s.expect("settles");
        assert!(settle <= 0.3, "{name}: alpha settle {settle}");
    }
}

#[test]
fn no_wheel_lock_anywhere() {
    for name in BUILTIN_SCENARIOS {
        let r = gs(name);
        assert_eq!(r.wheel_lock_s, 0.0, "{name}");
        assert!(r.max_slip < 0.5, "{name}: {}", r.max_slip);
    }
}

#[test]
fn dry_is_full_brake_without_wind_up() {
    let scenario = Scenario::builtin("dry").unwrap();
    let (gs, records) = run(RunOptions::new(scenario.clone()).unwrap());
    let none = run(RunOptions::new(scenario)
        .unwrap()
        .kind(ControllerKind::None)
        .unwrap())
    .0;
    let rel = gs.stop_distance_m / none.stop_distance_m - 1.0;
    assert!(
        rel <= 0.03,
        "dry: {:.3} vs none {:.3}",
        gs.stop_distance_m,
        none.stop_distance_m
    );
    // the slip error stays negative (the target is out of reach) while the command is
    // saturated: the integral must not grow with it
    let worst = records
        .records
        .iter()
        .map(|t| t.outputs.integral_s.abs())
        .fold(0.0, f64::max);
    assert!(worst < 2e-3, "integral wound up to {worst}");
    assert!(gs.saturated_frac > 0.9);
}

#[test]
fn scorecard_ranks_gs_first() {
    let card = compare::run_builtin().unwrap();
    for c in &card.checks {
        assert!(c.pass, "{}: {}", c.name, c.detail);
    }
    // on dry the target slip is out of reach (the brake saturates): every ABS controller sits
    // at full duty and slip_rmse only rewards a later stop, so it does not rank there
    let dry: Vec<_> = card
        .checks
        .iter()
        .filter(|c| c.name.starts_with("dry:"))
        .collect();
    assert!(
        dry.iter()
            .any(|c| c.status == compare::Status::NotRanked && c.name.contains("unreachable")),
        "{dry:?}"
    );
    assert!(dry.iter().all(|c| !c.name.contains("smallest slip_rmse")));
}

/// What a brake request after `preroll_ticks` of free rolling (road wheel held at the initial
/// speed by its motor, no brake request) gives: alpha_hat on the last tick before onset and
/// at the first braking tick, and the run's summary (times and distances from onset).
fn brake_after_free_rolling(name: &str, preroll_ticks: u64) -> (f64, f64, RunSummary) {
    let options = RunOptions::new(Scenario::builtin(name).unwrap())
        .unwrap()
        .brake(BrakeSchedule::after_free_rolling(preroll_ticks));
    let (mut before, mut at_onset) = (f64::NAN, f64::NAN);
    let summary = ClosedLoop::new(options)
        .unwrap()
        .run(&mut rig_loop::on_tick(|r| {
            if r.tick == preroll_ticks {
                before = r.outputs.alpha_hat;
            } else if r.tick == preroll_ticks + 1 {
                at_onset = r.outputs.alpha_hat;
            }
        }));
    (before, at_onset, summary)
}

/// Engagement: 0.3 s and 1 s of driven free rolling before the request. During it alpha
/// drifts (from 0.5 to about 0.72 in 1 s: the slip is near zero, where friction does not
/// depend on alpha, and the estimator's model has no drive motor); at onset the controller
/// puts it back to its prior, and the stop is the one that starts at t = 0.
#[test]
fn brake_request_after_free_rolling() {
    for name in ["wet", "frozen"] {
        let stop0 = brake_after_free_rolling(name, 0).2.stop_distance_m;
        for preroll in [300, 1000] {
            let (before, alpha, r) = brake_after_free_rolling(name, preroll);
            let (rmse, within, stop) = (r.slip_rmse, r.slip_within_002, r.stop_distance_m);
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

/// Reachability is decided from the plant, not from the name: a dry-like road under another
/// name gets dry's verdict, a wet-like one is still ranked by slip RMSE.
#[test]
fn ranking_follows_the_plant_not_the_name() {
    let parse = |text: &str| Scenario::from_toml_str(text, "test", true).unwrap();
    let asphalt = parse("name = \"asphalt-test-track\"\n[road]\ninitial_alpha = 0.11\n");
    let rain = parse("name = \"rain\"\n[road]\ninitial_alpha = 0.5\n");
    let card = compare::run(&[asphalt, rain]).unwrap();
    let ranking = |scenario: &str| {
        card.checks
            .iter()
            .find(|c| {
                c.name.starts_with(&format!("{scenario}: ")) && c.name.contains("slip_rmse")
                    || c.name.starts_with(&format!("{scenario}: target slip"))
            })
            .unwrap()
            .clone()
    };
    let a = ranking("asphalt-test-track");
    assert_eq!(a.status, compare::Status::NotRanked, "{a:?}");
    assert!(
        a.name.contains("target slip unreachable") && a.pass,
        "{a:?}"
    );
    let r = ranking("rain");
    assert_eq!(r.status, compare::Status::Pass, "{r:?}");
    assert!(r.name.contains("smallest slip_rmse"), "{r:?}");
    assert!(card.checks.iter().all(|c| c.pass), "{:?}", card.checks);
}

/// A dry-to-frozen change at 0.2 s: the slip leaves the band at the change and comes back
/// only after the 0.5 s window of `recovery_s`; the excursion still open at the window's end
/// is followed until it ends (it used to give `null`).
#[test]
fn recovery_follows_an_excursion_past_the_window() {
    let scenario = Scenario::from_toml_str(
        "name = \"dry-to-frozen\"\n[road]\ninitial_alpha = 0.11\n[[road.changes]]\nat_time_s = 0.2\nalpha = 1.0\n",
        "test",
        true,
    )
    .unwrap();
    let r = run(RunOptions::new(scenario).unwrap()).0;
    let rec = r.recovery_s.expect("recovers before the stop");
    assert!((0.5..0.8).contains(&rec), "recovery {rec}");
    assert!(r.stop_time_s > rec + 0.2);
}

/// A road change scheduled after the stop never happens: the summary says so.
#[test]
fn a_road_change_after_the_stop_is_reported() {
    let scenario = Scenario::from_toml_str(
        "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_time_s = 5.0\nalpha = 1.0\n",
        "late",
        true,
    )
    .unwrap();
    let r = run(RunOptions::new(scenario).unwrap()).0;
    assert_eq!(r.recovery_s, None);
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    assert!(
        r.warnings[0].contains("road.changes[0].at_time_s = 5") && r.warnings[0].contains("never"),
        "{:?}",
        r.warnings
    );
    assert!(gs("wet-to-frozen").warnings.is_empty());
}
