//! The campaign's report (`absrig campaign --json`, `summary.json`, and the summary of the
//! Python package's Dask campaign): the header, where the spec came from, the summary of the
//! rows (`campaign::summarize`).
//!
//! JSON (schema 1): `version`, `schema_version`, `schema_minor`, `command` = "campaign",
//! `spec_origin` (the spec file, or the built-in default), then the keys of
//! `campaign::Summary`: `spec`, `seed`, `runs`, `invalid_draws`, `reachable_runs`,
//! `road_change_runs`, `bound`, and `controllers.<name>` with `runs`, `lock_runs`,
//! `lock_runs_beyond_bound`, `nan_runs`, `panic_runs`, `error_runs`, `fault_runs`,
//! `degraded_runs`, `time_limit_runs`, `coast_runs` and the distributions `slip_rmse`,
//! `slip_rmse_reachable`, `max_slip`, `recovery_s`, `wheel_lock_s`, `stop_vs_oracle`,
//! `stop_vs_none` as `{median, p95, max, count}` (`schemas/campaign.schema.json`).

use campaign::{Row, Spec, Summary};
use serde::Serialize;

use crate::report::Header;

/// Schema version of the `campaign` report.
pub const SCHEMA_VERSION: u32 = 1;

/// The campaign's report: the header, where the spec came from, the summary.
#[derive(Debug, Clone, Serialize)]
pub struct CampaignReport {
    /// Common header.
    #[serde(flatten)]
    pub header: Header,
    /// The spec file, or the built-in default.
    pub spec_origin: String,
    /// The summary.
    #[serde(flatten)]
    pub summary: Summary,
    /// The rows, in run order (not in the JSON).
    #[serde(skip)]
    pub rows: Vec<Row>,
    /// Wall time of the runs (s), if the caller measured it; not in the JSON.
    #[serde(skip)]
    pub wall_s: f64,
    /// Threads used, if the caller says; not in the JSON.
    #[serde(skip)]
    pub jobs: usize,
}

/// The report of `rows` of the campaign of `spec` with seed `seed` (from any split of the
/// runs, in any order: the rows are sorted by run index, and the summary is computed from
/// them alone).
pub fn report(spec: &Spec, seed: u64, mut rows: Vec<Row>) -> CampaignReport {
    rows.sort_by_key(|r| r.run);
    CampaignReport {
        header: Header::new("campaign", SCHEMA_VERSION),
        spec_origin: spec.origin.clone(),
        summary: campaign::summarize(&spec.name, seed, &rows),
        rows,
        wall_s: 0.0,
        jobs: 0,
    }
}
