//! Metrics: observers that turn the records of a run into its figures. They read the
//! simulator's truth and the controller's outputs only (never wall-clock time), so they are
//! the same on every machine and in every replay.
//!
//! Definitions (the keys of `absrig run --json`): [`RunMetrics`]. Times are counted from
//! brake onset, the start of the first tick with a brake request (time 0 for a run that brakes
//! from its first tick).

mod estimator_metrics;
mod recovery;
mod road_changes;
mod run_metrics;
mod slip_window;
mod timing;

pub use estimator_metrics::{EstimatorFigures, EstimatorMetrics};
pub use recovery::{BandSample, RECOVERY_HOLD_S, RECOVERY_WINDOW_S, recovery_time};
pub use road_changes::{RoadChange, RoadChangeDetector};
pub use run_metrics::{COAST_S, RELEASED_TORQUE_NM, RunMetrics, coasts};
pub use slip_window::SlipWindow;
pub use timing::{StepTimes, StepTiming};

/// Start of the slip-statistics window after brake onset (s).
pub const SETTLE_WINDOW_S: f64 = 0.3;
/// Exclusion from the slip statistics after each road change (s).
pub const CHANGE_EXCLUSION_S: f64 = 0.3;
/// Band of `slip_within_002` and `recovery_s` (slip).
pub const SLIP_BAND: f64 = 0.02;
/// True slip above which the wheel counts as locked for `wheel_lock_s`.
pub const LOCK_SLIP: f64 = 0.9;

/// The `q`-quantile of sorted values by the nearest rank, `sorted[round((n - 1) q)]`;
/// `None` if there are none.
pub fn percentile<T: Copy>(sorted: &[T], q: f64) -> Option<T> {
    let last = sorted.len().checked_sub(1)?;
    let i = (last as f64 * q.clamp(0.0, 1.0)).round() as usize;
    sorted.get(i.min(last)).copied()
}
