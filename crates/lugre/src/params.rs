//! LuGre parameter sets and road presets.

/// Smallest road parameter alpha accepted by [`LugreParams::check_alpha`] (very grippy road).
pub const ALPHA_MIN: f64 = 0.05;
/// Largest road parameter alpha accepted by [`LugreParams::check_alpha`] (ice, twice frozen).
pub const ALPHA_MAX: f64 = 2.0;

/// Parameters of the LuGre tire friction model (Eq. 1-4).
///
/// The road parameter alpha is not part of the set: it is the quantity that changes with the
/// road and that the estimator tracks, so every function takes it separately.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
/// In serde formats every field is optional (defaults: [`LugreParams::RIG`]); unknown fields
/// are rejected.
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct LugreParams {
    /// sigma0, rubber longitudinal lumped stiffness (1/m).
    pub sigma0_per_m: f64,
    /// sigma1, rubber longitudinal lumped damping (s/m).
    pub sigma1_s_per_m: f64,
    /// sigma2, viscous relative damping (s/m).
    pub sigma2_s_per_m: f64,
    /// mu_c, normalized Coulomb friction (dimensionless).
    pub mu_coulomb: f64,
    /// mu_s, normalized static friction (dimensionless), `>= mu_coulomb`.
    pub mu_static: f64,
    /// v_s, Stribeck relative velocity (m/s).
    pub stribeck_speed_m_s: f64,
    /// beta, Stribeck curve exponent (dimensionless) of Eq. (3).
    pub stribeck_exponent: f64,
    /// L, contact patch length (m) of Eq. (4) (not the lever length of Eq. 8).
    pub patch_length_m: f64,
}

/// Scale applied to `mu_c`, `mu_s`, `sigma2` and `sigma1` of the published set to obtain
/// [`LugreParams::RIG`]: the least-squares fit of Table 2 (together with `sigma0 = 56.2`).
pub const RIG_FRICTION_SCALE: f64 = 0.1198;

impl LugreParams {
    /// The published LuGre set (Kayacan et al., ref. \[2\] of the paper). With the original
    /// (distributed) form of Eq. (4) it gives `mu(0.2)` far above Table 2 (ERRATA 2); kept for
    /// reference and comparison only.
    pub const PUBLISHED: Self = Self {
        sigma0_per_m: 40.0,
        sigma1_s_per_m: 4.9487,
        sigma2_s_per_m: 0.0018,
        mu_coulomb: 0.5,
        mu_static: 0.9,
        stribeck_speed_m_s: 12.5,
        stribeck_exponent: 0.5,
        patch_length_m: 0.25,
    };

    /// The rig set used by absrig (plant and estimator defaults). It reproduces Table 2:
    /// `mu(lambda = 0.2, 50 km/h) = 0.630 / 0.171 / 0.088` for alpha = 0.11 / 0.5 / 1.0.
    ///
    /// Justification, parameter by parameter (ERRATA 2):
    /// * `mu_c`, `mu_s`, `sigma2`: the published values times [`RIG_FRICTION_SCALE`] = 0.1198.
    ///   Scaling keeps the published Stribeck shape (ratio `mu_s / mu_c = 1.8`) and the
    ///   viscous-to-Coulomb ratio; one common factor is the least free parameter that lowers
    ///   the friction level to Table 2. The factor and `sigma0` are the least-squares solution
    ///   of the three Table 2 equations (residuals -0.0002 / +0.0010 / -0.0019).
    /// * `sigma0 = 56.2 1/m`: sets the small-slip slope `sigma0 L / 2 = 7.03` (per unit slip),
    ///   which fixes where the curves bend; fitted together with the scale.
    /// * `sigma1 = 4.9487 * 0.1198 = 0.593 s/m`: not fixed by the steady state. Keeping the
    ///   published 4.9487 with the scaled friction lets the transient `sigma1 dz/dt` term
    ///   reach two to three times the wet and frozen peaks at small slip; scaling it like the
    ///   other friction terms keeps the damping-to-friction ratio of the published set. See
    ///   [`crate::BristleStep`] and the crate tests for the documented transient bound.
    /// * `v_s = 12.5 m/s`, `beta = 0.5`, `L = 0.25 m`: published values, unchanged.
    pub const RIG: Self = Self {
        sigma0_per_m: 56.2,
        sigma1_s_per_m: 4.9487 * RIG_FRICTION_SCALE,
        sigma2_s_per_m: 0.0018 * RIG_FRICTION_SCALE,
        mu_coulomb: 0.5 * RIG_FRICTION_SCALE,
        mu_static: 0.9 * RIG_FRICTION_SCALE,
        stribeck_speed_m_s: 12.5,
        stribeck_exponent: 0.5,
        patch_length_m: 0.25,
    };

