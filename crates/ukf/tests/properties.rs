//! Property tests: SPD covariance over long runs; bad covariances are errors, never panics
//! or NaN, and a failed call leaves the filter unchanged.

mod common;

use common::{Linear, Pendulum, Rng, linear_q, linear_r};
use proptest::prelude::*;
use ukf::nalgebra::{Matrix2, Matrix3, Vector2, Vector3, Vector4};
use ukf::{MerweParams, RecoveryPolicy, Stage, Ukf, UkfError, UkfModel, UpdateSigmas};

const PARAMS: MerweParams = MerweParams {
    spread_alpha: 0.5,
    prior_beta: 2.0,
    secondary_kappa: 0.0,
};

fn assert_spd(p: &Matrix3<f64>, what: &str) {
    assert!(p.iter().all(|v| v.is_finite()), "{what}: non-finite {p}");
    let asym = (p - p.transpose()).abs().max();
    assert!(
        asym <= 1e-12 * p.abs().max(),
        "{what}: asymmetric by {asym:e}"
    );
    assert!(p.cholesky().is_some(), "{what}: not positive definite {p}");
}

/// Random symmetric indefinite 3x3: rotation of diag(d0, d1, -|d2|).
fn indefinite(d: [f64; 3], angles: [f64; 3]) -> Matrix3<f64> {
    let rot = ukf::nalgebra::Rotation3::from_euler_angles(angles[0], angles[1], angles[2]);
    let r = rot.matrix();
    let p = r * Matrix3::from_diagonal(&Vector3::new(d[0], d[1], -d[2].abs())) * r.transpose();
    (p + p.transpose()) * 0.5
}

fn pendulum_filter(q_scale: f64, r_scale: f64) -> Ukf<3, 2> {
    Ukf::new(
        Vector3::new(0.3, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.3, 0.5, 0.01)),
        Matrix3::from_diagonal(&Vector3::new(1e-6, 4e-4, 1e-6)) * q_scale,
        Matrix2::new(4e-4, 0.0, 0.0, 2.5e-3) * r_scale,
        PARAMS,
    )
    .unwrap()
}

/// Exact state comparison that also treats NaN == NaN (the injected covariance may hold NaN).
fn bits(f: &Ukf<3, 2>) -> String {
    format!("{f:?}")
}

/// A model whose outputs are garbage on demand.
struct Broken {
    f_nan: bool,
    h_inf: bool,
}

