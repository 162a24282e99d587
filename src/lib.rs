//! # absrig application library
//!
//! The `absrig` binary is a thin shell over this library: each subcommand is a function that
//! takes parsed, validated arguments, calls the `studies` crate (the scorecard, the
//! estimation study, log replay, the report types behind every `--json`) and returns its
//! report, which the binary prints as text or as one JSON object (`--json`); warnings are
//! said on stderr here. Integration tests call the same functions, or the binary itself
//! (`tests/`).
#![deny(missing_docs)]

pub mod cli;
pub mod commands;
pub mod report;

pub use studies::{DEFAULT_CONTROL_PERIOD_S, KMH_TO_M_S, VERSION};
