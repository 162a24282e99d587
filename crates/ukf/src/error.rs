//! Error type of the filter: small, `Copy`, no allocation.

use core::fmt;

/// Where in the filter a failure was detected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Validation of the initial state and covariance in [`crate::Ukf::new`].
    Initial,
    /// Validation of a state or covariance handed to [`crate::Ukf::set_state`] or
    /// [`crate::Ukf::reset_covariance`].
    Reset,
    /// Sigma points of the current (posterior) estimate: the Cholesky factor of
    /// `(n + lambda) P` at the start of [`crate::Ukf::predict`], or in
    /// [`crate::Ukf::update`] when the stored sigma points are stale and are redrawn.
    SigmaPoints,
    /// The process model `f` returned a NaN or an infinity for some sigma point.
    ProcessModel,
    /// The predicted mean or covariance (unscented transform of the propagated points plus
    /// `Q`) is not finite.
    Prior,
    /// The sigma points redrawn from the prior `(x_prior, P_prior)` at the end of
    /// [`crate::Ukf::predict`] (filterpy 2.0.0 behaviour, [`crate::UpdateSigmas::Redraw`]).
    PriorSigmaPoints,
    /// The measurement model `h` returned a NaN or an infinity for some sigma point.
    MeasurementModel,
    /// The measurement `z` handed to [`crate::Ukf::update`] is not finite.
    Measurement,
    /// The predicted measurement, the innovation covariance `S` or the cross covariance is
    /// not finite.
    Innovation,
    /// The updated mean or covariance is not finite, or the updated covariance is not
    /// positive definite.
    Posterior,
}

/// Which parameter of a constructor or setter was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Param {
    /// [`crate::MerweParams::spread_alpha`] is not finite or not `> 0`.
    SpreadAlpha,
    /// [`crate::MerweParams::prior_beta`] is not finite.
    PriorBeta,
    /// [`crate::MerweParams::secondary_kappa`] is not finite.
    SecondaryKappa,
    /// `n + lambda = spread_alpha^2 (n + secondary_kappa)` is not `> 0`, or the weights it
    /// gives are not finite.
    Scaling,
    /// The process noise `Q` is not finite, not symmetric or clearly not positive
    /// semidefinite.
    ProcessNoise,
    /// The measurement noise `R` is not finite, not symmetric or clearly not positive
    /// semidefinite.
    MeasurementNoise,
    /// State bounds with a NaN or with `lower > upper` in some component.
    Bounds,
    /// A NIS gate threshold that is NaN or not `> 0`.
    NisGate,
    /// A jitter that is NaN, negative or infinite.
    Jitter,
    /// A time step `dt` that is not finite.
    TimeStep,
}

/// Failure of a filter operation.
///
/// Every operation that returns this error leaves the filter exactly as it was before the
/// call (all work is done in temporaries and committed at the end).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UkfError {
    /// A covariance that must be factored (or checked) was not symmetric positive definite:
    /// its Cholesky factorization failed at `stage`.
    NotPositiveDefinite {
        /// Where the factorization failed.
        stage: Stage,
    },
    /// A NaN or an infinity appeared at `stage` (model output, measurement or result).
    NonFinite {
        /// Where the non-finite value was detected.
        stage: Stage,
    },
    /// The innovation covariance `S = sum Wc_i (h_i - z_pred)(h_i - z_pred)^T + R` is not
    /// positive definite, so the gain and the NIS cannot be computed.
    InnovationNotPositiveDefinite,
    /// A constructor or setter argument was rejected.
    InvalidParameter(Param),
}

impl Stage {
    /// What the stage is, as a noun phrase for messages ("the process model").
    pub const fn name(self) -> &'static str {
        match self {
            Self::Initial => "the initial state and covariance",
            Self::Reset => "the state or covariance handed to a reset",
            Self::SigmaPoints => "the sigma points of the posterior",
            Self::ProcessModel => "the process model",
            Self::Prior => "the prior (predicted mean and covariance)",
            Self::PriorSigmaPoints => "the sigma points redrawn from the prior",
            Self::MeasurementModel => "the measurement model",
            Self::Measurement => "the measurement",
            Self::Innovation => "the innovation",
            Self::Posterior => "the posterior (updated mean and covariance)",
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Param {
    /// What is wrong with the parameter, as a sentence fragment for messages.
    pub const fn problem(self) -> &'static str {
        match self {
            Self::SpreadAlpha => "spread_alpha is not finite or not > 0",
            Self::PriorBeta => "prior_beta is not finite",
            Self::SecondaryKappa => "secondary_kappa is not finite",
            Self::Scaling => {
                "the sigma-point scaling n + lambda is not > 0 or gives non-finite weights"
            }
            Self::ProcessNoise => {
                "the process noise Q is not finite, not symmetric or not positive semidefinite"
            }
            Self::MeasurementNoise => {
                "the measurement noise R is not finite, not symmetric or not positive semidefinite"
            }
            Self::Bounds => "the state bounds have a NaN or a lower bound above the upper one",
            Self::NisGate => "the NIS gate threshold is NaN or not > 0",
            Self::Jitter => "the jitter is NaN, negative or infinite",
            Self::TimeStep => "the time step dt is not finite",
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.problem())
    }
}

impl fmt::Display for UkfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotPositiveDefinite { stage } => {
                write!(f, "covariance not positive definite in {stage}")
            }
            Self::NonFinite { stage } => write!(f, "non-finite value in {stage}"),
            Self::InnovationNotPositiveDefinite => {
                f.write_str("innovation covariance not positive definite")
            }
            Self::InvalidParameter(p) => write!(f, "invalid parameter: {p}"),
        }
    }
}

impl core::error::Error for UkfError {}
