//! Numbers and durations in messages, in their shortest readable form.

/// `x` in its shortest readable form: `rig_sim::fmt::number`, the one implementation
/// (scientific notation for `|x| >= 1e16` and `0 < |x| < 1e-6`, so `1e300` is `1e300`,
/// not 301 digits).
pub use rig_sim::fmt::number;

/// A duration (s) as seconds, minutes or hours.
pub fn duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_stay_short() {
        // rig_sim::fmt::number, tested there
        assert_eq!(number(1e300), "1e300");
        assert_eq!(duration(30.0), "30 s");
        assert_eq!(duration(600.0), "10 min");
    }
}
