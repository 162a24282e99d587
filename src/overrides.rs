//! Scenario-file overrides of the controller side: the `controller` key and the
//! `[estimator]` table (kept apart from the plant's `[plant]`, so that a scenario can give
//! the estimator a model that differs from the simulated rig).
//!
//! `[estimator]` keys: `initial_alpha` (in [0.05, 2]), `measurement` (`"both"` or
//! `"upper"`), `model` (`"average-lumped"` or `"point-contact"`), and a table `[estimator.rig]`
//! with any of `upper_radius_m`, `lower_radius_m`, `upper_inertia_kg_m2`,
//! `lower_inertia_kg_m2`, `upper_viscous_nm_s`, `lower_viscous_nm_s`, `upper_static_nm`,
//! `lower_static_nm`, `lever_torque_nm`, `lever_length_m`, `lever_angle_deg` (the units of
//! `rig_sim::RigParams`). Unknown keys and wrong types are errors naming the key.

use abs_rt::EstimatorParams;
use abs_rt::road_estimator::MeasurementMode;
use anyhow::{Result, anyhow, bail};
use lugre::DynamicModel;

fn number(key: &str, v: &toml::Value) -> Result<f64> {
    let x = match v {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as f64,
        other => bail!("estimator.{key} = {other}: expected a number"),
    };
    if !x.is_finite() {
        bail!("estimator.{key} = {x}: must be finite");
    }
    Ok(x)
}

/// Apply a scenario's `[estimator]` table to the estimator's parameters, then validate them.
pub fn apply_estimator_overrides(
    params: &mut EstimatorParams,
    table: Option<&toml::Table>,
) -> Result<()> {
    let Some(table) = table else { return Ok(()) };
    for (key, value) in table {
        match key.as_str() {
            "initial_alpha" => {
                let a = number(key, value)?;
                if !(lugre::ALPHA_MIN..=lugre::ALPHA_MAX).contains(&a) {
                    bail!(
                        "estimator.initial_alpha = {a}: outside the allowed range [{}, {}]",
                        lugre::ALPHA_MIN,
                        lugre::ALPHA_MAX
                    );
                }
                params.initial_alpha = a;
            }
            "measurement" => {
                params.measurement = match value.as_str() {
                    Some("both") => MeasurementMode::BothEncoders,
                    Some("upper") => MeasurementMode::UpperEncoderOnly,
                    _ => bail!("estimator.measurement = {value}: expected \"both\" or \"upper\""),
                }
            }
            "model" => {
                params.friction_model = match value.as_str() {
                    Some("average-lumped") => DynamicModel::AverageLumped,
                    Some("point-contact") => DynamicModel::PointContact,
                    _ => bail!(
                        "estimator.model = {value}: expected \"average-lumped\" or \"point-contact\""
                    ),
                }
            }
            "rig" => {
                let rig_table = value
                    .as_table()
                    .ok_or_else(|| anyhow!("estimator.rig: expected a table"))?;
                for (k, v) in rig_table {
                    let full = format!("rig.{k}");
                    let x = number(&full, v)?;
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
                        "lever_angle_deg" => {
                            r.lever_angle_rad = x.to_radians();
                            continue;
                        }
                        _ => bail!("estimator.rig.{k}: unknown key"),
                    };
                    *slot = x;
                }
            }
            _ => bail!(
                "estimator.{key}: unknown key (allowed: initial_alpha, measurement, model, rig)"
            ),
        }
    }
    params
        .validate()
        .map_err(|e| anyhow!("estimator parameters from the scenario: {e:?}"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(text: &str) -> Result<EstimatorParams> {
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
        let kind = crate::commands::run::controller_kind(None, &s).unwrap();
        assert_eq!(kind, abs_rt::controller::ControllerKind::Pi);
        let p = crate::commands::run::controller_params(kind, &s).unwrap();
        assert_eq!(p.estimator.initial_alpha, 0.3);
        assert_eq!(p.estimator.rig.lower_inertia_kg_m2, 0.027);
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
        assert!(
            apply("bogus = 1\n")
                .unwrap_err()
                .to_string()
                .contains("estimator.bogus")
        );
        assert!(
            apply("initial_alpha = 9.0\n")
                .unwrap_err()
                .to_string()
                .contains("initial_alpha = 9")
        );
        assert!(
            apply("model = 3\n")
                .unwrap_err()
                .to_string()
                .contains("estimator.model")
        );
        assert!(
            apply("[rig]\nwheels = 2\n")
                .unwrap_err()
                .to_string()
                .contains("estimator.rig.wheels")
        );
        assert!(apply("[rig]\nupper_inertia_kg_m2 = -1.0\n").is_err());
    }
}
