//! A sliding-mode slip law with a boundary layer, written against the public law plug point
//! of `abs_rt` (`SlipLaw`), outside the library crates.
//!
//! The law is the classic first-order sliding-mode slip controller of Unsyal and Kachroo
//! ("Sliding mode measurement feedback control for antilock braking systems", IEEE
//! Transactions on Control Systems Technology 7(2), 271-281, 1999), with the boundary layer
//! of Slotine and Li (*Applied Nonlinear Control*, Prentice Hall, 1991, Sec. 7.2) against
//! chattering, on the rig's slip dynamics of Eq. (10)-(12) (the corrected constants of
//! Eq. 17, `rig_model::SlipConstants`):
//!
//! `lambda_dot = (f(lambda) + g(lambda) tau) / omega2`, `f = C3 S Mg`, `g = C3 S + C4`,
//! `S = S(mu_hat)` of Eq. (13).
//!
//! Sliding variable `sigma = lambda_hat - lambda_ref`. The command makes
//! `sigma_dot = -eta sat(sigma / phi)`:
//!
//! `tau = (omega2 (lambda_ref_dot - eta sat(sigma / phi)) - f) / g`,
//!
//! which at rest (`sigma = 0`, `lambda_ref` constant) is the equilibrium torque `tau*` of
//! Eq. (15). Inside the boundary layer the law is a proportional slip loop with the rate
//! `eta / phi` (1/s), kept below the brake actuator's bandwidth (`c31` = 20.4 1/s, the lag
//! the sliding mode does not model). Units: torques in N m, rates in 1/s.

use abs_rt::controller::{LawContext, LawOutput, SlipLaw};

/// The law's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingModeParams {
    /// Reaching rate `eta` (1/s): how fast `sigma` is driven to the layer.
    pub eta_per_s: f64,
    /// Boundary layer half-width `phi` (slip).
    pub boundary: f64,
}

impl SlidingModeParams {
    /// `eta` 0.5 /s, `phi` 0.08: a loop rate `eta / phi` of 6.25 1/s.
    pub const DEFAULT: Self = Self {
        eta_per_s: 0.5,
        boundary: 0.08,
    };
}

/// The sliding-mode slip law (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingMode {
    /// Its parameters.
    pub params: SlidingModeParams,
}

impl Default for SlidingMode {
    fn default() -> Self {
        Self {
            params: SlidingModeParams::DEFAULT,
        }
    }
}

impl SlipLaw for SlidingMode {
    fn name(&self) -> &str {
        "sliding-mode"
    }

    // no state: nothing to forget
    fn reset(&mut self) {}

    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        let rig = ctx.rig();
        // S(mu_hat) of Eq. (13); where it is undefined (mu past the lever's limit) the law
        // holds the torque the estimator sees
        let Some(s) = rig.lever().s_of_mu(ctx.mu_hat) else {
            return LawOutput::torque(ctx.brake_torque_hat_nm);
        };
        let k = rig.slip_constants(ctx.slip.clamp(0.0, 1.0));
        let f = k.drift(s, rig.lever_torque_nm);
        let g = k.input_gain(s);
        let sigma = ctx.slip_error();
        let sat = (sigma / self.params.boundary).clamp(-1.0, 1.0);
        // the reference's own rate during the start shaping
        let ref_rate = if ctx.ramp < 1.0 {
            ctx.target_slip / ctx.params.slip_ramp_s
        } else {
            0.0
        };
        let omega2 = ctx.lower_omega_rad_s.max(1.0);
        let torque_nm = (omega2 * (ref_rate - self.params.eta_per_s * sat) - f) / g;
        LawOutput {
            feedforward_nm: -f / g,
            ..LawOutput::torque(torque_nm)
        }
    }
}
