//! # absrig application library
//!
//! The `absrig` binary is a thin shell over this library: each subcommand is a function that
//! takes parsed, validated arguments and returns a report struct, which the binary prints as
//! text or as one JSON object (`--json`). Integration tests call the same functions, or the
//! binary itself (`tests/`).
#![deny(missing_docs)]

pub mod cli;
pub mod commands;
pub mod report;

/// Version of this package, printed in every JSON report as `version`.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Control period `T` of the rig loop (s): the vendor software samples the encoders and
/// updates the brake PWM every 1 ms. Simulator ticks, estimator steps and controller steps
/// all run at this period unless a scenario file overrides it.
pub const DEFAULT_CONTROL_PERIOD_S: f64 = 1e-3;

/// km/h to m/s.
pub const KMH_TO_M_S: f64 = 1.0 / 3.6;
