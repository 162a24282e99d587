//! The friction estimate the controller hands its law: `mu_hat`.

use super::law::MuSource;
use super::{Core, Flags, Inputs};
use crate::gain_table;
use crate::road_estimator::EstimatorOutput;

impl Core {
    /// Friction estimate: `mu_hat` follows the estimator's scheduling friction
    /// mu(lambda*, v, alpha_hat), or the true friction for a law on [`MuSource::True`]
    /// (`oracle`), clamped into the gain table's range and rate-limited to
    /// `mu_rate_limit_per_s` (it jumps to its first value at brake onset). When the estimator
    /// is degraded or the friction is not finite, the last good `mu_hat` is held (flagged).
    pub(super) fn update_mu_hat(
        &mut self,
        est: &EstimatorOutput,
        inputs: &Inputs,
        flags: &mut Flags,
    ) {
        let true_mu = self.policy.mu_source == MuSource::True;
        let candidate = if true_mu && inputs.true_mu.is_finite() {
            inputs.true_mu
        } else {
            est.scheduling_mu
        };
        if est.health.degraded() && !true_mu {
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
