//! What the paper's LQ laws are made of, public so that any torque law can use them: the
//! schedule of theta and the gain at it ([`LqSchedule`]), the LQ torque with feedforward
//! ([`lq_torque_nm`]), the slip-error integral with its anti-windup ([`SlipIntegral`]), the
//! onset governor ([`OnsetGovernor`]) and the slip-rise guard ([`SlipRiseGuard`]).
//!
//! The governor and the guard belong to the laws, not to the controller: both reason about
//! what the law's own command will do to the slip (the impulse still pending from a command
//! the law gave, the release a saturated law needs), and a law with another structure (a
//! sliding-mode law with its own reaching phase, a learned policy) answers those moments
//! its own way. The built-in `gs`, `oracle` and `lqr-fixed` use both; `pi`, `bang-bang` and
//! `none` neither. Supervision (a brake or an encoder that is not what it seems) is the
//! controller's and applies to every supervised law.

use super::law::LawContext;
pub use super::slip_rise::SlipRiseGuard;
use crate::gain_table;
use crate::schedule::{
    SchedulePoint, equilibrium_torque_nm, gain_from_decision, input_gain, s_of_mu, scheduled_gain,
};

/// Longest onset the onset governor watches (s from brake onset).
pub const ONSET_MAX_S: f64 = 0.25;

/// What a torque law (LQ or PI) commands, before saturation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueCommand {
    /// `tau_cmd` (N m).
    pub torque_nm: f64,
    /// Its feedforward part (N m; 0 for PI).
    pub feedforward_nm: f64,
    /// The scheduling parameters used (0 for PI).
    pub theta: [f64; 6],
    /// The gain on `[x1, slip error, torque deviation]`.
    pub gain: [f64; 3],
    /// The onset governor or the slip-rise guard limited the command (the integral holds).
    pub governed: bool,
}

/// The gain of one vertex of the design box, `K = Y1 X11^-1` of the checked-in table (the
/// gain of `lqr-fixed` and of the fallback law); `None` for a vertex past the 64th or an
/// `X11` that is not positive definite.
pub fn vertex_gain(vertex: usize) -> Option<[f64; 3]> {
    let (x11, y1) = (gain_table::X11.get(vertex)?, gain_table::Y1.get(vertex)?);
    gain_from_decision(
        &nalgebra::Matrix3::from_row_slice(x11),
        &nalgebra::RowVector3::from_row_slice(y1),
    )
}

/// The middle of the gain table's friction range: the friction every schedule starts from.
pub fn initial_mu() -> f64 {
    0.5 * (gain_table::MU_BOUNDS[0] + gain_table::MU_BOUNDS[1])
}

/// Where the LQ law is scheduled on one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheduling {
    /// `S(mu_hat)` of Eq. (13) (theta2), also what the feedforward of Eq. (15) depends on.
    pub s: f64,
    /// theta1..theta6, before clamping into the box.
    pub theta: [f64; 6],
}

/// The schedule's memory: the last `S` and theta3 (for the rates theta5, theta6) and the last
/// good gain (held when the schedule fails).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqSchedule {
    last_s: f64,
    last_theta3: f64,
    gain: [f64; 3],
}

impl LqSchedule {
    /// Before the first tick: `S` of [`initial_mu`], theta3 0, the gain `held` until the
    /// schedule first succeeds.
    pub fn new(held: [f64; 3]) -> Self {
        Self {
            last_s: s_of_mu(initial_mu()).unwrap_or(0.0),
            last_theta3: 0.0,
            gain: held,
        }
    }

    /// The scheduling parameters, from the model and the estimate:
    /// theta1 = omega2_hat; theta2 = S(mu_hat) (Eq. 13; the last S where it is undefined);
    /// theta3 = omega2 g*(S); theta4 = d omega2/dt of the estimated state; theta5 and theta6
    /// the rates of S and theta3 since the last braking tick (0 on the first).
    pub fn schedule(&mut self, ctx: &LawContext<'_>) -> Scheduling {
        let omega2 = ctx.lower_omega_rad_s;
        let dt = ctx.period_s;
        let s = s_of_mu(ctx.mu_hat).unwrap_or(self.last_s);
        let g = input_gain(s);
        let theta3 = omega2 * g;
        let rate = |now: f64, before: f64| {
            if ctx.braking_ticks > 1 {
                (now - before) / dt
            } else {
                0.0
            }
        };
        let theta = [
            omega2,
            s,
            theta3,
            ctx.lower_accel_rad_s2,
            rate(s, self.last_s),
            rate(theta3, self.last_theta3),
        ];
        self.last_s = s;
        self.last_theta3 = theta3;
        Scheduling { s, theta }
    }

