//! The summary of a closed-loop run: the keys of `absrig run --json` after its header.

use serde::Serialize;

use crate::clock::RealtimeReport;

/// The figures of one closed-loop stop. Definitions: [`crate::metrics::RunMetrics`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Controller name.
    pub controller: &'static str,
    /// Noise seed of the plant.
    pub seed: u64,
    /// Control period (s).
    pub period_s: f64,
    /// Road-surface distance from brake onset to the stop (m).
    pub stop_distance_m: f64,
    /// Brake onset to the stop (s).
    pub stop_time_s: f64,
    /// Target slip lambda*.
    pub slip_target: f64,
    /// RMS of true slip minus target over the window; NaN (`null`) if the window is empty
    /// (a stop shorter than the settling window).
    pub slip_rmse: f64,
    /// Fraction of window ticks with |slip - target| <= 0.02; NaN if the window is empty.
    pub slip_within_002: f64,
    /// Largest true slip.
    pub max_slip: f64,
    /// Time with true slip > 0.9 (s).
    pub wheel_lock_s: f64,
    /// Time after the last road change until the slip stays in the band for 50 ms (s);
    /// `None` without a road change, or if the slip does not recover before the stop.
    pub recovery_s: Option<f64>,
    /// True (patch-averaged) alpha at the stop.
    pub alpha_true_final: f64,
    /// Estimated alpha at the stop.
    pub alpha_hat_final: f64,
    /// `alpha_settle_s`, from the last road change if there is one (s); `None` if alpha_hat
    /// is not within 5 % at the stop.
    pub alpha_settle_s: Option<f64>,
    /// RMS of the scheduling friction error `mu_hat - mu(lambda*, v, alpha)`.
    pub mu_hat_abs_err_rms: f64,
    /// Ticks.
    pub steps: u64,
    /// Median wall time of `Controller::step` (ns).
    pub step_ns_p50: u64,
    /// 99th percentile (ns).
    pub step_ns_p99: u64,
    /// Largest (ns).
    pub step_ns_max: u64,
    /// Fraction of braking ticks with the torque command at a limit.
    pub saturated_frac: f64,
    /// Controller steps with a fault flag.
    pub faults: u64,
    /// Pacing report (only for a run paced to the wall clock).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub realtime: Option<RealtimeReport>,
    /// What the run did not do that the scenario asked for (a road change after the stop);
    /// omitted when empty.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}
