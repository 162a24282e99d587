//! The road estimator's UKF, of either measurement size, behind one interface: what the
//! estimator does with it does not depend on how many encoders it reads, except the
//! measurement itself ([`Encoders`]).

use nalgebra::{SMatrix, SVector};
use ukf::{RecoveryPolicy, Ukf, UkfError, UkfModel, UpdateSigmas};

use super::model::{
    H_BOTH_ENCODERS, H_UPPER_ENCODER, IDX_TH1, IDX_TH2, ProcessModel, STATE_DIM, StateMatrix,
    StateVector,
};
use super::{EstimatorError, EstimatorHealth, EstimatorParams, MeasurementMode};

/// Jitter of the automatic covariance repair (absolute, added to the diagonal).
const REPAIR_JITTER: f64 = 1e-14;

/// The filter: both encoders measured, or the upper one only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Filter {
    Both(Ukf<STATE_DIM, 2>),
    Upper(Ukf<STATE_DIM, 1>),
}

impl Filter {
    /// The filter of `params.measurement`, at `x0` with covariance `p0` and process noise
    /// `q`, with the estimator's bounds, NIS gate and covariance repair.
    pub(super) fn new(
        params: &EstimatorParams,
        x0: StateVector,
        p0: StateMatrix,
        q: StateMatrix,
    ) -> Result<Self, EstimatorError> {
        Ok(match params.measurement {
            MeasurementMode::BothEncoders => Self::Both(configured(params, x0, p0, q)?),
            MeasurementMode::UpperEncoderOnly => Self::Upper(configured(params, x0, p0, q)?),
        })
    }

    /// The filter, whichever its measurement.
    pub(super) fn get(&self) -> &dyn AngleFilter {
        match self {
            Self::Both(f) => f,
            Self::Upper(f) => f,
        }
    }

    /// The filter, whichever its measurement, to change.
    pub(super) fn get_mut(&mut self) -> &mut dyn AngleFilter {
        match self {
            Self::Both(f) => f,
            Self::Upper(f) => f,
        }
    }
}

/// A UKF with `M` measurements, `R = angle_measurement_rad^2 I`, set up as the module docs
/// say: speeds, torque and alpha boxed, the optional NIS gate, symmetrize-and-jitter repair.
fn configured<const M: usize>(
    params: &EstimatorParams,
    x0: StateVector,
    p0: StateMatrix,
    q: StateMatrix,
) -> Result<Ukf<STATE_DIM, M>, EstimatorError> {
    let r = SMatrix::<f64, M, M>::identity() * params.noise.angle_measurement_variance_rad2();
    let mut f = Ukf::new(x0, p0, q, r, params.merwe).map_err(EstimatorError::Filter)?;
    let inf = f64::INFINITY;
    let lower = SVector::from([-inf, 0.0, 0.0, params.alpha_min, 0.0, -inf, -inf]);
    let upper = SVector::from([inf, inf, inf, params.alpha_max, inf, inf, inf]);
    f.set_state_bounds(lower, upper)
        .map_err(EstimatorError::Filter)?;
    f.set_nis_gate(params.nis_gate)
        .map_err(EstimatorError::Filter)?;
    // the update is linear (`update_linear`): the redraw's factor of the prior is not needed
    f.set_update_sigmas(UpdateSigmas::Deferred);
    f.set_recovery_policy(RecoveryPolicy::SymmetrizeAndJitter {
        jitter: REPAIR_JITTER,
    })
    .map_err(EstimatorError::Filter)?;
    Ok(f)
}

/// The wheel angles measured at one sample (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct WheelAngles {
    /// Upper wheel.
    pub(super) upper_rad: f64,
    /// Lower wheel.
    pub(super) lower_rad: f64,
}

/// What one call propagates: `predicts` periods of `period_s` with `duty`, and the
/// covariance to fall back on after a failure.
#[derive(Debug, Clone, Copy)]
pub(super) struct Propagation<'a> {
    pub(super) model: &'a ProcessModel,
    pub(super) duty: f64,
    pub(super) period_s: f64,
    pub(super) predicts: u32,
    pub(super) fallback_covariance: &'a StateMatrix,
}

