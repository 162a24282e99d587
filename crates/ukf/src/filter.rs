//! The filter itself.

use nalgebra::{SMatrix, SVector};

use crate::error::{Param, Stage, UkfError};
use crate::linalg::{
    all_finite, cholesky_lower, cholesky_lower_scaled, cholesky_solve, is_psd_ish, is_symmetric,
    quad_form_inv, symmetrized,
};
use crate::sigma::{MerweParams, MerweWeights, SigmaPoints, points_from_factor};

/// Relative symmetry tolerance used when validating a covariance handed in by the user.
const SYMMETRY_TOL: f64 = 1e-9;

/// Process and measurement model of an `N`-state, `M`-measurement system.
///
/// Noise is additive: `x_k+1 = f(x_k, u_k, dt) + w`, `w ~ N(0, Q)`, and
/// `z_k = h(x_k) + v`, `v ~ N(0, R)`. Residuals and means are plain vector differences and
/// weighted sums (no angle wrapping).
///
/// Both functions must be pure (same input, same output). Returning a NaN or an infinity is
/// allowed: the filter detects it and returns [`UkfError::NonFinite`] with
/// [`Stage::ProcessModel`] / [`Stage::MeasurementModel`], leaving its state unchanged. They
/// should not panic; the filter itself never does.
pub trait UkfModel<const N: usize, const M: usize> {
    /// Known input `u` (e.g. a control torque), passed unchanged to [`UkfModel::f`].
    type Input: Copy;

    /// State transition over a time step `dt` (filterpy `fx(x, dt, **fx_args)`).
    fn f(&self, x: &SVector<f64, N>, u: &Self::Input, dt: f64) -> SVector<f64, N>;

    /// Measurement function (filterpy `hx(x)`).
    fn h(&self, x: &SVector<f64, N>) -> SVector<f64, M>;

    /// Propagates all `2N + 1` sigma points of one [`Ukf::predict`] through
    /// [`UkfModel::f`]. The default calls `f` on each point in filterpy order.
    ///
    /// Override it only to share work between points (e.g. points that differ only in
    /// states `f` merely carries along); the result must be exactly what the default gives.
    /// Non-finite outputs are detected by the filter afterwards.
    fn f_sigma_points(
        &self,
        sigmas: &SigmaPoints<N, N>,
        u: &Self::Input,
        dt: f64,
    ) -> SigmaPoints<N, N> {
        sigmas.map(|s| self.f(s, u, dt))
    }
}

/// Which sigma points [`Ukf::update`] passes through `h` after a [`Ukf::predict`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum UpdateSigmas {
    /// Default, filterpy 2.0.0: at the end of `predict` the sigma points are redrawn from
    /// the prior `(x_prior, P_prior)` (which includes `Q`), and `update` passes those through
    /// `h`. For a linear model this is exactly the linear Kalman filter.
    #[default]
    Redraw,
    /// filterpy 1.4.5: `update` reuses the propagated points `f(chi_i)` of `predict`. Their
    /// spread does not contain `Q`, so for a linear model `S` lacks `H Q H^T`.
    ReusePropagated,
    /// [`UpdateSigmas::Redraw`] without the work a linear update does not need: `predict`
    /// neither factors `P_prior` nor draws points from it. [`Ukf::update`] draws the
    /// Redraw points itself (factoring `(n + lambda) P_prior` with the recovery policy,
    /// errors then at [`Stage::SigmaPoints`]); [`Ukf::update_linear`] uses `P_prior` as it
    /// is and needs no factor at all; a following `predict` (no update in between) factors
    /// `P_prior` as its step 1. Results are bit-identical to `Redraw` whenever `P_prior`
    /// factors without a repair (the normal case). When it would need one, `Redraw` repairs
    /// it in `predict`; here `update_linear` works with the unrepaired `P_prior` and the
    /// repair applies to the posterior it factors. One Cholesky factorization and one set of
    /// points fewer per predict-update cycle with a linear measurement.
    Deferred,
}

/// Automatic repair of a covariance whose Cholesky factorization fails.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum RecoveryPolicy {
    /// Default: no repair, the failure is returned as [`UkfError::NotPositiveDefinite`].
    #[default]
    None,
    /// Retry with `(P + P^T) / 2`, then with `(P + P^T) / 2 + jitter I`; the repaired matrix
    /// is the one the filter continues with. `jitter` must be finite and `>= 0`.
    SymmetrizeAndJitter {
        /// Added to the diagonal on the second retry.
        jitter: f64,
    },
}

/// Which repair (if any) a step needed. Ordered by severity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub enum Recovery {
    /// The covariance factored as it was.
    #[default]
    None,
    /// The covariance factored after symmetrization.
    Symmetrized,
    /// The covariance factored only after symmetrization and jitter.
    SymmetrizedAndJittered,
}

/// Result of a successful [`Ukf::predict`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PredictReport {
    /// The most severe covariance repair applied (to the posterior before drawing the
    /// sigma points, or to the prior before redrawing them).
    pub recovery: Recovery,
}

