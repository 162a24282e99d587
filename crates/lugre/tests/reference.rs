//! Independent checks of the closed forms: numerical solution of the distributed bristle
//! model along the contact patch, and time integration of the dynamic models.

use lugre::{DynamicModel, LugreParams, RoadPreset, steady_state_mu, stribeck_g};
use proptest::prelude::*;

const KMH: f64 = 1.0 / 3.6;
const ALPHAS: [f64; 4] = [0.11, 0.3, 0.5, 1.0];
const SPEEDS_KMH: [f64; 5] = [10.0, 20.0, 30.0, 40.0, 50.0];

fn slips() -> impl Iterator<Item = f64> {
    (0..=49).map(|i| 0.01 + 0.02 * f64::from(i)) // 0.01 ..= 0.99
}

/// Steady state of the distributed LuGre model, solved numerically: along the patch
/// (`zeta` from the leading edge) `|r1 w1| dz/dzeta = v_rel - alpha sigma0 |v_rel| / g z`,
/// `z(0) = 0`, integrated with classical RK4 on a geometric grid that resolves the boundary
/// layer at the leading edge; the patch mean of `z` is integrated as a second state.
/// Nothing of the closed form is used.
fn numerical_patch_mu(p: &LugreParams, alpha: f64, slip: f64, road_speed: f64) -> f64 {
    let v_rel = slip * road_speed;
    let rim = (1.0 - slip) * road_speed;
    let g = stribeck_g(p, v_rel);
    let decay = alpha * p.sigma0_per_m * v_rel.abs() / g; // 1/s
    let rhs = |z: f64| (v_rel - decay * z) / rim; // dz/dzeta
    let length = p.patch_length_m;
    let layer = rim / decay; // boundary-layer thickness (m)
    let mut h = (layer * 1e-3).min(length * 1e-4);
    let (mut zeta, mut z, mut z_int) = (0.0, 0.0, 0.0);
    while zeta < length {
        let step = h.min(length - zeta);
        let k1 = rhs(z);
        let k2 = rhs(z + 0.5 * step * k1);
        let k3 = rhs(z + 0.5 * step * k2);
        let k4 = rhs(z + step * k3);
        // the integral of z is the quadrature state with derivative z
        z_int += step / 6.0
            * (z + 2.0 * (z + 0.5 * step * k1) + 2.0 * (z + 0.5 * step * k2) + (z + step * k3));
        z += step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        zeta += step;
        // grow the step past the boundary layer, never beyond RK4's comfortable c h <= 1
        h = (h * 1.01).min(layer).min(length * 1e-2);
    }
    p.sigma0_per_m * z_int / length + p.sigma2_s_per_m * v_rel
}

#[test]
fn distributed_closed_form_matches_numerical_patch_solution() {
    let p = LugreParams::RIG;
    let mut worst: f64 = 0.0;
    for alpha in ALPHAS {
        for kmh in SPEEDS_KMH {
            for slip in slips() {
                let v = kmh * KMH;
                let numeric = numerical_patch_mu(&p, alpha, slip, v);
                let closed = steady_state_mu(&p, alpha, slip, v);
                let err = (numeric - closed).abs();
                worst = worst.max(err);
                assert!(
                    err < 1e-4,
                    "alpha {alpha}, {kmh} km/h, slip {slip}: {numeric} vs {closed}"
                );
            }
        }
    }
    assert!(worst < 1e-6, "worst {worst}"); // it is far better than the required 1e-4
}

