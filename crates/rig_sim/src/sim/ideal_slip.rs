//! Ideal slip control (see the `sim` module docs, "Ideal slip control"): the constraint
//! `w1 = c w2` held by an ideal brake, its engagement and its release.

use super::Simulator;
use super::integrate::Mode;
use super::loads::Loads;
use super::records::Drive;

impl Simulator {
    /// Put the wheels on the ideal-slip constraint `w1 = (1 - slip) r2 w2 / r1` now (`slip`
    /// clamped to `[0, 1]`), with the bristle at its steady state for the new relative speed:
    /// the state "holding `slip` exactly" already reached, as the ideal reference assumes
    /// from brake onset (`rig_loop::run_ideal_slip`). The upper wheel's kinetic energy lost is
    /// booked as brake dissipation (an impulse of the ideal brake); the bristle jump stores
    /// no kinetic energy. Returns false and changes nothing if the upper wheel is already
    /// slower than the constraint (the brake cannot speed it up) or `slip` is not finite.
    ///
    /// Engaging `Command::ideal_slip` from a very different slip without this call also
    /// snaps the wheel, but keeps the bristle: the LuGre damping term `sigma1 dz/dt` then
    /// gives a friction transient over a few bristle time constants that may exceed the
    /// lever's Eq. (8) limit (`Truth::lever_guard`), and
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

    /// Ideal-slip mode over one sub-step `h` (`sim` module docs): impulse down to the
    /// constraint if the upper wheel is faster, then the constrained interval, or the free one
    /// (brake released) if the constraint would need a driving torque.
    pub(super) fn integrate_ideal(&mut self, h: f64, target_nm: f64, drive: Drive, slip: f64) {
        let rig = self.p.rig;
        let c = (1.0 - slip) * rig.lower_radius_m / rig.upper_radius_m;
        let w1_c = c * self.st.w2;
        if self.st.w1 > w1_c {
            self.snap_upper_to(w1_c);
        }
        if self.st.w1 >= w1_c && self.primitive_ideal(h, target_nm, drive, c) {
            self.hold_engaged();
            return;
        }
        self.ideal_engaged = false;
        self.integrate_released(h, target_nm, drive, c);
    }

    /// The ideal brake released over `h`: the wheels move freely. If the upper wheel catches
    /// up with the constraint `w1 = c w2` during the interval, redo up to the crossing (linear
    /// in the gap `w1 - c w2`), then hold the constraint for the rest.
    fn integrate_released(&mut self, h: f64, target_nm: f64, drive: Drive, c: f64) {
        let before = self.st;
        self.integrate(h, target_nm, drive, true);
        let gap0 = before.w1 - c * before.w2;
        let gap1 = self.st.w1 - c * self.st.w2;
        if !(gap0 < 0.0 && gap1 > 0.0) {
            return;
        }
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
            self.hold_engaged();
        } else {
            self.st = free;
            self.integrate(rest, target_nm, drive, true);
        }
    }

    /// The sub-step ended on the constraint: at `lambda = 1` the upper wheel is at rest and
    /// reported locked.
    fn hold_engaged(&mut self) {
        self.st.locked = self.st.w1 <= 0.0;
        self.ideal_engaged = true;
    }

    /// One interval of the ideal-slip constraint `w1 = c w2` (`sim` module docs). Returns
    /// false (state untouched) if the constraint would need a driving torque (`tau < 0`).
    fn primitive_ideal(&mut self, h: f64, target_nm: f64, drive: Drive, c: f64) -> bool {
        // the actuator state keeps following the duty (`sim` module docs)
        let m_end = self
            .actuator_factors(h)
            .capacity_end(self.st.brake_m, target_nm);
        match self.predictor_corrector(h, Mode::Ideal { c }, drive) {
            // the corrector's tau decides (the predictor's is not checked)
            Some(iv) if iv.loads.holds => {
                self.commit(h, iv, m_end);
                true
            }
            _ => false,
        }
    }

    /// Loads under the ideal-slip constraint `w1 = c w2` (`sim` module docs): Eq. (8) loaded
    /// by the ideal brake's torque, solved exactly with the same-stage `dw2/dt`. `brake_nm` is
    /// `tau` unclamped; `holds` is `tau >= 0`.
    pub(super) fn ideal_loads(&self, mu: f64, w1: f64, w2: f64, c: f64, drive: Drive) -> Loads {
        let rig = &self.p.rig;
        let (r1, r2) = (rig.upper_radius_m, rig.lower_radius_m);
        let (j1, j2) = (rig.upper_inertia_kg_m2, rig.lower_inertia_kg_m2);
        let lever = self.model.lever_denominator(mu);
        let mut guard = lever.guarded;
        let b1 = rig.upper_bearing_nm(w1);
        let b2 = rig.lower_bearing_nm(w2);
        // tau = Fn mu k + t0 (affine in Fn); Fn (L (sin phi - mu cos phi) - mu k) = Mg + t0.
        let (k, t0, motor_accel) = match drive {
            Drive::Released => (r1 + j1 * c * r2 / j2, -b1 + j1 * c * b2 / j2, None),
            Drive::HoldSpeed { target_rad_s } => {
                let accel = self.motor_accel(target_rad_s, w2);
                (r1, -b1 - j1 * c * accel, Some(accel))
            }
        };
        let mut d = lever.value_m - mu * k;
        if d.is_nan() || d < lever.floor_m {
            d = lever.floor_m;
            guard = true;
        }
        let normal_n = (rig.lever_torque_nm + t0) / d;
        let (w2_dot, motor_nm) = match motor_accel {
            None => (self.model.lower_accel_rad_s2(normal_n, mu, w2), 0.0),
            Some(accel) => (
                accel,
                j2 * accel + self.model.road_load_nm(normal_n, mu, w2),
            ),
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

    /// The ideal brake sets the upper wheel to `w1_c` at once; the kinetic energy it takes
    /// is booked as brake dissipation.
    fn snap_upper_to(&mut self, w1_c: f64) {
        let j1 = self.p.rig.upper_inertia_kg_m2;
        self.st.e_brake += 0.5 * j1 * (self.st.w1 * self.st.w1 - w1_c * w1_c);
        self.st.w1 = w1_c;
    }
}
