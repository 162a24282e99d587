//! The simulator: `Simulator::step(&Command) -> Sample`, one control tick per call.
//!
//! ## Equations (sign convention of `lugre`: `v_rel = r2 w2 - r1 w1 >= 0` in braking)
//!
//! * Eq. (5) with bearings: `J1 dw1/dt = Fn r1 mu - tau_brake - d1 w1 - M10`  (w1 > 0)
//! * Eq. (6) with bearings: `J2 dw2/dt = -Fn r2 mu - d2 w2 - M20 + tau_motor` (w2 > 0)
//! * Eq. (8): `Fn L (sin phi - mu cos phi) = Mg + tau_brake`, where `tau_brake` is the torque
//!   the brake actually transmits (ERRATA 12).
//! * LuGre friction: `lugre::DynamicModel` (average lumped by default), `mu` of Eq. (2).
//! * Brake actuator: `dM/dt = c31 (b(u) - M)`; `M` is the brake's torque capacity.
//!
//! ## Ideal slip control (`Command::ideal_slip = Some(lambda)`)
//!
//! The reference "hold slip lambda exactly, no actuator lag": an ideal brake constrains the
//! upper wheel kinematically to `w1 = c w2`, `c = (1 - lambda) r2 / r1`, so the slip of Eq. (7)
//! is exactly `lambda`. The bristle and friction still follow the LuGre model
//! (`DynamicModel::advance`, as in ordinary mode), the road wheel follows Eq. (6) (or the
//! drive motor), and the ideal brake transmits the torque the constraint needs,
//! `tau = Fn r1 mu - d1 w1 - M10 - J1 dw1/dt` with `dw1/dt = c dw2/dt`, which loads the lever
//! in Eq. (8): `Fn L (sin phi - mu cos phi) = Mg + tau`. With the motor released
//! `J2 dw2/dt = -Fn r2 mu - d2 w2 - M20`, so the loop `Fn -> dw2/dt -> tau -> Fn` is linear in
//! `Fn` at a given `mu`; it is solved in closed form at each predictor and corrector stage
//! (`Fn = (Mg - B1 + J1 c B2 / J2) / (L (sin phi - mu cos phi) - mu (r1 + J1 c r2 / J2))`, with
//! `B1`, `B2` the bearing torques), i.e. with the same-stage `dw2/dt`, not a lagged one. With
//! the motor holding the road wheel, `dw2/dt` is the motor loop's and there is no loop.
//!
//! The ideal brake can only brake (`tau >= 0`), without lag or saturation:
//!
//! * If at the start of a sub-step the upper wheel turns faster than the constraint (e.g. at
//!   the first tick, from the free-rolling slip), the brake stops it to `w1 = c w2` by an
//!   impulse; its energy `J1 (w1^2 - (c w2)^2) / 2` is booked as brake dissipation (the
//!   impulse's reaction on the lever is not modelled).
//! * If the constraint would need `tau < 0` (lambda below the free-rolling slip, or a slower
//!   upper wheel, e.g. released from a lock), the brake releases for that sub-step and the
//!   wheels move freely (ordinary dynamics with zero brake torque); the constraint re-engages
//!   when the upper wheel catches up (a free sub-step in which it does is split at the
//!   crossing, like a lock, so the slip is exactly `lambda` again at the sub-step's end).
//!
//! `brake_duty` is not applied in this mode, but the actuator state `M` keeps following it
//! (so a switch back to duty commands is continuous), and `Truth::brake_capacity_nm` reports
//! that state; `Truth::brake_torque_nm` is the ideal brake's `tau` (0 while released), not
//! bounded by the capacity. The brake noise is not applied. The dissipated brake energy is
//! `tau w1` integrated plus the impulses, so the energy balance holds as in ordinary mode.
//! With `lambda = 1` the upper wheel is held at rest and reported `locked`.
//!
//! ## Brake stiction (ERRATA 12)
//!
//! The disc brake is a friction torque. While the upper wheel turns it transmits its capacity
//! `M`. When the wheel reaches `w1 = 0` it locks: it stays still while the tire torque
//! `Fn r1 mu` is at most `M + M10`, and the brake then transmits only the holding torque
//! `Fn r1 mu - M10`; that holding torque, not the capacity, loads the lever in Eq. (8). The
//! wheel never turns backwards. It unlocks when the tire torque exceeds the capacity.
//!
//! ## Numerics
//!
//! Each tick (period T) is split into `substeps` equal sub-steps. Over a sub-step the bristle
//! state is advanced exactly for frozen speeds (`DynamicModel::advance`, stable at any
//! stiffness, ERRATA 9) and the wheels by a second-order predictor-corrector on the exact mean
//! friction of the sub-step; the brake actuator is integrated exactly. A sub-step in which the
//! upper wheel would cross zero is split at the crossing. The dissipated energy is
//! integrated independently (trapezoid rule on the instantaneous dissipated power), which the
//! energy test compares with the kinetic energy lost.

