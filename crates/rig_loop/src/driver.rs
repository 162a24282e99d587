//! The driver: when braking is requested, and what the drive motor does meanwhile.

use std::ops::Range;

use rig_sim::{Drive, Scenario};

/// What the driver does during one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverAction {
    /// Braking is requested.
    pub brake_request: bool,
    /// The drive motor of the road wheel.
    pub drive: Drive,
}

/// When the brake is requested over a run. The default brakes from the first tick with the
/// motor released (the scenario's "time 0 is brake onset").
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BrakeSchedule {
    /// Ticks of free rolling before the first request, the road wheel held at the scenario's
    /// initial speed by its motor (ticks `1..=preroll_ticks`).
    pub preroll_ticks: u64,
    /// Rig ticks during which the driver lets go of the brake (motor still released).
    pub releases: Vec<Range<u64>>,
}

impl BrakeSchedule {
    /// Brake from the first tick.
    pub fn from_start() -> Self {
        Self::default()
    }

    /// Roll free, driven, for `ticks` ticks, then brake.
    pub fn after_free_rolling(ticks: u64) -> Self {
        Self {
            preroll_ticks: ticks,
            releases: Vec::new(),
        }
    }

    /// The same, with the brake let go during the rig ticks `ticks`.
    pub fn with_release(mut self, ticks: Range<u64>) -> Self {
        self.releases.push(ticks);
        self
    }

    /// The driver's action during rig tick `tick` (1 for the first step).
    pub fn action(&self, tick: u64, scenario: &Scenario) -> DriverAction {
        if tick <= self.preroll_ticks {
            return DriverAction {
                brake_request: false,
                drive: Drive::HoldSpeed {
                    target_rad_s: scenario.initial_speed_m_s() / scenario.plant.rig.lower_radius_m,
                },
            };
        }
        DriverAction {
            brake_request: !self.releases.iter().any(|r| r.contains(&tick)),
            drive: Drive::Released,
        }
    }
}
