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
//! ## Plant faults (`crate::faults`, [`Simulator::with_faults`])
//!
//! At the start of each tick the faults active during it set the plant: a stuck actuator
//! keeps its capacity `M` (its target is `M` itself, which the exact lag leaves unchanged); a
//! slow one has `c31` divided by `lag_factor`; a `brake-fraction` scales the torque the brake
//! transmits, turning and at most when holding a lock (the capacity `M` itself follows the
//! duty as before); a seized road-wheel bearing adds `torque_nm` to `M20`, so it is booked as
//! bearing dissipation and the energy balance holds. When a fault ends the sound rig's
//! parameters return. Without faults nothing of this runs.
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

mod ideal_slip;
mod integrate;
mod loads;
mod records;
mod sensors;

pub use records::{
    Command, Drive, FreeRolling, InitialState, Measurement, Sample, StopConditions, StopReason,
    Truth,
};

use crate::faults::{PlantFault, PlantFaultKind};
use crate::params::PlantParams;
use crate::rng::SplitMix64;
use crate::road::{RoadProfile, RoadState};
use integrate::ActuatorFactors;
use rig_model::RigModel;
use sensors::EncoderCounts;

/// The integrated state: bristle, wheel speeds and angles, brake capacity, lock, road
/// distance and the energy integrals. `Default`: all zero, unlocked.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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

/// The rig simulator. Deterministic: the same parameters, scenario and commands give
/// bit-identical samples.
#[derive(Debug, Clone)]
pub struct Simulator {
    p: PlantParams,
    /// The plant's rig with its lever and reciprocal inertias precomputed.
    model: RigModel,
    stop: StopConditions,
    road: RoadState,
    rng: SplitMix64,
    /// The encoder noise's own generator (`NoiseParams::encoder_angle_std_rad`).
    encoder_rng: SplitMix64,
    st: State,
    tick: u64,
    last_counts: EncoderCounts,
    locked_since_s: Option<f64>,
    stopped: bool,
    tick_guard: bool,
    brake_noise_nm: f64,
    /// The brake actuator's factors for the last sub-step length.
    actuator_cache: ActuatorFactors,
    /// Ideal slip of the current tick (clamped), if any.
    ideal_slip: Option<f64>,
    /// The last sub-step of the tick held the ideal-slip constraint (not released).
    ideal_engaged: bool,
    /// Plant faults ([`Simulator::with_faults`]); empty for a sound rig.
    faults: Vec<PlantFault>,
    /// The parameters without faults (restored when the faults end).
    nominal: PlantParams,
    /// What the active faults do during the current tick.
    fault_effect: FaultEffect,
}

/// The combined effect of the plant faults active during a tick. `Default`: none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FaultEffect {
    /// The actuator's capacity is frozen.
    pub(crate) stuck: bool,
    /// Factor on the actuator's time constant.
    pub(crate) lag_factor: f64,
    /// The fraction of the capacity the brake transmits (`None`: all of it).
    pub(crate) brake_fraction: Option<f64>,
    /// Extra Coulomb torque on the road wheel (N m).
    pub(crate) road_drag_nm: f64,
}

impl Default for FaultEffect {
    fn default() -> Self {
        Self {
            stuck: false,
            lag_factor: 1.0,
            brake_fraction: None,
            road_drag_nm: 0.0,
        }
    }
}

