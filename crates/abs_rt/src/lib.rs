//! # Real-time ABS components for the lab rig
//!
//! `#![no_std]`, no `alloc`, `f64`, scalar math through [`libm`]; builds for
//! `thumbv7em-none-eabihf`. For now the crate holds the [`road_estimator`]: an unscented
//! Kalman filter (crate `ukf`) on the rig model (Eq. 5-8 of the seed paper) with LuGre
//! friction (crate `lugre`, Eq. 1-3), which identifies the road parameter alpha from the
//! commanded brake duty and the wheel encoders (Eq. 21-27, with the corrections of
//! `shared/seed/ERRATA.md` items 3, 4, 9, 12, 13, 14).
//!
//! Sign convention: that of `lugre` (`v_rel = r2 omega2 - r1 omega1 >= 0` and `mu >= 0` in
//! braking; ERRATA 4). Names avoid the paper's clashing symbols (ERRATA 14): `road_alpha` /
//! `alpha` is the road parameter, the UKF's spread is `spread_alpha`, the lever angle is
//! `lever_angle_rad`, the lever length `lever_length_m`, the patch length `patch_length_m`.
#![no_std]
#![deny(missing_docs)]

pub mod road_estimator;

pub use road_estimator::{
    AlphaSettle, EstimatorError, EstimatorHealth, EstimatorInput, EstimatorOutput, EstimatorParams,
    RoadEstimator,
};
