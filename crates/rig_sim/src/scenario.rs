//! Scenarios: initial speed, road profile, stop conditions and the plant's parameters.
//!
//! ## TOML schema (every key optional unless marked; unknown keys are rejected)
//!
//! Each number has an allowed range, checked by [`Scenario::validate`] (errors name the key
//! as written, the value and the range); the ranges are plausible for a rig like the
//! documented Inteco one (ERRATA, "The rig"), most a factor of about 10 around its figures
//! (the reasons below, and in [`crate::ranges`]). The values shown are the defaults.
//!
//! ```toml
//! name = "my-run"                 # label for reports (default: the file stem)
//! initial_speed_kmh = 50.0        # road speed at brake onset (km/h), (stop.speed_kmh, 200]
//! free_rolling_s = 0.0            # driven free rolling before brake onset (s), [0, 10]:
//!                                 # the motor holds the road wheel at initial_speed_kmh,
//!                                 # no brake request (the controller can calibrate the
//!                                 # wheels' radius ratio); road changes count from onset
//! rig_file = "my_rig.toml"        # optional plant parameter file (the [plant] keys below,
//!                                 # without "plant."), relative to this file; excludes [plant]
//! controller = "gs"               # optional, for the application: the controller to run:
//!                                 # "gs" (gain-scheduled LPV), "oracle", "lqr-fixed", "pi",
//!                                 # "bang-bang" or "none"; the simulator does not read it
//!
//! [road]                          # required
//! initial_alpha = 0.5             # required, [0.05, 2]; the grippiest road (smallest
//!                                 # alpha) must also suit the lever of Eq. (8):
//!                                 # mu_static / alpha + sigma2 v0 <= 0.9 tan(phi), so
//!                                 # alpha >= 0.0545 with the documented rig from 50 km/h
//!                                 # (0.05 needs lever_angle_deg >= 67.38)
//! transition = "blend"            # optional: "blend" (default, alpha blends while the
//!                                 # boundary crosses the patch, ERRATA 15) or "step"
//! [[road.changes]]                # zero or more; each at its own trigger, applied in the
//!                                 # order they occur (time and distance triggers may mix;
//!                                 # changes of one kind in order)
//! at_time_s = 0.5                 # after brake onset (s), [0, 600] ... or
//!                                 # at_distance_m (m of road surface), [0, 40000]
//! alpha = 1.0                     # [0.05, 2], and suiting the lever (initial_alpha)
//!
//! [stop]
//! speed_kmh = 10.0                # stop when r2 w2 falls below (km/h), [0.5, 200]
//!                                 # (and below initial_speed_kmh)
//! time_limit_s = 10.0             # (0, 600]
//! locked_for_s = 0.5              # optional: stop after this long locked (s), [0, 600]
//!
//! [plant]                         # overrides of the documented rig (see PlantParams)
//! period_s = 0.001                # control period T (s), [0.00001, 0.01]
//! substeps = 2                    # integration sub-steps per tick, [1, 1000]
//! [plant.rig]
//! upper_radius_m = 0.0995         # r1 (m), [0.01, 1]
//! lower_radius_m = 0.099          # r2 (m), [0.01, 1]
//! upper_inertia_kg_m2 = 7.53e-3   # J1 (kg m^2), [0.0001, 1]
//! lower_inertia_kg_m2 = 25.60e-3  # J2 (kg m^2), [0.0001, 1]
//! upper_viscous_nm_s = 1.1874e-4  # d1 (N m s), [0, 0.01]
//! lower_viscous_nm_s = 2.1468e-4  # d2 (N m s), [0, 0.01]
//! upper_static_nm = 0.0032        # M10 (N m), [0, 1]
//! lower_static_nm = 0.0925        # M20 (N m), [0, 1]
//! lever_torque_nm = 19.62         # Mg (N m), [2, 200]
//! lever_length_m = 0.370          # L of Eq. (8) (m), [0.05, 2]
//! lever_angle_deg = 65.61         # phi of Eq. (8) (degrees), [1, 89]
//! [plant.actuator]
//! rate_per_s = 20.37              # c31 (1/s), [1, 10000]
//! gain_nm = 15.24                 # b(u) = gain u - offset (N m), [1.5, 150]
//! offset_nm = 6.21                # (N m), [0, 60], and below gain_nm
//! threshold_duty = 0.415          # dead zone, [0, 1]
//! [plant.sensors]
//! encoder_counts_per_rev = 4096   # [256, 1048576]
//! motor_max_accel_rad_s2 = 100.0  # (rad/s^2), [1, 10000]
//! [plant.friction]
//! model = "average-lumped"        # or "point-contact"
//! [plant.friction.lugre]
//! sigma0_per_m = 56.2             # (1/m), [1, 10000]
//! sigma1_s_per_m = 0.59285426     # (s/m), [0, 50]
//! sigma2_s_per_m = 0.00021564     # (s/m), [0, 0.1]
//! mu_coulomb = 0.0599             # [0.01, 2]
//! mu_static = 0.10782             # [0.01, 2], and >= mu_coulomb
//! stribeck_speed_m_s = 12.5       # (m/s), [0.01, 100]
//! stribeck_exponent = 0.5         # [0.1, 5]
//! patch_length_m = 0.25           # contact patch of Eq. (4) (m), [0.01, 1]
//! [plant.noise]
//! seed = 1                        # any integer in [0, 2^63)
//! brake_torque_std_nm = 0.0       # (N m), [0, 1]
//! encoder_angle_std_rad = 0.0     # (rad), [0, 0.01]: Gaussian angle noise before the
//!                                 # encoders' quantization (NoiseParams)
//!
//! [[faults]]                      # zero or more plant faults (crate::faults): kind,
//! kind = "brake-fraction"         # start after brake onset (s) [0, 600], optional
//! at_time_s = 0.5                 # duration_s (0, 600] (default: to the end), and the
//! fraction = 0.5                  # kind's parameters; see the table below
//!
//! [estimator]                     # optional, for the application: overrides of the road
//! initial_alpha = 0.3             # estimator's parameters, kept as an opaque table (the
//! measurement = "both"            # simulator does not read it; the application validates
//! model = "average-lumped"        # the keys). Expected: initial_alpha ([0.05, 2]),
//! period_s = 0.001                # measurement = "both" | "upper", model =
//! encoder_counts_per_rev = 4096   # "average-lumped" | "point-contact", period_s and
//! [estimator.rig]                 # encoder_counts_per_rev (the ranges of [plant]'s), and
//! upper_inertia_kg_m2 = 7.53e-3   # [estimator.rig]: the estimator's own rig model, the
//! lower_inertia_kg_m2 = 25.60e-3  # keys and ranges of [plant.rig], so that the
//!                                 # estimator's model can differ from the plant's
//! ```
//!
//! Why these ranges (the documented rig's figure, then the range):
//!
//! | key | rig | range | reason |
//! |---|---|---|---|
//! | `period_s` | 0.001 | [1e-5, 0.01] | the vendor's 1 ms loop, 100x finer (the run's work budget bounds the cost) to 10x coarser |
//! | `substeps` | 2 | [1, 1000] | the accuracy knob (2 is converged to 1e-5); the work budget bounds the cost |
//! | `rig.*_radius_m` | 0.0995, 0.099 | [0.01, 1] | a factor 10 either side |
//! | `rig.*_inertia_kg_m2` | 7.53e-3, 25.6e-3 | [1e-4, 1] | a factor 40 to 130 either side |
//! | `rig.*_viscous_nm_s` | 1.2e-4, 2.1e-4 | [0, 0.01] | frictionless to 50x (1.4 N m at 50 km/h, a sixth of the brake) |
//! | `rig.*_static_nm` | 0.0032, 0.0925 | [0, 1] | frictionless to 10x M20 (a ninth of the brake) |
//! | `rig.lever_torque_nm` | 19.62 | [2, 200] | a factor 10 either side (static normal force 5.8 to 580 N) |
//! | `rig.lever_length_m` | 0.37 | [0.05, 2] | a factor 7 below, 5 above |
//! | `rig.lever_angle_deg` | 65.61 | [1, 89] | Eq. (8) degenerates at 0 and 90 degrees; coupled with the grippiest road (below) |
//! | `actuator.rate_per_s` | 20.37 | [1, 10000] | brake lags from 0.1 ms (an instantaneous brake, as `examples/road_change_study.rs` uses) to 1 s (the rig's is 49 ms) |
//! | `actuator.gain_nm` | 15.24 | [1.5, 150] | a factor 10 either side |
//! | `actuator.offset_nm` | 6.21 | [0, 60] | none to 10x; below `gain_nm`, or the brake never brakes |
//! | `actuator.threshold_duty` | 0.415 | [0, 1] | a PWM duty |
//! | `sensors.encoder_counts_per_rev` | 4096 | [256, 1048576] | 16x coarser to 256x finer |
//! | `sensors.motor_max_accel_rad_s2` | 100 | [1, 10000] | a factor 100 either side |
//! | `friction.lugre.sigma0_per_m` | 56.2 (published 40) | [1, 10000] | small-slip slope `sigma0 L / 2` from 0.125 to 1250 |
//! | `friction.lugre.sigma1_s_per_m` | 0.593 (published 4.95) | [0, 50] | no damping to 10x the published set |
//! | `friction.lugre.sigma2_s_per_m` | 2.2e-4 (published 0.0018) | [0, 0.1] | none to 50x the published set (1.4 more mu sliding at 50 km/h) |
//! | `friction.lugre.mu_coulomb`, `mu_static` | 0.06, 0.108 (published 0.5, 0.9) | [0.01, 2] | friction levels from a sixth of the rig's to twice the published set's |
//! | `friction.lugre.stribeck_speed_m_s` | 12.5 | [0.01, 100] | |
//! | `friction.lugre.stribeck_exponent` | 0.5 | [0.1, 5] | a factor 5 below, 10 above |
//! | `friction.lugre.patch_length_m` | 0.25 | [0.01, 1] | 1 cm to 1 m (the wheel's circumference is 0.62 m) |
//! | `noise.brake_torque_std_nm` | 0 | [0, 1] | up to a ninth of the brake's 9.03 N m |
//! | `noise.encoder_angle_std_rad` | 0 | [0, 0.01] | up to 6.5 counts of the 4096-count encoder |
//! | `initial_speed_kmh` | 50 | (stop.speed_kmh, 200] | the rig runs to 64 km/h; the controller's envelope refuses above 143 |
//! | `free_rolling_s` | 0 | [0, 10] | seconds of spin-up, as on the rig |
//! | `stop.speed_kmh` | 10 | [0.5, 200] | walking pace up, below the initial speed |
//! | `stop.time_limit_s`, `stop.locked_for_s` | 10, none | (0, 600], [0, 600] | up to 10 minutes |
//! | `road.*alpha` | 0.11 / 0.5 / 1.0 | [0.05, 2] | `lugre`'s range: very grippy to twice frozen; the grippiest road also needs `mu_static / alpha + sigma2 v0 <= 0.9 tan(phi)` (the lever of Eq. 8), `alpha >= 0.0545` on the documented rig from 50 km/h |
//! | `road.changes[].at_time_s` | 0.5 | [0, 600] | within the longest time limit |
//! | `road.changes[].at_distance_m` | | [0, 40000] | within the longest run (600 s at 200 km/h is 33.3 km) |
//! | `faults[].at_time_s` | | [0, 600] | within the longest time limit |
//! | `faults[].duration_s` | | (0, 600] | up to the longest time limit |
//! | `faults[].lag_factor` (`actuator-slow`) | 1 | [1, 20] | the 49 ms lag up to about 1 s, the slowest `actuator.rate_per_s` allows |
//! | `faults[].fraction` (`brake-fraction`) | 1 | [0, 1] | none of the brake's torque to all of it |
//! | `faults[].torque_nm` (`road-wheel-standstill`) | 0 | (0, 10] | up to about the brake's 9.03 N m |
//! | `faults[].offset_counts`, `offset_rad` (`encoder-bias`) | 0 | [-1048576, 1048576], [-2 pi, 2 pi] | up to one revolution (of the finest encoder allowed) |
//! | `faults[].scale` (`encoder-scale`) | 1 | [0.25, 4] | X1 read as X4, and back |
//!
//! The fault kinds (`actuator-stuck`, `actuator-slow`, `brake-fraction`,
//! `road-wheel-standstill`, `encoder-bias`, `encoder-scale`, `encoder-stopped`), their
//! parameters and when they act: [`crate::faults`]. The simulator applies the plant-side
//! ones ([`Scenario::simulator`], [`Scenario::plant_faults`]); the encoder faults act between
//! the rig and the controller (the `rig_loop` crate's links, built from the same entries).
//!
//! `controller` and `estimator` are carried through parsing and serialization unchanged
//! (omitted when absent); everything else is validated by [`Scenario::validate`].
//!
//! Time 0 is brake onset: the run starts from the free-rolling equilibrium at
//! `initial_speed_kmh`, and the drive motor is released. With `free_rolling_s` the run
//! starts that long before onset, the drive motor holding the road wheel at the initial
//! speed (the application's driver, `rig_loop::BrakeSchedule`); road-change times and
//! distances count from onset (the simulator holds the road's clock while it is driven).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ConfigError;
use crate::faults::{FaultSpec, PlantFault, validate_all};
use crate::fmt::toml_error;
use crate::params::{PlantParams, Range, ranges};
use crate::road::RoadProfile;
use crate::sim::{InitialState, Simulator, StopConditions};

