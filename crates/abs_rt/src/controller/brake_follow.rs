//! The brake-follow check (issue 13): after the brake-work check's window (0.3 s from
//! onset) that check no longer judges the brake, and an actuator that failed mid-stop went
//! unflagged. This one judges the brake torque the wheels' momentum shows
//! (`BrakeWorkCheck::last_delivered_nm`: Eq. 5 plus `r1/r2` times Eq. 6, the tire force
//! eliminated), averaged over [`JUDGE_TICKS`] judged ticks, against an envelope wide enough
//! for every rig of the spec:
//!
//! * the actuator models with the spec's slowest and fastest lag (`c31 / 2`, `2 c31`) bound
//!   the torque for any duty history; the least of them times `1 -` [`REL_TOL`] less the
//!   map's tolerance, the largest times `1 +` [`REL_TOL`] plus it. The map's tolerance is
//!   [`MAP_TOL`] of `gain u + offset` (the map's gain and offset within 10%; at the duty of a
//!   wet road that is 40% of the torque, why the brake-work check stops judging) plus
//!   [`NOISE_NM`]; [`REL_TOL`] covers the inertias and radii (within 10%);
//!   The envelope is judged only while the upper wheel turns clear of a lock: a standing
//!   wheel is held with the torque the tire asks, less than the brake's capacity;
//! * released (duty 0, below the dead zone, where every map gives 0), once even the slowest
//!   actuator would hold less than [`RELEASED_MODEL_NM`], the brake may show at most
//!   [`RELEASED_HIGH_NM`]; and a locked upper wheel must spin up within [`LOCKED_TICKS`]
//!   ticks while the road wheel turns: the tire's torque on it, `Fn r1 mu` (Eq. 5), is what a
//!   released brake no longer holds against.
//!
//! Below the envelope: a brake delivering a fraction of its torque (`brake-fraction`); above
//! it, or a locked wheel that does not spin up: a brake that does not let go (a slow or
//! seized actuator), or a drag on the road wheel the brake-work balance reads as brake
//! torque (`road-wheel-standstill`). A trip is latched until the request is withdrawn and
//! flagged `Flags::work_implausible`.

use rig_model::BrakeActuator;

/// Judged ticks over which the brake torque and its envelope are averaged.
pub(super) const JUDGE_TICKS: u32 = 50;
/// Relative tolerance of the envelope (the rig's inertias and radii within the spec).
pub(super) const REL_TOL: f64 = 0.15;
/// The actuator map's tolerance, a fraction of `gain u + offset`.
pub(super) const MAP_TOL: f64 = 0.1;
/// Slip estimate below which the upper wheel turns clear of a lock (`BrakeTick::wheel_turning`).
pub(super) const TURNING_SLIP: f64 = 0.6;
/// Absolute tolerance of the envelope (N m): the brake's torque noise and the estimate's.
pub(super) const NOISE_NM: f64 = 0.3;
/// The slowest in-spec actuator holds less than this (N m) before a release is judged.
pub(super) const RELEASED_MODEL_NM: f64 = 0.02;
/// Largest mean brake torque of a released brake (N m): about a third of what holds slip 0.2
/// on a frozen road, ten times the brake's torque noise.
pub(super) const RELEASED_HIGH_NM: f64 = 0.3;
/// Ticks a locked upper wheel may stand with the brake released and the road wheel turning.
pub(super) const LOCKED_TICKS: u32 = 100;

/// The brake-follow check (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct BrakeFollowCheck {
    /// Judged ticks since the last verdict.
    ticks: u32,
    /// Their summed brake torque and envelope (N m).
    torque_sum_nm: f64,
    low_sum_nm: f64,
    high_sum_nm: f64,
    /// Ticks in a row with the brake released and the upper wheel locked at speed.
    locked_ticks: u32,
    tripped: bool,
}

/// One tick's view of the brake, for [`BrakeFollowCheck::update`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BrakeTick {
    /// The duty applied over the tick.
    pub(super) duty: f64,
    /// The least and the largest torque of the actuator models with the spec's slowest and
    /// fastest lag (N m).
    pub(super) model_least_nm: f64,
    pub(super) model_largest_nm: f64,
    /// The brake torque the momentum step shows (N m; `None`: not judged).
    pub(super) delivered_nm: Option<f64>,
    /// The upper wheel is locked (its counts stand; its encoder counts) while the road wheel
    /// turns above the cut-off.
    pub(super) locked_at_speed: bool,
    /// The upper wheel turns well clear of a lock (its counts step, slip estimate below
    /// [`TURNING_SLIP`]): the brake slips on its disc and transmits its capacity. A wheel
    /// that stands is held with the torque the tire asks, less than the capacity.
    pub(super) wheel_turning: bool,
    /// The brake-work check's window is over (the stop is past its onset).
    pub(super) past_onset: bool,
}

