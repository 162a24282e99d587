//! The bristle step of `2 K` points at a time ([`DynamicModel::advance_lanes`]), in
//! [`fmath::Lanes`] (`K` two-lane vectors in lockstep, so that the dependent chains of
//! `sqrt`, `exp` and divisions of different points interleave and one SSE2 instruction
//! serves two points), **bit-identical to [`DynamicModel::advance`] on each point** (a NaN
//! result is a NaN in both; its sign and payload, which IEEE 754 leaves open, may differ).
//!
//! The lanes take the average lumped model's common path: slipping (`v_rel != 0`), rolling
//! (`r1 omega1 != 0`), patch number and `a dt` at or above the series switch, `beta = 0.5`,
//! `dt > 0`. Each lane runs exactly the operations of the scalar code on that path, in its
//! order (the Stribeck curve, the relaxation rate, the exact step; every packed `+ - * /
//! sqrt` is correctly rounded like its scalar form, [`fmath::Lanes::exp`] is [`fmath::exp()`]
//! on each lane). A point whose scalar code would branch elsewhere (zero slip, a stopped rim,
//! a series, an `exp` argument off its fast path, NaN included) is computed again by [`DynamicModel::advance`], and so is every
//! point of another model or parameter set, so the rule "same bits as `advance`" has no
//! exception beyond NaN.

use fmath::Lanes;

use crate::LugreParams;
use crate::dynamic::{BristleInputs, BristleStep, DynamicModel};
use crate::patch::SERIES_BELOW;

/// The inputs of `2 K` [`DynamicModel::advance`] calls, lane by lane (the fields of
/// [`BristleInputs`]).
#[derive(Debug, Clone, Copy)]
pub struct BristleInputLanes<const K: usize> {
    /// Road parameter alpha.
    pub road_alpha: Lanes<K>,
    /// Bristle deflection at the start of the interval (m).
    pub z0_m: Lanes<K>,
    /// Relative (slip) speed (m/s).
    pub v_rel_m_s: Lanes<K>,
    /// Rim speed `r1 omega1` (m/s).
    pub rim_speed_m_s: Lanes<K>,
}

/// `2 K` [`BristleStep`]s, lane by lane.
#[derive(Debug, Clone, Copy)]
pub struct BristleStepLanes<const K: usize> {
    /// Bristle deflection at the end of the interval (m).
    pub z_end_m: Lanes<K>,
    /// Mean friction coefficient over the interval.
    pub mu_mean: Lanes<K>,
    /// Relaxation rate used (1/s).
    pub rate_per_s: Lanes<K>,
}

impl<const K: usize> BristleInputLanes<K> {
    /// Lanes from up to `2 K` points (missing lanes repeat the first).
    pub(crate) fn gather(inputs: &[BristleInputs]) -> Self {
        let first = inputs.first().copied().unwrap_or_default();
        let lane =
            |f: fn(&BristleInputs) -> f64| Lanes::from_fn(|i| f(inputs.get(i).unwrap_or(&first)));
        Self {
            road_alpha: lane(|x| x.road_alpha),
            z0_m: lane(|x| x.z0_m),
            v_rel_m_s: lane(|x| x.v_rel_m_s),
            rim_speed_m_s: lane(|x| x.rim_speed_m_s),
        }
    }

    /// Lane `i`'s point.
    fn point(&self, i: usize) -> BristleInputs {
        BristleInputs {
            road_alpha: self.road_alpha.lane(i),
            z0_m: self.z0_m.lane(i),
            v_rel_m_s: self.v_rel_m_s.lane(i),
            rim_speed_m_s: self.rim_speed_m_s.lane(i),
        }
    }
}

impl<const K: usize> BristleStepLanes<K> {
    /// Lane `i`'s step.
    pub(crate) fn step(&self, i: usize) -> BristleStep {
        BristleStep {
            z_end_m: self.z_end_m.lane(i),
            mu_mean: self.mu_mean.lane(i),
            rate_per_s: self.rate_per_s.lane(i),
        }
    }
}

