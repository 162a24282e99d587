//! The fixed-step ABS slip controller: `Controller::step(&mut self, &Inputs) -> Outputs`,
//! sans-I/O, no allocation, no panics; one call per control period T.
//!
//! ## One tick of the gain-scheduled controller (`ControllerKind::GainScheduled`)
//!
//! `Controller::step` runs these stages in order; each is one function below (or in the
//! submodule named).
//!
//! 1. **Input check** (`input_check`). `Inputs::tick` must advance by exactly one. A tick
//!    that does not advance (repeated or older) is stale data: the previous duty is held for
//!    at most `stale_hold_ticks`, then the brake is released (duty 0). A forward jump (lost
//!    samples) re-synchronizes on the new tick, and the estimator propagates its model over
//!    every elapsed period with the last commanded duty (`RoadEstimator::step_after`). Both
//!    are flagged `stale_input`.
//! 2. **Estimator.** The road estimator runs on the encoder counts, with the duty that was
//!    applied during the tick that just ended.
//!    **Supervision** (`supervision`, restarted at the request): the brake-work check (the
//!    brake impulse the estimated speeds show, from the wheels' angular momentum, against the
//!    commanded duty through the actuator model with the slowest and fastest lag of the spec)
//!    the encoder-stop check (an encoder's counts stand still while its wheel must turn) and
//!    the count-rate checks (`count_rate`: an encoder's count rate steps faster than its
//!    wheel can change speed). A check that trips is flagged (`Flags::work_implausible`,
//!    `Flags::encoder_stopped`) and latched until the request is withdrawn.
//! 3. **Engagement** (`engagement`). Without a brake request the duty is 0 and the
//!    integrator is reset. At the request the road estimate restarts from its prior
//!    (`RoadEstimator::reset_road_prior`). Below the cut-off road speed (default 10 km/h),
//!    where slip is ill-defined, the brake is released until the request is withdrawn; but
//!    only once the brake-work check has verified the speed estimate. After a check tripped
//!    the fallback brakes instead (`Phase::Fallback`, `laws`): the fixed-gain LQ law on the
//!    estimated slip, or open loop at a fraction of `tau*` without a road-wheel encoder, and
//!    no cut-off: a wrong speed estimate never releases the brake for good.
//! 4. **Friction estimate** (`scheduling`). `mu_hat` is the estimator's scheduling friction
//!    mu(lambda*, v, alpha_hat), or the true friction for `Oracle`, rate-limited to
//!    `mu_rate_limit_per_s`. When the estimator is degraded or returns non-finite values, the
//!    last good `mu_hat` is held.
//! 5. **Schedule** (`scheduling`). The scheduling parameters come from the model:
//!    - theta1 = omega2_hat;
//!    - theta2 = S(mu_hat) (Eq. 13);
//!    - theta3 = omega2 g*(S);
//!    - theta4 = d omega2/dt = -(Fn r2 mu + d2 w2 + M20) / J2, from the estimated state;
//!    - theta5 and theta6 are the rates of the rate-limited S and of theta3.
//!
//!    They are clamped into the box (flagged), and the gain is `K = Y1 X11^-1` from the
//!    interpolated decision matrices ([`crate::schedule`]).
//! 6. **Reference** (`engagement`). `lambda_ref` ramps linearly from 0 to lambda* over
//!    `slip_ramp_s` after brake onset (the shaped start). The feedforward `tau*(mu_hat)` of
//!    Eq. (15) ramps with it.
//! 7. **Control law** (`laws`). `tau_cmd = tau* + K [x1, lambda_hat - lambda_ref, M_hat -
//!    tau*]`. `x1` is the integral of the slip error (Eq. 18) and `M_hat` the estimator's
//!    brake-torque state. Anti-windup: `x1` is not integrated while the command is saturated
//!    in the direction the error pushes. `Oracle` and `LqrFixed` share this law with another
//!    friction or a fixed gain; `Pi`, `BangBang` and `None` have their own. Until the slip
//!    first reaches lambda*, the onset governor of the LQ laws holds the command at the
//!    torque that keeps the slip where it is while the brake impulse still pending
//!    (commanded less delivered, the same for any actuator lag) would carry it past. After
//!    the onset, while the brake is at full duty, the slip-rise guard (`slip_rise`) releases
//!    it for as long as the slip rises fast enough to pass lambda* within the actuator's time
//!    constant: a road turning icy under a saturated brake (the friction estimate lags).
//! 8. **Actuator inverse** (`laws`). The duty is `b^-1(tau_cmd) = (tau + offset) / gain` of
//!    the estimator's actuator model, clamped to [0, 1]. Commands inside the dead zone round to 0 or to the threshold duty.
//!
//! Outputs are always finite, and the duty is always in [0, 1]: a non-finite result becomes
//! 0 (brake released) and is flagged `non_finite`.

