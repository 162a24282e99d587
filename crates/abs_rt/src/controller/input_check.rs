//! The inputs of one tick and the first stage of a tick: is the sample new?

use super::{Core, Flags, Outputs};

/// Inputs of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Tick counter of the sample (must advance by one per call).
    pub tick: u64,
    /// Upper-wheel encoder count, accumulated (unwrapped): a hardware counter of fewer bits
    /// must be extended to 64 bits by the caller, or each wrap reads as a backward glitch.
    pub upper_counts: i64,
    /// Lower-wheel encoder count, accumulated like `upper_counts`.
    pub lower_counts: i64,
    /// The driver (or test bench) requests braking.
    pub brake_request: bool,
    /// True scheduling friction, used by `Oracle` only (NaN otherwise).
    pub true_mu: f64,
}

/// What the tick counter of a sample says about it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum TickCheck {
    /// The tick did not advance (repeated or older sample): stale data, not used.
    Stale,
    /// The tick advanced by `elapsed` periods since the last accepted sample: 1 normally,
    /// more after lost samples (the controller re-synchronizes on the new tick).
    Advanced {
        /// Periods since the last accepted sample (at least 1).
        elapsed: u32,
    },
}

impl Core {
    /// Input check: accepts a sample whose tick is later than the last accepted one (the
    /// first sample always) and counts the stale ones in a row, for `hold_stale`.
    pub(super) fn check_tick(&mut self, tick: u64) -> TickCheck {
        let advanced = self.last_tick.is_none_or(|t| tick > t);
        if !advanced {
            self.stale_ticks = self.stale_ticks.saturating_add(1);
            return TickCheck::Stale;
        }
        self.stale_ticks = 0;
        let elapsed = self
            .last_tick
            .map_or(1, |t| u32::try_from(tick - t).unwrap_or(u32::MAX));
        self.last_tick = Some(tick);
        TickCheck::Advanced { elapsed }
    }

    /// The outputs of a stale tick: nothing new is known, so the last outputs are repeated,
    /// flagged `stale_input` only, and the brake holds the last duty for at most
    /// `stale_hold_ticks` before it is released (a stalled rig clock must not keep the brake
    /// applied blind).
    pub(super) fn hold_stale(&self) -> Outputs {
        let mut out = self.last;
        out.flags = Flags {
            stale_input: true,
            ..Flags::default()
        };
        if self.stale_ticks > self.p.stale_hold_ticks {
            out.duty = 0.0;
        }
        out
    }
}
