//! Scaled (Merwe) sigma points and weights, exactly as filterpy's `MerweScaledSigmaPoints`.

use nalgebra::{SMatrix, SVector};

use crate::error::{Param, Stage, UkfError};
use crate::linalg::{all_finite_slice, cholesky_lower, positive_finite};

/// Parameters of the scaled sigma points of van der Merwe (filterpy
/// `MerweScaledSigmaPoints(n, alpha, beta, kappa)`).
///
/// The names avoid the bare `alpha`, which in absrig is the road parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MerweParams {
    /// Spread of the sigma points around the mean (filterpy `alpha`), `> 0`, typically
    /// `1e-3 ..= 1`.
    pub spread_alpha: f64,
    /// Prior knowledge of the distribution (filterpy `beta`); `2` is optimal for Gaussians.
    pub prior_beta: f64,
    /// Secondary scaling (filterpy `kappa`), often `0` or `3 - n`.
    pub secondary_kappa: f64,
}

impl MerweParams {
    /// `spread_alpha = 0.5, prior_beta = 2, secondary_kappa = 0`.
    pub const DEFAULT: Self = Self {
        spread_alpha: 0.5,
        prior_beta: 2.0,
        secondary_kappa: 0.0,
    };

    /// Checks the parameters for state dimension `n` and returns the weights.
    ///
    /// # Errors
    /// [`UkfError::InvalidParameter`] if a parameter is not finite, `spread_alpha <= 0`, or
    /// `n + lambda = spread_alpha^2 (n + secondary_kappa) <= 0` (or the weights overflow).
    pub fn weights(&self, n: usize) -> Result<MerweWeights, UkfError> {
        let a = self.spread_alpha;
        if !positive_finite(a) {
            return Err(UkfError::InvalidParameter(Param::SpreadAlpha));
        }
        if !self.prior_beta.is_finite() {
            return Err(UkfError::InvalidParameter(Param::PriorBeta));
        }
        if !self.secondary_kappa.is_finite() {
            return Err(UkfError::InvalidParameter(Param::SecondaryKappa));
        }
        let nf = n as f64;
        // filterpy: lambda_ = alpha**2 * (n + kappa) - n
        let lambda = a * a * (nf + self.secondary_kappa) - nf;
        let n_plus_lambda = nf + lambda;
        if !positive_finite(n_plus_lambda) {
            return Err(UkfError::InvalidParameter(Param::Scaling));
        }
        let w = MerweWeights {
            lambda,
            n_plus_lambda,
            wm0: lambda / n_plus_lambda,
            wc0: lambda / n_plus_lambda + (1.0 - a * a + self.prior_beta),
            wi: 0.5 / n_plus_lambda,
        };
        if [w.wm0, w.wc0, w.wi].iter().all(|v| v.is_finite()) {
            Ok(w)
        } else {
            Err(UkfError::InvalidParameter(Param::Scaling))
        }
    }
}

impl Default for MerweParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Weights of the `2n + 1` scaled sigma points (filterpy `Wm`, `Wc`).
///
/// Point 0 (the mean) has `wm0`, `wc0`; the other `2n` points all have `wi` for both mean
/// and covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MerweWeights {
    /// `lambda = spread_alpha^2 (n + secondary_kappa) - n`.
    pub lambda: f64,
    /// `n + lambda`, the factor of `P` whose Cholesky factor gives the offsets.
    pub n_plus_lambda: f64,
    /// Mean weight of point 0: `lambda / (n + lambda)`.
    pub wm0: f64,
    /// Covariance weight of point 0: `lambda / (n + lambda) + 1 - spread_alpha^2 + prior_beta`.
    pub wc0: f64,
    /// Mean and covariance weight of points `1 ..= 2n`: `1 / (2 (n + lambda))`.
    pub wi: f64,
}

/// A set of `2N + 1` points of dimension `D` in filterpy order: point 0 is `center`, point
/// `k + 1` is column `k` of `plus`, point `N + k + 1` is column `k` of `minus`
/// (`k = 0 .. N`).
///
/// For state sigma points (`D = N`): `plus = x + L`, `minus = x - L` column-wise, with `L`
/// the lower Cholesky factor of `(N + lambda) P` (columns of `L` = rows of filterpy's upper
/// factor `U = scipy.linalg.cholesky((n + lambda) P)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SigmaPoints<const D: usize, const N: usize> {
    /// Point 0.
    pub center: SVector<f64, D>,
    /// Points `1 ..= N`, one per column.
    pub plus: SMatrix<f64, D, N>,
    /// Points `N + 1 ..= 2N`, one per column.
    pub minus: SMatrix<f64, D, N>,
}

