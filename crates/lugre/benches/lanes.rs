//! The bristle step of `2 K` points in one `fmath::Lanes` computation
//! (`DynamicModel::advance_lanes`), for several widths: a computation is a chain of dependent
//! `sqrt`, `exp` and divisions, so narrow computations are bound by its latency and wide ones
//! by throughput; the width at which the time per point stops falling is the one to batch
//! at (README "The real-time step", item 12). Inputs on the common (lane) path: braking at
//! moderate slip.

use criterion::{Criterion, criterion_group, criterion_main};
use lugre::{BristleInputLanes, DynamicModel, Lanes, LugreParams};
use std::hint::black_box;

fn width<const K: usize>(c: &mut Criterion, p: &LugreParams) {
    let x = BristleInputLanes::<K> {
        road_alpha: Lanes::from_fn(|i| 0.5 + 0.001 * i as f64),
        z0_m: Lanes::splat(4e-4),
        v_rel_m_s: Lanes::from_fn(|i| 2.0 + 0.01 * i as f64),
        rim_speed_m_s: Lanes::splat(9.0),
    };
    c.bench_function(&format!("advance_lanes/{}", 2 * K), |b| {
        b.iter(|| DynamicModel::AverageLumped.advance_lanes(p, black_box(&x), 1e-3))
    });
}

fn lanes(c: &mut Criterion) {
    let p = LugreParams::RIG;
    width::<1>(c, &p);
    width::<2>(c, &p);
    width::<4>(c, &p);
    width::<6>(c, &p);
    width::<8>(c, &p);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(2));
    targets = lanes
}
criterion_main!(benches);
