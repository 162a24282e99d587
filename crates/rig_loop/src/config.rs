//! From a scenario to the controller's parameters: the scenario's `controller` key (or a
//! flag) and its `[estimator]` table, kept apart from the plant's `[plant]` so that a
//! scenario can give the estimator a model that differs from the simulated rig.
//!
//! `[estimator]` keys: `initial_alpha` (in [0.05, 2]), `measurement` (`"both"` or
//! `"upper"`), `model` (`"average-lumped"` or `"point-contact"`), and a table `[estimator.rig]`
//! with any of `upper_radius_m`, `lower_radius_m`, `upper_inertia_kg_m2`,
//! `lower_inertia_kg_m2`, `upper_viscous_nm_s`, `lower_viscous_nm_s`, `upper_static_nm`,
//! `lower_static_nm`, `lever_torque_nm`, `lever_length_m`, `lever_angle_deg` (the fields of
//! `rig_model::RigMechanics`, the plant's and the estimator's type). Unknown keys and wrong
//! types are errors naming the key.

use abs_rt::EstimatorParams;
use abs_rt::controller::{ControllerKind, ControllerParams};
use abs_rt::road_estimator::MeasurementMode;
use lugre::DynamicModel;
use rig_sim::Scenario;

use crate::error::ConfigError;

/// The controller named by `flag` (e.g. `--controller`), else by the scenario's
/// `controller` key, else `gs`.
pub fn controller_kind(
    flag: Option<&str>,
    scenario: &Scenario,
) -> Result<ControllerKind, ConfigError> {
    let (name, origin) = match (flag, scenario.controller.as_deref()) {
        (Some(f), _) => (f, "--controller".to_string()),
        (None, Some(s)) => (s, format!("controller (scenario '{}')", scenario.name)),
        (None, None) => ("gs", "--controller".to_string()),
    };
    ControllerKind::from_name(name).ok_or_else(|| ConfigError::UnknownController {
        origin,
        name: name.to_string(),
        allowed: controller_names().join(", "),
    })
}

/// The controllers' names, in scorecard order.
pub fn controller_names() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|k| k.name()).collect()
}

/// The parameters of controller `kind` for `scenario`: the defaults with the scenario's
/// `[estimator]` overrides applied to the estimator, validated.
pub fn controller_params(
    kind: ControllerKind,
    scenario: &Scenario,
) -> Result<ControllerParams, ConfigError> {
    let mut params = ControllerParams::with_kind(kind);
    apply_estimator_overrides(&mut params.estimator, scenario.estimator.as_ref())?;
    Ok(params)
}

fn number(key: &str, v: &toml::Value) -> Result<f64, ConfigError> {
    let x = match v {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as f64,
        other => return Err(invalid(key, other, "expected a number")),
    };
    if !x.is_finite() {
        return Err(invalid(key, v, "must be finite"));
    }
    Ok(x)
}

fn invalid(key: &str, value: &toml::Value, message: &str) -> ConfigError {
    ConfigError::EstimatorValue {
        key: key.to_string(),
        value: value.to_string(),
        message: message.to_string(),
    }
}

/// Apply a scenario's `[estimator]` table to the estimator's parameters, then validate them.
pub fn apply_estimator_overrides(
    params: &mut EstimatorParams,
    table: Option<&toml::Table>,
) -> Result<(), ConfigError> {
    let Some(table) = table else { return Ok(()) };
    for (key, value) in table {
        match key.as_str() {
            "initial_alpha" => {
                let a = number(key, value)?;
                if !(lugre::ALPHA_MIN..=lugre::ALPHA_MAX).contains(&a) {
                    return Err(invalid(
                        key,
                        value,
                        &format!(
                            "outside the allowed range [{}, {}]",
                            lugre::ALPHA_MIN,
                            lugre::ALPHA_MAX
                        ),
                    ));
                }
                params.initial_alpha = a;
            }
            "measurement" => {
                params.measurement = match value.as_str() {
                    Some("both") => MeasurementMode::BothEncoders,
                    Some("upper") => MeasurementMode::UpperEncoderOnly,
                    _ => return Err(invalid(key, value, "expected \"both\" or \"upper\"")),
                }
            }
            "model" => {
                params.friction_model = match value.as_str() {
                    Some("average-lumped") => DynamicModel::AverageLumped,
                    Some("point-contact") => DynamicModel::PointContact,
                    _ => {
                        return Err(invalid(
                            key,
                            value,
                            "expected \"average-lumped\" or \"point-contact\"",
                        ));
                    }
                }
            }
            "rig" => apply_rig_overrides(params, value)?,
            _ => {
                return Err(ConfigError::EstimatorKey {
                    key: key.clone(),
                    message: "unknown key (allowed: initial_alpha, measurement, model, rig)".into(),
                });
            }
        }
    }
    params
        .validate()
        .map_err(|e| ConfigError::EstimatorParams(e.to_string()))
}

