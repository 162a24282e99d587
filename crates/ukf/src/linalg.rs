//! Small dense helpers on static matrices: Cholesky factor, triangular solves, checks.
//!
//! All loops run over the const dimensions, so no index can be out of range.

use nalgebra::SMatrix;

/// Lower Cholesky factor `L` (`L L^T = A`) computed from the UPPER triangle of `a`, i.e.
/// `L = U^T` where `U` is LAPACK's `dpotrf('U')` / `scipy.linalg.cholesky(a)` upper factor.
///
/// Returns `None` if a pivot is not `> 0` (not positive definite, or NaN) or a result entry
/// is not finite. The strictly lower triangle of `a` is never read.
pub(crate) fn cholesky_lower<const D: usize>(a: &SMatrix<f64, D, D>) -> Option<SMatrix<f64, D, D>> {
    cholesky_lower_scaled(a, 1.0)
}

/// [`cholesky_lower`] of `scale * a`, bit-identical to `cholesky_lower(&(a * scale))` (each
/// entry is scaled by the same single multiplication) without forming the scaled matrix.
///
/// Every off-diagonal entry `L[i][j]` enters the pivot of row `i` squared, so a non-finite
/// entry makes that pivot `-inf` or NaN and the factorization fails: a returned factor is
/// always finite.
pub(crate) fn cholesky_lower_scaled<const D: usize>(
    a: &SMatrix<f64, D, D>,
    scale: f64,
) -> Option<SMatrix<f64, D, D>> {
    // column-major storage: a[c][r] is entry (r, c)
    let a = &a.data.0;
    // u[i][k] = L(i, k) (row i of L), which is column i of U = L^T: the storage of U.
    let mut u = [[0.0f64; D]; D];
    if !factor_all(a, scale, &mut u, D <= UNROLLED_MAX_DIM) {
        return None;
    }
    // L = U^T, column-major: column k of L holds L(i, k) = u[i][k]
    let mut l = [[0.0f64; D]; D];
    for (k, lk) in l.iter_mut().enumerate() {
        for (i, lik) in lk.iter_mut().enumerate().skip(k) {
            *lik = u[i][k];
        }
    }
    Some(SMatrix::from_data(nalgebra::ArrayStorage(l)))
}

/// All columns of the factorization into `u` (see [`cholesky_lower_scaled`]), `false` at the
/// first pivot that is not positive and finite. `unrolled` (only for `D <=`
/// [`UNROLLED_MAX_DIM`]) gives the same operations in straight-line code.
#[inline(always)]
fn factor_all<const D: usize>(
    a: &[[f64; D]; D],
    scale: f64,
    u: &mut [[f64; D]; D],
    unrolled: bool,
) -> bool {
    if unrolled {
        // one call per column, each inlined with its constant index, so that every loop has
        // a constant trip count and the whole factorization becomes straight-line code with
        // its entries in registers (the compiler does not unroll the column loop by itself:
        // its inner loops' trip counts depend on the column). Columns past `D` do nothing.
        factor_column(a, scale, u, 0)
            && factor_column(a, scale, u, 1)
            && factor_column(a, scale, u, 2)
            && factor_column(a, scale, u, 3)
            && factor_column(a, scale, u, 4)
            && factor_column(a, scale, u, 5)
            && factor_column(a, scale, u, 6)
            && factor_column(a, scale, u, 7)
    } else {
        (0..D).all(|j| factor_column(a, scale, u, j))
    }
}

/// The largest dimension [`cholesky_lower_scaled`] factors in straight-line code (the
/// estimator's 7 states and its 1- or 2-entry innovations are below it).
const UNROLLED_MAX_DIM: usize = 8;

/// Column `j` of the textbook column-by-column factorization: the pivot of row `j` and the
/// entries `L(i, j)`, `i > j`, from the columns before it. `false` if the pivot is not
/// positive and finite; `true` (nothing done) for `j >= D`.
// index loops on purpose: they compile to fewer instructions than the iterator chains here
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn factor_column<const D: usize>(
    a: &[[f64; D]; D],
    scale: f64,
    u: &mut [[f64; D]; D],
    j: usize,
) -> bool {
    if j >= D {
        return true;
    }
    let mut d = a[j][j] * scale;
    for k in 0..j {
        d -= u[j][k] * u[j][k];
    }
    // rejects d <= 0, NaN and +inf
    if !positive_finite(d) {
        return false;
    }
    // correctly rounded either way; fmath's is the FPU's on 32-bit Arm
    let ljj = fmath::sqrt(d);
    u[j][j] = ljj;
    for i in (j + 1)..D {
        // entry (j, i) of the upper triangle
        let mut s = a[i][j] * scale;
        for k in 0..j {
            s -= u[i][k] * u[j][k];
        }
        u[i][j] = s / ljj;
    }
    true
}

