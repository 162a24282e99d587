//! The fixed-step ABS slip controller: `Controller::step(&mut self, &Inputs) -> Outputs`,
//! sans-I/O, no allocation, no panics; one call per control period T.
//!
//! ## The law and what is around it
//!
//! A [`Controller`] runs a slip law ([`SlipLaw`], module `law`) on its braking ticks and
//! keeps everything else: the input check, the estimator, the supervision and its fallback,
//! the engagement, the friction estimate and the output guarantees. The six built-in laws
//! (`gs`, `oracle`, `lqr-fixed`, `pi`, `bang-bang`, `none`) are [`BuiltinLaw`], which
//! [`Controller::new`] runs for `ControllerParams::kind`; [`Controller::with_law`] runs any
//! other. The pieces the LQ laws are made of (schedule, feedforward, anti-windup, onset
//! governor, slip-rise guard) are public in [`torque_law`].
//!
//! ## One tick (the gain-scheduled law, `gs`)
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
//!    `Flags::encoder_stopped`) and latched until the request is withdrawn. A law that
//!    declares itself an unsupervised baseline (`LawPolicy::supervised` false, as `none`)
//!    is never flagged.
//! 3. **Engagement** (`engagement`). Without a brake request the duty is 0 and the
//!    fallback's integrator is reset. At the request the road estimate restarts from its
//!    prior (`RoadEstimator::reset_road_prior`) and the law is reset (`SlipLaw::reset`).
//!    Below the cut-off road speed (default 10 km/h), where slip is ill-defined, the brake is
//!    released until the request is withdrawn; but only once the brake-work check has
//!    verified the speed estimate. After a check tripped the fallback brakes instead
//!    (`Phase::Fallback`, `fallback`): the fixed-gain LQ law on the estimated slip, or open
//!    loop at a fraction of `tau*` without a road-wheel encoder, and no cut-off: a wrong
//!    speed estimate never releases the brake for good.
//! 4. **Friction estimate** (`scheduling`). `mu_hat` is the estimator's scheduling friction
//!    mu(lambda*, v, alpha_hat), or the true friction for a law on `MuSource::True`
//!    (`oracle`), rate-limited to `mu_rate_limit_per_s`. When the estimator is degraded or
//!    returns non-finite values, the last good `mu_hat` is held.
//! 5. **Reference** (`engagement`). `lambda_ref` ramps linearly from 0 to lambda* over
//!    `slip_ramp_s` after brake onset (the shaped start).
//! 6. **Law** ([`SlipLaw::command`] on a [`LawContext`]). For `gs` ([`LqLaw`],
//!    [`torque_law`]): the scheduling parameters come from the model:
//!    - theta1 = omega2_hat;
//!    - theta2 = S(mu_hat) (Eq. 13);
//!    - theta3 = omega2 g*(S);
//!    - theta4 = d omega2/dt = -(Fn r2 mu + d2 w2 + M20) / J2, from the estimated state;
//!    - theta5 and theta6 are the rates of the rate-limited S and of theta3.
//!
//!    They are clamped into the box (flagged), and the gain is `K = Y1 X11^-1` from the
//!    interpolated decision matrices ([`crate::schedule`]). The feedforward `tau*(mu_hat)`
//!    of Eq. (15) ramps with the reference, and `tau_cmd = tau* + K [x1, lambda_hat -
//!    lambda_ref, M_hat - tau*]`. `x1` is the integral of the slip error (Eq. 18) and
//!    `M_hat` the estimator's brake-torque state. Anti-windup: `x1` is not integrated while
//!    the command is saturated in the direction the error pushes. `oracle` and `lqr-fixed`
//!    share this law with another friction or a fixed gain; `pi`, `bang-bang` and `none`
//!    have their own. Until the slip first reaches lambda*, the onset governor of the LQ
//!    laws holds the command at the torque that keeps the slip where it is while the brake
//!    impulse still pending (commanded less delivered, the same for any actuator lag) would
//!    carry it past. After the onset, while the brake is at full duty, the slip-rise guard
//!    (`slip_rise`) releases it for as long as the slip rises fast enough to pass lambda*
//!    within the actuator's time constant: a road turning icy under a saturated brake (the
//!    friction estimate lags).
//! 7. **Command applied** (`fallback`). A torque command's duty is `b^-1(tau_cmd) = (tau +
//!    offset) / gain` of the estimator's actuator model, clamped to [0, 1] (commands inside
//!    the dead zone round to 0 or to the threshold duty); a duty command is applied as it
//!    is. An invalid command (not finite, a duty outside [0, 1]) gets the fixed-gain LQ law
//!    for that tick, flagged `law_invalid`.
//!
//! Outputs are always finite, and the duty is always in [0, 1]: a non-finite result becomes
//! 0 (brake released) and is flagged `non_finite`.

mod brake_follow;
mod builtin;
mod count_rate;
mod engagement;
mod fallback;
mod input_check;
mod law;
mod outputs;
mod params;
mod radius_calibration;
mod scheduling;
mod slip_rise;
mod supervision;
pub mod torque_law;

