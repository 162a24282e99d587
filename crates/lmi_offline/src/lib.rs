//! # Offline gain-scheduled LQ synthesis for the ABS rig
//!
//! Sections 3.2, 3.3 and 5 of the seed paper, with the corrections of `shared/seed/ERRATA.md`
//! items 5-8, 10, 11: the slip dynamics of Eq. (10) linearized at lambda* (Eq. 14-17) with
//! the integrator of Eq. (18)-(19), written as a descriptor LPV system with an LFT that makes
//! every matrix affine in the scheduling parameters (Eq. 20), and the guaranteed-cost LQ LMI
//! of section 5.2 (Eq. 30-33) imposed at the 64 vertices of the parameter box, solved with
//! Clarabel. The why of the vertex conditions is in this crate's README.
//!
//! Pipeline: [`DesignConfig`] (TOML) -> [`DesignConfig::model`] -> [`synthesize`] ->
//! [`verify`] -> [`GainTable`] (JSON export and the Rust source that `abs_rt` includes).
#![deny(missing_docs)]

mod blas;
mod descriptor;
mod model;
mod rescale;
mod sdpa;
mod solve;
pub mod svec;
mod table;
mod verify;

pub use blas::{
    BLAS_CORETYPE, blas_core_name, blas_coretype_pinned, blas_threads, set_blas_threads,
    table_kernels_here, table_kernels_mismatch,
};
pub use descriptor::{Descriptor, N_ALG, N_DESC, N_PHYS};
pub use model::{
    DesignConfig, DesignModel, DesignRig, N_PARAMS, ParameterBox, PolytopeSpec, SlipConstants,
    SolveMethod, SolverOptions, VERTICES, Weights,
};
pub use solve::{Decision, LmiBlock, Mode, N_VARS, SdpProblem, Synthesis, sdp_problem, synthesize};
pub use table::{GainTable, TABLE_FORMAT_VERSION, config_hash};
pub use verify::{Verification, physical_decision, verify};

/// Why a synthesis could not be done. Messages name the key and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthesisError {
    /// An input value outside its allowed range.
    #[error("{key} = {value}: {allowed}")]
    Invalid {
        /// Dotted config key.
        key: String,
        /// The value as text.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The config file could not be read or parsed.
    #[error("{path}: {message}")]
    Config {
        /// File.
        path: String,
        /// Parser or OS message.
        message: String,
    },
    /// The solver did not certify a solution.
    #[error(
        "solver status {status} after {iterations} iterations: the LMI is infeasible or badly posed for these inputs"
    )]
    NotSolved {
        /// Clarabel's status.
        status: String,
        /// Iterations used.
        iterations: u32,
    },
    /// The solver could not be set up.
    #[error("solver setup failed: {0}")]
    Setup(String),
    /// The verification grid reached a friction value where `S(mu)` of Eq. (13) is not
    /// defined (the config only checks the two ends of `polytope.mu`).
    #[error(
        "verification grid: S(mu) = mu / (L (sin phi - mu cos phi)) is not defined at mu = {mu}"
    )]
    FrictionFactorUndefined {
        /// The friction value.
        mu: f64,
    },
}

impl SynthesisError {
    pub(crate) fn invalid(key: &str, value: f64, allowed: &str) -> Self {
        Self::Invalid {
            key: key.into(),
            value: format!("{value}"),
            allowed: allowed.into(),
        }
    }

    pub(crate) fn invalid2(key: &str, value: [f64; 2], allowed: &str) -> Self {
        Self::Invalid {
            key: key.into(),
            value: format!("[{}, {}]", value[0], value[1]),
            allowed: allowed.into(),
        }
    }
}

/// Read and validate a config file.
pub fn load_config(path: &std::path::Path) -> Result<DesignConfig, SynthesisError> {
    let text = std::fs::read_to_string(path).map_err(|e| SynthesisError::Config {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let config: DesignConfig = toml::from_str(&text).map_err(|e| SynthesisError::Config {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    config.model()?;
    Ok(config)
}