use crate::params::PlantParams;
use crate::rng::SplitMix64;
use crate::road::{RoadProfile, RoadState};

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

/// Time constant of the drive motor's speed loop (s).
const MOTOR_LOOP_TIME_CONSTANT_S: f64 = 0.01;

/// Input of one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Brake PWM duty in `[0, 1]`; values outside are clamped; NaN is treated as 0 (brake
    /// released) and flagged in `Truth::command_rejected`.
    pub brake_duty: f64,
    /// Drive motor.
    pub drive: Drive,
    /// Ideal slip control (module docs): `Some(lambda)` holds the slip at exactly `lambda`
    /// (clamped to `[0, 1]`) with an ideal, lag-free brake, and `brake_duty` is not applied.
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
#[derive(Debug, Clone, Copy, PartialEq)]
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
#[derive(Debug, Clone, Copy, PartialEq)]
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
#[derive(Debug, Clone, Copy, PartialEq)]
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

#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    z: f64,
    w1: f64,
    w2: f64,
    th1: f64,
    th2: f64,
    brake_m: f64,
    locked: bool,
    s_road: f64,
    e_tire: f64,
    e_brake: f64,
    e_bearing: f64,
    e_motor: f64,
}

/// One integration interval's result, committed by `Simulator::commit`.
#[derive(Debug, Clone, Copy)]
struct Interval {
    loads: Loads,
    mu_mean: f64,
    z_end: f64,
    v_rel: f64,
    w1_in: f64,
    w2_in: f64,
    w1_new: f64,
    w2_new: f64,
    m_end: f64,
}

/// Loads on the wheels for a given friction coefficient.
#[derive(Debug, Clone, Copy)]
struct Loads {
    normal_n: f64,
    brake_nm: f64,
    motor_nm: f64,
    w1_dot: f64,
    w2_dot: f64,
    /// Locked mode: the brake can hold the wheel. Ideal-slip mode: `tau >= 0`.
    holds: bool,
    guard: bool,
}

/// The rig simulator. Deterministic: the same parameters, scenario and commands give
/// bit-identical samples.
#[derive(Debug, Clone)]
pub struct Simulator {
    p: PlantParams,
    sin_phi: f64,
    cos_phi: f64,
    stop: StopConditions,
    road: RoadState,
    rng: SplitMix64,
    st: State,
    tick: u64,
    last_counts: (i64, i64),
    locked_since_s: Option<f64>,
    stopped: bool,
    tick_guard: bool,
    brake_noise_nm: f64,
    /// `(h, exp(-c31 h), (1 - exp(-c31 h)) / (c31 h))` of the last sub-step length.
    actuator_cache: (f64, f64, f64),
    /// Ideal slip of the current tick (clamped), if any.
    ideal_slip: Option<f64>,
    /// The last sub-step of the tick held the ideal-slip constraint (not released).
    ideal_engaged: bool,
}

impl Simulator {
    /// New simulator. Parameters must have been validated (`PlantParams::validate`).
    pub fn new(
        params: PlantParams,
        road: &RoadProfile,
        initial: InitialState,
        stop: StopConditions,
    ) -> Self {
        let (sin_phi, cos_phi) = params.rig.lever_sin_cos();
        let mut sim = Self {
            p: params,
            sin_phi,
            cos_phi,
            stop,
            road: RoadState::new(road, params.friction.lugre.patch_length_m),
            rng: SplitMix64::new(params.noise.seed),
            st: State {
                z: 0.0,
                w1: 0.0,
                w2: 0.0,
                th1: 0.0,
                th2: 0.0,
                brake_m: 0.0,
                locked: false,
                s_road: 0.0,
                e_tire: 0.0,
                e_brake: 0.0,
                e_bearing: 0.0,
                e_motor: 0.0,
            },
            tick: 0,
            last_counts: (0, 0),
            locked_since_s: None,
            stopped: false,
            tick_guard: false,
            brake_noise_nm: 0.0,
            actuator_cache: (f64::NAN, 1.0, 1.0),
            ideal_slip: None,
            ideal_engaged: false,
        };
        sim.road.advance_to(0.0, 0.0);
        match initial {
            InitialState::FreeRolling { road_speed_m_s } => {
                let eq = sim.free_rolling_equilibrium(road_speed_m_s);
                sim.st.w2 = road_speed_m_s / params.rig.lower_radius_m;
                sim.st.w1 = (1.0 - eq.slip) * road_speed_m_s / params.rig.upper_radius_m;
                sim.st.z = eq.z_m;
            }
            InitialState::Explicit {
                upper_omega_rad_s,
                lower_omega_rad_s,
            } => {
                sim.st.w1 = upper_omega_rad_s.max(0.0);
                sim.st.w2 = lower_omega_rad_s.max(0.0);
            }
        }
        sim
    }

