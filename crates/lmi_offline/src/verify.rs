//! A-posteriori checks of a synthesis: the assembled vertex LMIs recomputed from the solution,
//! and the closed loop on a dense grid of the real operating region (theta3 computed from
//! theta1 and theta2, not the box), with and without the slope of the friction curve.

use nalgebra::{Matrix3, RowVector3};
use serde::Serialize;

use crate::SynthesisError;
use crate::descriptor::{INPUT_SCALE, gain, physical_model, physical_scale};
use crate::model::{DesignConfig, DesignModel, VERTICES};
use crate::solve::{Synthesis, VertexFrame, mid_half, normalized};

/// Results of [`verify`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verification {
    /// Worst over the [`VERTICES`] vertices of the largest eigenvalue of each assembled LMI written as
    /// `L <= 0` (31; -(30); -(32)), recomputed from the solution. Must be `<= -eps`.
    pub min_vertex_margin: f64,
    /// Number of grid points of the real operating region.
    pub grid_points: usize,
    /// Worst Lyapunov decrease rate `max V'/V` (1/s) of the frozen closed loop with the
    /// interpolated gain, over the grid and both ends of the omega2 rate bound.
    pub grid_worst_decrease: f64,
    /// Worst real part of the frozen closed-loop poles (1/s).
    pub grid_worst_pole: f64,
    /// Worst damping ratio of the frozen closed-loop poles, brake lag included.
    pub grid_worst_damping_with_lag: f64,
    /// Largest gain magnitude on the grid (N m per unit of each state, max norm).
    pub grid_max_gain: [f64; 3],
    /// Full linearization (ERRATA 11: with d mu / d lambda of the LuGre steady state), on a
    /// grid of speed and road alpha where mu(lambda*) is inside the box: worst pole real part.
    pub full_worst_pole: f64,
    /// Where `full_worst_pole` occurs: `[speed_kmh, road_alpha, mu, d mu / d lambda]`.
    pub full_worst_at: [f64; 4],
    /// Points of the full-linearization grid.
    pub full_grid_points: usize,
}

/// Physical decision matrices at a parameter point: `X11` (3x3) and `Y1` (1x3).
pub fn physical_decision(
    synthesis: &Synthesis,
    model: &DesignModel,
    theta1: f64,
    theta3: f64,
) -> (Matrix3<f64>, RowVector3<f64>) {
    let b = &model.bounds;
    let (rho1, rho3) = (normalized(theta1, b.theta1), normalized(theta3, b.theta3));
    let tp = physical_scale();
    let x = tp * synthesis.decision.x11(rho1) * tp;
    // the congruence rounds `tp_i X_ij tp_j` and `tp_j X_ji tp_i` in another order: made
    // exactly symmetric again (abs_rt interpolates it and relies on that)
    let x = (x + x.transpose()) * 0.5;
    let y = synthesis.decision.y1(rho1, rho3) * tp * INPUT_SCALE;
    (x, y)
}

