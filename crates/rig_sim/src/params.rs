//! The plant's own parameter set: rig mechanics, brake actuator, encoders, friction, noise.
//!
//! Every field has a unit in its name or doc and a default equal to the documented Inteco rig
//! (ERRATA, "The rig"; the vendor manual's tables 1-4 and the `abs_sim.mdl` mask). These are
//! the plant's parameters only: estimators and controllers carry their own copies, so a
//! scenario can make them differ (model mismatch).
//!
//! In TOML every table accepts a subset of its keys (the rest keep their defaults) and rejects
//! unknown keys.

use lugre::{DynamicModel, LugreParams};
use serde::{Deserialize, Serialize};

use crate::ConfigError;

/// Mechanical parameters of the rig (Eq. 5-8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RigParams {
    /// r1, radius of the upper (car) wheel (m).
    pub upper_radius_m: f64,
    /// r2, radius of the lower (road) wheel (m).
    pub lower_radius_m: f64,
    /// J1, moment of inertia of the upper wheel (kg m^2).
    pub upper_inertia_kg_m2: f64,
    /// J2, moment of inertia of the lower wheel (kg m^2).
    pub lower_inertia_kg_m2: f64,
    /// d1, viscous bearing friction of the upper wheel (N m s/rad).
    pub upper_viscous_nm_s: f64,
    /// d2, viscous bearing friction of the lower wheel (N m s/rad).
    pub lower_viscous_nm_s: f64,
    /// M10, static (Coulomb) bearing friction torque of the upper wheel (N m).
    pub upper_static_nm: f64,
    /// M20, static (Coulomb) bearing friction torque of the lower wheel (N m).
    pub lower_static_nm: f64,
    /// Mg, gravity and shock-absorber torque on the balance lever (N m); the paper's tau_b.
    pub lever_torque_nm: f64,
    /// L, distance from the contact point to the lever axis (m); the lever length of Eq. 8, 13
    /// (not the contact patch).
    pub lever_length_m: f64,
    /// phi, lever angle (degrees); the paper's theta in Eq. 8 and 13.
    pub lever_angle_deg: f64,
}

impl Default for RigParams {
    fn default() -> Self {
        Self {
            upper_radius_m: 0.0995,
            lower_radius_m: 0.099,
            upper_inertia_kg_m2: 7.53e-3,
            lower_inertia_kg_m2: 25.60e-3,
            upper_viscous_nm_s: 1.1874e-4,
            lower_viscous_nm_s: 2.1468e-4,
            upper_static_nm: 0.0032,
            lower_static_nm: 0.0925,
            lever_torque_nm: 19.62,
            lever_length_m: 0.370,
            lever_angle_deg: 65.61,
        }
    }
}

impl RigParams {
    /// `sin(phi)` and `cos(phi)` of the lever angle.
    pub fn lever_sin_cos(&self) -> (f64, f64) {
        let phi = self.lever_angle_deg.to_radians();
        (libm::sin(phi), libm::cos(phi))
    }

    /// Static normal force at `mu = 0` and no brake, `Mg / (L sin phi)` (N): 58.2 N.
    pub fn static_normal_force_n(&self) -> f64 {
        self.lever_torque_nm / (self.lever_length_m * self.lever_sin_cos().0)
    }

    /// Bearing torque of the upper wheel, `d1 w1 + M10` while it turns forward (N m).
    pub fn upper_bearing_nm(&self, w1_rad_s: f64) -> f64 {
        self.upper_viscous_nm_s * w1_rad_s
            + if w1_rad_s > 0.0 {
                self.upper_static_nm
            } else {
                0.0
            }
    }

    /// Bearing torque of the road wheel, `d2 w2 + M20` while it turns forward (N m).
    pub fn lower_bearing_nm(&self, w2_rad_s: f64) -> f64 {
        self.lower_viscous_nm_s * w2_rad_s
            + if w2_rad_s > 0.0 {
                self.lower_static_nm
            } else {
                0.0
            }
    }

    /// Largest `mu` for which the lever denominator `sin phi - mu cos phi` of Eq. (8) stays
    /// positive: `tan phi` (2.2 for the rig).
    pub fn lever_mu_limit(&self) -> f64 {
        let (s, c) = self.lever_sin_cos();
        s / c
    }

    fn validate(&self) -> Result<(), ConfigError> {
        let t = "rig";
        positive(t, "upper_radius_m", self.upper_radius_m, 1.0)?;
        positive(t, "lower_radius_m", self.lower_radius_m, 1.0)?;
        positive(t, "upper_inertia_kg_m2", self.upper_inertia_kg_m2, 10.0)?;
        positive(t, "lower_inertia_kg_m2", self.lower_inertia_kg_m2, 10.0)?;
        non_negative(t, "upper_viscous_nm_s", self.upper_viscous_nm_s, 1.0)?;
        non_negative(t, "lower_viscous_nm_s", self.lower_viscous_nm_s, 1.0)?;
        non_negative(t, "upper_static_nm", self.upper_static_nm, 10.0)?;
        non_negative(t, "lower_static_nm", self.lower_static_nm, 10.0)?;
        positive(t, "lever_torque_nm", self.lever_torque_nm, 1000.0)?;
        positive(t, "lever_length_m", self.lever_length_m, 10.0)?;
        in_range(t, "lever_angle_deg", self.lever_angle_deg, 1.0, 89.0)?;
        Ok(())
    }
}

/// The disc brake actuator: `dM/dt = c31 (b(u) - M)`, `b(u) = gain u - offset` for
/// `u >= threshold`, else 0 (ERRATA, rig table). `u` is the PWM duty in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ActuatorParams {
    /// c31, inverse time constant of the brake torque (1/s): 20.37, i.e. a 49 ms lag.
    pub rate_per_s: f64,
    /// Slope of the duty-to-torque map (N m per unit duty): 15.24.
    pub gain_nm: f64,
    /// Offset of the duty-to-torque map (N m): 6.21.
    pub offset_nm: f64,
    /// Duty below which the brake produces no torque (dead zone): 0.415.
    pub threshold_duty: f64,
}

impl Default for ActuatorParams {
    fn default() -> Self {
        Self {
            rate_per_s: 20.37,
            gain_nm: 15.24,
            offset_nm: 6.21,
            threshold_duty: 0.415,
        }
    }
}

impl ActuatorParams {
    /// Static map `b(u)` (N m), with `u` clamped to `[0, 1]`; NaN counts as 0.
    pub fn static_torque_nm(&self, duty: f64) -> f64 {
        let u = if duty.is_nan() {
            0.0
        } else {
            duty.clamp(0.0, 1.0)
        };
        if u >= self.threshold_duty {
            (self.gain_nm * u - self.offset_nm).max(0.0)
        } else {
            0.0
        }
    }

    /// Largest brake torque, `b(1)` (N m): 9.03.
    pub fn max_torque_nm(&self) -> f64 {
        self.static_torque_nm(1.0)
    }

    fn validate(&self) -> Result<(), ConfigError> {
        let t = "actuator";
        positive(t, "rate_per_s", self.rate_per_s, 1e4)?;
        positive(t, "gain_nm", self.gain_nm, 1e3)?;
        non_negative(t, "offset_nm", self.offset_nm, 1e3)?;
        in_range(t, "threshold_duty", self.threshold_duty, 0.0, 1.0)?;
        Ok(())
    }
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
        self.rig.validate()?;
        self.actuator.validate()?;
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
            allowed: format!("(0, {max}]"),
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
            allowed: format!("[0, {max}]"),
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
            allowed: format!("[{lo}, {hi}]"),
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
