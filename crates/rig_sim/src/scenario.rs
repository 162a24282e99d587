//! Scenarios: initial speed, road profile, stop conditions and the plant's parameters.
//!
//! ## TOML schema (every key optional unless marked; unknown keys are rejected)
//!
//! ```toml
//! name = "my-run"                 # label for reports (default: the file stem)
//! initial_speed_kmh = 50.0        # road speed at brake onset (km/h), (stop speed, 200]
//! rig_file = "my_rig.toml"        # optional plant parameter file (PlantParams schema),
//!                                 # relative to this file; excludes [plant]
//! controller = "gs"               # optional, for the application: the controller to run:
//!                                 # "gs" (gain-scheduled LPV), "oracle", "lqr-fixed", "pi",
//!                                 # "bang-bang" or "none"; the simulator does not read it
//!
//! [road]                          # required
//! initial_alpha = 0.5             # required, [0.05, 2]
//! transition = "blend"            # optional: "blend" (default, alpha blends while the
//!                                 # boundary crosses the patch, ERRATA 15) or "step"
//! [[road.changes]]                # zero or more, in order
//! at_time_s = 0.5                 # after brake onset (s) ... or at_distance_m (m)
//! alpha = 1.0
//!
//! [stop]
//! speed_kmh = 10.0                # stop when r2 w2 falls below (km/h), [0.5, initial)
//! time_limit_s = 10.0             # (0, 600]
//! locked_for_s = 0.5              # optional: stop after this long locked (s)
//!
//! [plant]                         # overrides of the documented rig (see PlantParams):
//! period_s = 0.001                # tables rig, actuator, sensors, friction, noise
//! substeps = 2
//! [plant.rig]
//! upper_inertia_kg_m2 = 7.53e-3
//! [plant.noise]
//! seed = 1
//! brake_torque_std_nm = 0.0
//!
//! [estimator]                     # optional, for the application: overrides of the road
//! initial_alpha = 0.3             # estimator's parameters, kept as an opaque table (the
//! measurement = "both"            # simulator does not read it; the application validates
//! model = "average-lumped"        # the keys). Expected: initial_alpha, measurement =
//! [estimator.rig]                 # "both" | "upper", model = "average-lumped" |
//! upper_inertia_kg_m2 = 7.53e-3   # "point-contact", and [estimator.rig] (the estimator's
//! lower_inertia_kg_m2 = 25.60e-3  # own rig model: upper_inertia_kg_m2, lower_inertia_kg_m2,
//!                                 # radii, bearing terms, ...) so that the estimator's model
//!                                 # can differ from the plant's [plant.rig]
//! ```
//!
//! `controller` and `estimator` are carried through parsing and serialization unchanged
//! (omitted when absent); everything else is validated by [`Scenario::validate`].
//!
//! Time 0 is brake onset: the run starts from the free-rolling equilibrium at
//! `initial_speed_kmh`, and the drive motor is released.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ConfigError;
use crate::fmt::toml_error;
use crate::params::{PlantParams, in_range};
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
            road,
            stop: StopSpec::default(),
            rig_file: None,
            plant: PlantParams::default(),
            controller: None,
            estimator: None,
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

    /// Check every value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.road.validate("road")?;
        in_range("stop", "speed_kmh", self.stop.speed_kmh, 0.5, 200.0)?;
        if !(self.initial_speed_kmh.is_finite()
            && self.initial_speed_kmh > self.stop.speed_kmh
            && self.initial_speed_kmh <= 200.0)
        {
            return Err(ConfigError::OutOfRange {
                key: "initial_speed_kmh".into(),
                value: self.initial_speed_kmh,
                allowed: format!(
                    "({}, 200] (above stop.speed_kmh)",
                    crate::fmt::number(self.stop.speed_kmh)
                ),
            });
        }
        if !(self.stop.time_limit_s.is_finite()
            && self.stop.time_limit_s > 0.0
            && self.stop.time_limit_s <= 600.0)
        {
            return Err(ConfigError::OutOfRange {
                key: "stop.time_limit_s".into(),
                value: self.stop.time_limit_s,
                allowed: "(0, 600]".into(),
            });
        }
        if let Some(t) = self.stop.locked_for_s {
            in_range("stop", "locked_for_s", t, 0.0, 600.0)?;
        }
        let prefix = |e: ConfigError| match e {
            ConfigError::OutOfRange {
                key,
                value,
                allowed,
            } => ConfigError::OutOfRange {
                key: format!("plant.{key}"),
                value,
                allowed,
            },
            other => other,
        };
        self.plant
            .validate(self.road.smallest_alpha())
            .map_err(prefix)
    }

    /// Road speed at brake onset (m/s).
    pub fn initial_speed_m_s(&self) -> f64 {
        self.initial_speed_kmh / 3.6
    }

    /// A simulator at brake onset: the free-rolling equilibrium at the initial speed.
    pub fn simulator(&self) -> Simulator {
        Simulator::new(
            self.plant,
            &self.road,
            InitialState::FreeRolling {
                road_speed_m_s: self.initial_speed_m_s(),
            },
            self.stop_conditions(),
        )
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
}
