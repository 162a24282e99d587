//! Scenario and rig TOML files: the shipped examples parse to the built-ins; invalid files are
//! rejected with the key, the value and the allowed range.

use rig_sim::{PlantParams, RoadTransition, Scenario, plant_ranges};
use std::path::Path;

fn repo_file(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

#[test]
fn shipped_files_match_the_builtins() {
    let file = Scenario::from_file(&repo_file("wet-to-frozen.toml")).unwrap();
    assert_eq!(file, Scenario::builtin("wet-to-frozen").unwrap());
    let text = std::fs::read_to_string(repo_file("rig-default.toml")).unwrap();
    let rig: PlantParams = toml::from_str(&text).unwrap();
    let d = PlantParams::default();
    assert_eq!(rig.rig, d.rig);
    assert_eq!(rig.actuator, d.actuator);
    assert_eq!(rig.sensors, d.sensors);
    assert_eq!(rig.noise, d.noise);
    let (a, b) = (rig.friction.lugre, d.friction.lugre);
    assert!(
        (a.sigma1_s_per_m - b.sigma1_s_per_m).abs() < 1e-8
            && (a.sigma2_s_per_m - b.sigma2_s_per_m).abs() < 1e-12
    );
    assert!((a.mu_static - b.mu_static).abs() < 1e-12 && a.sigma0_per_m == b.sigma0_per_m);
}

#[test]
fn step_file_differs_from_the_builtin_only_in_the_transition() {
    let mut file = Scenario::from_file(&repo_file("wet-to-frozen-step.toml")).unwrap();
    assert_eq!(file.road.transition, RoadTransition::Step);
    file.road.transition = RoadTransition::Blend;
    file.name = "wet-to-frozen".into();
    assert_eq!(file, Scenario::builtin("wet-to-frozen").unwrap());
}

#[test]
fn controller_and_estimator_keys_survive_a_file() {
    let dir = std::env::temp_dir().join(format!("absrig-ctrl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pi-wet.toml");
    std::fs::write(
        &path,
        "controller = \"pi\"\n[road]\ninitial_alpha = 0.5\n\
         [estimator]\ninitial_alpha = 0.3\nmodel = \"point-contact\"\n\
         [estimator.rig]\nlower_inertia_kg_m2 = 0.03\n",
    )
    .unwrap();
    let s = Scenario::from_file(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(s.name, "pi-wet");
    assert_eq!(s.controller.as_deref(), Some("pi"));
    let est = s.estimator.as_ref().unwrap();
    assert_eq!(est["initial_alpha"].as_float(), Some(0.3));
    assert_eq!(est["model"].as_str(), Some("point-contact"));
    assert_eq!(est["rig"]["lower_inertia_kg_m2"].as_float(), Some(0.03));
    // the shipped file has neither key
    let shipped = Scenario::from_file(&repo_file("wet-to-frozen.toml")).unwrap();
    assert_eq!((shipped.controller, shipped.estimator), (None, None));
}

#[test]
fn rig_file_reference_is_resolved_relative_to_the_scenario() {
    let dir = std::env::temp_dir().join(format!("absrig-rigfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("rig.toml"),
        "[rig]\nupper_inertia_kg_m2 = 0.0083\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "rig_file = \"rig.toml\"\n[road]\ninitial_alpha = 1.0\n",
    )
    .unwrap();
    let s = Scenario::from_file(&dir.join("s.toml")).unwrap();
    assert_eq!(s.plant.rig.upper_inertia_kg_m2, 0.0083);
    assert_eq!(s.name, "s");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn rejected(text: &str) -> String {
    match Scenario::from_toml_str(text, "test.toml", true) {
        Ok(s) => panic!("accepted: {text}\n{s:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn invalid_files_name_the_key_value_and_range() {
    let cases: &[(&str, &[&str])] = &[
        (
            "[road]\ninitial_alpha = 0.5\nbogus_key = 1\n",
            &["bogus_key"],
        ),
        ("[road]\ninitial_alpha = \"wet\"\n", &["initial_alpha"]),
        (
            "[road]\ninitial_alpha = nan\n",
            &["road.initial_alpha", "NaN", "[0.05, 2]"],
        ),
        (
            "[road]\ninitial_alpha = 3.0\n",
            &["road.initial_alpha", "3", "[0.05, 2]"],
        ),
        (
            "initial_speed_kmh = -5.0\n[road]\ninitial_alpha = 0.5\n",
            &["initial_speed_kmh", "-5"],
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant.rig]\nupper_inertia_kg_m2 = -0.01\n",
            &["plant.rig.upper_inertia_kg_m2", "-0.01", "[0.0001, 1]"],
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant.rig]\nlower_radius_m = 0.0\n",
            &["plant.rig.lower_radius_m", "0", "[0.01, 1]"],
        ),
        (
            "[road]\ninitial_alpha = 0.11\n[plant.rig]\nlever_angle_deg = 20.0\n",
            &["lever_angle_deg", "20", "tan(phi)"],
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant.friction.lugre]\nsigma0_per_m = -1.0\n",
            &["sigma0_per_m", "-1"],
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant]\nsubsteps = 0\n",
            &["substeps", "0"],
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nalpha = 1.0\n",
            &["road.changes[0]", "exactly one"],
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[stop]\nspeed_kmh = inf\n",
            &["stop.speed_kmh", "inf"],
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant.friction]\nmodel = \"magic\"\n",
            &["model", "magic"],
        ),
        ("initial_speed_kmh = 50\n", &["road"]),
        (
            "rig_file = \"x.toml\"\n[plant]\nsubsteps = 2\n[road]\ninitial_alpha = 0.5\n",
            &["rig_file", "not both"],
        ),
    ];
    for (text, needles) in cases {
        let msg = rejected(text);
        for needle in *needles {
            assert!(
                msg.contains(needle),
                "'{needle}' not in: {msg}\nfor: {text}"
            );
        }
    }
}

#[test]
fn missing_file_and_unknown_name() {
    let e = Scenario::resolve("no-such-dir/none.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("none.toml"), "{e}");
    let e = Scenario::resolve("gravel").unwrap_err().to_string();
    assert!(e.contains("gravel") && e.contains("wet-to-frozen"), "{e}");
}

#[test]
fn config_error_is_a_std_error() {
    // rig_sim's only error type: Display and std::error::Error (thiserror), Send + Sync, so
    // that `?` converts it into `Box<dyn Error>` or `anyhow::Error`
    fn boxed<E: std::error::Error + Send + Sync + 'static>(e: E) -> Box<dyn std::error::Error> {
        Box::new(e)
    }
    let e = boxed(Scenario::resolve("gravel").unwrap_err());
    assert!(
        e.to_string().starts_with("unknown scenario 'gravel'"),
        "{e}"
    );
    assert!(e.source().is_none());
}

/// `key = value  # ... range` lines of a TOML text (or of a `//! ` doc block), with their
/// dotted keys: the table headers seen so far, then the key.
fn documented_keys(text: &str, strip: &str) -> Vec<(String, String)> {
    let mut table = String::new();
    let mut out = Vec::new();
    for line in text.lines() {
        let Some(line) = line.strip_prefix(strip) else {
            continue;
        };
        let line = line.trim();
        if let Some(header) = line.strip_prefix('[') {
            table = header
                .trim_matches(|c| c == '[' || c == ']')
                .split(']')
                .next()
                .unwrap()
                .to_string();
            continue;
        }
        if let Some((key, rest)) = line.split_once(" = ") {
            let dotted = if table.is_empty() {
                key.trim().to_string()
            } else {
                format!("{table}.{}", key.trim())
            };
            out.push((dotted, rest.to_string()));
        }
    }
    out
}

/// Every range of the code is the one documented, in `rig-default.toml` (which lists every
/// key of a plant file) and in the schema comment of `scenario.rs` (every key of a scenario).
#[test]
fn the_documented_ranges_are_the_checked_ones() {
    let rig = std::fs::read_to_string(repo_file("rig-default.toml")).unwrap();
    let rig_doc = documented_keys(&rig, "");
    let schema =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/scenario.rs"))
            .unwrap();
    let schema_doc = documented_keys(&schema, "//! ");
    for (key, range) in plant_ranges() {
        let range = range.to_string();
        for (doc, name, prefix) in [
            (&rig_doc, "rig-default.toml", ""),
            (&schema_doc, "scenario.rs", "plant."),
        ] {
            let full = format!("{prefix}{key}");
            let (_, comment) = doc
                .iter()
                .find(|(k, _)| *k == full)
                .unwrap_or_else(|| panic!("{full} is not in {name}"));
            assert!(
                comment.contains(&range),
                "{name}: {full}: {range} not in '{comment}'"
            );
        }
    }
    // and the scenario's own keys
    for (key, range) in [
        ("road.initial_alpha", rig_sim::ranges::ALPHA),
        ("road.changes.alpha", rig_sim::ranges::ALPHA),
        ("road.changes.at_time_s", rig_sim::ranges::AT_TIME_S),
        ("stop.speed_kmh", rig_sim::ranges::STOP_SPEED_KMH),
        ("stop.time_limit_s", rig_sim::ranges::TIME_LIMIT_S),
        ("stop.locked_for_s", rig_sim::ranges::LOCKED_FOR_S),
    ] {
        let (_, comment) = schema_doc.iter().find(|(k, _)| k == key).unwrap();
        assert!(
            comment.contains(&range.to_string()),
            "{key}: {range} not in '{comment}'"
        );
    }
    assert!(schema.contains(&format!(
        "at_distance_m (m of road surface), {}",
        rig_sim::ranges::AT_DISTANCE_M
    )));
}

/// Scenario keys outside their ranges name the key as written, the value and the range.
#[test]
fn scenario_keys_outside_their_ranges_are_named() {
    let cases: &[(&str, &str)] = &[
        (
            "initial_speed_kmh = 1e300\n[road]\ninitial_alpha = 0.5\n",
            "initial_speed_kmh = 1e300: outside the allowed range (10, 200] (above stop.speed_kmh)",
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[stop]\nlocked_for_s = -1\n",
            "stop.locked_for_s = -1: outside the allowed range [0, 600]",
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_distance_m = 5e-324\nalpha = 1\n[[road.changes]]\nat_distance_m = 1e9\nalpha = 0.5\n",
            "road.changes[1].at_distance_m = 1000000000: outside the allowed range [0, 40000]",
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_time_s = 2\nalpha = 1\n[[road.changes]]\nat_time_s = 1\nalpha = 0.5\n",
            "road.changes[1].at_time_s = 1: outside the allowed range [2, 600] (changes of one trigger kind in the order they occur)",
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant]\nperiod_s = 0.1\n",
            "plant.period_s = 0.1: outside the allowed range [0.00001, 0.01]",
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant.sensors]\nencoder_counts_per_rev = 1\n",
            "plant.sensors.encoder_counts_per_rev = 1: outside the allowed range [256, 1048576]",
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant.noise]\nbrake_torque_std_nm = 5e-324\n",
            "",
        ),
    ];
    for (text, message) in cases {
        if message.is_empty() {
            Scenario::from_toml_str(text, "test.toml", true).unwrap();
            continue;
        }
        assert_eq!(&rejected(text), message, "for: {text}");
    }
    // a rig file's keys are named as written there, with the file's name
    let dir = std::env::temp_dir().join(format!("absrig-rigrange-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("rig.toml"), "[rig]\nlever_length_m = 5e-324\n").unwrap();
    std::fs::write(
        dir.join("s.toml"),
        "rig_file = \"rig.toml\"\n[road]\ninitial_alpha = 0.5\n",
    )
    .unwrap();
    let e = Scenario::from_file(&dir.join("s.toml"))
        .unwrap_err()
        .to_string();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        e,
        "rig.toml: rig.lever_length_m = 5e-324: outside the allowed range [0.05, 2]"
    );
}
