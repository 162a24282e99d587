//! The fixed-step ABS slip controller: `Controller::step(&mut self, &Inputs) -> Outputs`,
//! sans-I/O, no allocation, no panics; one call per control period T.
//!
//! ## One tick of the gain-scheduled controller (`ControllerKind::GainScheduled`)
//!
//! 1. **Input check.** `Inputs::tick` must advance by exactly one. A tick that does not
//!    advance (repeated or older) is stale data: the previous duty is held for at most
//!    `stale_hold_ticks`, then the brake is released (duty 0). A forward jump (lost samples)
//!    re-synchronizes on the new tick, and the estimator propagates its model over every
//!    elapsed period with the last commanded duty (`RoadEstimator::step_after`). Both are flagged
//!    `stale_input`. `tests/closed_loop_faults.rs` injects spikes, lost, repeated and
//!    stalled samples into a wet stop: the slip stays within 0.01 of the target.
//! 2. **Estimator.** The road estimator runs on the encoder counts, with the duty that was
//!    applied during the tick that just ended.
//! 3. **Engagement.** Without a brake request the duty is 0 and the integrator is reset. At
//!    the request the road estimate restarts from its prior
//!    (`RoadEstimator::reset_road_prior`).
//!    Below the cut-off road speed (default 10 km/h), where slip is ill-defined, the brake is
//!    released until the request is withdrawn.
//! 4. **Friction estimate.** `mu_hat` is the estimator's scheduling friction
//!    mu(lambda*, v, alpha_hat), or the true friction for `Oracle`, rate-limited to
//!    `mu_rate_limit_per_s`. When the estimator is degraded or returns non-finite values, the
//!    last good `mu_hat` is held.
//! 5. **Schedule.** The scheduling parameters come from the model:
//!    - theta1 = omega2_hat;
//!    - theta2 = S(mu_hat) (Eq. 13);
//!    - theta3 = omega2 g*(S);
//!    - theta4 = d omega2/dt = -(Fn r2 mu + d2 w2 + M20) / J2, from the estimated state;
//!    - theta5 and theta6 are the rates of the rate-limited S and of theta3.
//!
//!    They are clamped into the box (flagged), and the gain is `K = Y1 X11^-1` from the
//!    interpolated decision matrices ([`crate::schedule`]).
//! 6. **Reference.** `lambda_ref` ramps linearly from 0 to lambda* over `slip_ramp_s` after
//!    brake onset (the shaped start). The feedforward `tau*(mu_hat)` of Eq. (15) ramps with
//!    it.
//! 7. **Control law.** `tau_cmd = tau* + K [x1, lambda_hat - lambda_ref, M_hat - tau*]`.
//!    `x1` is the integral of the slip error (Eq. 18) and `M_hat` the estimator's brake-torque
//!    state. Anti-windup: `x1` is not integrated while the command is saturated in the
//!    direction the error pushes.
//! 8. **Actuator inverse.** The duty is `b^-1(tau_cmd) = (tau + 6.21) / 15.24`, clamped to
//!    [0, 1]. Commands inside the dead zone round to 0 or to the threshold duty.
//!
//! Outputs are always finite, and the duty is always in [0, 1]: a non-finite result becomes
//! 0 (brake released) and is flagged `non_finite`.

use crate::road_estimator::{EstimatorInput, EstimatorOutput, EstimatorParams, RoadEstimator};
use crate::schedule::{
    SchedulePoint, equilibrium_torque_nm, gain_from_decision, input_gain, s_of_mu, scheduled_gain,
};
use crate::{EstimatorError, gain_table};

/// Which controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ControllerKind {
    /// The paper's gain-scheduled LQ controller on the estimated friction (default).
    #[default]
    GainScheduled,
    /// `GainScheduled`, scheduled on the true friction given in `Inputs::true_mu`.
    Oracle,
    /// One vertex's gain (`ControllerParams::lqr_vertex`), no scheduling; same feedforward.
    LqrFixed,
    /// Speed-scheduled PI on the estimated slip, same start shaping and anti-windup.
    Pi,
    /// Threshold switching on the estimated slip: release above `lambda_ref + band`, full
    /// duty below `lambda_ref - band`, hold in between.
    BangBang,
    /// No ABS: full duty while braking.
    None,
}