/// Names of the built-in scenarios.
pub const BUILTIN_SCENARIOS: [&str; 5] = ["dry", "wet", "frozen", "wet-to-frozen", "frozen-to-wet"];

/// Stop conditions as written in a scenario (km/h at the interface).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StopSpec {
    /// Stop speed of the road surface (km/h). Default 10.
    pub speed_kmh: f64,
    /// Time limit (s). Default 10.
    pub time_limit_s: f64,
    /// Stop after the wheel has been locked this long (s). Default: never.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub locked_for_s: Option<f64>,
}

impl Default for StopSpec {
    fn default() -> Self {
        Self {
            speed_kmh: 10.0,
            time_limit_s: 10.0,
            locked_for_s: None,
        }
    }
}

/// A braking scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Label.
    #[serde(default)]
    pub name: String,
    /// Road speed at brake onset (km/h). Default 50.
    #[serde(default = "default_speed_kmh")]
    pub initial_speed_kmh: f64,
    /// Driven free rolling before brake onset (s), for the driver (`rig_loop`). Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub free_rolling_s: f64,
    /// Road parameter along the run.
    pub road: RoadProfile,
    /// Stop conditions.
    #[serde(default)]
    pub stop: StopSpec,
    /// Optional plant parameter file, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rig_file: Option<String>,
    /// The plant's parameters (defaults: the documented rig).
    #[serde(default)]
    pub plant: PlantParams,
    /// Controller to use for this scenario, interpreted (and validated) by the application:
    /// `gs`, `oracle`, `lqr-fixed`, `pi`, `bang-bang` or `none`. Not read by the simulator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<String>,
    /// Estimator-parameter overrides, an opaque table interpreted by the application (keys
    /// such as `initial_alpha`, `measurement`, `model` and a `rig` sub-table for the
    /// estimator's own rig model; see the module docs). Not read by the simulator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<toml::Table>,
    /// Plant faults (`[[faults]]`, [`crate::faults`]); empty for a sound rig.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultSpec>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn default_speed_kmh() -> f64 {
    50.0
}

