//! One `Controller::step` (estimator predict + update, schedule, control law) in a braking
//! state: the controller is warmed up for 299 ticks of a closed-loop wet stop against the
//! simulated rig (`rig_loop`), then each iteration steps a copy of it with the inputs of tick
//! 300, which a link kept from it (`iter_batched_ref`: the copy is made in the untimed setup
//! and the step works on it in place, so neither the copy nor a move of the 5.5 KB
//! controller is timed).
//!
//! `<kind>-consecutive`: one copy of the warmed controller steps through the recorded inputs
//! of the next 200 ticks (timed from the first to the last), so that no step starts on a
//! freshly copied controller.

use abs_rt::controller::{Controller, ControllerKind, ControllerParams, Inputs};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rig_loop::{ClosedLoop, Link, RunOptions};
use rig_sim::{Scenario, StopConditions};
use std::hint::black_box;

/// Ticks of the warm-up (the last one's sample is withheld and becomes the bench's input).
const WARM_UP_TICKS: u64 = 300;

/// Keeps the sample of one tick from the controller.
#[derive(Debug, Default)]
struct Withhold {
    tick: u64,
    kept: Option<Inputs>,
}

impl Link for Withhold {
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        if tick == self.tick {
            self.kept = inputs;
            return None;
        }
        inputs
    }
}

fn warmed(kind: ControllerKind) -> (Controller, Inputs) {
    let scenario = Scenario::builtin("wet").unwrap();
    let stop = StopConditions {
        time_limit_s: WARM_UP_TICKS as f64 * scenario.plant.period_s,
        ..scenario.stop_conditions()
    };
    let options = RunOptions::with_controller(scenario, ControllerParams::with_kind(kind))
        .stop_conditions(stop);
    let mut engine = ClosedLoop::new(options).unwrap().with_link(Withhold {
        tick: WARM_UP_TICKS,
        kept: None,
    });
    engine.run(&mut ());
    (*engine.controller(), engine.link().kept.unwrap())
}

/// The warmed-up controller and the inputs of the `steps` ticks after the warm-up.
fn warmed_run(kind: ControllerKind, steps: usize) -> (Controller, Vec<Inputs>) {
    let scenario = Scenario::builtin("wet").unwrap();
    let period = scenario.plant.period_s;
    let total = WARM_UP_TICKS as usize + steps;
    let stop = StopConditions {
        time_limit_s: total as f64 * period,
        ..scenario.stop_conditions()
    };
    let options = RunOptions::with_controller(scenario, ControllerParams::with_kind(kind))
        .stop_conditions(stop);
    let mut run = rig_loop::Recorder::default();
    ClosedLoop::new(options).unwrap().run(&mut run);
    let inputs: Vec<Inputs> = run
        .records
        .iter()
        .map(|r| r.delivered.expect("every sample is delivered"))
        .collect();
    assert_eq!(inputs.len(), total, "the stop ended before the window");
    let mut controller = Controller::new(ControllerParams::with_kind(kind)).unwrap();
    for i in &inputs[..WARM_UP_TICKS as usize] {
        controller.step(i);
    }
    (controller, inputs[WARM_UP_TICKS as usize..].to_vec())
}

/// Consecutive steps of one controller over recorded inputs.
const CONSECUTIVE: usize = 200;

fn controller_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("controller_step");
    for kind in [ControllerKind::GainScheduled, ControllerKind::Pi] {
        let (controller, next) = warmed(kind);
        group.bench_function(kind.name(), |b| {
            b.iter_batched_ref(
                || controller,
                |ctl| black_box(ctl.step(black_box(&next))),
                BatchSize::SmallInput,
            )
        });
    }
    for kind in [ControllerKind::GainScheduled, ControllerKind::Pi] {
        let (controller, inputs) = warmed_run(kind, CONSECUTIVE);
        group.bench_function(format!("{}-consecutive", kind.name()), |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                let mut left = iters as usize;
                while left > 0 {
                    let n = left.min(CONSECUTIVE);
                    let mut ctl = controller;
                    let start = std::time::Instant::now();
                    for i in &inputs[..n] {
                        black_box(ctl.step(black_box(i)));
                    }
                    total += start.elapsed();
                    left -= n;
                }
                total
            })
        });
    }
    group.finish();
}

criterion_group!(benches, controller_step);
criterion_main!(benches);
