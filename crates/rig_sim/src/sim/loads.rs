//! Wheel loads: Eq. (5), (6) and (8) for a given friction coefficient (`rig_model`), with the
//! brake turning or locked, and the drive motor's speed loop.

use rig_model::WheelLoads;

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
    /// Ordinary mode: the brake holds the wheel locked. Ideal-slip mode: `tau >= 0`.
    pub(super) holds: bool,
    pub(super) guard: bool,
}

impl Simulator {
    /// Road-wheel acceleration imposed by the drive motor's speed loop (rad/s^2).
    pub(super) fn motor_accel(&self, target_rad_s: f64, w2: f64) -> f64 {
        let a_max = self.p.sensors.motor_max_accel_rad_s2;
        ((target_rad_s - w2) / MOTOR_LOOP_TIME_CONSTANT_S).clamp(-a_max, a_max)
    }

    /// Wheel loads for a friction coefficient `mu` and brake capacity `cap_nm`: Eq. (5), (6),
    /// (8) of [`rig_model::RigModel`], the brake turning (it transmits `cap_nm`) or, if
    /// `locked`, holding the wheel still (the holding torque, ERRATA 12); then the drive
    /// motor. `None` if locked and the brake cannot hold the wheel.
    pub(super) fn loads(
        &self,
        mu: f64,
        w1: f64,
        w2: f64,
        cap_nm: f64,
        locked: bool,
        drive: Drive,
    ) -> Option<Loads> {
        let wheels = if locked {
            self.model.locked_loads(mu, w2, cap_nm)?
        } else {
            self.model.turning_loads(mu, w1, w2, cap_nm)
        };
        Some(self.driven(wheels, mu, w2, locked, drive))
    }

    /// [`Loads`] from the wheel loads of `rig_model` (`locked`: the brake holds the wheel)
    /// with the drive motor: released, the road wheel follows Eq. (6); holding its speed, the
    /// motor sets the acceleration and supplies the torque for it.
    pub(super) fn driven(
        &self,
        wheels: WheelLoads,
        mu: f64,
        w2: f64,
        locked: bool,
        drive: Drive,
    ) -> Loads {
        let (w2_dot, motor_nm) = match drive {
            Drive::Released => (wheels.lower_accel_rad_s2, 0.0),
            Drive::HoldSpeed { target_rad_s } => {
                let accel = self.motor_accel(target_rad_s, w2);
                let road_load = self.model.road_load_nm(wheels.normal_force_n, mu, w2);
                (accel, self.p.rig.lower_inertia_kg_m2 * accel + road_load)
            }
        };
        Loads {
            normal_n: wheels.normal_force_n,
            brake_nm: wheels.brake_torque_nm,
            motor_nm,
            w1_dot: wheels.upper_accel_rad_s2,
            w2_dot,
            holds: locked,
            guard: wheels.lever_guarded,
        }
    }
}
