//! The report of one closed-loop run (`absrig run --json`, and each run of the scorecard).
//!
//! ## Keys (schema 1)
//!
//! * `version`, `schema_version`, `schema_minor`, `command` = "run", then the keys of
//!   [`rig_loop::RunSummary`], defined in `rig_loop::metrics::RunMetrics`: `scenario`,
//!   `controller`, `seed`, `period_s`, `stop_distance_m`, `stop_time_s`, `slip_target`,
//!   `slip_rmse`, `slip_within_002`, `max_slip`, `wheel_lock_s`, `recovery_s`,
//!   `alpha_true_final`, `alpha_hat_final`, `alpha_settle_s`, `mu_hat_abs_err_rms`, `steps`,
//!   `step_ns_p50`, `step_ns_p99`, `step_ns_max` (wall time of `Controller::step`),
//!   `saturated_frac`, `faults`, `law_invalid_ticks`, `longest_release_s`, `supervised`.
//! * `realtime`: for a paced run, the pacing report (`jitter_us_p99`, `jitter_us_max`,
//!   `deadline_misses`).
//! * `stop_reason` (`below-stop-speed`, `locked`, `time-limit`, `interrupted`),
//!   `stop_speed_kmh`, `slip_window_ticks` (0: the stop ended before the window of
//!   `slip_rmse` began, which is then `null`), `mismatches` (where the controller's model
//!   differs from the plant).
//! * `warnings`: caveats found before the run (outside the design box, a stop speed below the
//!   cut-off, a long run) and what the scenario asked for and the run never did (a road
//!   change scheduled after the stop); omitted when there is none.
//! * `log_path` (the MCAP log, `null` without one), `log_dropped` (records a paced run could
//!   not queue), `log_lost` (records lost to a write error).
//!
//! `null`s: `recovery_s` without a road change or without a recovery before the stop,
//! `alpha_settle_s` when alpha_hat is not within 5 % at the stop, `slip_rmse` and
//! `slip_within_002` when `slip_window_ticks` is 0.

use rig_loop::RunSummary;
use serde::Serialize;

use crate::report::Header;

/// Schema version of the `run` report.
pub const SCHEMA_VERSION: u32 = 1;

/// The `run` summary: the header and the engine's summary.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// The run's figures.
    #[serde(flatten)]
    pub summary: RunSummary,
    /// The MCAP log.
    #[serde(flatten)]
    pub log: LogFields,
    /// How many of the summary's warnings were found before the run (the front end said
    /// them then; the rest came with the summary).
    #[serde(skip)]
    pub warned_before_run: usize,
    /// What went wrong with the log (its report), if it is incomplete.
    #[serde(skip)]
    pub log_problem: Option<String>,
}

/// The log's keys of the `run` summary.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct LogFields {
    /// Where the MCAP log is (`None` without one).
    pub log_path: Option<String>,
    /// Records a paced run could not queue for the log (the queue was full).
    pub log_dropped: u64,
    /// Records lost to a write error.
    pub log_lost: u64,
}

impl RunReport {
    /// The report of a run without a log.
    pub fn new(summary: RunSummary) -> Self {
        Self {
            header: Header::new("run", SCHEMA_VERSION),
            summary,
            log: LogFields::default(),
            warned_before_run: 0,
            log_problem: None,
        }
    }
}
