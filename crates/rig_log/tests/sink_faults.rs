//! The sink under faults: a writer that stalls (parked until the run ends) in a paced run, a
//! writer that fails midway (a full disk), an unwritable path, a sink dropped without
//! `finish`.

mod common;

use std::time::Instant;

use common::{
    assert_events_match, assert_events_prefix_match, assert_log_matches_records,
    assert_log_prefix_matches_records, count_with_message_stream, run_info, run_logged, scratch,
    validate_every_message,
};
use rig_log::{LogError, McapSink, QueueMode, SinkOptions, TestHooks, WriterGate, read_log};
use rig_loop::fields::Group;
use rig_loop::{ClosedLoop, Direct, Event, Pacing, Recorder, RunOptions, TickRecord};
use rig_sim::Scenario;

const PERIOD_NS: u64 = 1_000_000;

fn wet() -> RunOptions {
    RunOptions::new(Scenario::builtin("wet").unwrap()).unwrap()
}

/// The first `n` items in the order the sink received them (each tick's events, then its
/// record).
fn first_items(recorder: &Recorder, n: usize) -> (Vec<TickRecord>, Vec<Event>) {
    let (mut records, mut events) = (Vec::new(), Vec::new());
    let mut pending = recorder.events.iter().peekable();
    for r in &recorder.records {
        while let Some(e) = pending.next_if(|e| e.tick == r.tick) {
            if records.len() + events.len() == n {
                return (records, events);
            }
            events.push(*e);
        }
        if records.len() + events.len() == n {
            return (records, events);
        }
        records.push(*r);
    }
    (records, events)
}

#[test]
fn a_paced_run_with_a_parked_writer_finishes_on_time_and_drops_the_overflow() {
    const CAPACITY: usize = 64;
    let path = scratch("parked.mcap");
    let gate = WriterGate::closed();
    let sink = SinkOptions::new(&path, run_info("wet"))
        .queue(QueueMode::Dropping)
        .capacity(CAPACITY)
        .test_hooks(TestHooks {
            park_writer: Some(gate.clone()),
            fail_after_bytes: None,
        });
    let options = wet().pacing(Pacing::WallClock);
    let mut observers = (McapSink::create(sink).unwrap(), Recorder::default());
    let t0 = Instant::now();
    let summary = ClosedLoop::new(options).unwrap().run(&mut observers);
    let elapsed = t0.elapsed().as_secs_f64();
    let (sink, recorder) = observers;
    // the run kept its pace although the writer never took anything off the queue
    assert!(
        elapsed < summary.stop_time_s * 1.5 + 0.5,
        "{elapsed} s for a {} s stop",
        summary.stop_time_s
    );
    let (pushed, dropped) = (sink.pushed(), sink.dropped());
    assert_eq!(pushed.records, summary.steps);
    assert_eq!(dropped.total(), pushed.total() - CAPACITY as u64);

    gate.open();
    let report = sink.finish().unwrap();
    assert_eq!((report.pushed, report.dropped), (pushed, dropped));
    assert!(report.finalized && report.error.is_none(), "{report}");
    assert_eq!(report.lost.total(), 0);

    // a valid, finalized file holding exactly the first CAPACITY items
    let log = read_log(&path).unwrap();
    assert!(log.finalized());
    validate_every_message(&log);
    let (records, events) = first_items(&recorder, CAPACITY);
    assert_eq!(records.len() + events.len(), CAPACITY);
    assert_eq!(records.len() as u64, pushed.records - dropped.records);
    assert_log_matches_records(&log, &records, PERIOD_NS);
    assert_events_match(&log, &events, PERIOD_NS);
    assert_eq!(
        log.summary.as_ref().unwrap().message_counts["/abs/control"],
        records.len() as u64
    );
}