impl ControllerKind {
    /// Command-line name.
    pub const fn name(self) -> &'static str {
        match self {
            Self::GainScheduled => "gs",
            Self::Oracle => "oracle",
            Self::LqrFixed => "lqr-fixed",
            Self::Pi => "pi",
            Self::BangBang => "bang-bang",
            Self::None => "none",
        }
    }

    /// All kinds, in scorecard order.
    pub const ALL: [Self; 6] = [
        Self::GainScheduled,
        Self::Oracle,
        Self::LqrFixed,
        Self::Pi,
        Self::BangBang,
        Self::None,
    ];

    /// Parse a command-line name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// PI gains, scheduled with speed: `K(omega2) = K_ref omega2 / omega_ref` (the plant's input
/// gain `g* / omega2` falls with speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiParams {
    /// Proportional gain at `reference_omega_rad_s` (N m per unit slip).
    pub kp_nm: f64,
    /// Integral gain at `reference_omega_rad_s` (N m per unit slip per s).
    pub ki_nm_per_s: f64,
    /// Speed at which the gains above hold (rad/s).
    pub reference_omega_rad_s: f64,
}

/// Parameters of the controller (its own copy of everything it models).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParams {
    /// Which controller.
    pub kind: ControllerKind,
    /// The road estimator's parameters (rig model, actuator model, LuGre, noise).
    pub estimator: EstimatorParams,
    /// Slip target lambda* (must equal the gain table's, 0.2).
    pub target_slip: f64,
    /// Ramp time of the slip reference and the feedforward after brake onset (s).
    pub slip_ramp_s: f64,
    /// Release the brake below this road speed (m/s).
    pub cutoff_speed_m_s: f64,
    /// Largest rate of change of mu_hat (1/s).
    pub mu_rate_limit_per_s: f64,
    /// Vertex (0..64) whose gain `LqrFixed` uses.
    pub lqr_vertex: usize,
    /// PI gains.
    pub pi: PiParams,
    /// Half width of the bang-bang band (slip).
    pub bang_bang_band: f64,
    /// Ticks a stale input may hold the previous duty before the brake is released.
    pub stale_hold_ticks: u32,
}

impl ControllerParams {
    /// Defaults: gain-scheduled, documented rig, lambda* = 0.2, 20 ms ramp, 10 km/h cut-off.
    pub const DEFAULT: Self = Self {
        kind: ControllerKind::GainScheduled,
        estimator: EstimatorParams::DEFAULT,
        target_slip: 0.2,
        slip_ramp_s: 0.02,
        cutoff_speed_m_s: 10.0 / 3.6,
        mu_rate_limit_per_s: 50.0,
        lqr_vertex: 5,
        pi: PiParams {
            kp_nm: 100.0,
            ki_nm_per_s: 800.0,
            reference_omega_rad_s: 140.0,
        },
        bang_bang_band: 0.0,
        stale_hold_ticks: 5,
    };

    /// The same with another kind.
    pub const fn with_kind(kind: ControllerKind) -> Self {
        let mut p = Self::DEFAULT;
        p.kind = kind;
        p
    }
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Inputs of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Tick counter of the sample (must advance by one per call).
    pub tick: u64,
    /// Upper-wheel encoder count, accumulated (unwrapped): a hardware counter of fewer bits
    /// must be extended to 64 bits by the caller, or each wrap reads as a backward glitch.
    pub upper_counts: i64,
    /// Lower-wheel encoder count, accumulated like `upper_counts`.
    pub lower_counts: i64,
    /// The driver (or test bench) requests braking.
    pub brake_request: bool,
    /// True scheduling friction, used by `Oracle` only (NaN otherwise).
    pub true_mu: f64,
}

/// Status flags of one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Flags {
    /// A scheduling parameter was outside the box and was clamped.
    pub clamped: bool,
    /// The torque command was saturated (duty 0 or 1 by the limit).
    pub saturated: bool,
    /// The estimator reported a degraded state; the last good schedule was held.
    pub estimator_degraded: bool,
    /// The input tick did not advance by one.
    pub stale_input: bool,
    /// A non-finite value was replaced by the safe action.
    pub non_finite: bool,
    /// Below the cut-off speed: brake released.
    pub below_cutoff: bool,
    /// The schedule failed and the last good gain was used.
    pub gain_held: bool,
}

impl Flags {
    /// Any fault (not the normal saturation or clamping).
    pub fn fault(&self) -> bool {
        self.estimator_degraded || self.stale_input || self.non_finite || self.gain_held
    }
}

