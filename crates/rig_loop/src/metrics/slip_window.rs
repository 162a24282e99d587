//! `slip_rmse` and `slip_within_002`.

use super::SLIP_BAND;

/// The slip-error statistics of `slip_rmse` and `slip_within_002` over the ticks recorded.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SlipWindow {
    sum_sq: f64,
    ticks: u64,
    in_band: u64,
}

impl SlipWindow {
    /// One tick with slip error `e` (true slip minus target).
    pub fn record(&mut self, e: f64) {
        self.sum_sq += e * e;
        self.ticks += 1;
        self.in_band += u64::from(e.abs() <= SLIP_BAND);
    }

    /// Root mean square of the errors; NaN before the first tick.
    pub fn rmse(&self) -> f64 {
        if self.ticks > 0 {
            (self.sum_sq / self.ticks as f64).sqrt()
        } else {
            f64::NAN
        }
    }

    /// Share of the ticks with |e| <= [`SLIP_BAND`]; NaN before the first tick.
    pub fn within_band(&self) -> f64 {
        if self.ticks > 0 {
            self.in_band as f64 / self.ticks as f64
        } else {
            f64::NAN
        }
    }

    /// Ticks recorded.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }
}