mod brake_follow;
mod count_rate;
mod engagement;
mod input_check;
mod laws;
mod outputs;
mod params;
mod radius_calibration;
mod scheduling;
mod slip_rise;
mod supervision;

pub use input_check::Inputs;
pub use outputs::{Flags, Outputs, Phase};
pub use params::{ControllerError, ControllerKind, ControllerParams, PiParams};

use brake_follow::{BrakeFollowCheck, BrakeTick};
use count_rate::{CountRateCheck, Wheel, accel_bound_rad_s2};
use engagement::{Engagement, estimate_usable};
use input_check::TickCheck;
use radius_calibration::RadiusCalibration;
use slip_rise::SlipRiseGuard;
use supervision::{BrakeWorkCheck, EncoderStopCheck, RecentTorque};

use crate::gain_table;
use crate::road_estimator::{EstimatorInput, EstimatorOutput, RoadEstimator};
use crate::schedule::{gain_from_decision, s_of_mu};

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
    /// The wheels' radius ratio measured while rolling free (`radius_calibration`).
    calibration: RadiusCalibration,
    /// Supervision (`supervision`): the brake-work and encoder-stop checks.
    work_check: BrakeWorkCheck,
    encoder_stop: EncoderStopCheck,
    /// The count-rate checks of the upper and the road-wheel encoder (`count_rate`).
    upper_rate: CountRateCheck,
    lower_rate: CountRateCheck,
    /// The actuator model's torque of the last ticks (the open-loop fallback's torque).
    recent_torque: RecentTorque,
    /// The brake-follow check (`brake_follow`).
    brake_follow: BrakeFollowCheck,
    /// The onset of a brake application: until the estimated slip first reaches lambda*
    /// (the onset governor of `laws`).
    onset: bool,
    /// The slip-rise guard of the LQ laws (`slip_rise`).
    slip_rise: SlipRiseGuard,
    /// The torque the open-loop fallback holds, once taken (`laws`).
    open_loop_torque_nm: Option<f64>,
    last: Outputs,
}

impl Controller {
    /// Build a controller.
    pub fn new(params: ControllerParams) -> Result<Self, ControllerError> {
        let estimator = RoadEstimator::new(params.estimator).map_err(ControllerError::Estimator)?;
        params.validate()?;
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
            calibration: RadiusCalibration::default(),
            work_check: BrakeWorkCheck::for_estimator(&params.estimator),
            encoder_stop: EncoderStopCheck::default(),
            upper_rate: CountRateCheck::default(),
            lower_rate: CountRateCheck::default(),
            recent_torque: RecentTorque::default(),
            brake_follow: BrakeFollowCheck::default(),
            onset: true,
            slip_rise: SlipRiseGuard::default(),
            open_loop_torque_nm: None,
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
        let out = self.step_inner(inputs).made_safe();
        self.last = out;
        out
    }

    /// The stages of a tick (module docs), up to the final guard of `step`.
    fn step_inner(&mut self, inputs: &Inputs) -> Outputs {
        let elapsed = match self.check_tick(inputs.tick) {
            TickCheck::Stale => return self.hold_stale(),
            TickCheck::Advanced { elapsed } => elapsed,
        };
        self.calibration.update(
            !inputs.brake_request,
            inputs.upper_counts,
            inputs.lower_counts,
        );
        let mut est = self.run_estimator(inputs, elapsed);
        let supervision = self.supervise(inputs, elapsed, &est);
        let prior_reset_failed = self.reset_road_prior_at_onset(inputs.brake_request, &mut est);
        let mut out = self.estimate_outputs(
            &est,
            Flags {
                // a forward jump (lost samples) re-synchronized on the new tick
                stale_input: elapsed > 1,
                estimator_degraded: prior_reset_failed,
                ..supervision
            },
        );
        let trusted = !(supervision.work_implausible || supervision.encoder_stopped);
        match self.engage(inputs.brake_request, out.road_speed_hat_m_s, trusted) {
            Engagement::Idle => {
                return Outputs {
                    phase: Phase::Idle,
                    ..out
                };
            }
            Engagement::Released => {
                out.flags.below_cutoff = true;
                return Outputs {
                    phase: Phase::Released,
                    ..out
                };
            }
            Engagement::Braking => {}
            Engagement::Fallback => return self.fallback(&est, out),
        }
        if !estimate_usable(&est) {
            out.flags.non_finite = true;
            return out;
        }
        let reference = self.begin_braking_tick(est.slip);
        self.update_mu_hat(&est, inputs, &mut out.flags);
        let out = Outputs {
            slip_ref: reference.slip,
            mu_hat: self.mu_hat,
            phase: Phase::Braking,
            ..out
        };
        self.control_law(&est, &reference, out)
    }

