//! No panics, non-finite inputs rejected, encoder glitches skipped, parameter validation.

use abs_rt::road_estimator::{IDX_ALPHA, MeasurementMode};
use abs_rt::{EstimatorError, EstimatorInput, EstimatorParams, RoadEstimator};
use proptest::prelude::*;

fn input(duty: f64, c1: i64, c2: i64) -> EstimatorInput {
    EstimatorInput {
        duty,
        upper_counts: c1,
        lower_counts: c2,
    }
}

/// 100 ticks of a wheel pair at about 140 rad/s.
fn running() -> (RoadEstimator, i64, i64) {
    let mut est = RoadEstimator::new(EstimatorParams::DEFAULT).unwrap();
    let (mut c1, mut c2) = (0i64, 0i64);
    for _ in 0..100 {
        c1 += 91;
        c2 += 92;
        est.step(&input(0.0, c1, c2));
    }
    (est, c1, c2)
}

#[test]
fn first_two_ticks_initialize() {
    let mut est = RoadEstimator::new(EstimatorParams::DEFAULT).unwrap();
    assert!(est.step(&input(0.0, 0, 0)).health.initializing);
    let out = est.step(&input(0.0, 91, 92));
    assert!(!out.health.initializing);
    assert!((out.state.upper_omega_rad_s - 91.0 * core::f64::consts::TAU / 4.096).abs() < 1e-9);
    assert_eq!(out.road_alpha, 0.5);
}

#[test]
fn non_finite_duty_is_rejected_and_state_kept() {
    let (mut est, c1, c2) = running();
    let before = est.state();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let out = est.step(&input(bad, c1 + 91, c2 + 92));
        assert!(out.health.input_rejected);
        assert_eq!(est.state(), before);
    }
    let out = est.step(&input(0.5, c1 + 91, c2 + 92));
    assert!(!out.health.degraded(), "{:?}", out.health);
}

#[test]
fn encoder_glitch_skips_the_update() {
    let (mut est, c1, c2) = running();
    let out = est.step(&input(0.0, c1 + 1_000_000, c2 + 92));
    assert!(out.health.measurement_rejected);
    assert!(out.nis.is_none());
    assert!(out.road_alpha.is_finite());
}

#[test]
fn lost_samples_are_propagated_over() {
    use abs_rt::road_estimator::{IDX_TH1, IDX_W1, MAX_GAP_TICKS};
    let (est0, c1, c2) = running();
    let w1 = est0.state()[IDX_W1];
    // samples lost: the next counts are MAX_GAP_TICKS periods on; the speed estimate stays put
    let g = i64::from(MAX_GAP_TICKS);
    let mut est = est0;
    let out = est.step_after(&input(0.0, c1 + g * 91, c2 + g * 92), MAX_GAP_TICKS);
    assert!(
        !out.health.measurement_rejected && out.nis.is_some(),
        "{:?}",
        out.health
    );
    assert!(
        (out.state.upper_omega_rad_s - w1).abs() < 0.02 * w1,
        "{}",
        out.state.upper_omega_rad_s
    );
    // the same counts taken as one period: implausible, rejected
    let mut one = est0;
    assert!(
        one.step(&input(0.0, c1 + g * 91, c2 + g * 92))
            .health
            .measurement_rejected
    );
    // a gap longer than MAX_GAP_TICKS: propagated MAX_GAP_TICKS periods, angles re-anchored
    let n = i64::from(MAX_GAP_TICKS) + 20;
    let mut long = est0;
    let out = long.step_after(&input(0.0, c1 + n * 91, c2 + n * 92), n as u32);
    assert!(out.health.measurement_rejected && !out.health.update_failed);
    let measured = ((c1 + n * 91) as f64 + 0.5) * core::f64::consts::TAU / 4096.0;
    assert_eq!(long.state()[IDX_TH1], measured);
    assert!((out.state.upper_omega_rad_s - w1).abs() < 0.02 * w1);
    // and the next ordinary tick updates again
    let out = long.step(&input(0.0, c1 + (n + 1) * 91, c2 + (n + 1) * 92));
    assert!(!out.health.measurement_rejected && out.nis.is_some());
}

