//! The log's metadata records and its attachment, built without I/O: what a reader needs to
//! rebuild the run from the file alone.
//!
//! MCAP metadata records are named maps of strings. A log holds (names and keys are the
//! constants of [`names`] and [`keys`]):
//!
//! | record | keys |
//! |---|---|
//! | `absrig.run` | `program_version`, `git_describe` (if given), `scenario_name`, `scenario_origin` (if given), `controller`, `period_s`, `period_ns`, `time_base`, `gain_table_fnv1a64`, `pacing`, `stop_conditions` (JSON) |
//! | `absrig.scenario` | `as_written` (the scenario file's text, if given), `resolved_toml` (the resolved `rig_sim::Scenario` as TOML) |
//! | `absrig.plant` | `params_json` (`rig_sim::PlantParams` as JSON) |
//! | `absrig.controller` | `name`, `params_json` (`abs_rt::controller::ControllerParams` as JSON) |
//! | `absrig.estimator` | `params_json` (`abs_rt::EstimatorParams` as JSON, where an estimator runs) |
//! | `absrig.summary` | `summary_json` (`rig_loop::RunSummary` as JSON, closed loop only), `stop_reason`, `last_tick` (written at the end of the run) |
//!
//! Reals in these JSON strings are written by `serde_json` in shortest round-trip form, so
//! the parameters deserialize back to the same bits (abs_rt's and ukf's `serde` features;
//! a non-finite parameter would read back as `null`: validated parameters are finite).
//!
//! The gain table JSON (`crates/lmi_offline/gains/gain_table.json`, compiled in) is attached
//! as [`GAIN_TABLE_NAME`]; `gain_table_fnv1a64` is the FNV-1a 64-bit hash ([`fnv1a64`]) of
//! exactly those bytes, as 16 lowercase hex digits.

use std::collections::BTreeMap;

use mcap::records::Metadata;
use rig_loop::{RunFinish, RunStart};

use crate::LogError;
use crate::encode::period_ns;

/// Names of the metadata records.
pub mod names {
    /// Program, scenario name, controller name, period, time base, gain table hash.
    pub const RUN: &str = "absrig.run";
    /// The scenario as written and as resolved.
    pub const SCENARIO: &str = "absrig.scenario";
    /// The plant's parameters.
    pub const PLANT: &str = "absrig.plant";
    /// The controller's name and parameters.
    pub const CONTROLLER: &str = "absrig.controller";
    /// The road estimator's parameters.
    pub const ESTIMATOR: &str = "absrig.estimator";
    /// How the run ended (written after the last tick).
    pub const SUMMARY: &str = "absrig.summary";
}

/// Keys of the metadata records.
pub mod keys {
    /// The program's version (given by the caller).
    pub const PROGRAM_VERSION: &str = "program_version";
    /// `git describe` of the program's source (given by the caller).
    pub const GIT_DESCRIBE: &str = "git_describe";
    /// The scenario's `name`.
    pub const SCENARIO_NAME: &str = "scenario_name";
    /// Where the scenario came from: a built-in name or a file path (given by the caller).
    pub const SCENARIO_ORIGIN: &str = "scenario_origin";
    /// The controller's command-line name (`gs`, `oracle`, ...).
    pub const CONTROLLER: &str = "controller";
    /// The control period T (s), shortest round-trip form.
    pub const PERIOD_S: &str = "period_s";
    /// The control period T rounded to whole nanoseconds.
    pub const PERIOD_NS: &str = "period_ns";
    /// How log times are defined (a sentence).
    pub const TIME_BASE: &str = "time_base";
    /// FNV-1a 64 of the gain table JSON, 16 lowercase hex digits.
    pub const GAIN_TABLE_FNV1A64: &str = "gain_table_fnv1a64";
    /// The clock policy (`AsFastAsPossible`, `WallClock`).
    pub const PACING: &str = "pacing";
    /// The stop conditions in force, as JSON (`stop_speed_m_s`, `time_limit_s`,
    /// `locked_for_s`).
    pub const STOP_CONDITIONS: &str = "stop_conditions";
    /// The scenario file's text, as given by the caller.
    pub const AS_WRITTEN: &str = "as_written";
    /// The resolved scenario as TOML.
    pub const RESOLVED_TOML: &str = "resolved_toml";
    /// Parameters as JSON.
    pub const PARAMS_JSON: &str = "params_json";
    /// The controller's name.
    pub const NAME: &str = "name";
    /// The run summary as JSON.
    pub const SUMMARY_JSON: &str = "summary_json";
    /// The stop reason (`below-stop-speed`, `locked`, `time-limit`).
    pub const STOP_REASON: &str = "stop_reason";
    /// The tick of the last record.
    pub const LAST_TICK: &str = "last_tick";
}

