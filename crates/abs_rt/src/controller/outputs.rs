//! What one tick returns: the duty, what it was computed from, the phase and the flags.

/// Status flags of one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Flags {
    /// A scheduling parameter was outside the box and was clamped.
    pub clamped: bool,
    /// The torque command was saturated (duty 0 or 1 by the limit).
    pub saturated: bool,
    /// The estimator reported a degraded state; the last good schedule was held.
    pub estimator_degraded: bool,
    /// The input tick did not advance by one.
    pub stale_input: bool,
    /// A non-finite value was replaced by the safe action.
    pub non_finite: bool,
    /// Below the cut-off speed: brake released.
    pub below_cutoff: bool,
    /// The schedule failed and the last good gain was used.
    pub gain_held: bool,
    /// Brake-work check (`supervision`): the brake impulse the estimated wheel speeds show
    /// does not match the commanded duty through the actuator model, for any actuator lag of
    /// the spec (x0.5 to x2): a brake delivering a fraction of its torque, or a speed estimate
    /// on the wrong scale. Latched until the request is withdrawn; the fallback law runs.
    pub work_implausible: bool,
    /// Encoder checks (`supervision`, `count_rate`): an encoder stopped counting while its
    /// wheel must turn, or its count rate stepped faster than its wheel can change speed.
    /// Latched until the request is withdrawn; the open-loop fallback runs.
    pub encoder_stopped: bool,
    /// The law's command was not finite (or a duty outside [0, 1]): the tick ran the safe
    /// action, the fixed-gain LQ law of the fallback (`SlipLaw`, module `law`).
    pub law_invalid: bool,
}

impl Flags {
    /// Any fault (not the normal saturation or clamping).
    pub fn fault(&self) -> bool {
        self.estimator_degraded
            || self.stale_input
            || self.non_finite
            || self.gain_held
            || self.work_implausible
            || self.encoder_stopped
            || self.law_invalid
    }
}

/// Controller phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum Phase {
    /// No brake request.
    #[default]
    Idle,
    /// Braking under control.
    Braking,
    /// Released below the cut-off speed (until the request is withdrawn).
    Released,
    /// Braking under the fallback law: a supervision check tripped (`Flags::work_implausible`,
    /// `Flags::encoder_stopped`); no cut-off on the untrusted speed estimate.
    Fallback,
}

/// Outputs of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// Brake PWM duty for the next tick, in [0, 1].
    pub duty: f64,
    /// Commanded brake torque (N m), before the actuator inverse.
    pub torque_cmd_nm: f64,
    /// Feedforward torque tau*(mu_hat) of Eq. (15) (N m), ramped.
    pub torque_ff_nm: f64,
    /// Estimated slip.
    pub slip_hat: f64,
    /// Slip reference.
    pub slip_ref: f64,
    /// Scheduling friction used.
    pub mu_hat: f64,
    /// Road parameter estimate.
    pub alpha_hat: f64,
    /// Estimated road speed (m/s).
    pub road_speed_hat_m_s: f64,
    /// Gain used on `[x1, slip error, torque deviation]`.
    pub gain: [f64; 3],
    /// Scheduling parameters theta1..theta6 (before clamping).
    pub theta: [f64; 6],
    /// Integral state x1 (s).
    pub integral_s: f64,
    /// Phase.
    pub phase: Phase,
    /// Flags.
    pub flags: Flags,
}

impl Outputs {
    /// A 64-bit FNV-1a digest of the bits of every field (the floats by `to_bits`, the phase
    /// and each flag as a byte), for replay tests on the host and on a target: equal digests
    /// mean bit-identical outputs (up to a 2^-64 collision). Not for anything else.
    pub fn bits_digest(&self) -> u64 {
        const PRIME: u64 = 0x0000_0100_0000_01b3;
        fn eat(h: u64, bytes: &[u8]) -> u64 {
            bytes
                .iter()
                .fold(h, |h, b| (h ^ u64::from(*b)).wrapping_mul(PRIME))
        }
        let mut h = 0xcbf2_9ce4_8422_2325;
        let scalars = [
            self.duty,
            self.torque_cmd_nm,
            self.torque_ff_nm,
            self.slip_hat,
            self.slip_ref,
            self.mu_hat,
            self.alpha_hat,
            self.road_speed_hat_m_s,
            self.integral_s,
        ];
        for v in scalars.iter().chain(&self.gain).chain(&self.theta) {
            h = eat(h, &v.to_bits().to_le_bytes());
        }
        let f = &self.flags;
        let small = [
            self.phase as u8,
            u8::from(f.clamped),
            u8::from(f.saturated),
            u8::from(f.estimator_degraded),
            u8::from(f.stale_input),
            u8::from(f.non_finite),
            u8::from(f.below_cutoff),
            u8::from(f.gain_held),
            u8::from(f.work_implausible),
            u8::from(f.encoder_stopped),
        ];
        let h = eat(h, &small);
        // a byte more only when set, so that the digests of the laws that never set it (every
        // built-in) stay those of the target-replay record
        if f.law_invalid { eat(h, &[1]) } else { h }
    }

