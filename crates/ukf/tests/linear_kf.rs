//! On a linear model the UKF (filterpy 2.0.0 redraw mode) is exactly the Kalman filter.

mod common;

use common::{Linear, Rng, assert_close, linear_q, linear_r};
use ukf::nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use ukf::{MerweParams, Ukf};

struct Kf {
    x: Vector4<f64>,
    p: Matrix4<f64>,
}

impl Kf {
    fn predict(&mut self, m: &Linear, u: &Vector2<f64>, dt: f64, q: &Matrix4<f64>) {
        let f = m.f_mat(dt);
        self.x = f * self.x + m.b_mat(dt) * u;
        self.p = f * self.p * f.transpose() + q;
    }
    fn update(&mut self, m: &Linear, z: &Vector2<f64>, r: &Matrix2<f64>) {
        let h = m.h_mat();
        let s = h * self.p * h.transpose() + r;
        let k = self.p * h.transpose() * s.try_inverse().unwrap();
        self.x += k * (z - h * self.x);
        self.p -= k * s * k.transpose();
    }
}

fn run(params: MerweParams, seed: u64) {
    let model = Linear { damping: 0.05 };
    let (q, r) = (linear_q(), linear_r());
    let x0 = Vector4::new(1.0, 0.5, -2.0, 0.0);
    let p0 = Matrix4::from_diagonal(&Vector4::new(4.0, 1.0, 4.0, 1.0));
    let mut ukf = Ukf::new(x0, p0, q, r, params).unwrap();
    let mut kf = Kf { x: x0, p: p0 };
    let mut rng = Rng::new(seed);
    let mut truth = Vector4::new(0.0, 1.0, 0.0, -1.0);
    let lr = r.cholesky().unwrap().l();
    let lq = q.cholesky().unwrap().l();
    for step in 0..1000 {
        let dt = rng.range(0.005, 0.05);
        let u = Vector2::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        let w = Vector4::new(rng.normal(), rng.normal(), rng.normal(), rng.normal());
        truth = model.f_mat(dt) * truth + model.b_mat(dt) * u + lq * w;
        let z = model.h_mat() * truth + lr * Vector2::new(rng.normal(), rng.normal());

        ukf.predict(&model, &u, dt).unwrap();
        kf.predict(&model, &u, dt, &q);
        assert_close(ukf.x(), &kf.x, 1e-9, &format!("x_prior step {step}"));
        assert_close(ukf.p(), &kf.p, 1e-9, &format!("P_prior step {step}"));
        assert_eq!(ukf.x_prior(), ukf.x());

        let rep = ukf.update(&model, &z).unwrap();
        kf.update(&model, &z, &r);
        assert!(rep.accepted);
        assert_close(ukf.x(), &kf.x, 1e-9, &format!("x_post step {step}"));
        assert_close(ukf.p(), &kf.p, 1e-9, &format!("P_post step {step}"));
        assert_eq!(ukf.x_post(), ukf.x());
    }
}

#[test]
fn ukf_equals_linear_kalman_filter_over_1000_steps() {
    run(
        MerweParams {
            spread_alpha: 0.5,
            prior_beta: 2.0,
            secondary_kappa: 0.0,
        },
        1,
    );
}

#[test]
fn ukf_equals_kf_for_other_sigma_parameters() {
    run(
        MerweParams {
            spread_alpha: 1.0,
            prior_beta: 2.0,
            secondary_kappa: -1.0,
        },
        2,
    );
    run(
        MerweParams {
            spread_alpha: 0.1,
            prior_beta: 2.0,
            secondary_kappa: 0.0,
        },
        3,
    );
}

/// `max |a - b| <= tol max(max |b|, floor)` (relative to the matrix's scale, or to `floor`
/// when that is larger).
#[track_caller]
fn assert_rel<const R: usize, const C: usize>(
    a: &ukf::nalgebra::SMatrix<f64, R, C>,
    b: &ukf::nalgebra::SMatrix<f64, R, C>,
    tol: f64,
    floor: f64,
    what: &str,
) {
    let scale = b.abs().max().max(floor);
    let diff = (a - b).abs().max();
    assert!(
        diff <= tol * scale,
        "{what}: diff {diff:e}, scale {scale:e}"
    );
}

