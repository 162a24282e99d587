//! The descriptor LPV form of the slip dynamics with the brake actuator (Eq. 18-20, with the
//! redundant descriptor form and LFT of ERRATA 7).
//!
//! States `x~ = [x1, x2, x_tau, x3, x4]`:
//! `x1 = integral of (lambda - lambda*)` (s), `x2 = lambda - lambda*`, `x_tau` = brake torque
//! deviation (N m, the actuator state), `x3` = slip rate (1/s, algebraic), `x4 = g* x_tau`
//! (the LFT output, algebraic). Input `u` = commanded torque deviation (N m).
//!
//! ```text
//!   x1' = x2
//!   x2' = x3
//!   x_tau' = -c31 x_tau + c31 u                      (the 49 ms brake lag)
//!   0   = C1 theta2 x2 - theta3 x3 + g*(theta2) x4     (Eq. 20 row 2: omega2 g* lambda' = C1 S x2 + g*^2 tau)
//!   0   = g*(theta2) x_tau - x4                        (LFT: x4 = g* x_tau)
//! ```
//!
//! with `g*(theta2) = C3 theta2 + C4` and `theta3 = omega2 g*`. `E~ = diag(1, 1, 1, 0, 0)` is
//! constant, `A~` is affine in (theta2, theta3), `B~` is constant. Solving the algebraic rows
//! gives back `x2' = a x2 + b x_tau` with `a = C1 S / (omega2 g*)`, `b = g* / omega2` (Eq. 17).
//!
//! The solver works in scaled coordinates `x~ = T x^`, rows scaled by `Rs` (physical rows
//! `1/t_i` so that `E^ = E~`), input scaled by `s_u`, so that the LMI entries are of order 1
//! (TOOLCHAIN: the unscaled LMI spans 1e-1 to 1e4).

use nalgebra::{DMatrix, Matrix3, RowVector3, Vector3};

use crate::model::DesignModel;

/// Number of descriptor states.
pub const N_DESC: usize = 5;
/// Number of physical (dynamic) states: integral of slip error, slip error, brake torque.
pub const N_PHYS: usize = 3;
/// Number of algebraic states.
pub const N_ALG: usize = 2;

/// State scales `t` (typical magnitudes): integral (s), slip, torque (N m), slip rate (1/s),
/// LFT output.
pub const STATE_SCALE: [f64; N_DESC] = [0.005, 0.05, 1.0, 1.0, 100.0];
/// Scales of the two algebraic rows (divide by these).
pub const ALGEBRAIC_ROW_SCALE: [f64; N_ALG] = [1.0e4, 100.0];
/// Input scale (N m).
pub const INPUT_SCALE: f64 = 1.0;

/// The descriptor matrices at one parameter point, scaled.
#[derive(Debug, Clone)]
pub struct Descriptor {
    /// `A^ = Rs A~ T`.
    pub a: DMatrix<f64>,
    /// `B^ = Rs B~ s_u`.
    pub b: DMatrix<f64>,
}

impl Descriptor {
    /// Unscaled `A~`, `B~` at (theta2, theta3).
    pub fn unscaled(model: &DesignModel, theta2: f64, theta3: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let c = &model.constants;
        let g = c.input_gain(theta2);
        let c31 = model.actuator_rate_per_s;
        let mut a = DMatrix::zeros(N_DESC, N_DESC);
        a[(0, 1)] = 1.0;
        a[(1, 3)] = 1.0;
        a[(2, 2)] = -c31;
        a[(3, 1)] = c.c1 * theta2;
        a[(3, 3)] = -theta3;
        a[(3, 4)] = g;
        a[(4, 2)] = g;
        a[(4, 4)] = -1.0;
        let mut b = DMatrix::zeros(N_DESC, 1);
        b[(2, 0)] = c31;
        (a, b)
    }

    /// Scaled matrices at (theta2, theta3).
    pub fn scaled(model: &DesignModel, theta2: f64, theta3: f64) -> Self {
        let (a, b) = Self::unscaled(model, theta2, theta3);
        let rs = row_scale();
        let t = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&STATE_SCALE));
        Self {
            a: &rs * a * t,
            b: &rs * b * INPUT_SCALE,
        }
    }
}

/// `Rs` as a matrix.
pub fn row_scale() -> DMatrix<f64> {
    let mut d = [0.0; N_DESC];
    for i in 0..N_PHYS {
        d[i] = 1.0 / STATE_SCALE[i];
    }
    for k in 0..N_ALG {
        d[N_PHYS + k] = 1.0 / ALGEBRAIC_ROW_SCALE[k];
    }
    DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&d))
}

/// Physical-state scale `T_p = diag(t1, t2, t_tau)`.
pub fn physical_scale() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(
        STATE_SCALE[0],
        STATE_SCALE[1],
        STATE_SCALE[2],
    ))
}

/// The frozen physical model `x' = A x + B u` on `[x1, x2, x_tau]` at (omega2, S), with an
/// optional extra slope `d_extra` added to `d x2'/d x2` (the full linearization of ERRATA 11).
pub fn physical_model(
    model: &DesignModel,
    omega2: f64,
    s: f64,
    d_extra: f64,
) -> (Matrix3<f64>, Vector3<f64>) {
    let c = &model.constants;
    let g = c.input_gain(s);
    let c31 = model.actuator_rate_per_s;
    let a = Matrix3::new(
        0.0,
        1.0,
        0.0,
        0.0,
        c.c1 * s / (omega2 * g) + d_extra,
        g / omega2,
        0.0,
        0.0,
        -c31,
    );
    (a, Vector3::new(0.0, 0.0, c31))
}

/// Gain `K` (1x3, N m per unit state) from physical decision matrices: `u = K x`.
pub fn gain(x11: &Matrix3<f64>, y1: &RowVector3<f64>) -> Option<RowVector3<f64>> {
    // K = Y1 X11^-1  <=>  X11^T K^T = Y1^T (X11 symmetric)
    x11.cholesky()
        .map(|ch| ch.solve(&y1.transpose()).transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DesignConfig;

    #[test]
    fn eliminating_the_algebraic_rows_gives_eq17() {
        let m = DesignConfig::default().model().unwrap();
        let (omega2, s) = (80.0, 1.2);
        let g = m.constants.input_gain(s);
        let (a, _) = Descriptor::unscaled(&m, s, omega2 * g);
        // x2 = 1, x_tau = 0.5: solve the two algebraic rows for x3, x4
        let (x2, xt) = (1.0, 0.5);
        let x4 = g * xt;
        let x3 = (a[(3, 1)] * x2 + a[(3, 4)] * x4) / -a[(3, 3)];
        let (ap, _) = physical_model(&m, omega2, s, 0.0);
        let expect = ap[(1, 1)] * x2 + ap[(1, 2)] * xt;
        assert!((x3 - expect).abs() < 1e-12 * expect.abs().max(1.0));
    }
}
