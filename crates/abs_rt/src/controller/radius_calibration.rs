//! Rolling-radius calibration: the ratio of the wheels' rolling radii measured while they
//! roll free, before braking.
//!
//! Why: the slip of Eq. (7), `lambda = (r2 omega2 - r1 omega1) / (r2 omega2)`, depends on
//! the ratio `r1 / r2`. A ratio off by `b` (a worn or replaced wheel, a radius measured
//! +-1 mm off) biases the slip by about `(1 - lambda) b`: at `b = 5%` the controller that
//! holds its estimate at 0.2 holds the true slip near 0.16, whatever its law. Production
//! ABS calibrates the rolling radii the same way, from the wheel speeds while nothing
//! brakes.
//!
//! How: while there is no brake request the counts of both encoders are accumulated over a
//! window that starts [`SETTLE_TICKS`] after the last brake application ended (a wheel let
//! go of the brake spins up for some tens of milliseconds). At the next brake onset, if the
//! window is long enough ([`MIN_WINDOW_TICKS`], [`MIN_LOWER_COUNTS`]), the upper radius the
//! estimator's model uses becomes
//!
//! `r1 = (1 - lambda0) r2 dc2 / dc1`,
//!
//! with `dc1`, `dc2` the count increments (same resolution on both wheels) and `lambda0` the
//! free-rolling slip of the model: the road wheel drives the upper one against its bearing
//! torque `d1 omega1 + M10` (Eq. 5), so `mu0 = (d1 omega1 + M10) / (Fn r1)` and, on the
//! linear part of the steady-state curve (slope `sigma0 L / 2 + sigma2 v` at zero slip,
//! `lugre::steady_state_mu`), `lambda0 = mu0 / slope` (about 5e-4 on the documented rig).
//! The lower radius stays the model's, so the road speed keeps its scale; only the ratio is
//! calibrated.
//!
//! Failure modes: a window shorter than the minimum (braking from the first tick, as every
//! built-in scenario does) leaves the radius as configured, bit for bit; a ratio outside
//! [`MAX_RATIO_ERROR`] of the model's (an encoder fault, not a radius) is refused and the
//! radius is left as it was. A calibration made before an earlier brake application stays
//! in use when the rolling in between is too short to measure again.

use crate::road_estimator::EstimatorParams;

/// Ticks of free rolling after a brake application before counts enter the window.
pub const SETTLE_TICKS: u32 = 50;
/// Ticks of window a calibration needs.
pub const MIN_WINDOW_TICKS: u32 = 100;
/// Lower-wheel counts a calibration needs: the count ratio is then known to 1e-3 or better
/// (one count of quantization on each end).
pub const MIN_LOWER_COUNTS: i64 = 2000;
/// Largest accepted relative difference between the measured and the model's radius ratio.
pub const MAX_RATIO_ERROR: f64 = 0.3;

/// The calibration's state: a window of count increments. Plain `Copy` data.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct RadiusCalibration {
    /// Idle ticks since the last brake request.
    idle_ticks: u32,
    /// Counts at the start of the window.
    start: Option<(i64, i64)>,
    /// Latest counts in the window, and the window's length in ticks.
    last: (i64, i64),
    window_ticks: u32,
}

impl RadiusCalibration {
    /// One tick's counts. `idle`: no brake request this tick. A brake request keeps the
    /// window for the onset's calibration and starts a new one at the next idle tick.
    pub(super) fn update(&mut self, idle: bool, upper_counts: i64, lower_counts: i64) {
        if !idle {
            self.idle_ticks = 0;
            return;
        }
        if self.idle_ticks == 0 {
            *self = Self::default();
        }
        self.idle_ticks = self.idle_ticks.saturating_add(1);
        if self.idle_ticks <= SETTLE_TICKS {
            return;
        }
        match self.start {
            None => self.start = Some((upper_counts, lower_counts)),
            Some(_) => self.window_ticks = self.window_ticks.saturating_add(1),
        }
        self.last = (upper_counts, lower_counts);
    }

    /// The calibrated upper radius (m) for the estimator's model `params`, if the window
    /// measured one: `Fn` is the estimator's normal force (N).
    pub(super) fn upper_radius_m(
        &self,
        params: &EstimatorParams,
        normal_force_n: f64,
    ) -> Option<f64> {
        let (u0, l0) = self.start?;
        let (du, dl) = (self.last.0 - u0, self.last.1 - l0);
        if self.window_ticks < MIN_WINDOW_TICKS || dl < MIN_LOWER_COUNTS || du <= 0 {
            return None;
        }
        let r = &params.rig;
        // count ratio omega1 / omega2 over the window (same resolution on both wheels)
        let ratio = du as f64 / dl as f64;
        let model_ratio = r.lower_radius_m / r.upper_radius_m;
        let error = (ratio / model_ratio - 1.0).abs();
        if error.is_nan() || error > MAX_RATIO_ERROR {
            return None;
        }
        let counts_per_rad = f64::from(params.encoder_counts_per_rev) / core::f64::consts::TAU;
        let elapsed_s = f64::from(self.window_ticks) * params.period_s;
        let omega1 = du as f64 / counts_per_rad / elapsed_s;
        let omega2 = dl as f64 / counts_per_rad / elapsed_s;
        let free_rolling_slip = free_rolling_slip(params, omega1, omega2, normal_force_n);
        let radius = (1.0 - free_rolling_slip) * r.lower_radius_m / ratio;
        (radius.is_finite() && radius > 0.0).then_some(radius)
    }
}

