//! The slip-rise guard of the LQ laws (issue 13): a road that turns slippery under a
//! brake holding a high torque (dry to ice) shows first as the slip rising fast, while the
//! friction estimate, and with it the feedforward `tau*` and the schedule, still lag by a
//! few ms. The LQ law answers the slip only once it nears lambda*, and by then the brake,
//! which needs its time constant `1 / c31` (ERRATA 13) to let go, locks the wheel.
//!
//! The guard extrapolates the estimated slip over the actuator's time constant with its
//! rate over the last [`RATE_TICKS`] ticks; when the slip rises faster than [`RATE_MIN_PER_S`]
//! and the extrapolation passes `lambda_ref` by more than [`MARGIN`], the command is the
//! release (0 N m) for that tick, the integral held. At the rates of steady tracking (slip
//! estimate noise, below about 2 /s on the built-in scenarios) it never acts.

/// Ticks over which the slip rate is taken.
pub(super) const RATE_TICKS: usize = 3;
/// Slowest slip rise the guard answers (1/s).
pub(super) const RATE_MIN_PER_S: f64 = 3.0;
/// Slowest rise of the slip speed `lambda v` the guard answers (m/s^2): the slip estimate's
/// noise grows as `1 / v`, its rate at low speed with it; their product does not.
pub(super) const SLIP_SPEED_RATE_MIN_M_S2: f64 = 10.0;
/// How far the extrapolated slip may pass `lambda_ref` before the guard releases.
pub(super) const MARGIN: f64 = 0.1;

/// The slip-rise guard of the LQ laws (the `slip_rise` module of `abs_rt::controller`): the
/// last slip estimates of a brake application, and whether the guard released on the last
/// tick. [`SlipRiseGuard::guard`] is its use in a torque law.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlipRiseGuard {
    history: [f64; RATE_TICKS],
    len: usize,
    next: usize,
    /// The guard released the brake on the last tick.
    released: bool,
}

impl SlipRiseGuard {
    /// Brake onset: no history.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Whether this tick releases the brake: the slip rises (`rising`, from
    /// [`Self::update`]) while the guard is armed, i.e. the last duty was full
    /// (`full_duty`: the law saturated short of lambda*, where only the slip reaching lambda*
    /// would turn it) or the guard held the release on the last tick; `active`: past the
    /// onset, with a command to release.
    pub(super) fn releases(&mut self, rising: bool, full_duty: bool, active: bool) -> bool {
        self.released = rising && (full_duty || self.released) && active;
        self.released
    }

    /// One braking tick with the slip estimate `slip`, `period_s` after the last; whether
    /// the brake must be released: the slip, extrapolated over `horizon_s` with its rate,
    /// passes `slip_ref + MARGIN` while rising faster than [`RATE_MIN_PER_S`].
    pub(super) fn update(
        &mut self,
        slip: f64,
        road_speed_m_s: f64,
        slip_ref: f64,
        period_s: f64,
        horizon_s: f64,
    ) -> bool {
        if !slip.is_finite() {
            return false;
        }
        let oldest = self.history[self.next];
        let full = self.len == RATE_TICKS;
        self.history[self.next] = slip;
        self.next = (self.next + 1) % RATE_TICKS;
        self.len = (self.len + 1).min(RATE_TICKS);
        if !full {
            return false;
        }
        let rate = (slip - oldest) / (RATE_TICKS as f64 * period_s);
        rate > RATE_MIN_PER_S
            && rate * road_speed_m_s > SLIP_SPEED_RATE_MIN_M_S2
            && slip + rate * horizon_s > slip_ref + MARGIN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 1e-3;
    const HORIZON_S: f64 = 0.049;

    /// The guard's verdicts for the slips `slips` at the road speed `v` (m/s), lambda_ref 0.2.
    fn verdicts(slips: &[f64], v: f64) -> [bool; 8] {
        let mut g = SlipRiseGuard::default();
        let mut out = [false; 8];
        for (o, &s) in out.iter_mut().zip(slips) {
            *o = g.update(s, v, 0.2, T, HORIZON_S);
        }
        out
    }

    #[test]
    fn a_fast_rise_releases_and_steady_or_slow_slips_do_not() {
        // 8 /s from 0.10 at 4 m/s (run 447 of the campaign): once the history is full
        let rising: [f64; 8] = core::array::from_fn(|k| 0.10 + 0.008 * k as f64);
        assert_eq!(
            verdicts(&rising, 4.0),
            [false, false, false, true, true, true, true, true]
        );
        // the same rise at 1 m/s is estimate noise (slip speed rising at 8e-3 m/s per ms)
        assert_eq!(verdicts(&rising, 1.0), [false; 8]);
        // 2 /s, and a fast rise that stays short of lambda_ref + MARGIN over the horizon
        let slow: [f64; 8] = core::array::from_fn(|k| 0.10 + 0.002 * k as f64);
        assert_eq!(verdicts(&slow, 10.0), [false; 8]);
        let low: [f64; 8] = core::array::from_fn(|k| 0.01 + 0.004 * k as f64);
        assert_eq!(verdicts(&low, 10.0), [false; 8]);
        // a non-finite slip is not judged
        assert!(!SlipRiseGuard::default().update(f64::NAN, 4.0, 0.2, T, HORIZON_S));
    }
}
