//! Engagement: whether this tick brakes under control (brake request, cut-off release), the
//! road prior at brake onset, and the slip reference ramped from onset.

use super::torque_law::SlipIntegral;
use super::{Core, Phase};
use crate::road_estimator::EstimatorOutput;

/// What the brake request and the phase leave to do this tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Engagement {
    /// No brake request: brake released, controller state reset.
    Idle,
    /// Below the cut-off speed since braking began: brake released until the request is
    /// withdrawn.
    Released,
    /// Brake under control.
    Braking,
    /// Brake under the fallback law: a supervision check tripped, so the speed estimate is
    /// not trusted and no cut-off applies (`Phase::Fallback`).
    Fallback,
}

/// The slip reference of a braking tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SlipReference {
    /// Fraction of the start shaping reached, in [0, 1]: the reference and the feedforward
    /// are this fraction of their targets.
    pub(super) ramp: f64,
    /// `lambda_ref`.
    pub(super) slip: f64,
    /// `lambda_hat - lambda_ref`: positive when there is too much slip.
    pub(super) error: f64,
}

impl Core {
    /// At brake onset (the first request since idle) the road estimate restarts from its
    /// prior (`RoadEstimator::reset_road_prior`): what alpha did while rolling free is no
    /// information about the road. On success `est` becomes the reset estimate. Returns
    /// `true` if the reset failed (covariance not positive definite): the estimate is left
    /// as it was, and the tick reports a degraded estimator.
    pub(super) fn reset_road_prior_at_onset(
        &mut self,
        brake_request: bool,
        est: &mut EstimatorOutput,
    ) -> bool {
        if !(brake_request && self.road_prior_pending) {
            return false;
        }
        self.road_prior_pending = false;
        self.apply_radius_calibration(est.normal_force_n);
        match self.estimator.reset_road_prior() {
            Ok(()) => {
                *est = *self.estimator.last_output();
                false
            }
            Err(_) => true,
        }
    }

    /// At brake onset, the upper radius measured while rolling free, if there was enough
    /// rolling (`radius_calibration`), goes into the estimator's model (which rebuilds its
    /// output with it, so the reset below reports the calibrated slip).
    fn apply_radius_calibration(&mut self, normal_force_n: f64) {
        let params = self.estimator.params();
        if let Some(radius_m) = self.calibration.upper_radius_m(params, normal_force_n) {
            // refused only for a non-finite or non-positive radius, which `upper_radius_m`
            // does not return: the model then keeps its radius
            if self.estimator.set_upper_radius_m(radius_m).is_ok() {
                // the brake-work check weighs the road wheel's momentum by r1 / r2
                self.work_check =
                    super::supervision::BrakeWorkCheck::for_estimator(self.estimator.params());
            }
        }
    }

    /// Engagement. Without a brake request the fallback's integrator and the ramp are reset
    /// and the next request will restart the road prior (and reset the law). Below the cut-off road speed slip is
    /// ill-defined, so once braking has reached it the brake stays released until the
    /// request is withdrawn; but only on a trusted speed estimate: once a supervision check
    /// has tripped (`trusted` false) the fallback brakes, released or not, until the request
    /// is withdrawn (a wrong speed must not release the brake for good).
    pub(super) fn engage(
        &mut self,
        brake_request: bool,
        road_speed_m_s: f64,
        trusted: bool,
    ) -> Engagement {
        if !brake_request {
            self.road_prior_pending = true;
            self.phase = Phase::Idle;
            self.braking_ticks = 0;
            self.onset = true;
            self.fallback_integral = SlipIntegral::default();
            return Engagement::Idle;
        }
        if !trusted {
            return Engagement::Fallback;
        }
        // the cut-off reads the speed estimate only once the brake-work check verified it
        if self.phase == Phase::Released
            || (self.phase == Phase::Braking
                && road_speed_m_s < self.p.cutoff_speed_m_s
                && self.work_check.verified())
        {
            self.phase = Phase::Released;
            return Engagement::Released;
        }
        Engagement::Braking
    }

    /// Starts a braking tick: `lambda_ref` ramps linearly from 0 to lambda* over
    /// `slip_ramp_s` after brake onset (the shaped start), and the feedforward with it.
    pub(super) fn begin_braking_tick(&mut self, slip_hat: f64) -> SlipReference {
        self.phase = Phase::Braking;
        self.braking_ticks += 1;
        self.onset &= slip_hat < self.p.target_slip;
        let t_brake = self.braking_ticks as f64 * self.p.estimator.period_s;
        let ramp = (t_brake / self.p.slip_ramp_s).min(1.0);
        let slip = self.p.target_slip * ramp;
        SlipReference {
            ramp,
            slip,
            error: slip_hat - slip,
        }
    }
}

/// The estimate can be controlled on: the slip, the road-wheel speed and the brake torque
/// the laws read are finite.
pub(super) fn estimate_usable(est: &EstimatorOutput) -> bool {
    est.slip.is_finite()
        && est.state.lower_omega_rad_s.is_finite()
        && est.state.brake_torque_nm.is_finite()
}
