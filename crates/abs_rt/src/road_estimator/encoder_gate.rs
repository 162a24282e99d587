//! The encoder gate: are a sample's counts physical against the last accepted ones, and what
//! does the filter do with them (update, re-anchor its angles, or skip the measurement)?
//!
//! The wheels never turn backwards (ERRATA 12: a locked wheel stands still), and no faster
//! than `max_wheel_speed_rad_s`. A rejected sample does not become the reference, so a single
//! glitch costs one update; after [`MAX_REJECTED_IN_ROW`] rejections in a row the counts are
//! taken as the new reference (an encoder reset, say) and the angles are re-anchored to them.
//! The window grows with the periods since the last accepted counts: after a long gap a large
//! forward glitch can pass as the new reference; the next good samples are then rejected
//! until the give-up re-anchors, a bounded cost.

/// Implausible encoder samples in a row after which their counts are accepted as the new
/// reference and the angles re-anchored to them.
pub const MAX_REJECTED_IN_ROW: u32 = 5;

/// Largest backward count step accepted (counts): the wheels do not turn backwards, so more
/// is a glitch.
const BACKWARD_TOLERANCE_COUNTS: f64 = 2.0;

/// The encoder counts of one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Counts {
    /// Upper wheel.
    pub(super) upper: i64,
    /// Lower (road) wheel.
    pub(super) lower: i64,
}

impl Counts {
    /// The count steps from `earlier` to these.
    pub(super) fn steps_since(self, earlier: Self) -> CountSteps {
        CountSteps {
            upper: self.upper.wrapping_sub(earlier.upper) as f64,
            lower: self.lower.wrapping_sub(earlier.lower) as f64,
        }
    }
}

/// Count steps between two samples (counts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct CountSteps {
    /// Upper wheel.
    pub(super) upper: f64,
    /// Lower wheel.
    pub(super) lower: f64,
}

/// What the filter does with a sample of the running phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum GateDecision {
    /// Plausible, and the model's angles refer to the same time: measurement update.
    Update,
    /// Take the measured angles instead of updating: the counts are plausible but the
    /// model's angles lag them (fewer periods propagated than elapsed), or they were
    /// implausible once too often and are the new origin.
    Reanchor,
    /// Implausible: no measurement this tick.
    Reject,
}

/// The gate's memory: the last accepted counts and the rejections since.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct EncoderGate {
    /// Largest plausible count step per period (counts).
    max_count_jump: f64,
    /// The filter measures the lower wheel (else its counts are not checked).
    lower_measured: bool,
    /// The last accepted encoder counts.
    last_counts: Counts,
    /// Tick periods since `last_counts` were taken (0 right after).
    periods_since_counts: u32,
    /// Implausible samples in a row.
    rejected_in_row: u32,
    /// New origins taken with no plausible sample in between.
    give_ups_in_row: u32,
}

impl EncoderGate {
    /// A gate with no counts accepted yet.
    pub(super) fn new(max_count_jump: f64, lower_measured: bool) -> Self {
        Self {
            max_count_jump,
            lower_measured,
            last_counts: Counts { upper: 0, lower: 0 },
            periods_since_counts: 0,
            rejected_in_row: 0,
            give_ups_in_row: 0,
        }
    }

    /// A count step `d` over `periods` tick periods is physical: not backwards (beyond the
    /// tolerance) and no faster than `max_wheel_speed_rad_s`.
    pub(super) fn step_in_range(&self, d: f64, periods: u32) -> bool {
        (-BACKWARD_TOLERANCE_COUNTS..=self.max_count_jump * f64::from(periods)).contains(&d)
    }

    /// Both count steps are physical; the upper-encoder-only mode does not measure the lower
    /// wheel, so its counts do not count there.
    pub(super) fn plausible(&self, steps: CountSteps, periods: u32) -> bool {
        self.step_in_range(steps.upper, periods)
            && (!self.lower_measured || self.step_in_range(steps.lower, periods))
    }

    /// Takes `counts` as the reference of the next sample (while the filter starts).
    pub(super) fn set_reference(&mut self, counts: Counts) {
        self.last_counts = counts;
    }