impl UkfModel<3, 2> for Broken {
    type Input = ();
    fn f(&self, x: &Vector3<f64>, _: &(), dt: f64) -> Vector3<f64> {
        let mut y = x + Vector3::new(x[1] * dt, 0.0, 0.0);
        if self.f_nan && x[0] > 0.0 {
            y[2] = f64::NAN;
        }
        y
    }
    fn h(&self, x: &Vector3<f64>) -> Vector2<f64> {
        let z = Vector2::new(x[0], x[1]);
        if self.h_inf {
            Vector2::new(f64::INFINITY, z[1])
        } else {
            z
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(21),
        ..ProptestConfig::default()
    })]

    #[test]
    fn covariance_stays_spd_over_long_random_runs(
        seed in any::<u64>(),
        q_scale in 0.01f64..100.0,
        r_scale in 0.01f64..100.0,
        reuse in any::<bool>(),
        outlier_rate in 0.0f64..0.2,
    ) {
        let model = Pendulum::GOLDEN;
        let mut f = pendulum_filter(q_scale, r_scale);
        if reuse {
            f.set_update_sigmas(UpdateSigmas::ReusePropagated);
        }
        let mut rng = Rng::new(seed);
        let mut truth = Vector3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), 0.05);
        for step in 0..1500 {
            let dt = rng.range(0.005, 0.03);
            let u = rng.range(-5.0, 5.0);
            truth = model.f(&truth, &u, dt);
            let mut z = model.h(&truth)
                + Vector2::new(0.02 * rng.normal(), 0.05 * rng.normal()) * r_scale.sqrt();
            if rng.uniform() < outlier_rate {
                z += Vector2::new(rng.range(-5.0, 5.0), rng.range(-50.0, 50.0));
            }
            f.predict(&model, &u, dt).unwrap();
            assert_spd(f.p(), &format!("prior {step}"));
            let rep = f.update(&model, &z).unwrap();
            prop_assert!(rep.nis >= 0.0 && rep.nis.is_finite());
            assert_spd(f.p(), &format!("posterior {step}"));
            prop_assert!(f.x().iter().all(|v| v.is_finite()));
        }
    }

}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 200,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(22),
        ..ProptestConfig::default()
    })]

    #[test]
    fn indefinite_covariance_is_an_error_and_leaves_state_unchanged(
        d in prop::array::uniform3(1e-6f64..10.0),
        angles in prop::array::uniform3(-3.0f64..3.0),
        seed in any::<u64>(),
    ) {
        let bad = indefinite(d, angles);
        let model = Pendulum::GOLDEN;
        let q = Matrix3::from_diagonal(&Vector3::new(1e-6, 4e-4, 1e-6));
        let r = Matrix2::new(4e-4, 0.0, 0.0, 2.5e-3);

        // constructor
        let e = Ukf::<3, 2>::new(Vector3::zeros(), bad, q, r, PARAMS).unwrap_err();
        prop_assert_eq!(e, UkfError::NotPositiveDefinite { stage: Stage::Initial });

        // run a little so that the filter has a non-trivial history
        let mut f = pendulum_filter(1.0, 1.0);
        let mut rng = Rng::new(seed);
        for _ in 0..5 {
            f.predict(&model, &rng.range(-1.0, 1.0), 0.02).unwrap();
            f.update(&model, &Vector2::new(rng.range(-0.3, 0.3), rng.normal())).unwrap();
        }

        // validated reset
        let before = f;
        let e = f.reset_covariance(bad).unwrap_err();
        prop_assert_eq!(e, UkfError::NotPositiveDefinite { stage: Stage::Reset });
        prop_assert_eq!(f, before);

        // unchecked injection, then predict and update both fail without side effects
        f.set_covariance_unchecked(bad);
        let before = f;
        let e = f.predict(&model, &0.5, 0.02).unwrap_err();
        prop_assert_eq!(e, UkfError::NotPositiveDefinite { stage: Stage::SigmaPoints });
        prop_assert_eq!(f, before);
        let e = f.update(&model, &Vector2::new(0.1, 0.0)).unwrap_err();
        prop_assert_eq!(e, UkfError::NotPositiveDefinite { stage: Stage::SigmaPoints });
        prop_assert_eq!(f, before);

        // recovery: reset to a good covariance and continue
        f.reset_covariance(Matrix3::identity() * 0.1).unwrap();
        f.predict(&model, &0.5, 0.02).unwrap();
        f.update(&model, &Vector2::new(0.1, 0.0)).unwrap();
        assert_spd(f.p(), "after reset");
    }

    #[test]
    fn arbitrary_matrices_never_panic(
        entries in prop::array::uniform9(prop_oneof![
            4 => -10.0f64..10.0,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(0.0),
            1 => any::<f64>(),
        ]),
        z in prop::array::uniform2(prop_oneof![4 => -10.0f64..10.0, 1 => any::<f64>()]),
        dt in prop_oneof![4 => -0.1f64..0.1, 1 => any::<f64>()],
        u in any::<f64>(),
    ) {
        let model = Pendulum::GOLDEN;
        let mut f = pendulum_filter(1.0, 1.0);
        f.set_covariance_unchecked(Matrix3::from_row_slice(&entries));
        for _ in 0..3 {
            let before = f;
            match f.predict(&model, &u, dt) {
                Ok(_) => prop_assert!(f.x().iter().chain(f.p().iter()).all(|v| v.is_finite())),
                Err(_) => prop_assert_eq!(bits(&f), bits(&before)),
            }
            let before = f;
            match f.update(&model, &Vector2::from_row_slice(&z)) {
                Ok(rep) => {
                    prop_assert!(rep.nis.is_finite() && rep.nis >= 0.0);
                    prop_assert!(f.x().iter().chain(f.p().iter()).all(|v| v.is_finite()));
                }
                Err(_) => prop_assert_eq!(bits(&f), bits(&before)),
            }
        }
    }
}

