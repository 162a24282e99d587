//! The shared shape of JSON reports: the header every report starts with, and the number
//! formats of messages and text summaries.

use serde::Serialize;

/// Every `--json` report starts with these keys. Each command's keys are described by a JSON
/// Schema, `schemas/<command>.schema.json`, which the tests check the real outputs against.
///
/// The rule: `schema_version` is bumped when a key is removed, renamed, or changes meaning
/// or type (a consumer must check it); `schema_minor` is bumped when keys are added, and
/// reset to 0 with a new `schema_version` (a consumer may ignore keys it does not know).
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// absrig's version ([`crate::VERSION`]).
    pub version: &'static str,
    /// Version of this report's key set: changed or removed keys.
    pub schema_version: u32,
    /// Keys added since `schema_version` was last bumped.
    pub schema_minor: u32,
    /// Subcommand that produced the report.
    pub command: &'static str,
}

/// `schema_minor` of each command's report (see [`Header`]): `run` added `stop_reason`,
/// `stop_speed_kmh`, `slip_window_ticks`, `mismatches` and `warnings` (1), then `log_path`,
/// `log_dropped` and `log_lost` (2), then `law_invalid_ticks`, `longest_release_s` and
/// `supervised` (3); `compare` added `scenarios[].reachability` and `checks[].status` (1),
/// then the runs' keys of `run`'s minor 3 (2), then `scenarios[].ranking` (3).
fn schema_minor(command: &str) -> u32 {
    match command {
        "run" => 3,
        "compare" => 3,
        "replay" | "log-info" => 1,
        _ => 0,
    }
}

impl Header {
    /// Header for `command` with its schema version.
    pub fn new(command: &'static str, schema_version: u32) -> Self {
        Self {
            version: crate::VERSION,
            schema_version,
            schema_minor: schema_minor(command),
            command,
        }
    }
}

/// A number in its shortest form for messages and text summaries ([`rig_loop::fmt::number`],
/// the one rule the engine's messages use too).
pub fn fmt_number(x: f64) -> String {
    rig_loop::fmt::number(x)
}

/// `x` with `decimals` digits after the point, as `{:.N}` prints it, or `n/a` for NaN (a
/// figure without a value, `null` in the JSON).
pub fn fmt_fixed(x: f64, decimals: usize) -> String {
    if x.is_nan() {
        "n/a".to_string()
    } else {
        format!("{x:.decimals$}")
    }
}

#[cfg(test)]
mod tests {
    use super::{fmt_fixed, fmt_number};

    #[test]
    fn numbers_are_short() {
        for (x, text) in [
            (0.0, "0"),
            (-0.0, "-0"),
            (0.25, "0.25"),
            (200.0, "200"),
            (-1.5, "-1.5"),
            (1e-6, "0.000001"),
            (9.99e-7, "9.99e-7"),
            (5e-324, "5e-324"),
            (1e300, "1e300"),
            (-1.5e200, "-1.5e200"),
            (1e16, "1e16"),
            (9999999999999998.0, "9999999999999998"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "NaN"),
        ] {
            assert_eq!(fmt_number(x), text);
        }
        assert_eq!(fmt_fixed(0.00059, 4), "0.0006");
        assert_eq!(fmt_fixed(f64::NAN, 4), "n/a");
    }
}
