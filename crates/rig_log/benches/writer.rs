//! Writer throughput: the records of a wet stop (`gs`, 50 -> 10 km/h) through the JSON
//! encoder alone, and through encode + zstd chunks + MCAP writing (`LogWriter` into a
//! discarding stream), in records per second against the loop's 1 kHz; and the log's size
//! per simulated second for that stop, printed.
//!
//! `cargo bench -p rig_log --bench writer`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rig_log::encode::TickEncoder;
use rig_log::metadata::{RunInfo, StartMetadata, start_metadata};
use rig_log::{LogWriter, WriterOptions};
use rig_loop::fields::Group;
use rig_loop::{ClosedLoop, Recorder, RunOptions, RunStart, RunSummary};
use rig_sim::Scenario;

struct WetStop {
    summary: RunSummary,
    recorder: Recorder,
    start: StartMetadata,
}

fn wet_stop() -> WetStop {
    let options = RunOptions::new(Scenario::builtin("wet").unwrap()).unwrap();
    let mut recorder = Recorder::default();
    let summary = ClosedLoop::new(options.clone()).unwrap().run(&mut recorder);
    let start = RunStart {
        scenario: Some(&options.scenario),
        options: Some(&options),
        stop: Some(options.stop()),
        controller: Some(&options.controller),
        estimator: Some(&options.controller.estimator),
        period_s: options.scenario.plant.period_s,
    };
    let info = RunInfo {
        program_version: "bench".into(),
        ..RunInfo::default()
    };
    let start = start_metadata(&start, &info).unwrap();
    WetStop {
        summary,
        recorder,
        start,
    }
}

/// The whole run through a `LogWriter` into `out`; returns the bytes written.
fn write_run<W: std::io::Write>(run: &WetStop, out: W, options: &WriterOptions) -> u64 {
    let mut writer = LogWriter::new(out, options).unwrap();
    writer.start(&run.start);
    let mut events = run.recorder.events.iter().peekable();
    for r in &run.recorder.records {
        while let Some(e) = events.next_if(|e| e.tick == r.tick) {
            writer.event(e);
        }
        writer.record(r);
    }
    let report = writer.finish(None);
    assert!(report.error.is_none() && report.finalized);
    report.bytes
}

fn print_sizes(run: &WetStop) {
    let options = WriterOptions::default();
    let bytes = write_run(run, std::io::sink(), &options);
    let empty = {
        let writer = LogWriter::new(std::io::sink(), &options).unwrap();
        let mut writer = writer;
        writer.start(&run.start);
        writer.finish(None).bytes
    };
    let sim_s = run.summary.stop_time_s;
    let ticks = run.recorder.records.len();
    println!(
        "wet stop ({ticks} ticks, {sim_s} s simulated): log {bytes} bytes, {:.0} bytes per \
         simulated second; fixed part (header, schemas, metadata, gain table) {empty} bytes, \
         {:.0} bytes per simulated second without it, {:.0} bytes per tick",
        bytes as f64 / sim_s,
        (bytes - empty) as f64 / sim_s,
        (bytes - empty) as f64 / ticks as f64,
    );
}

fn bench_writer(c: &mut Criterion) {
    let run = wet_stop();
    print_sizes(&run);
    let records = &run.recorder.records;
    let mut group = c.benchmark_group("rig_log_writer");
    group.sample_size(10);
    group.throughput(Throughput::Elements(records.len() as u64));
    group.bench_function("encode_json_only", |b| {
        let encoder = TickEncoder::new();
        let mut buf = Vec::with_capacity(4096);
        b.iter(|| {
            for r in records {
                for group in Group::ALL {
                    buf.clear();
                    encoder.encode(group, r, &mut buf);
                    black_box(&buf);
                }
            }
        });
    });
    group.bench_function("encode_and_write_mcap", |b| {
        let options = WriterOptions::default();
        b.iter(|| black_box(write_run(&run, std::io::sink(), &options)));
    });
    group.finish();
}

criterion_group!(benches, bench_writer);
criterion_main!(benches);