/// Integrate `dz/dt` with RK4 at a step well inside the stability limit until settled.
fn settle_mu(model: DynamicModel, p: &LugreParams, alpha: f64, slip: f64, road_speed: f64) -> f64 {
    let v_rel = slip * road_speed;
    let rim = (1.0 - slip) * road_speed;
    let a = model.relaxation_rate(p, alpha, v_rel, rim);
    let h = 0.2 / a;
    let f = |z: f64| model.z_dot(p, alpha, z, v_rel, rim);
    let mut z = 0.0;
    for _ in 0..400 {
        // 80 time constants
        let k1 = f(z);
        let k2 = f(z + 0.5 * h * k1);
        let k3 = f(z + 0.5 * h * k2);
        let k4 = f(z + h * k3);
        z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    model.mu(p, alpha, z, v_rel, rim)
}

#[test]
fn lumped_model_settles_to_the_distributed_steady_state() {
    let p = LugreParams::RIG;
    for alpha in ALPHAS {
        for kmh in SPEEDS_KMH {
            for slip in slips() {
                let v = kmh * KMH;
                let settled = settle_mu(DynamicModel::AverageLumped, &p, alpha, slip, v);
                let closed = steady_state_mu(&p, alpha, slip, v);
                assert!(
                    (settled - closed).abs() < 1e-3,
                    "alpha {alpha} {kmh} km/h slip {slip}: {settled} vs {closed}"
                );
            }
        }
    }
}

#[test]
fn point_contact_model_settles_to_sliding_friction() {
    let p = LugreParams::RIG;
    for alpha in ALPHAS {
        for kmh in SPEEDS_KMH {
            for slip in slips() {
                let v = kmh * KMH;
                let v_rel = slip * v;
                let settled = settle_mu(DynamicModel::PointContact, &p, alpha, slip, v);
                let expect = stribeck_g(&p, v_rel) / alpha + p.sigma2_s_per_m * v_rel;
                assert!(
                    (settled - expect).abs() < 1e-3,
                    "alpha {alpha} {kmh} slip {slip}: {settled} vs {expect}"
                );
                assert!(
                    (DynamicModel::PointContact.steady_state_mu(&p, alpha, slip, v) - expect).abs()
                        < 1e-12
                );
            }
        }
    }
}

/// Friction response to a slip step from the equilibrium at `slip0` to `slip1` (speed fixed),
/// integrated finely; returns (largest |mu - mu_ss(slip1)|, its bound from the doc formula).
fn slip_step_excess(p: &LugreParams, alpha: f64, slip0: f64, slip1: f64, v: f64) -> (f64, f64) {
    let model = DynamicModel::AverageLumped;
    let (v_rel0, rim0) = (slip0 * v, (1.0 - slip0) * v);
    let z0 = v_rel0 / model.relaxation_rate(p, alpha, v_rel0, rim0).max(1e-300);
    let (v_rel, rim) = (slip1 * v, (1.0 - slip1) * v);
    let a = model.relaxation_rate(p, alpha, v_rel, rim);
    let z_ss = v_rel / a;
    let mu_ss = steady_state_mu(p, alpha, slip1, v);
    let bound = (z_ss - z0).abs() * (p.sigma1_s_per_m * a - p.sigma0_per_m).abs();
    let h = 0.01 / a;
    let mut z = z0;
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        worst = worst.max((model.mu(p, alpha, z, v_rel, rim) - mu_ss).abs());
        let k1 = model.z_dot(p, alpha, z, v_rel, rim);
        let k2 = model.z_dot(p, alpha, z + 0.5 * h * k1, v_rel, rim);
        z += h * k2;
    }
    (worst, bound)
}

#[test]
fn transient_after_a_slip_step_respects_the_documented_bound() {
    let p = LugreParams::RIG;
    for road in RoadPreset::ALL {
        for (s0, s1) in [(0.0, 0.01), (0.0, 0.2), (0.1, 0.2), (0.2, 0.1), (0.2, 0.9)] {
            let (worst, bound) = slip_step_excess(&p, road.alpha(), s0, s1, 50.0 * KMH);
            assert!(
                worst <= bound * (1.0 + 1e-6) + 1e-12,
                "{road:?} {s0}->{s1}: {worst} > {bound}"
            );
            // the bound is attained at t = 0+, so it is tight
            assert!(
                worst >= bound * 0.99,
                "{road:?} {s0}->{s1}: {worst} << {bound}"
            );
        }
    }
}

/// Peak friction during a fast brake application: slip ramps from free rolling to 0.2 in
/// `ramp_s` at 50 km/h (the rig's brake can do this in about 25 ms), then holds.
fn ramp_peak_mu(p: &LugreParams, alpha: f64, ramp_s: f64) -> f64 {
    let model = DynamicModel::AverageLumped;
    let v = 50.0 * KMH;
    let h = 1e-6;
    let mut z = 0.0;
    let mut peak: f64 = 0.0;
    let steps = (3.0 * ramp_s / h) as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let slip = 0.2 * (t / ramp_s).min(1.0);
        let (v_rel, rim) = (slip * v, (1.0 - slip) * v);
        peak = peak.max(model.mu(p, alpha, z, v_rel, rim));
        z = model.advance(p, alpha, z, v_rel, rim, h).z_end_m;
    }
    peak
}