#[test]
fn backward_counts_are_glitches_and_a_new_origin_is_taken_after_five() {
    use abs_rt::road_estimator::{IDX_TH1, MAX_REJECTED_IN_ROW};
    let (mut est, c1, c2) = running();
    // 100 counts back: within the speed limit, but wheels do not turn backwards
    assert!(
        est.step(&input(0.0, c1 - 100, c2 - 100))
            .health
            .measurement_rejected
    );
    // the next good sample is checked against the last good one, two periods back
    let out = est.step(&input(0.0, c1 + 2 * 91, c2 + 2 * 92));
    assert!(
        !out.health.measurement_rejected && out.nis.is_some(),
        "{:?}",
        out.health
    );
    // an encoder reset: the counts restart near 0 and keep counting
    let (mut r1, mut r2) = (7i64, 9i64);
    for k in 1..=MAX_REJECTED_IN_ROW {
        let out = est.step(&input(0.0, r1, r2));
        assert!(out.health.measurement_rejected, "sample {k}");
        assert!(
            out.state.upper_omega_rad_s > 100.0,
            "the model carries the speed"
        );
        r1 += 91;
        r2 += 92;
    }
    // the fifth was taken as the new origin (angles re-anchored); from then on: updates
    let anchored = ((r1 - 91) as f64 + 0.5) * core::f64::consts::TAU / 4096.0;
    assert_eq!(est.state()[IDX_TH1], anchored);
    let out = est.step(&input(0.0, r1, r2));
    assert!(
        !out.health.measurement_rejected && out.nis.is_some(),
        "{:?}",
        out.health
    );
}

#[test]
fn a_long_gap_ending_in_a_glitch_re_anchors_at_the_next_good_sample() {
    use abs_rt::road_estimator::MAX_GAP_TICKS;
    let (mut est, c1, c2) = running();
    let n = i64::from(MAX_GAP_TICKS) + 20;
    // the first sample after the gap is a glitch: rejected, the angles still lag
    let out = est.step_after(&input(0.0, c1 + n * 91 + 100_000, c2 + n * 92), n as u32);
    assert!(out.health.measurement_rejected);
    // the next good one re-anchors instead of updating against lagging angles ...
    let out = est.step(&input(0.0, c1 + (n + 1) * 91, c2 + (n + 1) * 92));
    assert!(
        out.health.measurement_rejected && out.nis.is_none(),
        "{:?}",
        out.health
    );
    // ... and from then on the updates are ordinary
    for k in 2..10 {
        let out = est.step(&input(0.0, c1 + (n + k) * 91, c2 + (n + k) * 92));
        assert!(!out.health.measurement_rejected, "tick {k}");
        assert!(out.nis.unwrap() < 50.0, "tick {k}: NIS {:?}", out.nis);
        let w1 = out.state.upper_omega_rad_s;
        assert!((w1 - 139.6).abs() < 3.0, "tick {k}: w1 {w1}");
    }
}

#[test]
fn upper_only_mode_ignores_a_broken_lower_encoder() {
    let params = EstimatorParams {
        measurement: MeasurementMode::UpperEncoderOnly,
        ..EstimatorParams::DEFAULT
    };
    let mut est = RoadEstimator::new(params).unwrap();
    let (mut c1, mut c2) = (0i64, 0i64);
    let mut updates = 0;
    for k in 0..200 {
        c1 += 91;
        // from tick 50 the lower counter runs backwards
        c2 += if k < 50 { 92 } else { -92 };
        let out = est.step(&input(0.0, c1, c2));
        updates += usize::from(out.nis.is_some());
    }
    assert_eq!(
        updates, 198,
        "every tick after the two initializing ones updates"
    );
    // broken from the start, too
    let mut est = RoadEstimator::new(params).unwrap();
    let (mut c1, mut c2, mut updates) = (0i64, 0i64, 0);
    for _ in 0..200 {
        c1 += 91;
        c2 -= 92;
        updates += usize::from(est.step(&input(0.0, c1, c2)).nis.is_some());
    }
    assert_eq!(updates, 198);
}

