//! The engine's seams used from outside `rig_loop`, as the MCAP sink, the Python bindings and
//! the campaigns use them: a custom observer and a custom link. The trajectory written
//! through the observer (the `absrig run --csv` columns of `rig_loop::fields`, every tick)
//! has the digest recorded in `tests/golden/closed_loop/digests.csv`.

use abs_rt::controller::Inputs;
use rig_loop::fields::Columns;
use rig_loop::{
    ClosedLoop, Event, EventKind, Link, Observer, RunFinish, RunOptions, RunStart, TickRecord,
};
use rig_sim::Scenario;

/// Hashes the CSV of the run as it streams (FNV-1a, 64 bit), without keeping it.
struct DigestSink {
    columns: Columns,
    hash: u64,
    started: bool,
    finished: bool,
    events: Vec<Event>,
    line: Vec<u8>,
}

impl DigestSink {
    fn new() -> Self {
        Self {
            columns: Columns::closed_loop(),
            hash: 0xcbf2_9ce4_8422_2325,
            started: false,
            finished: false,
            events: Vec::new(),
            line: Vec::new(),
        }
    }

    fn eat(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.hash = (self.hash ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

impl Observer for DigestSink {
    fn on_start(&mut self, start: &RunStart<'_>) {
        assert!(start.controller.is_some() && start.period_s == 1e-3);
        let header = format!("{}\n", self.columns.header());
        self.eat(header.as_bytes());
        self.started = true;
    }

    fn on_event(&mut self, event: &Event) {
        self.events.push(*event);
    }

    fn on_tick(&mut self, record: &TickRecord) {
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        rig_loop::csv::write_row(&mut line, &self.columns, record).unwrap();
        self.eat(&line);
        self.line = line;
    }

    fn on_finish(&mut self, finish: &RunFinish<'_>) {
        assert!(finish.summary.is_some());
        self.finished = true;
    }
}

/// Passes every sample and command through unchanged, counting them.
#[derive(Default)]
struct CountingLink {
    samples: u64,
    commands: u64,
    last_tick: u64,
}

impl Link for CountingLink {
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        assert_eq!(
            tick,
            self.last_tick + 1,
            "one sample per rig tick, in order"
        );
        assert_eq!(inputs.map(|i| i.tick), Some(tick));
        self.last_tick = tick;
        self.samples += 1;
        inputs
    }

    fn to_plant(&mut self, _tick: u64, duty: f64) -> f64 {
        self.commands += 1;
        duty
    }
}

fn golden_digest(case: &str) -> String {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/closed_loop/digests.csv"
    );
    std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{case},")).map(str::to_string))
        .unwrap()
}

#[test]
fn a_custom_observer_and_link_see_the_golden_trajectory() {
    for scenario in ["wet", "wet-to-frozen"] {
        let options = RunOptions::new(Scenario::builtin(scenario).unwrap()).unwrap();
        let mut engine = ClosedLoop::new(options)
            .unwrap()
            .with_link(CountingLink::default());
        let mut sink = DigestSink::new();
        let summary = engine.run(&mut sink);
        assert!(sink.started && sink.finished);
        assert_eq!(
            format!("{:016x}", sink.hash),
            golden_digest(&format!("{scenario}-gs")),
            "{scenario}"
        );
        let link = engine.link();
        assert_eq!(
            (link.samples, link.commands),
            (summary.steps, summary.steps)
        );
        // the events: the brake request at the first tick, the stop at the last, and on
        // wet-to-frozen the road change dated at 0.5 s
        let kinds: Vec<EventKind> = sink.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds.first(), Some(&EventKind::BrakeRequest(true)));
        assert!(matches!(kinds.last(), Some(EventKind::Stop(_))));
        let changes: Vec<f64> = kinds
            .iter()
            .filter_map(|k| match k {
                EventKind::RoadChange {
                    boundary_time_s, ..
                } => Some(*boundary_time_s),
                _ => None,
            })
            .collect();
        if scenario == "wet" {
            assert!(changes.is_empty());
        } else {
            assert_eq!(changes.len(), 1);
            assert!((changes[0] - 0.5).abs() < 1e-9, "{changes:?}");
        }
    }
}

/// A link that loses every third sample: the controller steps on the others only, the
/// records say which, and the run still stops.
#[test]
fn a_custom_link_changes_what_the_controller_sees() {
    struct LoseEveryThird;
    impl Link for LoseEveryThird {
        fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
            inputs.filter(|_| !tick.is_multiple_of(3))
        }
    }
    let options = RunOptions::new(Scenario::builtin("wet").unwrap()).unwrap();
    let mut records = rig_loop::Recorder::default();
    let summary = ClosedLoop::new(options)
        .unwrap()
        .with_link(LoseEveryThird)
        .run(&mut records);
    assert_eq!(records.records.len() as u64, summary.steps);
    for r in &records.records {
        assert_eq!(r.stepped(), !r.tick.is_multiple_of(3), "tick {}", r.tick);
        if !r.stepped() {
            assert_eq!(r.step_ns, 0);
        }
    }
    // every delivered sample after a lost one is flagged as a resynchronization
    assert!(summary.faults > 0);
}
