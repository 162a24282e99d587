//! `Controller::step` on arbitrary inputs (huge, negative, repeated or skipped ticks, wild
//! counts, NaN true friction) never panics and always returns a finite duty in [0, 1] and
//! finite reported values.

use abs_rt::controller::{Controller, ControllerKind, ControllerParams, Inputs};
use proptest::prelude::*;

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(-0.0),
        -1e300f64..1e300,
        0.0f64..1.0,
    ]
}

fn inputs() -> impl Strategy<Value = (u64, i64, i64, bool, f64)> {
    (
        prop_oneof![Just(0u64), Just(1u64), 0u64..5, Just(u64::MAX)],
        prop_oneof![any::<i64>(), -1000i64..1000, Just(i64::MAX), Just(i64::MIN)],
        prop_oneof![any::<i64>(), -1000i64..1000, Just(i64::MAX), Just(i64::MIN)],
        any::<bool>(),
        any_f64(),
    )
}

proptest! {
    // seeded, no regression files: every run checks the same cases
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(3),
        ..ProptestConfig::default()
    })]

    #[test]
    fn step_never_panics_and_stays_in_range(
        kind in 0usize..6,
        seq in proptest::collection::vec(inputs(), 1..120)
    ) {
        let mut c = Controller::new(ControllerParams::with_kind(ControllerKind::ALL[kind])).unwrap();
        let mut tick = 0u64;
        let (mut up, mut low) = (0i64, 0i64);
        for (dtick, du, dl, request, mu) in seq {
            tick = tick.wrapping_add(dtick);
            up = up.wrapping_add(du);
            low = low.wrapping_add(dl);
            let out = c.step(&Inputs { tick, upper_counts: up, lower_counts: low, brake_request: request, true_mu: mu });
            prop_assert!(out.duty.is_finite() && (0.0..=1.0).contains(&out.duty), "{out:?}");
            let scalars = [
                out.torque_cmd_nm, out.torque_ff_nm, out.slip_hat, out.slip_ref, out.mu_hat,
                out.alpha_hat, out.road_speed_hat_m_s, out.integral_s,
            ];
            for v in scalars.iter().chain(&out.gain).chain(&out.theta) {
                prop_assert!(v.is_finite(), "{out:?}");
            }
        }
    }
}
