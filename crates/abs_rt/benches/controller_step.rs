//! One `Controller::step` (estimator predict + update, schedule, control law) in a braking
//! state: the controller is warmed up on the first 300 ticks of a closed-loop wet stop
//! (`common/wet_stop.rs`), then each iteration steps a copy of it with the inputs of tick 300
//! (`iter_batched_ref`: the copy is made in the untimed setup and the step works on it in
//! place, so neither the copy nor a move of the 5.5 KB controller is timed).
//!
//! `<kind>-consecutive`: one copy of the warmed controller steps through the recorded inputs
//! of the next 200 ticks (timed from the first to the last), so that no step starts on a
//! freshly copied controller.

#[path = "common/wet_stop.rs"]
mod wet_stop;

use abs_rt::controller::ControllerKind;
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use wet_stop::warmed_on_wet;

/// Consecutive steps of one controller over recorded inputs.
const CONSECUTIVE: usize = 200;

fn controller_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("controller_step");
    for kind in [ControllerKind::GainScheduled, ControllerKind::Pi] {
        let (controller, next) = warmed_on_wet(kind, 1);
        let next = next[0];
        group.bench_function(kind.name(), |b| {
            b.iter_batched_ref(
                || controller,
                |ctl| black_box(ctl.step(black_box(&next))),
                BatchSize::SmallInput,
            )
        });
    }
    for kind in [ControllerKind::GainScheduled, ControllerKind::Pi] {
        let (controller, inputs) = warmed_on_wet(kind, CONSECUTIVE);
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
