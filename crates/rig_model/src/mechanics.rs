//! Rig mechanics, bearings and the balance lever (Eq. 5, 6, 8, 13).

/// Mechanical parameters of the rig (Eq. 5-8, 13). Defaults: the documented Inteco rig
/// ([`RigMechanics::INTECO`]; ERRATA, rig table: the vendor manual's tables 1-4 and the
/// `abs_sim.mdl` mask).
///
/// In serde formats (feature `serde`) every field is optional (the rest keep the defaults)
/// and unknown fields are rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct RigMechanics {
    /// r1, radius of the upper (car) wheel (m).
    pub upper_radius_m: f64,
    /// r2, radius of the lower (road) wheel (m).
    pub lower_radius_m: f64,
    /// J1, moment of inertia of the upper wheel (kg m^2).
    pub upper_inertia_kg_m2: f64,
    /// J2, moment of inertia of the lower wheel (kg m^2).
    pub lower_inertia_kg_m2: f64,
    /// d1, viscous bearing friction of the upper wheel (N m s/rad).
    pub upper_viscous_nm_s: f64,
    /// d2, viscous bearing friction of the lower wheel (N m s/rad).
    pub lower_viscous_nm_s: f64,
    /// M10, static (Coulomb) bearing friction torque of the upper wheel (N m).
    pub upper_static_nm: f64,
    /// M20, static (Coulomb) bearing friction torque of the lower wheel (N m).
    pub lower_static_nm: f64,
    /// Mg, gravity and shock-absorber torque on the balance lever (N m); the paper's tau_b.
    pub lever_torque_nm: f64,
    /// L, distance from the contact point to the lever axis (m); the lever length of Eq. 8, 13
    /// (not the contact patch).
    pub lever_length_m: f64,
    /// phi, lever angle (degrees); the paper's theta in Eq. 8 and 13.
    pub lever_angle_deg: f64,
}

impl RigMechanics {
    /// The documented Inteco rig (ERRATA, rig table).
    pub const INTECO: Self = Self {
        upper_radius_m: 0.0995,
        lower_radius_m: 0.099,
        upper_inertia_kg_m2: 7.53e-3,
        lower_inertia_kg_m2: 25.60e-3,
        upper_viscous_nm_s: 1.1874e-4,
        lower_viscous_nm_s: 2.1468e-4,
        upper_static_nm: 0.0032,
        lower_static_nm: 0.0925,
        lever_torque_nm: 19.62,
        lever_length_m: 0.370,
        lever_angle_deg: 65.61,
    };

    /// Bearing torque of the upper wheel in Eq. (5), `d1 w1 + M10` while it turns forward
    /// (N m); `d1 w1` alone at rest.
    pub fn upper_bearing_nm(&self, w1_rad_s: f64) -> f64 {
        bearing_nm(self.upper_viscous_nm_s, self.upper_static_nm, w1_rad_s)
    }

    /// Bearing torque of the road wheel in Eq. (6), `d2 w2 + M20` while it turns forward
    /// (N m); `d2 w2` alone at rest.
    pub fn lower_bearing_nm(&self, w2_rad_s: f64) -> f64 {
        bearing_nm(self.lower_viscous_nm_s, self.lower_static_nm, w2_rad_s)
    }

    /// `(sin phi, cos phi)` of the lever angle (libm), with `phi = deg * pi / 180` evaluated
    /// in that order (not `f64::to_radians`, `deg * (pi / 180)`, which can differ in the last
    /// bit: the estimator's angle is defined by this expression, see the CHANGELOG).
    pub fn lever_sin_cos(&self) -> (f64, f64) {
        let phi = self.lever_angle_deg * core::f64::consts::PI / 180.0;
        (libm::sin(phi), libm::cos(phi))
    }

    /// The lever of Eq. (8), (13) with its `sin phi`, `cos phi` computed.
    pub fn lever(&self) -> Lever {
        let (sin_phi, cos_phi) = self.lever_sin_cos();
        Lever::from_sin_cos(self.lever_length_m, sin_phi, cos_phi)
    }

    /// Static normal force at `mu = 0` and no brake, Eq. (8): `Mg / (L sin phi)` (N); 58.2 N
    /// for the documented rig.
    pub fn static_normal_force_n(&self) -> f64 {
        self.lever_torque_nm / (self.lever_length_m * self.lever_sin_cos().0)
    }

    /// Largest `mu` for which the lever denominator `sin phi - mu cos phi` of Eq. (8) stays
    /// positive: `tan phi` (2.2 for the rig).
    pub fn lever_mu_limit(&self) -> f64 {
        self.lever().mu_limit()
    }
}

/// A bearing's torque, `d w + M0` while the wheel turns forward, `d w` alone at rest (N m).
fn bearing_nm(viscous_nm_s: f64, static_nm: f64, w_rad_s: f64) -> f64 {
    viscous_nm_s * w_rad_s + if w_rad_s > 0.0 { static_nm } else { 0.0 }
}

impl Default for RigMechanics {
    fn default() -> Self {
        Self::INTECO
    }
}

/// Floor of the lever denominator of Eq. (8), as a fraction of `L sin phi` (its value at
/// `mu = 0`): below it the denominator is replaced by the floor ([`Lever::denominator`]).
pub const LEVER_FLOOR_FRACTION: f64 = 0.05;

/// The balance lever of Eq. (8) and (13): its length `L` and angle phi, with `sin phi`,
/// `cos phi` and the denominator's floor precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lever {
    length_m: f64,
    sin_phi: f64,
    cos_phi: f64,
    floor_m: f64,
}

