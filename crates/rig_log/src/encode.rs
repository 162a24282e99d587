//! Encoding, without I/O: a [`TickRecord`] into one JSON message per channel, an [`Event`]
//! into a `foxglove.Log` message, and the log time of a tick.
//!
//! The forms are those of [`crate::channels`] and [`crate::real`]: object keys are the field
//! names, reals in Rust's shortest round-trip form, non-finite reals left out and their bits
//! in `nonfinite`.

use rig_loop::fields::{Field, Group, Value};
use rig_loop::{Event, EventKind, TickRecord};
use serde::ser::{Serialize, SerializeMap, Serializer};

use crate::channels::{group_index, message_fields};
use crate::real::{NONFINITE_KEY, bits_string};

/// Name written in every event's `foxglove.Log` message.
pub const LOG_NAME: &str = "absrig";

/// Nanoseconds per second.
const NS_PER_S: u64 = 1_000_000_000;

/// The control period in whole nanoseconds (`period_s * 1e9`, rounded to the nearest).
pub fn period_ns(period_s: f64) -> u64 {
    (period_s * 1e9).round() as u64
}

/// Log time (and publish time) of tick `tick`: `tick * period_ns` nanoseconds of simulation
/// time since brake onset, saturating. Strictly increasing with the tick for any period of at
/// least 1 ns, identical on every channel for the same tick.
pub fn log_time_ns(tick: u64, period_ns: u64) -> u64 {
    tick.saturating_mul(period_ns)
}

/// Encodes the records of a run into the messages of the group channels. Holds the field
/// lists of every group, resolved once; encoding allocates only when `out` grows.
#[derive(Debug, Clone)]
pub struct TickEncoder {
    fields: Vec<Vec<&'static Field>>,
}

impl Default for TickEncoder {
    fn default() -> Self {
        Self::new()
    }
}

impl TickEncoder {
    /// The encoder of every group of [`Group::ALL`].
    pub fn new() -> Self {
        Self {
            fields: Group::ALL.iter().map(|&g| message_fields(g)).collect(),
        }
    }

    /// Appends the JSON message of `group` for `record` to `out`.
    pub fn encode(&self, group: Group, record: &TickRecord, out: &mut Vec<u8>) {
        let message = GroupMessage {
            fields: &self.fields[group_index(group)],
            record,
        };
        serde_json::to_writer(out, &message).expect("a tick message always serializes");
    }
}

/// One group's fields of one record, serialized as an object.
struct GroupMessage<'a> {
    fields: &'a [&'static Field],
    record: &'a TickRecord,
}

impl Serialize for GroupMessage<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(None)?;
        let mut any_nonfinite = false;
        for f in self.fields {
            match f.value(self.record) {
                Value::Real(v) if v.is_finite() => map.serialize_entry(f.name, &v)?,
                Value::Real(_) => any_nonfinite = true,
                Value::Count(v) => map.serialize_entry(f.name, &v)?,
                Value::Unsigned(v) => map.serialize_entry(f.name, &v)?,
                Value::Flag(v) => map.serialize_entry(f.name, &v)?,
            }
        }
        if any_nonfinite {
            map.serialize_entry(NONFINITE_KEY, &NonFinite(self))?;
        }
        map.end()
    }
}

/// The `nonfinite` object of a message: its non-finite reals' bits.
struct NonFinite<'a, 'b>(&'a GroupMessage<'b>);

impl Serialize for NonFinite<'_, '_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(None)?;
        for f in self.0.fields {
            if let Value::Real(v) = f.value(self.0.record)
                && !v.is_finite()
            {
                map.serialize_entry(f.name, &Collected(bits_string(v)))?;
            }
        }
        map.end()
    }
}

/// A `Display` value serialized as a string without an intermediate `String`.
struct Collected<D>(D);

impl<D: core::fmt::Display> Serialize for Collected<D> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

/// `foxglove.LogLevel` values used for events.
mod level {
    pub const INFO: u8 = 2;
    pub const WARNING: u8 = 3;
}

/// A `foxglove.Log` message.
#[derive(serde::Serialize)]
struct LogMessage<'a> {
    timestamp: Time,
    level: u8,
    message: &'a str,
    name: &'a str,
    file: &'a str,
    line: u32,
}

/// `foxglove.Time`.
#[derive(serde::Serialize)]
struct Time {
    sec: u64,
    nsec: u64,
}

/// Appends the `foxglove.Log` message of `event` to `out`: timestamp = `log_time_ns` (the
/// simulation time of its tick), level INFO, or WARNING for a fault or a degraded estimator
/// being raised, message = the event's label and details ([`event_text`]), name
/// [`LOG_NAME`], file empty and line 0 (the schema requires both).
pub fn encode_event(event: &Event, log_time_ns: u64, out: &mut Vec<u8>) {
    let level = match event.kind {
        EventKind::Fault(true) | EventKind::EstimatorDegraded(true) => level::WARNING,
        _ => level::INFO,
    };
    let text = event_text(event);
    let message = LogMessage {
        timestamp: Time {
            sec: log_time_ns / NS_PER_S,
            nsec: log_time_ns % NS_PER_S,
        },
        level,
        message: &text,
        name: LOG_NAME,
        file: "",
        line: 0,
    };
    serde_json::to_writer(out, &message).expect("a log message always serializes");
}

/// The text of an event: its label, its details where it has any, and its tick, e.g.
/// `road change: boundary at 0.5 s, alpha before 0.5 (tick 501)` or
/// `stop: below-stop-speed (tick 2205)`.
pub fn event_text(event: &Event) -> String {
    let label = event.kind.label();
    let tick = event.tick;
    match event.kind {
        EventKind::RoadChange {
            boundary_time_s,
            alpha_before,
        } => format!(
            "{label}: boundary at {boundary_time_s} s, alpha before {alpha_before} (tick {tick})"
        ),
        EventKind::Stop(reason) => format!("{label}: {} (tick {tick})", reason.name()),
        _ => format!("{label} (tick {tick})"),
    }
}
