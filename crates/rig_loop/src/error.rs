//! Why a run cannot be set up. Each message names what the user wrote.

/// A run that cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] rig_sim::ConfigError),
    /// An unknown controller name.
    #[error("{origin} = {name}: unknown controller (use one of {allowed})")]
    UnknownController {
        /// Where the name came from (`--controller`, or the scenario's key).
        origin: String,
        /// The name given.
        name: String,
        /// The names allowed.
        allowed: String,
    },
    /// A bad value in the scenario's `[estimator]` table.
    #[error("estimator.{key} = {value}: {message}")]
    EstimatorValue {
        /// Key inside `[estimator]`, dotted (`rig.lever_angle_deg`).
        key: String,
        /// The value as written.
        value: String,
        /// What is wrong with it.
        message: String,
    },
    /// A bad key in the scenario's `[estimator]` table.
    #[error("estimator.{key}: {message}")]
    EstimatorKey {
        /// Key inside `[estimator]`, dotted.
        key: String,
        /// What is wrong with it.
        message: String,
    },
    /// The estimator's parameters after the overrides are invalid.
    #[error(transparent)]
    EstimatorParams(#[from] abs_rt::EstimatorError),
    /// The run starts outside what the controller can handle.
    #[error("{0}")]
    OutsideEnvelope(String),
    /// The run would take too long.
    #[error("{0}")]
    TooMuchWork(String),
    /// The stop conditions would not end the run.
    #[error("stop conditions: {0}")]
    StopConditions(String),
    /// The controller's parameters are invalid.
    #[error(transparent)]
    Controller(#[from] abs_rt::controller::ControllerError),
}