    /// Check every parameter: finite, positive (`sigma1`, `sigma2` may be zero),
    /// `mu_static >= mu_coulomb`. Returns the first offending field.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = [
            ("sigma0_per_m", self.sigma0_per_m),
            ("mu_coulomb", self.mu_coulomb),
            ("mu_static", self.mu_static),
            ("stribeck_speed_m_s", self.stribeck_speed_m_s),
            ("stribeck_exponent", self.stribeck_exponent),
            ("patch_length_m", self.patch_length_m),
        ];
        for (field, value) in positive {
            if !value.is_finite() || value <= 0.0 {
                return Err(ParamError::NotPositive { field, value });
            }
        }
        let non_negative = [
            ("sigma1_s_per_m", self.sigma1_s_per_m),
            ("sigma2_s_per_m", self.sigma2_s_per_m),
        ];
        for (field, value) in non_negative {
            if !value.is_finite() || value < 0.0 {
                return Err(ParamError::Negative { field, value });
            }
        }
        if self.mu_static < self.mu_coulomb {
            return Err(ParamError::StaticBelowCoulomb {
                mu_static: self.mu_static,
                mu_coulomb: self.mu_coulomb,
            });
        }
        Ok(())
    }

    /// Check a road parameter alpha: finite and in `[ALPHA_MIN, ALPHA_MAX]`.
    pub fn check_alpha(road_alpha: f64) -> Result<f64, ParamError> {
        if road_alpha.is_finite() && (ALPHA_MIN..=ALPHA_MAX).contains(&road_alpha) {
            Ok(road_alpha)
        } else {
            Err(ParamError::AlphaOutOfRange { value: road_alpha })
        }
    }
}

impl Default for LugreParams {
    fn default() -> Self {
        Self::RIG
    }
}

/// A parameter that cannot be used. `Copy`, no allocation; `Display` names the field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamError {
    /// The field must be finite and strictly positive.
    NotPositive {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// The field must be finite and non-negative.
    Negative {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// Static friction below Coulomb friction.
    StaticBelowCoulomb {
        /// mu_s given.
        mu_static: f64,
        /// mu_c given.
        mu_coulomb: f64,
    },
    /// Road parameter outside `[ALPHA_MIN, ALPHA_MAX]` or not finite.
    AlphaOutOfRange {
        /// Offending value.
        value: f64,
    },
}

impl core::fmt::Display for ParamError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Self::NotPositive { field, value } => {
                write!(f, "{field} = {value}: must be finite and > 0")
            }
            Self::Negative { field, value } => {
                write!(f, "{field} = {value}: must be finite and >= 0")
            }
            Self::StaticBelowCoulomb {
                mu_static,
                mu_coulomb,
            } => write!(
                f,
                "mu_static = {mu_static} is below mu_coulomb = {mu_coulomb}: need mu_static >= mu_coulomb"
            ),
            Self::AlphaOutOfRange { value } => write!(
                f,
                "road alpha = {value}: must be finite and in [{ALPHA_MIN}, {ALPHA_MAX}]"
            ),
        }
    }
}

impl core::error::Error for ParamError {}

/// Named road surfaces of Table 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum RoadPreset {
    /// Dry asphalt, alpha = 0.11, mu(0.2) = 0.63.
    Dry,
    /// Wet asphalt, alpha = 0.5, mu(0.2) = 0.17 (the rig's own surface).
    Wet,
    /// Frozen asphalt, alpha = 1.0, mu(0.2) = 0.09.
    Frozen,
}

impl RoadPreset {
    /// All presets, driest first.
    pub const ALL: [Self; 3] = [Self::Dry, Self::Wet, Self::Frozen];

    /// Road parameter alpha of Table 2.
    pub const fn alpha(self) -> f64 {
        match self {
            Self::Dry => 0.11,
            Self::Wet => 0.5,
            Self::Frozen => 1.0,
        }
    }

    /// Table 2's mu at lambda = 0.2 and 50 km/h.
    pub const fn table2_mu(self) -> f64 {
        match self {
            Self::Dry => 0.63,
            Self::Wet => 0.17,
            Self::Frozen => 0.09,
        }
    }

    /// Lower-case name (`dry`, `wet`, `frozen`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Dry => "dry",
            Self::Wet => "wet",
            Self::Frozen => "frozen",
        }
    }

    /// Parse a lower-case name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rig_set_is_valid_and_scaled() {
        LugreParams::RIG.validate().unwrap();
        LugreParams::PUBLISHED.validate().unwrap();
        let p = LugreParams::RIG;
        assert!((p.mu_coulomb - 0.0599).abs() < 1e-12);
        assert!((p.sigma1_s_per_m - 0.59285).abs() < 1e-4);
    }

    #[test]
    fn validation_names_the_field() {
        let bad = LugreParams {
            sigma0_per_m: f64::NAN,
            ..LugreParams::RIG
        };
        assert!(matches!(
            bad.validate(),
            Err(ParamError::NotPositive {
                field: "sigma0_per_m",
                ..
            })
        ));
        let bad = LugreParams {
            sigma1_s_per_m: -1.0,
            ..LugreParams::RIG
        };
        assert!(matches!(
            bad.validate(),
            Err(ParamError::Negative {
                field: "sigma1_s_per_m",
                ..
            })
        ));
        let bad = LugreParams {
            mu_static: 0.01,
            ..LugreParams::RIG
        };
        assert!(matches!(
            bad.validate(),
            Err(ParamError::StaticBelowCoulomb { .. })
        ));
    }

    #[test]
    fn alpha_range() {
        assert!(LugreParams::check_alpha(0.5).is_ok());
        assert!(LugreParams::check_alpha(f64::NAN).is_err());
        assert!(LugreParams::check_alpha(0.0).is_err());
        assert!(LugreParams::check_alpha(2.5).is_err());
    }

    #[test]
    fn preset_names_round_trip() {
        for p in RoadPreset::ALL {
            assert_eq!(RoadPreset::from_name(p.name()), Some(p));
        }
        assert_eq!(RoadPreset::from_name("gravel"), None);
    }
}
