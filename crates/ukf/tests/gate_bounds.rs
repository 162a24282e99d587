//! NIS gate and box constraints.

mod common;

use common::{Linear, Pendulum, Rng, linear_q, linear_r};
use ukf::nalgebra::{Matrix2, Matrix3, Matrix4, Vector2, Vector3, Vector4};
use ukf::{MerweParams, Ukf, UkfModel};

const PARAMS: MerweParams = MerweParams {
    spread_alpha: 0.5,
    prior_beta: 2.0,
    secondary_kappa: 0.0,
};

fn linear_filter() -> Ukf<4, 2> {
    Ukf::new(
        Vector4::new(0.0, 1.0, 0.0, -1.0),
        Matrix4::identity() * 0.5,
        linear_q(),
        linear_r(),
        PARAMS,
    )
    .unwrap()
}

#[test]
fn nis_gate_rejects_gross_outlier_and_accepts_normal_measurements() {
    let model = Linear { damping: 0.05 };
    let mut f = linear_filter();
    // chi-square(2) 99.9 % quantile
    f.set_nis_gate(Some(13.8)).unwrap();
    let lr = linear_r().cholesky().unwrap().l();
    let lq = linear_q().cholesky().unwrap().l();
    let mut rng = Rng::new(7);
    let mut truth = Vector4::new(0.0, 1.0, 0.0, -1.0);
    let (mut accepted, mut total) = (0, 0);
    for step in 0..600 {
        let dt = 0.02;
        let u = Vector2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let w = Vector4::new(rng.normal(), rng.normal(), rng.normal(), rng.normal());
        truth = model.f(&truth, &u, dt) + lq * w;
        let z = model.h(&truth) + lr * Vector2::new(rng.normal(), rng.normal());
        f.predict(&model, &u, dt).unwrap();
        if step % 50 == 49 {
            // gross outlier: 100 sigma off
            let before = f;
            let rep = f.update(&model, &(z + Vector2::new(30.0, -30.0))).unwrap();
            assert!(!rep.accepted, "step {step}: nis {}", rep.nis);
            assert!(rep.nis > 13.8);
            assert_eq!(f.x(), before.x());
            assert_eq!(f.p(), before.p());
            assert_eq!(f.x_post(), f.x_prior());
            assert_eq!(f.p_post(), f.p_prior());
            assert_eq!(f.x_prior(), before.x_prior());
            assert_eq!(f.nis(), Some(rep.nis));
            assert_eq!(f.innovation(), &rep.innovation);
            assert_eq!(f.innovation_cov(), &rep.innovation_cov);
            assert_eq!(f.kalman_gain(), &ukf::nalgebra::Matrix4x2::zeros());
            // the real measurement of the same step is still accepted afterwards
            assert!(f.update(&model, &z).unwrap().accepted);
            continue;
        }
        let rep = f.update(&model, &z).unwrap();
        total += 1;
        if rep.accepted {
            accepted += 1;
        }
        assert!(f.innovation_cov().cholesky().is_some());
    }
    assert!(
        accepted as f64 >= 0.99 * total as f64,
        "{accepted} / {total}"
    );
    // gate off: the outlier is taken
    f.set_nis_gate(None).unwrap();
    f.predict(&model, &Vector2::zeros(), 0.02).unwrap();
    assert!(f.update(&model, &Vector2::new(1e3, 1e3)).unwrap().accepted);
    assert!(f.set_nis_gate(Some(f64::NAN)).is_err());
    assert!(f.set_nis_gate(Some(0.0)).is_err());
}

#[test]
fn box_constraints_hold_and_leave_covariance_alone() {
    let model = Pendulum::GOLDEN;
    let mut f = Ukf::<3, 2>::new(
        Vector3::new(0.3, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.3, 0.5, 0.01)),
        Matrix3::from_diagonal(&Vector3::new(1e-6, 4e-4, 1e-6)),
        Matrix2::new(4e-4, 0.0, 0.0, 2.5e-3),
        PARAMS,
    )
    .unwrap();
    let lower = Vector3::new(-0.5, f64::NEG_INFINITY, -0.01);
    let upper = Vector3::new(0.5, f64::INFINITY, 0.01);
    f.set_state_bounds(lower, upper).unwrap();
    let inside = |x: &Vector3<f64>| (0..3).all(|i| lower[i] <= x[i] && x[i] <= upper[i]);
    let mut rng = Rng::new(11);
    let mut truth = Vector3::new(1.0, 2.0, 0.2);
    let mut clamped = 0;
    for _ in 0..500 {
        let u = rng.range(-3.0, 3.0);
        truth = model.f(&truth, &u, 0.02);
        let z = model.h(&truth) + Vector2::new(0.02 * rng.normal(), 0.05 * rng.normal());
        f.predict(&model, &u, 0.02).unwrap();
        assert!(inside(f.x()) && inside(f.x_prior()));
        f.update(&model, &z).unwrap();
        assert!(inside(f.x()) && inside(f.x_post()));
        if f.x()[0].abs() == 0.5 || f.x()[2].abs() == 0.01 {
            clamped += 1;
        }
    }
    assert!(clamped > 0, "the bounds were never active");
    assert!(f.set_state_bounds(upper, lower).is_err());
    assert!(
        f.set_state_bounds(Vector3::repeat(f64::NAN), upper)
            .is_err()
    );
}

#[test]
fn clamping_does_not_modify_the_covariance() {
    // linear model: the covariance recursion does not depend on the mean, so a bounded and
    // an unbounded filter must have identical covariances while their means differ
    let model = Linear { damping: 0.05 };
    let mut free = linear_filter();
    let mut boxed = free;
    boxed
        .set_state_bounds(Vector4::repeat(-0.2), Vector4::repeat(0.2))
        .unwrap();
    assert!(boxed.x().iter().all(|v| v.abs() <= 0.2));
    for k in 0..50 {
        let u = Vector2::new(1.0, -1.0);
        let z = Vector2::new(0.1 * k as f64, -0.1 * k as f64);
        free.predict(&model, &u, 0.05).unwrap();
        boxed.predict(&model, &u, 0.05).unwrap();
        free.update(&model, &z).unwrap();
        boxed.update(&model, &z).unwrap();
        let d = (free.p() - boxed.p()).abs().max();
        assert!(d <= 1e-12 * free.p().abs().max(), "{d:e}");
    }
    assert!((free.x() - boxed.x()).abs().max() > 0.1);
    assert!(boxed.x().iter().all(|v| v.abs() <= 0.2));
}
