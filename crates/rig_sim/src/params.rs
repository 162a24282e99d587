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

/// An allowed range of a parameter: `[lo, hi]`, or `(lo, hi]` where the lower bound is
/// excluded. NaN and infinities are outside every range. `Display` prints it as the docs
/// write it, bounds in their shortest form ([`crate::fmt::number`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound (included).
    pub hi: f64,
    /// The lower bound is excluded.
    pub lo_open: bool,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: false,
        }
    }

    /// `(lo, hi]`.
    pub const fn above(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: true,
        }
    }

    /// `x` is finite and inside.
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite()
            && (if self.lo_open {
                x > self.lo
            } else {
                x >= self.lo
            })
            && x <= self.hi
    }

    /// `Ok` inside, else [`ConfigError::OutOfRange`] naming `key` (dotted, as written in
    /// the file), the value and the range.
    pub fn check(&self, key: &str, value: f64) -> Result<(), ConfigError> {
        if self.contains(value) {
            Ok(())
        } else {
            Err(ConfigError::OutOfRange {
                key: key.to_string(),
                value,
                allowed: self.to_string(),
            })
        }
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let open = if self.lo_open { "(" } else { "[" };
        write!(f, "{open}{}, {}]", number(self.lo), number(self.hi))
    }
}

/// The plausible range of every numeric key, each against the documented Inteco rig (ERRATA,
/// "The rig") and the LuGre sets of `lugre` (`RIG`, and `PUBLISHED` where it differs). The
/// same table, with the reasons, is in the schema comment of the `scenario` module and in
/// `scenarios/rig-default.toml`.
pub mod ranges {
    use super::Range;