/// Result of a successful [`Ukf::update`] (accepted or gated out).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateReport<const M: usize> {
    /// `false` if the NIS gate rejected the measurement; the prior is then kept as
    /// posterior.
    pub accepted: bool,
    /// Normalized innovation squared `y^T S^-1 y` (`>= 0`).
    pub nis: f64,
    /// Innovation (residual) `y = z - z_pred`.
    pub innovation: SVector<f64, M>,
    /// Innovation covariance `S` (including `R`).
    pub innovation_cov: SMatrix<f64, M, M>,
    /// The covariance repair applied to the posterior (or to a stale prior, see
    /// [`Ukf::update`]).
    pub recovery: Recovery,
}

/// Componentwise box constraints on the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateBounds<const N: usize> {
    /// Lower bounds (`-inf` for none).
    pub lower: SVector<f64, N>,
    /// Upper bounds (`+inf` for none).
    pub upper: SVector<f64, N>,
}

impl<const N: usize> StateBounds<N> {
    /// Clamps `x` componentwise (panic-free, unlike `f64::clamp`).
    pub fn clamp(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        let mut out = *x;
        for ((v, lo), hi) in out.iter_mut().zip(self.lower.iter()).zip(self.upper.iter()) {
            if *v < *lo {
                *v = *lo;
            } else if *v > *hi {
                *v = *hi;
            }
        }
        out
    }
}

/// Unscented Kalman filter with `N` states and `M` measurements, scaled (Merwe) sigma
/// points and additive noise, following filterpy 2.0.0's `UnscentedKalmanFilter` step by
/// step (see the crate documentation).
///
/// Plain `Copy` data (about `(6 + 2) N^2 + ...` doubles): no allocation, no references.
///
/// Invariants: every fallible method either succeeds or returns an error and leaves `self`
/// bit-for-bit unchanged; no method panics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ukf<const N: usize, const M: usize> {
    x: SVector<f64, N>,
    p: SMatrix<f64, N, N>,
    x_prior: SVector<f64, N>,
    p_prior: SMatrix<f64, N, N>,
    x_post: SVector<f64, N>,
    p_post: SMatrix<f64, N, N>,
    q: SMatrix<f64, N, N>,
    r: SMatrix<f64, M, M>,
    params: MerweParams,
    weights: MerweWeights,
    update_sigmas: UpdateSigmas,
    recovery: RecoveryPolicy,
    /// Points `update` passes through `h`, valid only while `sigmas_valid`.
    sigmas: SigmaPoints<N, N>,
    sigmas_valid: bool,
    /// The pending `sigmas` are the Merwe points of the current `(x, P)` (a redraw), not
    /// propagated points.
    sigmas_from_p: bool,
    /// Lower Cholesky factor of `(n + lambda) p`, valid only while `factor_valid` (it is
    /// exactly what factoring the current `p` would give, with no repair).
    factor: SMatrix<f64, N, N>,
    factor_valid: bool,
    /// `P` is the prior of a [`UpdateSigmas::Deferred`] predict, not factored: a linear
    /// update takes it as it is.
    p_deferred: bool,
    y: SVector<f64, M>,
    s: SMatrix<f64, M, M>,
    k: SMatrix<f64, N, M>,
    nis: Option<f64>,
    bounds: Option<StateBounds<N>>,
    nis_gate: Option<f64>,
}

impl<const N: usize, const M: usize> Ukf<N, M> {
    /// New filter at `(x0, p0)` with process noise `q`, measurement noise `r` and sigma
    /// point parameters `merwe`. Defaults: [`UpdateSigmas::Redraw`],
    /// [`RecoveryPolicy::None`], no bounds, no NIS gate. `x_prior = x_post = x0`,
    /// `p_prior = p_post = p0` (as filterpy).
    ///
    /// # Errors
    /// * [`UkfError::InvalidParameter`] for bad `merwe` (see [`MerweParams::weights`]), or
    ///   `q` / `r` not finite, not symmetric (relative 1e-9) or clearly not positive
    ///   semidefinite ([`Param::ProcessNoise`], [`Param::MeasurementNoise`]);
    /// * [`UkfError::NonFinite`] `{ stage: Initial }` if `x0` or `p0` has a NaN/inf;
    /// * [`UkfError::NotPositiveDefinite`] `{ stage: Initial }` if `p0` is not symmetric or
    ///   `(n + lambda) p0` has no Cholesky factor.
    pub fn new(
        x0: SVector<f64, N>,
        p0: SMatrix<f64, N, N>,
        q: SMatrix<f64, N, N>,
        r: SMatrix<f64, M, M>,
        merwe: MerweParams,
    ) -> Result<Self, UkfError> {
        let weights = merwe.weights(N)?;
        if !is_psd_ish(&q) {
            return Err(UkfError::InvalidParameter(Param::ProcessNoise));
        }
        if !is_psd_ish(&r) {
            return Err(UkfError::InvalidParameter(Param::MeasurementNoise));
        }
        check_state(&x0, Stage::Initial)?;
        // the check's factor is the one the first `predict` needs
        let factor = check_spd(&p0, &weights, Stage::Initial)?;
        Ok(Self {
            x: x0,
            p: p0,
            x_prior: x0,
            p_prior: p0,
            x_post: x0,
            p_post: p0,
            q,
            r,
            params: merwe,
            weights,
            update_sigmas: UpdateSigmas::Redraw,
            recovery: RecoveryPolicy::None,
            sigmas: SigmaPoints {
                center: x0,
                plus: SMatrix::zeros(),
                minus: SMatrix::zeros(),
            },
            sigmas_valid: false,
            sigmas_from_p: false,
            factor,
            factor_valid: true,
            p_deferred: false,
            y: SVector::zeros(),
            s: SMatrix::zeros(),
            k: SMatrix::zeros(),
            nis: None,
            bounds: None,
            nis_gate: None,
        })
    }

