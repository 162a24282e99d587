//! Wheel loads: Eq. (5), (6) and (8) for a given friction coefficient, with the brake
//! turning or locked, and the drive motor's speed loop.

use super::Simulator;
use super::records::Drive;

/// Time constant of the drive motor's speed loop (s).
const MOTOR_LOOP_TIME_CONSTANT_S: f64 = 0.01;

/// Loads on the wheels for a given friction coefficient.
#[derive(Debug, Clone, Copy)]
pub(super) struct Loads {
    pub(super) normal_n: f64,
    pub(super) brake_nm: f64,
    pub(super) motor_nm: f64,
    pub(super) w1_dot: f64,
    pub(super) w2_dot: f64,
    /// Locked mode: the brake can hold the wheel. Ideal-slip mode: `tau >= 0`.
    pub(super) holds: bool,
    pub(super) guard: bool,
}

impl Simulator {
    /// Road-wheel acceleration imposed by the drive motor's speed loop (rad/s^2).
    pub(super) fn motor_accel(&self, target_rad_s: f64, w2: f64) -> f64 {
        let a_max = self.p.sensors.motor_max_accel_rad_s2;
        ((target_rad_s - w2) / MOTOR_LOOP_TIME_CONSTANT_S).clamp(-a_max, a_max)
    }

    /// Wheel loads for a friction coefficient `mu` and brake capacity `cap_nm`.
    pub(super) fn loads(
        &self,
        mu: f64,
        w1: f64,
        w2: f64,
        cap_nm: f64,
        locked: bool,
        drive: Drive,
    ) -> Loads {
        let rig = &self.p.rig;
        let (r1, r2) = (rig.upper_radius_m, rig.lower_radius_m);
        let lever = self.model.lever_denominator(mu);
        let mut guard = lever.guarded;
        let (normal_n, brake_nm, holds) = if locked {
            // Holding torque: Fn r1 mu - M10, and Fn from Eq. (8) loaded by it.
            let free_fn = rig.lever_torque_nm / lever.value_m;
            if free_fn * r1 * mu <= rig.upper_static_nm {
                (free_fn, 0.0, true)
            } else {
                let mut d = lever.value_m - r1 * mu;
                if d < lever.floor_m {
                    d = lever.floor_m;
                    guard = true;
                }
                let fn_n = (rig.lever_torque_nm - rig.upper_static_nm) / d;
                let hold = fn_n * r1 * mu - rig.upper_static_nm;
                (fn_n, hold, hold <= cap_nm)
            }
        } else {
            (self.model.normal_force_n(&lever, cap_nm), cap_nm, false)
        };
        let w1_dot = if locked {
            0.0
        } else {
            (normal_n * r1 * mu - brake_nm - rig.upper_bearing_nm(w1)) / rig.upper_inertia_kg_m2
        };
        let road_load = normal_n * r2 * mu + rig.lower_bearing_nm(w2);
        let (w2_dot, motor_nm) = match drive {
            Drive::Released => (-road_load / rig.lower_inertia_kg_m2, 0.0),
            Drive::HoldSpeed { target_rad_s } => {
                let accel = self.motor_accel(target_rad_s, w2);
                (accel, rig.lower_inertia_kg_m2 * accel + road_load)
            }
        };
        Loads {
            normal_n,
            brake_nm,
            motor_nm,
            w1_dot,
            w2_dot,
            holds,
            guard,
        }
    }
}
