//! The control laws of a braking tick, one function each, then what the torque laws share:
//! the anti-windup and the actuator inverse.

use super::engagement::SlipReference;
use super::{Controller, ControllerKind, Flags, Outputs};
use crate::road_estimator::EstimatorOutput;
use crate::schedule::equilibrium_torque_nm;

/// What a torque law (LQ or PI) commands, before saturation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct TorqueCommand {
    /// `tau_cmd` (N m).
    pub(super) torque_nm: f64,
    /// Its feedforward part (N m; 0 for PI).
    pub(super) feedforward_nm: f64,
    /// The scheduling parameters used (0 for PI).
    pub(super) theta: [f64; 6],
    /// The gain on `[x1, slip error, torque deviation]`.
    pub(super) gain: [f64; 3],
}

impl Controller {
    /// The law of `ControllerKind` on a braking tick. `out` carries the estimate, the
    /// reference and the flags so far; the law fills in the command.
    pub(super) fn control_law(
        &mut self,
        est: &EstimatorOutput,
        reference: &SlipReference,
        mut out: Outputs,
    ) -> Outputs {
        match self.p.kind {
            ControllerKind::None => self.full_brake(out),
            ControllerKind::BangBang => self.bang_bang(reference.error, out),
            ControllerKind::Pi => {
                let cmd = self.pi_law(est.state.lower_omega_rad_s, reference.error);
                self.actuate(&cmd, reference.error, out)
            }
            ControllerKind::GainScheduled | ControllerKind::Oracle | ControllerKind::LqrFixed => {
                let cmd = self.lq_law(est, reference, &mut out.flags);
                self.actuate(&cmd, reference.error, out)
            }
        }
    }

    /// No ABS: full duty (the torque limit) while braking.
    fn full_brake(&self, mut out: Outputs) -> Outputs {
        out.flags.saturated = true;
        Outputs {
            duty: 1.0,
            torque_cmd_nm: self.p.estimator.actuator.max_torque_nm(),
            ..out
        }
    }

    /// Threshold switching on the slip error: release above the band, full duty below it,
    /// hold the last duty inside it.
    fn bang_bang(&self, error: f64, mut out: Outputs) -> Outputs {
        let duty = if error > self.p.bang_bang_band {
            0.0
        } else if error < -self.p.bang_bang_band {
            1.0
        } else {
            self.last.duty
        };
        out.flags.saturated = duty == 0.0 || duty == 1.0;
        Outputs { duty, ..out }
    }

    /// PI on the slip error, its gains scheduled with the road-wheel speed (`PiParams`; at
    /// least 1 rad/s, so that the gains do not vanish at a stop).
    fn pi_law(&self, omega2: f64, error: f64) -> TorqueCommand {
        let scale = omega2.max(1.0) / self.p.pi.reference_omega_rad_s;
        let kp = self.p.pi.kp_nm * scale;
        let ki = self.p.pi.ki_nm_per_s * scale;
        TorqueCommand {
            torque_nm: -kp * error - ki * self.integral_s,
            feedforward_nm: 0.0,
            theta: [0.0; 6],
            gain: [-ki, -kp, 0.0],
        }
    }

    /// The LQ law with feedforward (gain-scheduled, oracle, fixed vertex):
    /// `tau_cmd = tau* + K [x1, lambda_hat - lambda_ref, M_hat - tau*]`, where `tau*(mu_hat)`
    /// is the equilibrium torque of Eq. (15) ramped like the reference, `x1` the integral of
    /// the slip error (Eq. 18) and `M_hat` the estimator's brake-torque state.
    fn lq_law(
        &mut self,
        est: &EstimatorOutput,
        reference: &SlipReference,
        flags: &mut Flags,
    ) -> TorqueCommand {
        let scheduling = self.scheduling(est);
        let gain = self.lq_gain(&scheduling.theta, flags);
        let ff = equilibrium_torque_nm(scheduling.s, self.p.estimator.rig.lever_torque_nm)
            * reference.ramp;
        let x_tau = est.state.brake_torque_nm - ff;
        let u = gain[0] * self.integral_s + gain[1] * reference.error + gain[2] * x_tau;
        TorqueCommand {
            torque_nm: ff + u,
            feedforward_nm: ff,
            theta: scheduling.theta,
            gain,
        }
    }

    /// What the torque laws share: the command is flagged if saturated, the slip error
    /// integrated unless that winds up, and the duty is the actuator inverse of the command.
    fn actuate(&mut self, cmd: &TorqueCommand, error: f64, mut out: Outputs) -> Outputs {
        let tau_max = self.p.estimator.actuator.max_torque_nm();
        out.flags.saturated = self.integrate_unless_winding_up(cmd.torque_nm, tau_max, error);
        Outputs {
            duty: self.actuator_inverse(cmd.torque_nm, tau_max),
            torque_cmd_nm: cmd.torque_nm,
            torque_ff_nm: cmd.feedforward_nm,
            gain: cmd.gain,
            theta: cmd.theta,
            integral_s: self.integral_s,
            ..out
        }
    }

    /// Anti-windup by conditional integration: `x1` (Eq. 18) integrates the slip error
    /// except while the command is saturated in the direction the error pushes (error < 0,
    /// too little slip, asks for more torque). Returns whether the command is saturated.
    fn integrate_unless_winding_up(&mut self, torque_cmd: f64, tau_max: f64, error: f64) -> bool {
        let saturated_high = torque_cmd >= tau_max;
        let saturated_low = torque_cmd <= 0.0;
        let winds_up = (saturated_high && error < 0.0) || (saturated_low && error > 0.0);
        if !winds_up {
            self.integral_s += error * self.p.estimator.period_s;
        }
        saturated_high || saturated_low
    }

    /// Actuator inverse: the duty `b^-1(tau)` of the command clamped to [0, tau_max] (the
    /// static map of `BrakeActuator`, clamped to [0, 1]; inside the dead zone the command
    /// rounds to 0 or to the threshold duty).
    fn actuator_inverse(&self, torque_cmd: f64, tau_max: f64) -> f64 {
        let torque = torque_cmd.clamp(0.0, tau_max);
        self.p.estimator.actuator.duty_for_torque(torque)
    }
}
