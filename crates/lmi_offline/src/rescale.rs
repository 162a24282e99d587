//! [`SolveMethod::Rescaled`]: the synthesis SDP conditioned for Clarabel.
//!
//! Why the direct solve stops early (measured; crate README "Solver"): at its `Solved`
//! point the LMI slacks have eigenvalues from 1e-9 up to 9e5 (the torque rows carry
//! `c31 Y1` with `Y1` of order 1e4), and Clarabel's stopping tests divide the residuals by
//! the norms of the iterate (`|s|` about 3e5). So `Solved` allowed an absolute dual residual
//! of 5e-4 against an objective of 0.04: the dual bound was not a bound, the iterates were
//! still descending a shallow valley, and where the test first passed depended on rounding
//! (the BLAS threads).
//!
//! What this method does instead, none of which changes the feasible set or the optimum:
//! 1. **Distinct LMIs only.** theta5 and theta6 do not enter the LMIs, and (30) and (32)
//!    depend on theta1 only, so of the 192 vertex LMIs 20 are different (16 of (31), 2 of
//!    (30), 2 of (32)). Exact duplicates are dropped. Fixed variables
//!    ([`crate::Mode::Quadratic`]) are eliminated instead of held by equality rows.
//! 2. **A first point** `v0` from Clarabel with loose tolerances (gap 1e-5, feasibility
//!    1e-6). It is far from the optimum (gamma 0.074 against 0.0415 for the checked-in
//!    config) but its magnitudes are right, and that is all it is used for.
//! 3. **The rescaled solve.** With `F_j(v0)` the value of LMI `j` at the first point:
//!    - each variable is measured in units of its own size: `v = D w`,
//!      `D = diag(max(|v0_k|, 1e-3 max|v0|))`;
//!    - each LMI is replaced by the congruence `S_j F_j S_j` with
//!      `S_j = diag(F_j(v0))^(-1/2)` (diagonal floored at 1e-6 of its largest entry), which
//!      is `>= 0` exactly when `F_j` is;
//!    - the cost is divided by `gamma(v0)`, so that it is of order 1.
//!
//!    Clarabel then sees entries and a solution of order 1, and its tolerances mean what
//!    they say; chordal decomposition is off (the LMIs are 9x9 at most). The gap tolerance
//!    is the tightest of 1e-7, 3e-7 and 1e-6 for which Clarabel reports `Solved`.
//!
//! Rescaling a second time, at the rescaled solution, does worse: at a point that close to
//! the optimum some LMI rows are nearly zero, and their scales blow up.
//!
//! Measured (crate README "Solver"): on the checked-in config gamma is 0.04153076 for 1, 2
//! and 4 BLAS threads (2e-7 apart) and 2e-7 to 4e-7 above CSDP's bound; on 16 other configs
//! (weights and box) within 3e-6 of CSDP and of each other. The decision matrices are
//! determined less well than gamma: between 1 and 2 threads `X11` differs by 3e-7 of its
//! size and the gain block `Y1` by up to 1e-2 (the optimum is shallow in those directions),
//! so the last digits of the table are reproducible only because the BLAS threads are
//! fixed ([`crate::set_blas_threads`]).
//!
//! [`SolveMethod::Rescaled`]: crate::SolveMethod::Rescaled

use clarabel::solver::{DefaultSettings, SolverStatus};
use nalgebra::{DMatrix, DVector};

use crate::SynthesisError;
use crate::model::DesignConfig;
use crate::solve::{ClarabelRun, LmiBlock, SdpProblem, default_settings, run_clarabel};

/// Tolerances of the first point (duality gap; feasibility).
const FIRST_POINT_TOLERANCES: (f64, f64) = (1e-5, 1e-6);
/// Duality-gap tolerances of the rescaled solve (its cost is about 1, so they are relative),
/// tightest first: the first that Clarabel reports `Solved` is taken. Clarabel's PSD cones
/// reach 1e-7 on some configs and stall between 1e-7 and 1e-6 on others.
const RESCALED_GAPS: [f64; 3] = [1e-7, 3e-7, 1e-6];
/// Feasibility tolerance of the rescaled solve.
const RESCALED_FEASIBILITY: f64 = 1e-6;
/// A variable's scale is at least this fraction of the largest `|v0_k|`.
const VARIABLE_SCALE_FLOOR: f64 = 1e-3;
/// An LMI row's scale uses at least this fraction of the largest diagonal entry.
const ROW_SCALE_FLOOR: f64 = 1e-6;

