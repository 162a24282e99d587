//! The sigma points' transition on an out-of-order core
//! ([`ProcessModel::transition_sigma_points`]): the points that need their own step, the
//! centre first, held as a structure of arrays ([`PointBatch`]), so that each of the two
//! passes works on all of them at once in [`lugre::Lanes`] of [`WIDTH`] lanes (six two-lane
//! vectors in lockstep): their bristle steps ([`lugre::DynamicModel::advance_lanes`]) and
//! their wheels ([`rig_model::RigModel::turning_accels_lanes`]). Twelve lanes because a pass
//! has 11 points (the centre, 8 columns with their own friction inputs, the 2 torque
//! columns) and the bristle step is a chain of dependent `sqrt`, `exp` and divisions (about
//! 260 cycles): the chains of all points overlap only if they are interleaved in one
//! computation (computations of four points one after the other took 104 ns each on the
//! host; README "The real-time step").
//!
//! Every lane runs the operations of `step_exact` on its point, in its order; a lane whose
//! scalar code branches elsewhere (the upper wheel stopped, or stopping within the step)
//! takes the scalar wheel step (`ProcessModel::wheels`), so each point gets the bits of
//! [`ProcessModel::transition`] (the unit test
//! `batched_point_by_point_and_single_point_steps_give_the_same_bits`, and the replay tests).
//! The points that share the centre's first bristle step (the torque columns) compute it
//! again in their lanes: the same inputs give the same bits, and the lanes are there anyway.

use lugre::{BristleInputLanes, Lanes};
use ukf::SigmaPoints;

use super::model::{IDX_TORQUE, ProcessModel, STATE_DIM, StateVector, Step, needs_own_step};

/// Two-lane vectors per pass computation.
const VECTORS: usize = 6;
/// Points per pass computation.
const WIDTH: usize = 2 * VECTORS;
/// Capacity of a [`PointBatch`]: the `2 N + 1 = 15` points of a predict (11 in practice),
/// padded to whole computations.
const CAP: usize = 2 * WIDTH;

/// The points of one batched transition between the stages of `step_exact`, one array per
/// quantity (lane `j` of every array is point `j`; `len` points, the rest padding).
#[derive(Debug, Clone, Copy)]
struct PointBatch {
    len: usize,
    /// Clamped road parameter.
    alpha: [f64; CAP],
    /// Bristle deflection at the start (m).
    z0: [f64; CAP],
    /// Clamped wheel speeds at the start (rad/s).
    w1_0: [f64; CAP],
    w2_0: [f64; CAP],
    /// Brake capacity at the end of the step and its mean over the step (N m).
    m_end: [f64; CAP],
    cap_mean: [f64; CAP],
    /// Results of the second pass: bristle deflection (m), wheel speeds (rad/s).
    z_end: [f64; CAP],
    w1_new: [f64; CAP],
    w2_new: [f64; CAP],
}

/// The lanes of a pass that do not change between the passes.
struct PassStart {
    alpha: Lanes<VECTORS>,
    z0: Lanes<VECTORS>,
    w1_0: Lanes<VECTORS>,
    w2_0: Lanes<VECTORS>,
    cap_mean: Lanes<VECTORS>,
}

/// The lanes a pass computes: the bristle deflection, the wheel speeds at the end and the
/// mid speeds of the next pass.
struct PassEnd {
    z_end: Lanes<VECTORS>,
    w1_new: Lanes<VECTORS>,
    w2_new: Lanes<VECTORS>,
    w1_mid: Lanes<VECTORS>,
    w2_mid: Lanes<VECTORS>,
}

impl PointBatch {
    /// A batch holding the centre's step `centre` (point 0) and room for the others. Every
    /// slot starts as a copy of the centre, so that the lanes after the last point compute a
    /// real point (whose result is not used) rather than zeros, which would send them to the
    /// scalar fallbacks.
    fn new(centre: &Step) -> Self {
        Self {
            len: 1,
            alpha: [centre.alpha; CAP],
            z0: [centre.z0; CAP],
            w1_0: [centre.w1_0; CAP],
            w2_0: [centre.w2_0; CAP],
            m_end: [centre.m_end; CAP],
            cap_mean: [centre.cap_mean; CAP],
            z_end: [0.0; CAP],
            w1_new: [0.0; CAP],
            w2_new: [0.0; CAP],
        }
    }

