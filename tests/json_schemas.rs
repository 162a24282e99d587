//! Every `--json` output has a checked-in JSON Schema (`schemas/<command>.schema.json`), and
//! the real outputs of the binary validate against it with a JSON-schema validator, optional
//! keys included (`realtime`, `warnings`, `mismatches`, an ideal-slip run's keys).

mod common;
use common::{Scratch, absrig_ok};

fn schema(command: &str) -> jsonschema::Validator {
    let path = format!(
        "{}/schemas/{command}.schema.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    jsonschema::validator_for(&value).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[track_caller]
fn assert_valid(validator: &jsonschema::Validator, instance: &serde_json::Value, what: &str) {
    let errors: Vec<String> = validator
        .iter_errors(instance)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{what}: {}", errors.join("; "));
}

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_slice(&absrig_ok(args).stdout).unwrap()
}

#[test]
fn run_outputs_follow_their_schema() {
    let run = schema("run");
    for scenario in ["wet", "wet-to-frozen", "dry"] {
        let v = json(&["run", "--scenario", scenario, "--json"]);
        assert_valid(&run, &v, scenario);
    }
    // the optional keys: a mismatch, a warning, a short stop (null slip_rmse), pacing
    let dir = Scratch::new("schema-run");
    let file = dir.join("odd.toml");
    std::fs::write(
        &file,
        "initial_speed_kmh = 60\n[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_time_s = 9.0\nalpha = 1.0\n[estimator.rig]\nlower_inertia_kg_m2 = 0.027\n",
    )
    .unwrap();
    let v = json(&["run", "--scenario", file.to_str().unwrap(), "--json"]);
    assert!(v["warnings"].is_array() && !v["mismatches"].as_array().unwrap().is_empty());
    assert_valid(&run, &v, "warnings and mismatches");
    std::fs::write(
        &file,
        "initial_speed_kmh = 11\n[road]\ninitial_alpha = 0.5\n",
    )
    .unwrap();
    let v = json(&[
        "run",
        "--scenario",
        file.to_str().unwrap(),
        "--json",
        "--realtime",
    ]);
    assert!(v["slip_rmse"].is_null() && v["realtime"].is_object());
    assert_valid(&run, &v, "short paced stop");
    // a key the schema does not know fails: the schema is complete, not permissive
    let mut extra = v.clone();
    extra["surprise"] = serde_json::json!(1);
    assert!(!run.is_valid(&extra));
}

#[test]
fn the_other_commands_follow_their_schemas() {
    let v = json(&[
        "estimate",
        "--scenario",
        "frozen",
        "--duty",
        "0.44",
        "--json",
    ]);
    assert_valid(&schema("estimate"), &v, "estimate");
    let open_loop = schema("open-loop");
    for duty in ["0.5", "1.0"] {
        let v = json(&["open-loop", "--scenario", "wet", "--duty", duty, "--json"]);
        assert_valid(&open_loop, &v, "open-loop");
    }
    let v = json(&["curves", "--alpha", "0.5", "--speed-kmh", "50", "--json"]);
    assert_valid(&schema("curves"), &v, "curves");
}

#[test]
fn compare_follows_its_schema_and_its_runs_the_run_schema() {
    let v = json(&["compare", "--json"]);
    assert_valid(&schema("compare"), &v, "compare");
    let run = schema("run");
    for s in v["scenarios"].as_array().unwrap() {
        for r in s["runs"].as_array().unwrap() {
            assert_valid(&run, r, s["scenario"].as_str().unwrap());
        }
    }
}

#[test]
fn replay_and_log_info_follow_their_schemas() {
    let dir = Scratch::new("schema-log");
    let file = dir.join("wet.mcap");
    absrig_ok(&["run", "--scenario", "wet", "--mcap", file.to_str().unwrap()]);
    let v = json(&["replay", file.to_str().unwrap(), "--json"]);
    assert_valid(&schema("replay"), &v, "replay");
    let v = json(&["log-info", file.to_str().unwrap(), "--json"]);
    assert_valid(&schema("log-info"), &v, "log-info");
}

#[test]
fn the_campaign_summary_follows_its_schema() {
    let campaign = schema("campaign");
    let v = json(&[
        "campaign", "--runs", "3", "--seed", "2", "--jobs", "2", "--json",
    ]);
    assert_eq!(v["controllers"]["gs"]["runs"], 3);
    assert_valid(&campaign, &v, "campaign");
    // a spec whose draws lock even the bound, and none reachable: other nulls and counts
    let dir = Scratch::new("schema-campaign");
    let spec = dir.join("lock.toml");
    std::fs::write(
        &spec,
        "controllers = [\"pi\"]\n[base.road]\ninitial_alpha = 0.11\n[[base.road.changes]]\nat_time_s = 0.2\nalpha = 2.0\n[base.plant.actuator]\nrate_per_s = 10.2\n[vary]\n\"initial_speed_kmh\" = { uniform = [30, 40] }\n",
    )
    .unwrap();
    let v = json(&[
        "campaign",
        "--spec",
        spec.to_str().unwrap(),
        "--runs",
        "2",
        "--json",
    ]);
    assert_eq!(v["spec"], "lock");
    assert_valid(&campaign, &v, "campaign with locks");
    let mut extra = v.clone();
    extra["controllers"]["pi"]["surprise"] = serde_json::json!(1);
    assert!(!campaign.is_valid(&extra));
}
