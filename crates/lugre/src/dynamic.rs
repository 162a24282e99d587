//! Dynamic LuGre models: the point-contact model of Eq. (1)-(2) and Canudas-de-Wit's average
//! lumped model (ERRATA 3), with an exact exponential bristle update.

use crate::lanes::BristleInputLanes;
use crate::patch::decay_terms;
use crate::{LugreParams, patch_kappa_factor, patch_number, steady_state_mu, stribeck_g};

/// Which bristle dynamics to use.
///
/// Both share `dz/dt = v_rel - a z` with a relaxation rate `a >= 0` (1/s) and
/// `mu = sigma0 z + sigma1 dz/dt + sigma2 v_rel` (Eq. 2):
///
/// * [`DynamicModel::PointContact`], Eq. (1) and (23): `a = alpha sigma0 |v_rel| / g(v_rel)`.
///   Its steady state is `g / alpha + sigma2 v_rel` at every slip: it has no rising branch and
///   does **not** settle to Eq. (4) (ERRATA 3).
/// * [`DynamicModel::AverageLumped`]: Canudas-de-Wit's average lumped model,
///   `a = alpha sigma0 |v_rel| / g(v_rel) + kappa |r1 omega1|`. No constant `kappa` matches the
///   distributed steady state (ERRATA 3), so absrig uses the slip- and speed-dependent
///   `kappa = patch_kappa_factor(w) / L` (see [`kappa_per_m`]) for which the lumped steady
///   state equals [`steady_state_mu`] exactly. This is the plant's model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum DynamicModel {
    /// Eq. (1)/(23): point contact, no `kappa` term.
    PointContact,
    /// Average lumped model with the steady-state-matching `kappa` (default).
    #[default]
    AverageLumped,
}

/// `kappa` (1/m) of the average lumped model that makes its steady state equal to the
/// distributed one (ERRATA 1, 3): `kappa = (1 - exp(-w)) / (L patch_fill(w))`, from `2 / L`
/// at free rolling to `1 / L` at lock.
pub fn kappa_per_m(
    params: &LugreParams,
    road_alpha: f64,
    v_rel_m_s: f64,
    rim_speed_m_s: f64,
) -> f64 {
    let w = patch_number(params, road_alpha, v_rel_m_s, rim_speed_m_s);
    patch_kappa_factor(w) / params.patch_length_m
}

/// Eq. (2) divided by `F_n`: `mu = sigma0 z + sigma1 dz/dt + sigma2 v_rel` (dimensionless).
pub fn friction_mu(params: &LugreParams, z_m: f64, z_dot_m_s: f64, v_rel_m_s: f64) -> f64 {
    params.sigma0_per_m * z_m
        + params.sigma1_s_per_m * z_dot_m_s
        + params.sigma2_s_per_m * v_rel_m_s
}

/// Result of advancing the bristle state over an interval with frozen speeds.
///
/// ## Transient bound (the `sigma1` choice)
///
/// With constant `v_rel`, rim speed and alpha the bristle ODE is linear, so after any step of
/// slip (from `z0` at `t = 0`):
///
/// `mu(t) = mu_ss + (z0 - z_ss) (sigma0 - sigma1 a) exp(-a t)`, `z_ss = v_rel / a`,
///
/// hence `|mu(t) - mu_ss| <= |z_ss - z0| |sigma1 a - sigma0| exp(-a t)`: the transient is a
/// single exponential, never oscillates, and its excess over the steady curve is at most
/// `|z_ss - z0| |sigma1 a - sigma0|`, reached at `t = 0+`. From rest (`z0 = 0`) that is
/// `v_rel (sigma1 - sigma0 / a) < sigma1 v_rel`. With the rig set (`sigma1 = 0.593 s/m`)
/// the bound is 8.2x smaller than with the published `sigma1 = 4.95 s/m`; the crate tests
/// check the formula against fine integration and give the ramp figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BristleStep {
    /// Bristle deflection at the end of the interval (m).
    pub z_end_m: f64,
    /// Mean friction coefficient over the interval (its time integral divided by `dt`).
    pub mu_mean: f64,
    /// Relaxation rate `a` used (1/s).
    pub rate_per_s: f64,
}

impl DynamicModel {
    /// Relaxation rate `a` (1/s) of `dz/dt = v_rel - a z`. Always finite and `>= 0` for finite
    /// inputs with `rim_speed_m_s` finite.
    pub fn relaxation_rate(
        self,
        params: &LugreParams,
        road_alpha: f64,
        v_rel_m_s: f64,
        rim_speed_m_s: f64,
    ) -> f64 {
        let v_abs = libm::fabs(v_rel_m_s);
        if v_abs == 0.0 {
            // w = 0: kappa = 2 / L
            return match self {
                Self::PointContact => 0.0,
                Self::AverageLumped => 2.0 * libm::fabs(rim_speed_m_s) / params.patch_length_m,
            };
        }
        let sliding = road_alpha * params.sigma0_per_m * v_abs / stribeck_g(params, v_rel_m_s);
        match self {
            Self::PointContact => sliding,
            Self::AverageLumped => {
                let rim = libm::fabs(rim_speed_m_s);
                if rim == 0.0 {
                    sliding
                } else {
                    // w = alpha sigma0 L |v_rel| / (g |rim|) = sliding L / rim; one g evaluation.
                    // L / rim and rim / L do not depend on g: computed in parallel with it.
                    let w = sliding * (params.patch_length_m / rim);
                    sliding + patch_kappa_factor(w) * (rim / params.patch_length_m)
                }
            }
        }
    }

