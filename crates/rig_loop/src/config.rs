//! From a scenario to the controller's parameters: the scenario's `controller` key (or a
//! flag) and its `[estimator]` table, kept apart from the plant's `[plant]` so that a
//! scenario can give the estimator a model that differs from the simulated rig.
//!
//! The controller is configured for the rig it runs on: its estimator takes the rig's control
//! period (`[plant] period_s`) and encoder resolution (`[plant.sensors]
//! encoder_counts_per_rev`, with the quantization noise that goes with it) from the plant.
//! A scenario that wants the controller to assume something else says so explicitly with
//! `[estimator] period_s` / `encoder_counts_per_rev`; the run's summary lists every such
//! mismatch (`mismatches`).
//!
//! `[estimator]` keys: `initial_alpha` (in [0.05, 2]), `measurement` (`"both"` or
//! `"upper"`), `model` (`"average-lumped"` or `"point-contact"`), `period_s` and
//! `encoder_counts_per_rev` (the ranges of the plant's keys: [1e-5, 0.01] s, an integer in
//! [256, 1048576]), and a table `[estimator.rig]` with any of `upper_radius_m`,
//! `lower_radius_m`, `upper_inertia_kg_m2`, `lower_inertia_kg_m2`, `upper_viscous_nm_s`,
//! `lower_viscous_nm_s`, `upper_static_nm`, `lower_static_nm`, `lever_torque_nm`,
//! `lever_length_m`, `lever_angle_deg` (the fields of `rig_model::RigMechanics`, the plant's
//! and the estimator's type), checked against the same ranges as `[plant.rig]`
//! (`rig_sim::validate_rig`). Unknown keys and wrong types are errors naming the key; values
//! outside their range name the key as written (`estimator.rig.lever_angle_deg = 95:
//! outside the allowed range [1, 89]`).

use abs_rt::EstimatorParams;
use abs_rt::controller::{ControllerKind, ControllerParams};
use abs_rt::road_estimator::MeasurementMode;
use lugre::DynamicModel;
use rig_sim::{FaultKindName, Scenario, Wheel, ranges};

use crate::error::SetupError;
use crate::link::{Fault, FaultKind};

/// The controller named by `flag` (e.g. `--controller`), else by the scenario's
/// `controller` key, else `gs`.
pub fn controller_kind(
    flag: Option<&str>,
    scenario: &Scenario,
) -> Result<ControllerKind, SetupError> {
    let (name, origin) = match (flag, scenario.controller.as_deref()) {
        (Some(f), _) => (f, "--controller".to_string()),
        (None, Some(s)) => (s, format!("controller (scenario '{}')", scenario.name)),
        (None, None) => ("gs", "--controller".to_string()),
    };
    ControllerKind::from_name(name).ok_or_else(|| SetupError::UnknownController {
        origin,
        name: shown_key(name),
        allowed: controller_names().join(", "),
    })
}

/// The controllers' names, in scorecard order.
pub fn controller_names() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|k| k.name()).collect()
}

/// The parameters of controller `kind` for `scenario`: the defaults, the estimator
/// configured for the rig ([`estimator_params`]), validated.
pub fn controller_params(
    kind: ControllerKind,
    scenario: &Scenario,
) -> Result<ControllerParams, SetupError> {
    let mut params = ControllerParams::with_kind(kind);
    params.estimator = estimator_params(params.estimator, scenario)?;
    Ok(params)
}

/// The road estimator's parameters for the rig of `scenario`: `base` with the rig's period
/// and encoder resolution ([`configure_for_plant`]), then the scenario's `[estimator]`
/// overrides, validated.
pub fn estimator_params(
    base: EstimatorParams,
    scenario: &Scenario,
) -> Result<EstimatorParams, SetupError> {
    let mut params = base;
    configure_for_plant(&mut params, &scenario.plant);
    apply_estimator_overrides(&mut params, scenario.estimator.as_ref())?;
    Ok(params)
}

/// The estimator runs at the plant's control period and reads encoders of the plant's
/// resolution: `period_s`, `encoder_counts_per_rev` and the angle measurement noise, the
/// quantization standard deviation `q / sqrt(12)` of that encoder.
pub fn configure_for_plant(params: &mut EstimatorParams, plant: &rig_sim::PlantParams) {
    params.period_s = plant.period_s;
    set_encoder(params, plant.sensors.encoder_counts_per_rev);
}

/// The estimator's encoder resolution and the quantization noise that goes with it.
fn set_encoder(params: &mut EstimatorParams, counts_per_rev: u32) {
    params.encoder_counts_per_rev = counts_per_rev;
    params.noise.angle_measurement_rad = quantization_std_rad(counts_per_rev);
}