/// The sentence stored under [`keys::TIME_BASE`].
pub const TIME_BASE: &str = "log_time = publish_time = tick * period_ns: simulation time since \
    brake onset in ns (the sample of tick k is the state at k * T), the same on every channel \
    for one tick, never the wall clock";

/// Attachment name of the gain table.
pub const GAIN_TABLE_NAME: &str = "gain_table.json";

/// Media type of the gain table attachment.
pub const GAIN_TABLE_MEDIA_TYPE: &str = "application/json";

/// The gain table JSON that `abs_rt`'s compiled gain table was generated from
/// (`crates/lmi_offline/gains/gain_table.json`).
pub const GAIN_TABLE_JSON: &[u8] = include_bytes!("../../lmi_offline/gains/gain_table.json");

/// What the caller knows about the run that the engine does not: the program and where the
/// scenario came from.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunInfo {
    /// The program's version, e.g. `env!("CARGO_PKG_VERSION")` of the binary.
    pub program_version: String,
    /// `git describe --always --dirty` of the source, where known.
    pub git_describe: Option<String>,
    /// Where the scenario came from: a built-in name or the file's path.
    pub scenario_origin: Option<String>,
    /// The scenario file's text as written (`None` for a built-in scenario).
    pub scenario_text: Option<String>,
}

/// FNV-1a, 64 bits (offset basis `0xcbf29ce484222325`, prime `0x100000001b3`).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// [`fnv1a64`] of [`GAIN_TABLE_JSON`] as stored under [`keys::GAIN_TABLE_FNV1A64`].
pub fn gain_table_hash() -> String {
    format!("{:016x}", fnv1a64(GAIN_TABLE_JSON))
}

/// The gain table attachment (log and create time 0: it holds for the whole run).
pub fn gain_table_attachment() -> mcap::Attachment<'static> {
    mcap::Attachment {
        log_time: 0,
        create_time: 0,
        name: GAIN_TABLE_NAME.into(),
        media_type: GAIN_TABLE_MEDIA_TYPE.into(),
        data: GAIN_TABLE_JSON.into(),
    }
}

/// The metadata of a run's start and its period in ns.
#[derive(Debug, Clone, PartialEq)]
pub struct StartMetadata {
    /// The control period rounded to whole nanoseconds.
    pub period_ns: u64,
    /// The records, in the order of the table above (`absrig.summary` excepted).
    pub records: Vec<Metadata>,
}