    /// Brake released, nothing estimated yet: the outputs before the first tick, and the
    /// fields a tick does not set.
    pub(super) const IDLE: Self = Self {
        duty: 0.0,
        torque_cmd_nm: 0.0,
        torque_ff_nm: 0.0,
        slip_hat: 0.0,
        slip_ref: 0.0,
        mu_hat: 0.0,
        alpha_hat: 0.0,
        road_speed_hat_m_s: 0.0,
        gain: [0.0; 3],
        theta: [0.0; 6],
        integral_s: 0.0,
        phase: Phase::Idle,
        flags: Flags {
            clamped: false,
            saturated: false,
            estimator_degraded: false,
            stale_input: false,
            non_finite: false,
            below_cutoff: false,
            gain_held: false,
            work_implausible: false,
            encoder_stopped: false,
            law_invalid: false,
        },
    };

    /// The final guard of every tick, whatever went wrong before: the duty is finite and in
    /// [0, 1] (a non-finite duty releases the brake), and every reported value is finite
    /// (a non-finite one reads 0). Each replacement is flagged `non_finite`.
    pub(super) fn made_safe(mut self) -> Self {
        if !self.duty.is_finite() {
            self.duty = 0.0;
            self.flags.non_finite = true;
        }
        self.duty = self.duty.clamp(0.0, 1.0);
        let scalars = [
            &mut self.torque_cmd_nm,
            &mut self.torque_ff_nm,
            &mut self.slip_hat,
            &mut self.slip_ref,
            &mut self.mu_hat,
            &mut self.alpha_hat,
            &mut self.road_speed_hat_m_s,
            &mut self.integral_s,
        ];
        for v in scalars
            .into_iter()
            .chain(self.gain.iter_mut())
            .chain(self.theta.iter_mut())
        {
            if !v.is_finite() {
                *v = 0.0;
                self.flags.non_finite = true;
            }
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_digest_sees_every_field() {
        let base = Outputs::IDLE;
        let d = base.bits_digest();
        assert_eq!(d, Outputs::IDLE.bits_digest());
        let changed: [fn(&mut Outputs); 11] = [
            |o| o.duty = 1e-300,
            |o| o.integral_s = -0.0,
            |o| o.gain[2] = 1.0,
            |o| o.theta[5] = 1.0,
            |o| o.road_speed_hat_m_s = 1.0,
            |o| o.phase = Phase::Released,
            |o| o.flags.gain_held = true,
            |o| o.flags.clamped = true,
            |o| o.flags.work_implausible = true,
            |o| o.phase = Phase::Fallback,
            |o| o.flags.law_invalid = true,
        ];
        for (i, change) in changed.iter().enumerate() {
            let mut o = base;
            change(&mut o);
            assert_ne!(o.bits_digest(), d, "change {i}");
        }
    }

    #[test]
    fn the_guard_releases_a_non_finite_duty_and_zeroes_non_finite_values() {
        let mut o = Outputs::IDLE;
        o.duty = f64::NAN;
        o.theta[3] = f64::INFINITY;
        let safe = o.made_safe();
        assert_eq!((safe.duty, safe.theta[3]), (0.0, 0.0));
        assert!(safe.flags.non_finite);
        let mut o = Outputs::IDLE;
        o.duty = 1.5;
        let safe = o.made_safe();
        assert_eq!(safe.duty, 1.0);
        assert!(!safe.flags.non_finite);
    }
}
