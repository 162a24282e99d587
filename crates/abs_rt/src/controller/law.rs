//! The law plug point: what a slip law sees on a braking tick ([`LawContext`]), what it
//! answers ([`LawOutput`]), and what it declares about itself ([`LawPolicy`]).
//!
//! The [`Controller`](super::Controller) keeps everything around the law: the input check,
//! the estimator, the supervision and its fallback, the engagement (brake request, onset,
//! cut-off), the friction estimate `mu_hat` and the output guarantees. It calls
//! [`SlipLaw::command`] once per braking tick under control (`Phase::Braking`), never while
//! idle, released below the cut-off or on the fallback law. The six built-in laws
//! ([`super::BuiltinLaw`]) implement this trait too, with no second path.
//!
//! ## The command, converted in one place
//!
//! A law commands either a brake torque in N m ([`BrakeCommand::TorqueNm`]) or a PWM duty
//! ([`BrakeCommand::Duty`]). The controller turns a torque into a duty through the inverse
//! of its actuator model (`BrakeActuator::duty_for_torque` of the torque clamped to
//! `[0, max_torque_nm]`): a finite torque outside that range is saturation, flagged
//! `saturated` as for the built-ins. A duty must be in `[0, 1]`.
//!
//! A command that is not finite, or a duty outside `[0, 1]`, is *invalid*: the controller
//! answers that tick with its safe action, the fixed-gain LQ law of the fallback
//! (`lqr-fixed`, on the estimated slip and the held `mu_hat`), and flags it
//! (`Flags::law_invalid`); the law is asked again on the next tick. So a brake request is
//! never answered by coasting because a law failed.

use super::ControllerParams;
use crate::road_estimator::EstimatorOutput;
use rig_model::{BrakeActuator, RigMechanics};

/// What the controller hands a law on a braking tick (SI units; all of it `Copy`).
///
/// The estimate fields are the road estimator's of this tick; `mu_hat` is the controller's
/// friction estimate after the policy's source ([`MuSource`]), clamped into the gain table's
/// range and rate-limited (`ControllerParams::mu_rate_limit_per_s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawContext<'a> {
    /// The tick of the inputs (`Inputs::tick`).
    pub tick: u64,
    /// Control period T (s).
    pub period_s: f64,
    /// Braking ticks of this brake application, this one included (1 on the first).
    pub braking_ticks: u64,
    /// `braking_ticks * period_s` (s): time since brake onset, at the end of this tick.
    pub time_since_onset_s: f64,
    /// The onset of the brake application: the estimated slip has not reached `target_slip`
    /// since the brake request, this tick included (what the LQ laws' onset governor
    /// watches, without its time limit).
    pub onset: bool,
    /// Estimated slip `lambda_hat` (Eq. 7).
    pub slip: f64,
    /// Slip reference `lambda_ref` (ramped from 0 to `target_slip` over
    /// `ControllerParams::slip_ramp_s` after onset).
    pub slip_ref: f64,
    /// Slip target `lambda*`.
    pub target_slip: f64,
    /// Fraction of the start shaping reached, in [0, 1] (`slip_ref / target_slip`).
    pub ramp: f64,
    /// Estimated upper-wheel speed `omega1` (rad/s).
    pub upper_omega_rad_s: f64,
    /// Estimated road-wheel speed `omega2` (rad/s).
    pub lower_omega_rad_s: f64,
    /// Estimated road speed `r2 omega2` (m/s).
    pub road_speed_m_s: f64,
    /// Estimated road-wheel acceleration (rad/s^2).
    pub lower_accel_rad_s2: f64,
    /// Road parameter estimate `alpha_hat`.
    pub alpha_hat: f64,
    /// The controller's scheduling friction `mu_hat` (see the type's docs).
    pub mu_hat: f64,
    /// Instantaneous friction of the estimated state (Eq. 2).
    pub instantaneous_mu: f64,
    /// The estimator's brake-torque state `M_hat` (N m).
    pub brake_torque_hat_nm: f64,
    /// Normal force of the estimated state (Eq. 8, N).
    pub normal_force_n: f64,
    /// The duty the controller commanded on the last tick (applied during this one).
    pub last_duty: f64,
    /// The least brake torque of the brake-work check's slow and fast actuator models (the
    /// spec's lags x2 and x0.5) for the duties commanded: the least the brake holds now (N m).
    pub torque_least_nm: f64,
    /// The largest of the two: the most the brake can hold now (N m).
    pub torque_largest_nm: f64,
    /// Brake impulse commanded but not yet delivered by the slowest actuator model (N m s).
    pub pending_impulse_nm_s: f64,
    /// The plant's true scheduling friction `mu(lambda*, v, alpha)` (`Inputs::true_mu`): for
    /// research in simulation only (what `oracle` reads); NaN on a real rig.
    pub true_mu: f64,
    /// The whole estimate of this tick (state, covariance, health).
    pub estimate: &'a EstimatorOutput,
    /// The controller's parameters (its rig and actuator models, the built-ins' gains).
    pub params: &'a ControllerParams,
}

