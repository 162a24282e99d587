//! The log's channels and their schemas.
//!
//! One channel per [`Group`] of [`rig_loop::fields::FIELDS`], topic `/` + [`Group::name`]
//! (`/rig/truth`, `/rig/measurement`, `/abs/input`, `/abs/control`, `/abs/schedule`,
//! `/abs/estimator`, `/abs/timing`), message encoding `json`, schema encoding `jsonschema`.
//! Each message is one JSON object for one tick: `tick` and `time_s` first, then the group's
//! fields in table order, under the names of the field table (so a Foxglove plot path is
//! `/abs/control.slip_hat`). The schema is generated from the field table: a top-level object,
//! each field typed by its [`FieldType`] (reals `number`, counts and unsigned values `integer`,
//! flags `boolean`), described by its doc and unit; non-finite reals follow
//! [`crate::real`].
//!
//! The run's events go to [`EVENTS_TOPIC`] as `foxglove.Log` messages with Foxglove's own
//! published schema ([`FOXGLOVE_LOG_SCHEMA`], `schemas/foxglove.Log.json`, copied from the npm
//! package `@foxglove/schemas` 2.1.0, MIT license; see `schemas/README.md`).
//!
//! Every channel's log time and publish time is the simulation time of its tick in
//! nanoseconds ([`crate::encode::log_time_ns`]).

use rig_loop::fields::{self, Field, FieldType, Group};
use serde_json::{Map, Value, json};

use crate::real::{BITS_PATTERN, NONFINITE_KEY};

/// Topic of the run's events (`foxglove.Log` messages).
pub const EVENTS_TOPIC: &str = "/events";

/// Schema name of the events channel (Foxglove's).
pub const LOG_SCHEMA_NAME: &str = "foxglove.Log";

/// Foxglove's JSON schema of `foxglove.Log`, as published in `@foxglove/schemas` 2.1.0
/// (MIT license).
pub const FOXGLOVE_LOG_SCHEMA: &str = include_str!("../schemas/foxglove.Log.json");

/// Message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";

/// Schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// Fields that every tick message carries first, whatever its group.
pub const HEADER_FIELDS: [&str; 2] = ["tick", "time_s"];

/// How many channels a log has: one per group and the events.
pub const CHANNEL_COUNT: usize = Group::ALL.len() + 1;

/// One channel of the log.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSpec {
    /// The group whose fields it carries; `None` for the events.
    pub group: Option<Group>,
    /// Topic, e.g. `/abs/control`.
    pub topic: String,
    /// Schema name, e.g. `absrig.abs.control` (`foxglove.Log` for the events).
    pub schema_name: String,
    /// The JSON schema (encoding [`SCHEMA_ENCODING`]).
    pub schema: Value,
}

/// Every channel, in channel order: the groups of [`Group::ALL`], then the events. The
/// position in this list is the channel's index in [`crate::LogReport::channels`].
pub fn channels() -> Vec<ChannelSpec> {
    let mut all: Vec<ChannelSpec> = Group::ALL.iter().map(|&g| group_channel(g)).collect();
    all.push(ChannelSpec {
        group: None,
        topic: EVENTS_TOPIC.into(),
        schema_name: LOG_SCHEMA_NAME.into(),
        schema: serde_json::from_str(FOXGLOVE_LOG_SCHEMA)
            .expect("the checked-in foxglove.Log schema is JSON"),
    });
    all
}

/// The channel of one group.
pub fn group_channel(group: Group) -> ChannelSpec {
    ChannelSpec {
        group: Some(group),
        topic: topic(group),
        schema_name: schema_name(group),
        schema: group_schema(group),
    }
}

/// Topic of a group: `/` + [`Group::name`].
pub fn topic(group: Group) -> String {
    format!("/{}", group.name())
}

/// Schema name of a group: `absrig.` + [`Group::name`] with `/` as `.`.
pub fn schema_name(group: Group) -> String {
    format!("absrig.{}", group.name().replace('/', "."))
}

/// Index of a group in [`Group::ALL`] (and in [`channels`]).
pub fn group_index(group: Group) -> usize {
    Group::ALL
        .iter()
        .position(|&g| g == group)
        .expect("Group::ALL holds every group")
}

