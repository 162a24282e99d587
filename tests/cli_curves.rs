//! `absrig curves`: output keys, agreement with the library, and bad input.

mod common;
use common::{absrig, absrig_ok, assert_rejected};

#[test]
fn json_has_the_documented_keys_and_table2_value() {
    let out = absrig_ok(&[
        "curves",
        "--alpha",
        "0.5",
        "--speed-kmh",
        "50",
        "--points",
        "11",
        "--json",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "one JSON object on one line");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "version",
        "schema_version",
        "lambda",
        "mu",
        "peak_lambda",
        "peak_mu",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let lambda = v["lambda"].as_array().unwrap();
    let mu = v["mu"].as_array().unwrap();
    assert_eq!(lambda.len(), 11);
    assert_eq!(mu.len(), 11);
    assert!((lambda[2].as_f64().unwrap() - 0.2).abs() < 1e-12);
    assert!((mu[2].as_f64().unwrap() - 0.17).abs() < 0.01);
    let peak = v["peak_mu"].as_f64().unwrap();
    assert!(mu.iter().all(|m| m.as_f64().unwrap() <= peak + 1e-12));
    assert_eq!(v["version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn text_output_names_the_peak() {
    let out = absrig(&["curves", "--alpha", "1.0", "--speed-kmh", "50"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("peak: mu ="), "{text}");
}

#[test]
fn bad_input_is_rejected_with_the_flag_and_value() {
    assert_rejected(
        &["curves", "--alpha", "nan", "--speed-kmh", "50"],
        &["--alpha", "nan"],
    );
    assert_rejected(
        &["curves", "--alpha", "inf", "--speed-kmh", "50"],
        &["--alpha", "inf"],
    );
    assert_rejected(
        &["curves", "--alpha", "0.5", "--speed-kmh", "-5"],
        &["--speed-kmh", "-5", "outside"],
    );
    assert_rejected(
        &["curves", "--alpha", "7", "--speed-kmh", "50"],
        &["--alpha", "7", "outside"],
    );
    assert_rejected(
        &["curves", "--alpha", "0.01", "--speed-kmh", "50"],
        &["--alpha", "0.01"],
    );
    assert_rejected(
        &["curves", "--alpha", "0.5", "--speed-kmh", "50", "--bogus"],
        &["--bogus"],
    );
    assert_rejected(&["curves", "--speed-kmh", "50"], &["--alpha"]);
    assert_rejected(
        &[
            "curves",
            "--alpha",
            "0.5",
            "--speed-kmh",
            "50",
            "--points",
            "1",
        ],
        &["--points", "1"],
    );
}
