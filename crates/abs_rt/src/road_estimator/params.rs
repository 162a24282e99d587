//! The estimator's own parameter set (kept apart from the plant's `rig_sim::PlantParams`).

use lugre::{DynamicModel, LugreParams};
use ukf::MerweParams;

use super::EstimatorError;
use super::model::StateMatrix;

/// Rig mechanics as the estimator believes them (Eq. 5, 6, 8; ERRATA rig table): the
/// shared [`rig_model::RigMechanics`] (the plant's type too; lever angle in degrees,
/// `lever_angle_deg`). The estimator keeps its own values ([`EstimatorParams::rig`]).
pub use rig_model::RigMechanics;

/// The brake actuator as the estimator believes it, `dM/dt = c31 (b(u) - M)` (ERRATA 13
/// and rig table; `u` is the commanded duty): the shared [`rig_model::BrakeActuator`]
/// (`static_torque_nm` is `b(u)`, `duty_for_torque` its inverse).
pub use rig_model::BrakeActuator;

/// Which encoders the filter uses (the measurement vector).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum MeasurementMode {
    /// Both wheel angles from the two encoders (default): `y = [theta1, theta2]`.
    #[default]
    BothEncoders,
    /// Upper-wheel angle only, the paper's Eq. (22) (which measures omega1; here its
    /// integral, see the module docs): `y = [theta1]`.
    UpperEncoderOnly,
}

/// How the process model `f` is discretized at the period T.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Discretization {
    /// Default: exact exponential bristle update for frozen speeds
    /// ([`DynamicModel::advance`]), explicit midpoint (predictor-corrector) on the wheels
    /// with the exact mean friction of the step, exact actuator lag, trapezoid angles, brake
    /// stiction. Stable over the whole operating range (see the crate README).
    #[default]
    ExactBristleMidpoint,
    /// The paper's Eq. (27): forward Euler on every state. Unstable at 1 ms on much of the
    /// operating range (ERRATA 9); kept only to show that (tests, README table).
    ForwardEuler,
}

/// Process and measurement noise (per step of T, standard deviations).
///
/// `Q = diag(sd^2)` for the state `[z, omega1, omega2, alpha, M, theta1, theta2]`;
/// `R = diag(sd^2)` for the measured angles.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct NoiseTuning {
    /// Bristle deflection z (m per step).
    pub bristle_z_m: f64,
    /// Upper wheel speed (rad/s per step).
    pub upper_omega_rad_s: f64,
    /// Lower wheel speed (rad/s per step).
    pub lower_omega_rad_s: f64,
    /// Road parameter alpha (per step): the random-walk rate that lets alpha move.
    pub road_alpha: f64,
    /// Brake torque M (N m per step): absorbs actuator mismatch.
    pub brake_torque_nm: f64,
    /// Wheel angles (rad per step).
    pub angle_rad: f64,
    /// Measured angle (rad). Default: the quantization standard deviation `q / sqrt(12)`,
    /// `q = 2 pi / counts_per_rev`, times an inflation factor (see [`NoiseTuning::DEFAULT`]).
    pub angle_measurement_rad: f64,
}

impl NoiseTuning {
    /// Encoder quantum of the documented 4096-count encoder (rad).
    pub const COUNT_RAD: f64 = core::f64::consts::TAU / 4096.0;

    /// Default tuning (T = 1 ms); the README gives the reasoning and the sensitivity.
    pub const DEFAULT: Self = Self {
        bristle_z_m: 1e-6,
        upper_omega_rad_s: 0.02,
        lower_omega_rad_s: 0.005,
        road_alpha: 2e-3,
        brake_torque_nm: 0.01,
        angle_rad: 1e-6,
        // q / sqrt(12) = 4.4e-4 rad
        angle_measurement_rad: Self::COUNT_RAD / 3.464_101_615_137_754_6,
    };
}

