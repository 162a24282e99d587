//! The count-rate check (issue 13), one per encoder: a wheel's speed changes no faster than
//! the torques on it allow, so its encoder's count rate cannot step. An encoder whose scale
//! changes mid-stop (a resolution read as another, a slipping code wheel) makes the count
//! rate step at once; the slip estimate then reads a slip the wheel does not have, and a
//! halved road speed reaches the cut-off at twice the true speed.
//!
//! The check compares the medians of the count increments over the newest and the previous
//! [`WINDOW`] ticks. Medians, so that a single jump of the count (a bias, `encoder-bias`,
//! which the estimator's encoder gate answers) is not a step of the rate. They may differ
//! by the wheel's largest speed change over [`WINDOW`] ticks plus 2 counts (each median is
//! within one count of the true rate). The largest acceleration of the wheel is
//! [`ACCEL_MARGIN`] times the rig model's: the brake's capacity plus the tire's torque at
//! the friction [`MU_PEAK_MAX`] for the upper wheel (Eq. 5), the tire's torque and the
//! bearing for the road wheel (Eq. 6). Ticks after lost samples restart the windows.

use rig_model::{BrakeActuator, RigMechanics};

/// Ticks per window.
pub(super) const WINDOW: usize = 8;
/// The largest tire friction coefficient any road of the spec gives (the LuGre steady-state
/// peak is about 1.2 on the grippiest, alpha 0.11).
pub(super) const MU_PEAK_MAX: f64 = 1.5;
/// The rig's inertias, lever and brake within the spec (+-10 to +-15%), and the normal
/// force above its static value: the model's largest acceleration times this.
pub(super) const ACCEL_MARGIN: f64 = 1.5;
/// What the medians of two windows may differ by from quantization alone (counts per tick).
const QUANTIZATION_COUNTS: f64 = 2.0;

/// Which wheel an encoder measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Wheel {
    /// The braked car wheel (Eq. 5).
    Upper,
    /// The road wheel (Eq. 6).
    Lower,
}

/// The largest angular acceleration of `wheel` (rad/s^2) at the normal force `normal_force_n`,
/// within [`ACCEL_MARGIN`].
pub(super) fn accel_bound_rad_s2(
    wheel: Wheel,
    rig: &RigMechanics,
    actuator: &BrakeActuator,
    normal_force_n: f64,
) -> f64 {
    let torque_nm = match wheel {
        Wheel::Upper => {
            actuator.max_torque_nm()
                + normal_force_n * rig.upper_radius_m * MU_PEAK_MAX
                + rig.upper_static_nm
        }
        Wheel::Lower => normal_force_n * rig.lower_radius_m * MU_PEAK_MAX + rig.lower_static_nm,
    };
    let inertia = match wheel {
        Wheel::Upper => rig.upper_inertia_kg_m2,
        Wheel::Lower => rig.lower_inertia_kg_m2,
    };
    ACCEL_MARGIN * torque_nm / inertia
}

/// The count-rate check of one encoder (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct CountRateCheck {
    /// The last `2 WINDOW` increments, oldest first from `next`.
    increments: [i64; 2 * WINDOW],
    len: usize,
    next: usize,
    last_count: Option<i64>,
    /// The median increment of the newest window (0 until both windows are full).
    rate: f64,
    tripped: bool,
}

impl CountRateCheck {
    /// Brake onset: the verdict restarts (the increments are kept).
    pub(super) fn reset(&mut self) {
        self.tripped = false;
    }

    /// The median count increment of the newest window (counts per tick; 0 until full).
    pub(super) fn rate_counts_per_tick(&self) -> f64 {
        self.rate
    }

