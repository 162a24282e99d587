//! The guaranteed-cost LMI of section 5.2 (Eq. 30-33) at the 64 vertices, solved with
//! Clarabel.
//!
//! Decision variables (scaled coordinates, normalized parameters `rho = (theta - mid) / half`
//! in `[-1, 1]`):
//! * `X11(rho1) = Xc + rho1 Xd` (3x3 symmetric): the Lyapunov block, depending on omega2 only;
//! * `X21` (2x3), `X22` (2x2): constant slack blocks of `X~ = [[X11, 0], [X21, X22]]`;
//! * `Y1(rho1, rho3) = Y0 + rho1 Ya + rho3 Yb + rho1 rho3 Yab` (1x3), `Y~ = [Y1, 0]`: the gain
//!   block, independent of theta2;
//! * `W` (3x3 symmetric), with `gamma = trace(W)`.
//!
//! At vertex `p` (ERRATA 7 explains why these conditions cover the whole box):
//! * (31) `[[He(A X~ + B Y~) - diag(dX11/dt, 0), X~' Q^1/2, Y~' R^1/2], [Q^1/2 X~, -I, 0],
//!   [R^1/2 Y~, 0, -I]] <= -eps I` with `dX11/dt = (theta4 / half1) Xd`;
//! * (30) `X11 >= eps I`;
//! * (32) `[[W, I], [I, X11]] >= eps I`;
//! * (33) minimize `trace(W)`.
//!
//! [`Mode::Quadratic`] fixes `Xd = Ya = Yb = Yab = 0`: one Lyapunov matrix and one gain for
//! the whole box (quadratic stability), for comparison.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
    SupportedConeT::PSDTriangleConeT, SupportedConeT::ZeroConeT,
};
use nalgebra::{DMatrix, Matrix2, Matrix2x3, Matrix3, RowVector3};
use serde::Serialize;

use crate::SynthesisError;
use crate::descriptor::{Descriptor, INPUT_SCALE, N_ALG, N_DESC, N_PHYS, STATE_SCALE};
use crate::model::{DesignConfig, DesignModel, N_PARAMS, SolveMethod, VERTICES, Weights, param};
use crate::svec::{svec_into, svec_len};

/// Scheduled (parameter-dependent) or quadratic (constant) design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// `X11(theta1)`, `Y1(theta1, theta3)`.
    Scheduled,
    /// Constant `X11`, `Y1`.
    Quadratic,
}

/// A run of consecutive scalar decision variables in the solver's variable vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Block {
    /// Offset of the first entry.
    pub(crate) start: usize,
    /// Number of entries.
    pub(crate) len: usize,
}

impl Block {
    /// The block of `len` entries right after `self`.
    const fn then(self, len: usize) -> Self {
        Self {
            start: self.end(),
            len,
        }
    }

    /// One past the last entry.
    pub(crate) const fn end(self) -> usize {
        self.start + self.len
    }

    /// The offsets of the block.
    pub(crate) const fn range(self) -> core::ops::Range<usize> {
        self.start..self.end()
    }

    /// Offset of entry `i` of the block.
    pub(crate) const fn at(self, i: usize) -> usize {
        assert!(i < self.len);
        self.start + i
    }
}

/// Entries of a symmetric 3x3 block: the upper triangle, column by column (the order of
/// [`crate::svec`], without its sqrt 2).
const SYM_PHYS_LEN: usize = svec_len(N_PHYS);

/// Offset, inside a packed symmetric block, of diagonal entry `j`: the last entry of column
/// `j` of the upper triangle.
const fn sym_diagonal(j: usize) -> usize {
    svec_len(j + 1) - 1
}

/// Where each decision matrix sits in the solver's variable vector, in this order: `Xc`,
/// `Xd`, `X21` (row-major), `X22` (row-major, not symmetric), `Y0`, `Ya`, `Yb`, `Yab`, `W`.
/// The order fixes the columns of the conic problem, so changing it changes the solver's
/// arithmetic (and its last digits).
pub(crate) mod layout {
    use super::{Block, N_PHYS, SYM_PHYS_LEN};
    use crate::descriptor::N_ALG;

