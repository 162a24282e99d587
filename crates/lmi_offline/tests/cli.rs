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

#[test]
fn export_sdp_writes_the_problem_in_sdpa_sparse_format() {
    let dir = std::env::temp_dir().join(format!("lmi-cli-sdpa-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lmi.dat-s");
    let out = Command::new(env!("CARGO_BIN_EXE_lmi_offline"))
        .args(["--out", "-", "--json-out", "-", "--export-sdp"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with('"'), "comment line: {}", lines[0]);
    // 40 decision variables; (31), (30), (32) at each of the 64 vertices: 9x9, 3x3, 6x6
    assert_eq!(lines[1], "40");
    assert_eq!(lines[2], "192");
    assert_eq!(lines[3], vec!["9 3 6"; 64].join(" "));
    // cost: trace(W), the diagonal entries of the packed W (the last 6 variables)
    let cost: Vec<f64> = lines[4].split(' ').map(|t| t.parse().unwrap()).collect();
    let mut trace_w = vec![0.0; 40];
    for k in [34, 36, 39] {
        trace_w[k] = 1.0;
    }
    assert_eq!(cost, trace_w);
    let sizes = [9, 3, 6];
    for line in &lines[5..] {
        let f: Vec<&str> = line.split(' ').collect();
        assert_eq!(f.len(), 5, "{line}");
        let [m, b, i, j]: [usize; 4] = core::array::from_fn(|k| f[k].parse().unwrap());
        let value: f64 = f[4].parse().unwrap();
        assert!(m <= 40 && (1..=192).contains(&b), "{line}");
        assert!(1 <= i && i <= j && j <= sizes[(b - 1) % 3], "{line}");
        assert!(value != 0.0 && value.is_finite(), "{line}");
    }
}
