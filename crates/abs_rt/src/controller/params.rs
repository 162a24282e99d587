//! What the controller is configured with: which law runs, its parameters, and why a set of
//! parameters is refused.

use crate::road_estimator::EstimatorParams;
use crate::{EstimatorError, gain_table};

/// Which controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ControllerKind {
    /// The paper's gain-scheduled LQ controller on the estimated friction (default).
    #[default]
    #[cfg_attr(feature = "serde", serde(rename = "gs"))]
    GainScheduled,
    /// `GainScheduled`, scheduled on the true friction given in `Inputs::true_mu`.
    Oracle,
    /// One vertex's gain (`ControllerParams::lqr_vertex`), no scheduling; same feedforward.
    LqrFixed,
    /// Speed-scheduled PI on the estimated slip, same start shaping and anti-windup.
    Pi,
    /// Threshold switching on the estimated slip: release above `lambda_ref + band`, full
    /// duty below `lambda_ref - band`, hold in between.
    BangBang,
    /// No ABS: full duty while braking.
    None,
}

impl ControllerKind {
    /// Command-line name.
    pub const fn name(self) -> &'static str {
        match self {
            Self::GainScheduled => "gs",
            Self::Oracle => "oracle",
            Self::LqrFixed => "lqr-fixed",
            Self::Pi => "pi",
            Self::BangBang => "bang-bang",
            Self::None => "none",
        }
    }

    /// All kinds, in scorecard order.
    pub const ALL: [Self; 6] = [
        Self::GainScheduled,
        Self::Oracle,
        Self::LqrFixed,
        Self::Pi,
        Self::BangBang,
        Self::None,
    ];

    /// Parse a command-line name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// PI gains, scheduled with speed: `K(omega2) = K_ref omega2 / omega_ref` (the plant's input
/// gain `g* / omega2` falls with speed).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PiParams {
    /// Proportional gain at `reference_omega_rad_s` (N m per unit slip).
    pub kp_nm: f64,
    /// Integral gain at `reference_omega_rad_s` (N m per unit slip per s).
    pub ki_nm_per_s: f64,
    /// Speed at which the gains above hold (rad/s).
    pub reference_omega_rad_s: f64,
}

/// Parameters of the controller (its own copy of everything it models).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ControllerParams {
    /// Which controller.
    pub kind: ControllerKind,
    /// The road estimator's parameters (rig model, actuator model, LuGre, noise).
    pub estimator: EstimatorParams,
    /// Slip target lambda* (must equal the gain table's, 0.2).
    pub target_slip: f64,
    /// Ramp time of the slip reference and the feedforward after brake onset (s).
    pub slip_ramp_s: f64,
    /// Release the brake below this road speed (m/s).
    pub cutoff_speed_m_s: f64,
    /// Largest rate of change of mu_hat (1/s).
    pub mu_rate_limit_per_s: f64,
    /// Vertex (0..64) whose gain `LqrFixed` uses.
    pub lqr_vertex: usize,
    /// PI gains.
    pub pi: PiParams,
    /// Half width of the bang-bang band (slip).
    pub bang_bang_band: f64,
    /// Ticks a stale input may hold the previous duty before the brake is released.
    pub stale_hold_ticks: u32,
}

impl ControllerParams {
    /// Defaults: gain-scheduled, documented rig, lambda* = 0.2, 20 ms ramp, 10 km/h cut-off.
    pub const DEFAULT: Self = Self {
        kind: ControllerKind::GainScheduled,
        estimator: EstimatorParams::DEFAULT,
        target_slip: 0.2,
        slip_ramp_s: 0.02,
        cutoff_speed_m_s: 10.0 / 3.6,
        mu_rate_limit_per_s: 50.0,
        lqr_vertex: 5,
        pi: PiParams {
            kp_nm: 100.0,
            ki_nm_per_s: 800.0,
            reference_omega_rad_s: 140.0,
        },
        bang_bang_band: 0.0,
        stale_hold_ticks: 5,
    };

    /// The same with another kind.
    pub const fn with_kind(kind: ControllerKind) -> Self {
        let mut p = Self::DEFAULT;
        p.kind = kind;
        p
    }

    /// The controller's own parameters are in range (the estimator's are checked by
    /// `RoadEstimator::new`, the fixed gain's matrices by `Controller::new`).
    pub(super) fn validate(&self) -> Result<(), ControllerError> {
        if (self.target_slip - gain_table::TARGET_SLIP).abs() > 1e-12 {
            return Err(ControllerError::Invalid(
                "target_slip (must equal the gain table's lambda*)",
            ));
        }
        let positive = [
            ("slip_ramp_s (must be finite and > 0)", self.slip_ramp_s),
            (
                "cutoff_speed_m_s (must be finite and > 0)",
                self.cutoff_speed_m_s,
            ),
            (
                "mu_rate_limit_per_s (must be finite and > 0)",
                self.mu_rate_limit_per_s,
            ),
            (
                "pi.reference_omega_rad_s (must be finite and > 0)",
                self.pi.reference_omega_rad_s,
            ),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControllerError::Invalid(name));
            }
        }
        if self.lqr_vertex >= crate::schedule::VERTICES {
            return Err(ControllerError::Invalid("lqr_vertex (must be below 64)"));
        }
        Ok(())
    }
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why a controller could not be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerError {
    /// The estimator's parameters are invalid.
    Estimator(EstimatorError),
    /// A controller parameter is invalid (its name in [`ControllerParams`] and the rule it
    /// breaks).
    Invalid(&'static str),
}

impl core::fmt::Display for ControllerError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Estimator(e) => write!(f, "controller's {e}"),
            Self::Invalid(what) => write!(f, "controller parameter {what} is invalid"),
        }
    }
}

impl core::error::Error for ControllerError {}

// The message of `ControllerError::Invalid("lqr_vertex ...")` names the vertex count.
const _: () = assert!(crate::schedule::VERTICES == 64);
