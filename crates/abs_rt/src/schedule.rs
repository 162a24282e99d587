//! Run-time gain schedule (no_std, no alloc): multi-affine vertex weights of the scheduling
//! point, interpolated decision matrices of the offline LMI ([`crate::gain_table`]), and the
//! gain from a 3x3 Cholesky solve, `K = Y1(theta) X11(theta)^-1`.
//!
//! Interpolating the decision matrices, not per-vertex gains, is what the LMI proof covers
//! (`crates/lmi_offline/README.md`): the Lyapunov matrix at the point is `X11(theta)` itself.
//!
//! The synthesis makes `X11` depend on theta1 only and `Y1` on theta1 and theta3, so most of
//! the 64 vertices carry equal matrices. [`X11_DIMS`] and [`Y1_DIMS`] record, at compile time
//! from the table itself, which parameters each block really depends on, and
//! [`scheduled_gain`] sums over the 2 and 4 vertices of those sub-boxes with the marginal
//! weights: the same multi-affine function as the 64-term sum of [`decision_at`], at a tenth
//! of the work. A table without that structure is handled the same way (its masks are wider).
//!
//! The gain acts on `[integral of (lambda - lambda*) (s), lambda - lambda*, brake torque
//! deviation tau - tau* (N m)]` and returns the commanded torque deviation `u` (N m):
//! `u = K x`.

use nalgebra::{Matrix3, RowVector3};
use rig_model::{Lever, SlipConstants};

use crate::gain_table;

/// Number of vertices of the parameter box.
pub const VERTICES: usize = 64;

/// The generated table's intervals are ordered and finite: `clamp` on the step path would
/// panic on an inverted or NaN interval, so a bad table fails the build instead.
const _: () = {
    let mut i = 0;
    while i < 6 {
        let [lo, hi] = gain_table::BOUNDS[i];
        assert!(lo.is_finite() && hi.is_finite() && lo <= hi);
        i += 1;
    }
    let [lo, hi] = gain_table::MU_BOUNDS;
    assert!(lo.is_finite() && hi.is_finite() && lo <= hi);
};

/// A scheduling point: theta1..theta6 of section 5.1 (theta3 = omega2 g*(S), ERRATA 7).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SchedulePoint {
    /// theta1..theta6.
    pub theta: [f64; 6],
}

/// The schedule's output at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduledGain {
    /// `K` (N m per unit state) on `[integral of slip error, slip error, torque deviation]`.
    pub gain: [f64; 3],
    /// Some parameter was outside the box and was clamped to it.
    pub clamped: bool,
    /// Which of theta1..theta6 were clamped (bit i = theta_(i+1)).
    pub clamped_mask: u8,
}

/// Why no gain could be computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScheduleError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// The interpolated `X11` is not positive definite, or the gain is not finite (cannot
    /// happen for a verified table).
    NotPositiveDefinite,
}

impl core::fmt::Display for ScheduleError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "a scheduling parameter is NaN or infinite",
            Self::NotPositiveDefinite => {
                "the interpolated X11 is not positive definite, or the gain is not finite"
            }
        })
    }
}

impl core::error::Error for ScheduleError {}

/// The design's lever (Eq. 8, 13), as the gain table records it.
pub const DESIGN_LEVER: Lever = Lever::from_sin_cos(
    gain_table::LEVER_LENGTH_M,
    gain_table::LEVER_SIN_COS[0],
    gain_table::LEVER_SIN_COS[1],
);

/// The design's constants of Eq. (17) at lambda* (the gain table's `C1, C3, C4`).
pub const DESIGN_SLIP_CONSTANTS: SlipConstants = SlipConstants {
    c1: gain_table::SLIP_CONSTANTS[0],
    c3: gain_table::SLIP_CONSTANTS[1],
    c4: gain_table::SLIP_CONSTANTS[2],
};

