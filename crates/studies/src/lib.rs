//! # studies: what absrig does with the engine, for every front end
//!
//! Between the engine (`rig_loop`, `rig_log`, `campaign`) and the front ends (the `absrig`
//! command line and the Python extension): the scorecard over any set of named controllers,
//! user laws included ([`compare`], [`Contender`]), the estimation study ([`estimate`]), the
//! verification of a log by replay ([`replay`]), and the report types behind every `--json`
//! with their construction ([`report::Header`] and one module per report). Neither front end
//! holds logic the other needs: the command line parses, prints and picks exit codes, the
//! Python extension converts and calls.
//!
//! Nothing here prints. What a study finds before or during its work that the user should
//! know (a long run, a caveat of the scenario) is returned as warnings beside the figures
//! (`RunSummary::warnings`, [`estimate::EstimateReport::warnings`],
//! [`open_loop::OpenLoopRun::warnings`]); the front end says them.
//!
//! Errors are specific types with `Display` that name the key, flag or argument and the
//! value, as the engine's do; [`error_chain`] gives an error and its sources on one line,
//! as the command line prints them.
#![deny(missing_docs)]

pub mod campaign;
pub mod compare;
pub mod conformance;
pub mod curves;
pub mod estimate;
pub mod log_info;
pub mod open_loop;
pub mod replay;
pub mod report;
pub mod run;

/// The contenders of a study: a built-in, or a user's slip law made fresh for each run
/// (`rig_loop::contender`, which the campaign takes too).
pub use rig_loop::{BoxedLaw, Contender, LawFactory};

/// Version of absrig (every crate of the workspace has the same), printed in every JSON
/// report as `version`.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Control period `T` of the rig loop (s): the vendor software samples the encoders and
/// updates the brake PWM every 1 ms. Simulator ticks, estimator steps and controller steps
/// all run at this period unless a scenario file overrides it.
pub const DEFAULT_CONTROL_PERIOD_S: f64 = 1e-3;

/// km/h to m/s.
pub const KMH_TO_M_S: f64 = 1.0 / 3.6;

/// Lowest road speed of the friction curve (`absrig curves --speed-kmh`, km/h). The curve
/// changes little below it (on wet, mu(0.2) is 0.2007 at 0.1 km/h and 0.2024 in the limit of
/// zero speed), while an open bound at 0 lets a subnormal speed through that underflows to
/// 0 m/s and gives mu = 0 everywhere. 0.1 km/h is also well below the smallest stop speed of
/// a scenario (0.5 km/h).
pub const SPEED_KMH_MIN: f64 = 0.1;

/// Highest road speed of the friction curve (km/h), as for scenarios.
pub const SPEED_KMH_MAX: f64 = 200.0;

/// Which encoders the estimator uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum MeasureArg {
    /// Both wheel encoders (default).
    Both,
    /// The upper wheel only (the paper's Eq. 22).
    Upper,
}

/// The estimator's friction model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ModelArg {
    /// The plant's average lumped model (default).
    Lumped,
    /// The paper's point-contact Eq. (23).
    PointContact,
}

/// An error and its sources on one line, joined by `": "` (what the command line prints
/// after `error: `). A source whose message already ends the text (an error that says its
/// source in its own message) is not said twice.
pub fn error_chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(e) = source {
        let said = e.to_string();
        if !text.ends_with(&said) {
            text.push_str(": ");
            text.push_str(&said);
        }
        source = e.source();
    }
    text
}
