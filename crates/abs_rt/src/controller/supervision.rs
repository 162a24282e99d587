//! Run-time supervision (issue 13): cheap checks that the estimate the law runs on is
//! physically consistent with what the brake is doing, one small policy object per concern
//! with `update` (every accepted tick) and `reset` (at brake onset), in the style of PX4
//! EKF2's consistency checks. A check that trips is latched until the brake request is
//! withdrawn; the controller then runs its fallback (`Phase::Fallback`, module docs of
//! `controller`).
//!
//! * [`BrakeWorkCheck`]: the angular momentum of the two wheels, `H = J1 w1 + (r1/r2) J2 w2`,
//!   changes only by the brake torque and the bearings. Eq. (5) plus `r1/r2` times Eq. (6)
//!   eliminates the tire force `Fn mu` (whatever the road):
//!   `dH/dt = -M - d1 w1 - M10 - (r1/r2) (d2 w2 + M20)`.
//!   So the brake impulse the estimated speeds show, `-dH` less the bearings, must match the
//!   impulse of the commanded duty through the actuator model (`dM/dt = c31 (b(u) - M)`,
//!   ERRATA 13) run with the slowest and the fastest actuator of the spec, `c31 / 2` and
//!   `2 c31`. Less than [`WORK_LOW`] of the slow model's impulse: the brake delivers a fraction
//!   of its torque, or the speeds are scaled down (an encoder resolution or period that is not
//!   the rig's, an encoder scale error); more than [`WORK_HIGH`] of the fast model's: the
//!   speeds are scaled up. Either way the speed estimate, and with it the cut-off and the
//!   schedule, cannot be trusted.
//! * [`EncoderStopCheck`]: the road wheel cannot stop within a few ticks (its deceleration is
//!   bounded by the tire friction), and it cannot stand while the upper wheel, which it
//!   drives, turns. Its encoder reading no step for [`STOP_TICKS`] ticks while the upper wheel
//!   moves, or while the road speed estimate was above the cut-off, is an encoder that
//!   stopped counting.

use rig_model::{ActuatorLag, BrakeActuator, RigMechanics};

use super::count_rate::WINDOW;
use crate::road_estimator::{EstimatorOutput, EstimatorParams, IDX_W1, IDX_W2};

/// Lowest plausible ratio of the delivered brake impulse to that of the slowest actuator of
/// the spec (`c31 / 2`). A 2x slower brake gives 1; the rest of the spec (the actuator map's
/// gain and offset within 10%, the inertias within 10%) moves it by up to about 30% at full
/// duty, so a few in-spec rigs at the ends of the spec do trip it (13 of the 1000 `gs` runs of
/// `absrig campaign --runs 1000 --seed 1`, 87 with 0.8; the fallback then brakes them); a
/// speed estimate scaled by 1/2 falls below it within 0.09 s of brake onset
/// (`tests/closed_loop_robustness.rs`: 0.053 s on wet, 0.064 s on frozen; with the table
/// before the converged synthesis 0.082 s and 0.059 s).
pub(super) const WORK_LOW: f64 = 0.7;
/// Highest plausible ratio of the delivered brake impulse to that of the fastest actuator of
/// the spec (`2 c31`).
pub(super) const WORK_HIGH: f64 = 1.6;
/// The brake-work check judges over this long from brake onset (s), then its verdict stands:
/// later, at the low duties of a slippery road, the actuator map's offset (within the spec)
/// moves the delivered torque by more than any threshold could allow.
pub(super) const WORK_WINDOW_S: f64 = 0.3;
/// Model impulse of the slow actuator (N m s) before the brake-work check judges: the
/// estimated momentum is then known to a few percent (about 25 ms of full duty).
pub(super) const WORK_MIN_IMPULSE_NM_S: f64 = 0.04;
/// The momentum is first anchored once the estimated wheel speeds are known to this (rad/s,
/// the root of the sum of their variances): right after the filter starts they carry the
/// quantization of the first count differences (6 rad/s with 1024 counts per revolution),
/// which would read as brake work.
pub(super) const ANCHOR_SPEED_STD_RAD_S: f64 = 0.8;
/// Periods of a gap (lost samples) the actuator models are propagated over, at most.
const MAX_GAP_PERIODS: u32 = 8;
/// Ticks without a road-wheel encoder step (while it must be turning) that make a stopped
/// encoder.
pub(super) const STOP_TICKS: u32 = 2;

