//! The plant's own parameter set: rig mechanics, brake actuator, encoders, friction, noise.
//!
//! Every field has a unit in its name or doc and a default equal to the documented Inteco rig
//! (ERRATA, "The rig"; the vendor manual's tables 1-4 and the `abs_sim.mdl` mask). These are
//! the plant's parameters only: estimators and controllers carry their own values, so a
//! scenario can make them differ (model mismatch). The rig and actuator types, and their
//! equations, are those of `rig_model`, shared with the estimator.
//!
//! In TOML every table accepts a subset of its keys (the rest keep their defaults) and rejects
//! unknown keys.

use lugre::{DynamicModel, LugreParams};
use serde::{Deserialize, Serialize};

use crate::ConfigError;
use crate::fmt::number;

/// Mechanical parameters of the rig (Eq. 5-8): the shared [`rig_model::RigMechanics`]
/// (bearing torques, lever `sin`/`cos`, static normal force, ... are its methods). Its TOML
/// table is `[plant.rig]`, lever angle in degrees (`lever_angle_deg`).
pub use rig_model::RigMechanics as RigParams;

/// The disc brake actuator, `dM/dt = c31 (b(u) - M)`: the shared
/// [`rig_model::BrakeActuator`] (`static_torque_nm` is `b(u)`). Its TOML table is
/// `[plant.actuator]`.
pub use rig_model::BrakeActuator as ActuatorParams;

/// Range checks of the plant's rig mechanics.
fn validate_rig(r: &RigParams) -> Result<(), ConfigError> {
    let t = "rig";
    positive(t, "upper_radius_m", r.upper_radius_m, 1.0)?;
    positive(t, "lower_radius_m", r.lower_radius_m, 1.0)?;
    positive(t, "upper_inertia_kg_m2", r.upper_inertia_kg_m2, 10.0)?;
    positive(t, "lower_inertia_kg_m2", r.lower_inertia_kg_m2, 10.0)?;
    non_negative(t, "upper_viscous_nm_s", r.upper_viscous_nm_s, 1.0)?;
    non_negative(t, "lower_viscous_nm_s", r.lower_viscous_nm_s, 1.0)?;
    non_negative(t, "upper_static_nm", r.upper_static_nm, 10.0)?;
    non_negative(t, "lower_static_nm", r.lower_static_nm, 10.0)?;
    positive(t, "lever_torque_nm", r.lever_torque_nm, 1000.0)?;
    positive(t, "lever_length_m", r.lever_length_m, 10.0)?;
    in_range(t, "lever_angle_deg", r.lever_angle_deg, 1.0, 89.0)?;
    Ok(())
}

/// Range checks of the plant's brake actuator.
fn validate_actuator(a: &ActuatorParams) -> Result<(), ConfigError> {
    let t = "actuator";
    positive(t, "rate_per_s", a.rate_per_s, 1e4)?;
    positive(t, "gain_nm", a.gain_nm, 1e3)?;
    non_negative(t, "offset_nm", a.offset_nm, 1e3)?;
    in_range(t, "threshold_duty", a.threshold_duty, 0.0, 1.0)?;
    Ok(())
}

/// Encoders and the drive motor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorParams {
    /// Encoder pulses (counts) per revolution on each wheel: 4096.
    pub encoder_counts_per_rev: u32,
    /// Largest acceleration of the road wheel under the drive motor's speed loop (rad/s^2),
    /// used when the motor spins the wheel up or holds its speed.
    pub motor_max_accel_rad_s2: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            encoder_counts_per_rev: 4096,
            motor_max_accel_rad_s2: 100.0,
        }
    }
}

/// Friction of the plant: the LuGre set and the dynamic model (the average lumped model by
/// default, whose steady state is the distributed Eq. 4; ERRATA 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionParams {
    /// LuGre parameters; default `LugreParams::RIG`.
    pub lugre: LugreParams,
    /// `average-lumped` (default) or `point-contact`.
    pub model: DynamicModel,
}

impl Default for FrictionParams {
    fn default() -> Self {
        Self {
            lugre: LugreParams::RIG,
            model: DynamicModel::AverageLumped,
        }
    }
}

/// Optional seeded noise. Off by default (all standard deviations 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseParams {
    /// Seed of the simulator's random generator.
    pub seed: u64,
    /// Standard deviation of white noise added to the brake torque capacity each tick (N m).
    pub brake_torque_std_nm: f64,
}

impl Default for NoiseParams {
    fn default() -> Self {
        Self {
            seed: 1,
            brake_torque_std_nm: 0.0,
        }
    }
}

/// Everything the simulator needs: the plant parameter set plus numerics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantParams {
    /// Rig mechanics.
    pub rig: RigParams,
    /// Brake actuator.
    pub actuator: ActuatorParams,
    /// Encoders and drive motor.
    pub sensors: SensorParams,
    /// Tire friction.
    pub friction: FrictionParams,
    /// Noise.
    pub noise: NoiseParams,
    /// Control period T (s): one simulator tick. Default 1 ms.
    pub period_s: f64,
    /// Internal integration sub-steps per tick (the accuracy knob; see the convergence test).
    pub substeps: u32,
}