/// Solve `problem` as described in the module documentation. The returned run holds the
/// full decision vector, the status of the solve taken, and the iterations and time of all
/// solves.
pub(crate) fn solve(
    problem: &SdpProblem,
    config: &DesignConfig,
) -> Result<ClarabelRun, SynthesisError> {
    let reduced = distinct_free(problem);
    let first = run_clarabel(&reduced, settings(config, FIRST_POINT_TOLERANCES, true)?)?;
    let (mut iterations, mut solve_s) = (first.iterations, first.solve_s);
    let mut run = first.clone();
    if usable(first.status) {
        let (scaled, d) = rescaled(&reduced, &first.x);
        for gap in RESCALED_GAPS {
            let next = run_clarabel(
                &scaled,
                settings(config, (gap, RESCALED_FEASIBILITY), false)?,
            )?;
            iterations += next.iterations;
            solve_s += next.solve_s;
            run = ClarabelRun {
                x: next.x.iter().zip(&d).map(|(w, dk)| w * dk).collect(),
                ..next
            };
            if run.status == SolverStatus::Solved {
                break;
            }
        }
    }
    Ok(ClarabelRun {
        x: problem.decision_vector(&run.x),
        status: run.status,
        iterations,
        solve_s,
    })
}

/// A point to rescale at (a `Solved` or `AlmostSolved` one).
fn usable(status: SolverStatus) -> bool {
    matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
}

/// Clarabel's defaults with the given gap and feasibility tolerances, chordal decomposition
/// on or off.
fn settings(
    config: &DesignConfig,
    (gap, feasibility): (f64, f64),
    chordal: bool,
) -> Result<DefaultSettings<f64>, SynthesisError> {
    let mut settings = default_settings(config)?;
    settings.tol_gap_abs = gap;
    settings.tol_gap_rel = gap;
    settings.tol_feas = feasibility;
    settings.chordal_decomposition_enable = chordal;
    Ok(settings)
}

/// The problem over its free variables ([`SdpProblem::free_variables`]) only, with each
/// distinct LMI once.
pub(crate) fn distinct_free(problem: &SdpProblem) -> SdpProblem {
    let free = problem.free_variables();
    let mut blocks: Vec<LmiBlock> = Vec::new();
    for block in &problem.blocks {
        let reduced = LmiBlock {
            constant: block.constant.clone(),
            coefficients: free
                .iter()
                .map(|&k| block.coefficients[k].clone())
                .collect(),
        };
        if !blocks.contains(&reduced) {
            blocks.push(reduced);
        }
    }
    SdpProblem {
        cost: free.iter().map(|&k| problem.cost[k]).collect(),
        blocks,
        fixed: Vec::new(),
    }
}

/// `F(v) = constant + sum_k v_k coefficients[k]`.
pub(crate) fn lmi_value(block: &LmiBlock, v: &[f64]) -> DMatrix<f64> {
    let mut f = block.constant.clone();
    for (fk, &vk) in block.coefficients.iter().zip(v) {
        if vk != 0.0 {
            f += fk * vk;
        }
    }
    f
}

