//! The disc brake actuator (ERRATA 13 and rig table): a first-order lag on a static map of the
//! PWM duty.

/// The disc brake actuator: `dM/dt = c31 (b(u) - M)`, `b(u) = gain u - offset` for
/// `u >= threshold`, else 0 (ERRATA, rig table; ERRATA 13: the brake torque is not measured,
/// the duty is). `u` is the PWM duty in `[0, 1]`, `M` the brake's torque capacity.
///
/// In serde formats (feature `serde`) every field is optional (the rest keep the defaults,
/// [`BrakeActuator::INTECO`]) and unknown fields are rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct BrakeActuator {
    /// c31, inverse time constant of the brake torque (1/s): 20.37, i.e. a 49 ms lag.
    pub rate_per_s: f64,
    /// Slope of the duty-to-torque map (N m per unit duty): 15.24.
    pub gain_nm: f64,
    /// Offset of the duty-to-torque map (N m): 6.21.
    pub offset_nm: f64,
    /// Duty below which the brake produces no torque (dead zone): 0.415.
    pub threshold_duty: f64,
}

/// The exact first-order lag over a step of length `h`:
/// `M(t) = b + (M0 - b) exp(-c31 t)` for a constant target `b` ([`BrakeActuator::lag`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLag {
    /// `exp(-c31 h)`: what is left of `M0 - b` at the end of the step.
    pub decay: f64,
    /// `(1 - exp(-c31 h)) / (c31 h)`: the mean of `exp(-c31 t)` over the step (1 for an
    /// empty step).
    pub mean: f64,
}

impl BrakeActuator {
    /// The documented rig actuator.
    pub const INTECO: Self = Self {
        rate_per_s: 20.37,
        gain_nm: 15.24,
        offset_nm: 6.21,
        threshold_duty: 0.415,
    };

    /// Static map `b(u)` (N m), with `u` clamped to `[0, 1]`; NaN counts as 0 (brake
    /// released). Never negative.
    pub fn static_torque_nm(&self, duty: f64) -> f64 {
        // clamp is panic-free for the finite bounds 0 <= 1
        let u = if duty.is_nan() {
            0.0
        } else {
            duty.clamp(0.0, 1.0)
        };
        if u >= self.threshold_duty {
            let b = self.gain_nm * u - self.offset_nm;
            if b > 0.0 { b } else { 0.0 }
        } else {
            0.0
        }
    }

    /// Largest brake torque, `b(1)` (N m): 9.03.
    pub fn max_torque_nm(&self) -> f64 {
        self.static_torque_nm(1.0)
    }

    /// Inverse of the static map: the duty whose steady torque is `torque_nm`, clamped to
    /// `[threshold, 1]`. Inside the dead zone (below `b(threshold)`) the command rounds to 0
    /// or to the threshold duty, whichever torque is nearer; 0 or less, and NaN, give 0.
    pub fn duty_for_torque(&self, torque_nm: f64) -> f64 {
        if torque_nm.is_nan() || torque_nm <= 0.0 {
            return 0.0;
        }
        let at_threshold = self.static_torque_nm(self.threshold_duty);
        if torque_nm < at_threshold {
            return if torque_nm >= 0.5 * at_threshold {
                self.threshold_duty
            } else {
                0.0
            };
        }
        let u = (torque_nm + self.offset_nm) / self.gain_nm;
        // f64::clamp by hand (the same operations): `clamp` panics where threshold_duty > 1
        // or is NaN, and this runs on the controller's step path
        let u = if u < self.threshold_duty {
            self.threshold_duty
        } else {
            u
        };
        if u > 1.0 { 1.0 } else { u }
    }

    /// The exact lag factors over a step of `h_s` seconds ([`ActuatorLag`]).
    pub fn lag(&self, h_s: f64) -> ActuatorLag {
        let x = self.rate_per_s * h_s;
        ActuatorLag {
            decay: libm::exp(-x),
            mean: if x > 1e-12 { -libm::expm1(-x) / x } else { 1.0 },
        }
    }
}

impl Default for BrakeActuator {
    fn default() -> Self {
        Self::INTECO
    }
}