/// Eq. (13): `S(mu) = mu / (L (sin phi - mu cos phi))` with the design's lever; `None` where
/// the denominator is not positive or mu is not finite ([`Lever::s_of_mu`]).
pub fn s_of_mu(mu: f64) -> Option<f64> {
    DESIGN_LEVER.s_of_mu(mu)
}

/// Eq. (15) with the sign of ERRATA 5: the equilibrium brake torque (N m) that holds lambda*
/// at friction `S`, written with the design's constants of Eq. (17):
/// `tau* = -S Mg C3 / (C3 S + C4)` (`Mg` = `lever_torque_nm`, the paper's tau_b;
/// [`SlipConstants::equilibrium_torque_nm`]).
pub fn equilibrium_torque_nm(s: f64, lever_torque_nm: f64) -> f64 {
    DESIGN_SLIP_CONSTANTS.equilibrium_torque_nm(s, lever_torque_nm)
}

/// `K = Y1 X11^-1` (1x3) by a Cholesky solve; `None` if `X11` is not positive definite or
/// the gain is not finite.
pub fn gain_from_decision(x11: &Matrix3<f64>, y1: &RowVector3<f64>) -> Option<[f64; 3]> {
    let k = x11.cholesky()?.solve(&y1.transpose());
    let gain = [k[0], k[1], k[2]];
    gain.iter().all(|g| g.is_finite()).then_some(gain)
}

/// `g*(S) = C3 S + C4` (Eq. 12 at lambda*), the input gain of Eq. (17) times omega2, with
/// the design's constants ([`SlipConstants::input_gain`]).
pub fn input_gain(s: f64) -> f64 {
    DESIGN_SLIP_CONSTANTS.input_gain(s)
}

/// The scheduling point for a road-wheel speed (rad/s), a friction coefficient, and the rates
/// of omega2 (rad/s^2), S (1/s) and theta3. `None` if S(mu) is undefined.
pub fn schedule_point(
    omega2_rad_s: f64,
    mu: f64,
    omega2_rate: f64,
    s_rate: f64,
    theta3_rate: f64,
) -> Option<SchedulePoint> {
    let s = s_of_mu(mu)?;
    Some(SchedulePoint {
        theta: [
            omega2_rad_s,
            s,
            omega2_rad_s * input_gain(s),
            omega2_rate,
            s_rate,
            theta3_rate,
        ],
    })
}

/// Clamp a point into the box; returns the clamped point and the mask of clamped parameters.
pub fn clamp_to_box(point: &SchedulePoint) -> (SchedulePoint, u8) {
    let mut out = *point;
    let mut mask = 0u8;
    for (i, (v, [lo, hi])) in out.theta.iter_mut().zip(gain_table::BOUNDS).enumerate() {
        let c = v.clamp(lo, hi);
        if c != *v {
            mask |= 1 << i;
        }
        *v = c;
    }
    (out, mask)
}

/// The 64 multi-affine weights of a point inside the box: `w_p = prod_i (1 +- rho_i) / 2`,
/// with `rho_i` the normalized parameter and `+` where bit `i` of `p` is set. Non-negative,
/// summing to 1, exact for every multi-affine function of the parameters.
pub fn vertex_weights(point: &SchedulePoint) -> [f64; VERTICES] {
    let upper = upper_fractions(point);
    let mut w = [1.0; VERTICES];
    for (p, wp) in w.iter_mut().enumerate() {
        for (i, u) in upper.iter().enumerate() {
            *wp *= if (p >> i) & 1 == 1 { *u } else { 1.0 - u };
        }
    }
    w
}

/// Bit `i` set: some pair of vertices that differ only in theta_(i+1) carries different
/// entries of `table` (compared bit for bit).
const fn dependence_mask<const N: usize>(table: &[[f64; N]; VERTICES]) -> u8 {
    let mut mask = 0u8;
    let mut p = 0;
    while p < VERTICES {
        let mut i = 0;
        while i < 6 {
            let q = p ^ (1 << i);
            let mut k = 0;
            while k < N {
                if table[p][k].to_bits() != table[q][k].to_bits() {
                    mask |= 1 << i;
                }
                k += 1;
            }
            i += 1;
        }
        p += 1;
    }
    mask
}

