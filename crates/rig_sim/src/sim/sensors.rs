//! The end of a tick: the encoder measurement, the truth and the stop conditions.

use super::loads::Loads;
use super::records::{Drive, Measurement, Sample, StopReason, Truth};
use super::{Simulator, State};

/// The two encoder counts at the end of a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct EncoderCounts {
    /// Upper-wheel encoder (pulses).
    pub(super) upper: i64,
    /// Lower-wheel encoder (pulses).
    pub(super) lower: i64,
}

impl Simulator {
    /// Instantaneous friction at a state.
    fn instant_mu(&self, s: &State, alpha: f64) -> f64 {
        let (r1, r2) = (self.p.rig.upper_radius_m, self.p.rig.lower_radius_m);
        let v_rel = r2 * s.w2 - r1 * s.w1;
        self.p
            .friction
            .model
            .mu(&self.p.friction.lugre, alpha, s.z, v_rel, r1 * s.w1)
    }

    /// The loads at the end of the tick, at the instantaneous friction `mu`: those of the
    /// ideal brake if it held the constraint, else those of the actual brake (released in
    /// ideal mode), turning if the lock cannot hold.
    fn end_loads(&self, mu: f64, drive: Drive) -> Loads {
        let rig = self.p.rig;
        let s = self.st;
        let ideal = self
            .ideal_slip
            .filter(|_| self.ideal_engaged)
            .map(|slip| {
                let c = (1.0 - slip) * rig.lower_radius_m / rig.upper_radius_m;
                self.ideal_loads(mu, s.w1, s.w2, c, drive)
            })
            .filter(|l| l.holds);
        if let Some(l) = ideal {
            return l;
        }
        // the ideal brake, when released, transmits nothing
        let cap = if self.ideal_slip.is_some() {
            0.0
        } else {
            self.transmitted((s.brake_m + self.brake_noise_nm).max(0.0))
        };
        let held = if s.locked {
            self.model.locked_loads(mu, s.w2, cap)
        } else {
            None
        };
        match held {
            Some(wheels) => self.driven(wheels, mu, s.w2, true, drive),
            None => {
                let wheels = self.model.turning_loads(mu, s.w1, s.w2, cap);
                self.driven(wheels, mu, s.w2, false, drive)
            }
        }
    }

    /// The encoders: counts of the current angles (with the encoder noise, if any:
    /// `NoiseParams::encoder_angle_std_rad`) and speeds by differencing them with the last
    /// tick's.
    fn measure(&mut self) -> Measurement {
        let s = self.st;
        let cpr = f64::from(self.p.sensors.encoder_counts_per_rev);
        let counts = |angle: f64| (angle * cpr / core::f64::consts::TAU).floor() as i64;
        let std = self.p.noise.encoder_angle_std_rad;
        let (n1, n2) = if std > 0.0 {
            let n1 = std * self.encoder_rng.next_gaussian();
            (n1, std * self.encoder_rng.next_gaussian())
        } else {
            (0.0, 0.0)
        };
        let (c1, c2) = (counts(s.th1 + n1), counts(s.th2 + n2));
        let per_count = core::f64::consts::TAU / cpr / self.p.period_s;
        let measured = Measurement {
            tick: self.tick,
            upper_counts: c1,
            lower_counts: c2,
            upper_speed_rad_s: c1.wrapping_sub(self.last_counts.upper) as f64 * per_count,
            lower_speed_rad_s: c2.wrapping_sub(self.last_counts.lower) as f64 * per_count,
        };
        self.last_counts = EncoderCounts {
            upper: c1,
            lower: c2,
        };
        measured
    }

    /// The sample at the end of a tick: measurement, truth and stop check.
    pub(super) fn sample(&mut self, time_s: f64, command_rejected: bool, drive: Drive) -> Sample {
        let rig = self.p.rig;
        let s = self.st;
        let alpha = self.road.alpha_at(s.s_road);
        let mu = self.instant_mu(&s, alpha);
        let loads = self.end_loads(mu, drive);
        let measured = self.measure();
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

    /// The stop conditions at the end of a tick; a reason only on the first tick one holds.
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
        let locked_too_long = match (self.stop.locked_for_s, self.locked_since_s) {
            (Some(limit), Some(since)) => truth.time_s - since >= limit,
            _ => false,
        };
        let reason = if truth.road_speed_m_s < self.stop.stop_speed_m_s {
            Some(StopReason::BelowStopSpeed)
        } else if locked_too_long {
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