impl BrakeFollowCheck {
    /// Brake onset.
    pub(super) fn reset(&mut self) {
        *self = Self::default();
    }

    /// One accepted braking tick with the controller's actuator model `actuator`; returns
    /// whether the check has tripped since the last reset.
    pub(super) fn update(&mut self, t: &BrakeTick, actuator: &BrakeActuator) -> bool {
        if !t.past_onset {
            return self.tripped;
        }
        let released = t.duty <= 0.0 && t.model_largest_nm <= RELEASED_MODEL_NM;
        self.locked_ticks = if released && t.locked_at_speed {
            self.locked_ticks + 1
        } else {
            0
        };
        if self.locked_ticks >= LOCKED_TICKS {
            self.tripped = true;
        }
        let Some(torque) = t.delivered_nm.filter(|x| x.is_finite()) else {
            return self.tripped;
        };
        // a standing wheel is held with what the tire asks: only a release is judged
        if !released && !t.wheel_turning {
            return self.tripped;
        }
        let (low, high) = if released {
            // the bearings' torque (x0.5 to x2 in the spec) is off the model's by up to
            // about 0.1 N m either way
            (-RELEASED_HIGH_NM, RELEASED_HIGH_NM)
        } else {
            let map_nm = MAP_TOL * (actuator.gain_nm * t.duty.clamp(0.0, 1.0) + actuator.offset_nm)
                + NOISE_NM;
            (
                t.model_least_nm * (1.0 - REL_TOL) - map_nm,
                t.model_largest_nm * (1.0 + REL_TOL) + map_nm,
            )
        };
        self.ticks += 1;
        self.torque_sum_nm += torque;
        self.low_sum_nm += low;
        self.high_sum_nm += high;
        if self.ticks >= JUDGE_TICKS {
            if self.torque_sum_nm < self.low_sum_nm || self.torque_sum_nm > self.high_sum_nm {
                self.tripped = true;
            }
            (
                self.ticks,
                self.torque_sum_nm,
                self.low_sum_nm,
                self.high_sum_nm,
            ) = (0, 0.0, 0.0, 0.0);
        }
        self.tripped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road_estimator::EstimatorParams;

    fn tick(duty: f64, model_nm: f64, delivered_nm: f64, locked: bool) -> BrakeTick {
        BrakeTick {
            duty,
            model_least_nm: model_nm,
            model_largest_nm: model_nm,
            delivered_nm: Some(delivered_nm),
            locked_at_speed: locked,
            wheel_turning: !locked,
            past_onset: true,
        }
    }

    /// The first tick (from 1) on which `ticks` repeated `t` trip the check.
    fn trips_after(t: BrakeTick, ticks: u32) -> Option<u32> {
        let actuator = EstimatorParams::DEFAULT.actuator;
        let mut c = BrakeFollowCheck::default();
        (1..=ticks).find(|_| c.update(&t, &actuator))
    }

    #[test]
    fn a_weak_brake_and_a_brake_that_does_not_let_go_trip() {
        let full = EstimatorParams::DEFAULT.actuator.max_torque_nm();
        // a tenth of the torque at full duty
        assert_eq!(
            trips_after(tick(1.0, full, 0.1 * full, false), 200),
            Some(JUDGE_TICKS)
        );
        // the weakest in-spec actuator map (gain -10%, offset +10%: about 80%) does not
        assert_eq!(trips_after(tick(1.0, full, 0.8 * full, false), 200), None);
        // at a wet road's duty (1.5 N m), the in-spec map's 0 to 3 N m pass, 5 N m does not
        for (delivered, trips) in [(0.0, false), (3.0, false), (5.0, true)] {
            let got = trips_after(tick(0.5, 1.5, delivered, false), 200);
            assert_eq!(got.is_some(), trips, "{delivered} N m");
        }
        // released but still 1 N m: a seized or slow actuator
        assert_eq!(
            trips_after(tick(0.0, 0.01, 1.0, false), 200),
            Some(JUDGE_TICKS)
        );
        assert_eq!(trips_after(tick(0.0, 0.01, 0.02, false), 200), None);
        // a locked wheel that does not spin up with the brake released
        let locked = BrakeTick {
            delivered_nm: None,
            ..tick(0.0, 0.01, 0.0, true)
        };
        assert_eq!(trips_after(locked, 200), Some(LOCKED_TICKS));
    }

    #[test]
    fn nothing_is_judged_during_the_onset_or_on_locked_ticks() {
        let onset = BrakeTick {
            past_onset: false,
            ..tick(1.0, 9.0, 0.0, false)
        };
        assert_eq!(trips_after(onset, 500), None);
        // locked, but the brake might still hold it (the slowest actuator above 0.1 N m)
        let locked = BrakeTick {
            delivered_nm: None,
            ..tick(0.0, 0.5, 0.0, true)
        };
        assert_eq!(trips_after(locked, 500), None);
    }
}