/// The brake-work check (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BrakeWorkCheck {
    actuator: BrakeActuator,
    lag_slow: ActuatorLag,
    lag_fast: ActuatorLag,
    period_s: f64,
    /// `J1`, `(r1/r2) J2` (kg m^2).
    upper_inertia: f64,
    lower_inertia_at_upper: f64,
    rig: RigMechanics,
    /// `r1 / r2`.
    radius_ratio: f64,
    /// Torque of the slow and the fast actuator model (N m).
    torque_slow_nm: f64,
    torque_fast_nm: f64,
    /// Brake impulses since `anchored` of the two models, and since onset as delivered
    /// (N m s).
    impulse_slow_nm_s: f64,
    impulse_fast_nm_s: f64,
    delivered_nm_s: f64,
    /// Impulse of the commanded static torque `b(u)` since onset (N m s).
    commanded_nm_s: f64,
    /// `H` of the last accepted tick (`None`: re-anchor at the next one).
    last_momentum: Option<f64>,
    /// The speeds were known to [`ANCHOR_SPEED_STD_RAD_S`] since the reset: the check judges.
    anchored: bool,
    /// Delivered impulse since `anchored` (N m s).
    judged_delivered_nm_s: f64,
    /// Periods since `anchored` (saturating).
    periods: u32,
    /// [`WORK_WINDOW_S`] in periods.
    window_periods: u32,
    /// The brake torque the last tick's momentum step shows (N m; `None` if not judged).
    last_delivered_nm: Option<f64>,
    tripped: bool,
}

impl BrakeWorkCheck {
    /// A check for the estimator's model of the rig and the actuator at its period.
    pub(super) fn for_estimator(p: &EstimatorParams) -> Self {
        Self::new(&p.rig, &p.actuator, p.period_s)
    }

    /// A check for the controller's model of the rig and the actuator at period `period_s`.
    pub(super) fn new(rig: &RigMechanics, actuator: &BrakeActuator, period_s: f64) -> Self {
        let with_rate = |k: f64| BrakeActuator {
            rate_per_s: actuator.rate_per_s * k,
            ..*actuator
        };
        Self {
            actuator: *actuator,
            lag_slow: with_rate(0.5).lag(period_s),
            lag_fast: with_rate(2.0).lag(period_s),
            period_s,
            upper_inertia: rig.upper_inertia_kg_m2,
            lower_inertia_at_upper: rig.lower_inertia_kg_m2 * rig.upper_radius_m
                / rig.lower_radius_m,
            rig: *rig,
            radius_ratio: rig.upper_radius_m / rig.lower_radius_m,
            torque_slow_nm: 0.0,
            torque_fast_nm: 0.0,
            impulse_slow_nm_s: 0.0,
            impulse_fast_nm_s: 0.0,
            delivered_nm_s: 0.0,
            commanded_nm_s: 0.0,
            last_momentum: None,
            anchored: false,
            judged_delivered_nm_s: 0.0,
            periods: 0,
            window_periods: window_periods(period_s),
            last_delivered_nm: None,
            tripped: false,
        }
    }

    /// The check has judged (the slow model's impulse reached [`WORK_MIN_IMPULSE_NM_S`])
    /// and not tripped: the speed estimate is verified, the cut-off may apply.
    pub(super) fn verified(&self) -> bool {
        !self.tripped && self.impulse_slow_nm_s >= WORK_MIN_IMPULSE_NM_S
    }

    /// The larger torque of the slow and the fast actuator model (N m): the most the brake
    /// can hold now, within the spec's lags.
    pub(super) fn torque_bound_nm(&self) -> f64 {
        self.torque_slow_nm.max(self.torque_fast_nm)
    }

    /// The smaller torque of the slow and the fast actuator model (N m): the least the brake
    /// holds now, within the spec's lags.
    pub(super) fn torque_least_nm(&self) -> f64 {
        self.torque_slow_nm.min(self.torque_fast_nm)
    }

    /// The check's window ([`WORK_WINDOW_S`] from the tick it anchored) is over.
    pub(super) fn window_over(&self) -> bool {
        self.anchored && self.periods > self.window_periods
    }

    /// The brake torque the last accepted tick's momentum step shows (N m): `-dH/dt` less the
    /// bearings (module docs); `None` if the tick was not judged (no brake request, a gap, a
    /// locked wheel, the filter starting).
    pub(super) fn last_delivered_nm(&self) -> Option<f64> {
        self.last_delivered_nm
    }

    /// The mean torque of the slow and the fast actuator model (N m): the brake's torque
    /// within the spec's lags, from the duty alone (not from the estimate).
    pub(super) fn torque_model_nm(&self) -> f64 {
        0.5 * (self.torque_slow_nm + self.torque_fast_nm)
    }

