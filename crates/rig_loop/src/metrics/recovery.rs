//! `recovery_s`: how long after a road change the slip is back in its band.

/// How long after a road change an excursion from the band still counts as part of the
/// recovery (s).
pub const RECOVERY_WINDOW_S: f64 = 0.5;
/// How long the slip must stay in the band to count as recovered (s).
pub const RECOVERY_HOLD_S: f64 = 0.05;

/// One tick after a road change, for [`recovery_time`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandSample {
    /// Time since the change (s).
    pub since_change_s: f64,
    /// `|slip - target| <= SLIP_BAND` ([`super::SLIP_BAND`]).
    pub in_band: bool,
}

/// `recovery_s` from the ticks after a road change: the
/// start of the first in-band stretch lasting [`RECOVERY_HOLD_S`] after the last excursion
/// that begins within [`RECOVERY_WINDOW_S`] of the change; 0 if the slip never left the band
/// in the window; `None` if it did not recover before the stop. An excursion still open at
/// the window's end, or one that cuts a shorter in-band stretch short, is followed until the
/// slip recovers.
pub fn recovery_time(ticks: &[BandSample], period: f64) -> Option<f64> {
    let last_out = ticks
        .iter()
        .rposition(|s| !s.in_band && s.since_change_s < RECOVERY_WINDOW_S);
    let Some(i) = last_out else { return Some(0.0) };
    let mut j = i + 1;
    while j < ticks.len() {
        if !ticks[j].in_band {
            j += 1;
            continue;
        }
        let start = ticks[j].since_change_s;
        let end = j + ticks[j..].iter().take_while(|s| s.in_band).count();
        let held = ticks[end - 1].since_change_s - start;
        if held >= RECOVERY_HOLD_S - 0.5 * period {
            return Some(start.max(0.0));
        }
        j = end;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(pattern: &[(usize, bool)]) -> Vec<BandSample> {
        let mut out = Vec::new();
        for &(n, in_band) in pattern {
            for _ in 0..n {
                out.push(BandSample {
                    since_change_s: (out.len() + 1) as f64 * 1e-3,
                    in_band,
                });
            }
        }
        out
    }

    fn close(a: Option<f64>, b: Option<f64>) -> bool {
        match (a, b) {
            (Some(x), Some(y)) => (x - y).abs() < 1e-9,
            (None, None) => true,
            _ => false,
        }
    }

    #[test]
    fn recovery_is_the_return_after_the_last_excursion_in_the_window() {
        // in band for 30 ms (the boundary is still crossing the patch), out for 40 ms, back
        let t = trace(&[(30, true), (40, false), (200, true)]);
        assert!(close(recovery_time(&t, 1e-3), Some(0.071)));
        // never out of band
        assert!(close(
            recovery_time(&trace(&[(600, true)]), 1e-3),
            Some(0.0)
        ));
        // back in band but not for 50 ms before the stop
        let t = trace(&[(10, false), (20, true)]);
        assert!(close(recovery_time(&t, 1e-3), None));
        // an excursion after the window does not count
        let t = trace(&[(600, true), (10, false), (100, true)]);
        assert!(close(recovery_time(&t, 1e-3), Some(0.0)));
        // two excursions in the window: the last one decides
        let t = trace(&[(5, false), (60, true), (20, false), (100, true)]);
        assert!(close(recovery_time(&t, 1e-3), Some(0.086)));
    }

    #[test]
    fn an_excursion_open_at_the_window_end_is_followed_to_its_end() {
        // out from 0.2 s to 0.66 s after the change, then back for good (the dry-to-frozen
        // change that used to give null)
        let t = trace(&[(200, true), (460, false), (300, true)]);
        assert!(close(recovery_time(&t, 1e-3), Some(0.661)));
        // back for 30 ms inside the window, out again after it, then back for good
        let t = trace(&[
            (100, false),
            (380, true),
            (30, true),
            (40, false),
            (100, true),
        ]);
        assert!(close(recovery_time(&t, 1e-3), Some(0.101)));
        let t = trace(&[(480, false), (30, true), (40, false), (100, true)]);
        assert!(close(recovery_time(&t, 1e-3), Some(0.551)));
        // never back: null
        let t = trace(&[(200, true), (800, false)]);
        assert!(close(recovery_time(&t, 1e-3), None));
    }
}