pub use builtin::{BangBangLaw, BuiltinLaw, FullBrakeLaw, LqGain, LqLaw, PiLaw, torque_output};
pub use input_check::Inputs;
pub use law::{BrakeCommand, BrakeController, LawContext, LawOutput, LawPolicy, MuSource, SlipLaw};
pub use outputs::{Flags, Outputs, Phase};
pub use params::{ControllerError, ControllerKind, ControllerParams, PiParams};

use brake_follow::{BrakeFollowCheck, BrakeTick};
use count_rate::{CountRateCheck, Wheel, accel_bound_rad_s2};
use engagement::{Engagement, SlipReference, estimate_usable};
use input_check::TickCheck;
use radius_calibration::RadiusCalibration;
use supervision::{BrakeWorkCheck, EncoderStopCheck, RecentTorque};
use torque_law::{LqSchedule, SlipIntegral, initial_mu, vertex_gain};

use crate::road_estimator::{EstimatorInput, EstimatorOutput, RoadEstimator};

/// The controller: everything around a slip law `L` ([`SlipLaw`]; the built-in laws by
/// default). Plain data (`Copy` when the law is); no allocation; no panics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller<L = BuiltinLaw> {
    core: Core,
    law: L,
}

/// Everything of the controller but its law: the stages of a tick (module docs) and their
/// state, the same whatever law runs.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Core {
    p: ControllerParams,
    /// What the law declares (taken when the controller is built).
    policy: LawPolicy,
    estimator: RoadEstimator,
    last_tick: Option<u64>,
    stale_ticks: u32,
    phase: Phase,
    braking_ticks: u64,
    /// The onset of the brake application: the estimated slip has not reached lambda* yet.
    onset: bool,
    /// The next brake request starts the road estimate from its prior (set while idle).
    road_prior_pending: bool,
    mu_hat: f64,
    /// The gain of `lqr_vertex`: the fallback law's.
    fixed_gain: [f64; 3],
    /// The fallback law's integral and schedule, continued from the law's outputs.
    fallback_integral: SlipIntegral,
    fallback_schedule: LqSchedule,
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
    /// The torque the open-loop fallback holds, once taken (`fallback`).
    open_loop_torque_nm: Option<f64>,
    last: Outputs,
}

impl Controller<BuiltinLaw> {
    /// The controller with the built-in law `params.kind` names.
    pub fn new(params: ControllerParams) -> Result<Self, ControllerError> {
        let core = Core::new(params)?;
        let law = BuiltinLaw::new(&params, core.fixed_gain);
        Ok(Self::from_parts(core, law))
    }
}

impl<L: SlipLaw> Controller<L> {
    /// A controller that runs `law` on its braking ticks, with everything else configured by
    /// `params` (`params.kind` is not read: the law says what it is).
    pub fn with_law(params: ControllerParams, law: L) -> Result<Self, ControllerError> {
        Ok(Self::from_parts(Core::new(params)?, law))
    }

    fn from_parts(mut core: Core, law: L) -> Self {
        core.policy = law.policy();
        Self { core, law }
    }

    /// The parameters.
    pub fn params(&self) -> &ControllerParams {
        &self.core.p
    }

    /// The estimator (for logging).
    pub fn estimator(&self) -> &RoadEstimator {
        &self.core.estimator
    }

    /// The law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The law, to change it between runs (call [`Controller::reset`] after).
    pub fn law_mut(&mut self) -> &mut L {
        &mut self.law
    }

    /// What the law declared when the controller was built (or last reset).
    pub fn policy(&self) -> LawPolicy {
        self.core.policy
    }

    /// Back to the state it was built in (estimator, supervision, counters), and the law
    /// reset ([`SlipLaw::reset`]).
    pub fn reset(&mut self) {
        // `Core::new` accepted these parameters when the controller was built
        if let Ok(core) = Core::new(self.core.p) {
            self.core = core;
        }
        self.law.reset();
        self.core.policy = self.law.policy();
    }

    /// One control tick.
    #[inline]
    pub fn step(&mut self, inputs: &Inputs) -> Outputs {
        L::step_controller(self, inputs, law::sealed::Token)
    }

    /// [`Controller::step`] for any law (what [`SlipLaw::step_controller`] runs).
    #[inline]
    pub(crate) fn step_with_law(&mut self, inputs: &Inputs) -> Outputs {
        let out = self.step_inner(inputs).made_safe();
        self.core.last = out;
        out
    }

