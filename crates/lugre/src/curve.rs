//! mu-lambda curves of the distributed steady state (Fig. 2) and their peak, without
//! allocation: the caller owns the buffers.

use crate::{LugreParams, steady_state_mu};

/// The maximum of a mu-lambda curve at fixed road speed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CurvePeak {
    /// Slip at the maximum, in `(0, 1]`.
    pub slip: f64,
    /// Friction coefficient at the maximum.
    pub mu: f64,
}

/// Fill `mu_out[i] = steady_state_mu(slip[i])` at `road_speed_m_s`. Only the common length of
/// the two slices is filled.
pub fn fill_curve(
    params: &LugreParams,
    road_alpha: f64,
    road_speed_m_s: f64,
    slip: &[f64],
    mu_out: &mut [f64],
) {
    for (s, m) in slip.iter().zip(mu_out.iter_mut()) {
        *m = steady_state_mu(params, road_alpha, *s, road_speed_m_s);
    }
}

/// Coarse grid size of [`find_peak`]; the curves of the rig have one maximum, far wider than
/// the grid spacing.
const PEAK_GRID: usize = 400;

/// Slip of the largest `mu` on `(0, 1]` at `road_speed_m_s`: a grid search followed by a
/// golden-section refinement to `1e-10` in slip. Returns `None` if the curve is not finite.
pub fn find_peak(params: &LugreParams, road_alpha: f64, road_speed_m_s: f64) -> Option<CurvePeak> {
    let mu_at = |s: f64| steady_state_mu(params, road_alpha, s, road_speed_m_s);
    let mut best_i = 1;
    let mut best_mu = f64::NEG_INFINITY;
    for i in 1..=PEAK_GRID {
        let mu = mu_at(i as f64 / PEAK_GRID as f64);
        if !mu.is_finite() {
            return None;
        }
        if mu > best_mu {
            best_mu = mu;
            best_i = i;
        }
    }
    if best_i == PEAK_GRID {
        return Some(CurvePeak {
            slip: 1.0,
            mu: best_mu,
        });
    }
    let step = 1.0 / PEAK_GRID as f64;
    let mut lo = (best_i - 1) as f64 * step;
    let mut hi = (best_i + 1) as f64 * step;
    let ratio = 0.5 * (libm::sqrt(5.0) - 1.0);
    let mut x1 = hi - ratio * (hi - lo);
    let mut x2 = lo + ratio * (hi - lo);
    let mut f1 = mu_at(x1);
    let mut f2 = mu_at(x2);
    while hi - lo > 1e-10 {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + ratio * (hi - lo);
            f2 = mu_at(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - ratio * (hi - lo);
            f1 = mu_at(x1);
        }
    }
    let slip = 0.5 * (lo + hi);
    Some(CurvePeak {
        slip,
        mu: mu_at(slip),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RoadPreset;

    #[test]
    fn peaks_at_50_kmh_match_errata() {
        // ERRATA 2: peaks near 0.56 (mu 0.714), 0.19 (wet) and 0.12 (frozen).
        let p = LugreParams::RIG;
        let v = 50.0 / 3.6;
        let dry = find_peak(&p, RoadPreset::Dry.alpha(), v).unwrap();
        let wet = find_peak(&p, RoadPreset::Wet.alpha(), v).unwrap();
        let frozen = find_peak(&p, RoadPreset::Frozen.alpha(), v).unwrap();
        assert!(
            (dry.slip - 0.56).abs() < 0.02 && (dry.mu - 0.714).abs() < 0.005,
            "{dry:?}"
        );
        assert!((wet.slip - 0.19).abs() < 0.02, "{wet:?}");
        assert!((frozen.slip - 0.12).abs() < 0.02, "{frozen:?}");
        for (alpha, peak) in [(0.11, dry), (0.5, wet), (1.0, frozen)] {
            let left = steady_state_mu(&p, alpha, peak.slip - 1e-3, v);
            let right = steady_state_mu(&p, alpha, peak.slip + 1e-3, v);
            assert!(peak.mu > left && peak.mu > right, "{alpha}");
        }
    }

    #[test]
    fn fill_curve_fills_common_length() {
        let p = LugreParams::RIG;
        let slip = [0.0, 0.1, 0.2, 1.0];
        let mut mu = [f64::NAN; 3];
        fill_curve(&p, 0.5, 13.0, &slip, &mut mu);
        assert_eq!(mu[0], 0.0);
        assert_eq!(mu[2], steady_state_mu(&p, 0.5, 0.2, 13.0));
    }
}
