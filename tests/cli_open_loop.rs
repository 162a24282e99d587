//! `absrig open-loop` and the default run: output keys, CSV, and bad input.

mod common;
use common::{Scratch, absrig_ok, assert_rejected};
use std::process::Command;

#[test]
fn json_summary_and_csv() {
    let dir = Scratch::new("open-loop");
    let csv = dir.join("run.csv");
    let out = absrig_ok(&[
        "open-loop",
        "--scenario",
        "frozen",
        "--duty",
        "0.6",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "version",
        "schema_version",
        "scenario",
        "duty",
        "stop_reason",
        "stop_time_s",
        "stop_distance_m",
        "final_slip",
        "max_slip",
        "locked_s",
        "lock_onset_s",
        "steps",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["stop_reason"], "below-stop-speed");
    assert_eq!(v["final_slip"], 1.0, "0.6 locks the wheel on frozen");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("time_s,duty_applied,"));
    assert_eq!(lines.count() as u64, v["steps"].as_u64().unwrap());
}

#[test]
fn scenario_file_is_accepted() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/wet-to-frozen.toml");
    let out = absrig_ok(&["open-loop", "--scenario", file, "--duty", "0.48"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("stop distance"));
}

#[test]
fn bad_input_is_rejected() {
    assert_rejected(&["open-loop", "--duty", "nan"], &["--duty", "nan"]);
    assert_rejected(
        &["open-loop", "--duty", "1.5"],
        &["--duty", "1.5", "outside"],
    );
    assert_rejected(&["open-loop", "--duty", "-0.1"], &["--duty", "-0.1"]);
    assert_rejected(&["open-loop"], &["--duty"]);
    assert_rejected(
        &["open-loop", "--duty", "0.5", "--scenario", "gravel"],
        &["gravel"],
    );
    assert_rejected(
        &["open-loop", "--duty", "0.5", "--scenario", "missing.toml"],
        &["missing.toml"],
    );
    assert_rejected(
        &["open-loop", "--duty", "0.5", "--speed", "3"],
        &["--speed"],
    );
    let dir = Scratch::new("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[road]\ninitial_alpha = 0.5\n[plant.rig]\nupper_inertia_kg_m2 = -1.0\n",
    )
    .unwrap();
    assert_rejected(
        &[
            "open-loop",
            "--duty",
            "0.5",
            "--scenario",
            bad.to_str().unwrap(),
        ],
        &["plant.rig.upper_inertia_kg_m2", "-1"],
    );
}

#[test]
fn default_run_says_what_it_does() {
    let dir = Scratch::new("default");
    let out = Command::new(env!("CARGO_BIN_EXE_absrig"))
        .current_dir(&dir.0)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("closed-loop ABS") && text.contains("slip:"),
        "{text}"
    );
    assert!(dir.join("out/run-wet-gs.mcap").exists());
}