    /// The brake impulse still to come if the brake were released now (N m s), whatever the
    /// actuator's lag: a first-order lag delivers all the impulse it is commanded, so what is
    /// pending is the commanded impulse `int b(u) dt` less the delivered one (0 at least).
    pub(super) fn pending_nm_s(&self) -> f64 {
        (self.commanded_nm_s - self.delivered_nm_s).max(0.0)
    }

    /// Brake onset: the impulses restart (the actuator models keep their torque).
    pub(super) fn reset(&mut self) {
        self.impulse_slow_nm_s = 0.0;
        self.impulse_fast_nm_s = 0.0;
        self.delivered_nm_s = 0.0;
        self.commanded_nm_s = 0.0;
        self.last_momentum = None;
        self.anchored = false;
        self.judged_delivered_nm_s = 0.0;
        self.periods = 0;
        self.tripped = false;
    }

    /// One accepted tick, `elapsed` periods after the last, with the duty applied over them
    /// and the new estimate; `braking` while the brake is requested. Returns whether the
    /// check has tripped since the last reset.
    pub(super) fn update(
        &mut self,
        duty: f64,
        elapsed: u32,
        est: &EstimatorOutput,
        braking: bool,
    ) -> bool {
        let target = self.actuator.static_torque_nm(duty);
        let (mut slow, mut fast) = (0.0, 0.0);
        for _ in 0..elapsed.clamp(1, MAX_GAP_PERIODS) {
            slow = self.lag_slow.capacity_mean(self.torque_slow_nm, target);
            fast = self.lag_fast.capacity_mean(self.torque_fast_nm, target);
            self.torque_slow_nm = self.lag_slow.capacity_end(self.torque_slow_nm, target);
            self.torque_fast_nm = self.lag_fast.capacity_end(self.torque_fast_nm, target);
        }
        self.last_delivered_nm = None;
        let w1 = est.state.upper_omega_rad_s.max(0.0);
        let w2 = est.state.lower_omega_rad_s.max(0.0);
        let momentum = self.upper_inertia * w1 + self.lower_inertia_at_upper * w2;
        // the speeds are set from the first count differences while the filter starts
        if !braking || !momentum.is_finite() || est.health.initializing {
            self.last_momentum = None;
            return self.tripped;
        }
        // the check judges from the tick the speeds are known well (`anchored`); the pending
        // impulse of the onset governor counts from the first tick
        let speed_var = est.covariance[(IDX_W1, IDX_W1)] + est.covariance[(IDX_W2, IDX_W2)];
        if !self.anchored && speed_var <= ANCHOR_SPEED_STD_RAD_S * ANCHOR_SPEED_STD_RAD_S {
            self.anchored = true;
        }
        if self.anchored {
            self.periods = self.periods.saturating_add(elapsed);
        }
        // a locked wheel transmits less than the capacity, and a gap has no momentum step
        // of one period: neither is judged
        let judged = elapsed == 1 && !est.health.wheel_locked;
        if let (Some(h0), true) = (self.last_momentum, judged) {
            // Eq. (5) plus r1/r2 times Eq. (6): the bearings of both wheels
            let bearings_nm =
                self.rig.upper_bearing_nm(w1) + self.radius_ratio * self.rig.lower_bearing_nm(w2);
            let delivered = h0 - momentum - bearings_nm * self.period_s;
            self.last_delivered_nm = Some(delivered / self.period_s);
            self.delivered_nm_s += delivered;
            self.commanded_nm_s += target * self.period_s;
            if self.anchored {
                self.judged_delivered_nm_s += delivered;
                self.impulse_slow_nm_s += slow * self.period_s;
                self.impulse_fast_nm_s += fast * self.period_s;
            }
            if self.impulse_slow_nm_s >= WORK_MIN_IMPULSE_NM_S
                && self.periods <= self.window_periods
                && (self.judged_delivered_nm_s < WORK_LOW * self.impulse_slow_nm_s
                    || self.judged_delivered_nm_s > WORK_HIGH * self.impulse_fast_nm_s)
            {
                self.tripped = true;
            }
        }
        self.last_momentum = Some(momentum);
        self.tripped
    }
}

/// [`WORK_WINDOW_S`] in periods of `period_s` (at least 1).
fn window_periods(period_s: f64) -> u32 {
    let n = WORK_WINDOW_S / period_s;
    if n >= 1.0 && n < f64::from(u32::MAX) {
        n as u32
    } else {
        1
    }
}