impl LawContext<'_> {
    /// `lambda_hat - lambda_ref`: positive when there is too much slip.
    pub fn slip_error(&self) -> f64 {
        self.slip - self.slip_ref
    }

    /// The controller's model of the rig (radii, inertias, lever).
    pub fn rig(&self) -> &RigMechanics {
        &self.params.estimator.rig
    }

    /// The controller's model of the brake actuator (static map and lag).
    pub fn actuator(&self) -> &BrakeActuator {
        &self.params.estimator.actuator
    }

    /// The largest brake torque, `b(1)` of the actuator model (N m).
    pub fn max_torque_nm(&self) -> f64 {
        self.actuator().max_torque_nm()
    }
}

/// A law's command for the next tick (module docs: how it is converted and checked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BrakeCommand {
    /// A brake torque (N m), turned into a duty by the actuator model's inverse.
    TorqueNm(f64),
    /// A PWM duty in `[0, 1]`, applied as it is.
    Duty(f64),
}

impl BrakeCommand {
    /// The command can be applied: finite, and a duty in `[0, 1]`.
    pub fn is_valid(&self) -> bool {
        match *self {
            Self::TorqueNm(t) => t.is_finite(),
            Self::Duty(d) => (0.0..=1.0).contains(&d),
        }
    }
}

/// What a law answers on a braking tick: the command and what it was computed from. The
/// fields other than `command` are reported in the tick's outputs (and logs); a law without
/// them keeps the neutral defaults of [`LawOutput::torque`] and [`LawOutput::duty`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawOutput {
    /// The command.
    pub command: BrakeCommand,
    /// The torque reported as commanded (`Outputs::torque_cmd_nm`, N m): the torque of a
    /// torque command; for a duty command what the law sets (0 by default).
    pub torque_cmd_nm: f64,
    /// Feedforward part of the command (N m; 0 without one).
    pub feedforward_nm: f64,
    /// Gain on `[x1, slip error, torque deviation]` (0 without one).
    pub gain: [f64; 3],
    /// Scheduling parameters theta1..theta6 used, before clamping (`None` for a law that is
    /// not scheduled like the paper's; reported as 0). The fallback law continues the
    /// schedule from them.
    pub theta: Option<[f64; 6]>,
    /// Integral state x1 (s; 0 without one). The fallback law continues from it.
    pub integral_s: f64,
    /// A scheduling parameter was outside the box and was clamped.
    pub clamped: bool,
    /// The schedule failed and the last good gain was used.
    pub gain_held: bool,
}

impl LawOutput {
    /// A torque command (N m) with neutral defaults for everything else.
    pub const fn torque(torque_nm: f64) -> Self {
        Self {
            command: BrakeCommand::TorqueNm(torque_nm),
            torque_cmd_nm: torque_nm,
            feedforward_nm: 0.0,
            gain: [0.0; 3],
            theta: None,
            integral_s: 0.0,
            clamped: false,
            gain_held: false,
        }
    }

    /// A duty command in `[0, 1]` with neutral defaults (a reported torque of 0).
    pub const fn duty(duty: f64) -> Self {
        Self {
            command: BrakeCommand::Duty(duty),
            torque_cmd_nm: 0.0,
            ..Self::torque(0.0)
        }
    }
}