/// Largest of some (eigen)values; `-inf` for none.
fn largest<'a>(values: impl IntoIterator<Item = &'a f64>) -> f64 {
    values
        .into_iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Point `i` of `n` evenly spaced points from `range[0]` to `range[1]`.
fn grid_point(range: [f64; 2], i: usize, n: usize) -> f64 {
    let [lo, hi] = range;
    lo + (hi - lo) * i as f64 / (n - 1) as f64
}

/// Speeds and friction values of the verification grid: 100 x 1000 = 1e5 points.
pub const GRID_SPEEDS: usize = 100;
/// Friction values per speed.
pub const GRID_MUS: usize = 1000;

/// Speeds of the full-linearization grid.
const FULL_GRID_SPEEDS: usize = 50;
/// Road alphas (LuGre road parameter) per speed of the full-linearization grid.
const FULL_GRID_ALPHAS: usize = 400;
/// Road alphas of the full-linearization grid: dry (0.11) to frozen (1.0), as `lugre::RoadPreset`.
const FULL_GRID_ALPHA_RANGE: [f64; 2] = [0.11, 1.0];
/// Step of the central difference for d mu / d lambda.
const SLIP_STEP: f64 = 1e-5;

/// Run every check. Fails only on an invalid config or a grid point outside the friction
/// model.
pub fn verify(
    config: &DesignConfig,
    synthesis: &Synthesis,
) -> Result<Verification, SynthesisError> {
    let model = config.model()?;
    let min_vertex_margin = worst_vertex_margin(config, synthesis, &model);
    let grid = frozen_loop_grid(config, synthesis, &model)?;
    let full = full_linearization(config, synthesis, &model);
    Ok(Verification {
        min_vertex_margin,
        grid_points: grid.points,
        grid_worst_decrease: grid.worst_decrease,
        grid_worst_pole: grid.worst_pole,
        grid_worst_damping_with_lag: grid.worst_damping,
        grid_max_gain: grid.max_gain,
        full_worst_pole: full.worst_pole,
        full_worst_at: full.worst_at,
        full_grid_points: full.points,
    })
}

/// Largest eigenvalue over the vertices of each LMI written as `L <= 0`, without margin.
fn worst_vertex_margin(config: &DesignConfig, synthesis: &Synthesis, model: &DesignModel) -> f64 {
    let mut margin = f64::NEG_INFINITY;
    for p in 0..VERTICES {
        let frame = VertexFrame::new(model, &model.bounds.vertex(p));
        let [f31, f30, f32m] = frame.lmis(&config.weights, &synthesis.decision, 0.0);
        for f in [f31, f30, f32m] {
            margin = margin.max(largest(&(-f).symmetric_eigenvalues()));
        }
    }
    margin
}

/// Worst figures of the frozen closed loop over the verification grid.
#[derive(Debug)]
struct FrozenLoopStats {
    /// Points where the closed loop was evaluated.
    points: usize,
    /// Largest `V'/V` (1/s); `+inf` if `X11` was not invertible somewhere.
    worst_decrease: f64,
    /// Largest real part of the poles (1/s).
    worst_pole: f64,
    /// Smallest damping ratio of the poles.
    worst_damping: f64,
    /// Largest magnitude of each gain entry.
    max_gain: [f64; 3],
}

/// The frozen closed loop with the interpolated gain on [`GRID_SPEEDS`] x [`GRID_MUS`]
/// points, theta3 computed from omega2 and S(mu).
fn frozen_loop_grid(
    config: &DesignConfig,
    synthesis: &Synthesis,
    model: &DesignModel,
) -> Result<FrozenLoopStats, SynthesisError> {
    // dX11/dt at the two ends of the omega2 rate, in physical coordinates: the same at
    // every grid point (X11 is affine in omega2)
    let (_, half1) = mid_half(model.bounds.theta1);
    let tp = physical_scale();
    let x11_dots = model
        .bounds
        .theta4
        .map(|rate| tp * synthesis.decision.xd * tp * (rate / half1));
    let mut stats = FrozenLoopStats {
        points: 0,
        worst_decrease: f64::NEG_INFINITY,
        worst_pole: f64::NEG_INFINITY,
        worst_damping: f64::INFINITY,
        max_gain: [0.0; 3],
    };
    for i in 0..GRID_SPEEDS {
        let omega2 = grid_point(model.bounds.theta1, i, GRID_SPEEDS);
        for j in 0..GRID_MUS {
            let mu = grid_point(config.polytope.mu, j, GRID_MUS);
            let s = config
                .rig
                .s_of_mu(mu)
                .ok_or(SynthesisError::FrictionFactorUndefined { mu })?;
            stats.check_point(synthesis, model, &x11_dots, omega2, s);
        }
    }
    Ok(stats)
}

impl FrozenLoopStats {
    /// One grid point (omega2, S): gain, Lyapunov decrease for each of `x11_dots`, poles.
    fn check_point(
        &mut self,
        synthesis: &Synthesis,
        model: &DesignModel,
        x11_dots: &[Matrix3<f64>],
        omega2: f64,
        s: f64,
    ) {
        let c = model.constants;
        let theta3 = omega2 * c.input_gain(s);
        let (x11, y1) = physical_decision(synthesis, model, omega2, theta3);
        // one factorization for the gain (K = Y1 X11^-1, as `descriptor::gain`) and the
        // congruence of the decrease
        let Some(chol) = x11.cholesky() else {
            self.worst_decrease = f64::INFINITY;
            return;
        };
        let k = chol.solve(&y1.transpose()).transpose();
        for (g, m) in k.iter().zip(self.max_gain.iter_mut()) {
            *m = m.max(g.abs());
        }
        let (a, b) = physical_model(model, omega2, s, 0.0);
        let acl = a + b * k;
        let Some(p) = x11.try_inverse() else {
            self.worst_decrease = f64::INFINITY;
            return;
        };
        let cl = chol.l();
        for x11_dot in x11_dots {
            let decrease = lyapunov_decrease_rate(&acl, &p, x11_dot, &cl);
            self.worst_decrease = self.worst_decrease.max(decrease);
        }
        for ev in acl.complex_eigenvalues().iter() {
            self.worst_pole = self.worst_pole.max(ev.re);
            let modulus = ev.norm();
            if modulus > 0.0 {
                self.worst_damping = self.worst_damping.min(-ev.re / modulus);
            }
        }
        self.points += 1;
    }
}

/// `max V'/V` of `V = x' P x`, `P = X11^-1`, for `x' = acl x` while `X11` moves at
/// `x11_dot`: the largest eigenvalue of `L' (acl' P + P acl + P') L` with `X11 = L L'`
/// (congruence with `L` turns the generalized eigenproblem against `P` into a symmetric one).
fn lyapunov_decrease_rate(
    acl: &Matrix3<f64>,
    p: &Matrix3<f64>,
    x11_dot: &Matrix3<f64>,
    cl: &Matrix3<f64>,
) -> f64 {
    let p_dot = -p * x11_dot * p;
    let l = acl.transpose() * p + p * acl + p_dot;
    let sym = cl.transpose() * l * cl;
    largest(&sym.symmetric_eigenvalues())
}

/// Worst pole of the full linearization and where it occurs.
#[derive(Debug)]
struct FullLinearization {
    /// Largest real part of the closed-loop poles (1/s).
    worst_pole: f64,
    /// `[speed_kmh, road_alpha, mu, d mu / d lambda]` of `worst_pole`.
    worst_at: [f64; 4],
    /// Points evaluated.
    points: usize,
}

/// ERRATA 11: the design model holds S(mu) fixed. With the slope of the friction curve,
/// `d lambda'/d lambda` gains `-(tau* C4 / (S omega2)) (dS/dmu) (dmu/dlambda)` (from
/// `f + tau* g = 0` and `f`, `g - C4` linear in S). Grid: [`FULL_GRID_SPEEDS`] speeds x
/// [`FULL_GRID_ALPHAS`] road alphas in [`FULL_GRID_ALPHA_RANGE`] with mu(lambda*) inside the
/// box, LuGre rig set, distributed steady state.
fn full_linearization(
    config: &DesignConfig,
    synthesis: &Synthesis,
    model: &DesignModel,
) -> FullLinearization {
    let rig = &config.rig;
    let lugre = lugre::LugreParams::RIG;
    let slip = config.polytope.target_slip;
    let c = model.constants;
    let mut full = FullLinearization {
        worst_pole: f64::NEG_INFINITY,
        worst_at: [0.0; 4],
        points: 0,
    };
    for i in 0..FULL_GRID_SPEEDS {
        let omega2 = grid_point(model.bounds.theta1, i, FULL_GRID_SPEEDS);
        let v = omega2 * rig.lower_radius_m;
        for j in 0..FULL_GRID_ALPHAS {
            let alpha = grid_point(FULL_GRID_ALPHA_RANGE, j, FULL_GRID_ALPHAS);
            let mu = lugre::steady_state_mu(&lugre, alpha, slip, v);
            if !(config.polytope.mu[0]..=config.polytope.mu[1]).contains(&mu) {
                continue;
            }
            let h = SLIP_STEP;
            let dmu = (lugre::steady_state_mu(&lugre, alpha, slip + h, v)
                - lugre::steady_state_mu(&lugre, alpha, slip - h, v))
                / (2.0 * h);
            let Some(s) = rig.s_of_mu(mu) else { continue };
            let tau = rig.equilibrium_torque_nm(s, slip);
            let extra = -(tau * c.c4 / (s * omega2)) * rig.ds_dmu(mu) * dmu;
            let theta3 = omega2 * c.input_gain(s);
            let (x11, y1) = physical_decision(synthesis, model, omega2, theta3);
            let Some(k) = gain(&x11, &y1) else { continue };
            let (a, b) = physical_model(model, omega2, s, extra);
            let acl = a + b * k;
            for ev in acl.complex_eigenvalues().iter() {
                if ev.re > full.worst_pole {
                    full.worst_pole = ev.re;
                    full.worst_at = [v * 3.6, alpha, mu, dmu];
                }
            }
            full.points += 1;
        }
    }
    full
}
