//! The summary of a campaign: per controller, the counts and the distributions of its
//! figures over the runs, computed from the rows alone (sorted by run index), so it is the
//! same however the runs were spread over threads or machines.

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use crate::row::{Row, RunResult, Status};

/// Median, 95th percentile and largest value of a figure over the runs where it is
/// defined, by the nearest rank (`rig_loop::metrics::percentile`); `null`s when `count` is 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Distribution {
    /// Median.
    pub median: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
    /// Runs where the figure is defined.
    pub count: u64,
}

impl Distribution {
    /// Of these values (any order).
    pub fn of(mut values: Vec<f64>) -> Self {
        values.sort_by(f64::total_cmp);
        let q = |q| rig_loop::metrics::percentile(&values, q);
        Self {
            median: q(0.5),
            p95: q(0.95),
            max: values.last().copied(),
            count: values.len() as u64,
        }
    }
}

/// One controller over the campaign. Counts are of runs (draws).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// Runs on a valid draw.
    pub runs: u64,
    /// Runs with the wheel locked (true slip above 0.9) at some tick.
    pub lock_runs: u64,
    /// Runs locked longer than the bound's lock plus 50 ms (`crate::bound`).
    pub lock_runs_beyond_bound: u64,
    /// Runs with a figure that is not finite and not a documented `null`
    /// (`RunSummary::non_finite_figures`).
    pub nan_runs: u64,
    /// Runs that panicked (caught).
    pub panic_runs: u64,
    /// Runs that could not be set up.
    pub error_runs: u64,
    /// Runs with a fault flag on some controller step.
    pub fault_runs: u64,
    /// Runs with the estimator degraded on some controller step.
    pub degraded_runs: u64,
    /// Runs ended by the time limit.
    pub time_limit_runs: u64,
    /// Runs with the brake released for at least 1 s while braking was requested above the
    /// stop speed (the rig coasting).
    pub coast_runs: u64,
    /// Slip RMSE.
    pub slip_rmse: Distribution,
    /// Slip RMSE over the draws where the target slip is reachable.
    pub slip_rmse_reachable: Distribution,
    /// Largest slip.
    pub max_slip: Distribution,
    /// Recovery after the last road change (s).
    pub recovery_s: Distribution,
    /// Lock time (s).
    pub wheel_lock_s: Distribution,
    /// Stop distance relative to `oracle`'s (fraction).
    pub stop_vs_oracle: Distribution,
    /// Stop distance relative to full braking, `none` (fraction).
    pub stop_vs_none: Distribution,
}

/// The bound over the campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundSummary {
    /// Draws with a road change (where the bound is its own run).
    pub runs_with_changes: u64,
    /// Draws where even the bound locks the wheel.
    pub lock_runs: u64,
    /// The bound's lock time (s).
    pub wheel_lock_s: Distribution,
    /// How long the bound released the brake (s).
    pub released_s: Distribution,
}

/// The campaign's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The spec's name.
    pub spec: String,
    /// The campaign's seed.
    pub seed: u64,
    /// Rows summarized.
    pub runs: u64,
    /// Draws that are not valid scenarios.
    pub invalid_draws: u64,
    /// Draws where the target slip is reachable.
    pub reachable_runs: u64,
    /// Draws with a road change.
    pub road_change_runs: u64,
    /// The bound.
    pub bound: BoundSummary,
    /// Per controller, in the rows' order.
    #[serde(serialize_with = "as_map")]
    pub controllers: Vec<(String, ControllerSummary)>,
}

fn as_map<S: Serializer>(entries: &[(String, ControllerSummary)], s: S) -> Result<S::Ok, S::Error> {
    let mut map = s.serialize_map(Some(entries.len()))?;
    for (k, v) in entries {
        map.serialize_entry(k, v)?;
    }
    map.end()
}

