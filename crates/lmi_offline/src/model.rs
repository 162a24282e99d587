//! The design model: slip dynamics of Eq. (10) linearized around the target slip (Eq. 14-17)
//! with the constants of Eq. (17) derived from the rig (ERRATA 7), the parameter box of
//! section 5.1 (ERRATA 6, 10) and the design weights.

use rig_model::{Lever, RigMechanics};
use serde::{Deserialize, Serialize};

use crate::SynthesisError;

/// Everything the synthesis reads (the checked-in `config/default.toml`). Every key has a
/// default; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesignConfig {
    /// The controller's own copy of the rig parameters.
    pub rig: DesignRig,
    /// Operating box and rate bounds.
    pub polytope: PolytopeSpec,
    /// LQ weights and LMI margin.
    pub weights: Weights,
    /// Solver options.
    pub solver: SolverOptions,
}

/// Rig parameters used by the design (the documented Inteco rig by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesignRig {
    /// r1, upper wheel radius (m).
    pub upper_radius_m: f64,
    /// r2, lower wheel radius (m).
    pub lower_radius_m: f64,
    /// J1 (kg m^2).
    pub upper_inertia_kg_m2: f64,
    /// J2 (kg m^2).
    pub lower_inertia_kg_m2: f64,
    /// tau_b = Mg, lever torque (N m).
    pub lever_torque_nm: f64,
    /// Lever length of Eq. (8) and (13) (m).
    pub lever_length_m: f64,
    /// Lever angle phi (theta of Eq. 8, 13) (degrees).
    pub lever_angle_deg: f64,
    /// Brake actuator rate c31 (1/s): the design model includes the 49 ms lag.
    pub actuator_rate_per_s: f64,
    /// Largest brake torque (N m), used for the rate bound of omega2.
    pub max_brake_torque_nm: f64,
}

impl Default for DesignRig {
    fn default() -> Self {
        Self {
            upper_radius_m: 0.0995,
            lower_radius_m: 0.099,
            upper_inertia_kg_m2: 7.53e-3,
            lower_inertia_kg_m2: 25.60e-3,
            lever_torque_nm: 19.62,
            lever_length_m: 0.370,
            lever_angle_deg: 65.61,
            actuator_rate_per_s: 20.37,
            max_brake_torque_nm: 9.03,
        }
    }
}

/// The parameter box of section 5.1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolytopeSpec {
    /// Target slip lambda* (Eq. 14).
    pub target_slip: f64,
    /// Road speed range `[lo, hi]` (km/h); theta1 = omega2 = v / r2 (Eq. 29, ERRATA 6).
    pub speed_kmh: [f64; 2],
    /// Friction range `[lo, hi]` (Eq. 28); theta2 = S(mu) of Eq. (13).
    pub mu: [f64; 2],
    /// Rate of omega2 `[lo, hi]` (rad/s^2): theta4. In braking the road wheel only
    /// decelerates; the largest deceleration is `Fn r2 mu / J2` at mu = 0.7 and full brake,
    /// about 340 rad/s^2 (ERRATA 10). Default [-350, 0].
    pub omega2_rate_rad_s2: [f64; 2],
    /// Rate of S(mu) `[lo, hi]` (1/s): theta5. abs_rt limits mu-hat to 50 1/s and
    /// dS/dmu <= 6.4 on the box, so |dS/dt| <= 320. It does not enter the LMI (the Lyapunov
    /// matrix does not depend on theta2): any rate is covered.
    pub s_rate_per_s: [f64; 2],
    /// Rate of theta3 `[lo, hi]`: theta6 = g* omega2' + omega2 C3 S', at most about
    /// 350 * 131 + 140 * 16.4 * 400 = 9.6e5. Does not enter the LMI either.
    pub theta3_rate: [f64; 2],
}

impl Default for PolytopeSpec {
    fn default() -> Self {
        Self {
            target_slip: 0.2,
            speed_kmh: [10.0, 50.0],
            mu: [0.05, 0.7],
            omega2_rate_rad_s2: [-350.0, 0.0],
            s_rate_per_s: [-400.0, 400.0],
            theta3_rate: [-1.0e6, 1.0e6],
        }
    }
}