/// The brake torque of the actuator model (`BrakeWorkCheck::torque_model_nm`) over the last
/// [`WINDOW`] ticks: the open-loop fallback holds a fraction of its least, the torque from
/// before the faulty counts reached the law (a check trips a few ticks after the fault, and
/// the law may have raised the torque meanwhile).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct RecentTorque {
    torque_nm: [f64; WINDOW],
    len: usize,
    next: usize,
}

impl RecentTorque {
    /// One tick's torque (N m; a non-finite one is not kept).
    pub(super) fn update(&mut self, torque_nm: f64) {
        if torque_nm.is_finite() {
            self.torque_nm[self.next] = torque_nm;
            self.next = (self.next + 1) % WINDOW;
            self.len = (self.len + 1).min(WINDOW);
        }
    }

    /// The least torque kept (N m); NaN if none is.
    pub(super) fn least_nm(&self) -> f64 {
        self.torque_nm[..self.len]
            .iter()
            .copied()
            .reduce(f64::min)
            .unwrap_or(f64::NAN)
    }
}

/// Ticks without an upper-wheel step that make a locked wheel for the open-loop fallback
/// (at 10 km/h and slip 0.2 the wheel steps about 15 counts per tick).
pub(super) const LOCK_TICKS: u32 = 3;

/// The encoder-stop check (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct EncoderStopCheck {
    last_counts: Option<(i64, i64)>,
    /// Ticks in a row without a road-wheel step while it must turn.
    still_ticks: u32,
    /// Ticks in a row without an upper-wheel step (a locked wheel, or a stopped encoder).
    upper_still_ticks: u32,
    /// The upper encoder's count rate while it last moved (counts per tick, the median of
    /// the newest window of its count-rate check).
    upper_moving_rate: f64,
    tripped: bool,
    upper_tripped: bool,
}

impl EncoderStopCheck {
    /// Brake onset.
    pub(super) fn reset(&mut self) {
        self.still_ticks = 0;
        self.tripped = false;
        self.upper_tripped = false;
    }

    /// The upper wheel's counts have not moved for [`LOCK_TICKS`] ticks: it is locked (or
    /// stands), which the open-loop fallback answers by releasing the brake.
    pub(super) fn upper_locked(&self) -> bool {
        self.upper_still_ticks >= LOCK_TICKS
    }

    /// The upper encoder stopped counting: its counts stand still where the wheel, slowing
    /// at most at its largest deceleration from the rate it had, must have turned.
    pub(super) fn upper_stopped(&self) -> bool {
        self.upper_tripped
    }

    /// One accepted tick (`elapsed` periods after the last) with its counts; `was_fast`:
    /// the road speed estimate of the last tick was above the cut-off (and braking is
    /// requested); `upper_rate`: the upper encoder's count rate (counts per tick) and
    /// `upper_accel`: the upper wheel's largest deceleration (counts per tick^2). Returns
    /// whether an encoder stop has been seen since the last reset.
    pub(super) fn update(
        &mut self,
        (upper, lower): (i64, i64),
        elapsed: u32,
        was_fast: bool,
        (upper_rate, upper_accel): (f64, f64),
    ) -> bool {
        if let Some((u0, l0)) = self.last_counts {
            let upper_moves = upper.wrapping_sub(u0) > 0;
            if upper_moves {
                self.upper_still_ticks = 0;
                self.upper_moving_rate = upper_rate;
            } else {
                self.upper_still_ticks = self.upper_still_ticks.saturating_add(elapsed);
            }
            let lower_still = lower == l0;
            if elapsed >= 1 && lower_still && (upper_moves || was_fast) {
                self.still_ticks = self.still_ticks.saturating_add(elapsed);
            } else {
                self.still_ticks = 0;
            }
            if self.still_ticks >= STOP_TICKS {
                self.tripped = true;
            }
            let turned =
                min_turn_counts(self.upper_moving_rate, upper_accel, self.upper_still_ticks);
            if was_fast && !lower_still && self.upper_still_ticks >= STOP_TICKS && turned > 2.0 {
                self.upper_tripped = true;
            }
        }
        self.last_counts = Some((upper, lower));
        self.tripped || self.upper_tripped
    }
}

