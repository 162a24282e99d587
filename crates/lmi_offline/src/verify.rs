//! A-posteriori checks of a synthesis: the assembled vertex LMIs recomputed from the solution,
//! and the closed loop on a dense grid of the real operating region (theta3 computed from
//! theta1 and theta2, not the box), with and without the slope of the friction curve.

use nalgebra::{Matrix3, RowVector3};
use serde::Serialize;

use crate::SynthesisError;
use crate::descriptor::{INPUT_SCALE, gain, physical_model, physical_scale};
use crate::model::{DesignConfig, DesignModel, VERTICES};
use crate::solve::{Synthesis, mid_half, normalized, vertex_lmis};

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
    let y = synthesis.decision.y1(rho1, rho3) * tp * INPUT_SCALE;
    (x, y)
}

fn max_sym_eig(m: &nalgebra::DMatrix<f64>) -> f64 {
    m.clone()
        .symmetric_eigenvalues()
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Speeds and friction values of the verification grid: 100 x 1000 = 1e5 points.
pub const GRID_SPEEDS: usize = 100;
/// Friction values per speed.
pub const GRID_MUS: usize = 1000;

/// Run every check. Fails only on an invalid config or a grid point outside the friction
/// model.
pub fn verify(
    config: &DesignConfig,
    synthesis: &Synthesis,
) -> Result<Verification, SynthesisError> {
    let model = config.model()?;
    let mut margin = f64::NEG_INFINITY;
    for p in 0..VERTICES {
        let v = model.bounds.vertex(p);
        let [f31, f30, f32m] = vertex_lmis(&model, config, &synthesis.decision, &v, 0.0);
        for f in [f31, f30, f32m] {
            margin = margin.max(max_sym_eig(&(-f)));
        }
    }
    let rig = &config.rig;
    let c = model.constants;
    let (_, half1) = mid_half(model.bounds.theta1);
    let tp = physical_scale();
    let mut worst_decrease = f64::NEG_INFINITY;
    let mut worst_pole = f64::NEG_INFINITY;
    let mut worst_damping = f64::INFINITY;
    let mut max_gain = [0.0f64; 3];
    let mut points = 0;
    let [w_lo, w_hi] = model.bounds.theta1;
    let [mu_lo, mu_hi] = config.polytope.mu;
    for i in 0..GRID_SPEEDS {
        let omega2 = w_lo + (w_hi - w_lo) * i as f64 / (GRID_SPEEDS - 1) as f64;
        for j in 0..GRID_MUS {
            let mu = mu_lo + (mu_hi - mu_lo) * j as f64 / (GRID_MUS - 1) as f64;
            let s = rig
                .s_of_mu(mu)
                .ok_or(SynthesisError::FrictionFactorUndefined { mu })?;
            let theta3 = omega2 * (c.c3 * s + c.c4);
            let (x11, y1) = physical_decision(synthesis, &model, omega2, theta3);
            // one factorization for the gain (K = Y1 X11^-1, as `descriptor::gain`) and the
            // congruence below
            let Some(chol) = x11.cholesky() else {
                worst_decrease = f64::INFINITY;
                continue;
            };
            let k = chol.solve(&y1.transpose()).transpose();
            for (g, m) in k.iter().zip(max_gain.iter_mut()) {
                *m = m.max(g.abs());
            }
            let (a, b) = physical_model(&model, omega2, s, 0.0);
            let acl = a + b * k;
            let Some(p) = x11.try_inverse() else {
                worst_decrease = f64::INFINITY;
                continue;
            };
            let cl = chol.l();
            for rate in model.bounds.theta4 {
                let x11_dot = tp * synthesis.decision.xd * tp * (rate / half1);
                let p_dot = -p * x11_dot * p;
                let l = acl.transpose() * p + p * acl + p_dot;
                let sym = cl.transpose() * l * cl;
                let e = sym
                    .symmetric_eigenvalues()
                    .iter()
                    .cloned()
                    .fold(f64::NEG_INFINITY, f64::max);
                worst_decrease = worst_decrease.max(e);
            }
            for ev in acl.complex_eigenvalues().iter() {
                worst_pole = worst_pole.max(ev.re);
                let modulus = ev.norm();
                if modulus > 0.0 {
                    worst_damping = worst_damping.min(-ev.re / modulus);
                }
            }
            points += 1;
        }
    }
    let (full_worst_pole, full_worst_at, full_points) =
        full_linearization(config, synthesis, &model);
    Ok(Verification {
        min_vertex_margin: margin,
        grid_points: points,
        grid_worst_decrease: worst_decrease,
        grid_worst_pole: worst_pole,
        grid_worst_damping_with_lag: worst_damping,
        grid_max_gain: max_gain,
        full_worst_pole,
        full_worst_at,
        full_grid_points: full_points,
    })
}

/// ERRATA 11: the design model holds S(mu) fixed. With the slope of the friction curve,
/// `d lambda'/d lambda` gains `-(tau* C4 / (S omega2)) (dS/dmu) (dmu/dlambda)` (from
/// `f + tau* g = 0` and `f`, `g - C4` linear in S). Grid: 50 speeds x 400 road alphas in
/// [0.11, 1.0] with mu(lambda*) inside the box, LuGre rig set, distributed steady state.
fn full_linearization(
    config: &DesignConfig,
    synthesis: &Synthesis,
    model: &DesignModel,
) -> (f64, [f64; 4], usize) {
    let rig = &config.rig;
    let lugre = lugre::LugreParams::RIG;
    let slip = config.polytope.target_slip;
    let c = model.constants;
    let mut worst = f64::NEG_INFINITY;
    let mut at = [0.0; 4];
    let mut points = 0;
    let [w_lo, w_hi] = model.bounds.theta1;
    for i in 0..50 {
        let omega2 = w_lo + (w_hi - w_lo) * i as f64 / 49.0;
        let v = omega2 * rig.lower_radius_m;
        for j in 0..400 {
            let alpha = 0.11 + (1.0 - 0.11) * j as f64 / 399.0;
            let mu = lugre::steady_state_mu(&lugre, alpha, slip, v);
            if !(config.polytope.mu[0]..=config.polytope.mu[1]).contains(&mu) {
                continue;
            }
            let h = 1e-5;
            let dmu = (lugre::steady_state_mu(&lugre, alpha, slip + h, v)
                - lugre::steady_state_mu(&lugre, alpha, slip - h, v))
                / (2.0 * h);
            let Some(s) = rig.s_of_mu(mu) else { continue };
            let tau = rig.equilibrium_torque_nm(s, slip);
            let extra = -(tau * c.c4 / (s * omega2)) * rig.ds_dmu(mu) * dmu;
            let theta3 = omega2 * (c.c3 * s + c.c4);
            let (x11, y1) = physical_decision(synthesis, model, omega2, theta3);
            let Some(k) = gain(&x11, &y1) else { continue };
            let (a, b) = physical_model(model, omega2, s, extra);
            let acl = a + b * k;
            for ev in acl.complex_eigenvalues().iter() {
                if ev.re > worst {
                    worst = ev.re;
                    at = [v * 3.6, alpha, mu, dmu];
                }
            }
            points += 1;
        }
    }
    (worst, at, points)
}