#[test]
fn non_finite_model_outputs_are_errors() {
    let mut f = pendulum_filter(1.0, 1.0);
    let before = f;
    let e = f
        .predict(
            &Broken {
                f_nan: true,
                h_inf: false,
            },
            &(),
            0.1,
        )
        .unwrap_err();
    assert_eq!(
        e,
        UkfError::NonFinite {
            stage: Stage::ProcessModel
        }
    );
    assert_eq!(f, before);

    f.predict(
        &Broken {
            f_nan: false,
            h_inf: false,
        },
        &(),
        0.1,
    )
    .unwrap();
    let before = f;
    let e = f
        .update(
            &Broken {
                f_nan: false,
                h_inf: true,
            },
            &Vector2::zeros(),
        )
        .unwrap_err();
    assert_eq!(
        e,
        UkfError::NonFinite {
            stage: Stage::MeasurementModel
        }
    );
    assert_eq!(f, before);

    let m = Broken {
        f_nan: false,
        h_inf: false,
    };
    let e = f.update(&m, &Vector2::new(f64::NAN, 0.0)).unwrap_err();
    assert_eq!(
        e,
        UkfError::NonFinite {
            stage: Stage::Measurement
        }
    );
    assert_eq!(f, before);
    let e = f.predict(&m, &(), f64::INFINITY).unwrap_err();
    assert_eq!(e, UkfError::InvalidParameter(ukf::Param::TimeStep));
    assert_eq!(f, before);
    assert!(f.update(&m, &Vector2::zeros()).unwrap().accepted);
}

#[test]
fn innovation_not_positive_definite_is_reported() {
    // A very negative prior_beta makes the centre covariance weight Wc0 strongly negative;
    // with a nonlinear h the centre residual is non-zero and S becomes indefinite.
    struct Square;
    impl UkfModel<3, 2> for Square {
        type Input = ();
        fn f(&self, x: &Vector3<f64>, _: &(), _: f64) -> Vector3<f64> {
            *x
        }
        fn h(&self, x: &Vector3<f64>) -> Vector2<f64> {
            Vector2::new(x[0] * x[0], x[1])
        }
    }
    let params = MerweParams {
        prior_beta: -1000.0,
        ..PARAMS
    };
    let mut f = Ukf::<3, 2>::new(
        Vector3::zeros(),
        Matrix3::identity(),
        Matrix3::identity() * 1e-3,
        Matrix2::identity() * 1e-4,
        params,
    )
    .unwrap();
    f.predict(&Square, &(), 0.1).unwrap();
    let before = f;
    assert_eq!(
        f.update(&Square, &Vector2::zeros()),
        Err(UkfError::InnovationNotPositiveDefinite)
    );
    assert_eq!(f, before);
}