/// Guaranteed-cost weights on `[integral of slip error, slip error, brake torque deviation,
/// slip rate]` and on the torque command, and the LMI margin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Weights {
    /// Diagonal of Q (units: 1/s^2 on the integral (s), 1 on slip, 1/(N m)^2 on torque,
    /// s^2 on the slip rate (1/s)). Must be >= 0.
    pub q_diag: [f64; 4],
    /// R on the torque command deviation (1/(N m)^2). Must be > 0.
    pub r: f64,
    /// Margin: every LMI is imposed as `<= -eps I` (`>= eps I`) in the scaled coordinates
    /// the solver sees, where the entries are of order 1.
    pub eps: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            q_diag: [1.0e4, 1.0, 0.0, 1e-3],
            r: 1e-3,
            eps: 1e-6,
        }
    }
}

/// Solver options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverOptions {
    /// Accept Clarabel's `AlmostSolved` status (the solution is still verified).
    pub accept_almost_solved: bool,
    /// Iteration limit (of each Clarabel solve).
    pub max_iter: u32,
    /// How the SDP is handed to Clarabel ([`SolveMethod`]). Left out of the parsed config's
    /// JSON (and so of [`crate::config_hash`]) while it is the default, so that the configs
    /// written before this key existed keep their hash.
    #[serde(skip_serializing_if = "SolveMethod::is_direct")]
    pub method: SolveMethod,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            accept_almost_solved: false,
            max_iter: 200,
            method: SolveMethod::Direct,
        }
    }
}

/// How the synthesis SDP is solved (`solver.method`). Both solve the same mathematical
/// problem (the one `--export-sdp` writes); they differ in what Clarabel is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolveMethod {
    /// One Clarabel solve of the assembled problem with Clarabel's default settings, as the
    /// checked-in table was made. Clarabel reports `Solved` there long before the optimum:
    /// its stopping tests are relative to the norms of the iterate (the LMI slacks reach
    /// 9e5), so `Solved` allowed an absolute dual residual of 5e-4 against an objective of
    /// 0.04. The answer is 2x the optimum and depends on the arithmetic (6.5 % between 1 and
    /// 2 BLAS threads); crate README "Solver".
    #[default]
    Direct,
    /// The conditioned solve of the crate's `rescale` module: duplicate vertex LMIs removed,
    /// a rough first point, then one solve with every variable and every LMI rescaled at that
    /// point (a change of variables and a congruence, which leave the feasible set and the
    /// optimum unchanged). It reaches the optimum CSDP finds to 1e-6 relative, whatever the
    /// BLAS threads.
    Rescaled,
}

impl SolveMethod {
    /// `true` for [`SolveMethod::Direct`] (the serde default, not serialized).
    pub fn is_direct(&self) -> bool {
        *self == Self::Direct
    }
}

/// Constants of the linearized slip dynamics (Eq. 17 corrected, ERRATA 7):
/// `d(lambda dot)/d lambda = C1 S / (omega2 g*)`, `d(lambda dot)/d tau = g* / omega2`, with
/// `g* = g(lambda*) = C3 S + C4` of Eq. (12): the shared [`rig_model::SlipConstants`].
pub use rig_model::SlipConstants;

impl DesignRig {
    /// The design's lever (Eq. 8, 13): `sin phi`, `cos phi` (libm, as on the target) of
    /// `phi = lever_angle_deg.to_radians()`. Not [`RigMechanics::lever_sin_cos`]
    /// (`deg * pi / 180`, which can differ in the last bit): the checked-in gain table was
    /// solved with this angle, and the synthesis is sensitive to the last bit of `sin phi`
    /// (see the CHANGELOG and the open issue on reproducible synthesis).
    /// The table's `LEVER_SIN_COS` is this lever's, and abs_rt's schedule uses it.
    pub fn lever(&self) -> Lever {
        let phi = self.lever_angle_deg.to_radians();
        Lever::from_sin_cos(self.lever_length_m, libm::sin(phi), libm::cos(phi))
    }

    /// `(sin phi, cos phi)` of [`DesignRig::lever`].
    pub fn lever_sin_cos(&self) -> (f64, f64) {
        let lever = self.lever();
        (lever.sin_phi(), lever.cos_phi())
    }

    /// Eq. (13): `S(mu) = mu / (L (sin phi - mu cos phi))`; `None` where the denominator is
    /// not positive (the lever's singularity) ([`Lever::s_of_mu`]).
    pub fn s_of_mu(&self, mu: f64) -> Option<f64> {
        self.lever().s_of_mu(mu)
    }