/// `update_linear` against `update` on the same filter state, step by step (each step
/// continues from `update`'s result), with bounds, a NIS gate and outliers, and stale
/// points (a second update without predict).
fn linear_update_matches(params: MerweParams, seed: u64) {
    let model = Linear { damping: 0.05 };
    let (q, r) = (linear_q(), linear_r());
    let h = model.h_mat();
    let x0 = Vector4::new(1.0, 0.5, -2.0, 0.0);
    let p0 = Matrix4::from_diagonal(&Vector4::new(4.0, 1.0, 4.0, 1.0));
    let mut ukf = Ukf::new(x0, p0, q, r, params).unwrap();
    ukf.set_nis_gate(Some(13.8)).unwrap();
    let inf = f64::INFINITY;
    ukf.set_state_bounds(
        Vector4::new(-inf, -inf, -inf, -inf),
        Vector4::new(inf, 0.5, inf, inf),
    )
    .unwrap();
    let mut rng = Rng::new(seed);
    let mut truth = Vector4::new(0.0, 1.0, 0.0, -1.0);
    let lr = r.cholesky().unwrap().l();
    let lq = q.cholesky().unwrap().l();
    let (mut rejected, mut clamped) = (0, 0);
    for step in 0..1000 {
        let dt = rng.range(0.005, 0.05);
        let u = Vector2::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        let w = Vector4::new(rng.normal(), rng.normal(), rng.normal(), rng.normal());
        truth = model.f_mat(dt) * truth + model.b_mat(dt) * u + lq * w;
        let mut z = h * truth + lr * Vector2::new(rng.normal(), rng.normal());
        if step % 37 == 36 {
            z += Vector2::new(5.0, -5.0);
        }
        ukf.predict(&model, &u, dt).unwrap();
        // twice: the second update of a step draws stale points from the posterior
        for pass in 0..2 {
            let mut lin = ukf;
            let a = ukf.update(&model, &z).unwrap();
            let b = lin.update_linear(&h, &z).unwrap();
            let what = format!("step {step} pass {pass}");
            assert_eq!(a.accepted, b.accepted, "{what}");
            assert_eq!(a.recovery, b.recovery, "{what}");
            assert!((a.nis - b.nis).abs() <= 1e-12 * a.nis.max(1.0), "{what}");
            // `update`'s z_pred = sum Wm_i H chi_i is rounded relative to |z|, and the
            // innovation is a small difference of such numbers
            assert_rel(&b.innovation, &a.innovation, 1e-12, z.abs().max(), &what);
            assert_rel(&b.innovation_cov, &a.innovation_cov, 1e-12, 0.0, &what);
            assert_eq!(lin.innovation(), &b.innovation);
            assert_eq!(lin.innovation_cov(), &b.innovation_cov);
            assert_eq!(lin.nis(), Some(b.nis));
            assert_rel(lin.x(), ukf.x(), 1e-12, 0.0, &what);
            assert_rel(lin.p(), ukf.p(), 1e-12, 0.0, &what);
            assert_rel(lin.x_post(), ukf.x_post(), 1e-12, 0.0, &what);
            assert_rel(lin.p_post(), ukf.p_post(), 1e-12, 0.0, &what);
            assert_eq!(lin.x_prior(), ukf.x_prior());
            if a.accepted {
                assert_rel(lin.kalman_gain(), ukf.kalman_gain(), 1e-12, 0.0, &what);
            } else {
                rejected += 1;
                assert_eq!(lin.x(), ukf.x());
                assert_eq!(lin.p(), ukf.p());
            }
            clamped += usize::from(ukf.x()[1] == 0.5);
        }
    }
    assert!(rejected > 10, "the gate was exercised ({rejected})");
    assert!(clamped > 0, "the bound was exercised");
}

#[test]
fn update_linear_matches_update_in_redraw_mode() {
    linear_update_matches(
        MerweParams {
            spread_alpha: 0.5,
            prior_beta: 2.0,
            secondary_kappa: 0.0,
        },
        4,
    );
    linear_update_matches(
        MerweParams {
            spread_alpha: 1.0,
            prior_beta: 2.0,
            secondary_kappa: -1.0,
        },
        5,
    );
}

#[test]
fn update_linear_on_propagated_points_is_update() {
    let model = Linear { damping: 0.05 };
    let h = model.h_mat();
    let x0 = Vector4::new(1.0, 0.5, -2.0, 0.0);
    let p0 = Matrix4::from_diagonal(&Vector4::new(4.0, 1.0, 4.0, 1.0));
    let mut ukf = Ukf::new(x0, p0, linear_q(), linear_r(), MerweParams::DEFAULT).unwrap();
    ukf.set_update_sigmas(ukf::UpdateSigmas::ReusePropagated);
    let mut rng = Rng::new(6);
    for _ in 0..200 {
        let u = Vector2::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        ukf.predict(&model, &u, 0.02).unwrap();
        let z = h * ukf.x() + Vector2::new(rng.normal(), rng.normal()) * 0.2;
        let mut lin = ukf;
        let a = ukf.update(&model, &z).unwrap();
        let b = lin.update_linear(&h, &z).unwrap();
        assert_eq!(a, b);
        assert_eq!(lin, ukf);
    }
}