    /// `upper_radius_m`, `lower_radius_m` (m): the rig's 0.0995 / 0.099, a factor 10 either side.
    pub const RADIUS_M: Range = Range::closed(0.01, 1.0);
    /// `upper_inertia_kg_m2`, `lower_inertia_kg_m2` (kg m^2): the rig's 7.53e-3 / 25.6e-3, a
    /// factor 40 to 130 either side.
    pub const INERTIA_KG_M2: Range = Range::closed(1e-4, 1.0);
    /// `upper_viscous_nm_s`, `lower_viscous_nm_s` (N m s): the rig's 1.2e-4 / 2.1e-4 times 50;
    /// 0 is a frictionless bearing, 0.01 costs 1.4 N m at 50 km/h (a sixth of the brake).
    pub const VISCOUS_NM_S: Range = Range::closed(0.0, 0.01);
    /// `upper_static_nm`, `lower_static_nm` (N m): the rig's 0.0032 / 0.0925 up to 1 N m (ten
    /// times M20, a ninth of the brake).
    pub const STATIC_NM: Range = Range::closed(0.0, 1.0);
    /// `lever_torque_nm` (N m): the rig's 19.62, a factor 10 either side.
    pub const LEVER_TORQUE_NM: Range = Range::closed(2.0, 200.0);
    /// `lever_length_m` (m): the rig's 0.37, a factor 7 below and 5 above.
    pub const LEVER_LENGTH_M: Range = Range::closed(0.05, 2.0);
    /// `lever_angle_deg` (degrees): the rig's 65.61; Eq. (8) degenerates at 0 and 90 (and the
    /// grippiest road needs `tan phi` above its friction, checked with the road).
    pub const LEVER_ANGLE_DEG: Range = Range::closed(1.0, 89.0);
    /// `rate_per_s` (1/s): the rig's 20.37 (a 49 ms lag); lags from 0.1 ms (an
    /// instantaneous brake, as `examples/road_change_study.rs` uses) to 1 s.
    pub const ACTUATOR_RATE_PER_S: Range = Range::closed(1.0, 1e4);
    /// `gain_nm` (N m per unit duty): the rig's 15.24, a factor 10 either side.
    pub const ACTUATOR_GAIN_NM: Range = Range::closed(1.5, 150.0);
    /// `offset_nm` (N m): the rig's 6.21 up to a factor 10 (and below `gain_nm`, so that full
    /// duty brakes).
    pub const ACTUATOR_OFFSET_NM: Range = Range::closed(0.0, 60.0);
    /// `threshold_duty`: a PWM duty (the rig's 0.415).
    pub const THRESHOLD_DUTY: Range = Range::closed(0.0, 1.0);
    /// `encoder_counts_per_rev`: the rig's 4096, a factor 16 below and 256 above.
    pub const ENCODER_COUNTS_PER_REV: Range = Range::closed(256.0, 1_048_576.0);
    /// `motor_max_accel_rad_s2` (rad/s^2): the rig's 100, a factor 100 either side.
    pub const MOTOR_MAX_ACCEL_RAD_S2: Range = Range::closed(1.0, 1e4);
    /// `sigma0_per_m` (1/m): the rig's 56.2 (40 published); small-slip slopes `sigma0 L / 2`
    /// from 0.125 to 1250 per unit slip.
    pub const SIGMA0_PER_M: Range = Range::closed(1.0, 1e4);
    /// `sigma1_s_per_m` (s/m): up to ten times the published 4.95 (the rig's 0.59); 0 is no
    /// bristle damping.
    pub const SIGMA1_S_PER_M: Range = Range::closed(0.0, 50.0);
    /// `sigma2_s_per_m` (s/m): up to 50 times the published 0.0018 (the rig's 2.2e-4): at most
    /// 1.4 more friction at 50 km/h of sliding.
    pub const SIGMA2_S_PER_M: Range = Range::closed(0.0, 0.1);
    /// `mu_coulomb`, `mu_static`: the rig's 0.06 / 0.108 and the published 0.5 / 0.9 (divided
    /// by alpha on the road); `mu_static >= mu_coulomb`.
    pub const MU: Range = Range::closed(0.01, 2.0);
    /// `stribeck_speed_m_s` (m/s): the published 12.5, from 0.01 to 100.
    pub const STRIBECK_SPEED_M_S: Range = Range::closed(0.01, 100.0);
    /// `stribeck_exponent`: the published 0.5, a factor 5 below and 10 above.
    pub const STRIBECK_EXPONENT: Range = Range::closed(0.1, 5.0);
    /// `patch_length_m` (m): the published 0.25, from 1 cm to 1 m.
    pub const PATCH_LENGTH_M: Range = Range::closed(0.01, 1.0);
    /// `brake_torque_std_nm` (N m): 0 (off) up to 1 N m, a ninth of the brake's largest torque.
    pub const BRAKE_TORQUE_STD_NM: Range = Range::closed(0.0, 1.0);
    /// `encoder_angle_std_rad` (rad): 0 (off) up to 0.01 rad, 6.5 counts of the rig's
    /// 4096-count encoder (one count is 1.53e-3 rad).
    pub const ENCODER_ANGLE_STD_RAD: Range = Range::closed(0.0, 0.01);
    /// `period_s` (s): the vendor's 1 ms loop, 100 times finer (the work budget of `rig_loop`
    /// bounds the cost) to 10 times coarser.
    pub const PERIOD_S: Range = Range::closed(1e-5, 0.01);
    /// `substeps`: the accuracy knob (2 is converged to 1e-5, see the convergence test); the
    /// work budget of `rig_loop` bounds the cost.
    pub const SUBSTEPS: Range = Range::closed(1.0, 1000.0);