    // ----------------------------------------------------------------- accessors

    /// Current state estimate (the prior after `predict`, the posterior after `update`).
    pub fn x(&self) -> &SVector<f64, N> {
        &self.x
    }
    /// Current covariance (the prior after `predict`, the posterior after `update`).
    pub fn p(&self) -> &SMatrix<f64, N, N> {
        &self.p
    }
    /// State after the last successful `predict` (filterpy `x_prior`).
    pub fn x_prior(&self) -> &SVector<f64, N> {
        &self.x_prior
    }
    /// Covariance after the last successful `predict` (filterpy `P_prior`).
    pub fn p_prior(&self) -> &SMatrix<f64, N, N> {
        &self.p_prior
    }
    /// State after the last successful `update` (filterpy `x_post`); equal to the prior if
    /// that update was gated out.
    pub fn x_post(&self) -> &SVector<f64, N> {
        &self.x_post
    }
    /// Covariance after the last successful `update` (filterpy `P_post`).
    pub fn p_post(&self) -> &SMatrix<f64, N, N> {
        &self.p_post
    }
    /// Innovation `y = z - z_pred` of the last successful `update` (zero before any).
    pub fn innovation(&self) -> &SVector<f64, M> {
        &self.y
    }
    /// Innovation covariance `S` of the last successful `update` (zero before any).
    pub fn innovation_cov(&self) -> &SMatrix<f64, M, M> {
        &self.s
    }
    /// NIS `y^T S^-1 y` of the last successful `update`, `None` before any.
    pub fn nis(&self) -> Option<f64> {
        self.nis
    }
    /// Kalman gain `K = P_xz S^-1` applied by the last update (zero if it was gated out or
    /// before any update).
    pub fn kalman_gain(&self) -> &SMatrix<f64, N, M> {
        &self.k
    }
    /// Process noise `Q`.
    pub fn q(&self) -> &SMatrix<f64, N, N> {
        &self.q
    }
    /// Measurement noise `R`.
    pub fn r(&self) -> &SMatrix<f64, M, M> {
        &self.r
    }
    /// Sigma point parameters.
    pub fn params(&self) -> &MerweParams {
        &self.params
    }
    /// Sigma point weights (filterpy `Wm`, `Wc`).
    pub fn weights(&self) -> &MerweWeights {
        &self.weights
    }
    /// The points the next `update` will pass through `h`, if they are still valid (after
    /// a `predict` and before anything changed `x`, `P` or the parameters).
    pub fn pending_sigmas(&self) -> Option<&SigmaPoints<N, N>> {
        if self.sigmas_valid {
            Some(&self.sigmas)
        } else {
            None
        }
    }
    /// Active box constraints.
    pub fn state_bounds(&self) -> Option<&StateBounds<N>> {
        self.bounds.as_ref()
    }
    /// Active NIS gate threshold.
    pub fn nis_gate(&self) -> Option<f64> {
        self.nis_gate
    }
    /// Which sigma points `update` uses.
    pub fn update_sigmas(&self) -> UpdateSigmas {
        self.update_sigmas
    }
    /// Active automatic recovery policy.
    pub fn recovery_policy(&self) -> RecoveryPolicy {
        self.recovery
    }

    // ----------------------------------------------------------------- configuration

    /// Chooses the sigma points of `update` (see [`UpdateSigmas`]). Takes effect at the
    /// next `predict`.
    pub fn set_update_sigmas(&mut self, mode: UpdateSigmas) {
        self.update_sigmas = mode;
    }

    /// Sets the automatic covariance repair applied by `predict` and `update`.
    ///
    /// # Errors
    /// [`Param::Jitter`] if the jitter is NaN, negative or infinite.
    pub fn set_recovery_policy(&mut self, policy: RecoveryPolicy) -> Result<(), UkfError> {
        if let RecoveryPolicy::SymmetrizeAndJitter { jitter } = policy
            && !(jitter.is_finite() && jitter >= 0.0)
        {
            return Err(UkfError::InvalidParameter(Param::Jitter));
        }
        self.recovery = policy;
        Ok(())
    }