    /// `dS/dmu = sin phi / (L (sin phi - mu cos phi)^2)`.
    pub fn ds_dmu(&self, mu: f64) -> f64 {
        let (s, c) = self.lever_sin_cos();
        s / (self.lever_length_m * (s - mu * c).powi(2))
    }

    /// The design's rig as [`RigMechanics`], bearings neglected (as Eq. 10-17 do); for its
    /// lever use [`DesignRig::lever`].
    pub fn mechanics(&self) -> RigMechanics {
        RigMechanics {
            upper_radius_m: self.upper_radius_m,
            lower_radius_m: self.lower_radius_m,
            upper_inertia_kg_m2: self.upper_inertia_kg_m2,
            lower_inertia_kg_m2: self.lower_inertia_kg_m2,
            upper_viscous_nm_s: 0.0,
            lower_viscous_nm_s: 0.0,
            upper_static_nm: 0.0,
            lower_static_nm: 0.0,
            lever_torque_nm: self.lever_torque_nm,
            lever_length_m: self.lever_length_m,
            lever_angle_deg: self.lever_angle_deg,
        }
    }

    /// Constants of Eq. (17) at `target_slip` ([`RigMechanics::slip_constants`]).
    pub fn slip_constants(&self, target_slip: f64) -> SlipConstants {
        self.mechanics().slip_constants(target_slip)
    }

    /// Eq. (15) with the sign of ERRATA 5: the equilibrium brake torque (N m) that holds
    /// `target_slip` at friction `S` ([`SlipConstants::equilibrium_torque_nm`]).
    pub fn equilibrium_torque_nm(&self, s: f64, target_slip: f64) -> f64 {
        self.slip_constants(target_slip)
            .equilibrium_torque_nm(s, self.lever_torque_nm)
    }

    /// Eq. (10) with bearings neglected: `lambda dot` (1/s) at slip, omega2, torque and a
    /// friction `S` held fixed ([`SlipConstants::slip_rate`]).
    pub fn slip_rate(&self, slip: f64, omega2: f64, torque_nm: f64, s: f64) -> f64 {
        self.slip_constants(slip)
            .slip_rate(omega2, torque_nm, s, self.lever_torque_nm)
    }

    pub(crate) fn validate(&self) -> Result<(), SynthesisError> {
        let fields = [
            ("rig.upper_radius_m", self.upper_radius_m),
            ("rig.lower_radius_m", self.lower_radius_m),
            ("rig.upper_inertia_kg_m2", self.upper_inertia_kg_m2),
            ("rig.lower_inertia_kg_m2", self.lower_inertia_kg_m2),
            ("rig.lever_torque_nm", self.lever_torque_nm),
            ("rig.lever_length_m", self.lever_length_m),
            ("rig.actuator_rate_per_s", self.actuator_rate_per_s),
            ("rig.max_brake_torque_nm", self.max_brake_torque_nm),
        ];
        for (key, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(SynthesisError::invalid(key, value, "finite and > 0"));
            }
        }
        if !(self.lever_angle_deg.is_finite()
            && self.lever_angle_deg > 1.0
            && self.lever_angle_deg < 89.0)
        {
            return Err(SynthesisError::invalid(
                "rig.lever_angle_deg",
                self.lever_angle_deg,
                "(1, 89)",
            ));
        }
        Ok(())
    }
}

/// Number of scheduling parameters theta1..theta6 (section 5.1).
pub const N_PARAMS: usize = 6;

/// Number of vertices of the parameter box: one per choice of end of each parameter.
pub const VERTICES: usize = 1 << N_PARAMS;

/// Positions of the scheduling parameters in a vertex `[theta1, ..., theta6]`.
pub(crate) mod param {
    /// theta1 = omega2, the road wheel speed (rad/s).
    pub(crate) const OMEGA2: usize = 0;
    /// theta2 = S(mu), the friction factor of Eq. (13) (1/m).
    pub(crate) const FRICTION_FACTOR: usize = 1;
    /// theta3 = omega2 g*(S) (ERRATA 7).
    pub(crate) const OMEGA2_TIMES_GAIN: usize = 2;
    /// theta4 = d omega2 / dt (rad/s^2).
    pub(crate) const OMEGA2_RATE: usize = 3;
}