    /// The decision on a running-phase sample `elapsed` periods after the last one, given
    /// whether the model's angles lag the counts. A plausible sample (or a give-up) becomes
    /// the reference.
    pub(super) fn judge(&mut self, counts: Counts, elapsed: u32, angles_lag: bool) -> GateDecision {
        let periods = self.periods_since_counts.saturating_add(elapsed);
        let plausible = self.plausible(counts.steps_since(self.last_counts), periods);
        let give_up = !plausible && self.rejected_in_row + 1 >= MAX_REJECTED_IN_ROW;
        if plausible || give_up {
            self.last_counts = counts;
            self.periods_since_counts = 0;
            self.rejected_in_row = 0;
        } else {
            self.periods_since_counts = periods;
            self.rejected_in_row += 1;
        }
        if give_up {
            self.give_ups_in_row = self.give_ups_in_row.saturating_add(1);
        } else if plausible {
            self.give_ups_in_row = 0;
        }
        if (angles_lag && plausible) || give_up {
            GateDecision::Reanchor
        } else if plausible {
            GateDecision::Update
        } else {
            GateDecision::Reject
        }
    }

    /// A second new origin with no good sample since the first: the encoder is broken.
    /// Reported on every tick until a plausible sample clears it.
    pub(super) fn encoder_fault(&self) -> bool {
        self.give_ups_in_row >= 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counts(upper: i64, lower: i64) -> Counts {
        Counts { upper, lower }
    }

    #[test]
    fn plausible_steps_update_and_lagging_angles_reanchor() {
        let mut gate = EncoderGate::new(10.0, true);
        gate.set_reference(counts(0, 0));
        assert_eq!(gate.judge(counts(5, 6), 1, false), GateDecision::Update);
        // backwards within the tolerance is still plausible
        assert_eq!(gate.judge(counts(3, 6), 1, false), GateDecision::Update);
        assert_eq!(gate.judge(counts(8, 9), 1, true), GateDecision::Reanchor);
        // the window grows with the elapsed periods
        assert_eq!(gate.judge(counts(40, 40), 4, false), GateDecision::Update);
        assert!(!gate.encoder_fault());
    }

    #[test]
    fn glitches_are_rejected_until_the_give_up_takes_a_new_origin() {
        let mut gate = EncoderGate::new(10.0, true);
        gate.set_reference(counts(0, 0));
        for _ in 1..MAX_REJECTED_IN_ROW {
            assert_eq!(gate.judge(counts(1000, 0), 1, false), GateDecision::Reject);
        }
        assert_eq!(
            gate.judge(counts(1000, 0), 1, false),
            GateDecision::Reanchor
        );
        assert!(!gate.encoder_fault());
        // the new origin holds: the next step from it is plausible
        assert_eq!(gate.judge(counts(1005, 5), 1, false), GateDecision::Update);
    }

    #[test]
    fn a_second_give_up_in_a_row_is_an_encoder_fault_until_a_good_sample() {
        let mut gate = EncoderGate::new(10.0, true);
        gate.set_reference(counts(0, 0));
        let mut wild = 0;
        for _ in 0..2 * MAX_REJECTED_IN_ROW {
            wild += 1000;
            gate.judge(counts(wild, 0), 1, false);
        }
        assert!(gate.encoder_fault());
        assert_eq!(
            gate.judge(counts(wild + 5, 5), 1, false),
            GateDecision::Update
        );
        assert!(!gate.encoder_fault());
    }

    #[test]
    fn the_lower_counts_do_not_count_when_the_lower_wheel_is_not_measured() {
        let mut both = EncoderGate::new(10.0, true);
        let mut upper_only = EncoderGate::new(10.0, false);
        for gate in [&mut both, &mut upper_only] {
            gate.set_reference(counts(0, 0));
        }
        assert_eq!(both.judge(counts(5, -500), 1, false), GateDecision::Reject);
        assert_eq!(
            upper_only.judge(counts(5, -500), 1, false),
            GateDecision::Update
        );
    }
}
