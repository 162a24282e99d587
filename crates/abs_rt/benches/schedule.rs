//! The run-time gain schedule: 64 multi-affine weights, interpolated X11 and Y1, 3x3 solve.

use abs_rt::schedule::{schedule_point, scheduled_gain};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn schedule(c: &mut Criterion) {
    let point = schedule_point(80.0, 0.17, -40.0, 0.0, 0.0).unwrap();
    c.bench_function("scheduled_gain", |b| {
        b.iter(|| scheduled_gain(black_box(&point)).unwrap())
    });
}

criterion_group!(benches, schedule);
criterion_main!(benches);