fn apply_rig_overrides(
    params: &mut EstimatorParams,
    value: &toml::Value,
) -> Result<(), ConfigError> {
    let rig_table = value.as_table().ok_or_else(|| ConfigError::EstimatorKey {
        key: "rig".into(),
        message: "expected a table".into(),
    })?;
    for (k, v) in rig_table {
        let full = format!("rig.{k}");
        let r = &mut params.rig;
        let slot = match k.as_str() {
            "upper_radius_m" => &mut r.upper_radius_m,
            "lower_radius_m" => &mut r.lower_radius_m,
            "upper_inertia_kg_m2" => &mut r.upper_inertia_kg_m2,
            "lower_inertia_kg_m2" => &mut r.lower_inertia_kg_m2,
            "upper_viscous_nm_s" => &mut r.upper_viscous_nm_s,
            "lower_viscous_nm_s" => &mut r.lower_viscous_nm_s,
            "upper_static_nm" => &mut r.upper_static_nm,
            "lower_static_nm" => &mut r.lower_static_nm,
            "lever_torque_nm" => &mut r.lever_torque_nm,
            "lever_length_m" => &mut r.lever_length_m,
            "lever_angle_deg" => &mut r.lever_angle_deg,
            _ => {
                return Err(ConfigError::EstimatorKey {
                    key: full,
                    message: "unknown key".into(),
                });
            }
        };
        *slot = number(&full, v)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(text: &str) -> Result<EstimatorParams, ConfigError> {
        let table: toml::Table = toml::from_str(text).unwrap();
        let mut p = EstimatorParams::DEFAULT;
        apply_estimator_overrides(&mut p, Some(&table))?;
        Ok(p)
    }

    #[test]
    fn scenario_file_overrides_reach_the_controller() {
        let s = rig_sim::Scenario::from_toml_str(
            "controller = \"pi\"\n[road]\ninitial_alpha = 0.5\n[estimator]\ninitial_alpha = 0.3\n[estimator.rig]\nlower_inertia_kg_m2 = 0.027\n",
            "t",
            true,
        )
        .unwrap();
        let kind = controller_kind(None, &s).unwrap();
        assert_eq!(kind, ControllerKind::Pi);
        let p = controller_params(kind, &s).unwrap();
        assert_eq!(p.estimator.initial_alpha, 0.3);
        assert_eq!(p.estimator.rig.lower_inertia_kg_m2, 0.027);
        let err = controller_kind(Some("abs"), &s).unwrap_err().to_string();
        assert!(
            err.contains("--controller = abs") && err.contains("gs, oracle"),
            "{err}"
        );
    }

    #[test]
    fn overrides_apply_and_bad_keys_are_named() {
        let p = apply(
            "initial_alpha = 0.3\nmeasurement = \"upper\"\n[rig]\nupper_inertia_kg_m2 = 0.008\n",
        )
        .unwrap();
        assert_eq!(p.initial_alpha, 0.3);
        assert_eq!(p.measurement, MeasurementMode::UpperEncoderOnly);
        assert_eq!(p.rig.upper_inertia_kg_m2, 0.008);
        let msg = |text: &str| apply(text).unwrap_err().to_string();
        assert!(msg("bogus = 1\n").contains("estimator.bogus"));
        assert!(msg("initial_alpha = 9.0\n").contains("initial_alpha = 9"));
        assert!(msg("model = 3\n").contains("estimator.model"));
        assert!(msg("[rig]\nwheels = 2\n").contains("estimator.rig.wheels"));
        assert!(apply("[rig]\nupper_inertia_kg_m2 = -1.0\n").is_err());
    }
}