/// Where the controller's `mu_hat` comes from for a law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum MuSource {
    /// The road estimator's scheduling friction (a law that can run on a rig).
    #[default]
    Estimated,
    /// The plant's true scheduling friction (`Inputs::true_mu`) where it is finite, else the
    /// estimate, and held through a degraded estimator: simulation only (`oracle`).
    True,
}

/// What a law declares about itself, where the controller's behaviour depends on the law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LawPolicy {
    /// The supervision checks and their fallback law apply (the default). `false` declares
    /// an unsupervised baseline, as `none` (full brake, no ABS) is: its brake-work and encoder
    /// checks never trip, so the fallback never takes over. Shown in the run's summary.
    pub supervised: bool,
    /// Where `mu_hat` comes from.
    pub mu_source: MuSource,
}

impl LawPolicy {
    /// Supervised, on the estimated friction: what a law that could run on a rig declares.
    pub const SUPERVISED: Self = Self {
        supervised: true,
        mu_source: MuSource::Estimated,
    };
}

impl Default for LawPolicy {
    fn default() -> Self {
        Self::SUPERVISED
    }
}

/// A slip law: the command of a braking tick from its context.
///
/// Implementations hold their own state (an integral, a filter, a policy's memory) and
/// must not panic; on a microcontroller they are called through static dispatch (the
/// controller is generic over its law).
pub trait SlipLaw {
    /// A short name for summaries and logs (`gs`, `sliding-mode`, ...).
    fn name(&self) -> &str;

    /// What the law declares (default: supervised, estimated friction).
    fn policy(&self) -> LawPolicy {
        LawPolicy::SUPERVISED
    }

    /// Forget the last brake application: called at every brake onset, before the first
    /// command of the application, and by [`Controller::reset`](super::Controller::reset).
    /// After it the law must behave as when it was built.
    fn reset(&mut self);

    /// The command of this braking tick.
    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput;

    /// How [`Controller::step`](super::Controller::step) runs a controller with this law.
    /// It cannot be overridden outside this crate (its `sealed::Token` cannot be named
    /// there): [`super::BuiltinLaw`] overrides it only so that the built-in controller's step
    /// is compiled in this crate, with its stages inlined into one function, rather than in
    /// the crate that calls it (a generic step compiled elsewhere cannot inline this crate's
    /// private stages, and costs about 2% more instructions).
    #[doc(hidden)]
    #[inline]
    fn step_controller(
        controller: &mut super::Controller<Self>,
        inputs: &super::Inputs,
        _: sealed::Token,
    ) -> super::Outputs
    where
        Self: Sized,
    {
        controller.step_with_law(inputs)
    }
}

/// The whole-controller seam, for a controller with its own estimator (or none): encoder
/// counts and the brake request in ([`super::Inputs`]), the duty and what it was computed
/// from out ([`super::Outputs`]), once per control period. [`super::Controller`] implements
/// it for any law; the closed-loop engine (`rig_loop::ClosedLoop`) is generic over it.
///
/// An implementation owns the output guarantees [`super::Controller`] gives: a finite duty
/// in `[0, 1]` on every tick, and no panic.
pub trait BrakeController {
    /// A short name for summaries and logs.
    fn name(&self) -> &str;

    /// What the controller declares (its law's, for [`super::Controller`]).
    fn policy(&self) -> LawPolicy {
        LawPolicy::SUPERVISED
    }

    /// Back to the state it was built in: called before every run.
    fn reset(&mut self);

    /// One control tick.
    fn step(&mut self, inputs: &super::Inputs) -> super::Outputs;

    /// What the road estimator reported on the last step, if the controller has one (for
    /// the logs' `est_*` fields).
    fn last_estimate(&self) -> Option<&EstimatorOutput> {
        None
    }
}

pub(super) mod sealed {
    /// Only this crate can name it (the module is private), so only this crate can override
    /// `SlipLaw::step_controller`.
    #[derive(Debug, Clone, Copy)]
    pub struct Token;
}
