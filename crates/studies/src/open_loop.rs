//! Constant-duty braking of the simulated rig (`absrig open-loop`).
//!
//! JSON keys (schema 1): `version`, `schema_version`, `schema_minor`, `command` =
//! "open-loop", `scenario`, `duty`, `stop_reason` ("below-stop-speed", "locked",
//! "time-limit"), `stop_time_s` and `stop_distance_m` (brake onset to the stop speed),
//! `final_slip`, `max_slip`, `locked_s` (time locked), `lock_onset_s` (null if it never
//! locked), `steps` (ticks), `period_s`, `initial_kinetic_energy_j`, `energy_balance_rel`
//! (kinetic energy lost minus integrated dissipation, relative to the loss).

use rig_loop::{Observer, OpenLoopSummary, SetupError, run_open_loop};
use rig_sim::Scenario;
use serde::Serialize;

use crate::report::Header;

/// Schema version of the `open-loop` report.
pub const SCHEMA_VERSION: u32 = 1;

/// The `open-loop` report.
#[derive(Debug, Clone, Serialize)]
pub struct OpenLoopReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// Scenario name.
    pub scenario: String,
    /// Control period (s).
    pub period_s: f64,
    /// The run's summary.
    #[serde(flatten)]
    pub summary: OpenLoopSummary,
}

/// A constant-duty run, checked and ready: [`OpenLoopRun::warnings`] before the run,
/// [`OpenLoopRun::run`] for the report.
#[derive(Debug)]
pub struct OpenLoopRun<'a> {
    scenario: &'a Scenario,
    duty: f64,
    warnings: Vec<String>,
}

impl<'a> OpenLoopRun<'a> {
    /// The run of `scenario` (valid) at `duty` (in [0, 1], validated by the caller): the
    /// work budget is checked (refused above the limit, a warning above the warning level).
    pub fn new(scenario: &'a Scenario, duty: f64) -> Result<Self, SetupError> {
        let stop = scenario.stop_conditions();
        let warnings = rig_loop::envelope::check_work(scenario, &stop, 0.0)?
            .into_iter()
            .collect();
        Ok(Self {
            scenario,
            duty,
            warnings,
        })
    }

    /// What the checks found.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Run to the stop, `observer` watching every tick.
    pub fn run(self, observer: &mut impl Observer) -> OpenLoopReport {
        let summary = run_open_loop(self.scenario, self.duty, observer);
        OpenLoopReport {
            header: Header::new("open-loop", SCHEMA_VERSION),
            scenario: self.scenario.name.clone(),
            period_s: self.scenario.plant.period_s,
            summary,
        }
    }
}
