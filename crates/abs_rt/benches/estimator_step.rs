//! One road-estimator step (UKF predict + update, 7 states, 2 angle measurements) on a
//! braking state, both measurement modes.

use abs_rt::road_estimator::MeasurementMode;
use abs_rt::{EstimatorInput, EstimatorParams, RoadEstimator};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// An estimator that has run 200 ticks of a synthetic braking run (counts from a constant
/// deceleration), so that the covariance is a realistic one.
fn warmed_up(mode: MeasurementMode) -> (RoadEstimator, EstimatorInput) {
    let params = EstimatorParams {
        measurement: mode,
        ..EstimatorParams::DEFAULT
    };
    let mut est = RoadEstimator::new(params).unwrap();
    let cpr = 4096.0 / core::f64::consts::TAU;
    let (mut th1, mut th2) = (0.0f64, 0.0f64);
    let mut input = EstimatorInput {
        duty: 0.48,
        upper_counts: 0,
        lower_counts: 0,
    };
    for k in 0..200 {
        let t = f64::from(k) * 1e-3;
        let w2 = 140.0 - 40.0 * t;
        let w1 = w2 * 0.099 / 0.0995 * (1.0 - 0.05 * (t * 10.0).min(1.0));
        th1 += w1 * 1e-3;
        th2 += w2 * 1e-3;
        input.upper_counts = (th1 * cpr).floor() as i64;
        input.lower_counts = (th2 * cpr).floor() as i64;
        est.step(&input);
    }
    (est, input)
}

fn estimator_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("estimator_step");
    for (name, mode) in [
        ("both_encoders", MeasurementMode::BothEncoders),
        ("upper_only", MeasurementMode::UpperEncoderOnly),
    ] {
        let (est, input) = warmed_up(mode);
        group.bench_function(name, |b| {
            b.iter_batched_ref(
                || est,
                |e| black_box(e.step(black_box(&input))),
                criterion::BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(3));
    targets = estimator_step
}
criterion_main!(benches);
