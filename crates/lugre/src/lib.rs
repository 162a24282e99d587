//! # LuGre tire/road friction for the ABS laboratory rig
//!
//! `#![no_std]`, no `alloc`, `f64` throughout. Every transcendental function goes through
//! [`libm`] explicitly, or, on the bristle step's hot path, through [`fmath`]: its
//! table-driven `exp` (at most 0.511 ulp, for the Stribeck curve and the patch and bristle
//! decays) and its correctly rounded `sqrt` (the Stribeck curve), plain `f64` arithmetic, so
//! that results are bit-identical on the host and on a microcontroller, whatever features
//! the workspace unifies.
//!
//! The model is the LuGre tire friction model of section 3.1 of the seed paper
//! (Eq. 1-4) with the corrections of `shared/seed/ERRATA.md` (items 1-3, 14).
//!
//! ## Sign convention (stated once, used everywhere in absrig)
//!
//! * Road speed `v = r2 * omega2` (m/s), wheel rim speed `r1 * omega1` (m/s).
//! * Relative velocity `v_rel = r2 * omega2 - r1 * omega1` (m/s): **positive in braking**
//!   (the road moves faster than the braked wheel). This is the opposite sign of the paper's
//!   print, `v_r = r1 omega1 - r2 omega2` (ERRATA 4).
//! * Slip `lambda = v_rel / v` (Eq. 7), in `[0, 1]` in braking, `1` when the wheel is locked.
//! * Friction coefficient `mu = sigma0 z + sigma1 dz/dt + sigma2 v_rel` (Eq. 2 divided by
//!   `F_n`): **positive in braking**; it accelerates the upper wheel towards road speed
//!   (Eq. 5) and decelerates the road wheel (Eq. 6).
//!
//! ## Names (ERRATA 14)
//!
//! The paper reuses symbols. Here: `road_alpha` is the road parameter alpha (never the UKF
//! spread), `stribeck_exponent` is beta of Eq. 3, [`stribeck_g`] is g of Eq. 3 (never the
//! input function g of Eq. 12), `patch_length_m` is the contact-patch length L of Eq. 4
//! (never the lever length).
//!
//! ## Contents
//!
//! * [`LugreParams`] with the fitted rig set [`LugreParams::RIG`] that reproduces Table 2,
//!   and the published set [`LugreParams::PUBLISHED`] for reference.
//! * [`RoadPreset`]: dry / wet / frozen (alpha = 0.11 / 0.5 / 1.0).
//! * [`stribeck_g`]: Eq. (3).
//! * [`steady_state_mu`]: the steady state of the distributed model (ERRATA 1, replacing the
//!   misprinted Eq. 4).
//! * [`DynamicModel`]: the point-contact model of Eq. (1)-(2) and Canudas-de-Wit's average
//!   lumped model with its `kappa` term (ERRATA 3), with an exact exponential bristle update.
//! * [`curve`]: mu-lambda curves and peak search, without allocation.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod curve;
mod dynamic;
mod lanes;
mod params;
mod patch;
mod steady;

pub use curve::{CurvePeak, fill_curve, find_peak};
pub use dynamic::{BristleInputs, BristleStep, DynamicModel, friction_mu, kappa_per_m};
pub use fmath::Lanes;
pub use lanes::{BristleInputLanes, BristleStepLanes};
pub use params::{ALPHA_MAX, ALPHA_MIN, LugreParams, ParamError, RIG_FRICTION_SCALE, RoadPreset};
pub use patch::{patch_fill, patch_kappa_factor};
pub use steady::{patch_number, steady_state_mu, steady_state_z};

/// Eq. (3): the Stribeck curve `g(v_rel) = mu_c + (mu_s - mu_c) exp(-|v_rel / v_s|^beta)`.
///
/// Dimensionless, between `mu_coulomb` and `mu_static`. `v_rel_m_s` in m/s; the curve is even
/// in `v_rel`. A non-finite input gives a non-finite output (callers check).
pub fn stribeck_g(params: &LugreParams, v_rel_m_s: f64) -> f64 {
    // the reciprocal does not wait for v_rel (the head of the bristle step's critical path)
    let ratio = libm::fabs(v_rel_m_s * (1.0 / params.stribeck_speed_m_s));
    // beta = 0.5 is the common case; sqrt is exact where pow is only faithfully rounded.
    let shape = if params.stribeck_exponent == 0.5 {
        fmath::sqrt(ratio)
    } else {
        libm::pow(ratio, params.stribeck_exponent)
    };
    params.mu_coulomb + (params.mu_static - params.mu_coulomb) * fmath::exp(-shape)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stribeck_limits() {
        let p = LugreParams::RIG;
        assert_eq!(stribeck_g(&p, 0.0), p.mu_static);
        assert!((stribeck_g(&p, 1e6) - p.mu_coulomb).abs() < 1e-12);
        assert_eq!(stribeck_g(&p, 3.0), stribeck_g(&p, -3.0));
        // at v_rel = v_s: mu_c + (mu_s - mu_c) / e
        let expect = p.mu_coulomb + (p.mu_static - p.mu_coulomb) * (-1.0f64).exp();
        assert!((stribeck_g(&p, p.stribeck_speed_m_s) - expect).abs() < 1e-15);
    }

    #[test]
    fn general_exponent_uses_pow() {
        let p = LugreParams {
            stribeck_exponent: 1.0,
            ..LugreParams::RIG
        };
        let expect = p.mu_coulomb + (p.mu_static - p.mu_coulomb) * (-0.5f64).exp();
        assert!((stribeck_g(&p, 0.5 * p.stribeck_speed_m_s) - expect).abs() < 1e-15);
    }
}