/// What the estimator does with its filter.
pub(super) trait AngleFilter {
    /// The state estimate.
    fn state(&self) -> &StateVector;
    /// Its covariance.
    fn covariance(&self) -> &StateMatrix;
    /// Replaces the state (fails, unchanged, on a non-finite state).
    fn set_state(&mut self, x: StateVector) -> Result<(), UkfError>;
    /// Replaces the covariance (fails, unchanged, if it is not positive definite).
    fn reset_covariance(&mut self, p: StateMatrix) -> Result<(), UkfError>;
    /// Predicts over the propagation and, if `angles` are given, updates with them; with
    /// the fallback policy of the module docs. Returns the NIS of the update.
    fn predict_then_update(
        &mut self,
        propagation: &Propagation<'_>,
        angles: Option<WheelAngles>,
        health: &mut EstimatorHealth,
    ) -> Option<f64>;
    /// Sets the angle states to the measured angles (those the filter measures).
    fn anchor_angles(&mut self, angles: WheelAngles) -> Result<(), UkfError>;
}

/// What depends on the encoders a filter with `M` measurements reads.
pub(super) trait Encoders<const M: usize> {
    /// `h(x) = H x` selects the measured angles.
    const H: SMatrix<f64, M, STATE_DIM>;
    /// The measurement vector of the angles.
    fn measurement(angles: WheelAngles) -> SVector<f64, M>;
    /// Writes the measured angles into `x`.
    fn anchor(angles: WheelAngles, x: &mut StateVector);
}

impl Encoders<2> for Ukf<STATE_DIM, 2> {
    const H: SMatrix<f64, 2, STATE_DIM> = H_BOTH_ENCODERS;
    fn measurement(angles: WheelAngles) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(angles.upper_rad, angles.lower_rad)
    }
    fn anchor(angles: WheelAngles, x: &mut StateVector) {
        x[IDX_TH1] = angles.upper_rad;
        x[IDX_TH2] = angles.lower_rad;
    }
}

impl Encoders<1> for Ukf<STATE_DIM, 1> {
    const H: SMatrix<f64, 1, STATE_DIM> = H_UPPER_ENCODER;
    fn measurement(angles: WheelAngles) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(angles.upper_rad)
    }
    /// The lower encoder is not measured in this mode: its angle keeps the model's.
    fn anchor(angles: WheelAngles, x: &mut StateVector) {
        x[IDX_TH1] = angles.upper_rad;
    }
}

impl<const M: usize> AngleFilter for Ukf<STATE_DIM, M>
where
    Self: Encoders<M>,
    ProcessModel: UkfModel<STATE_DIM, M, Input = f64>,
{
    fn state(&self) -> &StateVector {
        self.x()
    }

    fn covariance(&self) -> &StateMatrix {
        self.p()
    }

    fn set_state(&mut self, x: StateVector) -> Result<(), UkfError> {
        Ukf::set_state(self, x)
    }

    fn reset_covariance(&mut self, p: StateMatrix) -> Result<(), UkfError> {
        Ukf::reset_covariance(self, p)
    }

    /// The measurement `z = H x` is linear (`h` selects the angles), so the update is the
    /// closed-form [`Ukf::update_linear`] (equal to the sigma-point update up to rounding).
    /// A failed stage falls back (`fall_back`) and ends the call.
    fn predict_then_update(
        &mut self,
        propagation: &Propagation<'_>,
        angles: Option<WheelAngles>,
        health: &mut EstimatorHealth,
    ) -> Option<f64> {
        for _ in 0..propagation.predicts {
            match self.predict(propagation.model, &propagation.duty, propagation.period_s) {
                Ok(rep) => health.covariance_repaired |= rep.recovery != ukf::Recovery::None,
                Err(_) => {
                    health.predict_failed = true;
                    fall_back(self, propagation, health);
                    return None;
                }
            }
        }
        let z = Self::measurement(angles?);
        match self.update_linear(&Self::H, &z) {
            Ok(rep) => {
                health.covariance_repaired |= rep.recovery != ukf::Recovery::None;
                // `accepted` is false only with a NIS gate set
                if !rep.accepted {
                    health.measurement_rejected = true;
                }
                Some(rep.nis)
            }
            Err(_) => {
                health.update_failed = true;
                fall_back(self, propagation, health);
                None
            }
        }
    }

    fn anchor_angles(&mut self, angles: WheelAngles) -> Result<(), UkfError> {
        let mut x = *self.x();
        Self::anchor(angles, &mut x);
        Ukf::set_state(self, x)
    }
}

/// After a stage failed even with the automatic repair: the state is kept and the covariance
/// reset to the fallback (flagged if that worked).
fn fall_back<const M: usize>(
    f: &mut Ukf<STATE_DIM, M>,
    propagation: &Propagation<'_>,
    health: &mut EstimatorHealth,
) {
    if f.reset_covariance(*propagation.fallback_covariance).is_ok() {
        health.covariance_reset = true;
    }
}