    /// `Xc` of `X11 = Xc + rho1 Xd` (symmetric, packed).
    pub(crate) const XC: Block = Block {
        start: 0,
        len: SYM_PHYS_LEN,
    };
    /// `Xd` (symmetric, packed).
    pub(crate) const XD: Block = XC.then(SYM_PHYS_LEN);
    /// Slack `X21` (2x3, row-major).
    pub(crate) const X21: Block = XD.then(N_ALG * N_PHYS);
    /// Slack `X22` (2x2, row-major).
    pub(crate) const X22: Block = X21.then(N_ALG * N_ALG);
    /// `Y0` of `Y1 = Y0 + rho1 Ya + rho3 Yb + rho1 rho3 Yab` (1x3).
    pub(crate) const Y0: Block = X22.then(N_PHYS);
    /// `Ya`, the rho1 term.
    pub(crate) const YA: Block = Y0.then(N_PHYS);
    /// `Yb`, the rho3 term.
    pub(crate) const YB: Block = YA.then(N_PHYS);
    /// `Yab`, the rho1 rho3 term.
    pub(crate) const YAB: Block = YB.then(N_PHYS);
    /// The four terms of `Y1` in the order of [`super::Decision::y`].
    pub(crate) const Y: [Block; 4] = [Y0, YA, YB, YAB];
    /// `W` of `gamma = trace(W)` (symmetric, packed).
    pub(crate) const W: Block = YAB.then(SYM_PHYS_LEN);
    /// The blocks that carry the parameter dependence, in the order [`Mode::Quadratic`]
    /// fixes them to zero.
    ///
    /// [`Mode::Quadratic`]: super::Mode::Quadratic
    pub(crate) const SCHEDULED: [Block; 4] = [XD, YA, YB, YAB];
}

/// Number of scalar decision variables.
pub const N_VARS: usize = layout::W.end();

/// Decision matrices (scaled coordinates).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Decision {
    /// `Xc` of `X11 = Xc + rho1 Xd`.
    pub xc: Matrix3<f64>,
    /// `Xd`.
    pub xd: Matrix3<f64>,
    /// Slack `X21`.
    pub x21: Matrix2x3<f64>,
    /// Slack `X22`.
    pub x22: Matrix2<f64>,
    /// `[Y0, Ya, Yb, Yab]` of `Y1 = Y0 + rho1 Ya + rho3 Yb + rho1 rho3 Yab`.
    pub y: [RowVector3<f64>; 4],
    /// `W`.
    pub w: Matrix3<f64>,
}

/// A symmetric 3x3 from its packed upper triangle `[m11, m12, m22, m13, m23, m33]`.
fn sym3(v: &[f64]) -> Matrix3<f64> {
    Matrix3::new(v[0], v[1], v[3], v[1], v[2], v[4], v[3], v[4], v[5])
}

impl Decision {
    /// From the flat variable vector.
    pub fn unpack(v: &[f64]) -> Self {
        let block = |b: Block| &v[b.range()];
        Self {
            xc: sym3(block(layout::XC)),
            xd: sym3(block(layout::XD)),
            x21: Matrix2x3::from_row_slice(block(layout::X21)),
            x22: Matrix2::from_row_slice(block(layout::X22)),
            y: layout::Y.map(|b| RowVector3::from_row_slice(block(b))),
            w: sym3(block(layout::W)),
        }
    }

    /// Scaled `X11` at normalized rho1.
    pub fn x11(&self, rho1: f64) -> Matrix3<f64> {
        self.xc + self.xd * rho1
    }

    /// Scaled `Y1` at normalized (rho1, rho3).
    pub fn y1(&self, rho1: f64, rho3: f64) -> RowVector3<f64> {
        self.y[0] + self.y[1] * rho1 + self.y[2] * rho3 + self.y[3] * (rho1 * rho3)
    }
}

/// `(mid, half)` of an interval.
pub(crate) fn mid_half(iv: [f64; 2]) -> (f64, f64) {
    (0.5 * (iv[0] + iv[1]), 0.5 * (iv[1] - iv[0]))
}

/// Normalized parameter in `[-1, 1]`.
pub(crate) fn normalized(value: f64, iv: [f64; 2]) -> f64 {
    let (m, h) = mid_half(iv);
    (value - m) / h
}

/// What the LMIs need of one vertex: the normalized scheduling parameters, the rate of
/// `X11` per unit of `Xd`, and the scaled descriptor matrices.
#[derive(Debug, Clone)]
pub(crate) struct VertexFrame {
    /// Normalized theta1 (omega2), on which `X11` and `Y1` depend.
    rho1: f64,
    /// Normalized theta3 (omega2 g*), on which `Y1` depends.
    rho3: f64,
    /// `dX11/dt = x11_rate * Xd`: theta4 (d omega2 / dt) over the half width of theta1.
    x11_rate: f64,
    /// Scaled `A^`, `B^` at (theta2, theta3).
    descriptor: Descriptor,
}

