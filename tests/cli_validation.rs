//! Scenario files are checked against plausible physical ranges, and what a user wrote is
//! said back in their terms (issue "No silent failures"): each test failed on the code before
//! the fix.

mod common;
use common::{Scratch, absrig};

/// `absrig run --scenario <file with toml> --json`: (exit code, stdout, stderr).
fn run_file(
    dir: &Scratch,
    name: &str,
    toml: &str,
    extra: &[&str],
) -> (Option<i32>, String, String) {
    let file = dir.join(name);
    std::fs::write(&file, toml).unwrap();
    let mut args = vec!["run", "--scenario", file.to_str().unwrap(), "--json"];
    args.extend(extra);
    let out = absrig(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{name} panicked: {err}");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        err,
    )
}

/// Exit 1 and an error that names every needle.
#[track_caller]
fn assert_refused(dir: &Scratch, toml: &str, needles: &[&str]) -> String {
    let (code, stdout, err) = run_file(dir, "refused.toml", toml, &[]);
    assert_eq!(code, Some(1), "{toml}: accepted: {stdout}{err}");
    for needle in needles {
        assert!(err.contains(needle), "{toml}: '{needle}' not in: {err}");
    }
    err
}

/// Very large or tiny numbers were printed as 300-880-digit decimals, and a 5 MB one-line
/// file echoed 10 MB to stderr: numbers print in their shortest form, echoed input is cut.
#[test]
fn numbers_are_short_and_echoed_input_is_cut() {
    let dir = Scratch::new("val-short");
    let err = assert_refused(
        &dir,
        "[road]\ninitial_alpha = 0.5\n[plant.rig]\nlever_length_m = 1e300\n",
        &["plant.rig.lever_length_m = 1e300"],
    );
    assert!(err.len() < 200, "{err}");
    let err = assert_refused(
        &dir,
        "[road]\ninitial_alpha = 5e-324\n",
        &["road.initial_alpha = 5e-324"],
    );
    assert!(err.len() < 200, "{err}");
    // a 5 MB line: the parser's echo of it is cut
    let long = "9".repeat(5_000_000);
    let err = assert_refused(
        &dir,
        &format!("initial_speed_kmh = 50 {long}\n[road]\ninitial_alpha = 0.5\n"),
        &["refused.toml", "…"],
    );
    assert!(err.len() < 2000, "{} bytes", err.len());
    let err = assert_refused(
        &dir,
        &format!("[road]\ninitial_alpha = 0.5\n[estimator]\nmeasurement = \"{long}\"\n"),
        &["estimator.measurement", "…"],
    );
    assert!(err.len() < 2000, "{} bytes", err.len());
    let err = assert_refused(
        &dir,
        &format!("controller = \"{long}\"\n[road]\ninitial_alpha = 0.5\n"),
        &["controller", "…"],
    );
    assert!(err.len() < 2000, "{} bytes", err.len());
    let err = assert_refused(
        &dir,
        "[road]\ninitial_alpha = 0.5\n[estimator]\nmeasurement = 1e300\n",
        &["estimator.measurement = 1e300"],
    );
    assert!(err.len() < 200, "{err}");
}
