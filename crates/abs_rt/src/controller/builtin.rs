//! The six built-in laws as implementations of [`SlipLaw`]: [`LqLaw`] (`gs`, `oracle`,
//! `lqr-fixed`), [`PiLaw`], [`BangBangLaw`], [`FullBrakeLaw`] (`none`), and [`BuiltinLaw`],
//! the one the controller runs for a [`ControllerKind`] (an enum: static dispatch, no `dyn`).

use super::law::{LawContext, LawOutput, LawPolicy, MuSource, SlipLaw};
use super::torque_law::{
    LqSchedule, OnsetGovernor, SlipIntegral, SlipRiseGuard, TorqueCommand, lq_torque_nm,
};
use super::{Controller, ControllerKind, ControllerParams, Inputs, Outputs, PiParams};

/// Which gain an [`LqLaw`] uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LqGain {
    /// Scheduled on theta (the paper's law; `gs`, `oracle`).
    Scheduled,
    /// This fixed gain (`lqr-fixed`: one vertex's).
    Fixed([f64; 3]),
}

/// The paper's LQ law with feedforward, its onset governor and its slip-rise guard
/// ([`super::torque_law`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqLaw {
    name: &'static str,
    gain: LqGain,
    mu_source: MuSource,
    /// The gain held before the schedule first succeeds.
    initial_gain: [f64; 3],
    schedule: LqSchedule,
    integral: SlipIntegral,
    governor: OnsetGovernor,
    slip_rise: SlipRiseGuard,
}

impl LqLaw {
    /// The law named `name` with `gain`, on the friction of `mu_source`; `held` is the gain
    /// held should the schedule fail before it first succeeds (the built-ins use the fixed
    /// vertex's).
    pub fn new(name: &'static str, gain: LqGain, mu_source: MuSource, held: [f64; 3]) -> Self {
        Self {
            name,
            gain,
            mu_source,
            initial_gain: held,
            schedule: LqSchedule::new(held),
            integral: SlipIntegral::default(),
            governor: OnsetGovernor::default(),
            slip_rise: SlipRiseGuard::default(),
        }
    }
}

impl SlipLaw for LqLaw {
    fn name(&self) -> &str {
        self.name
    }

    fn policy(&self) -> LawPolicy {
        LawPolicy {
            supervised: true,
            mu_source: self.mu_source,
        }
    }

    fn reset(&mut self) {
        *self = Self::new(self.name, self.gain, self.mu_source, self.initial_gain);
    }

    // inlined on the host (see `Core::supervise`)
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        let scheduling = self.schedule.schedule(ctx);
        let at = match self.gain {
            LqGain::Scheduled => self.schedule.scheduled_gain(&scheduling.theta),
            LqGain::Fixed(gain) => self.schedule.fixed_gain(gain),
        };
        let cmd = lq_torque_nm(ctx, &scheduling, at.gain, self.integral.value_s);
        let cmd = self.governor.govern(ctx, cmd);
        let cmd = self.slip_rise.guard(ctx, self.governor.in_onset(), cmd);
        self.integral.update(ctx, &cmd);
        LawOutput {
            clamped: at.clamped,
            gain_held: at.gain_held,
            ..torque_output(&cmd, self.integral.value_s, true)
        }
    }
}

/// The law output of a torque command and the integral after it; `scheduled`: its theta is
/// a schedule (reported, and continued by the fallback).
pub fn torque_output(cmd: &TorqueCommand, integral_s: f64, scheduled: bool) -> LawOutput {
    LawOutput {
        feedforward_nm: cmd.feedforward_nm,
        gain: cmd.gain,
        theta: scheduled.then_some(cmd.theta),
        integral_s,
        ..LawOutput::torque(cmd.torque_nm)
    }
}

/// PI on the slip error, its gains scheduled with the road-wheel speed (`PiParams`; at least
/// 1 rad/s, so that the gains do not vanish at a stop), with the LQ laws' anti-windup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiLaw {
    gains: PiParams,
    integral: SlipIntegral,
}

impl PiLaw {
    /// With these gains.
    pub fn new(gains: PiParams) -> Self {
        Self {
            gains,
            integral: SlipIntegral::default(),
        }
    }
}

impl SlipLaw for PiLaw {
    fn name(&self) -> &str {
        ControllerKind::Pi.name()
    }

