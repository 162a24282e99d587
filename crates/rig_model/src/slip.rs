//! The slip dynamics of Eq. (10)-(12) and the equilibrium torque of Eq. (15), written with the
//! constants of Eq. (17) (ERRATA 5, 7).

use crate::mechanics::RigMechanics;

/// Constants of the slip dynamics at a slip `lambda` (Eq. 17 corrected, ERRATA 7), with the
/// bearings neglected (as Eq. 10-12 do):
///
/// * `f(lambda) = C3 S Mg` (Eq. 11) and `g(lambda) = C3 S + C4` (Eq. 12), so that
///   `lambda dot = (f + g tau) / omega2` (Eq. 10);
/// * linearized at lambda*: `d(lambda dot)/d lambda = C1 S / (omega2 g*)`,
///   `d(lambda dot)/d tau = g* / omega2` (`C2 = 0`, `C5 = C3`, `C6 = C4`: six constants, two
///   of them zero or repeated, not eight).
///
/// For the documented rig at `lambda = 0.2`: `C1 = 1.013e4`, `C3 = -16.37`, `C4 = 133.5`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SlipConstants {
    /// `C1 = Mg r1 / (J1 J2)`.
    pub c1: f64,
    /// `C3 = -(r1^2 / (J1 r2) + r2 (1 - lambda) / J2)`.
    pub c3: f64,
    /// `C4 = r1 / (J1 r2)`.
    pub c4: f64,
}

impl RigMechanics {
    /// The constants of Eq. (10)-(12), (17) at slip `slip` ([`SlipConstants`]).
    pub fn slip_constants(&self, slip: f64) -> SlipConstants {
        let (r1, r2) = (self.upper_radius_m, self.lower_radius_m);
        let (j1, j2) = (self.upper_inertia_kg_m2, self.lower_inertia_kg_m2);
        SlipConstants {
            c1: self.lever_torque_nm * r1 / (j1 * j2),
            c3: -(r1 * r1 / (j1 * r2) + r2 * (1.0 - slip) / j2),
            c4: r1 / (j1 * r2),
        }
    }
}

impl SlipConstants {
    /// Eq. (12), the input function: `g(lambda) = C3 S + C4`, at friction factor
    /// `s = S(mu)` of Eq. (13) (1/m). At lambda* it is `g*`, the input gain of Eq. (17)
    /// times omega2.
    pub fn input_gain(&self, s: f64) -> f64 {
        self.c3 * s + self.c4
    }

    /// Eq. (11): `f(lambda) = C3 S Mg` (`Mg` = `lever_torque_nm`, the paper's tau_b).
    pub fn drift(&self, s: f64, lever_torque_nm: f64) -> f64 {
        s * lever_torque_nm * self.c3
    }

    /// Eq. (10): `lambda dot = (f(lambda) + g(lambda) tau) / omega2` (1/s) at brake torque
    /// `torque_nm` and road-wheel speed `omega2_rad_s`, with these constants' slip.
    pub fn slip_rate(
        &self,
        omega2_rad_s: f64,
        torque_nm: f64,
        s: f64,
        lever_torque_nm: f64,
    ) -> f64 {
        (self.drift(s, lever_torque_nm) + self.input_gain(s) * torque_nm) / omega2_rad_s
    }

