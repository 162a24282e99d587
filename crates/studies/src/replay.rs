//! Log replay verification (`absrig replay FILE.mcap`): re-runs the controller on the inputs
//! a log holds (`/abs/input`, the samples as they reached the controller, after any link)
//! with the parameters it holds (`absrig.controller` / `params_json`), and checks that every
//! output the log holds (`/abs/control`, `/abs/schedule`, `/abs/estimator`: every field of
//! the telemetry table in those channels that the log has) is the same, bit for bit.
//!
//! JSON (schema 1): `version`, `schema_version`, `schema_minor`, `command` = "replay",
//! `file`, `scenario`, `controller`, `finalized` (the log has its summary and footer),
//! `damaged` (what is wrong with a damaged log and where, `null` for one complete or only cut
//! short; schema minor 1),
//! `gain_table_matches` (the log's gain table is this program's), `ticks`, `steps` (controller
//! steps replayed), `compared` (field values compared), `mismatches`, `first_mismatch`
//! (`{tick, channel, field, logged, replayed}` or `null`).

use std::path::Path;

use abs_rt::controller::{
    BrakeController, Controller, ControllerError, ControllerParams, Inputs, SlipLaw,
};
use rig_log::metadata::{keys, names};
use rig_log::{FieldError, Log, LogError, LoggedChannel, decode_real, read_log};
use rig_loop::TickRecord;
use rig_loop::fields::{FIELDS, Field, Getter, Group};
use serde::Serialize;

use crate::report::Header;

/// Schema version of the `replay` report.
pub const SCHEMA_VERSION: u32 = 1;

/// Why a log cannot be replayed. Each message names the channel, field or file.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file cannot be read as a log.
    #[error("{file}")]
    Read {
        /// The file.
        file: String,
        /// The reader's error.
        #[source]
        source: LogError,
    },
    /// The log of `file` cannot be replayed.
    #[error("{file}")]
    InFile {
        /// The file.
        file: String,
        /// Why.
        #[source]
        source: Box<ReplayError>,
    },
    /// The log's metadata has no controller parameters.
    #[error("no controller parameters in the log's metadata")]
    NoParams,
    /// The log's controller parameters do not parse.
    #[error("the log's controller parameters")]
    Params(#[source] serde_json::Error),
    /// The log's controller parameters are invalid.
    #[error(transparent)]
    Controller(#[from] ControllerError),
    /// A channel the replay needs is missing.
    #[error("the log has no channel {0}")]
    NoChannel(String),
    /// An `/abs/input` message without its tick.
    #[error("/abs/input: a message without tick")]
    NoTick,
    /// An `/abs/input` field of the wrong type.
    #[error("/abs/input: {field} is not {expected}")]
    InputField {
        /// The field.
        field: &'static str,
        /// What it should be (`an integer`, `a flag`).
        expected: &'static str,
    },
    /// An `/abs/input` real that does not decode.
    #[error("/abs/input: {field}")]
    InputReal {
        /// The field.
        field: &'static str,
        /// Why.
        #[source]
        source: FieldError,
    },
    /// A checked channel has fewer messages than `/abs/input`.
    #[error("{0}: fewer messages than /abs/input")]
    ShortChannel(String),
    /// A logged real of a checked channel does not decode.
    #[error(transparent)]
    Field(#[from] FieldError),
}

/// The channels whose every field is checked.
const CHECKED: [Group; 3] = [Group::Control, Group::Schedule, Group::Estimator];

/// The first value that differs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldMismatch {
    /// Rig tick.
    pub tick: u64,
    /// Topic.
    pub channel: String,
    /// Field name.
    pub field: &'static str,
    /// The logged value (reals as their shortest decimal and IEEE-754 bits).
    pub logged: String,
    /// The replayed value.
    pub replayed: String,
}

/// The `replay` report.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// The log.
    pub file: String,
    /// The run's scenario name.
    pub scenario: String,
    /// The run's controller.
    pub controller: String,
    /// The log has its summary and footer.
    pub finalized: bool,
    /// The log is damaged, not merely cut short (`rig_log::Log::damaged`): what and where.
    /// The ticks before the damage were replayed; the verdict is a failure.
    pub damaged: Option<String>,
    /// The log's gain table is the one this program runs.
    pub gain_table_matches: bool,
    /// Ticks in the log.
    pub ticks: u64,
    /// Controller steps replayed.
    pub steps: u64,
    /// Field values compared.
    pub compared: u64,
    /// Field values that differ.
    pub mismatches: u64,
    /// The first that differs.
    pub first_mismatch: Option<FieldMismatch>,
}