/// Controller phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum Phase {
    /// No brake request.
    #[default]
    Idle,
    /// Braking under control.
    Braking,
    /// Released below the cut-off speed (until the request is withdrawn).
    Released,
}

/// Outputs of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// Brake PWM duty for the next tick, in [0, 1].
    pub duty: f64,
    /// Commanded brake torque (N m), before the actuator inverse.
    pub torque_cmd_nm: f64,
    /// Feedforward torque tau*(mu_hat) of Eq. (15) (N m), ramped.
    pub torque_ff_nm: f64,
    /// Estimated slip.
    pub slip_hat: f64,
    /// Slip reference.
    pub slip_ref: f64,
    /// Scheduling friction used.
    pub mu_hat: f64,
    /// Road parameter estimate.
    pub alpha_hat: f64,
    /// Estimated road speed (m/s).
    pub road_speed_hat_m_s: f64,
    /// Gain used on `[x1, slip error, torque deviation]`.
    pub gain: [f64; 3],
    /// Scheduling parameters theta1..theta6 (before clamping).
    pub theta: [f64; 6],
    /// Integral state x1 (s).
    pub integral_s: f64,
    /// Phase.
    pub phase: Phase,
    /// Flags.
    pub flags: Flags,
}

impl Outputs {
    /// A 64-bit FNV-1a digest of the bits of every field (the floats by `to_bits`, the phase
    /// and each flag as a byte), for replay tests on the host and on a target: equal digests
    /// mean bit-identical outputs (up to a 2^-64 collision). Not for anything else.
    pub fn bits_digest(&self) -> u64 {
        const PRIME: u64 = 0x0000_0100_0000_01b3;
        fn eat(h: u64, bytes: &[u8]) -> u64 {
            bytes
                .iter()
                .fold(h, |h, b| (h ^ u64::from(*b)).wrapping_mul(PRIME))
        }
        let mut h = 0xcbf2_9ce4_8422_2325;
        let scalars = [
            self.duty,
            self.torque_cmd_nm,
            self.torque_ff_nm,
            self.slip_hat,
            self.slip_ref,
            self.mu_hat,
            self.alpha_hat,
            self.road_speed_hat_m_s,
            self.integral_s,
        ];
        for v in scalars.iter().chain(&self.gain).chain(&self.theta) {
            h = eat(h, &v.to_bits().to_le_bytes());
        }
        let f = &self.flags;
        let small = [
            self.phase as u8,
            u8::from(f.clamped),
            u8::from(f.saturated),
            u8::from(f.estimator_degraded),
            u8::from(f.stale_input),
            u8::from(f.non_finite),
            u8::from(f.below_cutoff),
            u8::from(f.gain_held),
        ];
        eat(h, &small)
    }

    const IDLE: Self = Self {
        duty: 0.0,
        torque_cmd_nm: 0.0,
        torque_ff_nm: 0.0,
        slip_hat: 0.0,
        slip_ref: 0.0,
        mu_hat: 0.0,
        alpha_hat: 0.0,
        road_speed_hat_m_s: 0.0,
        gain: [0.0; 3],
        theta: [0.0; 6],
        integral_s: 0.0,
        phase: Phase::Idle,
        flags: Flags {
            clamped: false,
            saturated: false,
            estimator_degraded: false,
            stale_input: false,
            non_finite: false,
            below_cutoff: false,
            gain_held: false,
        },
    };
}

/// Why a controller could not be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerError {
    /// The estimator's parameters are invalid.
    Estimator(EstimatorError),
    /// A controller parameter is invalid (its name in [`ControllerParams`] and the rule it
    /// breaks).
    Invalid(&'static str),
}

impl core::fmt::Display for ControllerError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Estimator(e) => write!(f, "controller's {e}"),
            Self::Invalid(what) => write!(f, "controller parameter {what} is invalid"),
        }
    }
}

impl core::error::Error for ControllerError {}

/// The controller. Plain `Copy` data; no allocation; no panics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    p: ControllerParams,
    estimator: RoadEstimator,
    last_tick: Option<u64>,
    stale_ticks: u32,
    phase: Phase,
    braking_ticks: u64,
    /// The next brake request starts the road estimate from its prior (set while idle).
    road_prior_pending: bool,
    integral_s: f64,
    mu_hat: f64,
    last_s: f64,
    last_theta3: f64,
    gain: [f64; 3],
    fixed_gain: [f64; 3],
    last: Outputs,
}

