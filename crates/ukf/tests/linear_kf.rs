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