/// Builds the start metadata of a run from what the engine gives its observers and what the
/// caller knows.
///
/// # Errors
/// [`LogError::Encode`] if a parameter set cannot be serialized (TOML refuses a value).
pub fn start_metadata(start: &RunStart<'_>, info: &RunInfo) -> Result<StartMetadata, LogError> {
    let ns = period_ns(start.period_s);
    let mut run: BTreeMap<String, String> = BTreeMap::new();
    run.insert(keys::PROGRAM_VERSION.into(), info.program_version.clone());
    insert_some(&mut run, keys::GIT_DESCRIBE, info.git_describe.as_ref());
    insert_some(
        &mut run,
        keys::SCENARIO_ORIGIN,
        info.scenario_origin.as_ref(),
    );
    if let Some(s) = start.scenario {
        run.insert(keys::SCENARIO_NAME.into(), s.name.clone());
    }
    if let Some(c) = start.controller {
        run.insert(keys::CONTROLLER.into(), c.kind.name().into());
    }
    run.insert(keys::PERIOD_S.into(), start.period_s.to_string());
    run.insert(keys::PERIOD_NS.into(), ns.to_string());
    run.insert(keys::TIME_BASE.into(), TIME_BASE.into());
    run.insert(keys::GAIN_TABLE_FNV1A64.into(), gain_table_hash());
    if let Some(o) = start.options {
        run.insert(keys::PACING.into(), format!("{:?}", o.pacing));
    }
    if let Some(stop) = start.stop {
        let stop = serde_json::json!({
            "stop_speed_m_s": stop.stop_speed_m_s,
            "time_limit_s": stop.time_limit_s,
            "locked_for_s": stop.locked_for_s,
        });
        run.insert(keys::STOP_CONDITIONS.into(), stop.to_string());
    }
    let mut records = vec![record(names::RUN, run)];

    let mut scenario: BTreeMap<String, String> = BTreeMap::new();
    insert_some(&mut scenario, keys::AS_WRITTEN, info.scenario_text.as_ref());
    if let Some(s) = start.scenario {
        let toml = toml::to_string(s).map_err(|e| encode_error("the resolved scenario", e))?;
        scenario.insert(keys::RESOLVED_TOML.into(), toml);
        let plant = json("the plant parameters", &s.plant)?;
        records.push(record(names::PLANT, [(keys::PARAMS_JSON, plant)]));
    }
    if !scenario.is_empty() {
        records.insert(1, record(names::SCENARIO, scenario));
    }
    if let Some(c) = start.controller {
        let params = json("the controller parameters", c)?;
        records.push(record(
            names::CONTROLLER,
            [
                (keys::NAME, c.kind.name().to_string()),
                (keys::PARAMS_JSON, params),
            ],
        ));
    }
    if let Some(e) = start.estimator {
        let params = json("the estimator parameters", e)?;
        records.push(record(names::ESTIMATOR, [(keys::PARAMS_JSON, params)]));
    }
    Ok(StartMetadata {
        period_ns: ns,
        records,
    })
}

/// The `absrig.summary` record of a run's end.
///
/// # Errors
/// [`LogError::Encode`] if the summary cannot be serialized.
pub fn finish_metadata(finish: &RunFinish<'_>) -> Result<Metadata, LogError> {
    let mut map: BTreeMap<String, String> = BTreeMap::new();
    map.insert(keys::STOP_REASON.into(), finish.reason.name().into());
    map.insert(keys::LAST_TICK.into(), finish.last.tick.to_string());
    if let Some(s) = finish.summary {
        map.insert(keys::SUMMARY_JSON.into(), json("the run summary", s)?);
    }
    Ok(record(names::SUMMARY, map))
}

fn record<K: Into<String>>(name: &str, entries: impl IntoIterator<Item = (K, String)>) -> Metadata {
    Metadata {
        name: name.into(),
        metadata: entries.into_iter().map(|(k, v)| (k.into(), v)).collect(),
    }
}

fn insert_some(map: &mut BTreeMap<String, String>, key: &str, value: Option<&String>) {
    if let Some(v) = value {
        map.insert(key.into(), v.clone());
    }
}

fn json(what: &'static str, value: &impl serde::Serialize) -> Result<String, LogError> {
    serde_json::to_string(value).map_err(|e| encode_error(what, e))
}

fn encode_error(what: &'static str, e: impl std::fmt::Display) -> LogError {
    LogError::Encode {
        what,
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_matches_the_reference_vectors() {
        // from the FNV reference test suite
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
        assert_eq!(gain_table_hash().len(), 16);
    }
}