/// The fields of a group's message, in order: [`HEADER_FIELDS`], then the group's own fields
/// of the table (without the header fields, which belong to `Truth`).
pub fn message_fields(group: Group) -> Vec<&'static Field> {
    let header = HEADER_FIELDS
        .iter()
        .map(|n| fields::field(n).expect("tick and time_s are telemetry fields"));
    header
        .chain(fields::group(group).filter(|f| !HEADER_FIELDS.contains(&f.name)))
        .collect()
}

/// The JSON schema of a group's messages.
///
/// Every field is a property with a `type` string and a `description` ending in its unit;
/// integers and flags are required; reals are required to be exactly one of a number or an
/// entry of the [`NONFINITE_KEY`] object (a top-level `allOf` of `oneOf`s, which Foxglove
/// ignores and a validator enforces). No other property is allowed.
pub fn group_schema(group: Group) -> Value {
    let fields = message_fields(group);
    let mut properties = Map::new();
    let mut required = Vec::new();
    let mut reals = Vec::new();
    for f in &fields {
        properties.insert(f.name.into(), field_schema(f));
        match f.field_type() {
            FieldType::Real => reals.push(f.name),
            _ => required.push(f.name),
        }
    }
    let mut schema = json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": schema_name(group),
        "description": format!(
            "absrig telemetry channel /{}: one message per tick of the rig, generated from \
             rig_loop::fields::FIELDS. Units are given in each field's description. A real \
             that is not finite is left out and its IEEE-754 bits given in '{NONFINITE_KEY}'.",
            group.name()
        ),
        "type": "object",
        "properties": properties,
        "required": required,
        "additionalProperties": false,
    });
    if !reals.is_empty() {
        let bits: Map<String, Value> = reals
            .iter()
            .map(|&n| {
                (
                    n.to_string(),
                    json!({"type": "string", "pattern": BITS_PATTERN}),
                )
            })
            .collect();
        schema["properties"][NONFINITE_KEY] = json!({
            "type": "object",
            "description": "IEEE-754 bits of the reals of this message that are not finite \
                (NaN, +inf, -inf), which JSON numbers cannot hold: field name -> \"0x\" and 16 \
                lowercase hex digits. Present only when needed.",
            "properties": bits,
            "additionalProperties": false,
            "minProperties": 1,
        });
        schema["allOf"] = reals.iter().map(|&n| real_rule(n)).collect();
    }
    schema
}

fn field_schema(f: &Field) -> Value {
    let description = format!("{} [{}]", f.doc, f.unit);
    match f.field_type() {
        FieldType::Real => json!({"type": "number", "description": description}),
        FieldType::Count => json!({"type": "integer", "description": description}),
        FieldType::Unsigned => {
            json!({"type": "integer", "minimum": 0, "description": description})
        }
        FieldType::Flag => json!({"type": "boolean", "description": description}),
    }
}

/// A real is either present (a number, by its property schema) or in `nonfinite`, not both.
fn real_rule(name: &str) -> Value {
    json!({"oneOf": [
        {"required": [name]},
        {"required": [NONFINITE_KEY], "properties": {NONFINITE_KEY: {"required": [name]}}},
    ]})
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_is_on_exactly_one_channel() {
        let specs = channels();
        assert_eq!(specs.len(), CHANNEL_COUNT);
        for f in fields::FIELDS {
            let on: Vec<&str> = specs
                .iter()
                .filter(|c| c.schema["properties"].get(f.name).is_some())
                .map(|c| c.topic.as_str())
                .collect();
            if HEADER_FIELDS.contains(&f.name) {
                assert_eq!(on.len(), Group::ALL.len(), "{}", f.name);
            } else {
                assert_eq!(on, [topic(f.group)], "{}", f.name);
            }
        }
        assert_eq!(specs[group_index(Group::Control)].topic, "/abs/control");
        assert_eq!(schema_name(Group::Truth), "absrig.rig.truth");
        // Foxglove reads every property's type as one string
        for c in &specs {
            for (name, p) in c.schema["properties"].as_object().unwrap() {
                assert!(
                    p.get("type").is_some_and(Value::is_string) || p.get("oneOf").is_some(),
                    "{name}"
                );
            }
        }
    }
}