impl DynamicModel {
    /// [`DynamicModel::advance`] of `2 K` points, lane by lane, with the same bits (module
    /// docs; the average lumped model with `beta = 0.5` and `dt_s > 0` runs in the lanes,
    /// anything else point by point).
    #[inline(always)]
    pub fn advance_lanes<const K: usize>(
        self,
        params: &LugreParams,
        x: &BristleInputLanes<K>,
        dt_s: f64,
    ) -> BristleStepLanes<K> {
        let lanes_apply =
            self == DynamicModel::AverageLumped && params.stribeck_exponent == 0.5 && dt_s > 0.0;
        if !lanes_apply {
            let none = BristleStepLanes {
                z_end_m: Lanes::splat(0.0),
                mu_mean: Lanes::splat(0.0),
                rate_per_s: Lanes::splat(0.0),
            };
            return self.advance_each(params, x, dt_s, none, u64::MAX);
        }
        let splat = Lanes::<K>::splat;
        let v = x.v_rel_m_s;
        // Eq. (3), `stribeck_g` with beta = 0.5
        let ratio = (v * splat(1.0 / params.stribeck_speed_m_s)).abs();
        let g = splat(params.mu_coulomb)
            + splat(params.mu_static - params.mu_coulomb) * (-ratio.sqrt()).exp();
        // the relaxation rate (`relaxation_rate`, average lumped, slipping and rolling)
        let v_abs = v.abs();
        let rim = x.rim_speed_m_s.abs();
        let sliding = x.road_alpha * splat(params.sigma0_per_m) * v_abs / g;
        let w = sliding * (splat(params.patch_length_m) / rim);
        // `patch_kappa_factor`, closed form
        let em_w = (-w).exp() - splat(1.0);
        let kappa = -em_w / (splat(1.0) + em_w / w);
        let a = sliding + kappa * (rim / splat(params.patch_length_m));
        // the exact step (`bristle_step_at_rate` with `decay_terms`' closed form)
        let ax = a * splat(dt_s);
        let em = (-ax).exp() - splat(1.0);
        let inv = splat(1.0) / ax;
        let q = -em * inv;
        let fill_over_x = (splat(1.0) - q) * inv;
        let decay = splat(1.0) + em;
        let v_dt = v * splat(dt_s);
        let z0 = x.z0_m;
        let z_end = z0 * decay + v_dt * q;
        let z_mean = z0 * q + v_dt * fill_over_x;
        let z_dot_mean = (z_end - z0) * splat(1.0 / dt_s);
        let mu_mean = splat(params.sigma0_per_m) * z_mean
            + splat(params.sigma1_s_per_m) * z_dot_mean
            + splat(params.sigma2_s_per_m) * v;
        let lanes = BristleStepLanes {
            z_end_m: z_end,
            mu_mean,
            rate_per_s: a,
        };
        // the lanes whose scalar code takes another branch
        let series = splat(SERIES_BELOW);
        let elsewhere = (v_abs.simd_eq(splat(0.0))
            | rim.simd_eq(splat(0.0))
            | w.simd_lt(series)
            | ax.simd_lt(series))
        .to_bitmask();
        if elsewhere == 0 {
            lanes
        } else {
            self.advance_each(params, x, dt_s, lanes, elsewhere)
        }
    }

    /// `lanes` with the lanes set in `mask` replaced by [`DynamicModel::advance`] of their
    /// point.
    #[inline(never)]
    fn advance_each<const K: usize>(
        self,
        params: &LugreParams,
        x: &BristleInputLanes<K>,
        dt_s: f64,
        mut out: BristleStepLanes<K>,
        mask: u64,
    ) -> BristleStepLanes<K> {
        for i in 0..Lanes::<K>::WIDTH {
            if mask & (1 << i) != 0 {
                let p = x.point(i);
                let s = self.advance(
                    params,
                    p.road_alpha,
                    p.z0_m,
                    p.v_rel_m_s,
                    p.rim_speed_m_s,
                    dt_s,
                );
                out.z_end_m.set_lane(i, s.z_end_m);
                out.mu_mean.set_lane(i, s.mu_mean);
                out.rate_per_s.set_lane(i, s.rate_per_s);
            }
        }
        out
    }
}