/// The scheduling parameters `X11` of the gain table depends on (bit `i` = theta_(i+1)).
pub const X11_DIMS: u8 = dependence_mask(&gain_table::X11);
/// The scheduling parameters `Y1` of the gain table depends on (bit `i` = theta_(i+1)).
pub const Y1_DIMS: u8 = dependence_mask(&gain_table::Y1);

/// Fraction of each parameter towards the upper end of its interval, `0..=1` (0.5 for a
/// degenerate interval).
fn upper_fractions(point: &SchedulePoint) -> [f64; 6] {
    let mut upper = [0.0; 6];
    for (u, (v, [lo, hi])) in upper
        .iter_mut()
        .zip(point.theta.iter().zip(gain_table::BOUNDS))
    {
        *u = if hi > lo {
            ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.5
        };
    }
    upper
}

/// Multi-affine interpolation of `table` over the vertices of the sub-box spanned by `dims`
/// (the other parameters at their lower ends, where the table does not depend on them).
fn interpolate_sub_box<const N: usize>(
    table: &[[f64; N]; VERTICES],
    dims: u8,
    upper: &[f64; 6],
) -> [f64; N] {
    let mut acc = [0.0; N];
    // the subsets q of dims, in increasing order: 0, ..., dims
    let mut q = 0u8;
    loop {
        let mut w = 1.0;
        for (i, u) in upper.iter().enumerate() {
            if (dims >> i) & 1 == 1 {
                w *= if (q >> i) & 1 == 1 { *u } else { 1.0 - u };
            }
        }
        for (a, v) in acc.iter_mut().zip(&table[usize::from(q)]) {
            *a += w * v;
        }
        if q == dims {
            return acc;
        }
        q = q.wrapping_sub(dims) & dims;
    }
}

/// `(X11, Y1)` at a point inside the box through the sub-boxes of [`X11_DIMS`] and
/// [`Y1_DIMS`]; equal to [`decision_at`] of [`vertex_weights`] up to rounding.
pub fn decision_at_point(point: &SchedulePoint) -> (Matrix3<f64>, RowVector3<f64>) {
    let upper = upper_fractions(point);
    let x = interpolate_sub_box(&gain_table::X11, X11_DIMS, &upper);
    let y = interpolate_sub_box(&gain_table::Y1, Y1_DIMS, &upper);
    (Matrix3::from_row_slice(&x), RowVector3::from_row_slice(&y))
}

/// Interpolated physical decision matrices `(X11, Y1)` at a point inside the box.
pub fn decision_at(weights: &[f64; VERTICES]) -> (Matrix3<f64>, RowVector3<f64>) {
    let mut x = [0.0; 9];
    let mut y = [0.0; 3];
    for (p, w) in weights.iter().enumerate() {
        if *w == 0.0 {
            continue;
        }
        for (acc, v) in x.iter_mut().zip(gain_table::X11[p]) {
            *acc += w * v;
        }
        for (acc, v) in y.iter_mut().zip(gain_table::Y1[p]) {
            *acc += w * v;
        }
    }
    (Matrix3::from_row_slice(&x), RowVector3::from_row_slice(&y))
}