impl Scenario {
    /// A scenario with the documented rig at 50 km/h.
    pub fn new(name: &str, road: RoadProfile) -> Self {
        Self {
            name: name.to_string(),
            initial_speed_kmh: default_speed_kmh(),
            free_rolling_s: 0.0,
            road,
            stop: StopSpec::default(),
            rig_file: None,
            plant: PlantParams::default(),
            controller: None,
            estimator: None,
            faults: Vec::new(),
        }
    }

    /// Built-in scenarios: `dry`, `wet`, `frozen` (uniform roads, alpha 0.11 / 0.5 / 1.0),
    /// `wet-to-frozen` (alpha 0.5 -> 1.0 at 0.5 s after brake onset, the paper's Figs. 6-7)
    /// and `frozen-to-wet` (1.0 -> 0.5 at 0.5 s). All start at 50 km/h and stop at 10 km/h.
    pub fn builtin(name: &str) -> Option<Self> {
        let road = match name {
            "dry" => RoadProfile::constant(0.11),
            "wet" => RoadProfile::constant(0.5),
            "frozen" => RoadProfile::constant(1.0),
            "wet-to-frozen" => RoadProfile::step_at_time(0.5, 0.5, 1.0),
            "frozen-to-wet" => RoadProfile::step_at_time(1.0, 0.5, 0.5),
            _ => return None,
        };
        Some(Self::new(name, road))
    }