    /// Replaces the sigma point parameters (invalidates pending sigma points).
    ///
    /// # Errors
    /// As [`MerweParams::weights`].
    pub fn set_params(&mut self, merwe: MerweParams) -> Result<(), UkfError> {
        self.weights = merwe.weights(N)?;
        self.params = merwe;
        self.sigmas_valid = false;
        self.factor_valid = false;
        Ok(())
    }

    /// Replaces the process noise `Q`.
    ///
    /// # Errors
    /// [`Param::ProcessNoise`] as in [`Ukf::new`].
    pub fn set_q(&mut self, q: SMatrix<f64, N, N>) -> Result<(), UkfError> {
        if !is_psd_ish(&q) {
            return Err(UkfError::InvalidParameter(Param::ProcessNoise));
        }
        self.q = q;
        Ok(())
    }

    /// Replaces the measurement noise `R`.
    ///
    /// # Errors
    /// [`Param::MeasurementNoise`] as in [`Ukf::new`].
    pub fn set_r(&mut self, r: SMatrix<f64, M, M>) -> Result<(), UkfError> {
        if !is_psd_ish(&r) {
            return Err(UkfError::InvalidParameter(Param::MeasurementNoise));
        }
        self.r = r;
        Ok(())
    }

    /// Box constraints: after every successful `predict` and `update` the state is clamped
    /// componentwise into `[lower, upper]` (use infinities for unbounded components). The
    /// current `x` is clamped immediately.
    ///
    /// Only the mean is projected: **the covariance is not modified**, and the sigma points
    /// are drawn around the clamped mean. In [`UpdateSigmas::Redraw`] mode the redraw uses
    /// the clamped prior mean; in [`UpdateSigmas::ReusePropagated`] mode the propagated
    /// points are kept as they are while the cross covariance uses the clamped mean.
    ///
    /// # Errors
    /// [`Param::Bounds`] if a bound is NaN or `lower > upper` somewhere.
    pub fn set_state_bounds(
        &mut self,
        lower: SVector<f64, N>,
        upper: SVector<f64, N>,
    ) -> Result<(), UkfError> {
        let ok = lower.iter().zip(upper.iter()).all(|(lo, hi)| lo <= hi);
        if !ok {
            return Err(UkfError::InvalidParameter(Param::Bounds));
        }
        let b = StateBounds { lower, upper };
        let clamped = b.clamp(&self.x);
        if clamped != self.x {
            self.x = clamped;
            self.sigmas_valid = false;
        }
        self.bounds = Some(b);
        Ok(())
    }

    /// Removes the box constraints.
    pub fn clear_state_bounds(&mut self) {
        self.bounds = None;
    }

    /// NIS gate: an `update` whose `y^T S^-1 y` exceeds `threshold` is rejected (reported
    /// with `accepted: false`, not an error). For `M` measurements and a consistent filter
    /// the NIS is chi-square with `M` degrees of freedom, so e.g. `threshold = 13.8` rejects
    /// about 0.1 % of good measurements for `M = 2`. `None` disables the gate.
    ///
    /// # Errors
    /// [`Param::NisGate`] if the threshold is NaN or not `> 0` (`+inf` is accepted).
    pub fn set_nis_gate(&mut self, threshold: Option<f64>) -> Result<(), UkfError> {
        if let Some(t) = threshold
            && (t.is_nan() || t <= 0.0)
        {
            return Err(UkfError::InvalidParameter(Param::NisGate));
        }
        self.nis_gate = threshold;
        Ok(())
    }

    // ----------------------------------------------------------------- recovery helpers

    /// Replaces the current covariance by `(P + P^T) / 2` (invalidates pending sigma
    /// points). Use after a [`UkfError::NotPositiveDefinite`] caused by roundoff asymmetry.
    pub fn symmetrize(&mut self) {
        self.p = symmetrized(&self.p);
        self.sigmas_valid = false;
        self.factor_valid = false;
        self.p_deferred = false;
    }

    /// Adds `eps I` to the current covariance (invalidates pending sigma points). Use after
    /// a [`UkfError::NotPositiveDefinite`] caused by a covariance that collapsed to
    /// (nearly) singular.
    ///
    /// # Errors
    /// [`Param::Jitter`] if `eps` is NaN, negative or infinite.
    pub fn add_jitter(&mut self, eps: f64) -> Result<(), UkfError> {
        if !(eps >= 0.0 && eps.is_finite()) {
            return Err(UkfError::InvalidParameter(Param::Jitter));
        }
        self.p += SMatrix::<f64, N, N>::identity() * eps;
        self.sigmas_valid = false;
        self.factor_valid = false;
        self.p_deferred = false;
        Ok(())
    }