#[test]
fn initialization_after_a_gap_divides_by_the_periods() {
    let mut est = RoadEstimator::new(EstimatorParams::DEFAULT).unwrap();
    est.step(&input(0.0, 0, 0));
    let out = est.step_after(&input(0.0, 2 * 91, 2 * 92), 2);
    let w1 = 91.0 * core::f64::consts::TAU / 4.096;
    assert!(
        (out.state.upper_omega_rad_s - w1).abs() < 1e-9,
        "{}",
        out.state.upper_omega_rad_s
    );
    // and a backward first step is not a speed
    let mut est = RoadEstimator::new(EstimatorParams::DEFAULT).unwrap();
    est.step(&input(0.0, 1000, 1000));
    assert!(est.step(&input(0.0, 900, 1092)).health.measurement_rejected);
}

#[test]
fn a_reversed_encoder_is_reported_as_an_encoder_fault() {
    let (mut est, c1, c2) = running();
    // the upper counter runs backwards, forever (a stopped counter would read as a locked
    // wheel, which counts alone cannot tell apart): reported from the second new origin on,
    // on every tick
    for k in 1..40 {
        let out = est.step(&input(0.0, c1 - k * 91, c2 + k * 92));
        assert_eq!(out.health.encoder_fault, k >= 10, "tick {k}");
        assert!(out.health.degraded() || k < 5);
        assert!(out.state.upper_omega_rad_s.is_finite());
    }
    // a plausible sample clears it
    // (forward from the last origin, taken at tick 35)
    let out = est.step(&input(0.0, c1 - 30 * 91, c2 + 40 * 92));
    assert!(!out.health.encoder_fault && !out.health.measurement_rejected);
}

#[test]
fn bad_parameters_are_named() {
    let p = EstimatorParams {
        period_s: 0.0,
        ..EstimatorParams::DEFAULT
    };
    assert!(matches!(
        RoadEstimator::new(p),
        Err(EstimatorError::InvalidParameter {
            field: "period_s",
            ..
        })
    ));
    let p = EstimatorParams {
        initial_alpha: 3.0,
        ..EstimatorParams::DEFAULT
    };
    assert!(RoadEstimator::new(p).is_err());
    let mut p = EstimatorParams::DEFAULT;
    p.lugre.sigma0_per_m = f64::NAN;
    assert!(matches!(
        RoadEstimator::new(p),
        Err(EstimatorError::Friction(_))
    ));
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(5),
        ..ProptestConfig::default()
    })]

    /// Arbitrary duties (including NaN) and count increments: never panics, alpha stays in
    /// its box and finite.
    #[test]
    fn arbitrary_inputs_never_panic(
        upper_only in any::<bool>(),
        steps in proptest::collection::vec((prop_oneof![Just(f64::NAN), -1.0f64..2.0], -5i64..200, -5i64..200), 1..300)
    ) {
        let params = EstimatorParams {
            measurement: if upper_only { MeasurementMode::UpperEncoderOnly } else { MeasurementMode::BothEncoders },
            ..EstimatorParams::DEFAULT
        };
        let mut est = RoadEstimator::new(params).unwrap();
        let (mut c1, mut c2) = (0i64, 0i64);
        for (duty, d1, d2) in steps {
            c1 += d1;
            c2 += d2;
            let out = est.step(&input(duty, c1, c2));
            prop_assert!(out.road_alpha.is_finite());
            prop_assert!(out.road_alpha >= 0.05 && out.road_alpha <= 2.0);
            prop_assert!(est.state()[IDX_ALPHA].is_finite());
        }
    }
}