/// The box of the scheduling parameters, in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterBox {
    /// `[lo, hi]` of theta1 = omega2 (rad/s).
    pub theta1: [f64; 2],
    /// `[lo, hi]` of theta2 = S(mu) (1/m).
    pub theta2: [f64; 2],
    /// `[lo, hi]` of theta3 = omega2 g*(S) (rad/s / (kg m^2)).
    pub theta3: [f64; 2],
    /// `[lo, hi]` of theta4 = d omega2 / dt (rad/s^2).
    pub theta4: [f64; 2],
    /// `[lo, hi]` of theta5 = dS/dt.
    pub theta5: [f64; 2],
    /// `[lo, hi]` of theta6 = d theta3 / dt.
    pub theta6: [f64; 2],
}

impl ParameterBox {
    /// The six intervals in order.
    pub fn intervals(&self) -> [[f64; 2]; N_PARAMS] {
        [
            self.theta1,
            self.theta2,
            self.theta3,
            self.theta4,
            self.theta5,
            self.theta6,
        ]
    }

    /// Vertex `p` (0..[`VERTICES`]): bit `i` of `p` selects the upper end of theta_(i+1)
    /// (vertex 0 is all lower ends, vertex 63 all upper ends, as Theta_1 .. Theta_64 of
    /// section 5.1).
    pub fn vertex(&self, p: usize) -> [f64; N_PARAMS] {
        let iv = self.intervals();
        core::array::from_fn(|i| iv[i][(p >> i) & 1])
    }
}

/// The design model derived from a validated config.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DesignModel {
    /// Constants of Eq. (17).
    pub constants: SlipConstants,
    /// The parameter box.
    pub bounds: ParameterBox,
    /// Actuator rate c31 (1/s).
    pub actuator_rate_per_s: f64,
}

