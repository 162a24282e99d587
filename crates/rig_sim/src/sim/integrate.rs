//! Integration of one sub-step: the split at lock events (ordinary mode), the exact brake
//! actuator, the predictor-corrector interval of both modes and the commit of its result
//! (see the `sim` module docs, "Brake stiction" and "Numerics").

use rig_model::ActuatorLag;

use super::Simulator;
use super::loads::Loads;
use super::records::Drive;

/// One integration interval's result (a stage of the predictor-corrector), committed by
/// `Simulator::commit`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Interval {
    /// Loads at the stage's mean friction and speeds.
    pub(super) loads: Loads,
    /// Mean friction coefficient over the interval (`DynamicModel::advance`).
    pub(super) mu_mean: f64,
    /// Bristle deflection at the end (m).
    pub(super) z_end: f64,
    /// Relative speed the bristle was advanced with (m/s).
    pub(super) v_rel: f64,
    /// Upper-wheel speed the stage was evaluated at (rad/s).
    pub(super) w1_in: f64,
    /// Road-wheel speed the stage was evaluated at (rad/s).
    pub(super) w2_in: f64,
    /// Upper-wheel speed at the end (rad/s).
    pub(super) w1_new: f64,
    /// Road-wheel speed at the end (rad/s).
    pub(super) w2_new: f64,
}

/// What moves the upper wheel over an interval.
#[derive(Debug, Clone, Copy)]
pub(super) enum Mode {
    /// Eq. (5) with the brake's mean capacity `cap_nm` over the interval; `locked`: the brake
    /// holds the wheel at `w1 = 0` (if it can).
    Free {
        /// Mean brake capacity over the interval (N m).
        cap_nm: f64,
        /// The wheel is locked.
        locked: bool,
    },
    /// The ideal-slip constraint `w1 = c w2`.
    Ideal {
        /// `(1 - lambda) r2 / r1`.
        c: f64,
    },
}

/// The exact brake actuator over a sub-step of length `h` ([`ActuatorLag`]), kept with the
/// sub-step length it is for.
#[derive(Debug, Clone, Copy)]
pub(super) struct ActuatorFactors {
    /// The sub-step length these factors are for (s); NaN: none computed yet.
    h: f64,
    /// The lag factors over `h`.
    lag: ActuatorLag,
}

impl ActuatorFactors {
    /// No sub-step length yet: the first `Simulator::actuator_factors` computes them.
    pub(super) const NONE: Self = Self {
        h: f64::NAN,
        lag: ActuatorLag {
            decay: 1.0,
            mean: 1.0,
        },
    };

    /// Capacity at the end of the sub-step from `m0_nm` towards `target_nm`.
    pub(super) fn capacity_end(self, m0_nm: f64, target_nm: f64) -> f64 {
        self.lag.capacity_end(m0_nm, target_nm)
    }

    /// Mean capacity over the sub-step from `m0_nm` towards `target_nm`.
    fn capacity_mean(self, m0_nm: f64, target_nm: f64) -> f64 {
        self.lag.capacity_mean(m0_nm, target_nm)
    }
}

impl Simulator {
    /// Integrate over `h`, splitting at lock events. `released`: the brake transmits nothing
    /// (the ideal brake released), whatever the actuator state.
    pub(super) fn integrate(&mut self, h: f64, target_nm: f64, drive: Drive, released: bool) {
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

    /// Brake actuator factors over `h` (kept for the next sub-step of the same length).
    pub(super) fn actuator_factors(&mut self, h: f64) -> ActuatorFactors {
        if h != self.actuator_cache.h {
            self.actuator_cache = ActuatorFactors {
                h,
                lag: self.p.actuator.lag(h),
            };
        }
        self.actuator_cache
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
        let actuator = self.actuator_factors(h);
        let s0 = self.st;
        let m_end = actuator.capacity_end(s0.brake_m, target_nm);
        let cap_nm = if released {
            0.0
        } else {
            self.transmitted(
                (actuator.capacity_mean(s0.brake_m, target_nm) + self.brake_noise_nm).max(0.0),
            )
        };
        let Some(iv) = self.predictor_corrector(h, Mode::Free { cap_nm, locked }, drive) else {
            return false;
        };
        self.commit(h, iv, m_end);
        true
    }

    /// The wheels over an interval `h` from the current state (state untouched): predictor
    /// with the start speeds, corrector with the predicted mid-interval speeds. `None` if in
    /// locked mode the brake cannot hold the wheel at either stage.
    pub(super) fn predictor_corrector(&self, h: f64, mode: Mode, drive: Drive) -> Option<Interval> {
        let s0 = self.st;
        let r2 = self.p.rig.lower_radius_m;
        let alpha = self.road.alpha_at(s0.s_road + 0.5 * h * r2 * s0.w2);
        let predictor = self.stage(h, alpha, mode, drive, s0.w1, s0.w2)?;
        let w1_mid = 0.5 * (s0.w1 + predictor.w1_new);
        let w2_mid = 0.5 * (s0.w2 + predictor.w2_new);
        self.stage(h, alpha, mode, drive, w1_mid, w2_mid)
    }

    /// One stage of the predictor-corrector: the bristle advanced over `h` and the loads at
    /// the speeds `w1_mid`, `w2_mid` (in ideal mode `w1_mid` is `c w2_mid`, and the loop
    /// `Fn <-> tau` is solved exactly, `ideal_loads`), and the speeds at the end. `None` if
    /// in locked mode the brake cannot hold the wheel.
    fn stage(
        &self,
        h: f64,
        alpha: f64,
        mode: Mode,
        drive: Drive,
        w1_mid: f64,
        w2_mid: f64,
    ) -> Option<Interval> {
        let s0 = self.st;
        let lugre = self.p.friction.lugre;
        let (r1, r2) = (self.p.rig.upper_radius_m, self.p.rig.lower_radius_m);
        let w1_mid = match mode {
            Mode::Free { .. } => w1_mid,
            Mode::Ideal { c } => c * w2_mid,
        };
        let v_rel = r2 * w2_mid - r1 * w1_mid;
        let bristle = self
            .p
            .friction
            .model
            .advance(&lugre, alpha, s0.z, v_rel, r1 * w1_mid, h);
        let loads = match mode {
            Mode::Free { cap_nm, locked } => {
                self.loads(bristle.mu_mean, w1_mid, w2_mid, cap_nm, locked, drive)?
            }
            Mode::Ideal { c } => self.ideal_loads(bristle.mu_mean, w1_mid, w2_mid, c, drive),
        };
        let w2_new = (s0.w2 + h * loads.w2_dot).max(0.0);
        let w1_new = match mode {
            Mode::Free { locked: true, .. } => 0.0,
            Mode::Free { locked: false, .. } => s0.w1 + h * loads.w1_dot,
            Mode::Ideal { c } => c * w2_new,
        };
        Some(Interval {
            loads,
            mu_mean: bristle.mu_mean,
            z_end: bristle.z_end_m,
            v_rel,
            w1_in: w1_mid,
            w2_in: w2_mid,
            w1_new,
            w2_new,
        })
    }

    /// Book the dissipation of an interval and move the state to its end, the brake
    /// capacity to `m_end`.
    pub(super) fn commit(&mut self, h: f64, iv: Interval, m_end: f64) {
        let Interval {
            loads,
            mu_mean,
            z_end,
            v_rel,
            w1_in,
            w2_in,
            w1_new,
            w2_new,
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
}