    /// `dz/dt` (m/s): Eq. (1) for the point-contact model, with `- kappa |r1 omega1| z` added
    /// for the lumped one.
    pub fn z_dot(
        self,
        params: &LugreParams,
        road_alpha: f64,
        z_m: f64,
        v_rel_m_s: f64,
        rim_speed_m_s: f64,
    ) -> f64 {
        v_rel_m_s - self.relaxation_rate(params, road_alpha, v_rel_m_s, rim_speed_m_s) * z_m
    }

    /// Instantaneous friction coefficient for the bristle state `z_m` (Eq. 2).
    pub fn mu(
        self,
        params: &LugreParams,
        road_alpha: f64,
        z_m: f64,
        v_rel_m_s: f64,
        rim_speed_m_s: f64,
    ) -> f64 {
        let z_dot = self.z_dot(params, road_alpha, z_m, v_rel_m_s, rim_speed_m_s);
        friction_mu(params, z_m, z_dot, v_rel_m_s)
    }

    /// The model's own steady-state mu at a slip and road speed: the distributed form for
    /// the lumped model, `g / alpha + sigma2 v_rel` (signed) for the point-contact model.
    pub fn steady_state_mu(
        self,
        params: &LugreParams,
        road_alpha: f64,
        slip: f64,
        road_speed_m_s: f64,
    ) -> f64 {
        match self {
            Self::AverageLumped => steady_state_mu(params, road_alpha, slip, road_speed_m_s),
            Self::PointContact => {
                let v_rel = slip * road_speed_m_s;
                if v_rel == 0.0 {
                    0.0
                } else {
                    libm::copysign(stribeck_g(params, v_rel) / road_alpha, v_rel)
                        + params.sigma2_s_per_m * v_rel
                }
            }
        }
    }

    /// Advance the bristle state exactly over `dt_s` with `v_rel`, the rim speed and alpha
    /// frozen: `z(dt) = z0 exp(-a dt) + v_rel dt (1 - exp(-a dt)) / (a dt)`.
    ///
    /// Exact for any `a dt`, so it is stable however stiff the bristle is (ERRATA 9: forward
    /// Euler is not, once `a dt > 2`). Also returns the exact mean of `mu` over the interval,
    /// which is what a wheel integrator needs for the friction impulse.
    pub fn advance(
        self,
        params: &LugreParams,
        road_alpha: f64,
        z0_m: f64,
        v_rel_m_s: f64,
        rim_speed_m_s: f64,
        dt_s: f64,
    ) -> BristleStep {
        let a = self.relaxation_rate(params, road_alpha, v_rel_m_s, rim_speed_m_s);
        bristle_step_at_rate(params, a, z0_m, v_rel_m_s, dt_s)
    }

    /// [`DynamicModel::advance`] of every element of `inputs` into `out` (the shorter of the
    /// two sets the count), bit-identical to calling it on each (a NaN result is a NaN in
    /// both): eight points at a time through [`DynamicModel::advance_lanes`], which runs the
    /// average lumped model with `beta = 0.5` in lanes (the dependent chains of `sqrt`, `exp`
    /// and divisions of different points interleaved) and anything else point by point.
    pub fn advance_all(
        self,
        params: &LugreParams,
        inputs: &[BristleInputs],
        dt_s: f64,
        out: &mut [BristleStep],
    ) {
        for (group, steps) in inputs.chunks(8).zip(out.chunks_mut(8)) {
            let lanes = self.advance_lanes::<4>(params, &BristleInputLanes::gather(group), dt_s);
            for (i, step) in steps.iter_mut().enumerate() {
                *step = lanes.step(i);
            }
        }
    }
}

/// The inputs of one [`DynamicModel::advance`] (the parameter set and the interval aside).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BristleInputs {
    /// Road parameter alpha.
    pub road_alpha: f64,
    /// Bristle deflection at the start of the interval (m).
    pub z0_m: f64,
    /// Relative (slip) speed `r2 omega2 - r1 omega1` (m/s), frozen over the interval.
    pub v_rel_m_s: f64,
    /// Rim speed `r1 omega1` (m/s), frozen over the interval.
    pub rim_speed_m_s: f64,
}

