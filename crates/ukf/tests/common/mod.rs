//! Shared test models and a tiny seeded RNG (no extra dependencies).
#![allow(dead_code)]

use ukf::UkfModel;
use ukf::nalgebra::{Matrix2, Matrix2x4, Matrix4, Matrix4x2, SMatrix, Vector2, Vector3, Vector4};

/// xorshift64* with Box-Muller normals.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
    }
}

/// Linear 2-D constant-velocity model with light damping and an acceleration input.
/// x = [px, vx, py, vy], u = [ax, ay], z = [px + 0.1 py, py].
#[derive(Clone, Copy, Debug)]
pub struct Linear {
    pub damping: f64,
}

impl Linear {
    pub fn f_mat(&self, dt: f64) -> Matrix4<f64> {
        let d = 1.0 - self.damping * dt;
        Matrix4::new(
            1.0,
            dt,
            0.0,
            0.0, //
            0.0,
            d,
            0.0,
            0.02 * dt, //
            0.0,
            0.0,
            1.0,
            dt, //
            0.0,
            -0.02 * dt,
            0.0,
            d,
        )
    }
    pub fn b_mat(&self, dt: f64) -> Matrix4x2<f64> {
        Matrix4x2::new(0.5 * dt * dt, 0.0, dt, 0.0, 0.0, 0.5 * dt * dt, 0.0, dt)
    }
    pub fn h_mat(&self) -> Matrix2x4<f64> {
        Matrix2x4::new(1.0, 0.0, 0.1, 0.0, 0.0, 0.0, 1.0, 0.0)
    }
}

impl UkfModel<4, 2> for Linear {
    type Input = Vector2<f64>;
    fn f(&self, x: &Vector4<f64>, u: &Vector2<f64>, dt: f64) -> Vector4<f64> {
        self.f_mat(dt) * x + self.b_mat(dt) * u
    }
    fn h(&self, x: &Vector4<f64>) -> Vector2<f64> {
        self.h_mat() * x
    }
}

pub fn linear_q() -> Matrix4<f64> {
    let g = Matrix4::new(
        0.02, 0.0, 0.0, 0.0, //
        0.01, 0.2, 0.0, 0.0, //
        0.0, 0.0, 0.03, 0.0, //
        0.0, 0.02, 0.01, 0.15,
    );
    g * g.transpose()
}

pub fn linear_r() -> Matrix2<f64> {
    Matrix2::new(0.04, 0.005, 0.005, 0.09)
}

/// Damped pendulum with gyro bias, same as tests/golden/gen_filterpy_golden.py.
#[derive(Clone, Copy, Debug)]
pub struct Pendulum {
    pub g_over_l: f64,
    pub length: f64,
    pub damping: f64,
}

impl Pendulum {
    pub const GOLDEN: Self = Self {
        g_over_l: 9.81 / 0.5,
        length: 0.5,
        damping: 0.3,
    };
}

impl UkfModel<3, 2> for Pendulum {
    type Input = f64;
    fn f(&self, x: &Vector3<f64>, u: &f64, dt: f64) -> Vector3<f64> {
        Vector3::new(
            x[0] + x[1] * dt,
            x[1] + (-self.g_over_l * x[0].sin() - self.damping * x[1] + u) * dt,
            x[2],
        )
    }
    fn h(&self, x: &Vector3<f64>) -> Vector2<f64> {
        Vector2::new(self.length * x[0].sin(), x[1] + x[2])
    }
}

/// `|a - b| <= tol (1 + |b|)` elementwise; panics with context otherwise.
pub fn assert_close<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    tol: f64,
    what: &str,
) {
    for (i, (x, y)) in a.iter().zip(b.iter()).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "{what}: entry {i}: {x:e} vs {y:e} (diff {:e})",
            (x - y).abs()
        );
    }
}