    /// Replaces the current covariance by `p0` (e.g. the initial one) after checking it;
    /// the last resort after repeated failures. Invalidates pending sigma points.
    ///
    /// # Errors
    /// [`UkfError::NonFinite`] / [`UkfError::NotPositiveDefinite`] with [`Stage::Reset`]
    /// if `p0` is not finite, not symmetric or `(n + lambda) p0` has no Cholesky factor.
    pub fn reset_covariance(&mut self, p0: SMatrix<f64, N, N>) -> Result<(), UkfError> {
        self.factor = check_spd(&p0, &self.weights, Stage::Reset)?;
        self.p = p0;
        self.sigmas_valid = false;
        // the check's factor is that of the new covariance
        self.factor_valid = true;
        self.p_deferred = false;
        Ok(())
    }

    /// Replaces the current covariance WITHOUT any check (for tests and experiments with
    /// broken covariances). A bad matrix is reported by the next `predict` / `update`.
    pub fn set_covariance_unchecked(&mut self, p: SMatrix<f64, N, N>) {
        self.p = p;
        self.sigmas_valid = false;
        self.factor_valid = false;
        self.p_deferred = false;
    }

    /// Replaces the current state (clamped to the bounds, if any). Invalidates pending
    /// sigma points.
    ///
    /// # Errors
    /// [`UkfError::NonFinite`] `{ stage: Reset }` if `x` has a NaN or infinity.
    pub fn set_state(&mut self, x: SVector<f64, N>) -> Result<(), UkfError> {
        check_state(&x, Stage::Reset)?;
        self.x = self.clamp(&x);
        self.sigmas_valid = false;
        Ok(())
    }

    // ----------------------------------------------------------------- the two steps

    /// Time update (filterpy 2.0.0 `predict(dt, **fx_args)`):
    ///
    /// 1. sigma points of the current `(x, P)` (Cholesky of `(n + lambda) P`);
    /// 2. propagate each through `f(chi, u, dt)`;
    /// 3. unscented transform: `x_prior = sum Wm_i f_i`,
    ///    `P_prior = sum Wc_i (f_i - x_prior)(f_i - x_prior)^T + Q`;
    /// 4. clamp `x_prior` to the bounds (if any);
    /// 5. [`UpdateSigmas::Redraw`]: redraw sigma points from `(x_prior, P_prior)` for
    ///    `update`; [`UpdateSigmas::ReusePropagated`]: keep the `f_i`;
    ///    [`UpdateSigmas::Deferred`]: nothing (the update draws what it needs).
    ///
    /// On success `x = x_prior`, `P = P_prior`.
    ///
    /// # Errors
    /// State unchanged on any error.
    /// * [`Param::TimeStep`] if `dt` is not finite;
    /// * [`UkfError::NonFinite`] / [`UkfError::NotPositiveDefinite`] with
    ///   [`Stage::SigmaPoints`] (step 1), [`Stage::ProcessModel`] (step 2),
    ///   [`Stage::Prior`] (step 3), [`Stage::PriorSigmaPoints`] (step 5).
    ///
    /// With a [`RecoveryPolicy::SymmetrizeAndJitter`] the failed factorizations of steps 1
    /// and 5 are retried with the repaired matrix, which then replaces `P` / `P_prior`.
    pub fn predict<Mo: UkfModel<N, M>>(
        &mut self,
        model: &Mo,
        u: &Mo::Input,
        dt: f64,
    ) -> Result<PredictReport, UkfError> {
        if !dt.is_finite() {
            return Err(UkfError::InvalidParameter(Param::TimeStep));
        }
        if !all_finite(&self.x) {
            return Err(UkfError::NonFinite {
                stage: Stage::SigmaPoints,
            });
        }
        let mut rec_post = Recovery::None;
        let sigmas = if self.factor_valid {
            points_from_factor(&self.x, &self.factor)
        } else {
            let (_, l, rec) = self.factor(&self.p, Stage::SigmaPoints)?;
            rec_post = rec;
            points_from_factor(&self.x, &l)
        };
        let propagated = model.f_sigma_points(&sigmas, u, dt);
        let mut p_prior = self.q;
        let x_prior = propagated.transform_into(&self.weights, &mut p_prior);
        if !all_finite(&x_prior) || !all_finite(&p_prior) {
            // Every weight of the mean is nonzero or, for `Wm0 = 0`, turns an infinity or a
            // NaN into a NaN (`0 inf = NaN`): a non-finite point always makes the mean
            // non-finite, so the points need checking only here.
            let stage = if propagated.all_finite() {
                Stage::Prior
            } else {
                Stage::ProcessModel
            };
            return Err(UkfError::NonFinite { stage });
        }
        let x_prior = self.clamp(&x_prior);
        let mut rec_prior = Recovery::None;
        // commit (after the last fallible step)
        let mut sigmas_valid = true;
        let mut p_deferred = false;
        match self.update_sigmas {
            UpdateSigmas::Redraw => {
                let (repaired, l2, rec) = self.factor(&p_prior, Stage::PriorSigmaPoints)?;
                rec_prior = rec;
                self.sigmas = points_from_factor(&x_prior, &l2);
                self.sigmas_from_p = true;
                self.p = repaired.unwrap_or(p_prior);
                self.factor = l2;
                self.factor_valid = true;
            }
            UpdateSigmas::ReusePropagated => {
                self.sigmas = propagated;
                self.sigmas_from_p = false;
                self.p = p_prior;
                self.factor_valid = false;
            }
            UpdateSigmas::Deferred => {
                self.p = p_prior;
                self.factor_valid = false;
                sigmas_valid = false;
                p_deferred = true;
            }
        }
        self.x = x_prior;
        self.x_prior = x_prior;
        self.p_prior = self.p;
        self.sigmas_valid = sigmas_valid;
        self.p_deferred = p_deferred;
        Ok(PredictReport {
            recovery: rec_post.max(rec_prior),
        })
    }