/// The sigma1 choice, measured (ERRATA 2). Peak transient mu of a slip ramp 0 -> 0.2 at
/// 50 km/h, against the steady peak of the curve (0.713 / 0.171 / 0.089):
///
/// | ramp  | dry rig / published | wet rig / published | frozen rig / published |
/// |-------|---------------------|---------------------|------------------------|
/// | 25 ms | 0.723 / 2.98        | 0.269 / 1.65        | 0.182 / 1.22           |
/// | 100 ms| 0.644 / 1.12        | 0.171 / 0.704       | 0.104 / 0.549          |
/// | 200 ms| 0.636 / 0.712       | 0.171 / 0.439       | 0.089 / 0.353          |
///
/// A slip controller moves slip at 2 1/s or slower (ramps of 100 ms and more): with the rig's
/// sigma1 = 0.593 s/m transient friction then stays within 20% of the curve's peak on every
/// road, while the published 4.95 s/m gives 4-6x the peak on wet and frozen. A panic
/// application (25 ms) still overshoots with the rig set, as a real tire's damping would.
#[test]
fn sigma1_choice_keeps_ramp_transients_near_the_curve() {
    let v = 50.0 * KMH;
    let stiff = LugreParams {
        sigma1_s_per_m: LugreParams::PUBLISHED.sigma1_s_per_m,
        ..LugreParams::RIG
    };
    for road in RoadPreset::ALL {
        let alpha = road.alpha();
        let curve_peak = lugre::find_peak(&LugreParams::RIG, alpha, v).unwrap().mu;
        for ramp in [0.1, 0.2] {
            let rig = ramp_peak_mu(&LugreParams::RIG, alpha, ramp);
            assert!(
                rig <= 1.2 * curve_peak,
                "{road:?} {ramp}: {rig} vs peak {curve_peak}"
            );
        }
        let published = ramp_peak_mu(&stiff, alpha, 0.1);
        if road != RoadPreset::Dry {
            assert!(
                published > 3.0 * curve_peak,
                "{road:?}: {published} vs peak {curve_peak}"
            );
        }
        // the overshoot grows with sigma1: the rig set is always the smaller
        assert!(ramp_peak_mu(&LugreParams::RIG, alpha, 0.025) < published);
    }
}

proptest! {
    // seeded, no regression files: every run checks the same cases
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(11),
        ..ProptestConfig::default()
    })]

    #[test]
    fn steady_mu_is_bounded_by_sliding_friction(
        alpha in 0.05f64..2.0, slip in 0.0f64..=1.0, v in 0.1f64..20.0
    ) {
        let p = LugreParams::RIG;
        let mu = steady_state_mu(&p, alpha, slip, v);
        let v_rel = slip * v;
        prop_assert!(mu.is_finite());
        prop_assert!(mu >= 0.0);
        prop_assert!(mu <= stribeck_g(&p, v_rel) / alpha + p.sigma2_s_per_m * v_rel + 1e-15);
    }

    #[test]
    fn exact_bristle_step_is_finite_and_contracting(
        alpha in 0.05f64..2.0, slip in 0.0f64..=1.0, v in 0.0f64..20.0,
        z0 in -0.05f64..0.05, dt in 0.0f64..0.01
    ) {
        let p = LugreParams::RIG;
        let model = DynamicModel::AverageLumped;
        let (v_rel, rim) = (slip * v, (1.0 - slip) * v);
        let s = model.advance(&p, alpha, z0, v_rel, rim, dt);
        prop_assert!(s.z_end_m.is_finite() && s.mu_mean.is_finite());
        if s.rate_per_s > 0.0 {
            let z_ss = v_rel / s.rate_per_s;
            prop_assert!((s.z_end_m - z_ss).abs() <= (z0 - z_ss).abs() * (1.0 + 1e-12) + 1e-18);
        }
    }
}