    /// The last `S` (theta2) scheduled on.
    pub fn last_s(&self) -> f64 {
        self.last_s
    }

    /// Continue from a schedule computed elsewhere (its theta2 and theta3, each where it is
    /// finite): the fallback law takes over from the law's schedule.
    pub fn continue_from(&mut self, theta: &[f64; 6]) {
        if theta[1].is_finite() {
            self.last_s = theta[1];
        }
        if theta[2].is_finite() {
            self.last_theta3 = theta[2];
        }
    }

    /// The gain `K = Y1 X11^-1` from the decision matrices interpolated at theta (clamped into
    /// the box; [`crate::schedule::scheduled_gain`]), with whether theta was clamped; if the
    /// schedule fails, the last good gain, and `gain_held`.
    pub fn scheduled_gain(&mut self, theta: &[f64; 6]) -> GainAt {
        let at = match scheduled_gain(&SchedulePoint { theta: *theta }) {
            Ok(sg) => GainAt {
                gain: sg.gain,
                clamped: sg.clamped,
                gain_held: false,
            },
            Err(_) => GainAt {
                gain: self.gain,
                clamped: false,
                gain_held: true,
            },
        };
        self.gain = at.gain;
        at
    }

    /// A fixed gain this tick (it becomes the one held).
    pub fn fixed_gain(&mut self, gain: [f64; 3]) -> GainAt {
        self.gain = gain;
        GainAt {
            gain,
            clamped: false,
            gain_held: false,
        }
    }
}

/// The gain of one tick and how it was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainAt {
    /// On `[x1, slip error, torque deviation]`.
    pub gain: [f64; 3],
    /// theta was outside the box and was clamped.
    pub clamped: bool,
    /// The schedule failed; the last good gain is used.
    pub gain_held: bool,
}

/// The LQ law with feedforward: `tau_cmd = tau* + K [x1, lambda_hat - lambda_ref,
/// M_hat - tau*]`, where `tau*(S)` is the equilibrium torque of Eq. (15) ramped like the
/// reference, `x1` the integral of the slip error (Eq. 18) and `M_hat` the estimator's
/// brake-torque state.
pub fn lq_torque_nm(
    ctx: &LawContext<'_>,
    scheduling: &Scheduling,
    gain: [f64; 3],
    integral_s: f64,
) -> TorqueCommand {
    let ff = equilibrium_torque_nm(scheduling.s, ctx.rig().lever_torque_nm) * ctx.ramp;
    let x_tau = ctx.brake_torque_hat_nm - ff;
    let u = gain[0] * integral_s + gain[1] * ctx.slip_error() + gain[2] * x_tau;
    TorqueCommand {
        torque_nm: ff + u,
        feedforward_nm: ff,
        theta: scheduling.theta,
        gain,
        governed: false,
    }
}

/// The integral of the slip error `x1` (Eq. 18, s) with anti-windup by conditional
/// integration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlipIntegral {
    /// `x1` (s).
    pub value_s: f64,
}

impl SlipIntegral {
    /// After a torque command `torque_nm`: `x1` integrates the slip error over the period,
    /// except while the command is saturated in the direction the error pushes (error < 0,
    /// too little slip, asks for more torque), or when the command was `governed` (limited
    /// by a guard, not by the law). Returns whether the command is saturated (at 0 or at the
    /// brake's largest torque).
    pub fn update(&mut self, ctx: &LawContext<'_>, cmd: &TorqueCommand) -> bool {
        let tau_max = ctx.max_torque_nm();
        let saturated_high = cmd.torque_nm >= tau_max;
        let saturated_low = cmd.torque_nm <= 0.0;
        let error = ctx.slip_error();
        let winds_up = (saturated_high && error < 0.0) || (saturated_low && error > 0.0);
        if !(cmd.governed || winds_up) {
            self.value_s += error * ctx.period_s;
        }
        saturated_high || saturated_low
    }
}