impl VertexFrame {
    /// At a vertex (or any parameter point) of the box.
    pub(crate) fn new(model: &DesignModel, vertex: &[f64; N_PARAMS]) -> Self {
        let b = &model.bounds;
        let (_, half1) = mid_half(b.theta1);
        Self {
            rho1: normalized(vertex[param::OMEGA2], b.theta1),
            rho3: normalized(vertex[param::OMEGA2_TIMES_GAIN], b.theta3),
            x11_rate: vertex[param::OMEGA2_RATE] / half1,
            descriptor: Descriptor::scaled(
                model,
                vertex[param::FRICTION_FACTOR],
                vertex[param::OMEGA2_TIMES_GAIN],
            ),
        }
    }

    /// The three LMIs as matrices that must be `>= 0` (margins included):
    /// `[-(31) - eps I, (30) - eps I, (32) - eps I]`. `eps = 0` gives the raw LMIs.
    pub(crate) fn lmis(&self, weights: &Weights, d: &Decision, eps: f64) -> [DMatrix<f64>; 3] {
        let x11 = d.x11(self.rho1);
        let padded = PaddedDecision::new(d, &x11, &d.y1(self.rho1, self.rho3));
        let x11_dot = d.xd * self.x11_rate;
        let f31 = -self.guaranteed_cost(&padded, &x11_dot, weights);
        let f30 = DMatrix::from_fn(N_PHYS, N_PHYS, |i, j| x11[(i, j)]);
        [
            minus_margin(f31, eps),
            minus_margin(f30, eps),
            minus_margin(trace_bound(&d.w, &x11), eps),
        ]
    }

    /// The matrix of (31), `<= 0` when the LMI holds:
    /// `[[He(A X~ + B Y~) - diag(dX11/dt, 0), X~' Q^1/2, Y~' R^1/2], [Q^1/2 X~, -I, 0],
    /// [R^1/2 Y~, 0, -I]]`.
    fn guaranteed_cost(
        &self,
        padded: &PaddedDecision,
        x11_dot: &Matrix3<f64>,
        weights: &Weights,
    ) -> DMatrix<f64> {
        let (x, y) = (&padded.x, &padded.y);
        let ax_by = &self.descriptor.a * x + &self.descriptor.b * y;
        let mut he = &ax_by + ax_by.transpose();
        let mut physical = he.view_mut((0, 0), (N_PHYS, N_PHYS));
        physical -= x11_dot;
        bordered_with_cost_rows(&he, padded, weights)
    }
}

/// `X~ = [[X11, 0], [X21, X22]]` and `Y~ = [Y1, 0]` at one parameter point.
struct PaddedDecision {
    /// `X~` (N_DESC x N_DESC).
    x: DMatrix<f64>,
    /// `Y~` (1 x N_DESC).
    y: DMatrix<f64>,
}

impl PaddedDecision {
    fn new(d: &Decision, x11: &Matrix3<f64>, y1: &RowVector3<f64>) -> Self {
        let mut x = DMatrix::zeros(N_DESC, N_DESC);
        x.view_mut((0, 0), (N_PHYS, N_PHYS)).copy_from(x11);
        x.view_mut((N_PHYS, 0), (N_ALG, N_PHYS)).copy_from(&d.x21);
        x.view_mut((N_PHYS, N_PHYS), (N_ALG, N_ALG))
            .copy_from(&d.x22);
        let mut y = DMatrix::zeros(1, N_DESC);
        y.view_mut((0, 0), (1, N_PHYS)).copy_from(y1);
        Self { x, y }
    }
}

/// `he` (N_DESC x N_DESC) bordered by the cost rows of (31): `Q^1/2 X~` for each weighted
/// state of `[x1, x2, x_tau, x3]` (scaled: `t_i sqrt(q_i)`; a state with `q_i = 0` has no
/// row), then `R^1/2 Y~` (scaled: `s_u sqrt(r)`), each with `-1` on the diagonal.
fn bordered_with_cost_rows(
    he: &DMatrix<f64>,
    padded: &PaddedDecision,
    weights: &Weights,
) -> DMatrix<f64> {
    let q = weights.q_diag;
    let rows: Vec<usize> = (0..q.len()).filter(|&i| q[i] > 0.0).collect();
    let n = N_DESC + rows.len() + 1;
    let mut l = DMatrix::zeros(n, n);
    l.view_mut((0, 0), (N_DESC, N_DESC)).copy_from(he);
    let mut border = |at: usize, row: &DMatrix<f64>| {
        l.view_mut((at, 0), (1, N_DESC)).copy_from(row);
        l.view_mut((0, at), (N_DESC, 1)).copy_from(&row.transpose());
        l[(at, at)] = -1.0;
    };
    for (k, &i) in rows.iter().enumerate() {
        let qs = STATE_SCALE[i] * q[i].sqrt();
        border(N_DESC + k, &(padded.x.rows(i, 1) * qs));
    }
    let rs = INPUT_SCALE * weights.r.sqrt();
    border(n - 1, &(&padded.y * rs));
    l
}

