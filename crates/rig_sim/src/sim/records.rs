//! The simulator's records: the command of a tick, what it returns (measurement, truth, stop
//! reason) and what a run starts from.

/// What the drive motor of the road wheel does.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Drive {
    /// Motor off: the road wheel coasts (braking runs).
    #[default]
    Released,
    /// The motor's speed loop drives the road wheel towards `target_rad_s` (first order,
    /// 10 ms time constant, acceleration limited by `sensors.motor_max_accel_rad_s2`).
    HoldSpeed {
        /// Target road-wheel speed (rad/s).
        target_rad_s: f64,
    },
}

/// Input of one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Brake PWM duty in `[0, 1]`; values outside are clamped; NaN is treated as 0 (brake
    /// released) and flagged in `Truth::command_rejected`.
    pub brake_duty: f64,
    /// Drive motor.
    pub drive: Drive,
    /// Ideal slip control (`sim` module docs): `Some(lambda)` holds the slip at exactly
    /// `lambda` (clamped to `[0, 1]`) with an ideal, lag-free brake, and `brake_duty` is not
    /// applied.
    /// A non-finite lambda is treated as `None` and flagged in `Truth::command_rejected`.
    /// `None` (the default): the brake follows `brake_duty` through the actuator.
    pub ideal_slip: Option<f64>,
}

impl Command {
    /// A braking tick: the brake at `duty` through the actuator, the drive motor off.
    pub const fn brake(duty: f64) -> Self {
        Self {
            brake_duty: duty,
            drive: Drive::Released,
            ideal_slip: None,
        }
    }
}

/// What the rig measures at the end of a tick: what a controller may use.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Tick index (counts from 1 after the first `step`); time = `tick * T`.
    pub tick: u64,
    /// Upper-wheel encoder count (pulses, `floor(angle * counts_per_rev / 2 pi)`).
    pub upper_counts: i64,
    /// Lower-wheel encoder count.
    pub lower_counts: i64,
    /// Upper-wheel speed by differencing the counts over the tick (rad/s).
    pub upper_speed_rad_s: f64,
    /// Lower-wheel speed by differencing the counts over the tick (rad/s).
    pub lower_speed_rad_s: f64,
}

/// The simulator's truth at the end of a tick (not available to a controller).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Truth {
    /// Time since the start of the run (s).
    pub time_s: f64,
    /// Upper-wheel speed w1 (rad/s).
    pub upper_omega_rad_s: f64,
    /// Road-wheel speed w2 (rad/s).
    pub lower_omega_rad_s: f64,
    /// Upper-wheel angle (rad).
    pub upper_angle_rad: f64,
    /// Road-wheel angle (rad).
    pub lower_angle_rad: f64,
    /// Road speed `r2 w2` (m/s).
    pub road_speed_m_s: f64,
    /// Relative speed `r2 w2 - r1 w1` (m/s).
    pub v_rel_m_s: f64,
    /// Slip, Eq. (7); 0 when the road wheel stands still.
    pub slip: f64,
    /// Bristle deflection z (m).
    pub bristle_z_m: f64,
    /// Instantaneous friction coefficient, Eq. (2) / Fn.
    pub mu: f64,
    /// Normal force Fn, Eq. (8) (N).
    pub normal_force_n: f64,
    /// Brake torque capacity, the actuator state M (N m).
    pub brake_capacity_nm: f64,
    /// Brake torque actually transmitted (N m): the capacity while turning, the holding
    /// torque while locked.
    pub brake_torque_nm: f64,
    /// Drive-motor torque (N m); 0 when released.
    pub motor_torque_nm: f64,
    /// Patch-averaged road parameter alpha.
    pub road_alpha: f64,
    /// Distance travelled by the road surface since the start (m).
    pub road_distance_m: f64,
    /// Upper wheel locked by the brake (w1 = 0, held).
    pub locked: bool,
    /// Kinetic energy of both wheels (J).
    pub kinetic_energy_j: f64,
    /// Energy dissipated by tire friction since the start (J).
    pub tire_dissipated_j: f64,
    /// Energy dissipated by the brake since the start (J).
    pub brake_dissipated_j: f64,
    /// Energy dissipated by both bearings since the start (J).
    pub bearing_dissipated_j: f64,
    /// Work done by the drive motor since the start (J).
    pub motor_work_j: f64,
    /// The command of this tick was not finite: a non-finite duty was replaced by 0, a
    /// non-finite `ideal_slip` by `None`.
    pub command_rejected: bool,
    /// The lever denominator of Eq. (8) was clamped during this tick (should never happen).
    pub lever_guard: bool,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StopReason {
    /// Road speed fell below the stop speed.
    BelowStopSpeed,
    /// The wheel stayed locked for the configured time.
    Locked,
    /// Time limit reached.
    TimeLimit,
}

impl StopReason {
    /// Short name for reports.
    pub const fn name(self) -> &'static str {
        match self {
            Self::BelowStopSpeed => "below-stop-speed",
            Self::Locked => "locked",
            Self::TimeLimit => "time-limit",
        }
    }
}

/// Stop conditions, checked at the end of every tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopConditions {
    /// Stop when the road speed `r2 w2` falls below this (m/s). Default 10 km/h.
    pub stop_speed_m_s: f64,
    /// Stop at this time (s).
    pub time_limit_s: f64,
    /// Stop once the wheel has been locked this long (s); `None`: never.
    pub locked_for_s: Option<f64>,
}

impl Default for StopConditions {
    fn default() -> Self {
        Self {
            stop_speed_m_s: 10.0 / 3.6,
            time_limit_s: 10.0,
            locked_for_s: None,
        }
    }
}

/// Output of one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// What the rig measures.
    pub measured: Measurement,
    /// What the simulator knows.
    pub truth: Truth,
    /// Set on the first tick at which a stop condition holds.
    pub stop: Option<StopReason>,
}

/// Initial state of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialState {
    /// Both wheels in free-rolling equilibrium at this road speed (m/s): the motor holding
    /// the road wheel, the upper wheel at the small slip that balances its bearing friction,
    /// the bristle at its steady state, brake released.
    FreeRolling {
        /// Road speed `r2 w2` (m/s).
        road_speed_m_s: f64,
    },
    /// Explicit state (the bristle starts undeflected, the brake released).
    Explicit {
        /// Upper-wheel speed (rad/s).
        upper_omega_rad_s: f64,
        /// Road-wheel speed (rad/s).
        lower_omega_rad_s: f64,
    },
}

/// The free-rolling equilibrium (see
/// [`Simulator::free_rolling_equilibrium`](super::Simulator::free_rolling_equilibrium)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeRolling {
    /// Slip that balances the upper wheel's bearing friction.
    pub slip: f64,
    /// Bristle deflection there (m).
    pub z_m: f64,
}
