//! Normal force and wheel loads: Eq. (5), (6) and (8), with the brake turning or holding the
//! upper wheel still (ERRATA 12).

use crate::mechanics::{Lever, LeverDenominator, RigMechanics};

/// A rig with what its equations reuse precomputed: the lever ([`Lever`]: `sin phi`,
/// `cos phi`, the floor of Eq. 8) and the reciprocal inertias. The accelerations of Eq. (5)
/// and (6) multiply by `1 / J1`, `1 / J2` rather than divide by `J1`, `J2` (a division is
/// slow on a microcontroller, and off the critical path this way); the results differ from
/// a division in the last bit at most.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigModel {
    mech: RigMechanics,
    lever: Lever,
    pub(crate) inv_j1: f64,
    pub(crate) inv_j2: f64,
}

/// Normal force, transmitted brake torque and wheel accelerations at one friction value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelLoads {
    /// Fn from Eq. (8) (N).
    pub normal_force_n: f64,
    /// Brake torque transmitted, tau_1 (N m): the capacity while the wheel turns, the
    /// holding torque while it is locked (ERRATA 12).
    pub brake_torque_nm: f64,
    /// d omega1 / dt of Eq. (5) (rad/s^2); 0 while locked.
    pub upper_accel_rad_s2: f64,
    /// d omega2 / dt of Eq. (6) with the road wheel free (rad/s^2).
    pub lower_accel_rad_s2: f64,
    /// A denominator of Eq. (8) was replaced by its floor ([`LeverDenominator::guarded`]).
    pub lever_guarded: bool,
}

impl RigModel {
    /// Precomputes the lever and the reciprocal inertias of `mech` (which should be valid:
    /// positive inertias and lever, angle in (0, 90) degrees).
    pub fn new(mech: &RigMechanics) -> Self {
        Self {
            mech: *mech,
            lever: mech.lever(),
            inv_j1: 1.0 / mech.upper_inertia_kg_m2,
            inv_j2: 1.0 / mech.lower_inertia_kg_m2,
        }
    }

    /// The mechanics.
    pub fn mechanics(&self) -> &RigMechanics {
        &self.mech
    }

    /// The lever.
    pub fn lever(&self) -> &Lever {
        &self.lever
    }

    /// The guarded denominator of Eq. (8) at `mu` ([`Lever::denominator`]).
    pub fn lever_denominator(&self, mu: f64) -> LeverDenominator {
        self.lever.denominator(mu)
    }

    /// Eq. (8): `Fn = (Mg + tau) / (L (sin phi - mu cos phi))` (N) for the brake torque
    /// `brake_nm` the brake transmits, over a (guarded) denominator.
    pub fn normal_force_n(&self, denominator: &LeverDenominator, brake_nm: f64) -> f64 {
        (self.mech.lever_torque_nm + brake_nm) / denominator.value_m
    }

    /// Eq. (5) with its bearing: `dw1/dt = (Fn r1 mu - tau - d1 w1 - M10) / J1` (rad/s^2).
    pub fn upper_accel_rad_s2(&self, normal_n: f64, mu: f64, brake_nm: f64, w1: f64) -> f64 {
        (normal_n * self.mech.upper_radius_m * mu - brake_nm - self.mech.upper_bearing_nm(w1))
            * self.inv_j1
    }

    /// The load torque on the road wheel, `Fn r2 mu + d2 w2 + M20` (N m): what the drive
    /// motor must supply to hold its speed.
    pub fn road_load_nm(&self, normal_n: f64, mu: f64, w2: f64) -> f64 {
        normal_n * self.mech.lower_radius_m * mu + self.mech.lower_bearing_nm(w2)
    }

    /// Eq. (6) with its bearing and no motor torque:
    /// `dw2/dt = -(Fn r2 mu + d2 w2 + M20) / J2` (rad/s^2).
    pub fn lower_accel_rad_s2(&self, normal_n: f64, mu: f64, w2: f64) -> f64 {
        -self.road_load_nm(normal_n, mu, w2) * self.inv_j2
    }

    /// Loads while the upper wheel turns: the brake transmits its capacity `cap_nm`, which
    /// loads the lever of Eq. (8).
    pub fn turning_loads(&self, mu: f64, w1: f64, w2: f64, cap_nm: f64) -> WheelLoads {
        let lever = self.lever.denominator(mu);
        let fn_n = self.normal_force_n(&lever, cap_nm);
        WheelLoads {
            normal_force_n: fn_n,
            brake_torque_nm: cap_nm,
            upper_accel_rad_s2: self.upper_accel_rad_s2(fn_n, mu, cap_nm, w1),
            lower_accel_rad_s2: self.lower_accel_rad_s2(fn_n, mu, w2),
            lever_guarded: lever.guarded,
        }
    }