/// The model's slip while the road wheel drives the upper one against its bearing torque
/// (Eq. 5 at zero acceleration), on the linear part of the steady-state friction curve.
/// 0 when the normal force is not positive.
fn free_rolling_slip(p: &EstimatorParams, omega1: f64, omega2: f64, normal_force_n: f64) -> f64 {
    let r = &p.rig;
    if normal_force_n.is_nan() || normal_force_n <= 0.0 {
        return 0.0;
    }
    let bearing_nm = r.upper_bearing_nm(omega1);
    let mu0 = bearing_nm / (normal_force_n * r.upper_radius_m);
    let v = r.lower_radius_m * omega2;
    let slope = 0.5 * p.lugre.sigma0_per_m * p.lugre.patch_length_m + p.lugre.sigma2_s_per_m * v;
    let slip = mu0 / slope;
    if slip.is_finite() && (0.0..0.05).contains(&slip) {
        slip
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::ControllerParams;

    fn params() -> EstimatorParams {
        ControllerParams::DEFAULT.estimator
    }

    /// Counts of `ticks` ticks of rolling at `omega2` with the upper wheel at `ratio omega2`.
    fn roll(cal: &mut RadiusCalibration, ticks: u32, omega2: f64, ratio: f64) {
        let p = params();
        let per_rad = f64::from(p.encoder_counts_per_rev) / core::f64::consts::TAU;
        for k in 0..ticks {
            let t = f64::from(k) * p.period_s;
            cal.update(
                true,
                (ratio * omega2 * t * per_rad).floor() as i64,
                (omega2 * t * per_rad).floor() as i64,
            );
        }
    }

    #[test]
    fn a_free_rolling_window_measures_the_radius_ratio() {
        let p = params();
        // the plant's upper wheel 6% larger than the model's: it turns 6% slower
        let r1_true = 1.06 * p.rig.upper_radius_m;
        let ratio = p.rig.lower_radius_m / r1_true;
        let mut cal = RadiusCalibration::default();
        roll(&mut cal, 300, 140.0, ratio);
        let r1 = cal.upper_radius_m(&p, 0.0).unwrap();
        assert!((r1 / r1_true - 1.0).abs() < 1e-3, "{r1} vs {r1_true}");
    }

    #[test]
    fn the_free_rolling_slip_is_taken_out() {
        let p = params();
        // at the model's own radii the wheel turns lambda0 slower than rolling without slip
        let lambda0 = free_rolling_slip(&p, 140.0, 140.0, 58.0);
        assert!(lambda0 > 1e-4 && lambda0 < 2e-3, "{lambda0}");
        let ratio = (1.0 - lambda0) * p.rig.lower_radius_m / p.rig.upper_radius_m;
        let mut cal = RadiusCalibration::default();
        roll(&mut cal, 1000, 140.0, ratio);
        let r1 = cal.upper_radius_m(&p, 58.0).unwrap();
        assert!((r1 / p.rig.upper_radius_m - 1.0).abs() < 2e-4, "{r1}");
    }

    #[test]
    fn short_windows_braking_and_implausible_ratios_give_nothing() {
        let p = params();
        let mut cal = RadiusCalibration::default();
        roll(&mut cal, SETTLE_TICKS + MIN_WINDOW_TICKS, 140.0, 1.0);
        assert!(cal.upper_radius_m(&p, 58.0).is_none(), "one tick short");
        roll(&mut cal, 200, 140.0, 1.0);
        assert!(cal.upper_radius_m(&p, 58.0).is_some());
        cal.update(false, 0, 0);
        assert!(cal.upper_radius_m(&p, 58.0).is_some(), "kept for the onset");
        cal.update(true, 0, 0);
        assert!(
            cal.upper_radius_m(&p, 58.0).is_none(),
            "idle again: a new window"
        );
        let mut cal = RadiusCalibration::default();
        roll(&mut cal, 300, 140.0, 0.5);
        assert!(
            cal.upper_radius_m(&p, 58.0).is_none(),
            "upper wheel at half speed"
        );
        let mut cal = RadiusCalibration::default();
        roll(&mut cal, 300, 5.0, 1.0);
        assert!(cal.upper_radius_m(&p, 58.0).is_none(), "too few counts");
    }
}
