//! Numbers and durations in messages, in their shortest readable form.

/// `x` as Rust's shortest round-trip decimal, in scientific notation where the decimal
/// would be long: for `|x| >= 1e16` and `0 < |x| < 1e-6` (`{}` prints `1e300` as 301 digits,
/// `5e-324` as 326 characters). `number(1e300)` is `1e300`, `number(0.25)` is `0.25`,
/// `number(1.5e-7)` is `1.5e-7`.
pub fn number(x: f64) -> String {
    let magnitude = x.abs();
    if (magnitude >= 1e16 && magnitude.is_finite()) || (magnitude > 0.0 && magnitude < 1e-6) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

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
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(150.0), "150");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(5e-324), "5e-324");
        assert_eq!(number(1e-5), "0.00001");
        assert_eq!(number(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(duration(30.0), "30 s");
        assert_eq!(duration(600.0), "10 min");
    }
}