#[test]
fn a_writer_that_fails_midway_loses_the_rest_and_leaves_a_readable_file() {
    // the full file's size, to fail in its middle
    let full_path = scratch("full.mcap");
    let full = run_logged(wet(), Direct, SinkOptions::new(&full_path, run_info("wet")));
    assert!(full.report.complete());
    let budget = full.report.bytes / 2;

    let path = scratch("failing.mcap");
    let sink = SinkOptions::new(&path, run_info("wet")).test_hooks(TestHooks {
        park_writer: None,
        fail_after_bytes: Some(budget),
    });
    let logged = run_logged(wet(), Direct, sink);
    let report = &logged.report;
    // the run itself is unaffected
    assert_eq!(logged.summary, {
        let mut s = full.summary.clone();
        (s.step_ns_p50, s.step_ns_p99, s.step_ns_max) = (
            logged.summary.step_ns_p50,
            logged.summary.step_ns_p99,
            logged.summary.step_ns_max,
        );
        s
    });
    assert_eq!(report.pushed, full.report.pushed);
    assert_eq!(report.dropped.total(), 0);
    // the error, once, and the count lost
    let error = report
        .error
        .as_ref()
        .expect("the injected failure is reported");
    assert!(matches!(error, LogError::Write(_)), "{error}");
    assert!(
        error.to_string().contains("injected write failure"),
        "{error}"
    );
    assert!(!report.finalized);
    assert_eq!(report.bytes, budget);
    assert!(report.lost.records > 0 && report.lost.records < report.pushed.records);
    let written = report.pushed.records - report.lost.records;
    for group in Group::ALL {
        assert_eq!(report.messages(&common::topic(group)), Some(written));
    }
    assert_eq!(
        report.messages("/events"),
        Some(report.pushed.events - report.lost.events)
    );
    println!("{report}");

    // the file: exactly the bytes written before the failure, readable up to it
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes.len() as u64, budget);
    let (counts, end) = count_with_message_stream(&bytes);
    let end = end.expect("the mcap reader reports the truncation");
    println!("mcap::MessageStream on the truncated file: {counts:?}, then {end}");
    assert!(end.contains("UnexpectedEof"), "{end}");
    let log = read_log(&path).unwrap();
    println!("rig_log::read_log: truncated = {:?}", log.truncated);
    assert!(log.truncated.is_some() && log.summary.is_none() && !log.finalized());
    // every complete chunk, and what a streaming reader decodes of the chunk cut short
    for channel in &log.channels {
        let n = channel.messages.len() as u64;
        assert_eq!(counts[&channel.topic] as u64, n, "{}", channel.topic);
        assert!(
            n >= report.messages(&channel.topic).unwrap(),
            "{}",
            channel.topic
        );
    }
    let recovered = log.channel("/abs/control").unwrap().messages.len() as u64;
    assert!(recovered < report.pushed.records);
    validate_every_message(&log);
    assert_log_prefix_matches_records(&log, &logged.recorder.records, PERIOD_NS);
    assert_events_prefix_match(&log, &logged.recorder.events, PERIOD_NS);
    // the metadata and the gain table came before the messages
    assert!(log.metadata.contains_key(rig_log::metadata::names::RUN));
    assert!(!log.attachments.is_empty());
}

#[test]
fn an_unwritable_path_fails_before_the_run() {
    let path = scratch("no-such-dir").join("run.mcap");
    let err = McapSink::create(SinkOptions::new(&path, run_info("wet"))).unwrap_err();
    assert!(matches!(err, LogError::Create { .. }), "{err}");
    assert!(err.to_string().contains("no-such-dir"), "{err}");
}

#[test]
fn dropping_the_sink_finalizes_the_file() {
    let path = scratch("dropped.mcap");
    let mut observers = (
        McapSink::create(SinkOptions::new(&path, run_info("wet"))).unwrap(),
        Recorder::default(),
    );
    ClosedLoop::new(wet()).unwrap().run(&mut observers);
    let (sink, recorder) = observers;
    drop(sink);
    let log = read_log(&path).unwrap();
    assert!(log.finalized());
    assert_log_matches_records(&log, &recorder.records, PERIOD_NS);
}