    /// Measurement update with `z` (filterpy 2.0.0 `update(z)`):
    ///
    /// 1. take the points stored by the last `predict` (see [`UpdateSigmas`]); if they are
    ///    stale (no `predict` since construction, since the last accepted update, or since
    ///    `x`/`P`/parameters were changed) draw fresh ones from the current `(x, P)`;
    /// 2. pass each through `h`;
    /// 3. `z_pred = sum Wm_i h_i`, `S = sum Wc_i (h_i - z_pred)(h_i - z_pred)^T + R`;
    /// 4. `P_xz = sum Wc_i (chi_i - x)(h_i - z_pred)^T`, `y = z - z_pred`,
    ///    `NIS = y^T S^-1 y`;
    /// 5. gate: if a NIS gate is set and `NIS > threshold` the measurement is rejected:
    ///    `x`, `P` stay the prior, `x_post = x`, `P_post = P`, `y`, `S`, NIS are stored, and
    ///    the report says `accepted: false`;
    /// 6. otherwise `K = P_xz S^-1`, `x = x + K y` (then clamped to the bounds),
    ///    `P = P - K S K^T`.
    ///
    /// filterpy inverts `S` with `np.linalg.inv`; here `S^-1` is applied through its
    /// Cholesky factor (same result up to roundoff).
    ///
    /// # Errors
    /// State unchanged on any error.
    /// * [`UkfError::NonFinite`] with [`Stage::Measurement`] (`z`),
    ///   [`Stage::MeasurementModel`] (`h`), [`Stage::Innovation`] (`z_pred`, `S`, `P_xz`)
    ///   or [`Stage::Posterior`];
    /// * [`UkfError::InnovationNotPositiveDefinite`] if `S` has no Cholesky factor;
    /// * [`UkfError::NotPositiveDefinite`] with [`Stage::Posterior`] if the updated
    ///   covariance is not positive definite (after the recovery policy), or with
    ///   [`Stage::SigmaPoints`] when stale points had to be redrawn from a bad `P`.
    pub fn update<Mo: UkfModel<N, M>>(
        &mut self,
        model: &Mo,
        z: &SVector<f64, M>,
    ) -> Result<UpdateReport<M>, UkfError> {
        if !all_finite(z) {
            return Err(UkfError::NonFinite {
                stage: Stage::Measurement,
            });
        }
        // points drawn here (stale pending points): (P used, its factor, points)
        let (fresh, rec_base) = self.stale_base()?;
        let drawn;
        let sigmas = match &fresh {
            None => &self.sigmas,
            Some((_, l)) => {
                drawn = points_from_factor(&self.x, l);
                &drawn
            }
        };
        let measured = sigmas.try_map(|s| model.h(s)).ok_or(UkfError::NonFinite {
            stage: Stage::MeasurementModel,
        })?;
        let (z_pred, s) = measured.transform(&self.weights, &self.r);
        let pxz = sigmas.cross(&self.x, &measured, &z_pred, &self.weights);
        self.finish_update(fresh, rec_base, z, &z_pred, s, &pxz)
    }

