//! The control laws of a braking tick, one function each, then what the torque laws share:
//! the anti-windup and the actuator inverse.

use super::engagement::{SlipReference, estimate_usable};
use super::{Controller, ControllerKind, Flags, Outputs, Phase};
use crate::road_estimator::EstimatorOutput;
use crate::schedule::{equilibrium_torque_nm, s_of_mu};

/// Fraction of the brake torque that held the slip (or of the equilibrium torque
/// `tau*(mu_hat)` of Eq. 15 during the onset) that the open-loop fallback holds when the
/// slip cannot be measured (`Flags::encoder_stopped`): below the torque of the target slip,
/// so short of the friction peak, the wheel does not lock.
pub(super) const OPEN_LOOP_FRACTION: f64 = 0.8;

/// Longest onset the onset governor watches (s from brake onset).
pub(super) const ONSET_MAX_S: f64 = 0.25;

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
    /// The onset governor limited the command (the integral holds).
    pub(super) governed: bool,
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
                let cmd = self.lq_law(est, reference, &mut out.flags, false);
                let cmd = self.govern_onset(est, cmd);
                let cmd = self.guard_slip_rise(est, reference, cmd);
                self.actuate(&cmd, reference.error, out)
            }
        }
    }

    /// The onset governor (issue 13: an onset robust to the actuator's lag). Until the
    /// estimated slip first reaches lambda* (at most [`ONSET_MAX_S`]), the command is
    /// limited to the feedforward `tau*` of Eq. (15) (the integral holds) whenever the brake
    /// impulse still pending above `tau*` would by itself carry the slip past lambda*. A
    /// first-order lag delivers all the impulse it is commanded, so the impulse pending if
    /// the command went to 0 is `P` = the commanded impulse less the delivered one
    /// (`BrakeWorkCheck::pending_nm_s`), for any lag: `P = M / c31`. With the command at
    /// `tau*` the part above it is `P (1 - tau* / M)`, with `M` bounded by the slow and the
    /// fast actuator model (`BrakeWorkCheck::torque_bound_nm`). That excess `E` turns the
    /// upper wheel down by `E / J1` (Eq. 5), i.e. the slip of Eq. (7) up by
    /// `r1 E / (J1 r2 w2)`. A slower brake has more impulse pending and is governed earlier.
    fn govern_onset(&mut self, est: &EstimatorOutput, mut cmd: TorqueCommand) -> TorqueCommand {
        if !self.onset {
            return cmd;
        }
        let t_brake = self.braking_ticks as f64 * self.p.estimator.period_s;
        if est.slip >= self.p.target_slip || t_brake > ONSET_MAX_S {
            self.onset = false;
            return cmd;
        }
        let r = &self.p.estimator.rig;
        let w2 = est.state.lower_omega_rad_s;
        // where `tau*` is beyond the brake (dry) lambda* is out of reach: nothing to overshoot
        if w2.is_nan()
            || w2 <= 1.0
            || cmd.feedforward_nm >= self.p.estimator.actuator.max_torque_nm()
        {
            return cmd;
        }
        // the torque that holds the slip where it is (Eq. 5 at constant slip): the tire's
        // torque on the upper wheel, `Fn r1 mu` of the estimated state, plus what turns the
        // wheel down with the road wheel, `J1 (r2 / r1) |dw2/dt|`; and at most `tau*`
        let hold_nm = est.normal_force_n * r.upper_radius_m * est.instantaneous_mu
            + r.upper_inertia_kg_m2 * r.lower_radius_m / r.upper_radius_m
                * est.lower_accel_rad_s2.abs();
        let hold_nm = if hold_nm.is_finite() {
            cmd.feedforward_nm.min(hold_nm.max(0.0))
        } else {
            cmd.feedforward_nm
        };
        let torque_nm = self.work_check.torque_bound_nm();
        if torque_nm.is_nan() || torque_nm <= hold_nm || cmd.torque_nm <= hold_nm {
            return cmd;
        }
        let excess_nm_s = self.work_check.pending_nm_s() * (1.0 - hold_nm / torque_nm);
        let pending_slip =
            r.upper_radius_m * excess_nm_s / (r.upper_inertia_kg_m2 * r.lower_radius_m * w2);
        if est.slip + pending_slip >= self.p.target_slip {
            cmd.torque_nm = hold_nm;
            cmd.governed = true;
        }
        cmd
    }

    /// The slip-rise guard (`slip_rise`): the release while the slip, extrapolated over the
    /// actuator's time constant, rises past `lambda_ref`.
    fn guard_slip_rise(
        &mut self,
        est: &EstimatorOutput,
        reference: &SlipReference,
        mut cmd: TorqueCommand,
    ) -> TorqueCommand {
        let period_s = self.p.estimator.period_s;
        let horizon_s = 1.0 / self.p.estimator.actuator.rate_per_s;
        let road_speed_m_s = est.state.lower_omega_rad_s * self.p.estimator.rig.lower_radius_m;
        let rising = self.slip_rise.update(
            est.slip,
            road_speed_m_s,
            reference.slip,
            period_s,
            horizon_s,
        );
        let active = !self.onset && cmd.torque_nm > 0.0;
        if self
            .slip_rise
            .releases(rising, self.last.duty >= 1.0, active)
        {
            cmd.torque_nm = 0.0;
            cmd.governed = true;
        }
        cmd
    }

    /// The fallback of a braking tick after a supervision check tripped (`Phase::Fallback`),
    /// for every kind but `None`; `mu_hat` is held at its last value (the estimate is not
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
                    integral_s: self.integral_s,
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
                        let s = s_of_mu(self.mu_hat).unwrap_or(self.last_s);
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
                integral_s: self.integral_s,
                ..out
            };
        }
        let mut flags = out.flags;
        let cmd = self.lq_law(est, &reference, &mut flags, true);
        self.actuate(&cmd, reference.error, Outputs { flags, ..out })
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
            governed: false,
        }
    }

    /// The LQ law with feedforward (gain-scheduled, oracle, fixed vertex):
    /// `tau_cmd = tau* + K [x1, lambda_hat - lambda_ref, M_hat - tau*]`, where `tau*(mu_hat)`
    /// is the equilibrium torque of Eq. (15) ramped like the reference, `x1` the integral of
    /// the slip error (Eq. 18) and `M_hat` the estimator's brake-torque state. `fixed`: the
    /// gain of `lqr_vertex`, whatever the kind (the fallback).
    fn lq_law(
        &mut self,
        est: &EstimatorOutput,
        reference: &SlipReference,
        flags: &mut Flags,
        fixed: bool,
    ) -> TorqueCommand {
        let scheduling = self.scheduling(est);
        let gain = if fixed {
            self.fixed_gain
        } else {
            self.lq_gain(&scheduling.theta, flags)
        };
        let ff = equilibrium_torque_nm(scheduling.s, self.p.estimator.rig.lever_torque_nm)
            * reference.ramp;
        let x_tau = est.state.brake_torque_nm - ff;
        let u = gain[0] * self.integral_s + gain[1] * reference.error + gain[2] * x_tau;
        TorqueCommand {
            torque_nm: ff + u,
            feedforward_nm: ff,
            theta: scheduling.theta,
            gain,
            governed: false,
        }
    }

    /// What the torque laws share: the command is flagged if saturated, the slip error
    /// integrated unless that winds up, and the duty is the actuator inverse of the command.
    fn actuate(&mut self, cmd: &TorqueCommand, error: f64, mut out: Outputs) -> Outputs {
        let tau_max = self.p.estimator.actuator.max_torque_nm();
        out.flags.saturated = if cmd.governed {
            cmd.torque_nm >= tau_max || cmd.torque_nm <= 0.0
        } else {
            self.integrate_unless_winding_up(cmd.torque_nm, tau_max, error)
        };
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