/// The problem rescaled at `v0` (module documentation, step 3), and the variable scales
/// `D`: a solution `w` of the rescaled problem is `v = D w`.
pub(crate) fn rescaled(problem: &SdpProblem, v0: &[f64]) -> (SdpProblem, Vec<f64>) {
    let largest = v0.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let floor = (VARIABLE_SCALE_FLOOR * largest).max(f64::MIN_POSITIVE);
    let d: Vec<f64> = v0.iter().map(|x| x.abs().max(floor)).collect();
    let blocks = problem
        .blocks
        .iter()
        .map(|block| {
            let f = lmi_value(block, v0);
            let n = f.nrows();
            let top = (0..n).map(|i| f[(i, i)]).fold(0.0_f64, f64::max);
            let row_floor = (ROW_SCALE_FLOOR * top).max(f64::MIN_POSITIVE);
            let s = DMatrix::from_diagonal(&DVector::from_iterator(
                n,
                (0..n).map(|i| 1.0 / f[(i, i)].max(row_floor).sqrt()),
            ));
            LmiBlock {
                constant: &s * &block.constant * &s,
                coefficients: block
                    .coefficients
                    .iter()
                    .zip(&d)
                    .map(|(fk, dk)| &s * fk * &s * *dk)
                    .collect(),
            }
        })
        .collect();
    let gamma0: f64 = problem.cost.iter().zip(v0).map(|(c, x)| c * x).sum();
    let unit = if gamma0.abs() > 0.0 {
        gamma0.abs()
    } else {
        1.0
    };
    let cost = problem
        .cost
        .iter()
        .zip(&d)
        .map(|(c, dk)| c * dk / unit)
        .collect();
    (
        SdpProblem {
            cost,
            blocks,
            fixed: Vec::new(),
        },
        d,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sym(a: f64, b: f64, c: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[a, b, b, c])
    }

    /// minimize v1 + v2 s.t. [[v1, 1], [1, v2]] >= 0, twice, and v3 fixed.
    fn toy() -> SdpProblem {
        let block = LmiBlock {
            constant: sym(0.0, 1.0, 0.0),
            coefficients: vec![sym(1.0, 0.0, 0.0), sym(0.0, 0.0, 1.0), sym(3.0, 0.0, 0.0)],
        };
        SdpProblem {
            cost: vec![1.0, 1.0, 0.0],
            blocks: vec![block.clone(), block],
            fixed: vec![2],
        }
    }

    #[test]
    fn duplicates_and_fixed_variables_are_dropped() {
        let r = distinct_free(&toy());
        assert_eq!(r.blocks.len(), 1);
        assert_eq!(r.cost, vec![1.0, 1.0]);
        assert_eq!(r.blocks[0].coefficients.len(), 2);
        assert!(r.fixed.is_empty());
    }

    #[test]
    fn rescaling_is_a_congruence_and_a_change_of_variables() {
        let p = distinct_free(&toy());
        let v0 = [4.0, 0.5];
        let (scaled, d) = rescaled(&p, &v0);
        assert_eq!(d, vec![4.0, 0.5]);
        // at w = 1 the rescaled LMI is S F(v0) S with unit diagonal, and the cost is 1
        let f = lmi_value(&scaled.blocks[0], &[1.0, 1.0]);
        assert!((f[(0, 0)] - 1.0).abs() < 1e-15 && (f[(1, 1)] - 1.0).abs() < 1e-15);
        assert!((f[(0, 1)] - 1.0 / 2.0_f64.sqrt()).abs() < 1e-15);
        let cost: f64 = scaled.cost.iter().sum();
        assert!((cost - 1.0).abs() < 1e-15);
        // any w: the rescaled LMI is PSD exactly when the original one is at v = D w
        for w in [[0.3, 0.2], [0.25, 2.0], [1.0, 1.0]] {
            let v = [d[0] * w[0], d[1] * w[1]];
            let original = lmi_value(&p.blocks[0], &v).symmetric_eigenvalues().min();
            let conditioned = lmi_value(&scaled.blocks[0], &w)
                .symmetric_eigenvalues()
                .min();
            assert_eq!(original >= 0.0, conditioned >= 0.0, "w = {w:?}");
        }
    }

    #[test]
    fn solves_the_toy_problem_to_its_optimum() {
        // optimum v1 = v2 = 1, cost 2
        let config = DesignConfig::default();
        let run = solve(&toy(), &config).unwrap();
        assert_eq!(run.status, SolverStatus::Solved);
        assert_eq!(run.x.len(), 3);
        assert!((run.x[0] + run.x[1] - 2.0).abs() < 1e-5, "{:?}", run.x);
        assert_eq!(run.x[2], 0.0);
    }
}