/// The scheduled gain at `point` (clamped into the box first, with a flag).
pub fn scheduled_gain(point: &SchedulePoint) -> Result<ScheduledGain, ScheduleError> {
    if point.theta.iter().any(|v| !v.is_finite()) {
        return Err(ScheduleError::NonFinite);
    }
    let (inside, mask) = clamp_to_box(point);
    let (x11, y1) = decision_at_point(&inside);
    let gain = gain_from_decision(&x11, &y1).ok_or(ScheduleError::NotPositiveDefinite)?;
    Ok(ScheduledGain {
        gain,
        clamped: mask != 0,
        clamped_mask: mask,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_a_partition_of_unity_and_exact_at_vertices() {
        let p = schedule_point(80.0, 0.3, -100.0, 0.0, 0.0).unwrap();
        let w = vertex_weights(&p);
        let sum: f64 = w.iter().sum();
        assert!((sum - 1.0).abs() < 1e-12);
        assert!(w.iter().all(|x| *x >= 0.0));
        for v in [0usize, 5, 63] {
            let theta = core::array::from_fn(|i| gain_table::BOUNDS[i][(v >> i) & 1]);
            let w = vertex_weights(&SchedulePoint { theta });
            assert_eq!(w[v], 1.0);
            let (x, _) = decision_at(&w);
            assert_eq!(x.as_slice()[0], gain_table::X11[v][0]);
        }
    }

    #[test]
    fn interpolation_reproduces_the_multi_affine_decision() {
        // X11 is affine in theta1: its value at the midpoint is the mean of the two ends
        let b = gain_table::BOUNDS;
        let mid = SchedulePoint {
            theta: core::array::from_fn(|i| 0.5 * (b[i][0] + b[i][1])),
        };
        let (x, _) = decision_at(&vertex_weights(&mid));
        let lo = gain_table::X11[0];
        let hi = gain_table::X11[1]; // only theta1 at its upper end
        for k in 0..9 {
            assert!((x.as_slice()[k] - x.transpose().as_slice()[k]).abs() < 1e-9 * lo[0].abs());
        }
        let x_lo = Matrix3::from_row_slice(&lo);
        let x_hi = Matrix3::from_row_slice(&hi);
        let expect = (x_lo + x_hi) * 0.5;
        assert!((x - expect).norm() < 1e-9 * expect.norm());
    }

    #[test]
    fn table_structure_is_that_of_the_synthesis() {
        // X11(theta1), Y1(theta1, theta3): lmi_offline's parametrization
        assert_eq!(X11_DIMS, 0b000_001);
        assert_eq!(Y1_DIMS, 0b000_101);
    }

    #[test]
    fn sub_box_interpolation_equals_the_64_vertex_sum() {
        let b = gain_table::BOUNDS;
        // a deterministic spread of points: every corner, faces and edges, the interior
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        // n < 64: the 64 corners; 64 <= n < 448: each parameter at a bound or inside, chosen
        // per parameter (faces and edges); then interior points
        for n in 0..600usize {
            let theta = core::array::from_fn(|i| {
                let f = if n < 64 {
                    ((n >> i) & 1) as f64
                } else if n < 448 {
                    match (n / 3usize.pow(i as u32)) % 3 {
                        0 => 0.0,
                        1 => 1.0,
                        _ => next(),
                    }
                } else {
                    next()
                };
                b[i][0] + f * (b[i][1] - b[i][0])
            });
            let point = SchedulePoint { theta };
            let (x_all, y_all) = decision_at(&vertex_weights(&point));
            let (x, y) = decision_at_point(&point);
            assert!((x - x_all).norm() <= 1e-14 * x_all.norm(), "{point:?}");
            assert!((y - y_all).norm() <= 1e-14 * y_all.norm(), "{point:?}");
            assert_eq!(x, x.transpose(), "X11 stays exactly symmetric");
        }
    }

    #[test]
    fn clamping_is_flagged_and_bad_points_are_errors() {
        let fast = schedule_point(300.0, 0.3, 0.0, 0.0, 0.0).unwrap();
        let g = scheduled_gain(&fast).unwrap();
        assert!(g.clamped && g.clamped_mask & 1 == 1);
        let inside = schedule_point(80.0, 0.3, -10.0, 0.0, 0.0).unwrap();
        let g = scheduled_gain(&inside).unwrap();
        assert!(!g.clamped);
        assert!(
            g.gain.iter().all(|k| k.is_finite() && *k < 0.0),
            "{:?}",
            g.gain
        );
        let nan = SchedulePoint {
            theta: [f64::NAN; 6],
        };
        assert_eq!(scheduled_gain(&nan), Err(ScheduleError::NonFinite));
        assert!(s_of_mu(5.0).is_none());
    }
}