    /// Appends a point at the start of its step (after `begin_step`); returns its index.
    /// At most [`CAP`] points (a predict has at most 15; past `CAP` the last slot would be
    /// overwritten).
    fn push(&mut self, s: &Step) -> usize {
        let j = self.len.min(CAP - 1);
        self.alpha[j] = s.alpha;
        self.z0[j] = s.z0;
        self.w1_0[j] = s.w1_0;
        self.w2_0[j] = s.w2_0;
        self.m_end[j] = s.m_end;
        self.cap_mean[j] = s.cap_mean;
        self.len = j + 1;
        j
    }

    /// Lanes `g` of `a` (points `WIDTH g ..`).
    #[inline(always)]
    fn lanes(a: &[f64; CAP], g: usize) -> Lanes<VECTORS> {
        Lanes::from_fn(|i| a.get(g * WIDTH + i).copied().unwrap_or(0.0))
    }

    /// Stores lanes `g` into `a`.
    #[inline(always)]
    fn store(a: &mut [f64; CAP], g: usize, v: Lanes<VECTORS>) {
        if let Some(dst) = a.get_mut(g * WIDTH..) {
            v.write_to(dst);
        }
    }
}

impl ProcessModel {
    /// `transition_sigma_points` with the points' passes in lane vectors (module docs), for
    /// the actuator's target torque `target` (N m).
    pub(super) fn transition_batched(
        &self,
        sigmas: &SigmaPoints<STATE_DIM, STATE_DIM>,
        target: f64,
    ) -> SigmaPoints<STATE_DIM, STATE_DIM> {
        let xc = &sigmas.center;
        let sc = self.begin_step(xc, target);
        let mut batch = PointBatch::new(&sc);
        let torque_c = xc[IDX_TORQUE].to_bits();
        // the points in filterpy order (`plus` columns, then `minus` columns); `slot[k]` is
        // point k's index in the batch, `None` if only its angles differ from the centre
        let columns = || sigmas.plus.data.0.iter().chain(sigmas.minus.data.0.iter());
        let mut slot = [None; 2 * STATE_DIM];
        for (k, col) in columns().enumerate() {
            let mut st = self.begin_step(&StateVector::from(*col), target);
            if needs_own_step(&mut st, &sc, col[IDX_TORQUE].to_bits(), torque_c) {
                slot[k] = Some(batch.push(&st));
            }
        }
        self.both_passes(&mut batch);
        let b = &batch;
        let finish = |x: &StateVector, j: usize| {
            self.finish_with(
                x,
                b.z_end[j],
                (b.w1_0[j], b.w1_new[j]),
                (b.w2_0[j], b.w2_new[j]),
                b.m_end[j],
            )
        };
        let center = finish(xc, 0);
        let one = |k: usize, col: &[f64; STATE_DIM]| -> [f64; STATE_DIM] {
            let x = StateVector::from(*col);
            match slot[k] {
                Some(j) => finish(&x, j).data.0[0],
                None => self.angles_only(&x, &center, b.w1_0[0], b.w2_0[0]).data.0[0],
            }
        };
        // written in place (`array::from_fn` with this closure is not inlined: a call and
        // a copy of the columns)
        let mut out = SigmaPoints {
            center,
            plus: nalgebra::SMatrix::zeros(),
            minus: nalgebra::SMatrix::zeros(),
        };
        let dst = out
            .plus
            .data
            .0
            .iter_mut()
            .chain(out.minus.data.0.iter_mut());
        for (k, (d, col)) in dst.zip(columns()).enumerate() {
            *d = one(k, col);
        }
        out
    }