impl ActuatorLag {
    /// Capacity at the end of the step from `m0_nm` towards `target_nm` (N m).
    pub fn capacity_end(&self, m0_nm: f64, target_nm: f64) -> f64 {
        target_nm + (m0_nm - target_nm) * self.decay
    }

    /// Mean capacity over the step from `m0_nm` towards `target_nm` (N m).
    pub fn capacity_mean(&self, m0_nm: f64, target_nm: f64) -> f64 {
        target_nm + (m0_nm - target_nm) * self.mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: BrakeActuator = BrakeActuator::INTECO;

    #[test]
    fn documented_map() {
        assert_eq!(BrakeActuator::default(), A);
        // ERRATA, rig table: b(u) = 15.24 u - 6.21 for u >= 0.415, so at most 9.03 N m
        assert!((A.max_torque_nm() - 9.03).abs() < 1e-12);
        assert!((A.static_torque_nm(0.5) - 1.41).abs() < 1e-12);
        assert_eq!(A.static_torque_nm(0.41), 0.0);
        assert!((A.static_torque_nm(0.415) - (15.24 * 0.415 - 6.21)).abs() < 1e-15);
        assert_eq!(A.static_torque_nm(f64::NAN), 0.0);
        assert_eq!(A.static_torque_nm(-1.0), 0.0);
        assert_eq!(A.static_torque_nm(7.0), A.max_torque_nm());
    }

    #[test]
    fn inverse_round_trip() {
        for i in 0..=100 {
            let u = 0.415 + (1.0 - 0.415) * f64::from(i) / 100.0;
            let back = A.duty_for_torque(A.static_torque_nm(u));
            assert!((back - u).abs() < 1e-12, "{u}: {back}");
        }
        for i in 1..=90 {
            let tau = 0.1 * f64::from(i);
            let tau = tau.min(A.max_torque_nm());
            let back = A.static_torque_nm(A.duty_for_torque(tau));
            if tau >= A.static_torque_nm(0.415) {
                assert!((back - tau).abs() < 1e-12, "{tau}: {back}");
            }
        }
        // the dead zone rounds to the nearer end
        let at_threshold = A.static_torque_nm(0.415);
        assert_eq!(A.duty_for_torque(0.4 * at_threshold), 0.0);
        assert_eq!(A.duty_for_torque(0.6 * at_threshold), 0.415);
        assert_eq!(A.duty_for_torque(f64::NAN), 0.0);
        assert_eq!(A.duty_for_torque(-3.0), 0.0);
        assert_eq!(A.duty_for_torque(100.0), 1.0);
        // never panics, even for a threshold no validation would let through
        let odd = BrakeActuator {
            threshold_duty: 1.5,
            ..A
        };
        assert_eq!(odd.duty_for_torque(5.0), 1.0);
        let nan = BrakeActuator {
            threshold_duty: f64::NAN,
            ..A
        };
        assert!(nan.duty_for_torque(5.0).is_finite());
    }

    #[test]
    fn lag_is_the_exact_first_order_response() {
        let h = 1e-3;
        let lag = A.lag(h);
        let x: f64 = 20.37 * h;
        assert!((lag.decay - libm::exp(-x)).abs() < 1e-16);
        assert!((lag.mean - (1.0 - libm::exp(-x)) / x).abs() < 1e-12);
        // the end value solves dM/dt = c31 (b - M); the mean is its average over the step
        let (m0, b) = (2.0, 7.0);
        let end = lag.capacity_end(m0, b);
        assert!((end - (b + (m0 - b) * libm::exp(-x))).abs() < 1e-14);
        let n = 10_000;
        let avg: f64 = (0..n)
            .map(|k| {
                let t = h * (f64::from(k) + 0.5) / f64::from(n);
                b + (m0 - b) * libm::exp(-20.37 * t)
            })
            .sum::<f64>()
            / f64::from(n);
        assert!((lag.capacity_mean(m0, b) - avg).abs() < 1e-10);
        assert_eq!(A.lag(0.0).mean, 1.0);
        assert_eq!(A.lag(0.0).decay, 1.0);
    }
}