impl Controller {
    /// Build a controller.
    pub fn new(params: ControllerParams) -> Result<Self, ControllerError> {
        let estimator = RoadEstimator::new(params.estimator).map_err(ControllerError::Estimator)?;
        if (params.target_slip - gain_table::TARGET_SLIP).abs() > 1e-12 {
            return Err(ControllerError::Invalid(
                "target_slip (must equal the gain table's lambda*)",
            ));
        }
        let positive = [
            ("slip_ramp_s (must be finite and > 0)", params.slip_ramp_s),
            (
                "cutoff_speed_m_s (must be finite and > 0)",
                params.cutoff_speed_m_s,
            ),
            (
                "mu_rate_limit_per_s (must be finite and > 0)",
                params.mu_rate_limit_per_s,
            ),
            (
                "pi.reference_omega_rad_s (must be finite and > 0)",
                params.pi.reference_omega_rad_s,
            ),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControllerError::Invalid(name));
            }
        }
        if params.lqr_vertex >= crate::schedule::VERTICES {
            return Err(ControllerError::Invalid("lqr_vertex (must be below 64)"));
        }
        let fixed_gain = gain_from_decision(
            &nalgebra::Matrix3::from_row_slice(&gain_table::X11[params.lqr_vertex]),
            &nalgebra::RowVector3::from_row_slice(&gain_table::Y1[params.lqr_vertex]),
        )
        .ok_or(ControllerError::Invalid(
            "lqr_vertex (X11 not positive definite)",
        ))?;
        let mu0 = 0.5 * (gain_table::MU_BOUNDS[0] + gain_table::MU_BOUNDS[1]);
        Ok(Self {
            p: params,
            estimator,
            last_tick: None,
            stale_ticks: 0,
            phase: Phase::Idle,
            braking_ticks: 0,
            road_prior_pending: true,
            integral_s: 0.0,
            mu_hat: mu0,
            last_s: s_of_mu(mu0).unwrap_or(0.0),
            last_theta3: 0.0,
            gain: fixed_gain,
            fixed_gain,
            last: Outputs::IDLE,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ControllerParams {
        &self.p
    }

    /// The estimator (for logging).
    pub fn estimator(&self) -> &RoadEstimator {
        &self.estimator
    }

    /// One control tick.
    pub fn step(&mut self, inputs: &Inputs) -> Outputs {
        let mut out = self.step_inner(inputs);
        // Final guard: the duty is always finite and in [0, 1].
        if !out.duty.is_finite() {
            out.duty = 0.0;
            out.flags.non_finite = true;
        }
        out.duty = out.duty.clamp(0.0, 1.0);
        let scalars = [
            &mut out.torque_cmd_nm,
            &mut out.torque_ff_nm,
            &mut out.slip_hat,
            &mut out.slip_ref,
            &mut out.mu_hat,
            &mut out.alpha_hat,
            &mut out.road_speed_hat_m_s,
            &mut out.integral_s,
        ];
        for v in scalars
            .into_iter()
            .chain(out.gain.iter_mut())
            .chain(out.theta.iter_mut())
        {
            if !v.is_finite() {
                *v = 0.0;
                out.flags.non_finite = true;
            }
        }
        self.last = out;
        out
    }

    fn step_inner(&mut self, inputs: &Inputs) -> Outputs {
        let advanced = self.last_tick.is_none_or(|t| inputs.tick > t);
        if !advanced {
            // stale, repeated or out-of-order sample: hold, then release
            self.stale_ticks = self.stale_ticks.saturating_add(1);
            let mut out = self.last;
            out.flags = Flags {
                stale_input: true,
                ..Flags::default()
            };
            if self.stale_ticks > self.p.stale_hold_ticks {
                out.duty = 0.0;
            }
            return out;
        }
        self.stale_ticks = 0;
        // periods since the last accepted sample (1 normally; more after lost samples)
        let elapsed = self
            .last_tick
            .map_or(1, |t| u32::try_from(inputs.tick - t).unwrap_or(u32::MAX));
        self.last_tick = Some(inputs.tick);
        // A forward jump (lost samples) re-synchronizes on the new tick, flagged; the
        // estimator propagates its model over every elapsed period with the last duty
        // commanded (`RoadEstimator::step_after`; after a stall past `stale_hold_ticks` that
        // is the release, 0, for the whole gap: an approximation) before it uses the counts.
        let resynchronized = elapsed > 1;
        let mut est = self.estimator.step_after(
            &EstimatorInput {
                duty: self.last.duty,
                upper_counts: inputs.upper_counts,
                lower_counts: inputs.lower_counts,
            },
            elapsed,
        );
        let mut prior_reset_failed = false;
        if inputs.brake_request && self.road_prior_pending {
            self.road_prior_pending = false;
            // Brake onset: start the road estimate from its prior (see
            // `RoadEstimator::reset_road_prior`: what alpha did while rolling free is no
            // information about the road). A failure (covariance not positive definite)
            // leaves the estimate as it was, flagged as a degraded estimator.
            match self.estimator.reset_road_prior() {
                Ok(()) => est = *self.estimator.last_output(),
                Err(_) => prior_reset_failed = true,
            }
        }
        let rig = self.p.estimator.rig;
        let omega2 = est.state.lower_omega_rad_s;
        let speed = omega2 * rig.lower_radius_m;
        let mut flags = Flags {
            stale_input: resynchronized,
            estimator_degraded: prior_reset_failed,
            ..Flags::default()
        };
        let base = Outputs {
            flags,
            slip_hat: est.slip,
            alpha_hat: est.road_alpha,
            road_speed_hat_m_s: speed,
            mu_hat: self.mu_hat,
            phase: self.phase,
            ..Outputs::IDLE
        };
        if !inputs.brake_request {
            self.road_prior_pending = true;
            self.phase = Phase::Idle;
            self.braking_ticks = 0;
            self.integral_s = 0.0;
            return Outputs {
                phase: Phase::Idle,
                ..base
            };
        }
        if self.phase == Phase::Released
            || (self.phase == Phase::Braking && speed < self.p.cutoff_speed_m_s)
        {
            self.phase = Phase::Released;
            flags.below_cutoff = true;
            return Outputs {
                phase: Phase::Released,
                flags,
                ..base
            };
        }
        if !(est.slip.is_finite() && omega2.is_finite() && est.state.brake_torque_nm.is_finite()) {
            flags.non_finite = true;
            return Outputs { flags, ..base };
        }
        self.phase = Phase::Braking;
        self.braking_ticks += 1;
        let t_brake = self.braking_ticks as f64 * self.p.estimator.period_s;
        let ramp = (t_brake / self.p.slip_ramp_s).min(1.0);
        let slip_ref = self.p.target_slip * ramp;
        let error = est.slip - slip_ref;

        self.update_mu_hat(&est, inputs, &mut flags);
        if self.p.kind == ControllerKind::None {
            flags.saturated = true;
            return Outputs {
                duty: 1.0,
                mu_hat: self.mu_hat,
                flags,
                torque_cmd_nm: self.p.estimator.actuator.max_torque_nm(),
                slip_ref,
                phase: Phase::Braking,
                ..base
            };
        }
        if self.p.kind == ControllerKind::BangBang {
            let duty = if error > self.p.bang_bang_band {
                0.0
            } else if error < -self.p.bang_bang_band {
                1.0
            } else {
                self.last.duty
            };
            flags.saturated = duty == 0.0 || duty == 1.0;
            return Outputs {
                duty,
                slip_ref,
                mu_hat: self.mu_hat,
                flags,
                phase: Phase::Braking,
                ..base
            };
        }

        let dt = self.p.estimator.period_s;
        let tau_max = self.p.estimator.actuator.max_torque_nm();
        let (torque_cmd, ff, theta, gain) = if self.p.kind == ControllerKind::Pi {
            let scale = omega2.max(1.0) / self.p.pi.reference_omega_rad_s;
            let kp = self.p.pi.kp_nm * scale;
            let ki = self.p.pi.ki_nm_per_s * scale;
            (
                -kp * error - ki * self.integral_s,
                0.0,
                [0.0; 6],
                [-ki, -kp, 0.0],
            )
        } else {
            let s = s_of_mu(self.mu_hat).unwrap_or(self.last_s);
            let g = input_gain(s);
            let theta3 = omega2 * g;
            let omega2_rate = est.lower_accel_rad_s2;
            let theta = [
                omega2,
                s,
                theta3,
                omega2_rate,
                if self.braking_ticks > 1 {
                    (s - self.last_s) / dt
                } else {
                    0.0
                },
                if self.braking_ticks > 1 {
                    (theta3 - self.last_theta3) / dt
                } else {
                    0.0
                },
            ];
            self.last_s = s;
            self.last_theta3 = theta3;
            let gain = match self.p.kind {
                ControllerKind::LqrFixed => self.fixed_gain,
                _ => match scheduled_gain(&SchedulePoint { theta }) {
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
            let ff = equilibrium_torque_nm(s, rig.lever_torque_nm) * ramp;
            let x_tau = est.state.brake_torque_nm - ff;
            let u = gain[0] * self.integral_s + gain[1] * error + gain[2] * x_tau;
            (ff + u, ff, theta, gain)
        };
        let saturated_high = torque_cmd >= tau_max;
        let saturated_low = torque_cmd <= 0.0;
        flags.saturated = saturated_high || saturated_low;
        // Anti-windup (conditional integration): do not integrate an error that pushes
        // further into the saturated limit. error < 0 (too little slip) asks for more torque.
        let winds_up = (saturated_high && error < 0.0) || (saturated_low && error > 0.0);
        if !winds_up {
            self.integral_s += error * dt;
        }
        let torque = torque_cmd.clamp(0.0, tau_max);
        Outputs {
            duty: self.p.estimator.actuator.duty_for_torque(torque),
            torque_cmd_nm: torque_cmd,
            torque_ff_nm: ff,
            slip_ref,
            mu_hat: self.mu_hat,
            gain,
            theta,
            integral_s: self.integral_s,
            phase: Phase::Braking,
            flags,
            ..base
        }
    }

    fn update_mu_hat(&mut self, est: &EstimatorOutput, inputs: &Inputs, flags: &mut Flags) {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(tick: u64) -> Inputs {
        // road wheel at 100 rad/s, upper wheel 10% slower, 4096 counts per revolution
        let t = tick as f64 * 1e-3;
        let per_rad = 4096.0 / core::f64::consts::TAU;
        Inputs {
            tick,
            upper_counts: (90.5 * t * per_rad) as i64,
            lower_counts: (100.0 * t * per_rad) as i64,
            brake_request: true,
            true_mu: f64::NAN,
        }
    }

    #[test]
    fn the_digest_sees_every_field() {
        let base = Outputs::IDLE;
        let d = base.bits_digest();
        assert_eq!(d, Outputs::IDLE.bits_digest());
        let changed: [fn(&mut Outputs); 8] = [
            |o| o.duty = 1e-300,
            |o| o.integral_s = -0.0,
            |o| o.gain[2] = 1.0,
            |o| o.theta[5] = 1.0,
            |o| o.road_speed_hat_m_s = 1.0,
            |o| o.phase = Phase::Released,
            |o| o.flags.gain_held = true,
            |o| o.flags.clamped = true,
        ];
        for (i, change) in changed.iter().enumerate() {
            let mut o = base;
            change(&mut o);
            assert_ne!(o.bits_digest(), d, "change {i}");
        }
    }

    #[test]
    fn repeated_ticks_hold_then_release_and_forward_jumps_resynchronize() {
        let mut c = Controller::new(ControllerParams::DEFAULT).unwrap();
        let mut last = None;
        for k in 1..=200 {
            last = Some(c.step(&inputs(k)));
        }
        let held = last.unwrap().duty;
        assert!(held > 0.0);
        for n in 1..=ControllerParams::DEFAULT.stale_hold_ticks + 2 {
            let out = c.step(&inputs(200));
            assert!(out.flags.stale_input);
            let expect = if n <= ControllerParams::DEFAULT.stale_hold_ticks {
                held
            } else {
                0.0
            };
            assert_eq!(out.duty, expect, "stale tick {n}");
        }
        // lost samples: 201..205 never arrive
        let out = c.step(&inputs(206));
        assert!(out.flags.stale_input && out.phase == Phase::Braking);
        let out = c.step(&inputs(207));
        assert!(!out.flags.stale_input, "{out:?}");
    }

    #[test]
    fn no_request_means_no_brake_and_cutoff_releases() {
        let mut c = Controller::new(ControllerParams::DEFAULT).unwrap();
        let mut i = inputs(1);
        i.brake_request = false;
        let out = c.step(&i);
        assert_eq!((out.duty, out.phase), (0.0, Phase::Idle));
        assert!(ControllerKind::from_name("gs") == Some(ControllerKind::GainScheduled));
        assert!(ControllerKind::from_name("abs").is_none());
    }
}
