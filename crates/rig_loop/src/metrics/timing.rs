//! `step_ns_p50`, `step_ns_p99`, `step_ns_max`: the wall time of `Controller::step`. Not
//! deterministic, kept apart from the metrics that replay.

use super::percentile;
use crate::observer::Observer;
use crate::record::TickRecord;

/// Collects the wall time of every controller step.
#[derive(Debug, Clone, Default)]
pub struct StepTiming {
    step_ns: Vec<u64>,
}

/// Percentiles of the step time (ns); 0 when the controller never ran.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepTimes {
    /// Median.
    pub p50_ns: u64,
    /// 99th percentile.
    pub p99_ns: u64,
    /// Largest.
    pub max_ns: u64,
}

impl StepTiming {
    /// The percentiles so far.
    pub fn times(&self) -> StepTimes {
        let mut sorted = self.step_ns.clone();
        sorted.sort_unstable();
        let at = |q| percentile(&sorted, q).unwrap_or(0);
        StepTimes {
            p50_ns: at(0.5),
            p99_ns: at(0.99),
            max_ns: at(1.0),
        }
    }
}

impl Observer for StepTiming {
    fn on_tick(&mut self, record: &TickRecord) {
        if record.stepped() {
            self.step_ns.push(record.step_ns);
        }
    }
}
