//! # General-purpose unscented Kalman filter
//!
//! `#![no_std]`, no `alloc`, `f64` throughout, static sizes via const generics
//! ([`nalgebra::SMatrix`] / [`nalgebra::SVector`]). Scalar math goes through [`libm`]
//! explicitly. The filter is plain `Copy` data and never panics.
//!
//! ## Algorithm and conventions (filterpy 2.0.0)
//!
//! The filter reproduces filterpy 2.0.0's `UnscentedKalmanFilter` with
//! `MerweScaledSigmaPoints` and additive noise, step by step (checked to `1e-9 (1 + |x|)`
//! against a golden file produced by filterpy itself, see `tests/golden/`):
//!
//! * **Sigma points** ([`merwe_sigma_points`]): `lambda = a^2 (n + k) - n` with
//!   `a = spread_alpha`, `k = secondary_kappa`; `U = cholesky((n + lambda) P)` is the UPPER
//!   factor (`U^T U = (n + lambda) P`, scipy's default, computed from the upper triangle of
//!   `P`); point 0 is `x`, point `i + 1` is `x + U[i]` and point `n + i + 1` is `x - U[i]`
//!   with `U[i]` the ROW `i` of `U` (equivalently column `i` of the lower factor `L = U^T`).
//! * **Weights** ([`MerweWeights`]): `Wm0 = lambda / (n + lambda)`,
//!   `Wc0 = Wm0 + 1 - a^2 + prior_beta`, `Wi = 1 / (2 (n + lambda))`.
//! * **Predict**: propagate the sigma points of `(x, P)` through `f`, unscented transform
//!   plus `Q` gives `(x_prior, P_prior)`; then (filterpy 2.0.0) the sigma points are
//!   REDRAWN from `(x_prior, P_prior)` and those are what `update` passes through `h`
//!   ([`UpdateSigmas::Redraw`], the default). filterpy 1.4.5 instead reused the propagated
//!   points; that is available as [`UpdateSigmas::ReusePropagated`].
//! * **Update**: `S = UT(h(chi)) + R`, `P_xz = sum Wc_i (chi_i - x)(h_i - z_pred)^T`,
//!   `K = P_xz S^-1`, `x += K y`, `P -= K S K^T` (no Joseph form, no symmetrization, as
//!   filterpy).
//! * **Linear measurements**: [`Ukf::update_linear`] takes `z = H x + v` in closed form
//!   (`S = H P H^T + R`, `P_xz = P H^T`), which is what `update` computes for a linear `h`
//!   in the default mode, up to rounding, without sigma points.
//! * Naming as filterpy: [`Ukf::x_prior`], [`Ukf::p_prior`], [`Ukf::x_post`],
//!   [`Ukf::p_post`]; [`Ukf::x`] / [`Ukf::p`] are the current estimate.
//!
//! Additions over filterpy: the NIS `y^T S^-1 y` with an optional gate
//! ([`Ukf::set_nis_gate`]), box constraints on the state ([`Ukf::set_state_bounds`], mean
//! only, covariance untouched), and error handling instead of exceptions.
//!
//! ## Failure modes and recovery
//!
//! Every fallible call returns a small `Copy` [`UkfError`] and leaves the filter
//! **unchanged** (work is done in temporaries, committed at the end):
//!
//! * [`UkfError::NotPositiveDefinite`] `{ stage }`: a covariance had no Cholesky factor;
//! * [`UkfError::NonFinite`] `{ stage }`: NaN/inf from `f`, `h`, the measurement or the
//!   arithmetic;
//! * [`UkfError::InnovationNotPositiveDefinite`]: `S` not positive definite;
//! * [`UkfError::InvalidParameter`]: a rejected constructor or setter argument.
//!
//! A gated-out measurement is not an error: [`UpdateReport::accepted`] is `false`.
//!
//! Recovery is up to the caller ([`Ukf::symmetrize`], [`Ukf::add_jitter`],
//! [`Ukf::reset_covariance`]) or automatic with
//! [`RecoveryPolicy::SymmetrizeAndJitter`], in which case the reports say which repair
//! ([`Recovery`]) was needed.
//!
//! ## Example
//!
//! ```
//! use ukf::nalgebra::{Matrix1, Matrix2, Vector1, Vector2};
//! use ukf::{MerweParams, Ukf, UkfModel};
//!
//! /// Falling body with drag; measure the height.
//! struct Drop;
//! impl UkfModel<2, 1> for Drop {
//!     type Input = ();
//!     fn f(&self, x: &Vector2<f64>, _: &(), dt: f64) -> Vector2<f64> {
//!         Vector2::new(x[0] + x[1] * dt, x[1] + (-9.81 + 0.1 * x[1] * x[1]) * dt)
//!     }
//!     fn h(&self, x: &Vector2<f64>) -> Vector1<f64> {
//!         Vector1::new(x[0])
//!     }
//! }
//!
//! let mut f = Ukf::<2, 1>::new(
//!     Vector2::new(100.0, 0.0),
//!     Matrix2::new(4.0, 0.0, 0.0, 1.0),
//!     Matrix2::new(1e-4, 0.0, 0.0, 1e-2),
//!     Matrix1::new(0.25),
//!     MerweParams { spread_alpha: 0.5, prior_beta: 2.0, secondary_kappa: 0.0 },
//! )?;
//! f.set_nis_gate(Some(10.8))?; // chi-square(1) 99.9 %
//! f.predict(&Drop, &(), 0.01)?;
//! let report = f.update(&Drop, &Vector1::new(99.8))?;
//! assert!(report.accepted && report.nis >= 0.0);
//! assert!(f.x()[0] < 100.0);
//! # Ok::<(), ukf::UkfError>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

mod error;
mod filter;
mod linalg;
mod sigma;

pub use error::{Param, Stage, UkfError};
pub use filter::{
    PredictReport, Recovery, RecoveryPolicy, StateBounds, Ukf, UkfModel, UpdateReport, UpdateSigmas,
};
pub use nalgebra;
pub use sigma::{MerweParams, MerweWeights, SigmaPoints, merwe_sigma_points};