/// The lever denominator of Eq. (8) at a friction coefficient, `L (sin phi - mu cos phi)`,
/// guarded by its floor ([`Lever::denominator`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeverDenominator {
    /// The denominator (m), or `floor_m` where it would fall below it (or be NaN).
    pub value_m: f64,
    /// Its floor, `0.05 L sin phi` (m) ([`LEVER_FLOOR_FRACTION`]).
    pub floor_m: f64,
    /// `value_m` is the floor, not the denominator: Eq. (8) near its singularity
    /// `mu = tan phi` (ERRATA 15).
    pub guarded: bool,
}

impl Lever {
    /// A lever of length `length_m` (m) whose angle has the given sine and cosine (e.g. the
    /// design's, stored in a gain table).
    pub const fn from_sin_cos(length_m: f64, sin_phi: f64, cos_phi: f64) -> Self {
        Self {
            length_m,
            sin_phi,
            cos_phi,
            floor_m: LEVER_FLOOR_FRACTION * length_m * sin_phi,
        }
    }

    /// L (m).
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// `sin phi`.
    pub fn sin_phi(&self) -> f64 {
        self.sin_phi
    }

    /// `cos phi`.
    pub fn cos_phi(&self) -> f64 {
        self.cos_phi
    }

    /// The floor of the lever's denominator (m): [`LEVER_FLOOR_FRACTION`] of `L sin phi`.
    pub fn floor_m(&self) -> f64 {
        self.floor_m
    }

    /// `L (sin phi - mu cos phi)` unguarded.
    fn raw_denominator(&self, mu: f64) -> f64 {
        self.length_m * (self.sin_phi - mu * self.cos_phi)
    }

    /// The denominator of Eq. (8), `L (sin phi - mu cos phi)`, floored at
    /// `0.05 L sin phi`: Eq. (8) turns singular at `mu = tan phi`, which a transient of the
    /// LuGre damping term can reach (ERRATA 15); the floor keeps the normal force finite and
    /// the result says that it acted.
    pub fn denominator(&self, mu: f64) -> LeverDenominator {
        let denom = self.raw_denominator(mu);
        let guarded = denom.is_nan() || denom < self.floor_m;
        LeverDenominator {
            value_m: if guarded { self.floor_m } else { denom },
            floor_m: self.floor_m,
            guarded,
        }
    }

    /// Eq. (13): `S(mu) = mu / (L (sin phi - mu cos phi))` (1/m), the friction factor of the
    /// slip dynamics; `None` where the denominator is not positive (the lever's
    /// singularity, `mu >= tan phi`) or `mu` is not finite.
    pub fn s_of_mu(&self, mu: f64) -> Option<f64> {
        let d = self.raw_denominator(mu);
        (mu.is_finite() && d > 0.0).then(|| mu / d)
    }

    /// `tan phi`: where the denominator of Eq. (8) and (13) vanishes.
    pub fn mu_limit(&self) -> f64 {
        self.sin_phi / self.cos_phi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documented_rig_figures() {
        let rig = RigMechanics::INTECO;
        assert_eq!(RigMechanics::default(), rig);
        // ERRATA, rig table: Fn = Mg / (L sin phi) = 58.2 N
        let fn_static = rig.static_normal_force_n();
        assert!((fn_static - 58.2).abs() < 0.05, "{fn_static}");
        // independent: 19.62 / (0.37 sin 65.61 deg), sin 65.61 deg = 0.910755747...
        assert!((fn_static - 19.62 / (0.37 * 0.910_755_747_259_856)).abs() < 1e-12);
        assert!((rig.lever_mu_limit() - 2.2).abs() < 0.01);
        let (s, c) = rig.lever_sin_cos();
        assert!((s * s + c * c - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bearings_act_only_forward() {
        let rig = RigMechanics::INTECO;
        assert_eq!(rig.upper_bearing_nm(0.0), 0.0);
        assert_eq!(rig.lower_bearing_nm(0.0), 0.0);
        assert!((rig.upper_bearing_nm(100.0) - (1.1874e-2 + 0.0032)).abs() < 1e-15);
        assert!((rig.lower_bearing_nm(100.0) - (2.1468e-2 + 0.0925)).abs() < 1e-15);
    }

    #[test]
    fn lever_denominator_is_floored_near_the_singularity() {
        let lever = RigMechanics::INTECO.lever();
        let d = lever.denominator(0.5);
        assert!(!d.guarded);
        assert!((d.value_m - 0.37 * (lever.sin_phi() - 0.5 * lever.cos_phi())).abs() < 1e-15);
        assert!((d.floor_m - 0.05 * 0.37 * lever.sin_phi()).abs() < 1e-15);
        for mu in [lever.mu_limit(), 3.0, f64::NAN, f64::INFINITY] {
            let g = lever.denominator(mu);
            assert!(g.guarded && g.value_m == g.floor_m, "{mu}");
        }
    }

    #[test]
    fn s_of_mu_is_eq13_and_undefined_past_tan_phi() {
        let lever = RigMechanics::INTECO.lever();
        let s = lever.s_of_mu(0.4).unwrap();
        let (sin_phi, cos_phi) = RigMechanics::INTECO.lever_sin_cos();
        assert!((s - 0.4 / (0.37 * (sin_phi - 0.4 * cos_phi))).abs() < 1e-12);
        assert_eq!(lever.s_of_mu(0.0), Some(0.0));
        assert!(lever.s_of_mu(2.3).is_none());
        assert!(lever.s_of_mu(f64::NAN).is_none());
        assert!(lever.s_of_mu(f64::NEG_INFINITY).is_none());
    }
}
