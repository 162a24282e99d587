//! Steady state of the distributed LuGre model: the corrected Eq. (4) (ERRATA 1).

use crate::{LugreParams, patch_fill, stribeck_g};

/// Dimensionless patch number `w = alpha sigma0 L |v_rel| / (g(v_rel) |rim|)` (= 1/Z of
/// ERRATA 1): how many bristle relaxation lengths fit in the contact patch.
///
/// `v_rel_m_s = r2 omega2 - r1 omega1`, `rim_speed_m_s = r1 omega1` (m/s). Zero when
/// `v_rel = 0`; `+inf` when the wheel is locked (`rim = 0`, `v_rel != 0`).
pub fn patch_number(
    params: &LugreParams,
    road_alpha: f64,
    v_rel_m_s: f64,
    rim_speed_m_s: f64,
) -> f64 {
    let v_abs = libm::fabs(v_rel_m_s);
    if v_abs == 0.0 {
        return 0.0;
    }
    let g = stribeck_g(params, v_rel_m_s);
    patch_number_with_g(params, road_alpha, v_abs, g, rim_speed_m_s)
}

/// [`patch_number`] for `v_abs = |v_rel| != 0` with `g = g(v_rel)` already evaluated.
fn patch_number_with_g(
    params: &LugreParams,
    road_alpha: f64,
    v_abs: f64,
    g: f64,
    rim_speed_m_s: f64,
) -> f64 {
    road_alpha * params.sigma0_per_m * params.patch_length_m * v_abs
        / (g * libm::fabs(rim_speed_m_s))
}

/// Mean steady bristle deflection over the patch (m), signed like `v_rel`:
/// `z = sgn(v_rel) (g / (alpha sigma0)) patch_fill(w)`.
pub fn steady_state_z(
    params: &LugreParams,
    road_alpha: f64,
    v_rel_m_s: f64,
    rim_speed_m_s: f64,
) -> f64 {
    if v_rel_m_s == 0.0 {
        return 0.0;
    }
    // one g evaluation for both the sliding limit and the patch number
    let g = stribeck_g(params, v_rel_m_s);
    let w = patch_number_with_g(params, road_alpha, libm::fabs(v_rel_m_s), g, rim_speed_m_s);
    libm::copysign(
        g / (road_alpha * params.sigma0_per_m) * patch_fill(w),
        v_rel_m_s,
    )
}

/// Steady-state friction coefficient of the distributed LuGre model, the physically
/// consistent form of Eq. (4) (ERRATA 1):
///
/// `mu = sgn(v_rel) (g / alpha) [1 + Z (exp(-1/Z) - 1)] + sigma2 v_rel`,
/// `Z = g (1 - lambda) / (alpha sigma0 L lambda)`, `v_rel = lambda v`, `g = g(v_rel)` (Eq. 3).
///
/// The print of Eq. (4) drops alpha from the exponent, puts the `sigma2` term inside the
/// bracket and uses `|1 + lambda|` of the opposite slip sign; it is not used anywhere.
///
/// `slip` is lambda (Eq. 7, positive in braking, 1 = locked), `road_speed_m_s = r2 omega2`.
/// Properties (tested): `mu(0) = 0`; slope at 0 is `sigma0 L / 2 + sigma2 v`; the limit at
/// `lambda -> 1` is `g(v) / alpha + sigma2 v`. Traction (`slip < 0`) is handled by the same
/// formula with the rim speed `(1 - slip) v`.
pub fn steady_state_mu(
    params: &LugreParams,
    road_alpha: f64,
    slip: f64,
    road_speed_m_s: f64,
) -> f64 {
    let v_rel = slip * road_speed_m_s;
    let rim = (1.0 - slip) * road_speed_m_s;
    steady_state_mu_rel(params, road_alpha, v_rel, rim)
}

/// [`steady_state_mu`] in terms of the relative and rim speeds (m/s).
pub fn steady_state_mu_rel(
    params: &LugreParams,
    road_alpha: f64,
    v_rel_m_s: f64,
    rim_speed_m_s: f64,
) -> f64 {
    params.sigma0_per_m * steady_state_z(params, road_alpha, v_rel_m_s, rim_speed_m_s)
        + params.sigma2_s_per_m * v_rel_m_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RoadPreset;

    const KMH: f64 = 1.0 / 3.6;

    #[test]
    fn table2_at_50_kmh() {
        let p = LugreParams::RIG;
        for road in RoadPreset::ALL {
            let mu = steady_state_mu(&p, road.alpha(), 0.2, 50.0 * KMH);
            assert!(
                (mu - road.table2_mu()).abs() < 0.01,
                "{}: mu(0.2) = {mu}, Table 2 says {}",
                road.name(),
                road.table2_mu()
            );
        }
    }

    #[test]
    fn published_set_misses_table2() {
        // ERRATA 2: the published set cannot meet Table 2 with the corrected Eq. (4).
        let mu = steady_state_mu(&LugreParams::PUBLISHED, 0.5, 0.2, 50.0 * KMH);
        assert!(mu > 0.5, "{mu}");
    }

    #[test]
    fn small_slip_slope_and_lock_limit() {
        let p = LugreParams::RIG;
        for road in RoadPreset::ALL {
            let alpha = road.alpha();
            let mut kmh = 10.0;
            while kmh <= 50.0 {
                let v = kmh * KMH;
                // mu(eps) / eps -> slope: the curvature term is alpha (sigma0 L)^2 eps / (6 g)
                let eps = 1e-10;
                let slope = steady_state_mu(&p, alpha, eps, v) / eps;
                let expect = p.sigma0_per_m * p.patch_length_m / 2.0 + p.sigma2_s_per_m * v;
                assert!((slope - expect).abs() < 1e-6, "{kmh}: {slope} vs {expect}");
                let locked = steady_state_mu(&p, alpha, 1.0, v);
                let expect_lock = stribeck_g(&p, v) / alpha + p.sigma2_s_per_m * v;
                assert!((locked - expect_lock).abs() < 1e-12, "{kmh}: {locked}");
                let near_lock = steady_state_mu(&p, alpha, 1.0 - 1e-9, v);
                assert!((near_lock - expect_lock).abs() < 1e-6, "{kmh}: {near_lock}");
                kmh += 5.0;
            }
        }
    }

    #[test]
    fn zero_slip_and_zero_speed_are_zero_not_nan() {
        let p = LugreParams::RIG;
        assert_eq!(steady_state_mu(&p, 0.5, 0.0, 13.0), 0.0);
        assert_eq!(steady_state_mu(&p, 0.5, 0.2, 0.0), 0.0);
        assert_eq!(steady_state_z(&p, 0.5, 0.0, 0.0), 0.0);
    }

    #[test]
    fn traction_is_odd_at_equal_patch_number() {
        // same |v_rel| and rim speed, opposite sign: opposite mu
        let p = LugreParams::RIG;
        let a = steady_state_mu_rel(&p, 0.5, 2.0, 10.0);
        let b = steady_state_mu_rel(&p, 0.5, -2.0, 10.0);
        assert_eq!(a, -b);
    }
}
