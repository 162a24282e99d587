//! The estimator's process model `f` and measurement model `h`.
//!
//! State (Eq. 21 extended): `x = [z, omega1, omega2, alpha, M, theta1, theta2]`:
//! bristle deflection (m), upper and lower wheel speeds (rad/s), road parameter alpha, brake
//! torque capacity M (N m, ERRATA 13), upper and lower wheel angles (rad).
//!
//! Continuous dynamics (sign convention of `lugre`, ERRATA 4:
//! `v_rel = r2 omega2 - r1 omega1 >= 0` in braking, `mu >= 0`):
//!
//! * Eq. (1)/(23) or the average lumped model (ERRATA 3): `dz/dt = v_rel - a(v_rel, r1 w1) z`;
//! * Eq. (2): `mu = sigma0 z + sigma1 dz/dt + sigma2 v_rel`;
//! * Eq. (5)/(24) with bearings, `tau_1` in place of the misprinted `tau_b` (ERRATA 4):
//!   `J1 dw1/dt = Fn r1 mu - tau_1 - d1 w1 - M10`;
//! * Eq. (6)/(25) with bearings: `J2 dw2/dt = -Fn r2 mu - d2 w2 - M20`;
//! * Eq. (8): `Fn L (sin phi - mu cos phi) = Mg + tau_1`, `tau_1` the torque the brake
//!   transmits (ERRATA 12: the capacity `M` while the wheel turns, the holding torque
//!   `Fn r1 mu - M10` while it is locked);
//! * Eq. (26): `d alpha/dt = 0` (plus process noise: random walk);
//! * actuator (ERRATA 13): `dM/dt = c31 (b(u) - M)`, `u` the commanded duty;
//! * `d theta_i / dt = omega_i`.
//!
//! Discretization (ERRATA 9, default [`Discretization::ExactBristleMidpoint`]): the bristle
//! state is advanced exactly for speeds frozen over the step ([`DynamicModel::advance`]);
//! the wheels by a two-pass predictor-corrector (explicit midpoint) driven by the exact mean
//! friction of the step; the actuator exactly; the angles by the trapezoid rule. Stiction:
//! `omega1` never goes below 0; when a step would take it below 0 the wheel stops and the
//! brake holds (if it can: holding torque `<= M`). The paper's Eq. (27) (forward Euler on
//! everything) is available as [`Discretization::ForwardEuler`] only to show its instability.

use lugre::{BristleStep, DynamicModel};
use nalgebra::{SMatrix, SVector};
use rig_model::{ActuatorLag, RigModel, WheelLoads};
use ukf::{SigmaPoints, UkfModel};

use super::params::{Discretization, EstimatorParams};

/// Number of states.
pub const STATE_DIM: usize = 7;
/// Index of the bristle deflection z (m).
pub const IDX_Z: usize = 0;
/// Index of the upper wheel speed omega1 (rad/s).
pub const IDX_W1: usize = 1;
/// Index of the lower wheel speed omega2 (rad/s).
pub const IDX_W2: usize = 2;
/// Index of the road parameter alpha.
pub const IDX_ALPHA: usize = 3;
/// Index of the brake torque capacity M (N m).
pub const IDX_TORQUE: usize = 4;
/// Index of the upper wheel angle theta1 (rad).
pub const IDX_TH1: usize = 5;
/// Index of the lower wheel angle theta2 (rad).
pub const IDX_TH2: usize = 6;

/// State vector `[z, omega1, omega2, alpha, M, theta1, theta2]`.
pub type StateVector = SVector<f64, STATE_DIM>;
/// State covariance.
pub type StateMatrix = SMatrix<f64, STATE_DIM, STATE_DIM>;

/// Measurement matrix of both encoders, `y = H x = [theta1, theta2]`: the measurement is
/// linear in the state (the angles are states), so the filter uses the closed-form
/// [`ukf::Ukf::update_linear`] with it; [`UkfModel::h`] is the same map.
pub const H_BOTH_ENCODERS: SMatrix<f64, 2, STATE_DIM> =
    SMatrix::from_array_storage(nalgebra::ArrayStorage([
        [0.0, 0.0],
        [0.0, 0.0],
        [0.0, 0.0],
        [0.0, 0.0],
        [0.0, 0.0],
        [1.0, 0.0],
        [0.0, 1.0],
    ]));

