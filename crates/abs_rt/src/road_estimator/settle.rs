//! The settling-time metric `alpha_settle_s`.

/// Tracks `alpha_settle_s`: the time from brake onset after which
/// `|alpha_hat - alpha| / alpha <= tolerance` (5 % by default) holds at every tick until the
/// stop.
///
/// Feed every tick in order with [`AlphaSettle::record`]; [`AlphaSettle::settle_time_s`] is
/// the time of the first tick of the final unbroken in-band run, or `None` if the last tick
/// recorded is out of band (not settled at the stop). No allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaSettle {
    tolerance: f64,
    /// Start of the current in-band run (s), if the last tick was in band.
    run_start_s: Option<f64>,
    /// Largest relative error seen after the settle time so far.
    worst_in_run: f64,
    ticks: u64,
}

impl AlphaSettle {
    /// The 5 % band of the definition.
    pub const DEFAULT_TOLERANCE: f64 = 0.05;

    /// New tracker with a relative tolerance (e.g. 0.05).
    pub const fn new(tolerance: f64) -> Self {
        Self {
            tolerance,
            run_start_s: None,
            worst_in_run: 0.0,
            ticks: 0,
        }
    }

    /// Records one tick at `time_s` (from brake onset). A non-finite estimate counts as out of
    /// band.
    pub fn record(&mut self, time_s: f64, alpha_hat: f64, alpha_true: f64) {
        self.ticks += 1;
        let rel = libm::fabs(alpha_hat - alpha_true) / libm::fabs(alpha_true);
        if rel <= self.tolerance {
            if self.run_start_s.is_none() {
                self.run_start_s = Some(time_s);
                self.worst_in_run = 0.0;
            }
            if rel > self.worst_in_run {
                self.worst_in_run = rel;
            }
        } else {
            self.run_start_s = None;
        }
    }

    /// `alpha_settle_s`, or `None` if not in band at the last tick (or nothing recorded).
    pub fn settle_time_s(&self) -> Option<f64> {
        self.run_start_s
    }

    /// Largest relative error after the settle time.
    pub fn worst_after_settle(&self) -> f64 {
        self.worst_in_run
    }

    /// Ticks recorded.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }
}

impl Default for AlphaSettle {
    fn default() -> Self {
        Self::new(Self::DEFAULT_TOLERANCE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn last_excursion_defines_the_settle_time() {
        let mut s = AlphaSettle::default();
        s.record(0.001, 0.5, 1.0);
        assert_eq!(s.settle_time_s(), None);
        s.record(0.002, 0.97, 1.0);
        s.record(0.003, 1.2, 1.0);
        s.record(0.004, 1.01, 1.0);
        s.record(0.005, 0.99, 1.0);
        assert_eq!(s.settle_time_s(), Some(0.004));
        s.record(0.006, f64::NAN, 1.0);
        assert_eq!(s.settle_time_s(), None);
    }
}
