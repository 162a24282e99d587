//! Scenario and rig TOML files: the shipped examples parse to the built-ins; invalid files are
//! rejected with the key, the value and the allowed range.

use rig_sim::{PlantParams, RoadTransition, Scenario};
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
            &["plant.rig.upper_inertia_kg_m2", "-0.01", "(0, 10]"],
        ),
        (
            "[road]\ninitial_alpha = 0.5\n[plant.rig]\nlower_radius_m = 0.0\n",
            &["plant.rig.lower_radius_m", "0", "(0, 1]"],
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
