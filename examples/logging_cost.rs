//! What the MCAP log costs the control loop: `Controller::step`'s wall time (p50, p99 of
//! every step, pooled over the repeats) on the wet stop without a log, with the log in its
//! blocking mode (unpaced runs: the loop waits for the writer when the queue is full) and in
//! its dropping mode (paced runs: the loop only pushes into the queue), measured in one
//! process, the three alternating so that the machine's load hits them alike.
//!
//! `cargo run --release --example logging_cost` (about 10 s)

use rig_log::{McapSink, QueueMode, RunInfo, SinkOptions};
use rig_loop::{ClosedLoop, Observer, RunOptions, TickRecord};

/// Collects every controller step's wall time.
#[derive(Default)]
struct StepTimes(Vec<u64>);

impl Observer for StepTimes {
    fn on_tick(&mut self, r: &TickRecord) {
        if r.stepped() {
            self.0.push(r.step_ns);
        }
    }
}

fn percentile(sorted: &[u64], q: f64) -> u64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    const REPEATS: usize = 10;
    let dir = std::env::temp_dir().join(format!("absrig-logging-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let modes: [(&str, Option<QueueMode>); 3] = [
        ("no log", None),
        ("log, blocking queue", Some(QueueMode::Blocking)),
        ("log, dropping queue", Some(QueueMode::Dropping)),
    ];
    let mut times: Vec<Vec<u64>> = vec![Vec::new(); modes.len()];
    let mut dropped = 0;
    for _ in 0..REPEATS {
        for (i, (_, mode)) in modes.iter().enumerate() {
            let options = RunOptions::new(rig_sim::Scenario::builtin("wet").unwrap()).unwrap();
            let mut engine = ClosedLoop::new(options).unwrap();
            let mut steps = StepTimes::default();
            match mode {
                None => {
                    engine.run(&mut steps);
                }
                Some(mode) => {
                    let path = dir.join(format!("cost-{i}.mcap"));
                    let sink_options = SinkOptions::new(&path, RunInfo::default()).queue(*mode);
                    let mut sink = McapSink::create(sink_options).expect("log");
                    engine.run(&mut (&mut steps, &mut sink));
                    dropped += sink.finish().expect("writer").dropped.total();
                }
            }
            times[i].extend(steps.0);
        }
    }
    println!("Controller::step on the wet stop, {REPEATS} runs each, interleaved:");
    for ((name, _), t) in modes.iter().zip(&mut times) {
        t.sort_unstable();
        println!(
            "  {name:<22} p50 {:>6} ns   p99 {:>6} ns   ({} steps)",
            percentile(t, 0.5),
            percentile(t, 0.99),
            t.len()
        );
    }
    println!("  records dropped by the dropping queue (unpaced, so it fills): {dropped}");
    let _ = std::fs::remove_dir_all(&dir);
}
