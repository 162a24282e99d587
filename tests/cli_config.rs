//! The scenario's configuration reaches the controller, and what it cannot handle is said
//! (issue "No silent failures"): each test failed on the code before the fix.

mod common;
use common::{Scratch, absrig, absrig_ok};

fn run_json(dir: &Scratch, name: &str, toml: &str) -> serde_json::Value {
    let file = dir.join(name);
    std::fs::write(&file, toml).unwrap();
    let out = absrig_ok(&["run", "--scenario", file.to_str().unwrap(), "--json"]);
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `[plant] period_s` reaches the controller: at 0.5 ms the wet stop is the 1 ms one (it was
/// slip RMSE 0.18 and 44 m with the controller left at 1 ms).
#[test]
fn the_rigs_period_reaches_the_controller() {
    let dir = Scratch::new("cfg-period");
    let v = run_json(
        &dir,
        "half.toml",
        "[road]\ninitial_alpha = 0.5\n[plant]\nperiod_s = 0.0005\n",
    );
    assert!(v["slip_rmse"].as_f64().unwrap() < 0.003, "{v}");
    assert!(v["stop_distance_m"].as_f64().unwrap() < 19.0, "{v}");
    assert_eq!(v["mismatches"].as_array().unwrap().len(), 0, "{v}");
}

/// A coarser encoder reaches the controller: it keeps braking to the stop speed (it read the
/// speeds several times too low, released at about 40 km/h and coasted).
#[test]
fn the_rigs_encoder_reaches_the_controller() {
    let dir = Scratch::new("cfg-encoder");
    let v = run_json(
        &dir,
        "coarse.toml",
        "[road]\ninitial_alpha = 0.5\n[plant.sensors]\nencoder_counts_per_rev = 1024\n",
    );
    assert!(v["slip_rmse"].as_f64().unwrap() < 0.003, "{v}");
    assert!(v["stop_distance_m"].as_f64().unwrap() < 19.0, "{v}");
    assert_eq!(v["stop_reason"], "below-stop-speed");
}

/// A deliberate mismatch is possible only where the scenario says so, and the summary lists it.
#[test]
fn a_deliberate_mismatch_is_listed() {
    let dir = Scratch::new("cfg-mismatch");
    let v = run_json(
        &dir,
        "mismatch.toml",
        "[road]\ninitial_alpha = 0.5\n[plant.sensors]\nencoder_counts_per_rev = 1024\n[estimator]\nencoder_counts_per_rev = 4096\n[estimator.rig]\nlower_inertia_kg_m2 = 0.027\n",
    );
    let m = v["mismatches"].as_array().unwrap();
    let keys: Vec<&str> = m.iter().map(|x| x["key"].as_str().unwrap()).collect();
    assert_eq!(
        keys,
        ["sensors.encoder_counts_per_rev", "rig.lower_inertia_kg_m2"],
        "{v}"
    );
    assert_eq!(m[0]["plant"], 1024.0);
    assert_eq!(m[0]["estimator"], 4096.0);
    let text = absrig_ok(&[
        "run",
        "--scenario",
        dir.join("mismatch.toml").to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains("sensors.encoder_counts_per_rev"), "{text}");
}

/// Above the controller's envelope (its estimator's wheel-speed limit) the run is refused,
/// naming it (it coasted 382 m to the time limit with exit 0); above the design box it runs
/// with a warning.
#[test]
fn the_speed_envelope_is_named() {
    let dir = Scratch::new("cfg-envelope");
    let file = dir.join("fast.toml");
    std::fs::write(
        &file,
        "initial_speed_kmh = 150\n[road]\ninitial_alpha = 0.5\n",
    )
    .unwrap();
    let out = absrig(&["run", "--scenario", file.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("initial_speed_kmh = 150") && err.contains("envelope of 142.6 km/h"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    std::fs::write(
        &file,
        "initial_speed_kmh = 80\n[road]\ninitial_alpha = 0.5\n",
    )
    .unwrap();
    let out = absrig_ok(&["run", "--scenario", file.to_str().unwrap(), "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: initial_speed_kmh = 80") && err.contains("design box"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["stop_reason"], "below-stop-speed");
}

/// `stop_reason` tells a time limit from a stop; a stop shorter than the slip window has
/// `slip_rmse` null by definition (`slip_window_ticks` 0) and still exits 0.
#[test]
fn stop_reason_and_the_empty_window() {
    let dir = Scratch::new("cfg-stop");
    let v = run_json(
        &dir,
        "limit.toml",
        "[road]\ninitial_alpha = 0.5\n[stop]\ntime_limit_s = 1.0\n",
    );
    assert_eq!(v["stop_reason"], "time-limit");
    assert_eq!(v["stop_speed_kmh"], 10.0);
    let v = run_json(
        &dir,
        "short.toml",
        "initial_speed_kmh = 12\n[road]\ninitial_alpha = 0.5\n",
    );
    assert_eq!(v["slip_window_ticks"], 0);
    assert!(v["slip_rmse"].is_null() && v["slip_within_002"].is_null());
}

/// A run that would take hours is refused up front, saying how long.
#[test]
fn an_oversized_run_is_refused() {
    let dir = Scratch::new("cfg-budget");
    let file = dir.join("slow.toml");
    std::fs::write(
        &file,
        "[road]\ninitial_alpha = 0.5\n[stop]\ntime_limit_s = 600\n[plant]\nperiod_s = 1e-5\nsubsteps = 1000\n",
    )
    .unwrap();
    let out = absrig(&["run", "--scenario", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("substeps = 1000") && err.contains(" h on"),
        "{err}"
    );
}