/// Default control period T (s): the vendor software's 1 ms loop.
pub const DEFAULT_PERIOD_S: f64 = 1e-3;

/// Default number of integration sub-steps per tick.
pub const DEFAULT_SUBSTEPS: u32 = 2;

impl Default for PlantParams {
    fn default() -> Self {
        Self {
            rig: RigParams::default(),
            actuator: ActuatorParams::default(),
            sensors: SensorParams::default(),
            friction: FrictionParams::default(),
            noise: NoiseParams::default(),
            period_s: DEFAULT_PERIOD_S,
            substeps: DEFAULT_SUBSTEPS,
        }
    }
}

impl PlantParams {
    /// Check every field; `smallest_alpha` is the grippiest road the run will see, used to
    /// check that the lever of Eq. (8) stays away from its singularity.
    pub fn validate(&self, smallest_alpha: f64) -> Result<(), ConfigError> {
        validate_rig(&self.rig)?;
        validate_actuator(&self.actuator)?;
        if self.sensors.encoder_counts_per_rev == 0 || self.sensors.encoder_counts_per_rev > 1 << 24
        {
            return Err(ConfigError::OutOfRange {
                key: "sensors.encoder_counts_per_rev".into(),
                value: f64::from(self.sensors.encoder_counts_per_rev),
                allowed: "[1, 16777216]".into(),
            });
        }
        positive(
            "sensors",
            "motor_max_accel_rad_s2",
            self.sensors.motor_max_accel_rad_s2,
            1e5,
        )?;
        self.friction
            .lugre
            .validate()
            .map_err(|e| ConfigError::Friction {
                message: e.to_string(),
            })?;
        non_negative(
            "noise",
            "brake_torque_std_nm",
            self.noise.brake_torque_std_nm,
            10.0,
        )?;
        in_range("", "period_s", self.period_s, 1e-5, 0.1)?;
        if !(1..=1000).contains(&self.substeps) {
            return Err(ConfigError::OutOfRange {
                key: "substeps".into(),
                value: f64::from(self.substeps),
                allowed: "[1, 1000]".into(),
            });
        }
        // Eq. (8): F_n L (sin phi - mu cos phi) = Mg + tau. The largest steady friction on the
        // grippiest road is the sliding limit mu_s / alpha (plus the tiny viscous term);
        // require the denominator to keep at least 10% of sin phi there.
        let mu_max = self.friction.lugre.mu_static / smallest_alpha;
        let (s, c) = self.rig.lever_sin_cos();
        if s - mu_max * c < 0.1 * s {
            return Err(ConfigError::LeverSingular {
                angle_deg: self.rig.lever_angle_deg,
                mu_max,
            });
        }
        Ok(())
    }
}

fn key(table: &str, field: &str) -> String {
    if table.is_empty() {
        field.to_string()
    } else {
        format!("{table}.{field}")
    }
}

fn positive(table: &str, field: &str, value: f64, max: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            key: key(table, field),
            value,
            allowed: format!("(0, {}]", number(max)),
        })
    }
}

fn non_negative(table: &str, field: &str, value: f64, max: f64) -> Result<(), ConfigError> {
    if value.is_finite() && (0.0..=max).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            key: key(table, field),
            value,
            allowed: format!("[0, {}]", number(max)),
        })
    }
}

pub(crate) fn in_range(
    table: &str,
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<(), ConfigError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            key: key(table, field),
            value,
            allowed: format!("[{}, {}]", number(lo), number(hi)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documented_rig_figures() {
        let p = PlantParams::default();
        assert!((p.rig.static_normal_force_n() - 58.2).abs() < 0.05);
        assert!((p.actuator.max_torque_nm() - 9.03).abs() < 1e-12);
        assert_eq!(p.actuator.static_torque_nm(0.41), 0.0);
        assert!((p.actuator.static_torque_nm(0.5) - 1.41).abs() < 1e-12);
        assert_eq!(p.actuator.static_torque_nm(f64::NAN), 0.0);
        assert_eq!(p.actuator.static_torque_nm(7.0), p.actuator.max_torque_nm());
        assert!((p.rig.lever_mu_limit() - 2.2).abs() < 0.01);
        p.validate(0.11).unwrap();
    }

    #[test]
    fn lever_angle_that_makes_eq8_singular_is_rejected() {
        let mut p = PlantParams::default();
        p.rig.lever_angle_deg = 40.0; // tan 40 = 0.84 < mu_s / 0.11 = 0.98
        let err = p.validate(0.11).unwrap_err().to_string();
        assert!(
            err.contains("lever_angle_deg") && err.contains("40"),
            "{err}"
        );
    }
}
