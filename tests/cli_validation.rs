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

/// Finite but absurd parameters gave `null` (NaN) figures with exit 0 (or 3): each is now
/// refused, naming the key as written, the value in its shortest form and the allowed range.
#[test]
fn absurd_parameters_are_refused_with_key_value_and_range() {
    let dir = Scratch::new("val-absurd");
    let cases = [
        (
            "[plant.friction.lugre]\nsigma2_s_per_m = 1e300\n",
            "plant.friction.lugre.sigma2_s_per_m = 1e300: outside the allowed range [0, 0.1]",
        ),
        (
            "[plant.friction.lugre]\nsigma1_s_per_m = 1e300\n",
            "plant.friction.lugre.sigma1_s_per_m = 1e300: outside the allowed range [0, 50]",
        ),
        (
            "[plant.rig]\nlever_length_m = 5e-324\n",
            "plant.rig.lever_length_m = 5e-324: outside the allowed range [0.05, 2]",
        ),
        (
            "[plant.rig]\nlower_inertia_kg_m2 = 5e-324\n",
            "plant.rig.lower_inertia_kg_m2 = 5e-324: outside the allowed range [0.0001, 1]",
        ),
        (
            "[plant.rig]\nlower_radius_m = 5e-324\n",
            "plant.rig.lower_radius_m = 5e-324: outside the allowed range [0.01, 1]",
        ),
        (
            "[plant.actuator]\nrate_per_s = 1e300\n",
            "plant.actuator.rate_per_s = 1e300: outside the allowed range [1, 10000]",
        ),
        (
            "[plant.friction.lugre]\nstribeck_exponent = 1e-300\n",
            "plant.friction.lugre.stribeck_exponent = 1e-300: outside the allowed range [0.1, 5]",
        ),
        (
            "[[road.changes]]\nat_time_s = 1e300\nalpha = 1.0\n",
            "road.changes[0].at_time_s = 1e300: outside the allowed range [0, 600]",
        ),
    ];
    for (table, message) in cases {
        let toml = format!("[road]\ninitial_alpha = 0.5\n{table}");
        let err = assert_refused(&dir, &toml, &[message]);
        assert!(err.len() < 300, "{err}");
    }
}

/// `[estimator.rig]` goes through the plant's range checks and names the key as written
/// (`lever_angle_deg = 95` was `estimator parameter rig.lever_angle_deg = 95 is out of range`;
/// a subnormal radius was accepted).
#[test]
fn estimator_rig_keys_are_checked_like_the_plants() {
    let dir = Scratch::new("val-estimator");
    assert_refused(
        &dir,
        "[road]\ninitial_alpha = 0.5\n[estimator.rig]\nlever_angle_deg = 95\n",
        &["estimator.rig.lever_angle_deg = 95: outside the allowed range [1, 89]"],
    );
    assert_refused(
        &dir,
        "[road]\ninitial_alpha = 0.5\n[estimator.rig]\nlower_radius_m = 5e-324\n",
        &["estimator.rig.lower_radius_m = 5e-324: outside the allowed range [0.01, 1]"],
    );
    assert_refused(
        &dir,
        "[road]\ninitial_alpha = 0.5\n[estimator]\nperiod_s = 1e300\n",
        &["estimator.period_s = 1e300: outside the allowed range"],
    );
}

/// A time-triggered change followed by a distance-triggered one: each happens at its own
/// trigger, in the order they occur (5 m at about 0.36 s, then 0.5 s), and the true alpha
/// stays within the profile's alphas (it went to -0.2).
#[test]
fn mixed_road_triggers_happen_in_the_order_they_occur() {
    let dir = Scratch::new("val-mixed");
    let csv = dir.join("mixed.csv");
    let (code, stdout, err) = run_file(
        &dir,
        "mixed.toml",
        "[road]\ninitial_alpha = 0.5\n\
         [[road.changes]]\nat_time_s = 0.5\nalpha = 1.0\n\
         [[road.changes]]\nat_distance_m = 5.0\nalpha = 0.3\n",
        &["--csv", csv.to_str().unwrap()],
    );
    assert_eq!(code, Some(0), "{err}");
    let summary: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["alpha_true_final"], 1.0, "{summary}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t_col, a_col) = (col("time_s"), col("alpha_true"));
    let mut seen_03 = None;
    for line in lines {
        let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (t, alpha) = (row[t_col], row[a_col]);
        assert!((0.3..=1.0).contains(&alpha), "alpha_true {alpha} at {t} s");
        if alpha == 0.3 && seen_03.is_none() {
            seen_03 = Some(t);
        }
    }
    let t = seen_03.expect("the distance-triggered change happened");
    assert!(t > 0.3 && t < 0.5, "alpha 0.3 from {t} s");
}

/// `road.initial_alpha = 0.05`, the documented minimum, was refused by an error about
/// `rig.lever_angle_deg = 65.61`: the message now starts from the road and explains the
/// coupling with the lever, with the smallest alpha this rig accepts.
#[test]
fn the_grippiest_road_names_the_road_and_the_lever() {
    let dir = Scratch::new("val-alpha");
    let err = assert_refused(
        &dir,
        "[road]\ninitial_alpha = 0.05\n",
        &[
            "road.initial_alpha = 0.05",
            "plant.rig.lever_angle_deg = 65.61",
            "Eq. (8)",
            "use alpha >= 0.0545",
        ],
    );
    assert!(!err.contains("rig.lever_angle_deg = 65.61:"), "{err}");
    // a change is named by its key
    assert_refused(
        &dir,
        "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_distance_m = 3.0\nalpha = 0.05\n",
        &["road.changes[0].alpha = 0.05", "use alpha >= 0.0545"],
    );
    // the smallest alpha it proposes is accepted
    let (code, _, err) = run_file(
        &dir,
        "ok.toml",
        "[road]\ninitial_alpha = 0.0545\n[stop]\ntime_limit_s = 0.3\n",
        &[],
    );
    assert_eq!(code, Some(0), "{err}");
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