    /// A built-in name, or else a path to a TOML file.
    pub fn resolve(name_or_path: &str) -> Result<Self, ConfigError> {
        if let Some(s) = Self::builtin(name_or_path) {
            return Ok(s);
        }
        let path = Path::new(name_or_path);
        if path.extension().is_some_and(|e| e == "toml") || path.exists() {
            Self::from_file(path)
        } else {
            Err(ConfigError::UnknownScenario {
                name: name_or_path.to_string(),
            })
        }
    }

    /// Read, parse and validate a scenario file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = read(path)?;
        let mut s = Self::from_toml_str(&text, &path.display().to_string(), false)?;
        if let Some(rig_file) = s.rig_file.clone() {
            let rig_path = path.parent().unwrap_or(Path::new(".")).join(&rig_file);
            let rig_text = read(&rig_path)?;
            s.plant = toml::from_str(&rig_text).map_err(|e| ConfigError::Toml {
                path: rig_path.display().to_string(),
                message: toml_error(&rig_text, &e),
            })?;
        }
        if s.name.is_empty() {
            s.name = path
                .file_stem()
                .map_or_else(|| "scenario".into(), |n| n.to_string_lossy().into_owned());
        }
        s.validate()?;
        Ok(s)
    }

    /// Parse (and, unless `rig_file` is set, validate) a scenario from TOML text.
    pub fn from_toml_str(text: &str, origin: &str, validate: bool) -> Result<Self, ConfigError> {
        let value: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Toml {
            path: origin.to_string(),
            message: toml_error(text, &e),
        })?;
        if value.contains_key("rig_file") && value.contains_key("plant") {
            return Err(ConfigError::Invalid {
                key: "rig_file".into(),
                message: "give either rig_file or a [plant] table, not both".into(),
            });
        }
        let s: Self = toml::from_str(text).map_err(|e| ConfigError::Toml {
            path: origin.to_string(),
            message: toml_error(text, &e),
        })?;
        if validate {
            s.validate()?;
        }
        Ok(s)
    }

    /// Check every value against its range ([`crate::ranges`]), naming the key as written:
    /// `plant.rig.lever_length_m` in a scenario's `[plant]` table, `rig.lever_length_m` with
    /// the file's name for a `rig_file`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.road.validate("road")?;
        validate_all(&self.faults)?;
        ranges::STOP_SPEED_KMH.check("stop.speed_kmh", self.stop.speed_kmh)?;
        Range::above(self.stop.speed_kmh, ranges::INITIAL_SPEED_KMH_MAX)
            .check("initial_speed_kmh", self.initial_speed_kmh)
            .map_err(|e| match e {
                ConfigError::OutOfRange {
                    key,
                    value,
                    allowed,
                } => ConfigError::OutOfRange {
                    key,
                    value,
                    allowed: format!("{allowed} (above stop.speed_kmh)"),
                },
                other => other,
            })?;
        ranges::TIME_LIMIT_S.check("stop.time_limit_s", self.stop.time_limit_s)?;
        ranges::FREE_ROLLING_S.check("free_rolling_s", self.free_rolling_s)?;
        if let Some(t) = self.stop.locked_for_s {
            ranges::LOCKED_FOR_S.check("stop.locked_for_s", t)?;
        }
        match &self.rig_file {
            Some(file) => self.plant.validate("").map_err(|e| ConfigError::RigFile {
                path: file.clone(),
                error: Box::new(e),
            })?,
            None => self.plant.validate("plant")?,
        }
        self.check_lever()
    }

    /// The lever of Eq. (8) away from its singularity on the grippiest road.
    ///
    /// Eq. (8): `F_n L (sin phi - mu cos phi) = Mg + tau`. The largest steady friction on
    /// the grippiest road is the sliding limit `mu_s / alpha + sigma2 v_rel`, with `v_rel` at
    /// most the initial speed (ERRATA 1); the denominator must keep at least 10% of `sin phi`
    /// there, so `mu <= 0.9 tan phi`. With the documented rig from 50 km/h that is
    /// `alpha >= 0.0545`: the lower end of alpha's range, 0.05, needs a steeper lever.
    fn check_lever(&self) -> Result<(), ConfigError> {
        let (road_key, alpha) = self.road.grippiest("road");
        let lugre = &self.plant.friction.lugre;
        let viscous = lugre.sigma2_s_per_m * self.initial_speed_m_s();
        let mu_needed = lugre.mu_static / alpha + viscous;
        let (s, c) = self.plant.rig.lever_sin_cos();
        if s - mu_needed * c >= 0.1 * s {
            return Ok(());
        }
        let mu_taken = 0.9 * s / c;
        let alpha_min = if mu_taken > viscous {
            crate::round_sig(lugre.mu_static / (mu_taken - viscous), 3, f64::ceil)
        } else {
            f64::INFINITY
        };
        let angle_min_deg = crate::round_sig((mu_needed / 0.9).atan().to_degrees(), 4, f64::ceil);
        let (lever_key, mu_static_key) = match &self.rig_file {
            Some(file) => (
                format!("rig.lever_angle_deg (in {file})"),
                format!("friction.lugre.mu_static (in {file})"),
            ),
            None => (
                "plant.rig.lever_angle_deg".to_string(),
                "plant.friction.lugre.mu_static".to_string(),
            ),
        };
        Err(ConfigError::LeverSingular {
            road_key,
            alpha,
            mu_needed,
            lever_key,
            angle_deg: self.plant.rig.lever_angle_deg,
            mu_static_key,
            alpha_min,
            angle_min_deg,
        })
    }

    /// Road speed at brake onset (m/s).
    pub fn initial_speed_m_s(&self) -> f64 {
        self.initial_speed_kmh / 3.6
    }

    /// A simulator at brake onset: the free-rolling equilibrium at the initial speed, with
    /// the scenario's plant faults.
    pub fn simulator(&self) -> Simulator {
        self.simulator_until(self.stop_conditions())
    }

    /// [`Scenario::simulator`] with these stop conditions.
    pub fn simulator_until(&self, stop: StopConditions) -> Simulator {
        Simulator::new(
            self.plant,
            &self.road,
            InitialState::FreeRolling {
                road_speed_m_s: self.initial_speed_m_s(),
            },
            stop,
        )
        .with_faults(self.plant_faults())
    }

    /// The plant-side faults of `[[faults]]` (actuator, brake, road wheel), with their ticks
    /// at the plant's control period from brake onset ([`Scenario::onset_tick`]); the
    /// encoder faults are left to the link.
    pub fn plant_faults(&self) -> Vec<PlantFault> {
        self.faults
            .iter()
            .filter_map(|f| f.plant_fault(self.plant.period_s, self.onset_tick()))
            .collect()
    }

    /// The ticks of free rolling before brake onset: `round(free_rolling_s / T)` (the
    /// driver's pre-roll, `rig_loop::RunOptions`); fault times count from there.
    pub fn onset_tick(&self) -> u64 {
        (self.free_rolling_s / self.plant.period_s).round() as u64
    }

    /// The simulator's stop conditions.
    pub fn stop_conditions(&self) -> StopConditions {
        StopConditions {
            stop_speed_m_s: self.stop.speed_kmh / 3.6,
            time_limit_s: self.stop.time_limit_s,
            locked_for_s: self.stop.locked_for_s,
        }
    }
}