/// Solves `L L^T X = B` for `X` given the lower Cholesky factor `L`.
pub(crate) fn cholesky_solve<const D: usize, const C: usize>(
    l: &SMatrix<f64, D, D>,
    b: &SMatrix<f64, D, C>,
) -> SMatrix<f64, D, C> {
    let mut x = *b;
    for c in 0..C {
        // forward: L w = b
        for i in 0..D {
            let mut s = x[(i, c)];
            for k in 0..i {
                s -= l[(i, k)] * x[(k, c)];
            }
            x[(i, c)] = s / l[(i, i)];
        }
        // backward: L^T x = w
        for i in (0..D).rev() {
            let mut s = x[(i, c)];
            for k in (i + 1)..D {
                s -= l[(k, i)] * x[(k, c)];
            }
            x[(i, c)] = s / l[(i, i)];
        }
    }
    x
}

/// `|L^-1 y|^2 = y^T (L L^T)^-1 y`, always `>= 0` (or NaN if the inputs are).
pub(crate) fn quad_form_inv<const D: usize>(l: &SMatrix<f64, D, D>, y: &SMatrix<f64, D, 1>) -> f64 {
    let mut w = *y;
    let mut acc = 0.0;
    for i in 0..D {
        let mut s = w[i];
        for k in 0..i {
            s -= l[(i, k)] * w[k];
        }
        let wi = s / l[(i, i)];
        w[i] = wi;
        acc += wi * wi;
    }
    acc
}

/// `v > 0` and finite (false for NaN).
pub(crate) fn positive_finite(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

/// All entries finite.
pub(crate) fn all_finite<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> bool {
    all_finite_slice(a.as_slice())
}

/// All entries finite, without a branch per entry: `v * 0` is `0` for a finite `v` and NaN
/// for an infinity or a NaN, and a NaN anywhere makes a sum NaN. The terms go into eight
/// sums (the order does not matter: a sum of zeros is zero, a sum with a NaN is NaN), so
/// that the check of a 7 x 7 matrix is a chain of 7 additions rather than 49 (a check is a
/// branch the processor cannot retire before its sum is done).
#[inline(always)]
pub(crate) fn all_finite_slice(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 8];
    let mut chunks = v.chunks_exact(8);
    for c in &mut chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += *x * 0.0;
        }
    }
    for (a, x) in acc.iter_mut().zip(chunks.remainder()) {
        *a += *x * 0.0;
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) == 0.0
}

/// Largest absolute entry (0 for an empty matrix).
pub(crate) fn max_abs<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> f64 {
    a.as_slice().iter().fold(0.0, |m, v| {
        let av = libm::fabs(*v);
        if av > m { av } else { m }
    })
}

/// Symmetric to `rel_tol` relative to the largest absolute entry.
pub(crate) fn is_symmetric<const D: usize>(a: &SMatrix<f64, D, D>, rel_tol: f64) -> bool {
    let tol = rel_tol * max_abs(a);
    for i in 0..D {
        for j in (i + 1)..D {
            // written so that a NaN difference counts as asymmetric
            let within = libm::fabs(a[(i, j)] - a[(j, i)]) <= tol;
            if !within {
                return false;
            }
        }
    }
    true
}

/// `(A + A^T) / 2`.
pub(crate) fn symmetrized<const D: usize>(a: &SMatrix<f64, D, D>) -> SMatrix<f64, D, D> {
    (a + a.transpose()) * 0.5
}

