//! Shape functions of the distributed contact patch, evaluated without catastrophic
//! cancellation (series below `w = 0.05`, closed forms above).
//!
//! Along the patch (coordinate `zeta` from the leading edge, `0..L`) the steady bristle
//! deflection of the distributed LuGre model is
//! `z(zeta) = (g / (alpha sigma0)) (1 - exp(-w zeta / L))`, with the dimensionless
//! patch number `w = alpha sigma0 L |v_rel| / (g |r1 omega1|)` (= 1/Z of ERRATA 1).
//! Its mean over the patch is `(g / (alpha sigma0)) * patch_fill(w)`.

/// Below this `w` the series are used (their truncation error is below 1e-16 relative).
pub(crate) const SERIES_BELOW: f64 = 0.05;

/// `(1 - exp(-w)) / w`, with the limit 1 at `w = 0` and 0 at `w = inf`.
pub(crate) fn decay_mean(w: f64) -> f64 {
    if w < SERIES_BELOW {
        // 1 - w/2 + w^2/6 - w^3/24 + ...
        alternating_series(w, 2)
    } else {
        -libm::expm1(-w) / w
    }
}

/// `patch_fill(w) = 1 - (1 - exp(-w)) / w`: the mean bristle deflection over the patch as a
/// fraction of its sliding limit `g / (alpha sigma0)`. In `[0, 1)`, increasing, `~ w / 2` for
/// small `w`, `-> 1` as `w -> inf` (locked wheel). ERRATA 1 writes it `1 + Z (exp(-1/Z) - 1)`.
pub fn patch_fill(w: f64) -> f64 {
    if w < SERIES_BELOW {
        w * patch_fill_over_w_series(w)
    } else {
        1.0 - decay_mean(w)
    }
}

/// `((1 - e^-w) / w, patch_fill(w) / w, e^-w)` with a single `expm1` (the bristle step's
/// hot path).
pub(crate) fn decay_terms(w: f64) -> (f64, f64, f64) {
    if w < SERIES_BELOW {
        let q = alternating_series(w, 2);
        (q, patch_fill_over_w_series(w), 1.0 - w * q)
    } else {
        let em = exp_minus_one_of_neg(w);
        // one division, off the critical path of exp
        let inv = 1.0 / w;
        let q = -em * inv;
        (q, (1.0 - q) * inv, 1.0 + em)
    }
}

/// `exp(-w) - 1` for `w >= SERIES_BELOW` (the closed forms), through [`fmath::exp()`]
/// (about twice as fast as `expm1`, and without `libm::exp`'s division): for `w <= ln 2` the
/// subtraction is exact (Sterbenz, `exp(-w)` in `[1/2, 1]`) and the only error is that of
/// `exp`, at most 0.511 ulp of a number below 1, i.e. `0.511 * 2^-53` absolute, at most
/// `0.511 * 2^-53 / (1 - exp(-0.05)) = 1.2e-15` relative at the switch; for larger `w` the
/// result is below `-1/2` and correctly rounded from `exp`'s result.
fn exp_minus_one_of_neg(w: f64) -> f64 {
    fmath::exp(-w) - 1.0
}

/// `patch_fill(w) / w` by its series: 1/2 - w/6 + w^2/24 - w^3/120 + ...
fn patch_fill_over_w_series(w: f64) -> f64 {
    0.5 * alternating_series(w, 3)
}

/// `1 - w/d0 (1 - w/(d0+1) (1 - ...))`, twelve levels deep: the Horner form of the series
/// above. Truncation at `w = 0.05` is below 1e-24.
fn alternating_series(w: f64, first_denominator: u32) -> f64 {
    let mut acc = 1.0;
    for d in (first_denominator..first_denominator + 12).rev() {
        acc = 1.0 - w / f64::from(d) * acc;
    }
    acc
}

/// `kappa * L` of the average lumped model that reproduces the distributed steady state
/// exactly: `(1 - exp(-w)) / patch_fill(w)`. Runs from 2 (at `w = 0`, free rolling) down to 1
/// (`w -> inf`, locked wheel). ERRATA 3 quotes the 1.00/L to 1.95/L spread over the rig's
/// operating range.
pub fn patch_kappa_factor(w: f64) -> f64 {
    if w < SERIES_BELOW {
        decay_mean(w) / patch_fill_over_w_series(w)
    } else {
        let em = exp_minus_one_of_neg(w);
        -em / (1.0 + em / w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_closed_form_agree_at_the_switch() {
        for w in [0.049_999, 0.05, 0.050_001, 0.03, 0.07] {
            let direct_fill = 1.0 + libm::expm1(-w) / w;
            assert!((patch_fill(w) - direct_fill).abs() < 1e-14, "w = {w}");
            let direct_kappa = -libm::expm1(-w) / direct_fill;
            assert!(
                (patch_kappa_factor(w) - direct_kappa).abs() < 1e-12,
                "w = {w}"
            );
        }
    }

    #[test]
    fn limits() {
        assert_eq!(patch_fill(0.0), 0.0);
        assert_eq!(patch_fill(f64::INFINITY), 1.0);
        assert_eq!(patch_kappa_factor(0.0), 2.0);
        assert_eq!(patch_kappa_factor(f64::INFINITY), 1.0);
        assert!((patch_fill(1e-9) - 0.5e-9).abs() < 1e-18);
    }

    #[test]
    fn monotone() {
        let mut last_fill = -1.0;
        let mut last_kappa = 3.0;
        let mut w = 1e-6;
        while w < 1e4 {
            let f = patch_fill(w);
            let k = patch_kappa_factor(w);
            assert!(f > last_fill && k < last_kappa, "w = {w}");
            last_fill = f;
            last_kappa = k;
            w *= 1.1;
        }
    }
}