/// Measurement matrix of the upper encoder only (Eq. 22 measures the upper wheel),
/// `y = H x = theta1`; see [`H_BOTH_ENCODERS`].
pub const H_UPPER_ENCODER: SMatrix<f64, 1, STATE_DIM> =
    SMatrix::from_array_storage(nalgebra::ArrayStorage([
        [0.0],
        [0.0],
        [0.0],
        [0.0],
        [0.0],
        [1.0],
        [0.0],
    ]));

/// The discrete-time process model at period T, with precomputed constants. `Copy`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessModel {
    p: EstimatorParams,
    /// The estimator's rig with its lever (`sin phi`, `cos phi`, the guard of Eq. 8,
    /// ERRATA 15) and reciprocal inertias precomputed: Eq. (5), (6), (8).
    rig: RigModel,
    /// The actuator's exact lag factors over T.
    act_lag: ActuatorLag,
}

impl ProcessModel {
    /// Precomputes the constants. `params` should be validated.
    pub fn new(params: &EstimatorParams) -> Self {
        Self {
            p: *params,
            rig: RigModel::new(&params.rig),
            act_lag: params.actuator.lag(params.period_s),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &EstimatorParams {
        &self.p
    }

    /// The rig equations with the estimator's rig: turning and locked loads (ERRATA 12),
    /// wheel accelerations.
    pub fn rig(&self) -> &RigModel {
        &self.rig
    }

    /// The road parameter used in the friction law: the state clamped into the box bounds
    /// (sigma points may lie outside them).
    pub(crate) fn friction_alpha(&self, alpha: f64) -> f64 {
        if alpha < self.p.alpha_min {
            self.p.alpha_min
        } else if alpha > self.p.alpha_max {
            self.p.alpha_max
        } else {
            alpha
        }
    }

    /// Instantaneous friction of Eq. (2) at a state (`mu = sigma0 z + sigma1 z' + sigma2 v_r`).
    pub fn instantaneous_mu(&self, x: &StateVector) -> f64 {
        let r = &self.p.rig;
        let w1 = nonneg(x[IDX_W1]);
        let w2 = nonneg(x[IDX_W2]);
        let v_rel = r.lower_radius_m * w2 - r.upper_radius_m * w1;
        self.p.friction_model.mu(
            &self.p.lugre,
            self.friction_alpha(x[IDX_ALPHA]),
            x[IDX_Z],
            v_rel,
            r.upper_radius_m * w1,
        )
    }

    /// Loads at a state (instantaneous friction; locked when `omega1 = 0` and the brake holds).
    pub fn loads_at(&self, x: &StateVector) -> WheelLoads {
        self.loads_with_mu(x, self.instantaneous_mu(x))
    }

    /// [`ProcessModel::loads_at`] with `mu = self.instantaneous_mu(x)` already computed.
    pub(crate) fn loads_with_mu(&self, x: &StateVector, mu: f64) -> WheelLoads {
        let w1 = nonneg(x[IDX_W1]);
        let w2 = nonneg(x[IDX_W2]);
        let cap = nonneg(x[IDX_TORQUE]);
        if w1 == 0.0
            && let Some(l) = self.rig.locked_loads(mu, w2, cap)
        {
            return l;
        }
        self.rig.turning_loads(mu, w1, w2, cap)
    }

    /// One step of T with the commanded duty held over it.
    pub fn transition(&self, x: &StateVector, duty: f64) -> StateVector {
        match self.p.discretization {
            Discretization::ExactBristleMidpoint => self.step_exact(x, duty),
            Discretization::ForwardEuler => self.step_euler(x, duty),
        }
    }

    /// [`ProcessModel::transition`] of all the sigma points of one predict, bit-identical to
    /// calling it on each point but sharing the work that points have in common with the
    /// centre point (with the Cholesky factor lower triangular, the points of the last
    /// columns perturb only the trailing states):
    ///
    /// * a point whose `z, omega1, omega2, alpha, M` are those of the centre (the angle
    ///   columns) differs only in the angles, which the step merely integrates: its result
    ///   is the centre's with its own angles;
    /// * a point whose friction inputs of the first pass (`z`, the clamped speeds and the
    ///   clamped alpha) are those of the centre (e.g. the torque column) reuses the centre's
    ///   first bristle step.
    ///
    /// Equality is tested on the bit patterns, so the shortcut never changes a result. The
    /// points are stepped pass by pass (every point's first pass, then every second pass);
    /// on an out-of-order core each pass of all points in one lane computation (module
    /// `batch`), which changes only the order in which independent points are computed; on
    /// an in-order core (bare-metal 32-bit Arm) point by point.
    pub fn transition_sigma_points(
        &self,
        sigmas: &SigmaPoints<STATE_DIM, STATE_DIM>,
        duty: f64,
    ) -> SigmaPoints<STATE_DIM, STATE_DIM> {
        self.transition_sigma_points_with(sigmas, duty, !IN_ORDER_CORE)
    }

    /// [`ProcessModel::transition_sigma_points`] with the passes in lane vectors
    /// (`transition_batched`) or point by point (`transition_point_by_point`); the two give
    /// the same bits (tested).
    fn transition_sigma_points_with(
        &self,
        sigmas: &SigmaPoints<STATE_DIM, STATE_DIM>,
        duty: f64,
        batched: bool,
    ) -> SigmaPoints<STATE_DIM, STATE_DIM> {
        if self.p.discretization != Discretization::ExactBristleMidpoint {
            return sigmas.map(|x| self.transition(x, duty));
        }
        // the actuator's target torque is the same for every point
        let target = self.p.actuator.static_torque_nm(duty);
        if batched {
            self.transition_batched(sigmas, target)
        } else {
            self.transition_point_by_point(sigmas, target)
        }
    }

    /// `transition_sigma_points` point by point (an in-order core, [`IN_ORDER_CORE`]): each
    /// point's two passes with the `Step` of `step_exact`, the first pass's bristle step
    /// shared with the centre where the inputs are the centre's; fewer instructions than
    /// gathering lane vectors where nothing overlaps (1.3k per step on the Cortex-M7 replay
    /// for the batches of an earlier version).
    fn transition_point_by_point(
        &self,
        sigmas: &SigmaPoints<STATE_DIM, STATE_DIM>,
        target: f64,
    ) -> SigmaPoints<STATE_DIM, STATE_DIM> {
        let xc = &sigmas.center;
        let mut sc = self.begin_step(xc, target);
        let torque_c = xc[IDX_TORQUE].to_bits();
        // the points in filterpy order: `plus` columns, then `minus` columns
        let points = || sigmas.plus.data.0.iter().chain(sigmas.minus.data.0.iter());
        // `None`: only the angles differ from the centre (its result with its own angles)
        let mut steps: [Option<Step>; 2 * STATE_DIM] = [None; 2 * STATE_DIM];
        for (step, col) in steps.iter_mut().zip(points()) {
            let mut st = self.begin_step(&StateVector::from(*col), target);
            if needs_own_step(&mut st, &sc, col[IDX_TORQUE].to_bits(), torque_c) {
                *step = Some(st);
            }
        }
        self.step_pass(&mut sc, None, true);
        for st in steps.iter_mut().flatten() {
            let known = if st.own_first { None } else { Some(sc.first) };
            self.step_pass(st, known, true);
        }
        self.step_pass(&mut sc, None, false);
        for st in steps.iter_mut().flatten() {
            self.step_pass(st, None, false);
        }
        let center = self.finish_step(xc, &sc);
        let one = |col: &[f64; STATE_DIM], step: &Option<Step>| -> [f64; STATE_DIM] {
            let x = StateVector::from(*col);
            match step {
                Some(st) => self.finish_step(&x, st).data.0[0],
                None => self.angles_only(&x, &center, sc.w1_0, sc.w2_0).data.0[0],
            }
        };
        let plus = core::array::from_fn(|i| one(&sigmas.plus.data.0[i], &steps[i]));
        let minus = core::array::from_fn(|i| one(&sigmas.minus.data.0[i], &steps[STATE_DIM + i]));
        SigmaPoints {
            center,
            plus: SMatrix::from_data(nalgebra::ArrayStorage(plus)),
            minus: SMatrix::from_data(nalgebra::ArrayStorage(minus)),
        }
    }

    /// The step of a point whose `z, omega1, omega2, alpha, M` are the centre's (an angle
    /// column): the centre's result `center` with the point's own angles (and raw alpha;
    /// `w1_0`, `w2_0` are the centre's clamped start speeds): the expressions of `step_exact`.
    pub(super) fn angles_only(
        &self,
        x: &StateVector,
        center: &StateVector,
        w1_0: f64,
        w2_0: f64,
    ) -> StateVector {
        let dt = self.p.period_s;
        let mut out = *center;
        // the raw alpha (the key holds the clamped one) is carried along
        out[IDX_ALPHA] = x[IDX_ALPHA];
        out[IDX_TH1] = x[IDX_TH1] + dt * 0.5 * (w1_0 + center[IDX_W1]);
        out[IDX_TH2] = x[IDX_TH2] + dt * 0.5 * (w2_0 + center[IDX_W2]);
        out
    }

    fn step_exact(&self, x: &StateVector, duty: f64) -> StateVector {
        let target = self.p.actuator.static_torque_nm(duty);
        self.step_exact_with(x, target, None).0
    }

    /// `step_exact` with the actuator's target torque `b(duty)`, optionally with the first
    /// bristle step already known (`reuse`, valid if its key equals this state's), returning
    /// the first bristle step too.
    #[inline(always)]
    fn step_exact_with(
        &self,
        x: &StateVector,
        target: f64,
        reuse: Option<&FirstPass>,
    ) -> (StateVector, FirstPass) {
        let mut s = self.begin_step(x, target);
        let first = reuse
            .filter(|f| same_key(&f.key, &s.key))
            .map(|f| f.bristle);
        self.step_pass(&mut s, first, true);
        self.step_pass(&mut s, None, false);
        (
            self.finish_step(x, &s),
            FirstPass {
                key: s.key,
                bristle: s.first,
            },
        )
    }

    /// The part of `step_exact` before its two passes: the clamped inputs and the exact
    /// actuator.
    #[inline(always)]
    pub(super) fn begin_step(&self, x: &StateVector, target: f64) -> Step {
        let alpha = self.friction_alpha(x[IDX_ALPHA]);
        let z0 = x[IDX_Z];
        let w1_0 = nonneg(x[IDX_W1]);
        let w2_0 = nonneg(x[IDX_W2]);
        // actuator, exact
        let m0 = x[IDX_TORQUE];
        let m_end = self.act_lag.capacity_end(m0, target);
        let cap_mean = nonneg(self.act_lag.capacity_mean(m0, target));
        Step {
            alpha,
            z0,
            w1_0,
            w2_0,
            m_end,
            cap_mean,
            w1_mid: w1_0,
            w2_mid: w2_0,
            z_end: z0,
            w1_new: w1_0,
            w2_new: w2_0,
            key: [
                z0.to_bits(),
                w1_0.to_bits(),
                w2_0.to_bits(),
                alpha.to_bits(),
            ],
            own_first: false,
            // overwritten by the first pass
            first: BristleStep {
                z_end_m: z0,
                mu_mean: 0.0,
                rate_per_s: 0.0,
            },
        }
    }

    /// One pass of the predictor-corrector of `step_exact` (the bristle step at the mid
    /// speeds, then the wheels), with the bristle step given if it is known.
    #[inline(always)]
    fn step_pass(&self, s: &mut Step, known: Option<BristleStep>, first_pass: bool) {
        let p = &self.p;
        let r = &p.rig;
        let dt = p.period_s;
        let model: DynamicModel = p.friction_model;
        let bristle = match known {
            Some(b) => b,
            None => {
                let v_rel = r.lower_radius_m * s.w2_mid - r.upper_radius_m * s.w1_mid;
                model.advance(
                    &p.lugre,
                    s.alpha,
                    s.z0,
                    v_rel,
                    r.upper_radius_m * s.w1_mid,
                    dt,
                )
            }
        };
        if first_pass {
            s.first = bristle;
        }
        let (w1n, w2n) = self.wheels(
            bristle.mu_mean,
            (s.w1_0, s.w1_mid),
            (s.w2_0, s.w2_mid),
            s.cap_mean,
        );
        s.z_end = bristle.z_end_m;
        s.w1_new = w1n;
        s.w2_new = w2n;
        s.w1_mid = 0.5 * (s.w1_0 + s.w1_new);
        s.w2_mid = 0.5 * (s.w2_0 + s.w2_new);
    }

    /// The wheels' part of a pass of `step_exact`: `(omega1, omega2)` at the end of the step
    /// (rad/s) from the mean friction `mu` of the pass's bristle step, each wheel's speed at
    /// the start and at which the loads are evaluated `(w_0, w_mid)`, and the mean brake
    /// capacity (N m). Stiction: a stopped upper wheel stays held if the brake can hold it;
    /// one that would pass below 0 within the step stops and is held.
    #[inline(always)]
    pub(super) fn wheels(
        &self,
        mu: f64,
        (w1_0, w1_mid): (f64, f64),
        (w2_0, w2_mid): (f64, f64),
        cap_mean: f64,
    ) -> (f64, f64) {
        let dt = self.p.period_s;
        let held = if w1_0 == 0.0 {
            self.rig.locked_loads(mu, w2_mid, cap_mean)
        } else {
            None
        };
        let (w1n, loads) = match held {
            Some(l) => (0.0, l),
            None => {
                let l = self.rig.turning_loads(mu, w1_mid, w2_mid, cap_mean);
                let w1n = w1_0 + dt * l.upper_accel_rad_s2;
                if w1n < 0.0 {
                    // stiction: the wheel stops within the step and the brake holds it
                    let l2 = self.rig.locked_loads(mu, w2_mid, cap_mean).unwrap_or(l);
                    (0.0, l2)
                } else {
                    (w1n, l)
                }
            }
        };
        (w1n, nonneg(w2_0 + dt * loads.lower_accel_rad_s2))
    }

    /// The state after the two passes of `step_exact`.
    #[inline(always)]
    fn finish_step(&self, x: &StateVector, s: &Step) -> StateVector {
        self.finish_with(x, s.z_end, (s.w1_0, s.w1_new), (s.w2_0, s.w2_new), s.m_end)
    }

    /// The state after the two passes of `step_exact` from the point's state at the start
    /// `x`, its bristle deflection at the end, each wheel's speed at the start and the end
    /// `(w_0, w_new)` and the brake capacity at the end: the angles by the trapezoid rule.
    #[inline(always)]
    pub(super) fn finish_with(
        &self,
        x: &StateVector,
        z_end: f64,
        (w1_0, w1_new): (f64, f64),
        (w2_0, w2_new): (f64, f64),
        m_end: f64,
    ) -> StateVector {
        let dt = self.p.period_s;
        let mut out = *x;
        out[IDX_Z] = z_end;
        out[IDX_W1] = w1_new;
        out[IDX_W2] = w2_new;
        out[IDX_TORQUE] = m_end;
        out[IDX_TH1] = x[IDX_TH1] + dt * 0.5 * (w1_0 + w1_new);
        out[IDX_TH2] = x[IDX_TH2] + dt * 0.5 * (w2_0 + w2_new);
        out
    }

    /// Eq. (27): forward Euler (with the same stiction clamp and the actuator in Euler form).
    fn step_euler(&self, x: &StateVector, duty: f64) -> StateVector {
        let p = &self.p;
        let r = &p.rig;
        let dt = p.period_s;
        let alpha = self.friction_alpha(x[IDX_ALPHA]);
        let w1 = nonneg(x[IDX_W1]);
        let w2 = nonneg(x[IDX_W2]);
        let v_rel = r.lower_radius_m * w2 - r.upper_radius_m * w1;
        let z = x[IDX_Z];
        let z_dot = p
            .friction_model
            .z_dot(&p.lugre, alpha, z, v_rel, r.upper_radius_m * w1);
        let mu = lugre::friction_mu(&p.lugre, z, z_dot, v_rel);
        let cap = nonneg(x[IDX_TORQUE]);
        let loads = self.rig.turning_loads(mu, w1, w2, cap);
        let target = p.actuator.static_torque_nm(duty);
        let mut out = *x;
        out[IDX_Z] = z + dt * z_dot;
        out[IDX_W1] = nonneg(w1 + dt * loads.upper_accel_rad_s2);
        out[IDX_W2] = nonneg(w2 + dt * loads.lower_accel_rad_s2);
        out[IDX_TORQUE] = x[IDX_TORQUE] + dt * p.actuator.rate_per_s * (target - x[IDX_TORQUE]);
        out[IDX_TH1] = x[IDX_TH1] + dt * w1;
        out[IDX_TH2] = x[IDX_TH2] + dt * w2;
        out
    }
}

/// Bare-metal 32-bit Arm (Cortex-M): in-order cores, where `transition_sigma_points` steps
/// the points one by one instead of in batches (fewer instructions, no overlap to gain).
/// Out-of-order cores, 32-bit Arm Linux (Cortex-A) included, take the batches.
const IN_ORDER_CORE: bool = cfg!(all(target_arch = "arm", target_os = "none"));

/// One point's `step_exact` between its stages (`begin_step`, two `step_pass`,
/// `finish_step`).
#[derive(Debug, Clone, Copy)]
pub(super) struct Step {
    pub(super) alpha: f64,
    pub(super) z0: f64,
    pub(super) w1_0: f64,
    pub(super) w2_0: f64,
    pub(super) m_end: f64,
    pub(super) cap_mean: f64,
    w1_mid: f64,
    w2_mid: f64,
    z_end: f64,
    w1_new: f64,
    w2_new: f64,
    /// Bit patterns of the first pass's inputs (`z`, clamped speeds, clamped alpha).
    key: [u64; 4],
    /// The point needs its own first bristle step: its key differs from the centre's (a
    /// sigma point's; `false` for the centre and for points that reuse its step).
    own_first: bool,
    /// The first pass's bristle step.
    first: BristleStep,
}

/// The first bristle step of `step_exact` and the bit patterns of its inputs
/// (`z`, clamped `omega1`, `omega2`, clamped alpha).
#[derive(Debug, Clone, Copy)]
struct FirstPass {
    key: [u64; 4],
    bristle: BristleStep,
}

/// Whether a sigma point whose `begin_step` is `st` (its raw torque's bits `torque`) needs a
/// step of its own next to the centre's `sc` (`torque_c`): not if only its angles differ
/// (it takes the centre's result with its own angles, `ProcessModel::angles_only`). Sets
/// `st.own_first` where its first bristle step is not the centre's.
#[inline(always)]
pub(super) fn needs_own_step(st: &mut Step, sc: &Step, torque: u64, torque_c: u64) -> bool {
    if same_key(&st.key, &sc.key) {
        torque != torque_c
    } else {
        st.own_first = true;
        true
    }
}

/// `a == b` for first-pass keys, element by element (an array comparison of `[u64; 4]`
/// becomes a byte-wise `memcmp` call on a 32-bit core).
#[inline(always)]
fn same_key(a: &[u64; 4], b: &[u64; 4]) -> bool {
    a[0] == b[0] && a[1] == b[1] && a[2] == b[2] && a[3] == b[3]
}

/// `max(v, 0)` that maps NaN to NaN (so that the filter detects it) and never panics.
fn nonneg(v: f64) -> f64 {
    if v < 0.0 { 0.0 } else { v }
}

impl UkfModel<STATE_DIM, 2> for ProcessModel {
    type Input = f64;
    fn f(&self, x: &StateVector, duty: &f64, _dt: f64) -> StateVector {
        self.transition(x, *duty)
    }
    fn f_sigma_points(
        &self,
        sigmas: &SigmaPoints<STATE_DIM, STATE_DIM>,
        duty: &f64,
        _dt: f64,
    ) -> SigmaPoints<STATE_DIM, STATE_DIM> {
        self.transition_sigma_points(sigmas, *duty)
    }
    /// Both encoders: `y = [theta1, theta2]`.
    fn h(&self, x: &StateVector) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(x[IDX_TH1], x[IDX_TH2])
    }
}

impl UkfModel<STATE_DIM, 1> for ProcessModel {
    type Input = f64;
    fn f(&self, x: &StateVector, duty: &f64, _dt: f64) -> StateVector {
        self.transition(x, *duty)
    }
    fn f_sigma_points(
        &self,
        sigmas: &SigmaPoints<STATE_DIM, STATE_DIM>,
        duty: &f64,
        _dt: f64,
    ) -> SigmaPoints<STATE_DIM, STATE_DIM> {
        self.transition_sigma_points(sigmas, *duty)
    }
    /// Upper encoder only (Eq. 22): `y = theta1`.
    fn h(&self, x: &StateVector) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(x[IDX_TH1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_linear_measurement_matrices_are_h() {
        let model = ProcessModel::new(&EstimatorParams::DEFAULT);
        // every state distinct, so a wrong column shows
        let x = StateVector::from_fn(|i, _| 1.0 + i as f64 * 0.37);
        let both: SVector<f64, 2> = UkfModel::<STATE_DIM, 2>::h(&model, &x);
        let upper: SVector<f64, 1> = UkfModel::<STATE_DIM, 1>::h(&model, &x);
        assert_eq!(H_BOTH_ENCODERS * x, both);
        assert_eq!(H_UPPER_ENCODER * x, upper);
    }

    /// A covariance with the given standard deviations and every pair correlated (the
    /// correlation of states `i`, `j` is `0.6^|i - j|`, positive definite).
    fn correlated(sd: [f64; STATE_DIM]) -> StateMatrix {
        StateMatrix::from_fn(|i, j| sd[i] * sd[j] * 0.6f64.powi((i as i32 - j as i32).abs()))
    }

    fn state(z: f64, w1: f64, w2: f64, alpha: f64, torque: f64) -> StateVector {
        StateVector::from([z, w1, w2, alpha, torque, 123.4, 125.6])
    }

    #[test]
    fn batched_point_by_point_and_single_point_steps_give_the_same_bits() {
        let model = ProcessModel::new(&EstimatorParams::DEFAULT);
        let merwe = EstimatorParams::DEFAULT.merwe;
        let typical = [2e-5, 0.5, 0.3, 0.05, 0.2, 1e-3, 1e-3];
        let cases = [
            // braking at slip 0.2, 40 km/h
            (state(4e-4, 89.4, 111.7, 0.5, 3.0), typical),
            // zero slip at the centre (r1 w1 = r2 w2)
            (state(0.0, 111.7 * 0.0995 / 0.099, 111.7, 0.5, 0.0), typical),
            // a locked wheel with points on both sides of 0
            (
                state(1e-3, 0.0, 60.0, 1.0, 8.0),
                [2e-5, 0.2, 0.3, 0.05, 0.2, 1e-3, 1e-3],
            ),
            // negative zero bristle, wide spread (points clamp speeds and alpha)
            (
                state(-0.0, 2.0, 3.0, 0.11, 1.0),
                [1e-4, 3.0, 4.0, 0.5, 2.0, 1e-2, 1e-2],
            ),
        ];
        for (x, sd) in cases {
            let sigmas = ukf::merwe_sigma_points(&x, &correlated(sd), &merwe).unwrap();
            for duty in [0.0, 0.48, 1.0] {
                let single = sigmas.map(|p| model.transition(p, duty));
                for batched in [true, false] {
                    let got = model.transition_sigma_points_with(&sigmas, duty, batched);
                    let entries = |m: &SigmaPoints<STATE_DIM, STATE_DIM>| {
                        let c: [f64; STATE_DIM] = m.center.into();
                        let p: [[f64; STATE_DIM]; STATE_DIM] = m.plus.into();
                        let n: [[f64; STATE_DIM]; STATE_DIM] = m.minus.into();
                        c.into_iter().chain(p.into_iter().chain(n).flatten())
                    };
                    let first_difference = entries(&got)
                        .zip(entries(&single))
                        .position(|(a, b)| a.to_bits() != b.to_bits());
                    assert_eq!(
                        first_difference, None,
                        "{x:?} duty {duty} batched {batched}"
                    );
                }
            }
        }
    }
}