    /// The stages of a tick (module docs), up to the final guard of `step`.
    #[inline]
    fn step_inner(&mut self, inputs: &Inputs) -> Outputs {
        let Self { core, law } = self;
        let elapsed = match core.check_tick(inputs.tick) {
            TickCheck::Stale => return core.hold_stale(),
            TickCheck::Advanced { elapsed } => elapsed,
        };
        core.calibration.update(
            !inputs.brake_request,
            inputs.upper_counts,
            inputs.lower_counts,
        );
        let mut est = core.run_estimator(inputs, elapsed);
        let supervision = core.supervise(inputs, elapsed, &est);
        if inputs.brake_request && core.road_prior_pending {
            law.reset();
        }
        let prior_reset_failed = core.reset_road_prior_at_onset(inputs.brake_request, &mut est);
        let mut out = core.estimate_outputs(
            &est,
            Flags {
                // a forward jump (lost samples) re-synchronized on the new tick
                stale_input: elapsed > 1,
                estimator_degraded: prior_reset_failed,
                ..supervision
            },
        );
        let trusted = !(supervision.work_implausible || supervision.encoder_stopped);
        match core.engage(inputs.brake_request, out.road_speed_hat_m_s, trusted) {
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
            Engagement::Fallback => return core.fallback(&est, out),
        }
        if !estimate_usable(&est) {
            out.flags.non_finite = true;
            return out;
        }
        let reference = core.begin_braking_tick(est.slip);
        core.update_mu_hat(&est, inputs, &mut out.flags);
        let out = Outputs {
            slip_ref: reference.slip,
            mu_hat: core.mu_hat,
            phase: Phase::Braking,
            ..out
        };
        let ctx = core.law_context(&est, &reference, inputs.tick, inputs.true_mu);
        let command = law.command(&ctx);
        core.apply_law(&est, &reference, &command, out)
    }
}

impl<L: SlipLaw> BrakeController for Controller<L> {
    fn name(&self) -> &str {
        self.law.name()
    }

    fn policy(&self) -> LawPolicy {
        self.core.policy
    }

    fn reset(&mut self) {
        Controller::reset(self);
    }

    fn step(&mut self, inputs: &Inputs) -> Outputs {
        Controller::step(self, inputs)
    }

    fn last_estimate(&self) -> Option<&EstimatorOutput> {
        Some(self.core.estimator.last_output())
    }
}

impl Core {
    /// The state before the first tick.
    fn new(params: ControllerParams) -> Result<Self, ControllerError> {
        let estimator = RoadEstimator::new(params.estimator).map_err(ControllerError::Estimator)?;
        params.validate()?;
        let fixed_gain = vertex_gain(params.lqr_vertex).ok_or(ControllerError::Invalid(
            "lqr_vertex (X11 not positive definite)",
        ))?;
        Ok(Self {
            p: params,
            policy: LawPolicy::SUPERVISED,
            estimator,
            last_tick: None,
            stale_ticks: 0,
            phase: Phase::Idle,
            braking_ticks: 0,
            onset: true,
            road_prior_pending: true,
            mu_hat: initial_mu(),
            fixed_gain,
            fallback_integral: SlipIntegral::default(),
            fallback_schedule: LqSchedule::new(fixed_gain),
            calibration: RadiusCalibration::default(),
            work_check: BrakeWorkCheck::for_estimator(&params.estimator),
            encoder_stop: EncoderStopCheck::default(),
            upper_rate: CountRateCheck::default(),
            lower_rate: CountRateCheck::default(),
            recent_torque: RecentTorque::default(),
            brake_follow: BrakeFollowCheck::default(),
            open_loop_torque_nm: None,
            last: Outputs::IDLE,
        })
    }

    /// What the law sees on this braking tick.
    fn law_context<'a>(
        &'a self,
        est: &'a EstimatorOutput,
        reference: &SlipReference,
        tick: u64,
        true_mu: f64,
    ) -> LawContext<'a> {
        let period_s = self.p.estimator.period_s;
        LawContext {
            tick,
            period_s,
            braking_ticks: self.braking_ticks,
            time_since_onset_s: self.braking_ticks as f64 * period_s,
            onset: self.onset,
            slip: est.slip,
            slip_ref: reference.slip,
            target_slip: self.p.target_slip,
            ramp: reference.ramp,
            upper_omega_rad_s: est.state.upper_omega_rad_s,
            lower_omega_rad_s: est.state.lower_omega_rad_s,
            road_speed_m_s: est.state.lower_omega_rad_s * self.p.estimator.rig.lower_radius_m,
            lower_accel_rad_s2: est.lower_accel_rad_s2,
            alpha_hat: est.road_alpha,
            mu_hat: self.mu_hat,
            instantaneous_mu: est.instantaneous_mu,
            brake_torque_hat_nm: est.state.brake_torque_nm,
            normal_force_n: est.normal_force_n,
            last_duty: self.last.duty,
            torque_least_nm: self.work_check.torque_least_nm(),
            torque_largest_nm: self.work_check.torque_bound_nm(),
            pending_impulse_nm_s: self.work_check.pending_nm_s(),
            true_mu,
            estimate: est,
            params: &self.p,
        }
    }

    /// Supervision stage (`supervision`): the checks restart at brake onset and see every
    /// accepted tick; the flags of those that tripped (none for a law that declares itself
    /// an unsupervised baseline, as `none` does: it brakes fully whatever the estimate).
    // inlined into the step on the host, as it was before the law seam split the step in two
    // (-90 instructions there); on the in-order 32-bit Arm core the call is cheaper
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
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
        let supervised = inputs.brake_request && self.policy.supervised;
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
