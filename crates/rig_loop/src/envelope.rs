//! What a run may ask of the controller and of the machine, checked before it starts.
//!
//! * **Speed envelope.** The road estimator rejects encoder steps faster than
//!   `max_wheel_speed_rad_s` (400 rad/s by default, 143 km/h of road speed): a run that starts
//!   faster would never get a plausible sample, and the controller would never brake. Such a
//!   run is refused, naming the envelope. Above the gain schedule's design box (50 km/h, the
//!   upper bound of theta1) the controller works with its schedule clamped (flag `clamped`):
//!   the run gets a warning.
//! * **Cut-off.** The controller releases the brake below its cut-off speed (10 km/h); a stop
//!   speed below it means the rig coasts from there: a warning.
//! * **Work budget.** A run's work is its ticks times the plant's sub-steps. Above
//!   [`WORK_WARN_S`] of estimated wall time the run gets a warning, above [`WORK_LIMIT_S`] it
//!   is refused; both messages say how long it would take. The estimate uses the costs
//!   measured on the 2-core reference machine ([`SUBSTEP_COST_S`], [`CONTROLLER_STEP_COST_S`]).

use abs_rt::EstimatorParams;
use abs_rt::controller::ControllerParams;
use rig_sim::{Scenario, StopConditions};

use crate::error::SetupError;

/// Wall time of one plant sub-step (s), measured (`rig_sim` bench `braking_runs`: about
/// 0.38 us per sub-step).
pub const SUBSTEP_COST_S: f64 = 0.4e-6;
/// Wall time of one controller step (s), measured (`abs_rt` bench `controller_step`: 3.3 to
/// 4 us).
pub const CONTROLLER_STEP_COST_S: f64 = 4e-6;
/// Wall time of one road-estimator step (s), measured (`abs_rt` bench `estimator_step`: 3 to
/// 3.7 us).
pub const ESTIMATOR_STEP_COST_S: f64 = 3.7e-6;
/// Estimated wall time above which a run gets a warning (s).
pub const WORK_WARN_S: f64 = 60.0;
/// Estimated wall time above which a run is refused (s).
pub const WORK_LIMIT_S: f64 = 1800.0;

/// The stop conditions end a run: a finite, positive time limit and a finite, non-negative
/// stop speed (a scenario file's are validated; conditions set in code may not be).
pub fn check_stop_conditions(stop: &StopConditions) -> Result<(), SetupError> {
    if !(stop.time_limit_s.is_finite() && stop.time_limit_s > 0.0) {
        return Err(SetupError::StopConditions(format!(
            "time_limit_s = {}: must be finite and > 0",
            crate::fmt::number(stop.time_limit_s)
        )));
    }
    if !(stop.stop_speed_m_s.is_finite() && stop.stop_speed_m_s >= 0.0) {
        return Err(SetupError::StopConditions(format!(
            "stop speed {} m/s: must be finite and >= 0",
            crate::fmt::number(stop.stop_speed_m_s)
        )));
    }
    Ok(())
}

/// The last tick a run can have: its time limit, rounded up, plus one.
pub fn tick_limit(stop: &StopConditions, period_s: f64) -> u64 {
    (stop.time_limit_s / period_s).ceil() as u64 + 1
}

/// The estimated wall time of a run (s): its ticks (time limit over period) times the cost
/// of a tick (the plant's sub-steps plus `per_tick_s`, e.g. the controller's step).
pub fn estimated_wall_s(scenario: &Scenario, stop: &StopConditions, per_tick_s: f64) -> f64 {
    let ticks = (stop.time_limit_s / scenario.plant.period_s).ceil();
    ticks * (f64::from(scenario.plant.substeps) * SUBSTEP_COST_S + per_tick_s)
}

/// The work budget of a run: a warning above [`WORK_WARN_S`], an error above
/// [`WORK_LIMIT_S`].
pub fn check_work(
    scenario: &Scenario,
    stop: &StopConditions,
    per_tick_s: f64,
) -> Result<Option<String>, SetupError> {
    let wall = estimated_wall_s(scenario, stop, per_tick_s);
    let what = format!(
        "time_limit_s = {}, period_s = {}, substeps = {}: up to {} ticks of {} sub-steps, \
         about {} on this kind of machine",
        crate::fmt::number(stop.time_limit_s),
        crate::fmt::number(scenario.plant.period_s),
        scenario.plant.substeps,
        crate::fmt::number((stop.time_limit_s / scenario.plant.period_s).ceil()),
        scenario.plant.substeps,
        crate::fmt::duration(wall)
    );
    if wall > WORK_LIMIT_S {
        return Err(SetupError::TooMuchWork(format!(
            "{what}, above the limit of {} (shorten time_limit_s, or raise period_s or lower \
             substeps)",
            crate::fmt::duration(WORK_LIMIT_S)
        )));
    }
    Ok((wall > WORK_WARN_S).then_some(what))
}

/// The road speed (m/s) above which the estimator sees the wheels turn faster than it
/// accepts: `max_wheel_speed_rad_s` times the smaller wheel radius, scaled by how the
/// estimator reads the plant's counts (its own encoder resolution and period).
pub fn envelope_speed_m_s(scenario: &Scenario, est: &EstimatorParams) -> f64 {
    let plant = &scenario.plant;
    let radius = plant.rig.upper_radius_m.min(plant.rig.lower_radius_m);
    // counts per tick = w T_plant cpr_plant / 2 pi, read as w T_plant cpr_plant / (T_est cpr_est)
    let read_as = (plant.period_s * f64::from(plant.sensors.encoder_counts_per_rev))
        / (est.period_s * f64::from(est.encoder_counts_per_rev));
    est.max_wheel_speed_rad_s * radius / read_as
}

