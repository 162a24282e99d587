//! Numeric flags: every one takes a negative number as its value and rejects it through
//! validation, naming the flag, the value and the allowed range (exit status 2).

mod common;
use common::{absrig, absrig_ok};

/// Every numeric flag: the subcommand, the other required flags, the flag.
const NUMERIC_FLAGS: [(&str, &[&str], &str); 6] = [
    ("curves", &["--speed-kmh", "50"], "--alpha"),
    ("curves", &["--alpha", "0.5"], "--speed-kmh"),
    (
        "curves",
        &["--alpha", "0.5", "--speed-kmh", "50"],
        "--points",
    ),
    ("open-loop", &[], "--duty"),
    ("estimate", &[], "--duty"),
    ("estimate", &["--duty", "0.5"], "--initial-alpha"),
];

/// Flags whose value is not a number.
const OTHER_VALUE_FLAGS: [&str; 6] = [
    "--scenario",
    "--controller",
    "--csv",
    "--mcap",
    "--measure",
    "--model",
];

/// Usage error (status 2), no panic, nothing on stdout, and stderr names every needle.
#[track_caller]
fn assert_usage_error(args: &[&str], needles: &[&str]) -> String {
    let out = absrig(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for needle in needles {
        assert!(err.contains(needle), "{args:?}: '{needle}' not in: {err}");
    }
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
    err
}

fn args<'a>(command: &'a str, others: &[&'a str], flag: &'a str, value: &'a str) -> Vec<&'a str> {
    let mut v = vec![command];
    v.extend_from_slice(others);
    v.extend([flag, value]);
    v
}

#[test]
fn the_list_of_numeric_flags_is_complete() {
    for command in ["curves", "open-loop", "estimate", "run", "compare"] {
        let out = absrig_ok(&[command, "--help"]);
        let help = String::from_utf8(out.stdout).unwrap();
        for line in help.lines() {
            let mut words = line.split_whitespace();
            let (Some(flag), Some(value)) = (words.next(), words.next()) else {
                continue;
            };
            if !flag.starts_with("--") || !value.starts_with('<') {
                continue;
            }
            assert!(
                OTHER_VALUE_FLAGS.contains(&flag)
                    || NUMERIC_FLAGS
                        .iter()
                        .any(|(c, _, f)| *c == command && *f == flag),
                "{command} {flag} is not in NUMERIC_FLAGS"
            );
        }
    }
}

#[test]
fn a_negative_number_reaches_validation_for_every_numeric_flag() {
    for (command, others, flag) in NUMERIC_FLAGS {
        for value in ["-1", "-0.5", "-1e300"] {
            assert_usage_error(
                &args(command, others, flag, value),
                &[flag, &format!("'{value}'"), "allowed range"],
            );
        }
    }
}

#[test]
fn points_name_their_range() {
    let base = ["curves", "--alpha", "0.5", "--speed-kmh", "50", "--points"];
    for (value, needle) in [
        ("-1", "-1 is outside the allowed range [2, 100001]"),
        ("1", "1 is outside the allowed range [2, 100001]"),
        ("100002", "100002 is outside the allowed range [2, 100001]"),
        (
            "1.5",
            "'1.5' is not a whole number (allowed range [2, 100001])",
        ),
        ("many", "'many' is not a number"),
    ] {
        let mut a = base.to_vec();
        a.push(value);
        assert_usage_error(&a, &["--points", needle]);
    }
}

#[test]
fn speed_has_a_plausible_lower_bound() {
    let curve = |speed: &str| {
        let out = absrig_ok(&[
            "curves",
            "--alpha",
            "0.5",
            "--speed-kmh",
            speed,
            "--points",
            "11",
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["mu"].as_array().unwrap()[2].as_f64().unwrap()
    };
    // the lowest speed allowed still gives the low-speed curve, not zero
    let slow = curve("0.1");
    assert!((0.15..0.25).contains(&slow), "mu(0.2) at 0.1 km/h: {slow}");
    // below it (5e-324 km/h underflows to 0 m/s, mu = 0 everywhere) is rejected
    for value in ["5e-324", "1e-300", "0.05", "0.0999", "0", "-0"] {
        assert_usage_error(
            &["curves", "--alpha", "0.5", "--speed-kmh", value],
            &[
                "--speed-kmh",
                &format!("'{value}'"),
                "allowed range [0.1, 200]",
            ],
        );
    }
}

/// The longest run of consecutive digits in `text`.
fn longest_digit_run(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

#[test]
fn very_large_and_tiny_numbers_are_printed_short() {
    for (args, needle) in [
        (
            &["curves", "--alpha", "0.5", "--speed-kmh", "1e300"][..],
            "1e300 is outside the allowed range [0.1, 200]",
        ),
        (
            &["curves", "--alpha", "1e-300", "--speed-kmh", "50"],
            "1e-300 is outside the allowed range [0.05, 2]",
        ),
        (
            &["curves", "--alpha", "-1.5e200", "--speed-kmh", "50"],
            "-1.5e200 is outside the allowed range [0.05, 2]",
        ),
        (
            &["open-loop", "--duty", "1e300"],
            "1e300 is outside the allowed range [0, 1]",
        ),
        (
            &[
                "curves",
                "--alpha",
                "0.5",
                "--speed-kmh",
                "50",
                "--points",
                "1e300",
            ],
            "1e300 is outside the allowed range [2, 100001]",
        ),
        (
            &[
                "curves",
                "--alpha",
                "0.5",
                "--speed-kmh",
                "50",
                "--points",
                &"9".repeat(60),
            ],
            "1e60 is outside the allowed range [2, 100001]",
        ),
    ] {
        let err = assert_usage_error(args, &[needle]);
        // the value as typed is echoed by clap; the message itself is short
        let typed = args.last().unwrap().len();
        assert!(longest_digit_run(&err) <= typed.max(6), "{args:?}: {err}");
    }
    // a tiny duty is valid, and the text summaries print it as typed
    for args in [
        &["open-loop", "--scenario", "dry", "--duty", "5e-324"][..],
        &["estimate", "--scenario", "dry", "--duty", "5e-324"],
    ] {
        let out = absrig_ok(args);
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains("duty 5e-324"), "{args:?}: {text}");
        assert!(longest_digit_run(&text) < 20, "{args:?}: {text}");
    }
}
