//! Road changes as the truth shows them: the first tick at which the patch-averaged alpha
//! moves, so that time- and distance-triggered changes count alike.

use super::CHANGE_EXCLUSION_S;

/// A road change as the truth shows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadChange {
    /// The start of the tick in which a new boundary entered the patch (s).
    pub boundary_time_s: f64,
    /// Patch-averaged alpha before that tick.
    pub alpha_before: f64,
}

/// Detects road changes from the truth's patch-averaged alpha.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadChangeDetector {
    prev_alpha: f64,
    last_change_s: Option<f64>,
}

impl RoadChangeDetector {
    /// Starting from the road's initial alpha.
    pub fn new(initial_alpha: f64) -> Self {
        Self {
            prev_alpha: initial_alpha,
            last_change_s: None,
        }
    }

    /// The tick ending at `time_s` (period `period_s`) with patch-averaged `alpha`: the road
    /// change, if a new boundary entered the patch during it. Movements within
    /// `2 CHANGE_EXCLUSION_S` of the last change are the same change still crossing the patch.
    pub fn observe(&mut self, time_s: f64, period_s: f64, alpha: f64) -> Option<RoadChange> {
        let before = self.prev_alpha;
        self.prev_alpha = alpha;
        let moved = (alpha - before).abs() > 1e-12;
        let new = self
            .last_change_s
            .is_none_or(|c| time_s - c > 2.0 * CHANGE_EXCLUSION_S);
        if moved && new {
            let at = time_s - period_s;
            self.last_change_s = Some(at);
            Some(RoadChange {
                boundary_time_s: at,
                alpha_before: before,
            })
        } else {
            None
        }
    }
}
