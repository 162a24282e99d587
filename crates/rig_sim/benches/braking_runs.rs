//! Full braking runs to the stop speed at the default period (T = 1 ms, 2 sub-steps), one per
//! road. Simulated seconds per wall second = stop time / measured time per run.

use criterion::{Criterion, criterion_group, criterion_main};
use rig_loop::run_open_loop;
use rig_sim::Scenario;
use std::hint::black_box;

fn braking_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("braking_run");
    for (name, duty) in [
        ("dry", 1.0),
        ("wet", 0.5),
        ("frozen", 0.45),
        ("wet-to-frozen", 0.48),
    ] {
        let scenario = Scenario::builtin(name).unwrap();
        let simulated_s = run_open_loop(&scenario, duty, &mut ()).stop_time_s;
        group.bench_function(
            format!("{name}_duty{duty}_{simulated_s:.3}s_simulated"),
            |b| b.iter(|| run_open_loop(black_box(&scenario), black_box(duty), &mut ())),
        );
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = braking_runs
}
criterion_main!(benches);
