//! Numbers and durations in messages, in their shortest readable form.

/// `x` as Rust's shortest round-trip decimal where that is short, in scientific notation
/// where it would be long (`1e300`, not 301 digits; `5e-324`, not 324 zeros).
pub fn number(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() > 16 {
        format!("{x:e}")
    } else {
        plain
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
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(duration(30.0), "30 s");
        assert_eq!(duration(600.0), "10 min");
    }
}