fn read(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_are_valid() {
        for name in BUILTIN_SCENARIOS {
            Scenario::builtin(name).unwrap().validate().unwrap();
        }
        assert!(Scenario::builtin("gravel").is_none());
    }

    #[test]
    fn partial_plant_override_keeps_defaults() {
        let s = Scenario::from_toml_str(
            "[road]\ninitial_alpha = 0.5\n[plant.rig]\nupper_inertia_kg_m2 = 0.008\n",
            "t",
            true,
        )
        .unwrap();
        assert_eq!(s.plant.rig.upper_inertia_kg_m2, 0.008);
        assert_eq!(s.plant.rig.lower_inertia_kg_m2, 25.60e-3);
        assert_eq!(s.initial_speed_kmh, 50.0);
        assert_eq!((s.controller, s.estimator), (None, None));
    }

    #[test]
    fn controller_and_estimator_tables_are_kept() {
        let text = "controller = \"pi\"\n[road]\ninitial_alpha = 0.5\n\
                    [estimator]\ninitial_alpha = 0.3\nmeasurement = \"upper\"\n\
                    [estimator.rig]\nupper_inertia_kg_m2 = 0.008\n";
        let s = Scenario::from_toml_str(text, "t", true).unwrap();
        assert_eq!(s.controller.as_deref(), Some("pi"));
        let est = s.estimator.as_ref().unwrap();
        assert_eq!(est["initial_alpha"].as_float(), Some(0.3));
        assert_eq!(est["measurement"].as_str(), Some("upper"));
        assert_eq!(est["rig"]["upper_inertia_kg_m2"].as_float(), Some(0.008));
        // the plant is untouched by the estimator's rig
        assert_eq!(s.plant.rig.upper_inertia_kg_m2, 7.53e-3);
        // round trip through TOML
        let back = Scenario::from_toml_str(&toml::to_string(&s).unwrap(), "t", true).unwrap();
        assert_eq!(back, s);
        // absent keys are omitted, and unknown top-level keys are still rejected
        let plain = toml::to_string(&Scenario::builtin("wet").unwrap()).unwrap();
        assert!(
            !plain.contains("controller") && !plain.contains("estimator"),
            "{plain}"
        );
        assert!(
            Scenario::from_toml_str(
                "controler = \"pi\"\n[road]\ninitial_alpha = 0.5\n",
                "t",
                true
            )
            .is_err()
        );
        // the controller must be a string
        assert!(
            Scenario::from_toml_str("controller = 3\n[road]\ninitial_alpha = 0.5\n", "t", true)
                .is_err()
        );
    }

    #[test]
    fn the_lever_check_names_the_grippiest_road_and_what_would_pass() {
        let err = |text: &str| {
            Scenario::from_toml_str(text, "t", true)
                .unwrap_err()
                .to_string()
        };
        let e = err("[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_time_s = 1\nalpha = 0.05\n");
        assert!(
            e.starts_with("road.changes[0].alpha = 0.05: this road needs friction up to mu = 2.16"),
            "{e}"
        );
        assert!(
            e.contains("use alpha >= 0.0545 on this rig, or plant.rig.lever_angle_deg >= 67.38"),
            "{e}"
        );
        // the bound it proposes passes
        Scenario::from_toml_str("[road]\ninitial_alpha = 0.0545\n", "t", true).unwrap();
        let lever = "[road]\ninitial_alpha = 0.05\n[plant.rig]\nlever_angle_deg = 67.38\n";
        Scenario::from_toml_str(lever, "t", true).unwrap();
        // a rig where no alpha is possible
        let e = err(
            "[road]\ninitial_alpha = 1\n[plant.rig]\nlever_angle_deg = 1\n[plant.friction.lugre]\nmu_static = 2\n",
        );
        assert!(
            e.contains("no alpha in [0.05, 2] is possible on this rig"),
            "{e}"
        );
    }
}
