//! What the controller does around its law on a braking tick: the law's command applied
//! (the actuator inverse, the saturation flag, the safe action for an invalid command), and
//! the fallback law after a supervision check tripped.

use super::engagement::{SlipReference, estimate_usable};
use super::law::{BrakeCommand, LawOutput};
use super::torque_law::lq_torque_nm;
use super::{Core, Outputs, Phase};
use crate::road_estimator::EstimatorOutput;
use crate::schedule::{equilibrium_torque_nm, s_of_mu};

/// Fraction of the brake torque that held the slip (or of the equilibrium torque
/// `tau*(mu_hat)` of Eq. 15 during the onset) that the open-loop fallback holds when the
/// slip cannot be measured (`Flags::encoder_stopped`): below the torque of the target slip,
/// so short of the friction peak, the wheel does not lock.
pub(super) const OPEN_LOOP_FRACTION: f64 = 0.8;

impl Core {
    /// The law's command of a braking tick applied: a torque through the actuator inverse
    /// (saturated at 0 and at the largest torque), a duty as it is (saturated at 0 and 1);
    /// the law's report in the outputs; the fallback's integral and schedule continue from
    /// it. An invalid command (`BrakeCommand::is_valid`) is answered by the safe action, the
    /// fixed-gain LQ law of the fallback for this tick, flagged `law_invalid`.
    // inlined on the host (see `Core::supervise`)
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    pub(super) fn apply_law(
        &mut self,
        est: &EstimatorOutput,
        reference: &SlipReference,
        law: &LawOutput,
        mut out: Outputs,
    ) -> Outputs {
        if !law.command.is_valid() {
            out.flags.law_invalid = true;
            return self.fixed_gain_lq(est, reference, out);
        }
        // the fallback continues from what the law reports, where it is a number: a law's
        // report cannot make the fallback's command non-finite
        if let Some(theta) = &law.theta {
            self.fallback_schedule.continue_from(theta);
        }
        if law.integral_s.is_finite() {
            self.fallback_integral.value_s = law.integral_s;
        }
        let tau_max = self.p.estimator.actuator.max_torque_nm();
        let (duty, saturated) = match law.command {
            BrakeCommand::TorqueNm(t) => {
                (self.actuator_inverse(t, tau_max), t >= tau_max || t <= 0.0)
            }
            BrakeCommand::Duty(d) => (d, d == 0.0 || d == 1.0),
        };
        out.flags.saturated = saturated;
        out.flags.clamped |= law.clamped;
        out.flags.gain_held |= law.gain_held;
        Outputs {
            duty,
            torque_cmd_nm: law.torque_cmd_nm,
            torque_ff_nm: law.feedforward_nm,
            gain: law.gain,
            theta: law.theta.unwrap_or([0.0; 6]),
            integral_s: law.integral_s,
            ..out
        }
    }

    /// The LQ law with the fixed gain of `lqr_vertex` and the feedforward at `mu_hat` (the
    /// law of `lqr-fixed`, without its onset governor and slip-rise guard) on the estimated
    /// slip: the fallback's law and the safe action of an invalid command.
    fn fixed_gain_lq(
        &mut self,
        est: &EstimatorOutput,
        reference: &SlipReference,
        out: Outputs,
    ) -> Outputs {
        let tick = self.last_tick.unwrap_or(0);
        let ctx = self.law_context(est, reference, tick, f64::NAN);
        let (mut schedule, mut integral) = (self.fallback_schedule, self.fallback_integral);
        let scheduling = schedule.schedule(&ctx);
        let cmd = lq_torque_nm(&ctx, &scheduling, self.fixed_gain, integral.value_s);
        let saturated = integral.update(&ctx, &cmd);
        (self.fallback_schedule, self.fallback_integral) = (schedule, integral);
        let tau_max = self.p.estimator.actuator.max_torque_nm();
        let mut flags = out.flags;
        flags.saturated = saturated;
        Outputs {
            duty: self.actuator_inverse(cmd.torque_nm, tau_max),
            torque_cmd_nm: cmd.torque_nm,
            torque_ff_nm: cmd.feedforward_nm,
            gain: cmd.gain,
            theta: cmd.theta,
            integral_s: self.fallback_integral.value_s,
            flags,
            ..out
        }
    }

    /// The fallback of a braking tick after a supervision check tripped (`Phase::Fallback`),
    /// for every supervised law; `mu_hat` is held at its last value (the estimate is not
    /// trusted) and no cut-off applies:
    /// * the slip is measured (`Flags::work_implausible`: the speeds' scale, not their ratio,
    ///   is in doubt): the LQ law with the fixed gain of `lqr_vertex` and the feedforward at
    ///   the held `mu_hat`, the law of `LqrFixed`, on the estimated slip;
    /// * the road-wheel encoder stopped (`Flags::encoder_stopped`, no slip measurement): open
    ///   loop, [`OPEN_LOOP_FRACTION`] of the brake torque estimated when it stopped (of
    ///   `tau*(mu_hat)` during the onset), held, and released while the upper encoder shows
    ///   the wheel locked.
    pub(super) fn fallback(&mut self, est: &EstimatorOutput, mut out: Outputs) -> Outputs {
        if !out.flags.encoder_stopped && !estimate_usable(est) {
            out.flags.non_finite = true;
            return out;
        }
        let reference = self.begin_braking_tick(est.slip);
        self.phase = Phase::Fallback;
        let out = Outputs {
            slip_ref: reference.slip,
            mu_hat: self.mu_hat,
            phase: Phase::Fallback,
            ..out
        };
        if out.flags.encoder_stopped {
            // the upper encoder still counts: a locked wheel releases the brake until it turns
            // again (the release/apply cycle of production ABS)
            if self.encoder_stop.upper_locked() && !self.encoder_stop.upper_stopped() {
                return Outputs {
                    duty: 0.0,
                    integral_s: self.fallback_integral.value_s,
                    ..out
                };
            }
            // the torque that held the slip before the counts went wrong (the actuator model's,
            // from the duty, the least of the last ticks: the estimate is already off), or
            // `tau*` during the onset, taken once and held
            let tau = match self.open_loop_torque_nm {
                Some(t) => t,
                None => {
                    let t = if reference.ramp >= 1.0 {
                        self.recent_torque.least_nm()
                    } else {
                        let s = s_of_mu(self.mu_hat).unwrap_or(self.fallback_schedule.last_s());
                        equilibrium_torque_nm(s, self.p.estimator.rig.lever_torque_nm)
                    };
                    let t = if t.is_finite() {
                        OPEN_LOOP_FRACTION * t.max(0.0)
                    } else {
                        0.0
                    };
                    self.open_loop_torque_nm = Some(t);
                    t
                }
            };
            let tau_max = self.p.estimator.actuator.max_torque_nm();
            return Outputs {
                duty: self.actuator_inverse(tau, tau_max),
                torque_cmd_nm: tau,
                torque_ff_nm: tau,
                integral_s: self.fallback_integral.value_s,
                ..out
            };
        }
        self.fixed_gain_lq(est, &reference, out)
    }

    /// Actuator inverse: the duty `b^-1(tau)` of the command clamped to [0, tau_max] (the
    /// static map of `BrakeActuator`, clamped to [0, 1]; inside the dead zone the command
    /// rounds to 0 or to the threshold duty).
    fn actuator_inverse(&self, torque_cmd: f64, tau_max: f64) -> f64 {
        let torque = torque_cmd.clamp(0.0, tau_max);
        self.p.estimator.actuator.duty_for_torque(torque)
    }
}