    /// `road.initial_alpha`, `road.changes[].alpha`, `estimator.initial_alpha`: `lugre`'s
    /// road parameter range, from very grippy (0.05) to twice frozen (2); the grippiest road
    /// is also limited by the lever (`Scenario::validate`).
    pub const ALPHA: Range = Range::closed(lugre::ALPHA_MIN, lugre::ALPHA_MAX);
    /// `road.changes[].at_time_s` (s): within the longest time limit.
    pub const AT_TIME_S: Range = Range::closed(0.0, 600.0);
    /// `road.changes[].at_distance_m` (m): within the longest run (600 s at 200 km/h is
    /// 33.3 km).
    pub const AT_DISTANCE_M: Range = Range::closed(0.0, 40_000.0);
    /// `initial_speed_kmh` (km/h): above the stop speed, up to 200 (the rig runs to 64 km/h;
    /// the controller's envelope refuses more than 143).
    pub const INITIAL_SPEED_KMH_MAX: f64 = 200.0;
    /// `stop.speed_kmh` (km/h): from walking pace to the largest initial speed.
    pub const STOP_SPEED_KMH: Range = Range::closed(0.5, 200.0);
    /// `stop.time_limit_s` (s): up to 10 minutes.
    pub const TIME_LIMIT_S: Range = Range::above(0.0, 600.0);
    /// `stop.locked_for_s` (s): within the longest time limit.
    pub const LOCKED_FOR_S: Range = Range::closed(0.0, 600.0);
    /// Driven free rolling before brake onset (s): up to 10 s (a rig spins up for seconds).
    pub const FREE_ROLLING_S: Range = Range::closed(0.0, 10.0);
}

