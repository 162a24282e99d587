//! Export of the synthesis SDP in the SDPA sparse format (`.dat-s`), which CSDP, SDPA,
//! SDPT3, SeDuMi and most other SDP solvers read, so that gamma can be checked independently
//! of Clarabel.
//!
//! SDPA's primal form is: minimize `sum_i c_i x_i` subject to
//! `X = sum_i x_i F_i - F_0 >= 0`. The crate's LMIs are `F_j(v) = constant_j + sum_k v_k
//! coefficient_jk >= 0`, one diagonal block each, so `F_i` holds the coefficients of free
//! decision variable `i` and `F_0 = -constant`. Fixed variables ([`SdpProblem::fixed`]) are
//! left out: the exported `x` is the free part of the decision vector, in increasing order of
//! its index ([`SdpProblem::free_variables`]).
//!
//! The file: a comment line (`"` at the start), `m` (number of variables), the number of
//! blocks, the block sizes, the cost vector `c`, then one line `matrix block i j value` per
//! nonzero entry of the upper triangles (`i <= j`, 1-based; matrix 0 is `F_0`). Values are
//! written in Rust's shortest round-trip form, so the file carries the solver's data to the
//! last bit.

use std::fmt::Write as _;

use crate::solve::SdpProblem;

impl SdpProblem {
    /// The indices of the decision variables that are not fixed, in increasing order: the
    /// variables `x_1 .. x_m` of the SDPA export.
    pub fn free_variables(&self) -> Vec<usize> {
        (0..self.cost.len())
            .filter(|k| !self.fixed.contains(k))
            .collect()
    }

    /// The full decision vector from the `m` values of the free variables (fixed ones are
    /// zero), e.g. from another solver's solution of [`SdpProblem::to_sdpa`].
    pub fn decision_vector(&self, free: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.cost.len()];
        for (&k, &x) in self.free_variables().iter().zip(free) {
            v[k] = x;
        }
        v
    }

    /// The problem in SDPA sparse format (`.dat-s`), with `comment` on the first line.
    pub fn to_sdpa(&self, comment: &str) -> String {
        let free = self.free_variables();
        let mut s = String::new();
        // writing to a String cannot fail
        let _ = writeln!(s, "\"{}", comment.replace(['\n', '\r'], " "));
        let _ = writeln!(s, "{}", free.len());
        let _ = writeln!(s, "{}", self.blocks.len());
        let sizes: Vec<String> = self
            .blocks
            .iter()
            .map(|b| b.constant.nrows().to_string())
            .collect();
        let _ = writeln!(s, "{}", sizes.join(" "));
        let costs: Vec<String> = free
            .iter()
            .map(|&k| format!("{:e}", self.cost[k]))
            .collect();
        let _ = writeln!(s, "{}", costs.join(" "));
        let entries =
            |s: &mut String, matrix: usize, block: usize, m: &nalgebra::DMatrix<f64>, sign: f64| {
                for j in 0..m.ncols() {
                    for i in 0..=j {
                        let v = sign * m[(i, j)];
                        if v != 0.0 {
                            let _ = writeln!(s, "{matrix} {} {} {} {v:e}", block + 1, i + 1, j + 1);
                        }
                    }
                }
            };
        for (b, lmi) in self.blocks.iter().enumerate() {
            entries(&mut s, 0, b, &lmi.constant, -1.0);
        }
        for (i, &k) in free.iter().enumerate() {
            for (b, lmi) in self.blocks.iter().enumerate() {
                entries(&mut s, i + 1, b, &lmi.coefficients[k], 1.0);
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use crate::solve::{LmiBlock, SdpProblem};

    /// minimize x1 + x2 s.t. [[x1, 1], [1, x2]] >= 0 and x3 fixed: two free variables, one
    /// 2x2 block.
    #[test]
    fn small_problem_in_sdpa_sparse_format() {
        let e = |i: usize, j: usize| {
            let mut m = DMatrix::zeros(2, 2);
            m[(i, j)] = 1.0;
            m[(j, i)] = 1.0;
            m
        };
        let problem = SdpProblem {
            cost: vec![1.0, 1.0, 0.0],
            blocks: vec![LmiBlock {
                constant: e(0, 1),
                coefficients: vec![e(0, 0), e(1, 1), e(0, 0) * 5.0],
            }],
            fixed: vec![2],
        };
        assert_eq!(problem.free_variables(), vec![0, 1]);
        let text = problem.to_sdpa("toy\nproblem");
        assert_eq!(
            text,
            "\"toy problem\n2\n1\n2\n1e0 1e0\n0 1 1 2 -1e0\n1 1 1 1 1e0\n2 1 2 2 1e0\n"
        );
        assert_eq!(problem.decision_vector(&[1.5, 2.5]), vec![1.5, 2.5, 0.0]);
    }
}