/// Finite, symmetric (1e-9 relative), non-negative diagonal and `A + delta I` positive
/// definite with `delta = 1e-9 max(max|A|, 1e-300)`: "positive semidefinite up to roundoff".
pub(crate) fn is_psd_ish<const D: usize>(a: &SMatrix<f64, D, D>) -> bool {
    if !all_finite(a) || !is_symmetric(a, 1e-9) {
        return false;
    }
    if !(0..D).all(|i| a[(i, i)] >= 0.0) {
        return false;
    }
    let m = max_abs(a);
    let delta = 1e-9 * if m > 1e-300 { m } else { 1e-300 };
    let shifted = a + SMatrix::<f64, D, D>::identity() * delta;
    cholesky_lower(&shifted).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_slice_finds_every_non_finite_entry() {
        let ordinary = [1.0, -0.0, 0.0, -3.5e300, 5e-324, 7.0, -1e-10, 2.0, 0.5, 9.0];
        for len in 0..=20 {
            let v: [f64; 20] = core::array::from_fn(|i| ordinary[i % ordinary.len()]);
            assert!(all_finite_slice(&v[..len]), "len {len}");
            for at in 0..len {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN] {
                    let mut w = v;
                    w[at] = bad;
                    assert!(!all_finite_slice(&w[..len]), "len {len}, {bad} at {at}");
                }
            }
        }
        // infinities of both signs together (inf * 0 is NaN, not a cancelling pair)
        assert!(!all_finite_slice(&[f64::INFINITY, f64::NEG_INFINITY]));
    }
    use nalgebra::{Matrix3, Vector3};
    use proptest::prelude::*;

    /// `factor_all` both ways on `a` (D x D); the same answer and, when factored, the same
    /// bits in every entry.
    fn unrolled_matches_loops<const D: usize>(a: &[[f64; D]; D], scale: f64) {
        let (mut u1, mut u2) = ([[0.0; D]; D], [[0.0; D]; D]);
        let ok1 = factor_all(a, scale, &mut u1, true);
        let ok2 = factor_all(a, scale, &mut u2, false);
        assert_eq!(ok1, ok2);
        if ok1 {
            for i in 0..D {
                for k in 0..D {
                    assert_eq!(u1[i][k].to_bits(), u2[i][k].to_bits(), "({i}, {k})");
                }
            }
        }
    }

    /// `B B^T + shift I` from the entries of `B`, column-major.
    fn gram<const D: usize>(b: &[f64], shift: f64) -> [[f64; D]; D] {
        let mut a = [[0.0; D]; D];
        for c in 0..D {
            for r in 0..D {
                a[c][r] = (0..D).map(|k| b[r * D + k] * b[c * D + k]).sum::<f64>();
            }
            a[c][c] += shift;
        }
        a
    }

    proptest! {
        // seeded, no regression files: every run checks the same cases
        #![proptest_config(ProptestConfig {
            cases: 512,
            failure_persistence: None,
            rng_seed: proptest::test_runner::RngSeed::Fixed(17),
            ..ProptestConfig::default()
        })]
        /// The straight-line factorization is the loop one, bit for bit, on positive
        /// definite, nearly singular and indefinite matrices, with a non-finite entry anywhere.
        #[test]
        fn unrolled_factorization_is_the_loop_one(
            b in proptest::collection::vec(-3.0f64..3.0, 64),
            shift in prop_oneof![Just(0.0), Just(1e-12), -0.5f64..2.0],
            scale in prop_oneof![Just(1.0), 0.1f64..10.0],
            bad in proptest::option::of((0usize..64, prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)])),
        ) {
            let mut b = b;
            if let Some((at, v)) = bad {
                b[at] = v;
            }
            unrolled_matches_loops(&gram::<7>(&b, shift), scale);
            unrolled_matches_loops(&gram::<8>(&b, shift), scale);
            unrolled_matches_loops(&gram::<2>(&b, shift), scale);
            unrolled_matches_loops(&gram::<1>(&b, shift), scale);
        }
    }

    #[test]
    fn cholesky_matches_hand_factor_and_solves() {
        let a = Matrix3::new(4.0, 2.0, 0.4, 2.0, 5.0, 1.0, 0.4, 1.0, 3.0);
        let l = cholesky_lower(&a).unwrap();
        assert!((l * l.transpose() - a).abs().max() < 1e-14);
        assert_eq!(l[(0, 1)], 0.0);
        let b = Vector3::new(1.0, -2.0, 0.5);
        let x = cholesky_solve(&l, &b);
        assert!((a * x - b).abs().max() < 1e-14);
        let q = quad_form_inv(&l, &b);
        assert!((q - b.dot(&x)).abs() < 1e-14);
    }

    #[test]
    fn cholesky_rejects_indefinite_and_nan() {
        let a = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(cholesky_lower(&a).is_none());
        let mut b = Matrix3::<f64>::identity();
        b[(1, 1)] = f64::NAN;
        assert!(cholesky_lower(&b).is_none());
        assert!(cholesky_lower(&Matrix3::<f64>::zeros()).is_none());
    }

    #[test]
    fn psd_ish() {
        assert!(is_psd_ish(&Matrix3::<f64>::zeros()));
        assert!(is_psd_ish(&Matrix3::new(
            1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0
        )));
        assert!(!is_psd_ish(&Matrix3::new(
            1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0
        )));
        assert!(!is_psd_ish(&Matrix3::new(
            1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        )));
    }
}