    /// Supervision stage (`supervision`): the checks restart at brake onset and see every
    /// accepted tick; the flags of those that tripped (none for `ControllerKind::None`,
    /// which brakes fully whatever the estimate).
    fn supervise(&mut self, inputs: &Inputs, elapsed: u32, est: &EstimatorOutput) -> Flags {
        if inputs.brake_request && self.road_prior_pending {
            self.work_check.reset();
            self.encoder_stop.reset();
            self.upper_rate.reset();
            self.lower_rate.reset();
            self.brake_follow.reset();
            self.open_loop_torque_nm = None;
        }
        let work = self
            .work_check
            .update(self.last.duty, elapsed, est, inputs.brake_request);
        self.recent_torque.update(self.work_check.torque_model_nm());
        let was_fast = self.last.road_speed_hat_m_s > self.p.cutoff_speed_m_s;
        let judge = was_fast && inputs.brake_request;
        let [upper_accel, lower_accel] = self.accel_bounds_counts(est.normal_force_n);
        let rates = self
            .upper_rate
            .update(inputs.upper_counts, elapsed, upper_accel, judge)
            | self
                .lower_rate
                .update(inputs.lower_counts, elapsed, lower_accel, judge);
        let stopped = self.encoder_stop.update(
            (inputs.upper_counts, inputs.lower_counts),
            elapsed,
            judge,
            (self.upper_rate.rate_counts_per_tick(), upper_accel),
        );
        let follow = inputs.brake_request
            && self.brake_follow.update(
                &BrakeTick {
                    duty: self.last.duty,
                    model_least_nm: self.work_check.torque_least_nm(),
                    model_largest_nm: self.work_check.torque_bound_nm(),
                    delivered_nm: self.work_check.last_delivered_nm(),
                    locked_at_speed: judge
                        && self.encoder_stop.upper_locked()
                        && !self.encoder_stop.upper_stopped(),
                    wheel_turning: !self.encoder_stop.upper_locked()
                        && est.slip < brake_follow::TURNING_SLIP,
                    past_onset: self.work_check.window_over(),
                },
                &self.p.estimator.actuator,
            );
        let supervised = inputs.brake_request && self.p.kind != ControllerKind::None;
        Flags {
            work_implausible: (work || follow) && supervised,
            encoder_stopped: (stopped || rates) && supervised,
            ..Flags::default()
        }
    }

    /// The largest accelerations of the upper and the road wheel (`count_rate`) at the normal
    /// force `normal_force_n` (N), in encoder counts per tick^2 (NaN if it is not finite).
    fn accel_bounds_counts(&self, normal_force_n: f64) -> [f64; 2] {
        let p = &self.p.estimator;
        let to_counts =
            p.period_s * p.period_s * f64::from(p.encoder_counts_per_rev) / core::f64::consts::TAU;
        [Wheel::Upper, Wheel::Lower]
            .map(|w| accel_bound_rad_s2(w, &p.rig, &p.actuator, normal_force_n) * to_counts)
    }

    /// Estimator stage: the road estimator steps on the new counts with the duty applied
    /// over the tick that just ended. After lost samples it propagates its model over every
    /// elapsed period with that last duty before it uses the counts (after a stall past
    /// `stale_hold_ticks` that is the release, 0, for the whole gap: an approximation), so
    /// the count step of the gap is not read as a change of speed.
    fn run_estimator(&mut self, inputs: &Inputs, elapsed: u32) -> EstimatorOutput {
        self.estimator.step_after(
            &EstimatorInput {
                duty: self.last.duty,
                upper_counts: inputs.upper_counts,
                lower_counts: inputs.lower_counts,
            },
            elapsed,
        )
    }

    /// The outputs every tick past the input check reports, from the estimate: estimated
    /// slip, road parameter and road speed, the current `mu_hat` and phase, brake released.
    fn estimate_outputs(&self, est: &EstimatorOutput, flags: Flags) -> Outputs {
        Outputs {
            flags,
            slip_hat: est.slip,
            alpha_hat: est.road_alpha,
            road_speed_hat_m_s: est.state.lower_omega_rad_s * self.p.estimator.rig.lower_radius_m,
            mu_hat: self.mu_hat,
            phase: self.phase,
            ..Outputs::IDLE
        }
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
        // these synthetic wheels never slow down under the brake: the brake-work check has
        // tripped, and the fallback brakes
        assert!(out.flags.stale_input && out.phase == Phase::Fallback);
        assert!(out.flags.work_implausible && out.duty > 0.0);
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