/// The exact bristle step of [`DynamicModel::advance`] at the relaxation rate `a` (1/s).
#[inline(always)]
fn bristle_step_at_rate(
    params: &LugreParams,
    a: f64,
    z0_m: f64,
    v_rel_m_s: f64,
    dt_s: f64,
) -> BristleStep {
    let x = a * dt_s;
    // q = (1 - e^-x) / x, fill_over_x = (1 - q) / x
    let (q, fill_over_x, decay) = decay_terms(x);
    let z_end = z0_m * decay + v_rel_m_s * dt_s * q;
    // (1/dt) * integral of z: z0 q + v_rel dt (1 - q) / x
    let z_mean = z0_m * q + v_rel_m_s * dt_s * fill_over_x;
    let z_dot_mean = if dt_s > 0.0 {
        // 1 / dt does not wait for the bristle step
        (z_end - z0_m) * (1.0 / dt_s)
    } else {
        v_rel_m_s - a * z0_m
    };
    BristleStep {
        z_end_m: z_end,
        mu_mean: friction_mu(params, z_mean, z_dot_mean, v_rel_m_s),
        rate_per_s: a,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_step_matches_fine_euler() {
        let p = LugreParams::RIG;
        for model in [DynamicModel::PointContact, DynamicModel::AverageLumped] {
            for (alpha, v_rel, rim) in [(0.5, 2.0, 11.0), (1.0, 13.0, 0.0), (0.11, 0.01, 13.0)] {
                let z0 = 1e-4;
                let dt = 1e-3;
                let step = model.advance(&p, alpha, z0, v_rel, rim, dt);
                let n = 200_000;
                let h = dt / n as f64;
                let mut z = z0;
                let mut mu_int = 0.0;
                for _ in 0..n {
                    // midpoint on a linear ODE with constant coefficients
                    let k1 = model.z_dot(&p, alpha, z, v_rel, rim);
                    let zm = z + 0.5 * h * k1;
                    let k2 = model.z_dot(&p, alpha, zm, v_rel, rim);
                    mu_int += friction_mu(&p, zm, k2, v_rel) * h;
                    z += h * k2;
                }
                assert!(
                    (step.z_end_m - z).abs() < 1e-9 * (1.0 + z.abs()),
                    "{model:?} {alpha}"
                );
                assert!(
                    (step.mu_mean - mu_int / dt).abs() < 1e-6,
                    "{model:?} {alpha}"
                );
            }
        }
    }

    #[test]
    fn advance_all_is_advance_on_each_point_bit_for_bit() {
        let p = LugreParams::RIG;
        // zero slip, zero rim speed, negative slip, and groups that do not fill a lane computation
        let mut inputs = [BristleInputs::default(); 11];
        for (i, x) in inputs.iter_mut().enumerate() {
            let f = i as f64;
            *x = BristleInputs {
                road_alpha: 0.11 + 0.09 * f,
                z0_m: 1e-4 * (f - 3.0),
                v_rel_m_s: match i {
                    0 => 0.0,
                    5 => -0.7,
                    _ => 0.05 * f * f,
                },
                rim_speed_m_s: if i == 7 { 0.0 } else { 13.0 - f },
            };
        }
        for model in [DynamicModel::PointContact, DynamicModel::AverageLumped] {
            for n in [0, 1, 8, 9, inputs.len()] {
                let mut out = [BristleStep {
                    z_end_m: f64::NAN,
                    mu_mean: f64::NAN,
                    rate_per_s: f64::NAN,
                }; 11];
                model.advance_all(&p, &inputs[..n], 1e-3, &mut out[..n]);
                for (x, got) in inputs[..n].iter().zip(&out[..n]) {
                    let one =
                        model.advance(&p, x.road_alpha, x.z0_m, x.v_rel_m_s, x.rim_speed_m_s, 1e-3);
                    assert_eq!(
                        got.z_end_m.to_bits(),
                        one.z_end_m.to_bits(),
                        "{model:?} {x:?}"
                    );
                    assert_eq!(
                        got.mu_mean.to_bits(),
                        one.mu_mean.to_bits(),
                        "{model:?} {x:?}"
                    );
                    assert_eq!(
                        got.rate_per_s.to_bits(),
                        one.rate_per_s.to_bits(),
                        "{model:?} {x:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn zero_interval_and_zero_rate() {
        let p = LugreParams::RIG;
        let s = DynamicModel::AverageLumped.advance(&p, 0.5, 1e-3, 0.0, 0.0, 1e-3);
        assert_eq!(s.z_end_m, 1e-3);
        assert_eq!(s.rate_per_s, 0.0);
        let s = DynamicModel::AverageLumped.advance(&p, 0.5, 1e-3, 1.0, 10.0, 0.0);
        assert_eq!(s.z_end_m, 1e-3);
        assert!(s.mu_mean.is_finite());
    }

    #[test]
    fn kappa_spans_one_to_two_over_l() {
        let p = LugreParams::RIG;
        let l = p.patch_length_m;
        assert!((kappa_per_m(&p, 0.5, 0.0, 13.0) * l - 2.0).abs() < 1e-12);
        assert!((kappa_per_m(&p, 0.5, 13.0, 0.0) * l - 1.0).abs() < 1e-12);
    }
}