impl NoiseTuning {
    /// The process noise `Q = diag(sd^2)` (state order `[z, omega1, omega2, alpha, M,
    /// theta1, theta2]`).
    pub fn process_covariance(&self) -> StateMatrix {
        StateMatrix::from_diagonal(&nalgebra::SVector::from([
            self.bristle_z_m * self.bristle_z_m,
            self.upper_omega_rad_s * self.upper_omega_rad_s,
            self.lower_omega_rad_s * self.lower_omega_rad_s,
            self.road_alpha * self.road_alpha,
            self.brake_torque_nm * self.brake_torque_nm,
            self.angle_rad * self.angle_rad,
            self.angle_rad * self.angle_rad,
        ]))
    }

    /// The variance of one measured angle (rad^2): `R = angle_measurement_rad^2 I`.
    pub fn angle_measurement_variance_rad2(&self) -> f64 {
        self.angle_measurement_rad * self.angle_measurement_rad
    }
}

impl Default for NoiseTuning {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Everything the road estimator needs. `Copy`; validated by [`EstimatorParams::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct EstimatorParams {
    /// Rig mechanics.
    pub rig: RigMechanics,
    /// Brake actuator model (input = commanded duty).
    pub actuator: BrakeActuator,
    /// LuGre parameters (default [`LugreParams::RIG`]).
    pub lugre: LugreParams,
    /// Friction model inside `f`: [`DynamicModel::AverageLumped`] (default, the plant's) or
    /// [`DynamicModel::PointContact`] (the paper's Eq. 23, biased: ERRATA 3).
    pub friction_model: DynamicModel,
    /// Discretization of `f` (default: exact bristle + midpoint wheels).
    pub discretization: Discretization,
    /// Measurement vector.
    pub measurement: MeasurementMode,
    /// Encoder counts per revolution (both wheels): 4096.
    pub encoder_counts_per_rev: u32,
    /// Period T (s): 1 ms.
    pub period_s: f64,
    /// Noise tuning.
    pub noise: NoiseTuning,
    /// Initial road parameter estimate: 0.5 (wet).
    pub initial_alpha: f64,
    /// Initial standard deviation of alpha.
    pub initial_alpha_std: f64,
    /// Lower box bound on alpha (UKF state constraint).
    pub alpha_min: f64,
    /// Upper box bound on alpha.
    pub alpha_max: f64,
    /// Initial brake torque (N m), normally 0 (brake released when the estimator starts).
    pub initial_brake_torque_nm: f64,
    /// Target slip lambda* at which the scheduling friction `mu_hat` is evaluated: 0.2.
    pub scheduling_slip: f64,
    /// Optional NIS gate (chi-square threshold); `None` (default) accepts every update.
    pub nis_gate: Option<f64>,
    /// Sigma-point parameters (the UKF's `spread_alpha`, not the road alpha; ERRATA 14).
    pub merwe: MerweParams,
    /// Largest plausible wheel speed (rad/s): a count jump beyond it between two ticks is
    /// treated as an encoder fault and the measurement is skipped.
    pub max_wheel_speed_rad_s: f64,
}

impl EstimatorParams {
    /// Defaults: the documented rig, lumped friction, both encoders, alpha_hat(0) = 0.5.
    pub const DEFAULT: Self = Self {
        rig: RigMechanics::INTECO,
        actuator: BrakeActuator::INTECO,
        lugre: LugreParams::RIG,
        friction_model: DynamicModel::AverageLumped,
        discretization: Discretization::ExactBristleMidpoint,
        measurement: MeasurementMode::BothEncoders,
        encoder_counts_per_rev: 4096,
        period_s: 1e-3,
        noise: NoiseTuning::DEFAULT,
        initial_alpha: 0.5,
        initial_alpha_std: 0.5,
        alpha_min: 0.05,
        alpha_max: 2.0,
        initial_brake_torque_nm: 0.0,
        scheduling_slip: 0.2,
        nis_gate: None,
        merwe: MerweParams {
            spread_alpha: 1.0,
            prior_beta: 2.0,
            secondary_kappa: 0.0,
        },
        max_wheel_speed_rad_s: 400.0,
    };

    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), EstimatorError> {
        let r = &self.rig;
        let positive = [
            ("rig.upper_radius_m", r.upper_radius_m),
            ("rig.lower_radius_m", r.lower_radius_m),
            ("rig.upper_inertia_kg_m2", r.upper_inertia_kg_m2),
            ("rig.lower_inertia_kg_m2", r.lower_inertia_kg_m2),
            ("rig.lever_torque_nm", r.lever_torque_nm),
            ("rig.lever_length_m", r.lever_length_m),
            ("rig.lever_angle_deg", r.lever_angle_deg),
            ("actuator.rate_per_s", self.actuator.rate_per_s),
            ("actuator.gain_nm", self.actuator.gain_nm),
            ("period_s", self.period_s),
            ("initial_alpha_std", self.initial_alpha_std),
            ("alpha_min", self.alpha_min),
            ("max_wheel_speed_rad_s", self.max_wheel_speed_rad_s),
            (
                "noise.angle_measurement_rad",
                self.noise.angle_measurement_rad,
            ),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(EstimatorError::InvalidParameter { field, value });
            }
        }
        let non_negative = [
            ("rig.upper_viscous_nm_s", r.upper_viscous_nm_s),
            ("rig.lower_viscous_nm_s", r.lower_viscous_nm_s),
            ("rig.upper_static_nm", r.upper_static_nm),
            ("rig.lower_static_nm", r.lower_static_nm),
            ("actuator.offset_nm", self.actuator.offset_nm),
            ("actuator.threshold_duty", self.actuator.threshold_duty),
            ("initial_brake_torque_nm", self.initial_brake_torque_nm),
            ("noise.bristle_z_m", self.noise.bristle_z_m),
            ("noise.upper_omega_rad_s", self.noise.upper_omega_rad_s),
            ("noise.lower_omega_rad_s", self.noise.lower_omega_rad_s),
            ("noise.road_alpha", self.noise.road_alpha),
            ("noise.brake_torque_nm", self.noise.brake_torque_nm),
            ("noise.angle_rad", self.noise.angle_rad),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(EstimatorError::InvalidParameter { field, value });
            }
        }
        if self.actuator.threshold_duty > 1.0 {
            return Err(EstimatorError::InvalidParameter {
                field: "actuator.threshold_duty",
                value: self.actuator.threshold_duty,
            });
        }
        if r.lever_angle_deg >= 90.0 {
            return Err(EstimatorError::InvalidParameter {
                field: "rig.lever_angle_deg",
                value: r.lever_angle_deg,
            });
        }
        if self.encoder_counts_per_rev == 0 {
            return Err(EstimatorError::InvalidParameter {
                field: "encoder_counts_per_rev",
                value: 0.0,
            });
        }
        if !(self.alpha_max.is_finite() && self.alpha_max > self.alpha_min) {
            return Err(EstimatorError::InvalidParameter {
                field: "alpha_max",
                value: self.alpha_max,
            });
        }
        if !(self.initial_alpha.is_finite()
            && self.initial_alpha >= self.alpha_min
            && self.initial_alpha <= self.alpha_max)
        {
            return Err(EstimatorError::InvalidParameter {
                field: "initial_alpha",
                value: self.initial_alpha,
            });
        }
        if !(self.scheduling_slip.is_finite()
            && self.scheduling_slip > 0.0
            && self.scheduling_slip < 1.0)
        {
            return Err(EstimatorError::InvalidParameter {
                field: "scheduling_slip",
                value: self.scheduling_slip,
            });
        }
        if let Some(g) = self.nis_gate
            && (g.is_nan() || g <= 0.0)
        {
            return Err(EstimatorError::InvalidParameter {
                field: "nis_gate",
                value: g,
            });
        }
        self.lugre.validate().map_err(EstimatorError::Friction)?;
        Ok(())
    }
}

impl Default for EstimatorParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}