impl Simulator {
    /// New simulator. Parameters must have been validated (`PlantParams::validate`).
    pub fn new(
        params: PlantParams,
        road: &RoadProfile,
        initial: InitialState,
        stop: StopConditions,
    ) -> Self {
        let mut sim = Self {
            p: params,
            model: RigModel::new(&params.rig),
            stop,
            road: RoadState::new(road, params.friction.lugre.patch_length_m),
            rng: SplitMix64::new(params.noise.seed),
            encoder_rng: SplitMix64::new(params.noise.seed ^ crate::params::ENCODER_NOISE_STREAM),
            st: State::default(),
            tick: 0,
            last_counts: EncoderCounts::default(),
            locked_since_s: None,
            stopped: false,
            tick_guard: false,
            brake_noise_nm: 0.0,
            actuator_cache: ActuatorFactors::NONE,
            ideal_slip: None,
            ideal_engaged: false,
            faults: Vec::new(),
            nominal: params,
            fault_effect: FaultEffect::default(),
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

    /// The same simulator with these plant faults (`crate::faults`): each acts on its
    /// ticks, and the parameters return to the sound rig's when it ends.
    pub fn with_faults(mut self, faults: impl IntoIterator<Item = PlantFault>) -> Self {
        self.faults = faults.into_iter().collect();
        self
    }

    /// The plant faults.
    pub fn faults(&self) -> &[PlantFault] {
        &self.faults
    }

    /// The plant parameters in force (those of the sound rig, or as the faults active in
    /// the last tick changed them).
    pub fn params(&self) -> &PlantParams {
        &self.p
    }

    /// Set the effect of the faults active during `tick`: the actuator's rate and the road
    /// wheel's bearing torque (with the rig model rebuilt) when they change.
    fn apply_faults(&mut self, tick: u64) {
        let mut effect = FaultEffect::default();
        for f in self.faults.iter().filter(|f| f.active(tick)) {
            match f.kind {
                PlantFaultKind::ActuatorStuck => effect.stuck = true,
                PlantFaultKind::ActuatorSlow { lag_factor } => effect.lag_factor *= lag_factor,
                PlantFaultKind::BrakeFraction { fraction } => {
                    effect.brake_fraction = Some(effect.brake_fraction.unwrap_or(1.0) * fraction);
                }
                PlantFaultKind::RoadWheelDrag { torque_nm } => effect.road_drag_nm += torque_nm,
            }
        }
        if effect == self.fault_effect {
            return;
        }
        let (old, nominal) = (self.fault_effect, self.nominal);
        if effect.lag_factor != old.lag_factor {
            self.p.actuator.rate_per_s = nominal.actuator.rate_per_s / effect.lag_factor;
            self.actuator_cache = ActuatorFactors::NONE;
        }
        if effect.road_drag_nm != old.road_drag_nm {
            self.p.rig.lower_static_nm = nominal.rig.lower_static_nm + effect.road_drag_nm;
            self.model = RigModel::new(&self.p.rig);
        }
        self.fault_effect = effect;
    }

    /// The brake's capacity `cap_nm` as transmitted (a `brake-fraction` fault scales it).
    pub(crate) fn transmitted(&self, cap_nm: f64) -> f64 {
        match self.fault_effect.brake_fraction {
            Some(f) => cap_nm * f,
            None => cap_nm,
        }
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
            let fn_n = self
                .model
                .normal_force_n(&self.model.lever_denominator(mu), 0.0);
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
        if !self.faults.is_empty() {
            self.apply_faults(self.tick + 1);
        }
        // a stuck actuator stays where it is (the exact lag keeps m0 towards m0)
        let target_nm = if self.fault_effect.stuck {
            self.st.brake_m
        } else {
            self.p.actuator.static_torque_nm(duty)
        };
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
        // while the motor drives the road wheel (free rolling before brake onset) the road's
        // changes wait: their triggers count from the end of the last driven tick
        let driven = matches!(drive, Drive::HoldSpeed { .. });
        for k in 0..self.p.substeps {
            if !driven {
                self.road.advance_to(t0 + f64::from(k) * h, self.st.s_road);
            }
            match self.ideal_slip {
                Some(slip) => self.integrate_ideal(h, target_nm, drive, slip),
                None => self.integrate(h, target_nm, drive, false),
            }
        }
        self.tick += 1;
        let time_s = self.tick as f64 * period;
        if driven {
            self.road.hold_at(time_s, self.st.s_road);
        } else {
            self.road.advance_to(time_s, self.st.s_road);
        }
        self.sample(time_s, command_rejected, drive)
    }
}
