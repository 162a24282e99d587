//! `absrig estimate`: the documented keys, Fig. 3's convergence from alpha_hat = 0.5 on the
//! three roads (issue 4: alpha_settle_s <= 0.3 s with both encoders), and bad input.

mod common;
use common::{absrig_ok, assert_rejected};

fn estimate(scenario: &str, duty: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["estimate", "--scenario", scenario, "--duty", duty, "--json"];
    args.extend_from_slice(extra);
    let out = absrig_ok(&args);
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn alpha_settles_within_0_3_s_on_every_road() {
    for (scenario, duty, alpha) in [
        ("dry", "1.0", 0.11),
        ("wet", "0.48", 0.5),
        ("frozen", "0.44", 1.0),
    ] {
        let v = estimate(scenario, duty, &[]);
        for key in [
            "version",
            "schema_version",
            "alpha_true_final",
            "alpha_hat_final",
            "alpha_settle_s",
            "mu_hat_abs_err_rms",
            "mu_inst_abs_err_rms",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        let settle = v["alpha_settle_s"].as_f64().expect("settled");
        assert!(settle <= 0.3, "{scenario}: {settle}");
        assert_eq!(v["alpha_true_final"].as_f64().unwrap(), alpha);
        let hat = v["alpha_hat_final"].as_f64().unwrap();
        assert!((hat - alpha).abs() <= 0.05 * alpha, "{scenario}: {hat}");
    }
}

#[test]
fn options_change_the_estimator() {
    let upper = estimate("wet", "0.48", &["--measure", "upper"]);
    assert_eq!(upper["measure"], "upper");
    let pc = estimate("wet", "0.48", &["--model", "point-contact"]);
    assert_eq!(pc["model"], "point-contact");
    // the point-contact model is biased on the lumped plant (ERRATA 3)
    assert!(pc["alpha_hat_final"].as_f64().unwrap() > 0.55);
}

#[test]
fn bad_input_is_rejected() {
    assert_rejected(&["estimate", "--duty", "nan"], &["--duty", "nan"]);
    assert_rejected(
        &["estimate", "--duty", "0.5", "--measure", "left"],
        &["--measure", "left"],
    );
    assert_rejected(
        &["estimate", "--duty", "0.5", "--initial-alpha", "5"],
        &["--initial-alpha", "5"],
    );
    assert_rejected(
        &["estimate", "--duty", "0.5", "--scenario", "mud"],
        &["mud"],
    );
}

#[test]
fn flags_given_win_over_the_scenario_estimator_table() {
    let dir = common::Scratch::new("est-flags");
    let file = dir.join("est.toml");
    std::fs::write(
        &file,
        "[road]\ninitial_alpha = 0.5\n[estimator]\ninitial_alpha = 0.3\nmeasurement = \"upper\"\nmodel = \"point-contact\"\n",
    )
    .unwrap();
    let file = file.to_str().unwrap();
    // without flags the file's values apply
    let v = estimate(file, "0.48", &[]);
    assert_eq!(v["initial_alpha"], 0.3);
    assert_eq!(v["measure"], "upper");
    assert_eq!(v["model"], "point-contact");
    // the flags given on the command line win
    let v = estimate(
        file,
        "0.48",
        &[
            "--initial-alpha",
            "1.5",
            "--measure",
            "both",
            "--model",
            "lumped",
        ],
    );
    assert_eq!(v["initial_alpha"], 1.5);
    assert_eq!(v["measure"], "both");
    assert_eq!(v["model"], "lumped");
    // and the defaults are unchanged without a table
    let v = estimate("wet", "0.48", &[]);
    assert_eq!(v["initial_alpha"], 0.5);
    assert_eq!(v["measure"], "both");
    assert_eq!(v["model"], "lumped");
}