impl DesignConfig {
    /// Check every value and derive the design model. `theta3 = omega2 g*(S)` (ERRATA 7): as
    /// printed, `theta3 = omega2 S` puts box vertices where the descriptor coefficient
    /// `omega2 g*` vanishes, so no strict LMI solution exists; `omega2 g*(S)` carries the
    /// same information, is affine in the descriptor matrices and stays positive on the box.
    pub fn model(&self) -> Result<DesignModel, SynthesisError> {
        self.rig.validate()?;
        let p = &self.polytope;
        let slip = p.target_slip;
        if !(slip.is_finite() && slip > 0.0 && slip < 1.0) {
            return Err(SynthesisError::invalid(
                "polytope.target_slip",
                slip,
                "(0, 1)",
            ));
        }
        let [v_lo, v_hi] = p.speed_kmh;
        if !(v_lo.is_finite() && v_hi.is_finite() && v_lo > 0.0 && v_hi > v_lo) {
            return Err(SynthesisError::invalid2(
                "polytope.speed_kmh",
                p.speed_kmh,
                "0 < lo < hi, finite (a non-empty speed range)",
            ));
        }
        let [mu_lo, mu_hi] = p.mu;
        if !(mu_lo.is_finite() && mu_hi.is_finite() && mu_lo > 0.0 && mu_hi > mu_lo) {
            return Err(SynthesisError::invalid2(
                "polytope.mu",
                p.mu,
                "0 < lo < hi, finite",
            ));
        }
        let (Some(s_lo), Some(s_hi)) = (self.rig.s_of_mu(mu_lo), self.rig.s_of_mu(mu_hi)) else {
            return Err(SynthesisError::invalid2(
                "polytope.mu",
                p.mu,
                "S(mu) = mu / (L (sin phi - mu cos phi)) must be defined: mu < tan(phi)",
            ));
        };
        let c = self.rig.slip_constants(slip);
        let g_lo = c.input_gain(s_hi); // g* decreases with S (C3 < 0)
        if g_lo <= 0.0 {
            return Err(SynthesisError::invalid2(
                "polytope.mu",
                p.mu,
                "the input gain g*(S) = C3 S + C4 must stay positive on the box",
            ));
        }
        for (key, pair) in [
            ("polytope.omega2_rate_rad_s2", p.omega2_rate_rad_s2),
            ("polytope.s_rate_per_s", p.s_rate_per_s),
            ("polytope.theta3_rate", p.theta3_rate),
        ] {
            if !(pair[0].is_finite() && pair[1].is_finite() && pair[0] <= pair[1]) {
                return Err(SynthesisError::invalid2(key, pair, "finite, lo <= hi"));
            }
        }
        let w = &self.weights;
        for (i, q) in w.q_diag.iter().enumerate() {
            if !(q.is_finite() && *q >= 0.0) {
                return Err(SynthesisError::invalid(
                    [
                        "weights.q_diag[0]",
                        "weights.q_diag[1]",
                        "weights.q_diag[2]",
                        "weights.q_diag[3]",
                    ][i],
                    *q,
                    ">= 0 (Q must be positive semidefinite)",
                ));
            }
        }
        if !(w.r.is_finite() && w.r > 0.0) {
            return Err(SynthesisError::invalid(
                "weights.r",
                w.r,
                "> 0 (R must be positive definite)",
            ));
        }
        if !(w.eps.is_finite() && w.eps > 0.0 && w.eps < 1e-1) {
            return Err(SynthesisError::invalid("weights.eps", w.eps, "(0, 0.1)"));
        }
        let r2 = self.rig.lower_radius_m;
        let theta1 = [v_lo / 3.6 / r2, v_hi / 3.6 / r2];
        let g_hi = c.input_gain(s_lo);
        Ok(DesignModel {
            constants: c,
            bounds: ParameterBox {
                theta1,
                theta2: [s_lo, s_hi],
                theta3: [theta1[0] * g_lo, theta1[1] * g_hi],
                theta4: p.omega2_rate_rad_s2,
                theta5: p.s_rate_per_s,
                theta6: p.theta3_rate,
            },
            actuator_rate_per_s: self.rig.actuator_rate_per_s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_match_errata_7() {
        let c = DesignRig::default().slip_constants(0.2);
        assert!((c.c1 - 1.013e4).abs() < 5.0, "{}", c.c1);
        assert!((c.c3 + 16.37).abs() < 0.01, "{}", c.c3);
        assert!((c.c4 - 133.5).abs() < 0.1, "{}", c.c4);
    }

    #[test]
    fn constants_match_a_finite_difference_linearization_of_eq10() {
        let rig = DesignRig::default();
        let c = rig.slip_constants(0.2);
        for mu in [0.05, 0.17, 0.4, 0.7] {
            let s = rig.s_of_mu(mu).unwrap();
            let tau = rig.equilibrium_torque_nm(s, 0.2);
            for omega2 in [28.0, 80.0, 140.0] {
                assert!(
                    rig.slip_rate(0.2, omega2, tau, s).abs() < 1e-9,
                    "equilibrium"
                );
                let h = 1e-6;
                let d_slip = (rig.slip_rate(0.2 + h, omega2, tau, s)
                    - rig.slip_rate(0.2 - h, omega2, tau, s))
                    / (2.0 * h);
                let d_tau = (rig.slip_rate(0.2, omega2, tau + h, s)
                    - rig.slip_rate(0.2, omega2, tau - h, s))
                    / (2.0 * h);
                let g = c.input_gain(s);
                assert!(
                    (d_slip - c.c1 * s / (omega2 * g)).abs() < 1e-6 * d_slip.abs().max(1.0),
                    "{mu} {omega2}"
                );
                assert!((d_tau - g / omega2).abs() < 1e-8, "{mu} {omega2}");
            }
        }
    }

    #[test]
    fn equilibrium_torques_of_errata_8() {
        let rig = DesignRig::default();
        for (mu, tau) in [
            (0.05, 0.37),
            (0.17, 1.41),
            (0.4, 4.24),
            (0.63, 9.28),
            (0.7, 11.7),
        ] {
            let t = rig.equilibrium_torque_nm(rig.s_of_mu(mu).unwrap(), 0.2);
            assert!((t - tau).abs() < 0.01 * tau + 0.01, "{mu}: {t}");
        }
    }

    #[test]
    fn box_is_positive_where_the_print_is_not() {
        let m = DesignConfig::default().model().unwrap();
        let b = m.bounds;
        assert!((b.theta1[0] - 28.0584).abs() < 1e-3 && (b.theta1[1] - 140.2918).abs() < 1e-3);
        assert!(
            b.theta3[0] > 2300.0
                && b.theta3[0] < 2400.0
                && b.theta3[1] > 18000.0
                && b.theta3[1] < 18500.0
        );
        // as printed, theta3 = omega2 S: the descriptor coefficient C3 theta3 + C4 theta1
        // changes sign over the vertices
        let c = m.constants;
        let printed = [b.theta1[0] * b.theta2[0], b.theta1[1] * b.theta2[1]];
        let e_min = c.c3 * printed[1] + c.c4 * b.theta1[0];
        assert!(e_min < 0.0, "{e_min}");
    }
}
