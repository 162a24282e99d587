//! [`RunOptions`]: what one closed-loop run is, as a builder.

use abs_rt::controller::{ControllerKind, ControllerParams};
use rig_sim::{Scenario, StopConditions};

use crate::clock::Pacing;
use crate::config::{controller_kind, controller_params};
use crate::driver::BrakeSchedule;
use crate::error::SetupError;

/// One closed-loop run: the scenario (plant, road, stop conditions), the controller's
/// parameters, the driver, the clock policy.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The scenario. Must be valid (`Scenario::validate`; `Scenario::resolve` and
    /// `Scenario::builtin` return valid ones).
    pub scenario: Scenario,
    /// The controller's parameters (its own copy of everything it models).
    pub controller: ControllerParams,
    /// When the brake is requested.
    pub brake: BrakeSchedule,
    /// As fast as possible, or paced to the wall clock.
    pub pacing: Pacing,
    /// Stop conditions instead of the scenario's.
    pub stop: Option<StopConditions>,
}

impl RunOptions {
    /// The run the scenario describes, as the command line resolves it: its `controller`
    /// key (else `gs`), the controller configured for the rig and the scenario's
    /// `[estimator]` overrides ([`crate::config`]), braking after its `free_rolling_s`, as fast as
    /// possible.
    pub fn new(scenario: Scenario) -> Result<Self, SetupError> {
        Self::from_scenario(scenario, None)
    }

    /// As [`RunOptions::new`], with the controller named by `controller` (a flag such as
    /// `--controller`) in place of the scenario's key.
    pub fn from_scenario(scenario: Scenario, controller: Option<&str>) -> Result<Self, SetupError> {
        let kind = controller_kind(controller, &scenario)?;
        let params = controller_params(kind, &scenario)?;
        Ok(Self::with_controller(scenario, params))
    }

    /// The run of a user law on `scenario`: the controller around it configured as for `gs`
    /// (for the rig, with the scenario's `[estimator]` overrides).
    pub fn for_law(scenario: Scenario) -> Result<Self, SetupError> {
        let params = controller_params(ControllerKind::GainScheduled, &scenario)?;
        Ok(Self::with_controller(scenario, params))
    }

    /// `scenario` run by a controller with exactly these parameters (nothing of the
    /// scenario's `controller` key or `[estimator]` table is applied).
    pub fn with_controller(scenario: Scenario, controller: ControllerParams) -> Self {
        // the scenario's free rolling, in whole ticks
        let preroll_ticks = scenario.onset_tick();
        Self {
            scenario,
            controller,
            brake: BrakeSchedule::after_free_rolling(preroll_ticks),
            pacing: Pacing::AsFastAsPossible,
            stop: None,
        }
    }

    /// Controller `kind` with the scenario's `[estimator]` overrides.
    pub fn kind(self, kind: ControllerKind) -> Result<Self, SetupError> {
        let params = controller_params(kind, &self.scenario)?;
        Ok(self.controller(params))
    }

    /// These controller parameters.
    pub fn controller(mut self, params: ControllerParams) -> Self {
        self.controller = params;
        self
    }

    /// This driver.
    pub fn brake(mut self, brake: BrakeSchedule) -> Self {
        self.brake = brake;
        self
    }

    /// This clock policy.
    pub fn pacing(mut self, pacing: Pacing) -> Self {
        self.pacing = pacing;
        self
    }

    /// These stop conditions instead of the scenario's.
    pub fn stop_conditions(mut self, stop: StopConditions) -> Self {
        self.stop = Some(stop);
        self
    }

    /// The stop conditions in force.
    pub fn stop(&self) -> StopConditions {
        self.stop.unwrap_or_else(|| self.scenario.stop_conditions())
    }
}
