//! Regenerating the gain table from the checked-in config reproduces the checked-in export
//! (gamma to 1e-6 relative, the verification figures), and the generated Rust table matches.
//! The synthesis sets OpenBLAS to one thread itself (`lmi_offline::set_blas_threads`), so
//! `OPENBLAS_NUM_THREADS` does not matter; tests/threads.rs checks that, byte for byte.

use lmi_offline::{Mode, config_hash, load_config, synthesize, verify};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn regeneration_reproduces_the_checked_in_table() {
    if let Some(why) = lmi_offline::table_kernels_mismatch() {
        eprintln!("not compared: {why}");
        return;
    }
    let config = load_config(&root().join("config/default.toml")).unwrap();
    let text = std::fs::read_to_string(root().join("gains/gain_table.json")).unwrap();
    let saved: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        saved["config_hash"],
        config_hash(&config),
        "config changed: regenerate the table"
    );
    assert_eq!(saved["vertices"], lmi_offline::VERTICES);

    let s = synthesize(&config, Mode::Scheduled).unwrap();
    let g_saved = saved["gamma"].as_f64().unwrap();
    assert!(
        (s.gamma - g_saved).abs() <= 1e-6 * g_saved,
        "gamma {} vs {}",
        s.gamma,
        g_saved
    );
    assert_eq!(saved["status"], "Solved");

    let q = synthesize(&config, Mode::Quadratic).unwrap();
    let gq_saved = saved["gamma_quadratic"].as_f64().unwrap();
    assert!((q.gamma - gq_saved).abs() <= 1e-6 * gq_saved);
    // a parameter-dependent Lyapunov matrix can only do better than a constant one
    assert!(s.gamma <= q.gamma * (1.0 + 1e-6));

    let v = verify(&config, &s).unwrap();
    let sv = &saved["verification"];
    let eps = config.weights.eps;
    assert!(
        v.min_vertex_margin <= -eps,
        "margin {}",
        v.min_vertex_margin
    );
    let close = |a: f64, key: &str| {
        let b = sv[key].as_f64().unwrap();
        assert!(
            (a - b).abs() <= 1e-4 * b.abs().max(1e-6),
            "{key}: {a} vs {b}"
        );
    };
    close(v.min_vertex_margin, "min_vertex_margin");
    close(v.grid_worst_decrease, "grid_worst_decrease");
    close(v.grid_worst_pole, "grid_worst_pole");
    close(v.grid_worst_damping_with_lag, "grid_worst_damping_with_lag");
    close(v.full_worst_pole, "full_worst_pole");
    assert!(v.grid_points >= 100_000);
    assert!(v.grid_worst_decrease < 0.0 && v.grid_worst_pole < 0.0);
    assert!(
        v.grid_worst_damping_with_lag >= 0.5,
        "damping {}",
        v.grid_worst_damping_with_lag
    );

    // the per-vertex decision matrices of the export are the regenerated ones
    let model = config.model().unwrap();
    for (p, entry) in saved["vertex_data"].as_array().unwrap().iter().enumerate() {
        let theta = model.bounds.vertex(p);
        let (x11, y1) = lmi_offline::physical_decision(&s, &model, theta[0], theta[2]);
        for k in 0..9 {
            let a = x11[(k / 3, k % 3)];
            let b = entry["x11"][k].as_f64().unwrap();
            assert!(
                (a - b).abs() <= 1e-6 * x11.norm(),
                "vertex {p} X11[{k}]: {a} vs {b}"
            );
        }
        for k in 0..3 {
            let b = entry["y1"][k].as_f64().unwrap();
            assert!(
                (y1[k] - b).abs() <= 1e-6 * y1.norm(),
                "vertex {p} Y1[{k}]: {} vs {b}",
                y1[k]
            );
        }
    }
    // the Rust table abs_rt includes was generated from the same export
    let rust = std::fs::read_to_string(root().join("../abs_rt/src/gain_table.rs")).unwrap();
    assert!(rust.contains(&format!(
        "pub const CONFIG_HASH: &str = \"{}\";",
        config_hash(&config)
    )));
    assert!(rust.contains(&format!("pub const GAMMA: f64 = {:e};", g_saved)));
}

/// The kernel check the comparisons above depend on reads OpenBLAS's own name.
#[test]
fn openblas_names_its_kernels() {
    let name = lmi_offline::blas_core_name();
    assert!(!name.is_empty() && name.is_ascii(), "{name:?}");
}