    fn reset(&mut self) {
        self.integral = SlipIntegral::default();
    }

    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        let error = ctx.slip_error();
        let scale = ctx.lower_omega_rad_s.max(1.0) / self.gains.reference_omega_rad_s;
        let kp = self.gains.kp_nm * scale;
        let ki = self.gains.ki_nm_per_s * scale;
        let cmd = TorqueCommand {
            torque_nm: -kp * error - ki * self.integral.value_s,
            feedforward_nm: 0.0,
            theta: [0.0; 6],
            gain: [-ki, -kp, 0.0],
            governed: false,
        };
        self.integral.update(ctx, &cmd);
        torque_output(&cmd, self.integral.value_s, false)
    }
}

/// Threshold switching on the slip error: release above `lambda_ref + band`, full duty below
/// `lambda_ref - band`, hold the last duty inside the band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BangBangLaw {
    /// Half width of the band (slip).
    pub band: f64,
}

impl SlipLaw for BangBangLaw {
    fn name(&self) -> &str {
        ControllerKind::BangBang.name()
    }

    fn reset(&mut self) {}

    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        let error = ctx.slip_error();
        let duty = if error > self.band {
            0.0
        } else if error < -self.band {
            1.0
        } else {
            ctx.last_duty
        };
        LawOutput::duty(duty)
    }
}

/// No ABS: full duty while braking, reported as the brake's largest torque; an unsupervised
/// baseline (the supervision's fallback never takes over).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FullBrakeLaw;

impl SlipLaw for FullBrakeLaw {
    fn name(&self) -> &str {
        ControllerKind::None.name()
    }

    fn policy(&self) -> LawPolicy {
        LawPolicy {
            supervised: false,
            ..LawPolicy::SUPERVISED
        }
    }

    fn reset(&mut self) {}

    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        LawOutput {
            torque_cmd_nm: ctx.max_torque_nm(),
            ..LawOutput::duty(1.0)
        }
    }
}

/// The law of a [`ControllerKind`]: what `Controller::new` runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BuiltinLaw {
    /// `gs`, `oracle`, `lqr-fixed`.
    Lq(LqLaw),
    /// `pi`.
    Pi(PiLaw),
    /// `bang-bang`.
    BangBang(BangBangLaw),
    /// `none`.
    FullBrake(FullBrakeLaw),
}

impl BuiltinLaw {
    /// The law `params.kind` names, with the gains of `params`; `fixed_gain` is the gain of
    /// `params.lqr_vertex` (`torque_law::vertex_gain`).
    pub fn new(params: &ControllerParams, fixed_gain: [f64; 3]) -> Self {
        let lq =
            |gain, mu_source| Self::Lq(LqLaw::new(params.kind.name(), gain, mu_source, fixed_gain));
        match params.kind {
            ControllerKind::GainScheduled => lq(LqGain::Scheduled, MuSource::Estimated),
            ControllerKind::Oracle => lq(LqGain::Scheduled, MuSource::True),
            ControllerKind::LqrFixed => lq(LqGain::Fixed(fixed_gain), MuSource::Estimated),
            ControllerKind::Pi => Self::Pi(PiLaw::new(params.pi)),
            ControllerKind::BangBang => Self::BangBang(BangBangLaw {
                band: params.bang_bang_band,
            }),
            ControllerKind::None => Self::FullBrake(FullBrakeLaw),
        }
    }
}

impl SlipLaw for BuiltinLaw {
    fn name(&self) -> &str {
        match self {
            Self::Lq(l) => l.name(),
            Self::Pi(l) => l.name(),
            Self::BangBang(l) => l.name(),
            Self::FullBrake(l) => l.name(),
        }
    }

    fn policy(&self) -> LawPolicy {
        match self {
            Self::Lq(l) => l.policy(),
            Self::Pi(l) => l.policy(),
            Self::BangBang(l) => l.policy(),
            Self::FullBrake(l) => l.policy(),
        }
    }

    fn reset(&mut self) {
        match self {
            Self::Lq(l) => l.reset(),
            Self::Pi(l) => l.reset(),
            Self::BangBang(l) => l.reset(),
            Self::FullBrake(l) => l.reset(),
        }
    }

    // compiled here, not inlined into callers (see `SlipLaw::step_controller`)
    fn step_controller(
        controller: &mut Controller<Self>,
        inputs: &Inputs,
        _: super::law::sealed::Token,
    ) -> Outputs {
        controller.step_with_law(inputs)
    }

    // inlined on the host (see `Core::supervise`)
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        match self {
            Self::Lq(l) => l.command(ctx),
            Self::Pi(l) => l.command(ctx),
            Self::BangBang(l) => l.command(ctx),
            Self::FullBrake(l) => l.command(ctx),
        }
    }
}