#[test]
fn recovery_policy_and_helpers() {
    let model = Pendulum::GOLDEN;
    let mut f = pendulum_filter(1.0, 1.0);
    // singular (rank 2) covariance: fails without a policy
    let singular = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.5);
    f.set_covariance_unchecked(singular);
    assert_eq!(
        f.predict(&model, &0.0, 0.02),
        Err(UkfError::NotPositiveDefinite {
            stage: Stage::SigmaPoints
        })
    );
    let mut g = f;
    g.set_recovery_policy(RecoveryPolicy::SymmetrizeAndJitter { jitter: 1e-9 })
        .unwrap();
    let rep = g.predict(&model, &0.0, 0.02).unwrap();
    assert_eq!(rep.recovery, ukf::Recovery::SymmetrizedAndJittered);
    assert_spd(g.p(), "recovered");
    // manual helpers do the same
    f.symmetrize();
    f.add_jitter(1e-9).unwrap();
    f.predict(&model, &0.0, 0.02).unwrap();
    assert_eq!(f.p(), g.p());
    assert!(f.add_jitter(-1.0).is_err());
    assert!(f.add_jitter(f64::NAN).is_err());
    assert!(
        f.set_recovery_policy(RecoveryPolicy::SymmetrizeAndJitter { jitter: -1.0 })
            .is_err()
    );

    // asymmetric but SPD upper triangle... a strongly asymmetric matrix whose upper
    // triangle is indefinite is repaired by symmetrization alone
    let mut h = pendulum_filter(1.0, 1.0);
    h.set_recovery_policy(RecoveryPolicy::SymmetrizeAndJitter { jitter: 0.0 })
        .unwrap();
    h.set_covariance_unchecked(Matrix3::new(1.0, 3.0, 0.0, -2.0, 1.0, 0.0, 0.0, 0.0, 1.0));
    assert_eq!(
        h.predict(&model, &0.0, 0.02).unwrap().recovery,
        ukf::Recovery::Symmetrized
    );
}

#[test]
fn constructor_validation() {
    let x0 = Vector4::zeros();
    let p0 = ukf::nalgebra::Matrix4::identity();
    let (q, r) = (linear_q(), linear_r());
    assert!(Ukf::<4, 2>::new(x0, p0, q, r, PARAMS).is_ok());
    let mut xn = x0;
    xn[2] = f64::NAN;
    assert_eq!(
        Ukf::<4, 2>::new(xn, p0, q, r, PARAMS).unwrap_err(),
        UkfError::NonFinite {
            stage: Stage::Initial
        }
    );
    let mut qa = q;
    qa[(0, 1)] += 1.0;
    assert_eq!(
        Ukf::<4, 2>::new(x0, p0, qa, r, PARAMS).unwrap_err(),
        UkfError::InvalidParameter(ukf::Param::ProcessNoise)
    );
    assert_eq!(
        Ukf::<4, 2>::new(x0, p0, q, -r, PARAMS).unwrap_err(),
        UkfError::InvalidParameter(ukf::Param::MeasurementNoise)
    );
    let bad = MerweParams {
        secondary_kappa: -4.0,
        ..PARAMS
    };
    assert_eq!(
        Ukf::<4, 2>::new(x0, p0, q, r, bad).unwrap_err(),
        UkfError::InvalidParameter(ukf::Param::Scaling)
    );
    let bad = MerweParams {
        spread_alpha: f64::NAN,
        ..PARAMS
    };
    assert!(Ukf::<4, 2>::new(x0, p0, q, r, bad).is_err());
    // the filter is plain Copy data
    fn copy<T: Copy>(_: T) {}
    copy(Ukf::<4, 2>::new(x0, p0, q, r, PARAMS).unwrap());
    let _ = Linear { damping: 0.0 };
}

#[test]
fn errors_display_as_sentences_not_debug_names() {
    let e = UkfError::NonFinite {
        stage: Stage::ProcessModel,
    };
    assert_eq!(e.to_string(), "non-finite value in the process model");
    let e = UkfError::NotPositiveDefinite {
        stage: Stage::PriorSigmaPoints,
    };
    assert_eq!(
        e.to_string(),
        "covariance not positive definite in the sigma points redrawn from the prior"
    );
    let e = UkfError::InvalidParameter(ukf::Param::NisGate);
    assert_eq!(
        e.to_string(),
        "invalid parameter: the NIS gate threshold is NaN or not > 0"
    );
}