/// (32) `[[W, I], [I, X11]]`.
fn trace_bound(w: &Matrix3<f64>, x11: &Matrix3<f64>) -> DMatrix<f64> {
    let mut f = DMatrix::zeros(2 * N_PHYS, 2 * N_PHYS);
    f.view_mut((0, 0), (N_PHYS, N_PHYS)).copy_from(w);
    f.view_mut((N_PHYS, N_PHYS), (N_PHYS, N_PHYS))
        .copy_from(x11);
    for i in 0..N_PHYS {
        f[(i, N_PHYS + i)] = 1.0;
        f[(N_PHYS + i, i)] = 1.0;
    }
    f
}

/// `f - eps I`.
fn minus_margin(f: DMatrix<f64>, eps: f64) -> DMatrix<f64> {
    let n = f.nrows();
    f - DMatrix::identity(n, n) * eps
}

/// Result of one synthesis.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesis {
    /// Design mode.
    pub mode: Mode,
    /// The decision matrices.
    pub decision: Decision,
    /// `gamma = trace(W)`.
    pub gamma: f64,
    /// Clarabel's status (its variant name, e.g. `Solved`).
    pub status: String,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Solver time (s).
    pub solve_s: f64,
    /// The margin the LMIs were imposed with in the solver (slightly above `eps`, so that
    /// the recomputed margins stay at or below `-eps` despite the solver's tolerance).
    pub eps_imposed: f64,
}

/// The linear cost `q' v = trace(W)` (33): ones on the diagonal entries of the packed `W`.
fn trace_w_cost() -> Vec<f64> {
    let mut q = vec![0.0; N_VARS];
    for j in 0..N_PHYS {
        q[layout::W.at(sym_diagonal(j))] = 1.0;
    }
    q
}

/// The margin the LMIs are imposed with: 1 % and 1e-9 above `eps`, so that the margins
/// recomputed from the solution stay at or below `-eps` despite the solver's tolerance.
fn imposed_margin(eps: f64) -> f64 {
    eps * (1.0 + 1e-2) + 1e-9
}

/// The constraints in Clarabel's form `A v + s = b`, `s` in `cones`, with `A` kept column
/// by column (each column's rows increasing) until it is packed as CSC.
#[derive(Debug)]
struct ConicConstraints {
    /// `(row, value)` nonzeros of each column of `A`.
    columns: Vec<Vec<(usize, f64)>>,
    /// The right-hand side `b`.
    b: Vec<f64>,
    /// One cone per block of rows, in row order.
    cones: Vec<SupportedConeT<f64>>,
}

impl ConicConstraints {
    /// No rows yet, `n` variables.
    fn new(n: usize) -> Self {
        Self {
            columns: vec![Vec::new(); n],
            b: Vec::new(),
            cones: Vec::new(),
        }
    }

    /// `v_k = 0` for each listed variable: one zero-cone row each (`s = 0 - v_k`).
    fn fix_to_zero(&mut self, vars: impl IntoIterator<Item = usize>) {
        let first = self.b.len();
        for k in vars {
            self.columns[k].push((self.b.len(), 1.0));
            self.b.push(0.0);
        }
        self.cones.push(ZeroConeT(self.b.len() - first));
    }

    /// `F(v) = constant + sum_k v_k coefficients[k] >= 0`: one PSD cone,
    /// `s = svec(F(v)) = b - A v`, so `b = svec(constant)` and column `k` of `A` gets
    /// `-svec(coefficients[k])`.
    fn push_psd(&mut self, lmi: &LmiBlock) {
        let n = lmi.constant.nrows();
        let row0 = self.b.len();
        svec_into(&lmi.constant, &mut self.b);
        for (column, fk) in self.columns.iter_mut().zip(&lmi.coefficients) {
            let mut packed = Vec::with_capacity(svec_len(n));
            svec_into(fk, &mut packed);
            for (i, v) in packed.into_iter().enumerate() {
                if v != 0.0 {
                    column.push((row0 + i, -v));
                }
            }
        }
        self.cones.push(PSDTriangleConeT(n));
    }

