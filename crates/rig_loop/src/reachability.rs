//! Can the brake hold the target slip at all? Decided from the plant, not from a scenario's
//! name: the equilibrium brake torque that holds lambda* (Eq. 15 with the sign of ERRATA 5)
//! against the actuator's largest torque, over the stop's speed range and every road of the
//! profile, with the steady-state friction of the plant's own model (`plant.friction.model`).
//! Where it cannot (dry asphalt, ERRATA 8: 9.28 N m needed at 50 km/h, 9.03 N m
//! available), every controller sits at full duty and the slip error only measures when it
//! got there (`tests/dry_saturation.rs`), so slip RMSE does not rank controllers.

use rig_sim::{RigParams, Scenario};
use serde::Serialize;

/// Speeds checked between the stop speed and the initial speed.
const SPEED_POINTS: usize = 41;

/// The verdict for one scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reachability {
    /// The brake can hold the target slip at every speed and on every road of the stop.
    pub reachable: bool,
    /// Target slip lambda*.
    pub target_slip: f64,
    /// Smallest equilibrium torque over the stop (N m).
    pub min_equilibrium_torque_nm: f64,
    /// Largest equilibrium torque over the stop (N m); infinite where Eq. (15) has no
    /// positive solution.
    pub max_equilibrium_torque_nm: f64,
    /// The brake's largest torque `b(1)` (N m).
    pub brake_max_torque_nm: f64,
    /// The road (alpha) and speed (m/s) of the largest equilibrium torque.
    pub worst_alpha: f64,
    /// See `worst_alpha`.
    pub worst_speed_m_s: f64,
}

/// Eq. (15) with ERRATA 5's sign: the brake torque (N m) that holds slip `target_slip` at
/// friction `mu` on the rig `rig` ([`rig_model::SlipConstants::equilibrium_torque_nm`] at
/// `S = S(mu)` of Eq. 13, [`rig_model::Lever::s_of_mu`]). Infinite where no brake torque holds
/// that slip (the input function `g(lambda*)` of Eq. 12 is not positive) or the lever of
/// Eq. (8) is singular.
pub fn equilibrium_torque_nm(rig: &RigParams, target_slip: f64, mu: f64) -> f64 {
    let Some(s) = rig.lever().s_of_mu(mu) else {
        return f64::INFINITY;
    };
    let c = rig.slip_constants(target_slip);
    if c.input_gain(s) > 0.0 {
        c.equilibrium_torque_nm(s, rig.lever_torque_nm)
    } else {
        f64::INFINITY
    }
}

/// Whether the plant of `scenario` can hold `target_slip` over its whole stop.
pub fn target_slip_reachability(scenario: &Scenario, target_slip: f64) -> Reachability {
    let plant = &scenario.plant;
    let brake_max = plant.actuator.max_torque_nm();
    let alphas = std::iter::once(scenario.road.initial_alpha)
        .chain(scenario.road.changes.iter().map(|c| c.alpha));
    let (v_lo, v_hi) = (scenario.stop.speed_kmh / 3.6, scenario.initial_speed_m_s());
    let mut verdict = Reachability {
        reachable: true,
        target_slip,
        min_equilibrium_torque_nm: f64::INFINITY,
        max_equilibrium_torque_nm: f64::NEG_INFINITY,
        brake_max_torque_nm: brake_max,
        worst_alpha: scenario.road.initial_alpha,
        worst_speed_m_s: v_hi,
    };
    for alpha in alphas {
        for i in 0..SPEED_POINTS {
            let v = v_lo + (v_hi - v_lo) * i as f64 / (SPEED_POINTS - 1) as f64;
            // the plant's own friction structure: the lumped model's steady state is the
            // distributed one, the point-contact model's is not (ERRATA 3)
            let mu =
                plant
                    .friction
                    .model
                    .steady_state_mu(&plant.friction.lugre, alpha, target_slip, v);
            let tau = equilibrium_torque_nm(&plant.rig, target_slip, mu);
            verdict.min_equilibrium_torque_nm = verdict.min_equilibrium_torque_nm.min(tau);
            if tau.is_nan() || tau > verdict.max_equilibrium_torque_nm {
                verdict.max_equilibrium_torque_nm = tau;
                verdict.worst_alpha = alpha;
                verdict.worst_speed_m_s = v;
            }
        }
    }
    verdict.reachable = verdict.max_equilibrium_torque_nm <= brake_max;
    verdict
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errata_8_equilibrium_torques() {
        // ERRATA 8: 0.37 / 1.41 / 4.24 / 9.28 / 11.7 N m for mu 0.05 / 0.17 / 0.4 / 0.63 / 0.7
        let rig = RigParams::default();
        // (mu, printed tau*, tolerance: half a unit of the last printed digit; 4.245 is
        // printed 4.24)
        let printed = [
            (0.05, 0.37, 0.005),
            (0.17, 1.41, 0.005),
            (0.4, 4.24, 0.01),
            (0.63, 9.28, 0.005),
            (0.7, 11.7, 0.05),
        ];
        for (mu, tau, half_digit) in printed {
            let got = equilibrium_torque_nm(&rig, 0.2, mu);
            assert!((got - tau).abs() <= half_digit, "mu {mu}: {got} vs {tau}");
        }
        assert_eq!(equilibrium_torque_nm(&rig, 0.2, 5.0), f64::INFINITY);
    }

    #[test]
    fn dry_is_unreachable_and_wet_frozen_are_not() {
        for (name, reachable) in [
            ("dry", false),
            ("wet", true),
            ("frozen", true),
            ("wet-to-frozen", true),
            ("frozen-to-wet", true),
        ] {
            let r = target_slip_reachability(&Scenario::builtin(name).unwrap(), 0.2);
            assert_eq!(r.reachable, reachable, "{name}: {r:?}");
        }
    }
}