/// Replay the log at `path` (errors name the file).
pub fn replay_file(path: &Path) -> Result<ReplayReport, ReplayError> {
    let file = path.display().to_string();
    let log = read_log(path).map_err(|source| ReplayError::Read {
        file: file.clone(),
        source,
    })?;
    let outcome = replay_log(&log).map_err(|source| ReplayError::InFile {
        file: file.clone(),
        source: Box::new(source),
    })?;
    Ok(ReplayReport { file, ..outcome })
}

/// Replay a log read into memory (the file name left empty) with the built-in controller
/// of its parameters.
pub fn replay_log(log: &Log) -> Result<ReplayReport, ReplayError> {
    replay_controller(log, &mut Controller::new(logged_params(log)?)?)
}

/// Replay a log read into memory with `law` in the controller the log's parameters
/// configure (a deterministic law replays its own run's outputs bit for bit).
pub fn replay_log_with_law<L: SlipLaw>(log: &Log, law: L) -> Result<ReplayReport, ReplayError> {
    replay_controller(log, &mut Controller::with_law(logged_params(log)?, law)?)
}

/// The controller's parameters a log holds.
pub fn logged_params(log: &Log) -> Result<ControllerParams, ReplayError> {
    let params_json = log
        .metadata_value(names::CONTROLLER, keys::PARAMS_JSON)
        .ok_or(ReplayError::NoParams)?;
    serde_json::from_str(params_json).map_err(ReplayError::Params)
}

