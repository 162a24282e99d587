//! `absrig run` and `absrig compare` on the command line: the documented JSON keys, the
//! trajectory file, `--realtime`, and bad input.

mod common;
use common::{Scratch, absrig, absrig_ok, assert_rejected};

#[test]
fn run_json_has_every_documented_key() {
    let dir = Scratch::new("run");
    let csv = dir.join("t.csv");
    let out = absrig_ok(&[
        "run",
        "--scenario",
        "frozen-to-wet",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "version",
        "schema_version",
        "seed",
        "scenario",
        "controller",
        "stop_distance_m",
        "stop_time_s",
        "slip_target",
        "slip_rmse",
        "slip_within_002",
        "max_slip",
        "wheel_lock_s",
        "recovery_s",
        "alpha_true_final",
        "alpha_hat_final",
        "alpha_settle_s",
        "mu_hat_abs_err_rms",
        "steps",
        "step_ns_p50",
        "step_ns_p99",
        "step_ns_max",
        "saturated_frac",
        "faults",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["controller"], "gs");
    assert!(
        v["recovery_s"].is_number(),
        "a road change has a recovery time"
    );
    assert!(v.get("realtime").is_none());
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count() as u64;
    assert_eq!(
        rows,
        v["steps"].as_u64().unwrap() + 1,
        "header plus one row per tick"
    );
}

#[test]
fn a_road_change_after_the_stop_is_a_warning_on_stderr() {
    let dir = Scratch::new("late-change");
    let file = dir.join("late.toml");
    std::fs::write(
        &file,
        "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_distance_m = 500.0\nalpha = 1.0\n",
    )
    .unwrap();
    let out = absrig_ok(&["run", "--scenario", file.to_str().unwrap(), "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: road.changes[0].at_distance_m = 500"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["warnings"].as_array().map(Vec::len), Some(1));
}

#[test]
fn realtime_run_reports_its_pacing() {
    // a short stop: 12 km/h to the 10 km/h cut-off
    let dir = Scratch::new("rt");
    let file = dir.join("short.toml");
    std::fs::write(
        &file,
        "initial_speed_kmh = 12.0\n[road]\ninitial_alpha = 0.5\n",
    )
    .unwrap();
    let out = absrig_ok(&[
        "run",
        "--scenario",
        file.to_str().unwrap(),
        "--realtime",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rt = &v["realtime"];
    for key in ["jitter_us_p99", "jitter_us_max", "deadline_misses"] {
        assert!(rt[key].as_f64().is_some_and(|x| x >= 0.0), "{key}: {rt}");
    }
}

#[test]
fn compare_json_lists_every_controller_on_every_scenario() {
    let out = absrig(&["compare", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let scenarios = v["scenarios"].as_array().unwrap();
    assert_eq!(scenarios.len(), 5);
    for s in scenarios {
        assert!(s["ideal_stop_distance_m"].as_f64().unwrap() > 0.0);
        assert_eq!(s["runs"].as_array().unwrap().len(), 6);
    }
    assert!(!v["checks"].as_array().unwrap().is_empty());
}

#[test]
fn bad_input_is_rejected() {
    assert_rejected(
        &["run", "--controller", "fuzzy"],
        &["--controller", "fuzzy"],
    );
    assert_rejected(&["run", "--scenario", "gravel"], &["gravel"]);
    assert_rejected(&["run", "--scenario", "nope.toml"], &["nope.toml"]);
    let dir = Scratch::new("run-bad");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "controller = \"gs\"\n[road]\ninitial_alpha = 0.5\n[estimator]\ninitial_alpha = 7.0\n",
    )
    .unwrap();
    assert_rejected(
        &["run", "--scenario", file.to_str().unwrap()],
        &["estimator.initial_alpha", "7"],
    );
    std::fs::write(
        &file,
        "controller = \"magic\"\n[road]\ninitial_alpha = 0.5\n",
    )
    .unwrap();
    assert_rejected(&["run", "--scenario", file.to_str().unwrap()], &["magic"]);
}

/// The text summary of `run` on a scenario file with `toml` as its text.
fn run_text(tag: &str, toml: &str, extra: &[&str]) -> String {
    let dir = Scratch::new(tag);
    let file = dir.join("s.toml");
    std::fs::write(&file, toml).unwrap();
    let mut args = vec!["run", "--scenario", file.to_str().unwrap()];
    args.extend_from_slice(extra);
    String::from_utf8(absrig_ok(&args).stdout).unwrap()
}

#[test]
fn the_text_summary_names_the_stop_speed_and_how_the_run_ended() {
    let text = String::from_utf8(absrig_ok(&["run"]).stdout).unwrap();
    assert!(text.contains("(brake onset to 10 km/h)"), "{text}");
    let text = run_text(
        "stop-25",
        "[road]\ninitial_alpha = 0.5\n[stop]\nspeed_kmh = 25.0\n",
        &[],
    );
    assert!(text.contains("(brake onset to 25 km/h)"), "{text}");
    assert!(!text.contains("10 km/h"), "{text}");
    let text = run_text(
        "time-limit",
        "[road]\ninitial_alpha = 0.5\n[stop]\nspeed_kmh = 25.0\ntime_limit_s = 0.5\n",
        &[],
    );
    assert!(
        text.contains("in 0.500 s (brake onset to the time limit, still above 25 km/h)"),
        "{text}"
    );
    let text = run_text(
        "locked",
        "[road]\ninitial_alpha = 0.5\n[stop]\nlocked_for_s = 0.1\n",
        &["--controller", "none"],
    );
    assert!(
        text.contains("(brake onset to the lock limit (stop.locked_for_s), still above 10 km/h)"),
        "{text}"
    );
}

#[test]
fn a_stop_shorter_than_the_settling_window_prints_n_a_not_nan() {
    // 12 km/h to the 10 km/h cut-off: about 0.1 s, inside the 0.3 s before the slip window
    let toml = "initial_speed_kmh = 12.0\n[road]\ninitial_alpha = 0.5\n";
    let text = run_text("short-text", toml, &[]);
    assert!(
        text.contains("RMSE n/a (stop shorter than 0.3 s)"),
        "{text}"
    );
    assert!(!text.contains("NaN"), "{text}");
    // the wheel locked at once, stopped by the lock limit before 0.3 s
    let text = run_text(
        "short-locked",
        "[road]\ninitial_alpha = 0.5\n[stop]\nlocked_for_s = 0.1\n",
        &["--controller", "none"],
    );
    assert!(
        text.contains("RMSE n/a (stop shorter than 0.3 s)"),
        "{text}"
    );
    assert!(!text.contains("NaN"), "{text}");
    // the JSON keeps null
    let dir = Scratch::new("short-json");
    let file = dir.join("s.toml");
    std::fs::write(&file, toml).unwrap();
    let out = absrig_ok(&["run", "--scenario", file.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        v["slip_rmse"].is_null() && v["slip_within_002"].is_null(),
        "{v}"
    );
}

#[test]
fn the_scorecard_of_a_short_stop_prints_n_a_not_nan() {
    let dir = Scratch::new("short-compare");
    let file = dir.join("short.toml");
    std::fs::write(
        &file,
        "initial_speed_kmh = 12.0\n[road]\ninitial_alpha = 0.5\n",
    )
    .unwrap();
    let out = absrig_ok(&["compare", "--scenario", file.to_str().unwrap()]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("| short | gs |"), "{text}");
    assert!(text.contains(" n/a "), "{text}");
    assert!(!text.contains("NaN"), "{text}");
    // without a slip window there is nothing to rank on
    assert!(
        text.contains("NOT RANKED short: the stop ends before the slip window"),
        "{text}"
    );
    assert!(!text.contains("FAIL short: gs has the smallest"), "{text}");
}