impl<const D: usize, const N: usize> SigmaPoints<D, N> {
    /// Number of points, `2N + 1`.
    pub const COUNT: usize = 2 * N + 1;

    /// Point `i` in filterpy order, `None` if `i >= 2N + 1`.
    pub fn get(&self, i: usize) -> Option<SVector<f64, D>> {
        if i == 0 {
            Some(self.center)
        } else if i <= N {
            Some(self.plus.column(i - 1).into_owned())
        } else if i < Self::COUNT {
            Some(self.minus.column(i - 1 - N).into_owned())
        } else {
            None
        }
    }

    /// Maps every point through `g`, in filterpy order (point 0, then `plus`, then `minus`).
    ///
    /// This is the default of [`crate::UkfModel::f_sigma_points`].
    pub fn map<const E: usize>(
        &self,
        mut g: impl FnMut(&SVector<f64, D>) -> SVector<f64, E>,
    ) -> SigmaPoints<E, N> {
        let center = g(&self.center);
        let mut plus = SMatrix::<f64, E, N>::zeros();
        let mut minus = SMatrix::<f64, E, N>::zeros();
        for (out, col) in plus.data.0.iter_mut().zip(self.plus.data.0.iter()) {
            *out = g(&SVector::from(*col)).data.0[0];
        }
        for (out, col) in minus.data.0.iter_mut().zip(self.minus.data.0.iter()) {
            *out = g(&SVector::from(*col)).data.0[0];
        }
        SigmaPoints {
            center,
            plus,
            minus,
        }
    }

    /// Every coordinate of every point is finite.
    pub(crate) fn all_finite(&self) -> bool {
        let fin = all_finite_slice;
        fin(self.center.as_slice()) && fin(self.plus.as_slice()) && fin(self.minus.as_slice())
    }

    /// Maps every point through `g`; returns `None` as soon as an output is not finite.
    pub(crate) fn try_map<const E: usize>(
        &self,
        mut g: impl FnMut(&SVector<f64, D>) -> SVector<f64, E>,
    ) -> Option<SigmaPoints<E, N>> {
        let finite = |v: &[f64; E]| v.iter().all(|c| c.is_finite());
        let center = g(&self.center);
        if !finite(&center.data.0[0]) {
            return None;
        }
        let mut plus = SMatrix::<f64, E, N>::zeros();
        let mut minus = SMatrix::<f64, E, N>::zeros();
        for (out, col) in plus.data.0.iter_mut().zip(self.plus.data.0.iter()) {
            let p = g(&SVector::from(*col)).data.0[0];
            if !finite(&p) {
                return None;
            }
            *out = p;
        }
        for (out, col) in minus.data.0.iter_mut().zip(self.minus.data.0.iter()) {
            let m = g(&SVector::from(*col)).data.0[0];
            if !finite(&m) {
                return None;
            }
            *out = m;
        }
        Some(SigmaPoints {
            center,
            plus,
            minus,
        })
    }

    /// Weighted mean `sum Wm_i chi_i` (filterpy `np.dot(Wm, sigmas)`), summed in point order.
    pub(crate) fn mean(&self, w: &MerweWeights) -> SVector<f64, D> {
        let mut m = [0.0; D];
        for (mi, ci) in m.iter_mut().zip(self.center.data.0[0].iter()) {
            *mi = *ci * w.wm0;
        }
        for col in self.plus.data.0.iter().chain(self.minus.data.0.iter()) {
            for (mi, ci) in m.iter_mut().zip(col.iter()) {
                *mi += *ci * w.wi;
            }
        }
        SVector::from(m)
    }

    /// Deviations `chi_i - mean` of all points, in filterpy order (`2N + 1` columns as
    /// `center`, `plus`, `minus`).
    fn deviations(&self, mean: &SVector<f64, D>) -> ([f64; D], [[f64; D]; N], [[f64; D]; N]) {
        let m = &mean.data.0[0];
        let dev = |c: &[f64; D]| deviation(c, m);
        let center = dev(&self.center.data.0[0]);
        let mut plus = [[0.0; D]; N];
        let mut minus = [[0.0; D]; N];
        for (d, c) in plus.iter_mut().zip(self.plus.data.0.iter()) {
            *d = dev(c);
        }
        for (d, c) in minus.iter_mut().zip(self.minus.data.0.iter()) {
            *d = dev(c);
        }
        (center, plus, minus)
    }