/// Replay a log with `controller` (reset first; left as the replay ends).
pub fn replay_controller<C: BrakeController>(
    log: &Log,
    controller: &mut C,
) -> Result<ReplayReport, ReplayError> {
    controller.reset();
    let channel = |topic: &str| {
        log.channel(topic)
            .ok_or_else(|| ReplayError::NoChannel(topic.to_string()))
    };
    let input = channel("/abs/input")?;
    let checked: Vec<(&LoggedChannel, Vec<&'static Field>)> = CHECKED
        .iter()
        .map(|g| {
            channel(&format!("/{}", g.name())).map(|c| {
                // a field the log's schema lacks was added to the table after the log was
                // written: it is not compared (one missing from a message is a mismatch)
                let properties = c.schema.get("properties").and_then(|p| p.as_object());
                let logged = |f: &&Field| properties.is_none_or(|p| p.contains_key(f.name));
                let fields = FIELDS
                    .iter()
                    .filter(|f| f.group == *g)
                    .filter(logged)
                    .collect();
                (c, fields)
            })
        })
        .collect::<Result<_, ReplayError>>()?;
    let mut record = blank_record();
    let mut report = ReplayReport {
        header: Header::new("replay", SCHEMA_VERSION),
        file: String::new(),
        scenario: log
            .metadata_value(names::RUN, keys::SCENARIO_NAME)
            .unwrap_or_default()
            .to_string(),
        controller: controller.name().to_string(),
        finalized: log.finalized(),
        damaged: log.damaged.clone(),
        gain_table_matches: log.metadata_value(names::RUN, keys::GAIN_TABLE_FNV1A64)
            == Some(rig_log::metadata::gain_table_hash().as_str()),
        ticks: 0,
        steps: 0,
        compared: 0,
        mismatches: 0,
        first_mismatch: None,
    };
    // a log cut short may end with a tick that reached some channels and not the others:
    // the replay stops before it (in a complete log a short channel is an error)
    let readable = if log.truncated.is_some() {
        checked
            .iter()
            .map(|(c, _)| c.messages.len())
            .fold(input.messages.len(), usize::min)
    } else {
        input.messages.len()
    };
    for (i, message) in input.messages.iter().take(readable).enumerate() {
        let v = &message.value;
        record.tick = v["tick"].as_u64().ok_or(ReplayError::NoTick)?;
        record.estimator = None;
        if v["delivered"].as_bool() == Some(true) {
            let inputs = logged_inputs(v)?;
            record.outputs = controller.step(&inputs);
            record.estimator = controller.last_estimate().copied();
            record.delivered = Some(inputs);
            report.steps += 1;
        } else {
            record.delivered = None;
        }
        report.ticks += 1;
        for (channel, fields) in &checked {
            let logged = channel
                .messages
                .get(i)
                .ok_or_else(|| ReplayError::ShortChannel(channel.topic.clone()))?;
            compare(&mut report, channel, fields, &logged.value, &record)?;
        }
    }
    Ok(report)
}

/// The controller's inputs of one `/abs/input` message.
fn logged_inputs(v: &serde_json::Value) -> Result<Inputs, ReplayError> {
    let not = |field, expected| ReplayError::InputField { field, expected };
    let int = |name: &'static str| v[name].as_i64().ok_or_else(|| not(name, "an integer"));
    Ok(Inputs {
        tick: v["in_tick"]
            .as_u64()
            .ok_or_else(|| not("in_tick", "an integer"))?,
        upper_counts: int("in_upper_counts")?,
        lower_counts: int("in_lower_counts")?,
        brake_request: v["in_brake_request"]
            .as_bool()
            .ok_or_else(|| not("in_brake_request", "a flag"))?,
        true_mu: decode_real(v, "in_true_mu").map_err(|source| ReplayError::InputReal {
            field: "in_true_mu",
            source,
        })?,
    })
}

/// A record whose only meaningful parts are the controller's outputs and the estimator's
/// report (what the checked channels read).
fn blank_record() -> TickRecord {
    TickRecord {
        tick: 0,
        duty_applied: 0.0,
        brake_request: false,
        sample: rig_sim::Sample::default(),
        true_mu_sched: f64::NAN,
        delivered: None,
        outputs: rig_loop::closed_loop::idle_outputs(),
        estimator: None,
        step_ns: 0,
        late_ns: 0,
    }
}

/// Compare every field of one channel's message with the replayed record.
fn compare(
    report: &mut ReplayReport,
    channel: &LoggedChannel,
    fields: &[&'static Field],
    logged: &serde_json::Value,
    record: &TickRecord,
) -> Result<(), ReplayError> {
    for field in fields {
        let name = field.name;
        let (same, logged_text, replayed_text) = match field.get {
            Getter::Real(get) => {
                let (l, r) = (decode_real(logged, name)?, get(record));
                (l.to_bits() == r.to_bits(), real_text(l), real_text(r))
            }
            Getter::Flag(get) => {
                let (l, r) = (logged[name].as_bool(), get(record));
                (l == Some(r), format!("{l:?}"), r.to_string())
            }
            Getter::Unsigned(get) => {
                let (l, r) = (logged[name].as_u64(), get(record));
                (l == Some(r), format!("{l:?}"), r.to_string())
            }
            Getter::Count(get) => {
                let (l, r) = (logged[name].as_i64(), get(record));
                (l == Some(r), format!("{l:?}"), r.to_string())
            }
        };
        report.compared += 1;
        if !same {
            report.mismatches += 1;
            report.first_mismatch.get_or_insert(FieldMismatch {
                tick: record.tick,
                channel: channel.topic.clone(),
                field: name,
                logged: logged_text,
                replayed: replayed_text,
            });
        }
    }
    Ok(())
}

fn real_text(x: f64) -> String {
    format!("{} (0x{:016x})", crate::report::fmt_number(x), x.to_bits())
}

/// Why a replay's verdict is a failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplayMismatch {
    /// Replayed outputs differ from the log.
    #[error(
        "{count} logged values differ from the replay, the first at tick {tick}: {channel}.{field} logged {logged}, replayed {replayed}"
    )]
    Differs {
        /// How many.
        count: u64,
        /// Where the first is.
        tick: u64,
        /// Its channel.
        channel: String,
        /// Its field.
        field: &'static str,
        /// Logged value.
        logged: String,
        /// Replayed value.
        replayed: String,
    },
    /// The log is damaged: the ticks before the damage matched.
    #[error("the log is damaged: {damage}; the {ticks} ticks before it replayed bit for bit")]
    Damaged {
        /// What and where.
        damage: String,
        /// Ticks replayed before it.
        ticks: u64,
    },
}

/// Every output matched, or the first mismatch as an error; a damaged log is an error too
/// (what was read before the damage matched, but the log is not what was written).
pub fn check(report: &ReplayReport) -> Result<(), ReplayMismatch> {
    match &report.first_mismatch {
        None => match &report.damaged {
            None => Ok(()),
            Some(damage) => Err(ReplayMismatch::Damaged {
                damage: damage.clone(),
                ticks: report.ticks,
            }),
        },
        Some(m) => Err(ReplayMismatch::Differs {
            count: report.mismatches,
            tick: m.tick,
            channel: m.channel.clone(),
            field: m.field,
            logged: m.logged.clone(),
            replayed: m.replayed.clone(),
        }),
    }
}
