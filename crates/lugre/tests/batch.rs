//! `DynamicModel::advance_all` (eight points per `fmath::Lanes` computation on the average
//! lumped model's common path) gives the bits of `DynamicModel::advance` on every point, whatever mix of paths a
//! group holds: slipping and rolling points next to zero slip, a stopped rim, series-range
//! patch numbers and decays, NaN and infinities, and every group size (a NaN result is a
//! NaN in both, see `same_bits`).

use lugre::{BristleInputs, BristleStep, DynamicModel, LugreParams};
use proptest::prelude::*;

/// A value of one input: mostly ordinary, sometimes an edge the scalar code branches on.
fn input(ordinary: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => ordinary,
        1 => Just(0.0),
        1 => Just(-0.0),
        // tiny: series-range patch numbers and decays
        1 => -1e-6f64..1e-6,
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), Just(1e300)],
    ]
}

fn inputs() -> impl Strategy<Value = BristleInputs> {
    (
        input(0.05..1.5),
        input(-0.05..0.05),
        input(-3.0..20.0),
        input(-1.0..20.0),
    )
        .prop_map(
            |(road_alpha, z0_m, v_rel_m_s, rim_speed_m_s)| BristleInputs {
                road_alpha,
                z0_m,
                v_rel_m_s,
                rim_speed_m_s,
            },
        )
}

/// The same bits, or both NaN: IEEE 754 leaves the sign and payload of a NaN result open
/// and a compiler may swap the operands of `+` and `*` (which decides which NaN an x86
/// instruction passes on), so "the same NaN" is not a property of the scalar code either.
fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

proptest! {
    // seeded, no regression files: every run checks the same cases
    #![proptest_config(ProptestConfig {
        cases: 2000,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(14),
        ..ProptestConfig::default()
    })]

    #[test]
    fn advance_all_is_advance_on_every_point(
        points in proptest::collection::vec(inputs(), 0..=11),
        dt in prop_oneof![Just(1e-3), 1e-5f64..0.02, Just(0.0)],
        model in prop_oneof![Just(DynamicModel::AverageLumped), Just(DynamicModel::PointContact)],
        beta in prop_oneof![4 => Just(0.5), 1 => Just(1.0)],
    ) {
        let p = LugreParams { stribeck_exponent: beta, ..LugreParams::RIG };
        let nan = BristleStep { z_end_m: f64::NAN, mu_mean: f64::NAN, rate_per_s: f64::NAN };
        let mut out = vec![nan; points.len()];
        model.advance_all(&p, &points, dt, &mut out);
        for (x, got) in points.iter().zip(&out) {
            let one = model.advance(&p, x.road_alpha, x.z0_m, x.v_rel_m_s, x.rim_speed_m_s, dt);
            prop_assert!(
                same_bits(got.z_end_m, one.z_end_m)
                    && same_bits(got.mu_mean, one.mu_mean)
                    && same_bits(got.rate_per_s, one.rate_per_s),
                "{x:?}: batch {got:?}, alone {one:?}"
            );
        }
    }
}
