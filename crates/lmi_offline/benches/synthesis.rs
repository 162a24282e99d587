//! The whole synthesis (assembly + Clarabel solve of the 64-vertex LMI) and its a-posteriori
//! verification (1e5 grid points).

use criterion::{Criterion, criterion_group, criterion_main};
use lmi_offline::{DesignConfig, Mode, synthesize, verify};
use std::hint::black_box;

fn synthesis(c: &mut Criterion) {
    let config = DesignConfig::default();
    let mut group = c.benchmark_group("lmi");
    group.sample_size(10);
    group.bench_function("synthesize_scheduled", |b| {
        b.iter(|| synthesize(black_box(&config), Mode::Scheduled).unwrap())
    });
    let s = synthesize(&config, Mode::Scheduled).unwrap();
    group.bench_function("verify_1e5_points", |b| {
        b.iter(|| verify(black_box(&config), black_box(&s)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, synthesis);
criterion_main!(benches);
