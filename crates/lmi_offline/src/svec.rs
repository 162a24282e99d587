//! Clarabel's scaled packing of a symmetric matrix (`PSDTriangleConeT(n)`): the upper
//! triangle, column by column, off-diagonal entries multiplied by sqrt(2), so that
//! `<svec(A), svec(B)> = trace(A B)`. For 3x3:
//! `[X11, sqrt2 X12, X22, sqrt2 X13, sqrt2 X23, X33]`.

use nalgebra::DMatrix;

/// Number of packed entries of an `n x n` symmetric matrix.
pub const fn svec_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Pack the upper triangle of `m` (assumed symmetric) into `out` (appended).
pub fn svec_into(m: &DMatrix<f64>, out: &mut Vec<f64>) {
    let n = m.nrows();
    let sqrt2 = core::f64::consts::SQRT_2;
    for j in 0..n {
        for i in 0..=j {
            let v = m[(i, j)];
            out.push(if i == j { v } else { sqrt2 * v });
        }
    }
}

/// Unpack into a symmetric matrix.
pub fn smat(packed: &[f64], n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut k = 0;
    for j in 0..n {
        for i in 0..=j {
            let v = if i == j {
                packed[k]
            } else {
                packed[k] / core::f64::consts::SQRT_2
            };
            m[(i, j)] = v;
            m[(j, i)] = v;
            k += 1;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_by_three_layout_and_inner_product() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 4.0, 2.0, 3.0, 5.0, 4.0, 5.0, 6.0]);
        let mut p = Vec::new();
        svec_into(&a, &mut p);
        let s2 = core::f64::consts::SQRT_2;
        assert_eq!(p, vec![1.0, s2 * 2.0, 3.0, s2 * 4.0, s2 * 5.0, 6.0]);
        assert_eq!(smat(&p, 3), a);
        let b = DMatrix::from_row_slice(3, 3, &[0.5, -1.0, 0.0, -1.0, 2.0, 1.5, 0.0, 1.5, -3.0]);
        let mut q = Vec::new();
        svec_into(&b, &mut q);
        let dot: f64 = p.iter().zip(&q).map(|(x, y)| x * y).sum();
        assert!((dot - (&a * &b).trace()).abs() < 1e-12);
        assert_eq!(svec_len(3), 6);
    }
}
