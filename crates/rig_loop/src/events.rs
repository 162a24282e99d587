//! Finds the discrete moments of a run in its records: brake request edges, road changes
//! (from the truth), saturation, fault and degraded-estimator edges (from the controller's
//! outputs), the stop.

use crate::metrics::RoadChangeDetector;
use crate::record::{Event, EventKind, TickRecord};

/// Turns consecutive records into [`Event`]s.
#[derive(Debug, Clone, Copy)]
pub struct EventTracker {
    road: RoadChangeDetector,
    brake_request: bool,
    saturated: bool,
    fault: bool,
    degraded: bool,
}

impl EventTracker {
    /// For a road starting at `initial_alpha`, before any brake request.
    pub fn new(initial_alpha: f64) -> Self {
        Self {
            road: RoadChangeDetector::new(initial_alpha),
            brake_request: false,
            saturated: false,
            fault: false,
            degraded: false,
        }
    }

    /// The events of the tick `record`, in order, each passed to `emit`.
    pub fn observe(&mut self, record: &TickRecord, period_s: f64, mut emit: impl FnMut(&Event)) {
        let t = &record.sample.truth;
        let mut push = |kind| {
            emit(&Event {
                tick: record.tick,
                time_s: t.time_s,
                kind,
            });
        };
        if record.brake_request != self.brake_request {
            self.brake_request = record.brake_request;
            push(EventKind::BrakeRequest(record.brake_request));
        }
        if let Some(change) = self.road.observe(t.time_s, period_s, t.road_alpha) {
            push(EventKind::RoadChange {
                boundary_time_s: change.boundary_time_s,
                alpha_before: change.alpha_before,
            });
        }
        if record.stepped() {
            let flags = record.outputs.flags;
            let edges = [
                (
                    &mut self.saturated,
                    flags.saturated,
                    EventKind::Saturation as fn(bool) -> EventKind,
                ),
                (&mut self.fault, flags.fault(), EventKind::Fault),
                (
                    &mut self.degraded,
                    flags.estimator_degraded,
                    EventKind::EstimatorDegraded,
                ),
            ];
            for (state, now, kind) in edges {
                if *state != now {
                    *state = now;
                    push(kind(now));
                }
            }
        }
        if let Some(reason) = record.sample.stop {
            push(EventKind::Stop(reason));
        }
    }
}
