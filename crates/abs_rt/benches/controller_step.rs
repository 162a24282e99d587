//! One `Controller::step` (estimator predict + update, schedule, control law) in a braking
//! state: the controller is warmed up for 300 ticks of a closed-loop wet stop against the
//! simulated rig, then each iteration steps a copy of it with the next tick's inputs
//! (`iter_batched_ref`: the copy is made in the untimed setup and the step works on it in
//! place, so neither the copy nor a move of the 5.5 KB controller is timed).

use abs_rt::controller::{Controller, ControllerKind, ControllerParams, Inputs};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rig_sim::{Command, Scenario};
use std::hint::black_box;

fn warmed(kind: ControllerKind) -> (Controller, Inputs) {
    let scenario = Scenario::builtin("wet").unwrap();
    let mut sim = scenario.simulator();
    let mut c = Controller::new(ControllerParams::with_kind(kind)).unwrap();
    let mut duty = 0.0;
    let mut inputs = None;
    for _ in 0..300 {
        let s = sim.step(&Command::brake(duty));
        let i = Inputs {
            tick: s.measured.tick,
            upper_counts: s.measured.upper_counts,
            lower_counts: s.measured.lower_counts,
            brake_request: true,
            true_mu: 0.17,
        };
        if let Some(prev) = inputs.replace(i) {
            duty = c.step(&prev).duty;
        }
    }
    (c, inputs.unwrap())
}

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
    group.finish();
}

criterion_group!(benches, controller_step);
criterion_main!(benches);