    /// One accepted tick `elapsed` periods after the last with the encoder's count;
    /// `accel_counts_per_tick2`: the wheel's largest acceleration (counts per tick^2);
    /// `judge`: a brake request is active. Returns whether the check has tripped since the
    /// last reset.
    pub(super) fn update(
        &mut self,
        count: i64,
        elapsed: u32,
        accel_counts_per_tick2: f64,
        judge: bool,
    ) -> bool {
        let last = self.last_count.replace(count);
        let Some(last) = last else {
            return self.tripped;
        };
        if elapsed != 1 {
            self.len = 0;
            self.rate = 0.0;
            return self.tripped;
        }
        self.increments[self.next] = count.wrapping_sub(last);
        self.next = (self.next + 1) % (2 * WINDOW);
        self.len = (self.len + 1).min(2 * WINDOW);
        if self.len < 2 * WINDOW {
            return self.tripped;
        }
        self.rate = median(&self.window(WINDOW));
        if !judge || !accel_counts_per_tick2.is_finite() {
            return self.tripped;
        }
        let step = self.rate - median(&self.window(0));
        let allowed = accel_counts_per_tick2 * WINDOW as f64 + QUANTIZATION_COUNTS;
        if step.abs() > allowed {
            self.tripped = true;
        }
        self.tripped
    }

    /// The window starting `offset` increments after the oldest.
    fn window(&self, offset: usize) -> [i64; WINDOW] {
        core::array::from_fn(|k| self.increments[(self.next + offset + k) % (2 * WINDOW)])
    }
}

/// The median of a window (the mean of the two middle values).
fn median(window: &[i64; WINDOW]) -> f64 {
    let mut v = *window;
    v.sort_unstable();
    0.5 * (v[WINDOW / 2 - 1] as f64 + v[WINDOW / 2] as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds counts with the increments `inc(k)`; returns the first tick that tripped.
    fn first_trip(ticks: i64, inc: impl Fn(i64) -> i64, accel: f64) -> Option<i64> {
        let mut c = CountRateCheck::default();
        let mut count = 0;
        for k in 0..ticks {
            count += inc(k);
            if c.update(count, 1, accel, true) {
                return Some(k);
            }
        }
        None
    }

    #[test]
    fn a_step_of_the_rate_trips_and_a_count_jump_or_a_deceleration_does_not() {
        // 20 counts per tick halving at tick 40: tripped once the newest median moved
        let halved = first_trip(100, |k| if k < 40 { 20 } else { 10 }, 0.5);
        assert_eq!(halved, Some(44));
        // a jump of the count by -200 at tick 40 (a bias): the medians do not move
        assert_eq!(
            first_trip(100, |k| if k == 40 { -180 } else { 20 }, 0.5),
            None
        );
        // decelerating at the bound: 0.5 counts per tick^2, alternating rounding
        assert_eq!(first_trip(100, |k| 60 - k / 2, 0.5), None);
        // the same halving is within a bound 4 times larger
        assert_eq!(first_trip(100, |k| if k < 40 { 20 } else { 10 }, 2.0), None);
    }

    #[test]
    fn lost_samples_restart_the_windows() {
        let mut c = CountRateCheck::default();
        for k in 0..20 {
            assert!(!c.update(20 * k, 1, 0.5, true));
        }
        // 5 samples lost: the step of 100 counts is not one increment
        assert!(!c.update(20 * 24, 5, 0.5, true));
        assert_eq!(c.rate_counts_per_tick(), 0.0);
        for k in 25..60 {
            assert!(!c.update(20 * k, 1, 0.5, true));
        }
        assert_eq!(c.rate_counts_per_tick(), 20.0);
    }

    #[test]
    fn the_bounds_are_the_rigs_torques_over_its_inertias() {
        let rig = RigMechanics::INTECO;
        let act = crate::road_estimator::EstimatorParams::DEFAULT.actuator;
        let upper = accel_bound_rad_s2(Wheel::Upper, &rig, &act, 80.0);
        let lower = accel_bound_rad_s2(Wheel::Lower, &rig, &act, 80.0);
        // the brake alone decelerates the upper wheel at about 1200 rad/s^2
        assert!(upper > 1.5 * act.max_torque_nm() / rig.upper_inertia_kg_m2);
        assert!(lower < upper && lower > 300.0, "{lower}");
    }
}