    /// Both passes of `step_exact` on every point of the batch, [`WIDTH`] at a time, the
    /// first pass's mid speeds handed to the second as locals (not through the batch's
    /// arrays).
    fn both_passes(&self, b: &mut PointBatch) {
        for g in 0..CAP / WIDTH {
            if g * WIDTH >= b.len {
                break;
            }
            let lanes = |a: &[f64; CAP]| PointBatch::lanes(a, g);
            let start = PassStart {
                alpha: lanes(&b.alpha),
                z0: lanes(&b.z0),
                w1_0: lanes(&b.w1_0),
                w2_0: lanes(&b.w2_0),
                cap_mean: lanes(&b.cap_mean),
            };
            // the first pass at the start speeds, the second at the first's mid speeds
            let first = self.pass_lanes(&start, start.w1_0, start.w2_0);
            let second = self.pass_lanes(&start, first.w1_mid, first.w2_mid);
            PointBatch::store(&mut b.z_end, g, second.z_end);
            PointBatch::store(&mut b.w1_new, g, second.w1_new);
            PointBatch::store(&mut b.w2_new, g, second.w2_new);
        }
    }

    /// One pass of `step_exact` (`step_pass`) on [`WIDTH`] points: the bristle step at the
    /// speeds `w1_mid`, `w2_mid`, then the wheels.
    #[inline(always)]
    fn pass_lanes(&self, s: &PassStart, w1_mid: Lanes<VECTORS>, w2_mid: Lanes<VECTORS>) -> PassEnd {
        let p = self.params();
        let r = &p.rig;
        let splat = Lanes::<VECTORS>::splat;
        let inputs = BristleInputLanes {
            road_alpha: s.alpha,
            z0_m: s.z0,
            v_rel_m_s: splat(r.lower_radius_m) * w2_mid - splat(r.upper_radius_m) * w1_mid,
            rim_speed_m_s: splat(r.upper_radius_m) * w1_mid,
        };
        let bristle = p
            .friction_model
            .advance_lanes(&p.lugre, &inputs, p.period_s);
        let (w1_new, w2_new) = self.wheels_lanes(
            bristle.mu_mean,
            (s.w1_0, w1_mid),
            (s.w2_0, w2_mid),
            s.cap_mean,
        );
        PassEnd {
            z_end: bristle.z_end_m,
            w1_new,
            w2_new,
            w1_mid: splat(0.5) * (s.w1_0 + w1_new),
            w2_mid: splat(0.5) * (s.w2_0 + w2_new),
        }
    }

    /// `wheels` of [`WIDTH`] points: `(w1_new, w2_new)` from the mean friction `mu`, the
    /// speeds at the start and at which the loads are evaluated `(w_0, w_mid)`, and the mean
    /// capacity.
    #[inline(always)]
    fn wheels_lanes(
        &self,
        mu: Lanes<VECTORS>,
        (w1_0, w1_mid): (Lanes<VECTORS>, Lanes<VECTORS>),
        (w2_0, w2_mid): (Lanes<VECTORS>, Lanes<VECTORS>),
        cap_mean: Lanes<VECTORS>,
    ) -> (Lanes<VECTORS>, Lanes<VECTORS>) {
        let splat = Lanes::<VECTORS>::splat;
        let dt = splat(self.params().period_s);
        let (upper, lower) = self
            .rig()
            .turning_accels_lanes(mu, w1_mid, w2_mid, cap_mean);
        let w1_new = w1_0 + dt * upper;
        // `nonneg`: 0 below 0, NaN kept
        let w2 = w2_0 + dt * lower;
        let w2_new = w2.simd_lt(splat(0.0)).select(splat(0.0), w2);
        // the upper wheel stopped (it may be held) or stopping within the step
        let elsewhere = (w1_0.simd_eq(splat(0.0)) | w1_new.simd_lt(splat(0.0))).to_bitmask();
        if elsewhere == 0 {
            return (w1_new, w2_new);
        }
        let (mut w1, mut w2) = (w1_new, w2_new);
        for i in (0..WIDTH).filter(|i| elsewhere & (1 << i) != 0) {
            let (a, b) = self.wheels(
                mu.lane(i),
                (w1_0.lane(i), w1_mid.lane(i)),
                (w2_0.lane(i), w2_mid.lane(i)),
                cap_mean.lane(i),
            );
            w1.set_lane(i, a);
            w2.set_lane(i, b);
        }
        (w1, w2)
    }
}
