//! Invalid or infeasible inputs give a clear error naming the key and a non-zero exit.

use std::process::Command;

fn run_with(config: &str) -> (bool, String) {
    let dir = std::env::temp_dir().join(format!("lmi-cli-{}-{}", std::process::id(), config.len()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("c.toml");
    std::fs::write(&path, config).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_lmi_offline"))
        .args([
            "--config",
            path.to_str().unwrap(),
            "--out",
            "-",
            "--json-out",
            "-",
            "--json",
        ])
        .output()
        .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_inputs_are_rejected_by_key() {
    let cases: &[(&str, &[&str])] = &[
        (
            "[polytope]\nspeed_kmh = [50.0, 10.0]\n",
            &["polytope.speed_kmh", "[50, 10]", "non-empty"],
        ),
        (
            "[polytope]\nspeed_kmh = [30.0, 30.0]\n",
            &["polytope.speed_kmh"],
        ),
        (
            "[weights]\nq_diag = [1.0, -1.0, 0.0, 0.0]\n",
            &["weights.q_diag[1]", "-1", "positive semidefinite"],
        ),
        ("[weights]\nr = 0.0\n", &["weights.r", "0"]),
        ("[polytope]\nmu = [0.05, 2.5]\n", &["polytope.mu", "S(mu)"]),
        ("[polytope]\nmu = [0.05, nan]\n", &["polytope.mu", "NaN"]),
        ("[polytope]\nbogus = 1\n", &["bogus"]),
        (
            "[rig]\nupper_inertia_kg_m2 = -1.0\n",
            &["rig.upper_inertia_kg_m2", "-1"],
        ),
    ];
    for (config, needles) in cases {
        let (ok, err) = run_with(config);
        assert!(!ok, "accepted: {config}");
        assert!(!err.contains("panicked"), "{config}: {err}");
        for n in *needles {
            assert!(err.contains(n), "'{n}' not in: {err}");
        }
    }
}

#[test]
fn missing_config_file() {
    let out = Command::new(env!("CARGO_BIN_EXE_lmi_offline"))
        .args([
            "--config",
            "/nonexistent/c.toml",
            "--out",
            "-",
            "--json-out",
            "-",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/c.toml"));
}