/// km/h to one decimal, for messages.
fn kmh(v_m_s: f64) -> String {
    crate::fmt::number((v_m_s * 3.6 * 10.0).round() / 10.0)
}

/// The road estimator can follow the scenario's initial speed: an error naming the envelope
/// otherwise (every encoder sample would be rejected as implausible).
pub fn check_estimator_envelope(
    scenario: &Scenario,
    est: &EstimatorParams,
) -> Result<(), SetupError> {
    let envelope = envelope_speed_m_s(scenario, est);
    if scenario.initial_speed_m_s() > envelope {
        let rig = &scenario.plant.rig;
        let (radius_key, radius) = if rig.upper_radius_m <= rig.lower_radius_m {
            ("upper_radius_m", rig.upper_radius_m)
        } else {
            ("lower_radius_m", rig.lower_radius_m)
        };
        return Err(SetupError::OutsideEnvelope(format!(
            "initial_speed_kmh = {}: above the controller's envelope of {} km/h (its road \
             estimator accepts wheel speeds up to max_wheel_speed_rad_s = {} rad/s, on the \
             wheel of plant.rig.{radius_key} = {} m; faster, every encoder sample would be \
             rejected and the controller would never brake)",
            crate::fmt::number(scenario.initial_speed_kmh),
            kmh(envelope),
            crate::fmt::number(est.max_wheel_speed_rad_s),
            crate::fmt::number(radius)
        )));
    }
    Ok(())
}

/// The speed envelope and the cut-off of a closed-loop run: an error outside the envelope,
/// warnings outside the design box and below the cut-off.
pub fn check_closed_loop(
    scenario: &Scenario,
    stop: &StopConditions,
    params: &ControllerParams,
) -> Result<Vec<String>, SetupError> {
    check_estimator_envelope(scenario, &params.estimator)?;
    let v0 = scenario.initial_speed_m_s();
    let mut warnings = Vec::new();
    let design_top = abs_rt::gain_table::BOUNDS[0][1] * params.estimator.rig.lower_radius_m;
    if v0 > design_top * (1.0 + 1e-9) {
        warnings.push(format!(
            "initial_speed_kmh = {}: above the gain schedule's design box (up to {} km/h); the \
             schedule is clamped there (flag `clamped`)",
            crate::fmt::number(scenario.initial_speed_kmh),
            kmh(design_top)
        ));
    }
    if stop.stop_speed_m_s < params.cutoff_speed_m_s * (1.0 - 1e-9) {
        warnings.push(format!(
            "stop.speed_kmh = {}: below the controller's cut-off of {} km/h, where it releases \
             the brake; the rig coasts from there to the stop speed",
            crate::fmt::number(scenario.stop.speed_kmh),
            kmh(params.cutoff_speed_m_s)
        ));
    }
    Ok(warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(text: &str) -> Scenario {
        Scenario::from_toml_str(text, "t", true).unwrap()
    }

    #[test]
    fn the_envelope_is_the_estimators_speed_limit() {
        let p = ControllerParams::DEFAULT;
        let wet = Scenario::builtin("wet").unwrap();
        // 400 rad/s on the 0.099 m road wheel
        assert!((envelope_speed_m_s(&wet, &p.estimator) * 3.6 - 142.56).abs() < 0.01);
        assert_eq!(
            check_closed_loop(&wet, &wet.stop_conditions(), &p),
            Ok(vec![])
        );
        let fast = scenario("initial_speed_kmh = 150\n[road]\ninitial_alpha = 0.5\n");
        let err = check_closed_loop(&fast, &fast.stop_conditions(), &p).unwrap_err();
        let err = err.to_string();
        assert!(
            err.contains("initial_speed_kmh = 150") && err.contains("142.6 km/h"),
            "{err}"
        );
        let outside = scenario(
            "initial_speed_kmh = 80\n[stop]\nspeed_kmh = 5\n[road]\ninitial_alpha = 0.5\n",
        );
        let w = check_closed_loop(&outside, &outside.stop_conditions(), &p).unwrap();
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(
            w[0].contains("design box") && w[1].contains("cut-off"),
            "{w:?}"
        );
    }

    #[test]
    fn long_runs_are_warned_about_or_refused() {
        let wet = Scenario::builtin("wet").unwrap();
        assert_eq!(
            check_work(&wet, &wet.stop_conditions(), CONTROLLER_STEP_COST_S),
            Ok(None)
        );
        let slow = scenario(
            "[road]\ninitial_alpha = 0.5\n[stop]\ntime_limit_s = 600\n[plant]\nperiod_s = 1e-5\nsubsteps = 1000\n",
        );
        let err = check_work(&slow, &slow.stop_conditions(), CONTROLLER_STEP_COST_S)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("period_s = 0.00001") && err.contains("substeps = 1000"),
            "{err}"
        );
        let long = scenario(
            "[road]\ninitial_alpha = 0.5\n[stop]\ntime_limit_s = 100\n[plant]\nperiod_s = 2e-5\nsubsteps = 100\n",
        );
        let w = check_work(&long, &long.stop_conditions(), CONTROLLER_STEP_COST_S).unwrap();
        assert!(w.is_some_and(|w| w.contains("about")));
    }
}
