//! The summary of a closed-loop run: the keys of `absrig run --json` after its header.

use serde::Serialize;

use crate::clock::RealtimeReport;
use crate::mismatch::Mismatch;

/// The figures of one closed-loop stop. Definitions: [`crate::metrics::RunMetrics`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Controller name (its law's: a built-in's, or a user law's own).
    pub controller: String,
    /// Noise seed of the plant.
    pub seed: u64,
    /// Control period (s).
    pub period_s: f64,
    /// Road-surface distance from brake onset to the stop (m).
    pub stop_distance_m: f64,
    /// Brake onset to the stop (s).
    pub stop_time_s: f64,
    /// Which stop condition ended the run: `below-stop-speed`, `locked` or `time-limit`; or
    /// `interrupted` (by the caller, e.g. Ctrl-C).
    pub stop_reason: &'static str,
    /// The stop speed of the road surface (km/h).
    pub stop_speed_kmh: f64,
    /// Target slip lambda*.
    pub slip_target: f64,
    /// RMS of true slip minus target over the window; NaN (`null`) if the window is empty
    /// (a stop shorter than the settling window).
    pub slip_rmse: f64,
    /// Fraction of window ticks with |slip - target| <= 0.02; NaN if the window is empty.
    pub slip_within_002: f64,
    /// Ticks in the window of `slip_rmse` (0: the stop ended before it began).
    pub slip_window_ticks: u64,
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
    /// Controller steps whose law gave an invalid command (not finite, or a duty outside
    /// [0, 1]), each answered by the safe action (`Flags::law_invalid`).
    pub law_invalid_ticks: u64,
    /// Longest stretch with braking requested and the brake released while the road is
    /// faster than the stop speed (s): the rig coasting under a brake request.
    pub longest_release_s: f64,
    /// The supervision checks and their fallback applied: `false` for a law declared an
    /// unsupervised baseline (`none`).
    pub supervised: bool,
    /// Where the controller's model of the rig differs from the plant (sensors and timing
    /// only when a scenario asks for it explicitly; mechanics, actuator, friction on purpose).
    pub mismatches: Vec<Mismatch>,
    /// Pacing report (only for a run paced to the wall clock).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub realtime: Option<RealtimeReport>,
    /// What the scenario asks that the controller handles with a caveat (outside the design
    /// box, a stop speed below the cut-off, a long run) and what the run did not do (a road
    /// change after the stop); omitted when empty.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

impl RunSummary {
    /// The figures that are not finite although they should be: everything except the
    /// documented `null`s (`recovery_s` and `alpha_settle_s` as `None`; `slip_rmse` and
    /// `slip_within_002` when the window is empty).
    pub fn non_finite_figures(&self) -> Vec<&'static str> {
        let window_empty = self.slip_window_ticks == 0;
        let figures = [
            ("period_s", self.period_s, false),
            ("stop_distance_m", self.stop_distance_m, false),
            ("stop_time_s", self.stop_time_s, false),
            ("stop_speed_kmh", self.stop_speed_kmh, false),
            ("slip_target", self.slip_target, false),
            ("slip_rmse", self.slip_rmse, window_empty),
            ("slip_within_002", self.slip_within_002, window_empty),
            ("max_slip", self.max_slip, false),
            ("wheel_lock_s", self.wheel_lock_s, false),
            ("recovery_s", self.recovery_s.unwrap_or(0.0), false),
            ("alpha_true_final", self.alpha_true_final, false),
            ("alpha_hat_final", self.alpha_hat_final, false),
            ("alpha_settle_s", self.alpha_settle_s.unwrap_or(0.0), false),
            ("mu_hat_abs_err_rms", self.mu_hat_abs_err_rms, false),
            ("saturated_frac", self.saturated_frac, false),
            ("longest_release_s", self.longest_release_s, false),
        ];
        figures
            .into_iter()
            .filter(|(_, v, may_be_nan)| !(v.is_finite() || (*may_be_nan && v.is_nan())))
            .map(|(name, _, _)| name)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use crate::{ClosedLoop, RunOptions};

    #[test]
    fn only_the_documented_nulls_may_be_missing() {
        let scenario = rig_sim::Scenario::builtin("wet").unwrap();
        let mut s = ClosedLoop::new(RunOptions::new(scenario).unwrap())
            .unwrap()
            .run(&mut ());
        assert!(s.non_finite_figures().is_empty());
        s.mu_hat_abs_err_rms = f64::NAN;
        s.stop_distance_m = f64::INFINITY;
        assert_eq!(
            s.non_finite_figures(),
            ["stop_distance_m", "mu_hat_abs_err_rms"]
        );
        // an empty window makes slip_rmse undefined by definition, not a failure
        let mut short = s.clone();
        (short.mu_hat_abs_err_rms, short.stop_distance_m) = (0.0, 1.0);
        (
            short.slip_window_ticks,
            short.slip_rmse,
            short.slip_within_002,
        ) = (0, f64::NAN, f64::NAN);
        assert!(short.non_finite_figures().is_empty());
        short.slip_window_ticks = 10;
        assert_eq!(short.non_finite_figures(), ["slip_rmse", "slip_within_002"]);
    }
}
