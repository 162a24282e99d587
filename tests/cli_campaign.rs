//! `absrig campaign` through the binary (issue 13, must-show 2): the same rows and summary
//! with one thread and with two, a run replayed alone equal to its row (and its scenario file
//! reproducing it through `absrig run`), no progress bar when stderr is not a terminal, and
//! bad specs and flags refused by name.

mod common;
use common::{Scratch, absrig, absrig_ok, assert_rejected};

const RUNS: &str = "8";

fn read(path: std::path::PathBuf) -> String {
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn one_and_two_threads_give_the_same_rows_and_summary_and_a_replayed_run_equals_its_row() {
    let dir = Scratch::new("campaign-jobs");
    let mut outputs = Vec::new();
    for jobs in ["1", "2"] {
        let out_dir = dir.join(&format!("jobs{jobs}"));
        let out = absrig_ok(&[
            "campaign",
            "--runs",
            RUNS,
            "--seed",
            "5",
            "--jobs",
            jobs,
            "--json",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        // stderr is a pipe here: no progress bar, only the closing timing line
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("campaign: 8 runs"), "{err}");
        let summary = read(out_dir.join("summary.json"));
        assert_eq!(String::from_utf8_lossy(&out.stdout), summary);
        outputs.push((
            read(out_dir.join("rows.jsonl")),
            read(out_dir.join("rows.csv")),
            summary,
        ));
    }
    assert!(outputs[0] == outputs[1], "--jobs 1 and --jobs 2 differ");
    let (rows, csv, _) = &outputs[0];
    let lines: Vec<&str> = rows.lines().collect();
    assert_eq!(lines.len(), 8);
    assert_eq!(csv.lines().count(), 9);
    // run 5 alone: its row exactly, and its scenario file
    let replay = absrig_ok(&["campaign", "--seed", "5", "--replay-run", "5", "--json"]);
    assert_eq!(
        String::from_utf8_lossy(&replay.stdout),
        format!("{}\n", lines[5])
    );
    let row: serde_json::Value = serde_json::from_str(lines[5]).unwrap();
    let toml = absrig_ok(&[
        "campaign",
        "--seed",
        "5",
        "--replay-run",
        "5",
        "--print-scenario",
        "--out",
        dir.join("replay").to_str().unwrap(),
    ]);
    assert_eq!(
        String::from_utf8_lossy(&toml.stdout),
        row["scenario_toml"].as_str().unwrap()
    );
    let file = dir.join("replay").join("run-5.toml");
    assert_eq!(read(file.clone()), row["scenario_toml"].as_str().unwrap());
    assert_eq!(
        read(dir.join("replay").join("run-5.json")),
        format!("{}\n", lines[5])
    );
    let run = absrig_ok(&[
        "run",
        "--scenario",
        file.to_str().unwrap(),
        "--controller",
        "gs",
        "--json",
        "--no-log",
    ]);
    let run: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let gs = &row["results"][0];
    assert_eq!(gs["controller"], "gs");
    for key in ["stop_distance_m", "max_slip", "wheel_lock_s", "stop_reason"] {
        assert_eq!(gs[key], run[key], "{key}");
    }
    // the text forms
    let text = absrig_ok(&["campaign", "--seed", "5", "--replay-run", "5"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("| gs | Ok |"));
}

#[test]
fn bad_specs_and_flags_are_refused_by_name() {
    let dir = Scratch::new("campaign-bad");
    let spec = dir.join("bad.toml");
    std::fs::write(
        &spec,
        "[base.road]\ninitial_alpha = 0.5\n[vary]\n\"plant.actuator.rate_per_s\" = { log_scale = [0.5, 2e4] }\n",
    )
    .unwrap();
    let s = spec.to_str().unwrap();
    assert_rejected(
        &["campaign", "--spec", s, "--runs", "2"],
        &[
            "vary.\"plant.actuator.rate_per_s\" = 407400",
            "plant.actuator.rate_per_s = 407400: outside the allowed range [1, 10000]",
        ],
    );
    assert_eq!(absrig(&["campaign", "--spec", s]).status.code(), Some(1));
    std::fs::write(&spec, "[base.road]\ninitial_alpha = 0.5\nname = ").unwrap();
    assert_rejected(&["campaign", "--spec", s], &["bad.toml", "line 3"]);
    assert_rejected(
        &[
            "campaign",
            "--spec",
            dir.join("none.toml").to_str().unwrap(),
        ],
        &["none.toml"],
    );
    for (flag, value) in [
        ("--runs", "0"),
        ("--jobs", "0"),
        ("--runs", "1.5"),
        ("--seed", "-1"),
    ] {
        let out = absrig(&["campaign", flag, value]);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(flag),
            "{flag}"
        );
    }
    assert_eq!(
        absrig(&["campaign", "--print-scenario"]).status.code(),
        Some(2)
    );
}
