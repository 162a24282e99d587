//! Where the controller's model differs from the simulated rig. Sensors and timing reach the
//! controller from the plant unless a scenario overrides them explicitly
//! ([`crate::config`]); the rig's mechanics, actuator and friction may differ on purpose
//! (model mismatch studies). Either way the run's summary lists every difference.

use abs_rt::EstimatorParams;
use rig_sim::PlantParams;
use serde::Serialize;

/// One quantity the controller's estimator assumes differently from the plant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mismatch {
    /// The quantity, as the scenario file names it on the plant's side
    /// (`period_s`, `sensors.encoder_counts_per_rev`, `rig.upper_inertia_kg_m2`, ...).
    pub key: &'static str,
    /// What the plant has.
    pub plant: Setting,
    /// What the estimator assumes.
    pub estimator: Setting,
}

/// A parameter's value: a number (in the unit of its key) or a name.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Setting {
    /// A number.
    Number(f64),
    /// A name (a model).
    Name(&'static str),
}

/// Numbers equal to 1e-12 relative (a lever angle converted between degrees and radians
/// differs in the last bit).
fn same(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// Every difference between the plant and the estimator's model of it.
pub fn mismatches(plant: &PlantParams, est: &EstimatorParams) -> Vec<Mismatch> {
    let (pr, er) = (&plant.rig, &est.rig);
    let (pa, ea) = (&plant.actuator, &est.actuator);
    let (pl, el) = (&plant.friction.lugre, &est.lugre);
    let numbers = [
        ("period_s", plant.period_s, est.period_s),
        (
            "sensors.encoder_counts_per_rev",
            f64::from(plant.sensors.encoder_counts_per_rev),
            f64::from(est.encoder_counts_per_rev),
        ),
        ("rig.upper_radius_m", pr.upper_radius_m, er.upper_radius_m),
        ("rig.lower_radius_m", pr.lower_radius_m, er.lower_radius_m),
        (
            "rig.upper_inertia_kg_m2",
            pr.upper_inertia_kg_m2,
            er.upper_inertia_kg_m2,
        ),
        (
            "rig.lower_inertia_kg_m2",
            pr.lower_inertia_kg_m2,
            er.lower_inertia_kg_m2,
        ),
        (
            "rig.upper_viscous_nm_s",
            pr.upper_viscous_nm_s,
            er.upper_viscous_nm_s,
        ),
        (
            "rig.lower_viscous_nm_s",
            pr.lower_viscous_nm_s,
            er.lower_viscous_nm_s,
        ),
        (
            "rig.upper_static_nm",
            pr.upper_static_nm,
            er.upper_static_nm,
        ),
        (
            "rig.lower_static_nm",
            pr.lower_static_nm,
            er.lower_static_nm,
        ),
        (
            "rig.lever_torque_nm",
            pr.lever_torque_nm,
            er.lever_torque_nm,
        ),
        ("rig.lever_length_m", pr.lever_length_m, er.lever_length_m),
        (
            "rig.lever_angle_deg",
            pr.lever_angle_deg,
            er.lever_angle_deg,
        ),
        ("actuator.rate_per_s", pa.rate_per_s, ea.rate_per_s),
        ("actuator.gain_nm", pa.gain_nm, ea.gain_nm),
        ("actuator.offset_nm", pa.offset_nm, ea.offset_nm),
        (
            "actuator.threshold_duty",
            pa.threshold_duty,
            ea.threshold_duty,
        ),
        (
            "friction.lugre.sigma0_per_m",
            pl.sigma0_per_m,
            el.sigma0_per_m,
        ),
        (
            "friction.lugre.sigma1_s_per_m",
            pl.sigma1_s_per_m,
            el.sigma1_s_per_m,
        ),
        (
            "friction.lugre.sigma2_s_per_m",
            pl.sigma2_s_per_m,
            el.sigma2_s_per_m,
        ),
        ("friction.lugre.mu_coulomb", pl.mu_coulomb, el.mu_coulomb),
        ("friction.lugre.mu_static", pl.mu_static, el.mu_static),
        (
            "friction.lugre.stribeck_speed_m_s",
            pl.stribeck_speed_m_s,
            el.stribeck_speed_m_s,
        ),
        (
            "friction.lugre.stribeck_exponent",
            pl.stribeck_exponent,
            el.stribeck_exponent,
        ),
        (
            "friction.lugre.patch_length_m",
            pl.patch_length_m,
            el.patch_length_m,
        ),
    ];
    let mut out: Vec<Mismatch> = numbers
        .into_iter()
        .filter(|(_, p, e)| !same(*p, *e))
        .map(|(key, p, e)| Mismatch {
            key,
            plant: Setting::Number(p),
            estimator: Setting::Number(e),
        })
        .collect();
    if plant.friction.model != est.friction_model {
        out.push(Mismatch {
            key: "friction.model",
            plant: Setting::Name(model_name(plant.friction.model)),
            estimator: Setting::Name(model_name(est.friction_model)),
        });
    }
    out
}

fn model_name(model: lugre::DynamicModel) -> &'static str {
    match model {
        lugre::DynamicModel::AverageLumped => "average-lumped",
        lugre::DynamicModel::PointContact => "point-contact",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_rig_matches_the_default_estimator() {
        assert_eq!(
            mismatches(&PlantParams::default(), &EstimatorParams::DEFAULT),
            []
        );
        let mut plant = PlantParams::default();
        plant.rig.upper_inertia_kg_m2 *= 1.1;
        plant.sensors.encoder_counts_per_rev = 1024;
        let m = mismatches(&plant, &EstimatorParams::DEFAULT);
        let keys: Vec<&str> = m.iter().map(|m| m.key).collect();
        assert_eq!(
            keys,
            ["sensors.encoder_counts_per_rev", "rig.upper_inertia_kg_m2"]
        );
        assert_eq!(m[0].plant, Setting::Number(1024.0));
        assert_eq!(m[0].estimator, Setting::Number(4096.0));
    }
}
