//! The friction estimate the controller schedules on, the scheduling parameters theta, and
//! the gain at them.

use super::{Controller, ControllerKind, Flags, Inputs};
use crate::gain_table;
use crate::road_estimator::EstimatorOutput;
use crate::schedule::{SchedulePoint, input_gain, s_of_mu, scheduled_gain};

/// Where the LQ law is scheduled this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Scheduling {
    /// `S(mu_hat)` of Eq. (13) (theta2), also what the feedforward of Eq. (15) depends on.
    pub(super) s: f64,
    /// theta1..theta6, before clamping into the box.
    pub(super) theta: [f64; 6],
}

impl Controller {
    /// Friction estimate: `mu_hat` follows the estimator's scheduling friction
    /// mu(lambda*, v, alpha_hat), or the true friction for `Oracle`, clamped into the gain
    /// table's range and rate-limited to `mu_rate_limit_per_s` (it jumps to its first value
    /// at brake onset). When the estimator is degraded or the friction is not finite, the
    /// last good `mu_hat` is held (flagged).
    pub(super) fn update_mu_hat(
        &mut self,
        est: &EstimatorOutput,
        inputs: &Inputs,
        flags: &mut Flags,
    ) {
        let candidate = if self.p.kind == ControllerKind::Oracle && inputs.true_mu.is_finite() {
            inputs.true_mu
        } else {
            est.scheduling_mu
        };
        if est.health.degraded() && self.p.kind != ControllerKind::Oracle {
            flags.estimator_degraded = true;
            return; // hold the last good schedule
        }
        if !candidate.is_finite() {
            flags.non_finite = true;
            return;
        }
        let step = self.p.mu_rate_limit_per_s * self.p.estimator.period_s;
        let first = self.braking_ticks <= 1;
        let target = candidate.clamp(gain_table::MU_BOUNDS[0], gain_table::MU_BOUNDS[1]);
        self.mu_hat = if first {
            target
        } else {
            self.mu_hat + (target - self.mu_hat).clamp(-step, step)
        };
    }

    /// The scheduling parameters, from the model and the estimate:
    /// theta1 = omega2_hat; theta2 = S(mu_hat) (Eq. 13; the last S where it is undefined);
    /// theta3 = omega2 g*(S); theta4 = d omega2/dt of the estimated state; theta5 and theta6
    /// the rates of S and theta3 since the last braking tick (0 on the first).
    pub(super) fn scheduling(&mut self, est: &EstimatorOutput) -> Scheduling {
        let omega2 = est.state.lower_omega_rad_s;
        let dt = self.p.estimator.period_s;
        let s = s_of_mu(self.mu_hat).unwrap_or(self.last_s);
        let g = input_gain(s);
        let theta3 = omega2 * g;
        let rate = |now: f64, before: f64| {
            if self.braking_ticks > 1 {
                (now - before) / dt
            } else {
                0.0
            }
        };
        let theta = [
            omega2,
            s,
            theta3,
            est.lower_accel_rad_s2,
            rate(s, self.last_s),
            rate(theta3, self.last_theta3),
        ];
        self.last_s = s;
        self.last_theta3 = theta3;
        Scheduling { s, theta }
    }

    /// The LQ gain: `K = Y1 X11^-1` from the decision matrices interpolated at theta (clamped
    /// into the box, flagged; [`crate::schedule::scheduled_gain`]), or the fixed vertex gain
    /// for `LqrFixed`. If the schedule fails, the last good gain is held (flagged).
    pub(super) fn lq_gain(&mut self, theta: &[f64; 6], flags: &mut Flags) -> [f64; 3] {
        let gain = match self.p.kind {
            ControllerKind::LqrFixed => self.fixed_gain,
            _ => match scheduled_gain(&SchedulePoint { theta: *theta }) {
                Ok(sg) => {
                    flags.clamped = sg.clamped;
                    sg.gain
                }
                Err(_) => {
                    flags.gain_held = true;
                    self.gain
                }
            },
        };
        self.gain = gain;
        gain
    }
}