    /// Measurement update for a **linear** measurement model `z = H x + v`,
    /// `v ~ N(0, R)`: the same step as [`Ukf::update`] with `h(x) = H x`, computed in
    /// closed form instead of through sigma points.
    ///
    /// In [`UpdateSigmas::Redraw`] mode (the default), and whenever the pending points are
    /// stale, `update` passes the Merwe points of the current `(x, P)` through `h`. For a
    /// linear `h` their unscented transform is exact (the weights sum to one, the points are
    /// symmetric about `x`, and `sum Wi L_k L_k^T = P`), so `update` computes, up to
    /// rounding, exactly the linear Kalman update, which this method evaluates directly:
    ///
    /// * `z_pred = H x`, `y = z - z_pred`;
    /// * `P_xz = P H^T`, `S = H P H^T + R` (the upper triangle of `H P_xz`, mirrored, plus
    ///   `R`);
    /// * `NIS = y^T S^-1 y`, the gate, `K = P_xz S^-1`, `x = x + K y` (clamped),
    ///   `P = P - K S K^T`, all as in [`Ukf::update`] (steps 3-6).
    ///
    /// It is cheaper (no sigma points, no `h` evaluations) and more accurate: the sigma
    /// point sums `sum Wm_i H chi_i` cancel large terms when `x` is large compared with the
    /// spread of the points (e.g. wheel angles of hundreds of radians with a spread of
    /// `1e-3` rad), so `update` and `update_linear` agree to about
    /// `1e-16 |x| / sqrt(eig(P))` relative, not to `1e-16`.
    ///
    /// Everything else is as in [`Ukf::update`]: the same checks and error stages, the same
    /// repair of a stale covariance (if the pending points are stale and no factor of `P`
    /// is cached, `(n + lambda) P` is factored with the recovery policy, exactly as when
    /// `update` redraws), the same NIS gate, innovation and `S` in the report and in
    /// [`Ukf::innovation`] / [`Ukf::innovation_cov`], the same bounds and the same
    /// posterior factorization and recovery.
    ///
    /// In [`UpdateSigmas::ReusePropagated`] mode with pending propagated points the
    /// closed form does not apply (their spread lacks `Q`); there this method runs
    /// [`Ukf::update`] with `h(x) = H x` on those points.
    ///
    /// # Errors
    /// As [`Ukf::update`]; [`UkfError::NonFinite`] with [`Stage::MeasurementModel`] if `H`
    /// or `H x` is not finite.
    pub fn update_linear(
        &mut self,
        h: &SMatrix<f64, M, N>,
        z: &SVector<f64, M>,
    ) -> Result<UpdateReport<M>, UkfError> {
        if !all_finite(z) {
            return Err(UkfError::NonFinite {
                stage: Stage::Measurement,
            });
        }
        if self.sigmas_valid && !self.sigmas_from_p {
            return self.update(&LinearMeasurement(h), z);
        }
        // a deferred prior is used as it is (no factor needed)
        let (fresh, rec_base) = if self.p_deferred {
            if !all_finite(&self.x) {
                return Err(UkfError::NonFinite {
                    stage: Stage::SigmaPoints,
                });
            }
            (None, Recovery::None)
        } else {
            self.stale_base()?
        };
        let z_pred = h * self.x;
        if !all_finite(h) || !all_finite(&z_pred) {
            return Err(UkfError::NonFinite {
                stage: Stage::MeasurementModel,
            });
        }
        let pxz = {
            let p_base = fresh.as_ref().map_or(&self.p, |f| &f.0);
            p_base * h.transpose()
        };
        let hph = h * pxz;
        let mut s = self.r;
        for j in 0..M {
            for i in 0..M {
                s[(i, j)] += if i <= j { hph[(i, j)] } else { hph[(j, i)] };
            }
        }
        self.finish_update(fresh, rec_base, z, &z_pred, s, &pxz)
    }

    /// Step 1 of [`Ukf::update`] for stale pending points: `None` if the pending points
    /// are valid, else the (possibly repaired) `P` and its factor to draw them from.
    #[allow(clippy::type_complexity)]
    fn stale_base(
        &self,
    ) -> Result<(Option<(SMatrix<f64, N, N>, SMatrix<f64, N, N>)>, Recovery), UkfError> {
        if self.sigmas_valid {
            return Ok((None, Recovery::None));
        }
        if !all_finite(&self.x) {
            return Err(UkfError::NonFinite {
                stage: Stage::SigmaPoints,
            });
        }
        if self.factor_valid {
            return Ok((Some((self.p, self.factor)), Recovery::None));
        }
        let (repaired, l, rec) = self.factor(&self.p, Stage::SigmaPoints)?;
        Ok((Some((repaired.unwrap_or(self.p), l)), rec))
    }