    /// The problem in Clarabel's form: the zero rows of the fixed variables first, then one
    /// PSD cone per LMI block.
    fn of(problem: &SdpProblem) -> Self {
        let mut constraints = Self::new(problem.cost.len());
        if !problem.fixed.is_empty() {
            constraints.fix_to_zero(problem.fixed.iter().copied());
        }
        for lmi in &problem.blocks {
            constraints.push_psd(lmi);
        }
        constraints
    }

    /// `A` as Clarabel's CSC matrix.
    fn a_matrix(&self) -> CscMatrix<f64> {
        let mut colptr = vec![0usize];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for column in &self.columns {
            for &(r, v) in column {
                rowval.push(r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(self.b.len(), self.columns.len(), colptr, rowval, nzval)
    }
}

/// One linear matrix inequality `F(v) = constant + sum_k v_k coefficients[k] >= 0` (symmetric
/// matrices, `coefficients[k]` for decision variable `k`).
#[derive(Debug, Clone, PartialEq)]
pub struct LmiBlock {
    /// `F(0)`.
    pub constant: DMatrix<f64>,
    /// `F(e_k) - F(0)` for each variable `k`.
    pub coefficients: Vec<DMatrix<f64>>,
}

/// A semidefinite program in the form every SDP solver reads: minimize `cost' v` subject to
/// `F_j(v) >= 0` for every block `j` and `v_k = 0` for every `k` in `fixed`.
///
/// From [`sdp_problem`], `v` is the decision vector (the [`N_VARS`] entries of [`Decision`],
/// packed as [`Decision::unpack`] reads them), the blocks are (31), (30) and (32) of each
/// vertex in vertex order, and the margins (`-eps I`) are inside the blocks' constant terms,
/// in the scaled coordinates of the crate README.
#[derive(Debug, Clone, PartialEq)]
pub struct SdpProblem {
    /// Linear cost, one entry per variable (`trace(W)`: ones on the diagonal entries of `W`).
    pub cost: Vec<f64>,
    /// The LMIs.
    pub blocks: Vec<LmiBlock>,
    /// Variables fixed to zero ([`Mode::Quadratic`]: the parameter-dependent blocks).
    pub fixed: Vec<usize>,
}

/// The LMIs of every vertex (and, in quadratic mode, the fixed variables of the scheduled
/// blocks). The LMIs are affine in the decision vector, so evaluating them at zero and at
/// each unit vector gives their constant term and coefficients.
fn assemble(model: &DesignModel, config: &DesignConfig, mode: Mode, eps: f64) -> SdpProblem {
    let fixed = match mode {
        Mode::Quadratic => layout::SCHEDULED.iter().flat_map(|b| b.range()).collect(),
        Mode::Scheduled => Vec::new(),
    };
    let zero = vec![0.0; N_VARS];
    let weights = &config.weights;
    let mut blocks = Vec::with_capacity(3 * VERTICES);
    for p in 0..VERTICES {
        let frame = VertexFrame::new(model, &model.bounds.vertex(p));
        let base = frame.lmis(weights, &Decision::unpack(&zero), eps);
        let mut unit = zero.clone();
        let mut per_var: Vec<[DMatrix<f64>; 3]> = Vec::with_capacity(N_VARS);
        for k in 0..N_VARS {
            unit[k] = 1.0;
            per_var.push(frame.lmis(weights, &Decision::unpack(&unit), eps));
            unit[k] = 0.0;
        }
        for (which, f0) in base.into_iter().enumerate() {
            let coefficients = per_var.iter().map(|fk| &fk[which] - &f0).collect();
            blocks.push(LmiBlock {
                constant: f0,
                coefficients,
            });
        }
    }
    SdpProblem {
        cost: trace_w_cost(),
        blocks,
        fixed,
    }
}

/// The semidefinite program that [`synthesize`] solves for `mode` (for export, e.g.
/// [`SdpProblem::to_sdpa`]). The config must be valid.
pub fn sdp_problem(config: &DesignConfig, mode: Mode) -> Result<SdpProblem, SynthesisError> {
    let model = config.model()?;
    Ok(assemble(
        &model,
        config,
        mode,
        imposed_margin(config.weights.eps),
    ))
}

/// The result of one Clarabel solve.
#[derive(Debug, Clone)]
pub(crate) struct ClarabelRun {
    /// Primal solution (the problem's variables).
    pub(crate) x: Vec<f64>,
    /// Clarabel's status.
    pub(crate) status: SolverStatus,
    /// Interior-point iterations.
    pub(crate) iterations: u32,
    /// Solver time (s).
    pub(crate) solve_s: f64,
}

impl ClarabelRun {
    /// `Solved`, or `AlmostSolved` when the config accepts it.
    pub(crate) fn accepted(&self, config: &DesignConfig) -> bool {
        matches!(self.status, SolverStatus::Solved)
            || (config.solver.accept_almost_solved
                && matches!(self.status, SolverStatus::AlmostSolved))
    }
}

/// Solve `problem` (minimize `cost' v`) with Clarabel.
pub(crate) fn run_clarabel(
    problem: &SdpProblem,
    settings: DefaultSettings<f64>,
) -> Result<ClarabelRun, SynthesisError> {
    let n = problem.cost.len();
    let constraints = ConicConstraints::of(problem);
    let p = CscMatrix::zeros((n, n));
    let mut solver = DefaultSolver::new(
        &p,
        &problem.cost,
        &constraints.a_matrix(),
        &constraints.b,
        &constraints.cones,
        settings,
    )
    .map_err(|e| SynthesisError::Setup(e.to_string()))?;
    solver.solve();
    Ok(ClarabelRun {
        x: solver.solution.x.clone(),
        status: solver.solution.status,
        iterations: solver.solution.iterations,
        solve_s: solver.solution.solve_time,
    })
}

/// Clarabel's default settings, quiet, with the config's iteration limit: what
/// [`SolveMethod::Direct`] uses, unchanged since the checked-in table was made.
pub(crate) fn default_settings(
    config: &DesignConfig,
) -> Result<DefaultSettings<f64>, SynthesisError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(config.solver.max_iter)
        .build()
        .map_err(|e| SynthesisError::Setup(e.to_string()))
}

/// Solve the LMI for `mode` with `config.solver.method`. The config must be valid
/// (`DesignConfig::model`).
///
/// OpenBLAS's thread count is set first ([`crate::set_blas_threads`], default 1), so the
/// answer does not depend on `OPENBLAS_NUM_THREADS`.
pub fn synthesize(config: &DesignConfig, mode: Mode) -> Result<Synthesis, SynthesisError> {
    crate::blas::apply_threads();
    let eps = imposed_margin(config.weights.eps);
    let problem = sdp_problem(config, mode)?;
    let run = match config.solver.method {
        SolveMethod::Direct => run_clarabel(&problem, default_settings(config)?)?,
        SolveMethod::Rescaled => crate::rescale::solve(&problem, config)?,
    };
    if !run.accepted(config) {
        return Err(SynthesisError::NotSolved {
            status: run.status.to_string(),
            iterations: run.iterations,
        });
    }
    let decision = Decision::unpack(&run.x);
    Ok(Synthesis {
        mode,
        gamma: decision.w.trace(),
        decision,
        status: run.status.to_string(),
        iterations: run.iterations,
        solve_s: run.solve_s,
        eps_imposed: eps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_tiles_the_variable_vector() {
        use layout::*;
        let blocks = [XC, XD, X21, X22, Y0, YA, YB, YAB, W];
        assert_eq!(blocks[0].start, 0);
        for pair in blocks.windows(2) {
            assert_eq!(pair[0].end(), pair[1].start);
        }
        assert_eq!(N_VARS, 40);
    }

    #[test]
    fn unpack_reads_each_block_where_the_layout_says() {
        // variable k holds the value k: each unpacked entry names its offset
        let v: Vec<f64> = (0..N_VARS).map(|k| k as f64).collect();
        let d = Decision::unpack(&v);
        let at = |b: Block, i: usize| b.at(i) as f64;
        assert_eq!(d.xc[(0, 2)], at(layout::XC, 3));
        assert_eq!(d.xd[(2, 1)], at(layout::XD, 4));
        assert_eq!(d.x21[(1, 0)], at(layout::X21, 3));
        assert_eq!(d.x22[(0, 1)], at(layout::X22, 1));
        for (y, b) in d.y.iter().zip(layout::Y) {
            assert_eq!(y[2], at(b, 2));
        }
        // the cost vector picks exactly the diagonal of W
        let cost: f64 = trace_w_cost().iter().zip(&v).map(|(q, x)| q * x).sum();
        assert_eq!(cost, d.w.trace());
        assert_eq!(d.w[(2, 2)], at(layout::W, 5));
    }
}