fn controller(rows: &[&Row], name: &str) -> ControllerSummary {
    let results: Vec<(&Row, &RunResult)> = rows
        .iter()
        .filter_map(|row| row.result(name).map(|r| (*row, r)))
        .collect();
    let count =
        |f: &dyn Fn(&RunResult) -> bool| results.iter().filter(|(_, r)| f(r)).count() as u64;
    let dist = |f: &dyn Fn(&Row, &RunResult) -> Option<f64>| {
        Distribution::of(results.iter().filter_map(|(row, r)| f(row, r)).collect())
    };
    ControllerSummary {
        runs: results.len() as u64,
        lock_runs: count(&|r| r.wheel_lock_s.is_some_and(|l| l > 0.0)),
        lock_runs_beyond_bound: count(&|r| r.lock_beyond_bound == Some(true)),
        nan_runs: count(&|r| !r.non_finite.is_empty()),
        panic_runs: count(&|r| r.status == Status::Panic),
        error_runs: count(&|r| r.status == Status::Error),
        fault_runs: count(&|r| r.faults > 0),
        degraded_runs: count(&|r| r.degraded_ticks > 0),
        time_limit_runs: count(&|r| r.stop_reason.as_deref() == Some("time-limit")),
        coast_runs: count(&|r| r.longest_release_s.is_some_and(rig_loop::metrics::coasts)),
        slip_rmse: dist(&|_, r| r.slip_rmse),
        slip_rmse_reachable: dist(&|row, r| r.slip_rmse.filter(|_| row.reachable == Some(true))),
        max_slip: dist(&|_, r| r.max_slip),
        recovery_s: dist(&|_, r| r.recovery_s),
        wheel_lock_s: dist(&|_, r| r.wheel_lock_s),
        stop_vs_oracle: dist(&|_, r| r.stop_vs_oracle),
        stop_vs_none: dist(&|_, r| r.stop_vs_none),
    }
}

/// The summary of `rows` (any order; each run index once) of the campaign of `spec` with
/// seed `seed`.
pub fn summarize(spec: &str, seed: u64, rows: &[Row]) -> Summary {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.run);
    let valid: Vec<&Row> = sorted
        .iter()
        .copied()
        .filter(|r| r.invalid_draw.is_none())
        .collect();
    let mut names: Vec<String> = Vec::new();
    for row in &valid {
        for r in &row.results {
            if !names.contains(&r.controller) {
                names.push(r.controller.clone());
            }
        }
    }
    let with_changes: Vec<&Row> = valid
        .iter()
        .copied()
        .filter(|r| r.road_changes > 0)
        .collect();
    let bound_lock = |row: &&Row| row.bound.as_ref().and_then(|b| b.wheel_lock_s);
    Summary {
        spec: spec.to_string(),
        seed,
        runs: sorted.len() as u64,
        invalid_draws: (sorted.len() - valid.len()) as u64,
        reachable_runs: valid.iter().filter(|r| r.reachable == Some(true)).count() as u64,
        road_change_runs: with_changes.len() as u64,
        bound: BoundSummary {
            runs_with_changes: with_changes.len() as u64,
            lock_runs: valid
                .iter()
                .filter(|r| bound_lock(r).is_some_and(|l| l > 0.0))
                .count() as u64,
            wheel_lock_s: Distribution::of(valid.iter().filter_map(bound_lock).collect()),
            released_s: Distribution::of(
                with_changes
                    .iter()
                    .filter_map(|r| r.bound.as_ref().and_then(|b| b.released_s))
                    .collect(),
            ),
        },
        controllers: names
            .iter()
            .map(|n| (n.clone(), controller(&valid, n)))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let d = Distribution::of((1..=100).rev().map(f64::from).collect());
        assert_eq!(
            (d.median, d.p95, d.max, d.count),
            (Some(51.0), Some(95.0), Some(100.0), 100)
        );
        let empty = Distribution::of(Vec::new());
        assert_eq!((empty.median, empty.max, empty.count), (None, None, 0));
    }
}