    /// Cross covariance `sum Wc_i (a_i - a_mean)(b_i - b_mean)^T` between two point sets of
    /// the same sigma draw.
    ///
    /// Every entry is accumulated in point order, `((da_i db_j) Wc_0) + ((da_i db_j) Wi) + ...`,
    /// exactly as the sum of scaled outer products.
    pub(crate) fn cross<const E: usize>(
        &self,
        a_mean: &SVector<f64, D>,
        other: &SigmaPoints<E, N>,
        b_mean: &SVector<f64, E>,
        w: &MerweWeights,
    ) -> SMatrix<f64, D, E> {
        let (a0, ap, am) = self.deviations(a_mean);
        let (b0, bp, bm) = other.deviations(b_mean);
        // c[j][i] = entry (i, j) (column-major storage)
        let mut c = [[0.0; D]; E];
        for (cj, bj) in c.iter_mut().zip(b0.iter()) {
            for (cij, ai) in cj.iter_mut().zip(a0.iter()) {
                *cij = (*ai * *bj) * w.wc0;
            }
        }
        for (da, db) in ap.iter().zip(bp.iter()).chain(am.iter().zip(bm.iter())) {
            for (cj, bj) in c.iter_mut().zip(db.iter()) {
                for (cij, ai) in cj.iter_mut().zip(da.iter()) {
                    *cij += (*ai * *bj) * w.wi;
                }
            }
        }
        SMatrix::from_data(nalgebra::ArrayStorage(c))
    }

    /// Unscented transform (filterpy `unscented_transform` with the default mean and
    /// residual): `(mean, sum Wc_i (chi_i - mean)(chi_i - mean)^T + noise)`.
    ///
    /// The deviations are computed once and shared by both factors of the outer products.
    /// All points but the centre have the same weight `Wi`, so their outer products are
    /// summed first and weighted once: entry `(i, j)` is
    /// `noise + (d0_i d0_j) Wc0 + (sum_k d_ki d_kj) Wi` (the sum in point order), one
    /// multiplication per point and entry fewer than weighting every product (filterpy's
    /// `Wc_i (d d^T)`); the two agree to rounding. Only the upper triangle is accumulated
    /// and then mirrored (`d_i d_j = d_j d_i` exactly in IEEE arithmetic). `noise` is added
    /// entry by entry (it need not be exactly symmetric).
    pub(crate) fn transform(
        &self,
        w: &MerweWeights,
        noise: &SMatrix<f64, D, D>,
    ) -> (SVector<f64, D>, SMatrix<f64, D, D>) {
        let mut cov = *noise;
        let mean = self.transform_into(w, &mut cov);
        (mean, cov)
    }

    /// [`SigmaPoints::transform`] with `noise` in `cov`, which receives the covariance
    /// (no copy of the matrix); returns the mean.
    pub(crate) fn transform_into(
        &self,
        w: &MerweWeights,
        cov: &mut SMatrix<f64, D, D>,
    ) -> SVector<f64, D> {
        let mean = self.mean(w);
        let m = &mean.data.0[0];
        // the deviations of the points as they are needed (not stored: two fewer copies of
        // N points)
        let d0 = deviation(&self.center.data.0[0], m);
        // acc[j][i] = sum over the points 1 ..= 2N of d_i d_j, for i <= j (column-major,
        // upper triangle), summed in point order
        let mut acc = [[0.0; D]; D];
        for col in self.plus.data.0.iter().chain(self.minus.data.0.iter()) {
            let d = deviation(col, m);
            for (j, aj) in acc.iter_mut().enumerate() {
                let dj = d[j];
                for (aij, di) in aj.iter_mut().zip(d.iter()).take(j + 1) {
                    *aij += *di * dj;
                }
            }
        }
        // c[j][i] = entry (i, j)
        let c = &mut cov.data.0;
        for j in 0..D {
            for i in 0..=j {
                let v = (d0[i] * d0[j]) * w.wc0 + acc[j][i] * w.wi;
                c[j][i] += v;
                if i != j {
                    c[i][j] += v;
                }
            }
        }
        mean
    }
}

/// `chi - mean`, coordinate by coordinate.
#[inline(always)]
fn deviation<const D: usize>(chi: &[f64; D], mean: &[f64; D]) -> [f64; D] {
    let mut d = [0.0; D];
    for ((di, ci), mi) in d.iter_mut().zip(chi.iter()).zip(mean.iter()) {
        *di = *ci - *mi;
    }
    d
}

