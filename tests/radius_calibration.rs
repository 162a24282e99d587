//! The wheels' radius ratio, measured while the rig rolls free before braking
//! (`abs_rt`'s `radius_calibration`, the scenario key `free_rolling_s`).
//!
//! A plant whose upper radius differs from the controller's model by `b` makes every
//! controller hold the true slip near `1 - 0.8 (1 + b)` while its estimate sits at 0.2: the
//! campaign's largest slip errors came from those draws for every controller alike. With
//! 0.3 s of free rolling the controller measures the ratio and the true slip is held as on a
//! matched rig.

use rig_loop::{ClosedLoop, RunOptions, RunSummary};
use rig_sim::Scenario;

/// `gs` on wet from 50 km/h with the plant's upper radius `r1_m` and `free_rolling_s` of
/// free rolling before the brake request.
fn wet_stop(r1_m: f64, free_rolling_s: f64) -> RunSummary {
    let text = format!(
        "name = \"radius\"\nfree_rolling_s = {free_rolling_s}\n[road]\ninitial_alpha = 0.5\n\
         [plant.rig]\nupper_radius_m = {r1_m}\n"
    );
    let scenario = Scenario::from_toml_str(&text, "radius", true).unwrap();
    let options = RunOptions::new(scenario).unwrap();
    ClosedLoop::new(options)
        .unwrap()
        .run(&mut rig_loop::on_tick(|_| {}))
}

/// The nominal upper radius (m), `scenarios/rig-default.toml`.
const R1_M: f64 = 0.0995;

#[test]
fn free_rolling_calibrates_a_wrong_radius_ratio() {
    let matched = wet_stop(R1_M, 0.0);
    for bias in [-0.08, -0.03, 0.03, 0.08] {
        let r1 = R1_M * (1.0 + bias);
        let blind = wet_stop(r1, 0.0);
        let calibrated = wet_stop(r1, 0.3);
        // without free rolling nothing is measured: the true slip is off by about the bias
        assert!(
            blind.slip_rmse > 0.5 * bias.abs() * 0.8,
            "bias {bias}: uncalibrated slip RMSE {}",
            blind.slip_rmse
        );
        // with it, the nominal bar of the scorecard (wet: 0.00059 matched)
        assert!(
            calibrated.slip_rmse <= 0.003 && calibrated.slip_within_002 >= 0.99,
            "bias {bias}: calibrated slip RMSE {} within {}",
            calibrated.slip_rmse,
            calibrated.slip_within_002
        );
        assert!(
            (calibrated.stop_distance_m / matched.stop_distance_m - 1.0).abs() < 0.01,
            "bias {bias}: stop {} vs matched {}",
            calibrated.stop_distance_m,
            matched.stop_distance_m
        );
    }
}

#[test]
fn a_matched_rig_keeps_its_figures_with_free_rolling() {
    let (at_once, rolled) = (wet_stop(R1_M, 0.0), wet_stop(R1_M, 0.3));
    // the free-rolling slip (about 5e-4) is taken out of the measured ratio
    assert!(
        (rolled.slip_rmse - at_once.slip_rmse).abs() < 2e-4,
        "{} vs {}",
        rolled.slip_rmse,
        at_once.slip_rmse
    );
    assert!((rolled.stop_distance_m / at_once.stop_distance_m - 1.0).abs() < 1e-3);
}

/// Road changes count from brake onset, not from the start of free rolling: the
/// wet-to-frozen change at 0.5 s gives the same stop after 0.3 s of free rolling.
#[test]
fn road_changes_count_from_brake_onset() {
    let run = |free_rolling_s: f64| {
        let mut scenario = Scenario::builtin("wet-to-frozen").unwrap();
        scenario.free_rolling_s = free_rolling_s;
        ClosedLoop::new(RunOptions::new(scenario).unwrap())
            .unwrap()
            .run(&mut rig_loop::on_tick(|_| {}))
    };
    let (at_once, rolled) = (run(0.0), run(0.3));
    assert!(
        (rolled.stop_distance_m / at_once.stop_distance_m - 1.0).abs() < 1e-3,
        "{} vs {}",
        rolled.stop_distance_m,
        at_once.stop_distance_m
    );
    assert!(rolled.slip_rmse < 0.003, "{}", rolled.slip_rmse);
}

#[test]
fn free_rolling_is_validated_by_key() {
    let text = "free_rolling_s = 11\n[road]\ninitial_alpha = 0.5\n";
    let err = Scenario::from_toml_str(text, "x", true)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("free_rolling_s = 11") && err.contains("[0, 10]"),
        "{err}"
    );
}