/// The numeric keys of `[rig]` (of `[plant.rig]` and `[estimator.rig]`), with their values
/// in `r` and their ranges.
fn rig_fields(r: &RigParams) -> [(&'static str, f64, Range); 11] {
    [
        ("upper_radius_m", r.upper_radius_m, ranges::RADIUS_M),
        ("lower_radius_m", r.lower_radius_m, ranges::RADIUS_M),
        (
            "upper_inertia_kg_m2",
            r.upper_inertia_kg_m2,
            ranges::INERTIA_KG_M2,
        ),
        (
            "lower_inertia_kg_m2",
            r.lower_inertia_kg_m2,
            ranges::INERTIA_KG_M2,
        ),
        (
            "upper_viscous_nm_s",
            r.upper_viscous_nm_s,
            ranges::VISCOUS_NM_S,
        ),
        (
            "lower_viscous_nm_s",
            r.lower_viscous_nm_s,
            ranges::VISCOUS_NM_S,
        ),
        ("upper_static_nm", r.upper_static_nm, ranges::STATIC_NM),
        ("lower_static_nm", r.lower_static_nm, ranges::STATIC_NM),
        (
            "lever_torque_nm",
            r.lever_torque_nm,
            ranges::LEVER_TORQUE_NM,
        ),
        ("lever_length_m", r.lever_length_m, ranges::LEVER_LENGTH_M),
        (
            "lever_angle_deg",
            r.lever_angle_deg,
            ranges::LEVER_ANGLE_DEG,
        ),
    ]
}

/// Every numeric key of a plant parameter file (dotted, as in the file: `rig.lever_length_m`,
/// `period_s`), with its value in `p` and its range.
fn plant_fields(p: &PlantParams) -> Vec<(String, f64, Range)> {
    let a = &p.actuator;
    let l = &p.friction.lugre;
    let table = |t: &str, fields: &[(&'static str, f64, Range)]| {
        fields
            .iter()
            .map(|(k, v, r)| (format!("{t}.{k}"), *v, *r))
            .collect::<Vec<_>>()
    };
    let mut out = vec![
        ("period_s".to_string(), p.period_s, ranges::PERIOD_S),
        (
            "substeps".to_string(),
            f64::from(p.substeps),
            ranges::SUBSTEPS,
        ),
    ];
    out.extend(table("rig", &rig_fields(&p.rig)));
    out.extend(table(
        "actuator",
        &[
            ("rate_per_s", a.rate_per_s, ranges::ACTUATOR_RATE_PER_S),
            ("gain_nm", a.gain_nm, ranges::ACTUATOR_GAIN_NM),
            ("offset_nm", a.offset_nm, ranges::ACTUATOR_OFFSET_NM),
            ("threshold_duty", a.threshold_duty, ranges::THRESHOLD_DUTY),
        ],
    ));
    out.extend(table(
        "sensors",
        &[
            (
                "encoder_counts_per_rev",
                f64::from(p.sensors.encoder_counts_per_rev),
                ranges::ENCODER_COUNTS_PER_REV,
            ),
            (
                "motor_max_accel_rad_s2",
                p.sensors.motor_max_accel_rad_s2,
                ranges::MOTOR_MAX_ACCEL_RAD_S2,
            ),
        ],
    ));
    out.extend(table(
        "friction.lugre",
        &[
            ("sigma0_per_m", l.sigma0_per_m, ranges::SIGMA0_PER_M),
            ("sigma1_s_per_m", l.sigma1_s_per_m, ranges::SIGMA1_S_PER_M),
            ("sigma2_s_per_m", l.sigma2_s_per_m, ranges::SIGMA2_S_PER_M),
            ("mu_coulomb", l.mu_coulomb, ranges::MU),
            ("mu_static", l.mu_static, ranges::MU),
            (
                "stribeck_speed_m_s",
                l.stribeck_speed_m_s,
                ranges::STRIBECK_SPEED_M_S,
            ),
            (
                "stribeck_exponent",
                l.stribeck_exponent,
                ranges::STRIBECK_EXPONENT,
            ),
            ("patch_length_m", l.patch_length_m, ranges::PATCH_LENGTH_M),
        ],
    ));
    out.extend(table(
        "noise",
        &[
            (
                "brake_torque_std_nm",
                p.noise.brake_torque_std_nm,
                ranges::BRAKE_TORQUE_STD_NM,
            ),
            (
                "encoder_angle_std_rad",
                p.noise.encoder_angle_std_rad,
                ranges::ENCODER_ANGLE_STD_RAD,
            ),
        ],
    ));
    out
}

/// The allowed range of every numeric key of a plant parameter file (`[plant]` of a
/// scenario), dotted as in the file (`rig.lever_length_m`, `period_s`); `noise.seed` takes
/// any integer and is not listed.
pub fn plant_ranges() -> Vec<(String, Range)> {
    plant_fields(&PlantParams::default())
        .into_iter()
        .map(|(k, _, r)| (k, r))
        .collect()
}

/// Range checks of a rig's mechanics, keys prefixed with `table` (`plant.rig`,
/// `estimator.rig`, or `rig` in a plant parameter file): the same checks for the plant and
/// for the estimator's own model of the rig.
pub fn validate_rig(r: &RigParams, table: &str) -> Result<(), ConfigError> {
    for (field, value, range) in rig_fields(r) {
        range.check(&key(table, field), value)?;
    }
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

/// Optional seeded noise. Off by default (all standard deviations 0), and then no random
/// number is drawn at all, so a run without noise is bit-identical whatever the seed.
///
/// The two sources draw from their own generators, both seeded from `seed` (the encoder's
/// from `seed ^` [`ENCODER_NOISE_STREAM`]), so turning one on never changes the other's
/// sequence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseParams {
    /// Seed of the simulator's random generators.
    pub seed: u64,
    /// Standard deviation of white noise added to the brake torque capacity each tick (N m).
    pub brake_torque_std_nm: f64,
    /// Encoder noise: the standard deviation (rad) of white Gaussian noise added to each
    /// wheel's true angle before it is quantized into counts, drawn anew for each wheel at
    /// the end of every tick (upper wheel first). The counts are `floor((theta + n) cpr /
    /// 2 pi)`, so a standard deviation of a fraction of a count (1.53e-3 rad on the rig's
    /// 4096-count encoder) makes the count jitter by one around its edges, and more makes it
    /// jump by several, backwards too. The differenced speeds of the measurement carry the
    /// same noise; the truth (`Truth::*_angle_rad`) does not. 0 (default): exact
    /// quantization, no draw.
    pub encoder_angle_std_rad: f64,
}

/// Mixed into [`NoiseParams::seed`] for the encoder noise's generator (ASCII "ENCODER1").
pub const ENCODER_NOISE_STREAM: u64 = 0x454E_434F_4445_5231;

impl Default for NoiseParams {
    fn default() -> Self {
        Self {
            seed: 1,
            brake_torque_std_nm: 0.0,
            encoder_angle_std_rad: 0.0,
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
    /// Check every field against its range ([`plant_ranges`]) and the relations between
    /// fields; keys in messages are prefixed with `table` (`plant` in a scenario, empty in a
    /// plant parameter file). The lever's coupling with the road is checked with the
    /// scenario (`Scenario::validate`).
    pub fn validate(&self, table: &str) -> Result<(), ConfigError> {
        for (field, value, range) in plant_fields(self) {
            range.check(&key(table, &field), value)?;
        }
        let l = &self.friction.lugre;
        if l.mu_static < l.mu_coulomb {
            return Err(ConfigError::Invalid {
                key: key(table, "friction.lugre.mu_static"),
                message: format!(
                    "{} is below mu_coulomb = {}: need mu_static >= mu_coulomb",
                    number(l.mu_static),
                    number(l.mu_coulomb)
                ),
            });
        }
        let a = &self.actuator;
        if a.max_torque_nm() <= 0.0 {
            return Err(ConfigError::Invalid {
                key: key(table, "actuator.offset_nm"),
                message: format!(
                    "{} with gain_nm = {} and threshold_duty = {}: the brake never produces \
                     torque (need gain_nm - offset_nm > 0)",
                    number(a.offset_nm),
                    number(a.gain_nm),
                    number(a.threshold_duty)
                ),
            });
        }
        // the ranges above are inside the LuGre crate's own conditions
        l.validate().map_err(|e| ConfigError::Friction {
            message: e.to_string(),
        })
    }
}

pub(crate) fn key(table: &str, field: &str) -> String {
    if table.is_empty() {
        field.to_string()
    } else {
        format!("{table}.{field}")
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
        p.validate("plant").unwrap();
    }

    #[test]
    fn ranges_name_the_key_the_value_and_the_range() {
        let mut p = PlantParams::default();
        p.friction.lugre.sigma2_s_per_m = 1e300;
        let err = p.validate("plant").unwrap_err().to_string();
        assert_eq!(
            err,
            "plant.friction.lugre.sigma2_s_per_m = 1e300: outside the allowed range [0, 0.1]"
        );
        let mut p = PlantParams::default();
        p.rig.lever_length_m = 5e-324;
        let err = p.validate("").unwrap_err().to_string();
        assert_eq!(
            err,
            "rig.lever_length_m = 5e-324: outside the allowed range [0.05, 2]"
        );
        let mut p = PlantParams::default();
        p.friction.lugre.mu_static = 0.05;
        let err = p.validate("plant").unwrap_err().to_string();
        assert!(
            err.starts_with("plant.friction.lugre.mu_static: 0.05 is below"),
            "{err}"
        );
        let mut p = PlantParams::default();
        p.actuator.offset_nm = 20.0;
        let err = p.validate("plant").unwrap_err().to_string();
        assert!(
            err.starts_with("plant.actuator.offset_nm: 20 with gain_nm"),
            "{err}"
        );
        assert_eq!(Range::above(0.0, 600.0).to_string(), "(0, 600]");
        assert!(!Range::above(0.0, 1.0).contains(0.0) && Range::closed(0.0, 1.0).contains(0.0));
        assert!(!Range::closed(0.0, 1.0).contains(f64::NAN));
    }

    #[test]
    fn every_range_holds_the_documented_rig() {
        let p = PlantParams::default();
        for ((key, value, range), (key2, range2)) in
            plant_fields(&p).into_iter().zip(plant_ranges())
        {
            assert!(range.contains(value), "{key} = {value} outside {range}");
            assert_eq!((key, range), (key2, range2));
        }
        assert_eq!(plant_ranges().len(), 29);
    }
}