/// The onset governor of the LQ laws: an onset robust to the actuator's lag.
///
/// Until the estimated slip first reaches lambda* (at most [`ONSET_MAX_S`]), the command is
/// limited to the torque that holds the slip where it is (at most the feedforward `tau*` of
/// Eq. 15; the integral holds) whenever the brake impulse still pending above it would by
/// itself carry the slip past lambda*. A first-order lag delivers all the impulse it is
/// commanded, so the impulse pending if the command went to 0 is `P` = the commanded impulse
/// less the delivered one (`LawContext::pending_impulse_nm_s`), for any lag: `P = M / c31`.
/// With the command at the holding torque `h` the part above it is `P (1 - h / M)`, with `M`
/// bounded by the fast actuator model (`LawContext::torque_largest_nm`). That excess `E`
/// turns the upper wheel down by `E / J1` (Eq. 5), i.e. the slip of Eq. (7) up by
/// `r1 E / (J1 r2 w2)`. A slower brake has more impulse pending and is governed earlier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnsetGovernor {
    onset: bool,
}

impl Default for OnsetGovernor {
    fn default() -> Self {
        Self { onset: true }
    }
}

impl OnsetGovernor {
    /// Brake onset: watching again.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Still in the onset (the slip has not reached lambda* and [`ONSET_MAX_S`] has not
    /// passed).
    pub fn in_onset(&self) -> bool {
        self.onset
    }

    /// The command of this tick, limited where the pending impulse would overshoot.
    pub fn govern(&mut self, ctx: &LawContext<'_>, mut cmd: TorqueCommand) -> TorqueCommand {
        if !self.onset {
            return cmd;
        }
        if ctx.slip >= ctx.target_slip || ctx.time_since_onset_s > ONSET_MAX_S {
            self.onset = false;
            return cmd;
        }
        let r = ctx.rig();
        let w2 = ctx.lower_omega_rad_s;
        // where `tau*` is beyond the brake (dry) lambda* is out of reach: nothing to overshoot
        if w2.is_nan() || w2 <= 1.0 || cmd.feedforward_nm >= ctx.max_torque_nm() {
            return cmd;
        }
        // the torque that holds the slip where it is (Eq. 5 at constant slip): the tire's
        // torque on the upper wheel, `Fn r1 mu` of the estimated state, plus what turns the
        // wheel down with the road wheel, `J1 (r2 / r1) |dw2/dt|`; and at most `tau*`
        let hold_nm = ctx.normal_force_n * r.upper_radius_m * ctx.instantaneous_mu
            + r.upper_inertia_kg_m2 * r.lower_radius_m / r.upper_radius_m
                * ctx.lower_accel_rad_s2.abs();
        let hold_nm = if hold_nm.is_finite() {
            cmd.feedforward_nm.min(hold_nm.max(0.0))
        } else {
            cmd.feedforward_nm
        };
        let torque_nm = ctx.torque_largest_nm;
        if torque_nm.is_nan() || torque_nm <= hold_nm || cmd.torque_nm <= hold_nm {
            return cmd;
        }
        let excess_nm_s = ctx.pending_impulse_nm_s * (1.0 - hold_nm / torque_nm);
        let pending_slip =
            r.upper_radius_m * excess_nm_s / (r.upper_inertia_kg_m2 * r.lower_radius_m * w2);
        if ctx.slip + pending_slip >= ctx.target_slip {
            cmd.torque_nm = hold_nm;
            cmd.governed = true;
        }
        cmd
    }
}

impl SlipRiseGuard {
    /// The command of this tick: the release (0 N m, `governed`) while the slip,
    /// extrapolated over the actuator's time constant, rises past `lambda_ref`, after the
    /// onset (`in_onset` false) and while the brake was at full duty or the guard released
    /// on the last tick.
    pub fn guard(
        &mut self,
        ctx: &LawContext<'_>,
        in_onset: bool,
        mut cmd: TorqueCommand,
    ) -> TorqueCommand {
        let horizon_s = 1.0 / ctx.actuator().rate_per_s;
        let rising = self.update(
            ctx.slip,
            ctx.road_speed_m_s,
            ctx.slip_ref,
            ctx.period_s,
            horizon_s,
        );
        let active = !in_onset && cmd.torque_nm > 0.0;
        if self.releases(rising, ctx.last_duty >= 1.0, active) {
            cmd.torque_nm = 0.0;
            cmd.governed = true;
        }
        cmd
    }
}
