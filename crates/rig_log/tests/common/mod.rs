//! Helpers of rig_log's tests: scratch files, logged runs, a JSON-schema check of every
//! message, and a field-by-field comparison of a log with the run's own records.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::PathBuf;

use rig_log::{Log, LogReport, McapSink, RunInfo, SinkOptions};
use rig_loop::fields::{self, FieldType, Group};
use rig_loop::{ClosedLoop, Event, Link, Recorder, RunOptions, RunSummary, TickRecord};

/// A fresh path in the target's scratch directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("rig_log");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    path
}

/// What the tests tell the sink about the program.
pub fn run_info(scenario: &str) -> RunInfo {
    RunInfo {
        program_version: "0.0.0-test".into(),
        git_describe: Some("test".into()),
        scenario_origin: Some(scenario.into()),
        scenario_text: None,
    }
}

/// One logged run.
pub struct Logged {
    pub summary: RunSummary,
    pub recorder: Recorder,
    pub report: LogReport,
}

/// Runs `options` through `link` with a sink made from `sink` and a recorder beside it.
pub fn run_logged(options: RunOptions, link: impl Link, sink: SinkOptions) -> Logged {
    let mut observers = (McapSink::create(sink).unwrap(), Recorder::default());
    let summary = ClosedLoop::new(options)
        .unwrap()
        .with_link(link)
        .run(&mut observers);
    let (sink, recorder) = observers;
    let report = sink.finish().unwrap();
    Logged {
        summary,
        recorder,
        report,
    }
}

/// Every message of every channel validates against the schema its channel declares in the
/// file (compiled by the `jsonschema` crate); returns the messages checked.
pub fn validate_every_message(log: &Log) -> usize {
    let mut checked = 0;
    for channel in &log.channels {
        assert_eq!(
            (
                channel.schema_encoding.as_str(),
                channel.message_encoding.as_str()
            ),
            ("jsonschema", "json"),
            "{}",
            channel.topic
        );
        assert_eq!(channel.schema["type"], "object", "{}", channel.topic);
        let validator = jsonschema::validator_for(&channel.schema)
            .unwrap_or_else(|e| panic!("{}: schema does not compile: {e}", channel.topic));
        for m in &channel.messages {
            let errors: Vec<String> = validator
                .iter_errors(&m.value)
                .map(|e| format!("{e} at {}", e.instance_path()))
                .collect();
            assert!(
                errors.is_empty(),
                "{} message {}: {}\n{}",
                channel.topic,
                m.sequence,
                errors.join("; "),
                m.value
            );
            checked += 1;
        }
    }
    checked
}

/// Messages per topic as the mcap crate's own `MessageStream` counts them (a code path apart
/// from `rig_log::read_log`), and the error it ends with, if any.
pub fn count_with_message_stream(bytes: &[u8]) -> (BTreeMap<String, usize>, Option<String>) {
    let mut counts = BTreeMap::new();
    for message in mcap::MessageStream::new(bytes).unwrap() {
        match message {
            Ok(m) => *counts.entry(m.channel.topic.clone()).or_default() += 1,
            Err(e) => return (counts, Some(format!("{e:?}"))),
        }
    }
    (counts, None)
}

/// The topic of a group.
pub fn topic(group: Group) -> String {
    format!("/{}", group.name())
}

/// Every field of every group channel equals the record's value, reals bit for bit (through
/// `rig_log::decode_real`, the non-finite form included), with one message per record; the
/// log time is `tick * period`. Returns the reals compared.
pub fn assert_log_matches_records(log: &Log, records: &[TickRecord], period_ns: u64) -> usize {
    for group in Group::ALL {
        let n = log.channel(&topic(group)).unwrap().messages.len();
        assert_eq!(n, records.len(), "{}", topic(group));
    }
    assert_log_prefix_matches_records(log, records, period_ns)
}

/// As [`assert_log_matches_records`], for channels that may hold only the first records
/// (each its own number of them, at most all). Returns the reals compared.
pub fn assert_log_prefix_matches_records(
    log: &Log,
    records: &[TickRecord],
    period_ns: u64,
) -> usize {
    let mut reals = 0;
    for group in Group::ALL {
        let channel = log.channel(&topic(group)).unwrap();
        assert!(channel.messages.len() <= records.len(), "{}", channel.topic);
        let fields: Vec<_> = ["tick", "time_s"]
            .into_iter()
            .map(|n| fields::field(n).unwrap())
            .chain(fields::group(group).filter(|f| f.name != "tick" && f.name != "time_s"))
            .collect();
        for (m, r) in channel.messages.iter().zip(records) {
            assert_eq!(m.log_time_ns, r.tick * period_ns, "{}", channel.topic);
            assert_eq!(m.publish_time_ns, m.log_time_ns);
            for f in &fields {
                let at = || format!("{} tick {} field {}", channel.topic, r.tick, f.name);
                match (f.field_type(), f.value(r)) {
                    (FieldType::Real, fields::Value::Real(want)) => {
                        let got = rig_log::decode_real(&m.value, f.name)
                            .unwrap_or_else(|e| panic!("{}: {e}", at()));
                        assert_eq!(got.to_bits(), want.to_bits(), "{}: {got} vs {want}", at());
                        reals += 1;
                    }
                    (_, fields::Value::Count(want)) => {
                        assert_eq!(m.value[f.name].as_i64(), Some(want), "{}", at());
                    }
                    (_, fields::Value::Unsigned(want)) => {
                        assert_eq!(m.value[f.name].as_u64(), Some(want), "{}", at());
                    }
                    (_, fields::Value::Flag(want)) => {
                        assert_eq!(m.value[f.name].as_bool(), Some(want), "{}", at());
                    }
                    (t, v) => panic!("{}: type {t:?} with value {v:?}", at()),
                }
            }
        }
    }
    reals
}

/// The `/events` channel holds `events` in order, dated by their tick.
pub fn assert_events_match(log: &Log, events: &[Event], period_ns: u64) {
    let n = log.channel("/events").unwrap().messages.len();
    assert_eq!(n, events.len());
    assert_events_prefix_match(log, events, period_ns);
}

/// The `/events` channel holds the first of `events` (at most all), in order.
pub fn assert_events_prefix_match(log: &Log, events: &[Event], period_ns: u64) {
    let channel = log.channel("/events").unwrap();
    assert!(channel.messages.len() <= events.len());
    for (m, e) in channel.messages.iter().zip(events) {
        let ns = e.tick * period_ns;
        assert_eq!(m.log_time_ns, ns);
        assert_eq!(
            m.value["timestamp"]["sec"].as_u64(),
            Some(ns / 1_000_000_000)
        );
        assert_eq!(
            m.value["timestamp"]["nsec"].as_u64(),
            Some(ns % 1_000_000_000)
        );
        assert_eq!(m.value["name"], "absrig");
        let text = m.value["message"].as_str().unwrap();
        assert!(text.starts_with(e.kind.label()), "{text} for {:?}", e.kind);
    }
}