    /// Eq. (15) with the sign of ERRATA 5: the equilibrium brake torque (N m) that holds
    /// these constants' slip lambda* at friction factor `s`, `tau* = -f / g =
    /// -S Mg C3 / (C3 S + C4)`, which multiplied out is
    /// `(J2 r1^2 S Mg + J1 r2^2 (1 - lambda*) S Mg) / (J2 r1 - J2 r1^2 S - J1 r2^2 (1 - lambda*) S)`
    /// (the print has `-` before the second term of the numerator). Meaningful where
    /// [`SlipConstants::input_gain`] is positive: elsewhere no brake torque holds that slip.
    pub fn equilibrium_torque_nm(&self, s: f64, lever_torque_nm: f64) -> f64 {
        -self.drift(s, lever_torque_nm) / self.input_gain(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RIG: RigMechanics = RigMechanics::INTECO;

    /// Eq. (15) corrected (ERRATA 5), multiplied out as printed.
    fn eq15_direct(rig: &RigMechanics, slip: f64, s: f64) -> f64 {
        let (r1, r2) = (rig.upper_radius_m, rig.lower_radius_m);
        let (j1, j2) = (rig.upper_inertia_kg_m2, rig.lower_inertia_kg_m2);
        let tb = rig.lever_torque_nm;
        let num = j2 * r1 * r1 * s * tb + j1 * r2 * r2 * (1.0 - slip) * s * tb;
        let den = j2 * r1 - j2 * r1 * r1 * s - j1 * r2 * r2 * (1.0 - slip) * s;
        num / den
    }

    #[test]
    fn constants_of_errata_7() {
        let c = RIG.slip_constants(0.2);
        assert!((c.c1 - 1.013e4).abs() < 0.5e1, "{}", c.c1);
        assert!((c.c3 + 16.37).abs() < 0.005, "{}", c.c3);
        assert!((c.c4 - 133.5).abs() < 0.05, "{}", c.c4);
    }

    #[test]
    fn equilibrium_torques_of_errata_8() {
        // ERRATA 8: 0.37 / 1.41 / 4.24 / 9.28 / 11.7 N m for mu 0.05 / 0.17 / 0.4 / 0.63 / 0.7
        // at lambda* = 0.2; (mu, printed tau*, half a unit of the last printed digit; 4.245
        // is printed 4.24, so a full unit there)
        let lever = RIG.lever();
        let c = RIG.slip_constants(0.2);
        for (mu, printed, half_digit) in [
            (0.05, 0.37, 0.005),
            (0.17, 1.41, 0.005),
            (0.4, 4.24, 0.01),
            (0.63, 9.28, 0.005),
            (0.7, 11.7, 0.05),
        ] {
            let s = lever.s_of_mu(mu).unwrap();
            assert!(c.input_gain(s) > 0.0);
            let tau = c.equilibrium_torque_nm(s, RIG.lever_torque_nm);
            assert!(
                (tau - printed).abs() <= half_digit,
                "mu {mu}: {tau} vs {printed}"
            );
        }
    }

    #[test]
    fn constant_form_of_eq15_is_the_direct_form() {
        let lever = RIG.lever();
        for slip in [0.05, 0.2, 0.5] {
            let c = RIG.slip_constants(slip);
            for i in 0..=100 {
                let mu = 0.01 + 1.2 * f64::from(i) / 100.0;
                let s = lever.s_of_mu(mu).unwrap();
                let direct = eq15_direct(&RIG, slip, s);
                let with_c = c.equilibrium_torque_nm(s, RIG.lever_torque_nm);
                assert_eq!(c.input_gain(s) > 0.0, direct > 0.0, "{slip} {mu}");
                assert!(
                    (with_c - direct).abs() <= 1e-12 * direct.abs(),
                    "{slip} {mu}: {with_c} vs {direct}"
                );
            }
        }
        // ERRATA 7's rounded constants C3 = -16.37, C4 = 133.5 in the form abs_rt's schedule
        // uses reproduce the direct form to their own rounding (4 digits)
        let printed = SlipConstants {
            c1: 1.013e4,
            c3: -16.37,
            c4: 133.5,
        };
        for mu in [0.05, 0.17, 0.4, 0.63, 0.7] {
            let s = lever.s_of_mu(mu).unwrap();
            let direct = eq15_direct(&RIG, 0.2, s);
            let rounded = printed.equilibrium_torque_nm(s, RIG.lever_torque_nm);
            assert!(
                (rounded - direct).abs() <= 1e-3 * direct,
                "{mu}: {rounded} vs {direct}"
            );
        }
    }

    #[test]
    fn slip_rate_vanishes_at_the_equilibrium_and_is_eq10() {
        let lever = RIG.lever();
        let (r1, r2) = (RIG.upper_radius_m, RIG.lower_radius_m);
        let (j1, j2) = (RIG.upper_inertia_kg_m2, RIG.lower_inertia_kg_m2);
        let tb = RIG.lever_torque_nm;
        for mu in [0.05, 0.4, 0.7] {
            let s = lever.s_of_mu(mu).unwrap();
            for slip in [0.1, 0.2, 0.6] {
                let c = RIG.slip_constants(slip);
                let tau = c.equilibrium_torque_nm(s, tb);
                assert!(c.slip_rate(80.0, tau, s, tb).abs() < 1e-12);
                // Eq. (11), (12) as printed
                let f = -r1 * r1 * s * tb / (j1 * r2) - r2 * (1.0 - slip) * s * tb / j2;
                let g = -r1 * r1 * s / (j1 * r2) - r2 * (1.0 - slip) * s / j2 + r1 / (j1 * r2);
                let want = (f + g * 3.0) / 80.0;
                assert!((c.slip_rate(80.0, 3.0, s, tb) - want).abs() < 1e-12 * want.abs());
            }
        }
    }
}
