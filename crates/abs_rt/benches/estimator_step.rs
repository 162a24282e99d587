//! One road-estimator step (UKF predict + update, 7 states, 2 angle measurements) on a
//! braking state, both measurement modes; and its stages (`estimator_stages/*`: the sigma
//! points of the posterior with their Cholesky factor, the process model on all 15 points,
//! one predict, one linear update), to see where a change of the step's time comes from.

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

fn estimator_stages(c: &mut Criterion) {
    let (est, _) = warmed_up(MeasurementMode::BothEncoders);
    let params = EstimatorParams::DEFAULT;
    let (x, p) = (est.state(), est.covariance());
    let model = *est.model();
    let duty = 0.48;
    let mut group = c.benchmark_group("estimator_stages");
    group.bench_function("sigma_points", |b| {
        b.iter(|| ukf::merwe_sigma_points(black_box(&x), black_box(&p), &params.merwe))
    });
    let sigmas = ukf::merwe_sigma_points(&x, &p, &params.merwe).unwrap();
    group.bench_function("transition", |b| {
        b.iter(|| model.transition_sigma_points(black_box(&sigmas), black_box(duty)))
    });
    // a filter at the warmed-up posterior with the estimator's noise and update mode
    let q = params.noise.process_covariance();
    let r = ukf::nalgebra::SMatrix::<f64, 2, 2>::identity()
        * params.noise.angle_measurement_variance_rad2();
    let mut filter = ukf::Ukf::<7, 2>::new(x, p, q, r, params.merwe).unwrap();
    filter.set_update_sigmas(ukf::UpdateSigmas::Deferred);
    group.bench_function("predict", |b| {
        b.iter_batched_ref(
            || filter,
            |f| black_box(f.predict(&model, &duty, params.period_s)),
            criterion::BatchSize::SmallInput,
        )
    });
    filter.predict(&model, &duty, params.period_s).unwrap();
    let z = ukf::nalgebra::SVector::<f64, 2>::new(x[5] + 1e-3, x[6] - 1e-3);
    group.bench_function("update_linear", |b| {
        b.iter_batched_ref(
            || filter,
            |f| black_box(f.update_linear(&abs_rt::road_estimator::H_BOTH_ENCODERS, &z)),
            criterion::BatchSize::SmallInput,
        )
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(3));
    targets = estimator_step, estimator_stages
}
criterion_main!(benches);
