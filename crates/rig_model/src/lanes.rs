//! The wheel accelerations of [`RigModel::turning_loads`] for `2 K` points at a time, in
//! [`fmath::Lanes`], **bit-identical to the scalar equations on each lane**:
//! the same operations in the same order (Eq. 8's lever denominator with its floor chosen by
//! a bit selection, the normal force, Eq. 5 and 6 with the bearings), each correctly
//! rounded whether packed or not (a NaN result is a NaN in both; its sign and payload,
//! which IEEE 754 leaves open, may differ). For the batched sigma-point step of the road
//! estimator.

use fmath::Lanes;

use crate::loads::RigModel;

impl RigModel {
    /// `(upper_accel_rad_s2, lower_accel_rad_s2)` of [`RigModel::turning_loads`]`(mu, w1, w2,
    /// cap_nm)` on each lane (rad/s^2; speeds in rad/s, capacity in N m).
    #[inline(always)]
    pub fn turning_accels_lanes<const K: usize>(
        &self,
        mu: Lanes<K>,
        w1_rad_s: Lanes<K>,
        w2_rad_s: Lanes<K>,
        cap_nm: Lanes<K>,
    ) -> (Lanes<K>, Lanes<K>) {
        let splat = Lanes::<K>::splat;
        let m = self.mechanics();
        let lever = self.lever();
        // `Lever::denominator`: L (sin phi - mu cos phi), floored (NaN included)
        let raw = splat(lever.length_m()) * (splat(lever.sin_phi()) - mu * splat(lever.cos_phi()));
        let floor = splat(lever.floor_m());
        let denom = (raw.is_nan() | raw.simd_lt(floor)).select(floor, raw);
        // `normal_force_n`, Eq. (8)
        let fn_n = (splat(m.lever_torque_nm) + cap_nm) / denom;
        // `bearing_nm`: viscous w + static where w > 0
        let bearing = |viscous: f64, stat: f64, w: Lanes<K>| {
            splat(viscous) * w + w.simd_gt(splat(0.0)).select(splat(stat), splat(0.0))
        };
        // Eq. (5) and (6)
        let upper = (fn_n * splat(m.upper_radius_m) * mu
            - cap_nm
            - bearing(m.upper_viscous_nm_s, m.upper_static_nm, w1_rad_s))
            * splat(self.inv_j1);
        let lower = -(fn_n * splat(m.lower_radius_m) * mu
            + bearing(m.lower_viscous_nm_s, m.lower_static_nm, w2_rad_s))
            * splat(self.inv_j2);
        (upper, lower)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RigMechanics;

    /// The same bits, or both NaN (module docs).
    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn lanes_are_turning_loads_bit_for_bit() {
        let rig = RigModel::new(&RigMechanics::INTECO);
        // mu up to and past the lever's limit (the floor), speeds on both sides of 0
        let mus = [
            0.0,
            -0.0,
            0.05,
            0.31,
            0.6,
            1.9,
            2.2,
            2.5,
            50.0,
            -0.4,
            f64::NAN,
            f64::INFINITY,
        ];
        let speeds = [0.0, -0.0, 1e-300, 3.7, 89.4, 111.7, -2.0, f64::NAN];
        let caps = [0.0, 0.8, 3.0, 12.5, f64::NAN];
        let mut points = [(0.0, 0.0, 0.0, 0.0); 4];
        let mut n = 0;
        for (k, &mu) in mus.iter().enumerate() {
            for (i, &w1) in speeds.iter().enumerate() {
                for &cap in &caps {
                    // w2 runs through the speeds in another order than w1
                    let w2 = speeds[(i + 3 * k + 1) % speeds.len()];
                    points[n] = (mu, w1, w2, cap);
                    n += 1;
                    if n < 4 {
                        continue;
                    }
                    n = 0;
                    let lane = |f: fn(&(f64, f64, f64, f64)) -> f64| {
                        Lanes::<2>::from_fn(|i| f(&points[i]))
                    };
                    let (upper, lower) = rig.turning_accels_lanes(
                        lane(|p| p.0),
                        lane(|p| p.1),
                        lane(|p| p.2),
                        lane(|p| p.3),
                    );
                    for (j, p) in points.iter().enumerate() {
                        let l = rig.turning_loads(p.0, p.1, p.2, p.3);
                        assert!(same(upper.lane(j), l.upper_accel_rad_s2), "{p:?}");
                        assert!(same(lower.lane(j), l.lower_accel_rad_s2), "{p:?}");
                    }
                }
            }
        }
    }
}