/// `q / sqrt(12)`, `q = 2 pi / counts_per_rev`: the standard deviation of the angle error of
/// an encoder read as the centre of its count (rad). Equal to
/// `abs_rt::road_estimator::NoiseTuning::DEFAULT.angle_measurement_rad` for 4096 counts.
pub fn quantization_std_rad(counts_per_rev: u32) -> f64 {
    core::f64::consts::TAU / f64::from(counts_per_rev) / 3.464_101_615_137_754_6
}

fn number(key: &str, v: &toml::Value) -> Result<f64, SetupError> {
    match v {
        toml::Value::Float(f) => Ok(*f),
        toml::Value::Integer(i) => Ok(*i as f64),
        other => Err(invalid(key, other, "expected a number")),
    }
}

/// A number inside `range`, else an error naming `estimator.<key>`, the value and the range.
fn number_in(key: &str, v: &toml::Value, range: rig_sim::Range) -> Result<f64, SetupError> {
    let x = number(key, v)?;
    range.check(&format!("estimator.{}", shown_key(key)), x)?;
    Ok(x)
}

fn invalid(key: &str, value: &toml::Value, message: &str) -> SetupError {
    SetupError::EstimatorValue {
        key: shown_key(key),
        value: shown(value),
        message: message.to_string(),
    }
}

/// A value as the user wrote it, for a message: numbers in their shortest form, anything
/// else cut to [`rig_sim::fmt::ECHO_MAX_CHARS`].
fn shown(value: &toml::Value) -> String {
    match value {
        toml::Value::Float(x) => crate::fmt::number(*x),
        other => rig_sim::fmt::cut(&other.to_string(), rig_sim::fmt::ECHO_MAX_CHARS).into_owned(),
    }
}

/// A key as the user wrote it, cut to [`rig_sim::fmt::ECHO_MAX_CHARS`].
fn shown_key(key: &str) -> String {
    rig_sim::fmt::cut(key, rig_sim::fmt::ECHO_MAX_CHARS).into_owned()
}

/// Apply a scenario's `[estimator]` table to the estimator's parameters, then validate them.
pub fn apply_estimator_overrides(
    params: &mut EstimatorParams,
    table: Option<&toml::Table>,
) -> Result<(), SetupError> {
    let Some(table) = table else { return Ok(()) };
    for (key, value) in table {
        match key.as_str() {
            "initial_alpha" => params.initial_alpha = number_in(key, value, ranges::ALPHA)?,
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
            "period_s" => params.period_s = number_in(key, value, ranges::PERIOD_S)?,
            "encoder_counts_per_rev" => {
                let range = ranges::ENCODER_COUNTS_PER_REV;
                let Some(counts) = value.as_integer() else {
                    let message = format!("expected an integer in {range}");
                    return Err(invalid(key, value, &message));
                };
                range.check("estimator.encoder_counts_per_rev", counts as f64)?;
                // inside the range, so a u32
                set_encoder(params, counts as u32);
            }
            "rig" => {
                apply_rig_overrides(params, value)?;
                rig_sim::validate_rig(&params.rig, "estimator.rig")?;
            }
            _ => {
                return Err(SetupError::EstimatorKey {
                    key: shown_key(key),
                    message: "unknown key (allowed: initial_alpha, measurement, model, period_s, \
                              encoder_counts_per_rev, rig)"
                        .into(),
                });
            }
        }
    }
    Ok(params.validate()?)
}

fn apply_rig_overrides(
    params: &mut EstimatorParams,
    value: &toml::Value,
) -> Result<(), SetupError> {
    let rig_table = value.as_table().ok_or_else(|| SetupError::EstimatorKey {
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
                return Err(SetupError::EstimatorKey {
                    key: shown_key(&full),
                    message: "unknown key".into(),
                });
            }
        };
        *slot = number(&full, v)?;
    }
    Ok(())
}