    /// Steps 4-6 of [`Ukf::update`] from the predicted measurement, `S` and `P_xz`.
    /// `fresh` is the (repaired) covariance and factor the points were drawn from when they
    /// were stale, `None` when they were the pending ones (drawn from the current `P`).
    #[inline(always)]
    fn finish_update(
        &mut self,
        fresh: Option<(SMatrix<f64, N, N>, SMatrix<f64, N, N>)>,
        rec_base: Recovery,
        z: &SVector<f64, M>,
        z_pred: &SVector<f64, M>,
        s: SMatrix<f64, M, M>,
        pxz: &SMatrix<f64, N, M>,
    ) -> Result<UpdateReport<M>, UkfError> {
        if !all_finite(z_pred) || !all_finite(&s) || !all_finite(pxz) {
            return Err(UkfError::NonFinite {
                stage: Stage::Innovation,
            });
        }
        let ls = cholesky_lower(&s).ok_or(UkfError::InnovationNotPositiveDefinite)?;
        let y = z - z_pred;
        let nis = quad_form_inv(&ls, &y);
        if !nis.is_finite() {
            return Err(UkfError::NonFinite {
                stage: Stage::Innovation,
            });
        }

        if let Some(threshold) = self.nis_gate
            && nis > threshold
        {
            // rejected: prior stays as posterior
            if let Some((p_base, l)) = fresh {
                self.p = p_base;
                self.factor = l;
                self.factor_valid = true;
                self.p_deferred = false;
            }
            self.x_post = self.x;
            self.p_post = self.p;
            self.y = y;
            self.s = s;
            self.k = SMatrix::zeros();
            self.nis = Some(nis);
            return Ok(UpdateReport {
                accepted: false,
                nis,
                innovation: y,
                innovation_cov: s,
                recovery: rec_base,
            });
        }

        // K = P_xz S^-1  <=>  K^T = S^-1 P_xz^T (S symmetric)
        let k = cholesky_solve(&ls, &pxz.transpose()).transpose();
        let x_new = self.x + k * y;
        let p_new = {
            let p_base = fresh.as_ref().map_or(&self.p, |f| &f.0);
            p_base - k * (s * k.transpose())
        };
        if !all_finite(&x_new) || !all_finite(&p_new) || !all_finite(&k) {
            return Err(UkfError::NonFinite {
                stage: Stage::Posterior,
            });
        }
        let x_new = self.clamp(&x_new);
        // the common case first, without the repair's (matrix, factor, repair) tuple: the
        // same factor as `self.factor`, whose finiteness check `p_new` has just passed
        let rec_post = match cholesky_lower_scaled(&p_new, self.weights.n_plus_lambda) {
            Some(l_new) => {
                self.p = p_new;
                self.factor = l_new;
                Recovery::None
            }
            None => {
                let (repaired, l_new, rec_post) = self.factor(&p_new, Stage::Posterior)?;
                self.p = repaired.unwrap_or(p_new);
                self.factor = l_new;
                rec_post
            }
        };

        // commit (`p` and `factor` above, after the last fallible step)
        self.x = x_new;
        self.factor_valid = true;
        self.p_deferred = false;
        self.x_post = x_new;
        self.p_post = self.p;
        self.y = y;
        self.s = s;
        self.k = k;
        self.nis = Some(nis);
        self.sigmas_valid = false;
        Ok(UpdateReport {
            accepted: true,
            nis,
            innovation: y,
            innovation_cov: s,
            recovery: rec_base.max(rec_post),
        })
    }

    // ----------------------------------------------------------------- internals

    fn clamp(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        match &self.bounds {
            Some(b) => b.clamp(x),
            None => *x,
        }
    }

    /// Lower Cholesky factor of `(n + lambda) p`, applying the recovery policy on failure.
    /// Returns the repaired covariance (`None`: `p` itself factored, nothing to copy), the
    /// factor and the repair used.
    #[allow(clippy::type_complexity)]
    fn factor(
        &self,
        p: &SMatrix<f64, N, N>,
        stage: Stage,
    ) -> Result<(Option<SMatrix<f64, N, N>>, SMatrix<f64, N, N>, Recovery), UkfError> {
        if !all_finite(p) {
            return Err(UkfError::NonFinite { stage });
        }
        let scale = self.weights.n_plus_lambda;
        if let Some(l) = cholesky_lower_scaled(p, scale) {
            return Ok((None, l, Recovery::None));
        }
        let RecoveryPolicy::SymmetrizeAndJitter { jitter } = self.recovery else {
            return Err(UkfError::NotPositiveDefinite { stage });
        };
        let ps = symmetrized(p);
        if let Some(l) = cholesky_lower(&(ps * scale)) {
            return Ok((Some(ps), l, Recovery::Symmetrized));
        }
        let pj = ps + SMatrix::<f64, N, N>::identity() * jitter;
        if let Some(l) = cholesky_lower(&(pj * scale)) {
            return Ok((Some(pj), l, Recovery::SymmetrizedAndJittered));
        }
        Err(UkfError::NotPositiveDefinite { stage })
    }
}

/// `h(x) = H x` as a [`UkfModel`], for [`Ukf::update_linear`] on propagated points.
struct LinearMeasurement<'a, const N: usize, const M: usize>(&'a SMatrix<f64, M, N>);

impl<const N: usize, const M: usize> UkfModel<N, M> for LinearMeasurement<'_, N, M> {
    type Input = ();
    /// Never called (the update does not propagate).
    fn f(&self, x: &SVector<f64, N>, _: &(), _: f64) -> SVector<f64, N> {
        *x
    }
    fn h(&self, x: &SVector<f64, N>) -> SVector<f64, M> {
        self.0 * x
    }
}

fn check_state<const N: usize>(x: &SVector<f64, N>, stage: Stage) -> Result<(), UkfError> {
    if all_finite(x) {
        Ok(())
    } else {
        Err(UkfError::NonFinite { stage })
    }
}

fn check_spd<const N: usize>(
    p: &SMatrix<f64, N, N>,
    w: &MerweWeights,
    stage: Stage,
) -> Result<SMatrix<f64, N, N>, UkfError> {
    if !all_finite(p) {
        return Err(UkfError::NonFinite { stage });
    }
    if !is_symmetric(p, SYMMETRY_TOL) {
        return Err(UkfError::NotPositiveDefinite { stage });
    }
    // bit-identical to the factor `predict` computes (`cholesky_lower_scaled`)
    cholesky_lower_scaled(p, w.n_plus_lambda).ok_or(UkfError::NotPositiveDefinite { stage })
}