/// The fewest counts a wheel turns in `ticks` ticks, slowing at most at `accel` (counts per
/// tick^2) from the rate `rate` that a window median measured (its middle, `WINDOW / 2`
/// ticks before the newest increment).
fn min_turn_counts(rate: f64, accel: f64, ticks: u32) -> f64 {
    let r0 = rate - accel * (WINDOW / 2) as f64;
    let n = f64::from(ticks);
    if !(r0 > 0.0 && accel > 0.0) {
        return 0.0;
    }
    if accel * n >= r0 {
        r0 * r0 / (2.0 * accel)
    } else {
        n * r0 - 0.5 * accel * n * n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road_estimator::{EstimatorParams, RoadEstimator};

    /// An estimate with the wheel speeds `w1`, `w2` (rad/s), running.
    fn est(w1: f64, w2: f64) -> EstimatorOutput {
        let mut e = *RoadEstimator::new(EstimatorParams::DEFAULT)
            .unwrap()
            .last_output();
        e.health.initializing = false;
        // speeds known to 0.1 rad/s: the momentum anchors at once
        e.covariance[(IDX_W1, IDX_W1)] = 0.01;
        e.covariance[(IDX_W2, IDX_W2)] = 0.01;
        e.state.upper_omega_rad_s = w1;
        e.state.lower_omega_rad_s = w2;
        e
    }

    /// Full duty for `ticks` ms on wheels that slow down as the rig's do when the brake
    /// delivers `fraction` of the modelled torque (the momentum balance of the module docs,
    /// without bearings); returns whether the check tripped.
    fn full_duty(fraction: f64, ticks: u32) -> bool {
        let p = EstimatorParams::DEFAULT;
        let r = &p.rig;
        let mut check = BrakeWorkCheck::new(r, &p.actuator, p.period_s);
        check.reset();
        let lag = p.actuator.lag(p.period_s);
        let j = r.upper_inertia_kg_m2 + r.lower_inertia_kg_m2 * r.upper_radius_m / r.lower_radius_m;
        let (mut torque, mut w, mut tripped) = (0.0, 140.0, false);
        for _ in 0..ticks {
            let mean = lag.capacity_mean(torque, p.actuator.max_torque_nm());
            torque = lag.capacity_end(torque, p.actuator.max_torque_nm());
            w -= fraction * mean * p.period_s / j;
            tripped = check.update(1.0, 1, &est(w, w), true);
        }
        tripped
    }

    #[test]
    fn the_brake_work_check_passes_the_model_and_trips_on_half_the_work() {
        // judged over the whole window (0.3 s): early in it the slow model's impulse, which
        // starts quadratically, is small, and half the work still passes
        for ticks in [100, 300] {
            assert!(!full_duty(1.0, ticks), "{ticks}");
            assert!(!full_duty(0.9, ticks), "{ticks}");
            assert!(!full_duty(1.1, ticks), "{ticks}");
        }
        assert!(full_duty(0.5, 300));
        assert!(full_duty(2.0, 300));
    }

    #[test]
    fn the_encoder_stop_check_trips_when_the_road_wheel_counts_stand_still() {
        let mut check = EncoderStopCheck::default();
        for k in 0..10 {
            assert!(!check.update((90 * k, 91 * k), 1, true, (90.0, 1.0)));
        }
        // the road-wheel counts stop while the upper wheel turns on
        for k in 10..=10 + i64::from(STOP_TICKS) {
            let tripped = check.update((90 * k, 910), 1, true, (90.0, 1.0));
            assert_eq!(tripped, k == 10 + i64::from(STOP_TICKS), "tick {k}");
        }
        check.reset();
        // both at a standstill: no fault
        for _ in 0..20 {
            assert!(!check.update((0, 0), 1, false, (0.0, 1.0)));
        }
    }

    #[test]
    fn an_upper_encoder_that_stops_at_speed_trips_and_a_wheel_slowing_to_a_lock_does_not() {
        // the upper wheel at 10 counts per tick stops counting while the road wheel turns
        let mut check = EncoderStopCheck::default();
        for k in 0..10 {
            assert!(!check.update((10 * k, 12 * k), 1, true, (10.0, 1.0)));
        }
        assert!(!check.update((90, 120), 1, true, (10.0, 1.0)));
        assert!(check.update((90, 132), 1, true, (9.0, 1.0)));
        assert!(check.upper_stopped() && !check.upper_locked());
        // a wheel that slowed to 1 count per tick and locks: no stop of the encoder
        let mut check = EncoderStopCheck::default();
        for k in 0..10 {
            assert!(!check.update((k, 12 * k), 1, true, (1.0, 1.0)));
        }
        for k in 10..20 {
            assert!(!check.update((9, 12 * k), 1, true, (0.5, 1.0)));
        }
        assert!(check.upper_locked() && !check.upper_stopped());
    }
}