#[test]
fn update_linear_errors_leave_the_filter_unchanged() {
    let model = Linear { damping: 0.05 };
    let h = model.h_mat();
    let x0 = Vector4::new(1.0, 0.5, -2.0, 0.0);
    let p0 = Matrix4::from_diagonal(&Vector4::new(4.0, 1.0, 4.0, 1.0));
    let mut ukf = Ukf::new(x0, p0, linear_q(), linear_r(), MerweParams::DEFAULT).unwrap();
    ukf.predict(&model, &Vector2::zeros(), 0.02).unwrap();
    let before = ukf;
    let z = Vector2::new(1.0, -2.0);
    assert_eq!(
        ukf.update_linear(&h, &Vector2::new(f64::NAN, 0.0)),
        Err(ukf::UkfError::NonFinite {
            stage: ukf::Stage::Measurement
        })
    );
    let mut bad_h = h;
    bad_h[(0, 1)] = f64::INFINITY;
    assert_eq!(
        ukf.update_linear(&bad_h, &z),
        Err(ukf::UkfError::NonFinite {
            stage: ukf::Stage::MeasurementModel
        })
    );
    assert_eq!(ukf, before);
    // a stale, broken covariance fails as in `update`
    ukf.set_covariance_unchecked(-Matrix4::identity());
    let broken = ukf;
    let a = ukf.update(&model, &z);
    let b = ukf.update_linear(&h, &z);
    assert_eq!(a, b);
    assert!(a.is_err());
    assert_eq!(ukf, broken);
}

#[test]
fn update_linear_repairs_a_stale_covariance_like_update() {
    let model = Linear { damping: 0.05 };
    let h = model.h_mat();
    let x0 = Vector4::new(1.0, 0.5, -2.0, 0.0);
    let p0 = Matrix4::from_diagonal(&Vector4::new(4.0, 1.0, 4.0, 1.0));
    let mut ukf = Ukf::new(x0, p0, linear_q(), linear_r(), MerweParams::DEFAULT).unwrap();
    ukf.set_recovery_policy(ukf::RecoveryPolicy::SymmetrizeAndJitter { jitter: 1e-9 })
        .unwrap();
    // the upper triangle is indefinite (3^2 > 4 * 1): the Cholesky of the stale points
    // fails; (P + P^T) / 2 has 0.25 there and is positive definite
    let mut p = p0;
    p[(0, 1)] = 3.0;
    p[(1, 0)] = -2.5;
    ukf.set_covariance_unchecked(p);
    let z = Vector2::new(1.2, -1.9);
    let mut lin = ukf;
    let a = ukf.update(&model, &z).unwrap();
    let b = lin.update_linear(&h, &z).unwrap();
    assert_eq!(a.recovery, ukf::Recovery::Symmetrized);
    assert_eq!(b.recovery, a.recovery);
    assert_eq!(a.accepted, b.accepted);
    assert_rel(&b.innovation, &a.innovation, 1e-12, 1.0, "innovation");
    assert_rel(
        &b.innovation_cov,
        &a.innovation_cov,
        1e-12,
        1.0,
        "innovation covariance",
    );
    assert_rel(lin.x(), ukf.x(), 1e-12, 1.0, "posterior state");
    assert_rel(lin.p(), ukf.p(), 1e-12, 1.0, "posterior covariance");
}

/// `UpdateSigmas::Deferred` computes what `Redraw` does, bit for bit, on a covariance that
/// needs no repair: with `update_linear`, with `update`, after two predicts in a row and
/// after a gated-out measurement.
#[test]
fn deferred_mode_is_redraw_bit_for_bit() {
    let model = Linear { damping: 0.05 };
    let h = model.h_mat();
    let x0 = Vector4::new(1.0, 0.5, -2.0, 0.0);
    let p0 = Matrix4::from_diagonal(&Vector4::new(4.0, 1.0, 4.0, 1.0));
    let mut redraw = Ukf::new(x0, p0, linear_q(), linear_r(), MerweParams::DEFAULT).unwrap();
    redraw.set_nis_gate(Some(13.8)).unwrap();
    let mut deferred = redraw;
    deferred.set_update_sigmas(ukf::UpdateSigmas::Deferred);
    let mut rng = Rng::new(7);
    let mut rejected = 0;
    for step in 0..600 {
        let u = Vector2::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        for _ in 0..(1 + usize::from(step % 11 == 3)) {
            let a = redraw.predict(&model, &u, 0.02).unwrap();
            let b = deferred.predict(&model, &u, 0.02).unwrap();
            assert_eq!(a, b, "step {step}");
            assert_eq!(redraw.x(), deferred.x(), "step {step}");
            assert_eq!(redraw.p(), deferred.p(), "step {step}");
        }
        let mut z = h * redraw.x() + Vector2::new(rng.normal(), rng.normal()) * 0.2;
        if step % 29 == 28 {
            z += Vector2::new(8.0, -8.0);
        }
        let (a, b) = if step % 2 == 0 {
            (
                redraw.update_linear(&h, &z).unwrap(),
                deferred.update_linear(&h, &z).unwrap(),
            )
        } else {
            (
                redraw.update(&model, &z).unwrap(),
                deferred.update(&model, &z).unwrap(),
            )
        };
        assert_eq!(a, b, "step {step}");
        rejected += usize::from(!a.accepted);
        assert_eq!(redraw.x(), deferred.x(), "step {step}");
        assert_eq!(redraw.p(), deferred.p(), "step {step}");
        assert_eq!(redraw.x_post(), deferred.x_post(), "step {step}");
        assert_eq!(redraw.p_post(), deferred.p_post(), "step {step}");
        assert_eq!(redraw.kalman_gain(), deferred.kalman_gain(), "step {step}");
    }
    assert!(rejected > 5, "the gate was exercised ({rejected})");
}