/// Scaled sigma points of `(x, P)` exactly as filterpy 2.0.0's
/// `MerweScaledSigmaPoints.sigma_points(x, P)`: with `U = cholesky((n + lambda) P)` (upper,
/// reading the upper triangle of `P`), point `k + 1` is `x + U[k]` and point `n + k + 1` is
/// `x - U[k]`, `U[k]` the row `k` of `U` (= column `k` of `L = U^T`).
///
/// # Errors
/// [`UkfError::InvalidParameter`] for bad `params` (see [`MerweParams::weights`]);
/// [`UkfError::NonFinite`] if `x` or `P` has a NaN or infinity;
/// [`UkfError::NotPositiveDefinite`] if `(n + lambda) P` has no Cholesky factor. `stage` is
/// [`Stage::SigmaPoints`] in both cases.
pub fn merwe_sigma_points<const N: usize>(
    x: &SVector<f64, N>,
    p: &SMatrix<f64, N, N>,
    params: &MerweParams,
) -> Result<SigmaPoints<N, N>, UkfError> {
    let w = params.weights(N)?;
    if !x.iter().chain(p.iter()).all(|v| v.is_finite()) {
        return Err(UkfError::NonFinite {
            stage: Stage::SigmaPoints,
        });
    }
    let l = cholesky_lower(&(p * w.n_plus_lambda)).ok_or(UkfError::NotPositiveDefinite {
        stage: Stage::SigmaPoints,
    })?;
    Ok(points_from_factor(x, &l))
}

/// `x +/- columns of l`.
pub(crate) fn points_from_factor<const N: usize>(
    x: &SVector<f64, N>,
    l: &SMatrix<f64, N, N>,
) -> SigmaPoints<N, N> {
    let xv = &x.data.0[0];
    let mut plus = [[0.0; N]; N];
    let mut minus = [[0.0; N]; N];
    for ((pk, mk), lk) in plus.iter_mut().zip(minus.iter_mut()).zip(l.data.0.iter()) {
        for (((p, m), li), xi) in pk
            .iter_mut()
            .zip(mk.iter_mut())
            .zip(lk.iter())
            .zip(xv.iter())
        {
            *p = *li + *xi;
            *m = -*li + *xi;
        }
    }
    SigmaPoints {
        center: *x,
        plus: SMatrix::from_data(nalgebra::ArrayStorage(plus)),
        minus: SMatrix::from_data(nalgebra::ArrayStorage(minus)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn weights_sum_to_one_and_match_filterpy_formulas() {
        let p = MerweParams {
            spread_alpha: 0.5,
            prior_beta: 2.0,
            secondary_kappa: 0.0,
        };
        let w = p.weights(3).unwrap();
        assert!((w.lambda - (-2.25)).abs() < 1e-15);
        assert!((w.wm0 - (-3.0)).abs() < 1e-15);
        assert!((w.wc0 - (-3.0 + 1.0 - 0.25 + 2.0)).abs() < 1e-15);
        assert!((w.wm0 + 6.0 * w.wi - 1.0).abs() < 1e-15);
        let bad = MerweParams {
            spread_alpha: 0.5,
            prior_beta: 2.0,
            secondary_kappa: -3.0,
        };
        assert_eq!(
            bad.weights(3),
            Err(UkfError::InvalidParameter(Param::Scaling))
        );
        let bad = MerweParams {
            spread_alpha: 0.0,
            ..p
        };
        assert_eq!(
            bad.weights(3),
            Err(UkfError::InvalidParameter(Param::SpreadAlpha))
        );
    }

    #[test]
    fn points_are_rows_of_upper_factor() {
        let params = MerweParams {
            spread_alpha: 1.0,
            prior_beta: 2.0,
            secondary_kappa: 0.0,
        };
        // n + lambda = 2; (n+lambda) P = [[8, 2], [2, 2]]; U = [[sqrt8, 2/sqrt8], [0, sqrt(1.5)]]
        let x = Vector2::new(1.0, -1.0);
        let p = Matrix2::new(4.0, 1.0, 1.0, 1.0);
        let s = merwe_sigma_points(&x, &p, &params).unwrap();
        let u00 = 8.0f64.sqrt();
        let u01 = 2.0 / u00;
        let u11 = (2.0 - u01 * u01).sqrt();
        let expect = [
            x,
            x + Vector2::new(u00, u01),
            x + Vector2::new(0.0, u11),
            x - Vector2::new(u00, u01),
            x - Vector2::new(0.0, u11),
        ];
        for (i, e) in expect.iter().enumerate() {
            assert!((s.get(i).unwrap() - e).abs().max() < 1e-14, "point {i}");
        }
        assert!(s.get(5).is_none());
        let w = params.weights(2).unwrap();
        let (m, c) = s.transform(&w, &Matrix2::zeros());
        assert!((m - x).abs().max() < 1e-14);
        assert!((c - p).abs().max() < 1e-13);
    }
}