    /// The plant parameters.
    pub fn params(&self) -> &PlantParams {
        &self.p
    }

    /// Kinetic energy of both wheels now (J).
    pub fn kinetic_energy_j(&self) -> f64 {
        let rig = &self.p.rig;
        0.5 * rig.upper_inertia_kg_m2 * self.st.w1 * self.st.w1
            + 0.5 * rig.lower_inertia_kg_m2 * self.st.w2 * self.st.w2
    }

    /// Ticks simulated so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The free-rolling equilibrium at a road speed with the motor holding the road wheel:
    /// `Fn r1 mu_ss(slip) = d1 w1 + M10` with `Fn` from Eq. (8) at zero brake torque.
    pub fn free_rolling_equilibrium(&self, road_speed_m_s: f64) -> FreeRolling {
        let r = &self.p.rig;
        let lugre = &self.p.friction.lugre;
        let alpha = self.road.alpha_at(0.0);
        let residual = |slip: f64| {
            let mu = self
                .p
                .friction
                .model
                .steady_state_mu(lugre, alpha, slip, road_speed_m_s);
            let fn_n = r.lever_torque_nm / (r.lever_length_m * (self.sin_phi - mu * self.cos_phi));
            let w1 = (1.0 - slip) * road_speed_m_s / r.upper_radius_m;
            fn_n * r.upper_radius_m * mu - r.upper_bearing_nm(w1)
        };
        // residual(0) < 0 (bearing drag, no friction); the friction slope makes it positive
        // long before slip 0.05 on every road of the valid alpha range.
        let (mut lo, mut hi) = (0.0, 0.05);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if residual(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let slip = 0.5 * (lo + hi);
        let v_rel = slip * road_speed_m_s;
        let z_m = v_rel
            / self
                .p
                .friction
                .model
                .relaxation_rate(lugre, alpha, v_rel, (1.0 - slip) * road_speed_m_s)
                .max(f64::MIN_POSITIVE);
        FreeRolling { slip, z_m }
    }

    /// Put the wheels on the ideal-slip constraint `w1 = (1 - slip) r2 w2 / r1` now (`slip`
    /// clamped to `[0, 1]`), with the bristle at its steady state for the new relative speed:
    /// the state "holding `slip` exactly" already reached, as the ideal reference assumes
    /// from brake onset ([`crate::run_ideal_slip`]). The upper wheel's kinetic energy lost is
    /// booked as brake dissipation (an impulse of the ideal brake); the bristle jump stores
    /// no kinetic energy. Returns false and changes nothing if the upper wheel is already
    /// slower than the constraint (the brake cannot speed it up) or `slip` is not finite.
    ///
    /// Engaging `Command::ideal_slip` from a very different slip without this call also
    /// snaps the wheel, but keeps the bristle: the LuGre damping term `sigma1 dz/dt` then
    /// gives a friction transient over a few bristle time constants (about 0.6 ms at slip 0.2
    /// and 50 km/h) that may exceed the lever's Eq. (8) limit (`Truth::lever_guard`), and
    /// whose effect on the road wheel depends on the sub-step.
    pub fn engage_ideal_slip(&mut self, slip: f64) -> bool {
        if !slip.is_finite() {
            return false;
        }
        let slip = slip.clamp(0.0, 1.0);
        let rig = self.p.rig;
        let (r1, r2) = (rig.upper_radius_m, rig.lower_radius_m);
        let w1_c = (1.0 - slip) * r2 / r1 * self.st.w2;
        if self.st.w1 < w1_c {
            return false;
        }
        self.snap_upper_to(w1_c);
        self.st.locked = w1_c <= 0.0;
        let v_rel = r2 * self.st.w2 - r1 * w1_c;
        let alpha = self.road.alpha_at(self.st.s_road);
        let rate =
            self.p
                .friction
                .model
                .relaxation_rate(&self.p.friction.lugre, alpha, v_rel, r1 * w1_c);
        if rate > 0.0 {
            self.st.z = v_rel / rate;
        }
        true
    }

    /// Advance one tick with `command` held over it.
    pub fn step(&mut self, command: &Command) -> Sample {
        let ideal_rejected = command.ideal_slip.is_some_and(|l| !l.is_finite());
        self.ideal_slip = command
            .ideal_slip
            .filter(|l| l.is_finite())
            .map(|l| l.clamp(0.0, 1.0));
        let command_rejected = !command.brake_duty.is_finite() || ideal_rejected;
        let duty = if command_rejected {
            0.0
        } else {
            command.brake_duty
        };
        let drive = match command.drive {
            Drive::HoldSpeed { target_rad_s } if target_rad_s.is_finite() => Drive::HoldSpeed {
                target_rad_s: target_rad_s.max(0.0),
            },
            _ => Drive::Released,
        };
        let target_nm = self.p.actuator.static_torque_nm(duty);
        self.brake_noise_nm = if self.p.noise.brake_torque_std_nm > 0.0 {
            self.p.noise.brake_torque_std_nm * self.rng.next_gaussian()
        } else {
            0.0
        };
        self.tick_guard = false;
        let period = self.p.period_s;
        let h = period / f64::from(self.p.substeps);
        let t0 = self.tick as f64 * period;
        self.ideal_engaged = false;
        for k in 0..self.p.substeps {
            self.road.advance_to(t0 + f64::from(k) * h, self.st.s_road);
            match self.ideal_slip {
                Some(slip) => self.integrate_ideal(h, target_nm, drive, slip),
                None => self.integrate(h, target_nm, drive, false),
            }
        }
        self.tick += 1;
        let time_s = self.tick as f64 * period;
        self.road.advance_to(time_s, self.st.s_road);
        self.sample(time_s, command_rejected, drive)
    }

    /// Ideal-slip mode over one sub-step `h` (module docs): impulse down to the constraint if
    /// the upper wheel is faster, then the constrained interval, or the free one (brake
    /// released) if the constraint would need a driving torque.
    fn integrate_ideal(&mut self, h: f64, target_nm: f64, drive: Drive, slip: f64) {
        let rig = self.p.rig;
        let c = (1.0 - slip) * rig.lower_radius_m / rig.upper_radius_m;
        let w1_c = c * self.st.w2;
        if self.st.w1 > w1_c {
            self.snap_upper_to(w1_c);
        }
        if self.st.w1 >= w1_c && self.primitive_ideal(h, target_nm, drive, c) {
            self.st.locked = self.st.w1 <= 0.0;
            self.ideal_engaged = true;
            return;
        }
        self.ideal_engaged = false;
        let before = self.st;
        self.integrate(h, target_nm, drive, true);
        // The free upper wheel caught up with the constraint during the interval: redo up to
        // the crossing (linear in the gap w1 - c w2), then hold the constraint.
        let gap0 = before.w1 - c * before.w2;
        let gap1 = self.st.w1 - c * self.st.w2;
        if gap0 < 0.0 && gap1 > 0.0 {
            self.st = before;
            let part = (gap0 / (gap0 - gap1)).clamp(0.0, 1.0) * h;
            self.integrate(part, target_nm, drive, true);
            let rest = h - part;
            let w1_c = c * self.st.w2;
            if self.st.w1 < w1_c {
                // the interpolated crossing fell just short: stay free for the rest
                self.integrate(rest, target_nm, drive, true);
                return;
            }
            let free = self.st;
            self.snap_upper_to(w1_c);
            if rest <= 0.0 || self.primitive_ideal(rest, target_nm, drive, c) {
                self.st.locked = self.st.w1 <= 0.0;
                self.ideal_engaged = true;
            } else {
                self.st = free;
                self.integrate(rest, target_nm, drive, true);
            }
        }
    }

    /// Integrate over `h`, splitting at lock events. `released`: the brake transmits nothing
    /// (the ideal brake released), whatever the actuator state.
    fn integrate(&mut self, h: f64, target_nm: f64, drive: Drive, released: bool) {
        let mut remaining = h;
        // at most: one lock event and one unlock per sub-step
        for _ in 0..4 {
            if remaining <= 0.0 {
                return;
            }
            if self.st.locked {
                if self.primitive(remaining, target_nm, drive, true, released) {
                    return;
                }
                self.st.locked = false; // the brake cannot hold: continue turning
                continue;
            }
            let before = self.st;
            let _ = self.primitive(remaining, target_nm, drive, false, released);
            if self.st.w1 >= 0.0 {
                return;
            }
            if before.w1 <= 0.0 {
                // Just unlocked but the mean friction still cannot turn it forward: hold at
                // zero for this interval (the next one re-checks the lock).
                self.st.w1 = 0.0;
                return;
            }
            // The wheel would turn backwards: redo up to the crossing, then lock.
            let w1_end = self.st.w1;
            self.st = before;
            let fraction = (before.w1 / (before.w1 - w1_end)).clamp(0.0, 1.0);
            let part = fraction * remaining;
            let _ = self.primitive(part, target_nm, drive, false, released);
            self.st.w1 = 0.0;
            self.st.locked = true;
            remaining -= part;
        }
    }

    /// Brake actuator over `h`, exact: `M(t) = b + (M0 - b) e^{-c t}`; returns
    /// `(e^{-c h}, mean of e^{-c t} over h)`.
    fn actuator_factors(&mut self, h: f64) -> (f64, f64) {
        if h == self.actuator_cache.0 {
            (self.actuator_cache.1, self.actuator_cache.2)
        } else {
            let x = self.p.actuator.rate_per_s * h;
            let factors = (
                libm::exp(-x),
                if x > 1e-12 { -libm::expm1(-x) / x } else { 1.0 },
            );
            self.actuator_cache = (h, factors.0, factors.1);
            factors
        }
    }

    /// One integration interval in one mode. Returns false (state untouched) if in locked
    /// mode the brake cannot hold the wheel.
    fn primitive(
        &mut self,
        h: f64,
        target_nm: f64,
        drive: Drive,
        locked: bool,
        released: bool,
    ) -> bool {
        let (decay, mean_factor) = self.actuator_factors(h);
        let p = &self.p;
        let lugre = p.friction.lugre;
        let (r1, r2) = (p.rig.upper_radius_m, p.rig.lower_radius_m);
        let s0 = self.st;
        let m_end = target_nm + (s0.brake_m - target_nm) * decay;
        let cap_mean = if released {
            0.0
        } else {
            (target_nm + (s0.brake_m - target_nm) * mean_factor + self.brake_noise_nm).max(0.0)
        };
        let alpha = self.road.alpha_at(s0.s_road + 0.5 * h * r2 * s0.w2);

        // Predictor with the start speeds, corrector with the predicted mid-interval speeds.
        let mut w1_mid = s0.w1;
        let mut w2_mid = s0.w2;
        let mut result = None;
        for _ in 0..2 {
            let v_rel = r2 * w2_mid - r1 * w1_mid;
            let bristle = self
                .p
                .friction
                .model
                .advance(&lugre, alpha, s0.z, v_rel, r1 * w1_mid, h);
            let loads = self.loads(bristle.mu_mean, w1_mid, w2_mid, cap_mean, locked, drive);
            if locked && !loads.holds {
                return false;
            }
            let w1_new = if locked {
                0.0
            } else {
                s0.w1 + h * loads.w1_dot
            };
            let w2_new = (s0.w2 + h * loads.w2_dot).max(0.0);
            result = Some((bristle, loads, v_rel, w1_mid, w2_mid, w1_new, w2_new));
            w1_mid = 0.5 * (s0.w1 + w1_new);
            w2_mid = 0.5 * (s0.w2 + w2_new);
        }
        let Some((bristle, loads, v_rel, w1_in, w2_in, w1_new, w2_new)) = result else {
            return false;
        };
        self.commit(
            h,
            Interval {
                loads,
                mu_mean: bristle.mu_mean,
                z_end: bristle.z_end_m,
                v_rel,
                w1_in,
                w2_in,
                w1_new,
                w2_new,
                m_end,
            },
        );
        true
    }

    /// One interval of the ideal-slip constraint `w1 = c w2` (module docs). Returns false
    /// (state untouched) if the constraint would need a driving torque (`tau < 0`).
    fn primitive_ideal(&mut self, h: f64, target_nm: f64, drive: Drive, c: f64) -> bool {
        let (decay, _) = self.actuator_factors(h);
        let lugre = self.p.friction.lugre;
        let (r1, r2) = (self.p.rig.upper_radius_m, self.p.rig.lower_radius_m);
        let s0 = self.st;
        let m_end = target_nm + (s0.brake_m - target_nm) * decay;
        let alpha = self.road.alpha_at(s0.s_road + 0.5 * h * r2 * s0.w2);
        // Predictor with the start speeds, corrector with the predicted mid-interval speeds;
        // at each stage the algebraic loop Fn <-> tau is solved exactly (`ideal_loads`).
        let mut w2_mid = s0.w2;
        let mut result = None;
        for _ in 0..2 {
            let w1_mid = c * w2_mid;
            let v_rel = r2 * w2_mid - r1 * w1_mid;
            let bristle = self
                .p
                .friction
                .model
                .advance(&lugre, alpha, s0.z, v_rel, r1 * w1_mid, h);
            let loads = self.ideal_loads(bristle.mu_mean, w1_mid, w2_mid, c, drive);
            let w2_new = (s0.w2 + h * loads.w2_dot).max(0.0);
            result = Some((bristle, loads, v_rel, w1_mid, w2_mid, w2_new));
            w2_mid = 0.5 * (s0.w2 + w2_new);
        }
        let Some((bristle, loads, v_rel, w1_in, w2_in, w2_new)) = result else {
            return false;
        };
        if !loads.holds {
            return false;
        }
        self.commit(
            h,
            Interval {
                loads,
                mu_mean: bristle.mu_mean,
                z_end: bristle.z_end_m,
                v_rel,
                w1_in,
                w2_in,
                w1_new: c * w2_new,
                w2_new,
                m_end,
            },
        );
        true
    }

    /// Book the dissipation of an interval and move the state to its end.
    fn commit(&mut self, h: f64, iv: Interval) {
        let Interval {
            loads,
            mu_mean,
            z_end,
            v_rel,
            w1_in,
            w2_in,
            w1_new,
            w2_new,
            m_end,
        } = iv;
        let s0 = self.st;
        let r2 = self.p.rig.lower_radius_m;
        self.tick_guard |= loads.guard;
        // Dissipation of this interval from its mean friction and the speeds the wheels were
        // integrated with (midpoint rule). The kinetic energy is computed independently from
        // the final speeds; the energy test compares the two.
        let rig = &self.p.rig;
        let bearing = rig.upper_bearing_nm(w1_in) * w1_in + rig.lower_bearing_nm(w2_in) * w2_in;
        let st = &mut self.st;
        st.e_tire += h * loads.normal_n * mu_mean * v_rel;
        st.e_brake += h * loads.brake_nm * w1_in;
        st.e_bearing += h * bearing;
        st.e_motor += h * loads.motor_nm * w2_in;
        st.z = z_end;
        st.w1 = w1_new;
        st.w2 = w2_new;
        st.th1 += h * 0.5 * (s0.w1 + w1_new);
        st.th2 += h * 0.5 * (s0.w2 + w2_new);
        st.s_road += h * r2 * 0.5 * (s0.w2 + w2_new);
        st.brake_m = m_end;
    }

    /// Road-wheel acceleration imposed by the drive motor's speed loop (rad/s^2).
    fn motor_accel(&self, target_rad_s: f64, w2: f64) -> f64 {
        let a_max = self.p.sensors.motor_max_accel_rad_s2;
        ((target_rad_s - w2) / MOTOR_LOOP_TIME_CONSTANT_S).clamp(-a_max, a_max)
    }

    /// Lever denominator of Eq. (8), `L (sin phi - mu cos phi)`, guarded; and its floor.
    fn lever_denominator(&self, mu: f64) -> (f64, f64, bool) {
        let lever = self.p.rig.lever_length_m;
        let denom = lever * (self.sin_phi - mu * self.cos_phi);
        let min_denom = 0.05 * lever * self.sin_phi;
        if denom.is_nan() || denom < min_denom {
            (min_denom, min_denom, true)
        } else {
            (denom, min_denom, false)
        }
    }

    /// Loads under the ideal-slip constraint `w1 = c w2` (module docs): Eq. (8) loaded by the
    /// ideal brake's torque, solved exactly with the same-stage `dw2/dt`. `brake_nm` is `tau`
    /// unclamped; `holds` is `tau >= 0`.
    fn ideal_loads(&self, mu: f64, w1: f64, w2: f64, c: f64, drive: Drive) -> Loads {
        let rig = &self.p.rig;
        let (r1, r2) = (rig.upper_radius_m, rig.lower_radius_m);
        let (j1, j2) = (rig.upper_inertia_kg_m2, rig.lower_inertia_kg_m2);
        let (denom, min_denom, mut guard) = self.lever_denominator(mu);
        let b1 = rig.upper_bearing_nm(w1);
        let b2 = rig.lower_bearing_nm(w2);
        // tau = Fn mu k + t0 (affine in Fn); Fn (denom - mu k) = Mg + t0.
        let (k, t0, motor_accel) = match drive {
            Drive::Released => (r1 + j1 * c * r2 / j2, -b1 + j1 * c * b2 / j2, None),
            Drive::HoldSpeed { target_rad_s } => {
                let accel = self.motor_accel(target_rad_s, w2);
                (r1, -b1 - j1 * c * accel, Some(accel))
            }
        };
        let mut d = denom - mu * k;
        if d.is_nan() || d < min_denom {
            d = min_denom;
            guard = true;
        }
        let normal_n = (rig.lever_torque_nm + t0) / d;
        let road_load = normal_n * r2 * mu + b2;
        let (w2_dot, motor_nm) = match motor_accel {
            None => (-road_load / j2, 0.0),
            Some(accel) => (accel, j2 * accel + road_load),
        };
        let w1_dot = c * w2_dot;
        let tau = normal_n * r1 * mu - b1 - j1 * w1_dot;
        Loads {
            normal_n,
            brake_nm: tau,
            motor_nm,
            w1_dot,
            w2_dot,
            holds: tau >= 0.0,
            guard,
        }
    }

    /// Wheel loads for a friction coefficient `mu` and brake capacity `cap_nm`.
    fn loads(&self, mu: f64, w1: f64, w2: f64, cap_nm: f64, locked: bool, drive: Drive) -> Loads {
        let rig = &self.p.rig;
        let (r1, r2) = (rig.upper_radius_m, rig.lower_radius_m);
        let (denom, min_denom, mut guard) = self.lever_denominator(mu);
        let (normal_n, brake_nm, holds) = if locked {
            // Holding torque: Fn r1 mu - M10, and Fn from Eq. (8) loaded by it.
            let free_fn = rig.lever_torque_nm / denom;
            if free_fn * r1 * mu <= rig.upper_static_nm {
                (free_fn, 0.0, true)
            } else {
                let mut d = denom - r1 * mu;
                if d < min_denom {
                    d = min_denom;
                    guard = true;
                }
                let fn_n = (rig.lever_torque_nm - rig.upper_static_nm) / d;
                let hold = fn_n * r1 * mu - rig.upper_static_nm;
                (fn_n, hold, hold <= cap_nm)
            }
        } else {
            ((rig.lever_torque_nm + cap_nm) / denom, cap_nm, false)
        };
        let w1_dot = if locked {
            0.0
        } else {
            (normal_n * r1 * mu - brake_nm - rig.upper_bearing_nm(w1)) / rig.upper_inertia_kg_m2
        };
        let road_load = normal_n * r2 * mu + rig.lower_bearing_nm(w2);
        let (w2_dot, motor_nm) = match drive {
            Drive::Released => (-road_load / rig.lower_inertia_kg_m2, 0.0),
            Drive::HoldSpeed { target_rad_s } => {
                let accel = self.motor_accel(target_rad_s, w2);
                (accel, rig.lower_inertia_kg_m2 * accel + road_load)
            }
        };
        Loads {
            normal_n,
            brake_nm,
            motor_nm,
            w1_dot,
            w2_dot,
            holds,
            guard,
        }
    }

    /// The ideal brake sets the upper wheel to `w1_c` at once; the kinetic energy it takes
    /// is booked as brake dissipation.
    fn snap_upper_to(&mut self, w1_c: f64) {
        let j1 = self.p.rig.upper_inertia_kg_m2;
        self.st.e_brake += 0.5 * j1 * (self.st.w1 * self.st.w1 - w1_c * w1_c);
        self.st.w1 = w1_c;
    }

    /// Instantaneous friction at a state.
    fn instant_mu(&self, s: &State, alpha: f64) -> f64 {
        let (r1, r2) = (self.p.rig.upper_radius_m, self.p.rig.lower_radius_m);
        let v_rel = r2 * s.w2 - r1 * s.w1;
        self.p
            .friction
            .model
            .mu(&self.p.friction.lugre, alpha, s.z, v_rel, r1 * s.w1)
    }

    fn sample(&mut self, time_s: f64, command_rejected: bool, drive: Drive) -> Sample {
        let rig = self.p.rig;
        let s = self.st;
        let alpha = self.road.alpha_at(s.s_road);
        let mu = self.instant_mu(&s, alpha);
        let ideal = self
            .ideal_slip
            .filter(|_| self.ideal_engaged)
            .map(|slip| {
                let c = (1.0 - slip) * rig.lower_radius_m / rig.upper_radius_m;
                self.ideal_loads(mu, s.w1, s.w2, c, drive)
            })
            .filter(|l| l.holds);
        let loads = if let Some(l) = ideal {
            l
        } else {
            // the ideal brake, when released, transmits nothing
            let cap = if self.ideal_slip.is_some() {
                0.0
            } else {
                (s.brake_m + self.brake_noise_nm).max(0.0)
            };
            let l = self.loads(mu, s.w1, s.w2, cap, s.locked, drive);
            if s.locked && !l.holds {
                self.loads(mu, s.w1, s.w2, cap, false, drive)
            } else {
                l
            }
        };
        let cpr = f64::from(self.p.sensors.encoder_counts_per_rev);
        let counts = |angle: f64| (angle * cpr / core::f64::consts::TAU).floor() as i64;
        let (c1, c2) = (counts(s.th1), counts(s.th2));
        let per_count = core::f64::consts::TAU / cpr / self.p.period_s;
        let measured = Measurement {
            tick: self.tick,
            upper_counts: c1,
            lower_counts: c2,
            upper_speed_rad_s: (c1 - self.last_counts.0) as f64 * per_count,
            lower_speed_rad_s: (c2 - self.last_counts.1) as f64 * per_count,
        };
        self.last_counts = (c1, c2);
        let road_speed = rig.lower_radius_m * s.w2;
        let v_rel = road_speed - rig.upper_radius_m * s.w1;
        let truth = Truth {
            time_s,
            upper_omega_rad_s: s.w1,
            lower_omega_rad_s: s.w2,
            upper_angle_rad: s.th1,
            lower_angle_rad: s.th2,
            road_speed_m_s: road_speed,
            v_rel_m_s: v_rel,
            slip: if road_speed > 0.0 {
                v_rel / road_speed
            } else {
                0.0
            },
            bristle_z_m: s.z,
            mu,
            normal_force_n: loads.normal_n,
            brake_capacity_nm: s.brake_m,
            brake_torque_nm: loads.brake_nm,
            motor_torque_nm: loads.motor_nm,
            road_alpha: alpha,
            road_distance_m: s.s_road,
            locked: s.locked,
            kinetic_energy_j: self.kinetic_energy_j(),
            tire_dissipated_j: s.e_tire,
            brake_dissipated_j: s.e_brake,
            bearing_dissipated_j: s.e_bearing,
            motor_work_j: s.e_motor,
            command_rejected,
            lever_guard: self.tick_guard || loads.guard,
        };
        let stop = self.check_stop(&truth);
        Sample {
            measured,
            truth,
            stop,
        }
    }

    fn check_stop(&mut self, truth: &Truth) -> Option<StopReason> {
        if truth.locked {
            self.locked_since_s
                .get_or_insert(truth.time_s - self.p.period_s);
        } else {
            self.locked_since_s = None;
        }
        if self.stopped {
            return None;
        }
        let reason = if truth.road_speed_m_s < self.stop.stop_speed_m_s {
            Some(StopReason::BelowStopSpeed)
        } else if matches!((self.stop.locked_for_s, self.locked_since_s), (Some(limit), Some(since)) if truth.time_s - since >= limit)
        {
            Some(StopReason::Locked)
        } else if truth.time_s >= self.stop.time_limit_s - 0.5 * self.p.period_s {
            Some(StopReason::TimeLimit)
        } else {
            None
        };
        self.stopped = reason.is_some();
        reason
    }
}

/// The free-rolling equilibrium (see [`Simulator::free_rolling_equilibrium`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeRolling {
    /// Slip that balances the upper wheel's bearing friction.
    pub slip: f64,
    /// Bristle deflection there (m).
    pub z_m: f64,
}