    /// Loads while the brake holds the upper wheel still (ERRATA 12: a disc brake is a
    /// friction torque). The brake transmits the holding torque `Fn r1 mu - M10` (0 where the
    /// bearing's static torque alone holds the wheel), and that, not the capacity, loads the
    /// lever of Eq. (8): `Fn (L (sin phi - mu cos phi) - r1 mu) = Mg - M10`, the second
    /// denominator floored like the first. `None` if the holding torque exceeds the capacity
    /// `cap_nm` (or either is NaN): the brake slips and the wheel turns.
    pub fn locked_loads(&self, mu: f64, w2: f64, cap_nm: f64) -> Option<WheelLoads> {
        let r = &self.mech;
        let lever = self.lever.denominator(mu);
        let mut guarded = lever.guarded;
        let free_fn = r.lever_torque_nm / lever.value_m;
        let (fn_n, hold) = if free_fn * r.upper_radius_m * mu <= r.upper_static_nm {
            (free_fn, 0.0)
        } else {
            let mut d = lever.value_m - r.upper_radius_m * mu;
            if d.is_nan() || d < lever.floor_m {
                d = lever.floor_m;
                guarded = true;
            }
            let fn_n = (r.lever_torque_nm - r.upper_static_nm) / d;
            (fn_n, fn_n * r.upper_radius_m * mu - r.upper_static_nm)
        };
        (hold <= cap_nm).then(|| WheelLoads {
            normal_force_n: fn_n,
            brake_torque_nm: hold,
            upper_accel_rad_s2: 0.0,
            lower_accel_rad_s2: self.lower_accel_rad_s2(fn_n, mu, w2),
            lever_guarded: guarded,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RIG: RigMechanics = RigMechanics::INTECO;

    /// `a` equals `b` to `rel` relative.
    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    #[test]
    fn turning_loads_satisfy_eq5_6_8() {
        let m = RigModel::new(&RIG);
        let (mu, w1, w2, cap) = (0.3, 100.0, 130.0, 4.0);
        let l = m.turning_loads(mu, w1, w2, cap);
        let (s, c) = RIG.lever_sin_cos();
        // Eq. (8)
        assert!(close(
            l.normal_force_n * 0.37 * (s - mu * c),
            19.62 + cap,
            1e-14
        ));
        // Eq. (5), (6) with bearings, independent of the code's grouping
        let j1_w1_dot = l.normal_force_n * 0.0995 * mu - cap - (1.1874e-4 * w1 + 0.0032);
        assert!(close(l.upper_accel_rad_s2 * 7.53e-3, j1_w1_dot, 1e-14));
        let j2_w2_dot = -(l.normal_force_n * 0.099 * mu) - (2.1468e-4 * w2 + 0.0925);
        assert!(close(l.lower_accel_rad_s2 * 25.60e-3, j2_w2_dot, 1e-14));
        assert_eq!(l.brake_torque_nm, cap);
        assert!(!l.lever_guarded);
    }

    #[test]
    fn locked_loads_carry_the_holding_torque() {
        let m = RigModel::new(&RIG);
        let (mu, w2) = (0.3, 100.0);
        let l = m.locked_loads(mu, w2, 9.0).unwrap();
        let (s, c) = RIG.lever_sin_cos();
        // Fn (L (sin phi - mu cos phi) - r1 mu) = Mg - M10, hold = Fn r1 mu - M10
        let fn_n = (19.62 - 0.0032) / (0.37 * (s - mu * c) - 0.0995 * mu);
        assert!(close(l.normal_force_n, fn_n, 1e-14));
        assert!(close(l.brake_torque_nm, fn_n * 0.0995 * mu - 0.0032, 1e-14));
        assert_eq!(l.upper_accel_rad_s2, 0.0);
        // the lever is loaded by the holding torque: Eq. (8) with tau = hold
        assert!(close(
            l.normal_force_n * 0.37 * (s - mu * c),
            19.62 + l.brake_torque_nm,
            1e-14
        ));
        // the brake cannot hold more than its capacity
        assert!(m.locked_loads(mu, w2, l.brake_torque_nm * 0.99).is_none());
        assert!(m.locked_loads(mu, w2, f64::NAN).is_none());
        // the bearing alone holds a wheel at tiny friction
        let tiny = m.locked_loads(1e-5, w2, 0.0).unwrap();
        assert_eq!(tiny.brake_torque_nm, 0.0);
        assert!(close(
            tiny.normal_force_n,
            RIG.static_normal_force_n(),
            1e-4
        ));
    }

    #[test]
    fn guards_are_reported() {
        let m = RigModel::new(&RIG);
        let mu = m.lever().mu_limit() * 1.01;
        let l = m.turning_loads(mu, 10.0, 10.0, 0.0);
        assert!(l.lever_guarded && l.normal_force_n.is_finite());
        // the second denominator of the locked case crosses the floor first
        let (s, c) = RIG.lever_sin_cos();
        let mu_locked = 0.97 * s / (c + 0.0995 / 0.37);
        let l = m.locked_loads(mu_locked, 10.0, 1e3).unwrap();
        assert!(l.lever_guarded);
        assert!(!m.lever_denominator(mu_locked).guarded);
    }
}