/// The encoder faults of a scenario's `[[faults]]` (`encoder-bias`, `encoder-scale`,
/// `encoder-stopped`; `rig_sim::faults`) as links, in file order, with their ticks at the
/// plant's control period from brake onset (`Scenario::onset_tick`, after the scenario's
/// free rolling). `encoder-bias`'s `offset_rad` is rounded to whole counts of the
/// plant's encoder. The plant-side faults are the simulator's
/// (`rig_sim::Scenario::plant_faults`). [`crate::ClosedLoop`] puts these next to the rig.
pub fn sensor_faults(scenario: &Scenario) -> Vec<Fault> {
    let period_s = scenario.plant.period_s;
    let cpr = f64::from(scenario.plant.sensors.encoder_counts_per_rev);
    scenario
        .faults
        .iter()
        .filter_map(|f| {
            let wheel = f.wheel?;
            let kind = match f.kind {
                FaultKindName::EncoderBias => {
                    let counts = f.offset_counts.unwrap_or_else(|| {
                        (f.offset_rad.unwrap_or(0.0) * cpr / core::f64::consts::TAU).round() as i64
                    });
                    let (upper, lower) = match wheel {
                        Wheel::Upper => (counts, 0),
                        Wheel::Lower => (0, counts),
                    };
                    FaultKind::CountOffset { upper, lower }
                }
                FaultKindName::EncoderScale => FaultKind::CountScale {
                    wheel,
                    scale: f.scale?,
                },
                FaultKindName::EncoderStopped => FaultKind::CountStopped { wheel },
                _ => return None,
            };
            let (start, ticks) = f.ticks(period_s, scenario.onset_tick());
            Some(Fault::new(kind, start, ticks))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(text: &str) -> Result<EstimatorParams, SetupError> {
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
        // the documented rig's sensors and timing: the defaults, bit for bit
        assert_eq!(p.estimator.period_s, EstimatorParams::DEFAULT.period_s);
        assert_eq!(p.estimator.noise, EstimatorParams::DEFAULT.noise);
        assert_eq!(p.estimator.rig.lower_inertia_kg_m2, 0.027);
        let err = controller_kind(Some("abs"), &s).unwrap_err().to_string();
        assert!(
            err.contains("--controller = abs") && err.contains("gs, oracle"),
            "{err}"
        );
    }

    #[test]
    fn the_estimator_takes_the_rigs_period_and_encoder_unless_told_otherwise() {
        let parse = |text: &str| rig_sim::Scenario::from_toml_str(text, "t", true).unwrap();
        let rig = parse(
            "[road]\ninitial_alpha = 0.5\n[plant]\nperiod_s = 0.0005\n[plant.sensors]\nencoder_counts_per_rev = 1024\n",
        );
        let p = controller_params(ControllerKind::GainScheduled, &rig).unwrap();
        assert_eq!(p.estimator.period_s, 0.0005);
        assert_eq!(p.estimator.encoder_counts_per_rev, 1024);
        assert_eq!(
            p.estimator.noise.angle_measurement_rad,
            4.0 * EstimatorParams::DEFAULT.noise.angle_measurement_rad
        );
        let mismatch = parse(
            "[road]\ninitial_alpha = 0.5\n[plant.sensors]\nencoder_counts_per_rev = 1024\n[estimator]\nencoder_counts_per_rev = 4096\nperiod_s = 0.002\n",
        );
        let p = controller_params(ControllerKind::GainScheduled, &mismatch).unwrap();
        assert_eq!(p.estimator.encoder_counts_per_rev, 4096);
        assert_eq!(p.estimator.period_s, 0.002);
        let msg = |text: &str| apply(text).unwrap_err().to_string();
        assert!(
            msg("encoder_counts_per_rev = 0\n").contains("estimator.encoder_counts_per_rev = 0")
        );
        assert!(msg("encoder_counts_per_rev = 1.5\n").contains("integer"));
        assert!(msg("period_s = 1.0\n").contains("estimator.period_s = 1:"));
    }

    #[test]
    fn a_scenarios_encoder_faults_become_links_and_its_plant_faults_do_not() {
        let s = rig_sim::Scenario::from_toml_str(
            "[road]\ninitial_alpha = 0.5\n\
             [[faults]]\nkind = \"brake-fraction\"\nat_time_s = 0.5\nfraction = 0.5\n\
             [[faults]]\nkind = \"encoder-bias\"\nat_time_s = 1\nwheel = \"lower\"\noffset_rad = -0.3068\n\
             [[faults]]\nkind = \"encoder-scale\"\nat_time_s = 1\nduration_s = 0.0004\nwheel = \"upper\"\nscale = 2\n\
             [[faults]]\nkind = \"encoder-stopped\"\nat_time_s = 0\nwheel = \"upper\"\n",
            "t",
            true,
        )
        .unwrap();
        let links = sensor_faults(&s);
        // -0.3068 rad of a 4096-count encoder: -200.0 counts
        assert_eq!(
            links,
            [
                Fault::new(
                    FaultKind::CountOffset {
                        upper: 0,
                        lower: -200
                    },
                    1001,
                    u64::MAX
                ),
                Fault::new(
                    FaultKind::CountScale {
                        wheel: Wheel::Upper,
                        scale: 2.0
                    },
                    1001,
                    1
                ),
                Fault::new(
                    FaultKind::CountStopped {
                        wheel: Wheel::Upper
                    },
                    1,
                    u64::MAX
                ),
            ]
        );
        assert_eq!(s.plant_faults().len(), 1);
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
