//! Road estimator: an unscented Kalman filter on the rig model that identifies the LuGre road
//! parameter alpha from the brake duty command and the wheel encoders (section 3.4 of the
//! paper, Eq. 21-27, with the corrections of ERRATA 3, 4, 9, 12, 13, 14).
//!
//! ## Design
//!
//! * **State** (Eq. 21, extended): `[z, omega1, omega2, alpha, M, theta1, theta2]`. The
//!   brake torque `M` is a state propagated by the actuator model from the commanded duty
//!   (ERRATA 13: the torque is not measured), with process noise to absorb actuator
//!   mismatch. The wheel angles are states so that the encoder counts can be used as they
//!   come (see below).
//! * **Input**: the commanded PWM duty `u` of the tick that just ended (not the torque of
//!   Eq. 22).
//! * **Measurement**: wheel angles `theta_i = (counts_i + 1/2) 2 pi / N_counts` (the centre of
//!   the quantization cell of `floor`), both encoders by default or the upper one only (the
//!   paper's Eq. 22 measures `omega1`; its integral carries the same information without the
//!   differencing). Why angles and not differenced speeds: a differenced speed has the
//!   quantum `2 pi / 4096 / 1 ms = 1.53 rad/s` and its errors are those of two angles, so
//!   they are strongly (negatively) correlated from one tick to the next; the angle error is
//!   a single, bounded quantization error of `q / sqrt(12) = 4.4e-4 rad`, and the filter
//!   integrates the speed information over many ticks itself. `R = (q^2 / 12) I` (default;
//!   see [`NoiseTuning`]). The angles are states, so `h` is linear (a selection,
//!   [`H_BOTH_ENCODERS`] / [`H_UPPER_ENCODER`]) and the measurement update is the
//!   closed-form Kalman update [`ukf::Ukf::update_linear`], which the sigma-point update
//!   equals up to rounding.
//! * **Friction**: [`lugre::DynamicModel::AverageLumped`] (default, the plant's model) or
//!   [`lugre::DynamicModel::PointContact`] (Eq. 23; biased, ERRATA 3).
//! * **Discretization** (ERRATA 9): exact exponential bristle update with frozen speeds,
//!   explicit midpoint on the wheels, exact actuator lag, stiction clamp `omega1 >= 0`
//!   (ERRATA 12). The paper's forward Euler (Eq. 27) is unstable at T = 1 ms where
//!   `T a > 2` (see the README table and `tests/discretization.rs`).
//! * **Constraints**: alpha is boxed into `[alpha_min, alpha_max]` (UKF box constraint on
//!   the mean); speeds and torque are boxed to `>= 0`.
//!
//! ## Outputs ([`EstimatorOutput`])
//!
//! `alpha_hat`; the scheduling friction `mu_hat = lugre::steady_state_mu(alpha_hat,
//! lambda*, r2 omega2_hat)` at the target slip `lambda* = 0.2`; the instantaneous friction
//! `mu = sigma0 z + sigma1 z' + sigma2 v_rel` (Eq. 2) of the estimated state; the slip
//! estimate (Eq. 7); state, covariance, NIS and [`EstimatorHealth`] flags.
//!
//! ## Settling time (definition used by the tests and the README)
//!
//! `alpha_settle_s` is the time from brake onset after which
//! `|alpha_hat - alpha| / alpha <= 5 %` holds at every tick until the stop; see
//! [`AlphaSettle`].
//!
//! ## Failure handling
//!
//! `step` never panics. A non-finite duty rejects the whole tick (state unchanged,
//! [`EstimatorHealth::input_rejected`]). An implausible encoder step (backwards by more than
//! 2 counts, or faster than `max_wheel_speed_rad_s`, against the last accepted counts) skips
//! the measurement update; after [`MAX_REJECTED_IN_ROW`] in a row the counts are taken as a
//! new origin and the angles re-anchored. After lost samples,
//! [`RoadEstimator::step_after`] propagates the model over every elapsed period (at most
//! [`MAX_GAP_TICKS`]; after a longer gap the angles are re-anchored to the measurement), so
//! the count step of the gap is not read as a change of speed. A failed UKF stage is retried
//! with a symmetrized/jittered covariance; if it still fails the state is kept and the
//! covariance is reset to its initial value ([`EstimatorHealth::covariance_reset`]).

mod batch;
mod encoder_gate;
mod filter;
mod model;
mod params;
mod settle;

pub use encoder_gate::MAX_REJECTED_IN_ROW;
pub use model::{
    H_BOTH_ENCODERS, H_UPPER_ENCODER, IDX_ALPHA, IDX_TH1, IDX_TH2, IDX_TORQUE, IDX_W1, IDX_W2,
    IDX_Z, ProcessModel, STATE_DIM, StateMatrix, StateVector,
};
pub use params::{
    BrakeActuator, Discretization, EstimatorParams, MeasurementMode, NoiseTuning, RigMechanics,
};
pub use rig_model::WheelLoads;
pub use settle::AlphaSettle;

use encoder_gate::{CountSteps, Counts, EncoderGate, GateDecision};
use filter::{Filter, Propagation, WheelAngles};
use nalgebra::{SMatrix, SVector};
use ukf::UkfError;

/// Why an estimator could not be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EstimatorError {
    /// A parameter is out of range (field name and value).
    InvalidParameter {
        /// Dotted field name in [`EstimatorParams`].
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// The LuGre set is invalid.
    Friction(lugre::ParamError),
    /// The UKF rejected the noise matrices or the initial covariance.
    Filter(UkfError),
}

impl core::fmt::Display for EstimatorError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::InvalidParameter { field, value } => {
                write!(f, "estimator parameter {field} = {value} is out of range")
            }
            Self::Friction(e) => write!(f, "estimator LuGre parameters: {e}"),
            Self::Filter(e) => write!(f, "estimator filter setup: {e}"),
        }
    }
}

impl core::error::Error for EstimatorError {}

/// What the controller knows at the end of a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorInput {
    /// Commanded brake PWM duty in `[0, 1]` that was applied over the tick just ended.
    pub duty: f64,
    /// Upper wheel encoder count at the end of the tick.
    pub upper_counts: i64,
    /// Lower wheel encoder count at the end of the tick.
    pub lower_counts: i64,
}

/// Health flags of one step. All `false` / `0` on a normal step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EstimatorHealth {
    /// The filter is not running yet (first tick: counts latched; the second tick sets the
    /// speeds from the count differences).
    pub initializing: bool,
    /// The input was rejected (non-finite duty): nothing was done, state unchanged.
    pub input_rejected: bool,
    /// The measurement update was skipped (implausible count jump) or gated out (NIS).
    pub measurement_rejected: bool,
    /// The predict step failed even after covariance repair (state kept).
    pub predict_failed: bool,
    /// The update step failed even after covariance repair (prior kept).
    pub update_failed: bool,
    /// A covariance needed symmetrization or jitter.
    pub covariance_repaired: bool,
    /// The covariance was reset to its initial value after a failure.
    pub covariance_reset: bool,
    /// alpha_hat sits on one of its box bounds.
    pub alpha_at_bound: bool,
    /// The estimated upper wheel is locked (`omega1_hat = 0`).
    pub wheel_locked: bool,
    /// The encoder counts were implausible again right after they had been taken as a new
    /// origin (`MAX_REJECTED_IN_ROW` rejections twice in a row): the encoder looks broken;
    /// the estimate runs on the model alone.
    pub encoder_fault: bool,
}

impl EstimatorHealth {
    /// `true` if anything went wrong on this step (initializing and lock do not count).
    pub fn degraded(&self) -> bool {
        self.input_rejected
            || self.measurement_rejected
            || self.predict_failed
            || self.update_failed
            || self.covariance_reset
            || self.encoder_fault
    }
}

/// Named view of the state vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatedState {
    /// Bristle deflection z (m).
    pub bristle_z_m: f64,
    /// Upper wheel speed omega1 (rad/s).
    pub upper_omega_rad_s: f64,
    /// Lower wheel speed omega2 (rad/s).
    pub lower_omega_rad_s: f64,
    /// Road parameter alpha.
    pub road_alpha: f64,
    /// Brake torque capacity M (N m).
    pub brake_torque_nm: f64,
    /// Upper wheel angle (rad).
    pub upper_angle_rad: f64,
    /// Lower wheel angle (rad).
    pub lower_angle_rad: f64,
}

impl EstimatedState {
    /// From the state vector.
    pub fn from_vector(x: &StateVector) -> Self {
        Self {
            bristle_z_m: x[IDX_Z],
            upper_omega_rad_s: x[IDX_W1],
            lower_omega_rad_s: x[IDX_W2],
            road_alpha: x[IDX_ALPHA],
            brake_torque_nm: x[IDX_TORQUE],
            upper_angle_rad: x[IDX_TH1],
            lower_angle_rad: x[IDX_TH2],
        }
    }
}

/// Result of one estimator step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorOutput {
    /// Road parameter estimate alpha_hat.
    pub road_alpha: f64,
    /// Its standard deviation (from the covariance).
    pub road_alpha_std: f64,
    /// Scheduling friction `mu_hat = lugre::steady_state_mu(alpha_hat, lambda*, r2 omega2_hat)`
    /// at the target slip `lambda* = EstimatorParams::scheduling_slip` (distributed steady
    /// state, ERRATA 1; Table 2 values at 50 km/h).
    pub scheduling_mu: f64,
    /// Instantaneous friction of the estimated state, Eq. (2).
    pub instantaneous_mu: f64,
    /// Slip estimate, Eq. (7): `(r2 w2 - r1 w1) / (r2 w2)`, 0 if `w2 = 0`.
    pub slip: f64,
    /// Normal force of the estimated state, Eq. (8) (N).
    pub normal_force_n: f64,
    /// Road-wheel acceleration of the estimated state, Eq. (6) with bearings (rad/s^2).
    pub lower_accel_rad_s2: f64,
    /// The state.
    pub state: EstimatedState,
    /// The state covariance.
    pub covariance: StateMatrix,
    /// NIS of the last measurement update (`None` if there was none this step).
    pub nis: Option<f64>,
    /// Health flags.
    pub health: EstimatorHealth,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Nothing seen yet.
    Empty,
    /// First counts latched.
    Latched(Counts),
    /// Filter running.
    Running,
}

/// Largest number of tick periods [`RoadEstimator::step_after`] propagates after lost samples.
/// It bounds the work of one call to this many predicts plus one update.
pub const MAX_GAP_TICKS: u32 = 4;

/// The road estimator. Plain `Copy` data, no allocation, no panics on the step path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadEstimator {
    model: ProcessModel,
    filter: Filter,
    p0: StateMatrix,
    phase: Phase,
    /// Plausibility of the counts against the last accepted ones.
    gate: EncoderGate,
    /// The model's angles lag the counts (fewer periods propagated than elapsed): re-anchor
    /// at the next plausible sample instead of updating.
    angles_stale: bool,
    count_rad: f64,
    last_output: EstimatorOutput,
}

impl RoadEstimator {
    /// Builds the estimator. The filter starts at the second [`RoadEstimator::step`] (the
    /// first latches the counts, the second sets the speeds from their differences).
    pub fn new(params: EstimatorParams) -> Result<Self, EstimatorError> {
        params.validate()?;
        let model = ProcessModel::new(&params);
        let q = params.noise.process_covariance();
        let count_rad = core::f64::consts::TAU / f64::from(params.encoder_counts_per_rev);
        let speed_quantum = count_rad / params.period_s;
        let p0 = SMatrix::<f64, STATE_DIM, STATE_DIM>::from_diagonal(&SVector::from([
            // mu up to 0.1 from z: 2 mm
            2e-3 * 2e-3,
            // one count per tick
            speed_quantum * speed_quantum,
            speed_quantum * speed_quantum,
            params.initial_alpha_std * params.initial_alpha_std,
            0.1 * 0.1,
            count_rad * count_rad / 12.0,
            count_rad * count_rad / 12.0,
        ]));
        let x0 = SVector::from([
            0.0,
            0.0,
            0.0,
            params.initial_alpha,
            params.initial_brake_torque_nm,
            0.0,
            0.0,
        ]);
        let filter = Filter::new(&params, x0, p0, q)?;
        let max_count_jump = params.max_wheel_speed_rad_s * params.period_s / count_rad + 2.0;
        let lower_measured = params.measurement == MeasurementMode::BothEncoders;
        let mut est = Self {
            model,
            filter,
            p0,
            phase: Phase::Empty,
            gate: EncoderGate::new(max_count_jump, lower_measured),
            angles_stale: false,
            count_rad,
            last_output: EstimatorOutput {
                road_alpha: params.initial_alpha,
                road_alpha_std: params.initial_alpha_std,
                scheduling_mu: 0.0,
                instantaneous_mu: 0.0,
                slip: 0.0,
                normal_force_n: 0.0,
                lower_accel_rad_s2: 0.0,
                state: EstimatedState::from_vector(&x0),
                covariance: p0,
                nis: None,
                health: EstimatorHealth {
                    initializing: true,
                    ..EstimatorHealth::default()
                },
            },
        };
        est.last_output = est.output(None, est.last_output.health);
        Ok(est)
    }

    /// The parameters.
    pub fn params(&self) -> &EstimatorParams {
        self.model.params()
    }

    /// The process model (for analysis).
    pub fn model(&self) -> &ProcessModel {
        &self.model
    }

    /// The last output.
    pub fn last_output(&self) -> &EstimatorOutput {
        &self.last_output
    }

    /// Current state vector.
    pub fn state(&self) -> StateVector {
        *self.filter.get().state()
    }

    /// Current covariance.
    pub fn covariance(&self) -> StateMatrix {
        *self.filter.get().covariance()
    }

    /// Sets the upper wheel's rolling radius of the model (m), for a calibration of the
    /// radius ratio (the controller's `radius_calibration`): the process model is rebuilt
    /// with it, the state and covariance are kept (the angle states are wheel angles, which do
    /// not depend on the radius). Refused, nothing changed, if the radius is not finite and
    /// positive.
    pub fn set_upper_radius_m(&mut self, radius_m: f64) -> Result<(), EstimatorError> {
        let mut params = *self.params();
        params.rig.upper_radius_m = radius_m;
        params.validate()?;
        self.model = ProcessModel::new(&params);
        let health = self.last_output.health;
        self.last_output = self.output(self.last_output.nis, health);
        Ok(())
    }

    /// Puts the road parameter back to its prior: `alpha_hat = initial_alpha` with standard
    /// deviation `initial_alpha_std`, uncorrelated with the other states, which keep their
    /// estimates. For the start of a brake application: before it the slip is near zero,
    /// where the friction does not depend on alpha (the slope at zero slip is
    /// `sigma0 L / 2 + sigma2 v`), and the road wheel may be driven by its motor, which the
    /// model does not include, so whatever alpha did meanwhile is not information about the
    /// road. Does nothing before the filter runs. Fails (state unchanged) only if the
    /// covariance is not positive definite.
    pub fn reset_road_prior(&mut self) -> Result<(), UkfError> {
        if self.phase != Phase::Running {
            return Ok(());
        }
        let prm = self.params();
        let (alpha0, alpha_var) = (
            prm.initial_alpha,
            prm.initial_alpha_std * prm.initial_alpha_std,
        );
        let mut x = self.state();
        x[IDX_ALPHA] = alpha0;
        let mut p = self.covariance();
        for i in 0..STATE_DIM {
            p[(i, IDX_ALPHA)] = 0.0;
            p[(IDX_ALPHA, i)] = 0.0;
        }
        p[(IDX_ALPHA, IDX_ALPHA)] = alpha_var;
        // `reset_covariance` checks before it changes anything, and `set_state` can only
        // fail on a non-finite state, ruled out first: on an error nothing has changed
        if !x.iter().all(|v| v.is_finite()) {
            return Err(UkfError::NonFinite {
                stage: ukf::Stage::Reset,
            });
        }
        let f = self.filter.get_mut();
        f.reset_covariance(p).and_then(|()| f.set_state(x))?;
        let health = self.last_output.health;
        self.last_output = self.output(self.last_output.nis, health);
        Ok(())
    }

    /// One tick: predict over T with the duty, update with the encoder counts.
    pub fn step(&mut self, input: &EstimatorInput) -> EstimatorOutput {
        self.step_after(input, 1)
    }

    /// A tick that ends `elapsed_ticks` periods after the last one (1 normally; more when
    /// samples were lost on the way): predict over every elapsed period with `input.duty`
    /// (the caller's best knowledge of what the brake held meanwhile), then update with the
    /// encoder counts, so the angle measurement and the model's angles refer to the same time. At most
    /// [`MAX_GAP_TICKS`] periods are propagated (bounded work per call); after a longer gap
    /// the angle states are re-anchored to the next plausible measurement instead of updated
    /// (flagged as a rejected measurement), since the model's angles are then behind. 0
    /// counts as 1. A call with a non-finite duty is rejected whole and does not count as a
    /// tick: the caller passes the periods it covered with the next call.
    pub fn step_after(&mut self, input: &EstimatorInput, elapsed_ticks: u32) -> EstimatorOutput {
        let elapsed = elapsed_ticks.max(1);
        if !input.duty.is_finite() {
            return self.reject_input();
        }
        let counts = Counts {
            upper: input.upper_counts,
            lower: input.lower_counts,
        };
        match self.phase {
            Phase::Empty => self.latch(counts),
            Phase::Latched(latched) => self.start(latched, counts, elapsed),
            Phase::Running => self.track(input.duty, counts, elapsed),
        }
    }

    /// A non-finite duty: nothing is done, the last output is repeated with no NIS and only
    /// `input_rejected` (and `initializing` before the filter runs) set.
    fn reject_input(&self) -> EstimatorOutput {
        let mut out = self.last_output;
        out.nis = None;
        out.health = EstimatorHealth {
            input_rejected: true,
            initializing: self.phase != Phase::Running,
            ..EstimatorHealth::default()
        };
        out
    }

    /// First initialization phase: the first counts are latched, to difference with the next.
    fn latch(&mut self, counts: Counts) -> EstimatorOutput {
        self.phase = Phase::Latched(counts);
        self.gate.set_reference(counts);
        let health = EstimatorHealth {
            initializing: true,
            ..EstimatorHealth::default()
        };
        self.emit(None, health)
    }

    /// Second initialization phase: the filter starts from the mean speeds since the latched
    /// counts and the measured angles. Implausible steps latch the new counts instead.
    fn start(&mut self, latched: Counts, counts: Counts, elapsed: u32) -> EstimatorOutput {
        let steps = counts.steps_since(latched);
        let mut health = EstimatorHealth {
            initializing: true,
            ..EstimatorHealth::default()
        };
        if !self.gate.plausible(steps, elapsed) {
            self.phase = Phase::Latched(counts);
            health.measurement_rejected = true;
            return self.emit(None, health);
        }
        let x = self.initial_state(counts, steps, elapsed);
        if self.filter.get_mut().set_state(x).is_err() {
            health.update_failed = true;
            return self.emit(None, health);
        }
        self.phase = Phase::Running;
        self.gate.set_reference(counts);
        self.emit(None, EstimatorHealth::default())
    }

    /// The state the filter starts from: the mean wheel speeds of the count steps over the
    /// elapsed periods (0 for a step that is not forward), the measured angles, the initial
    /// brake torque; the bristle state and alpha keep their initial values.
    fn initial_state(&self, counts: Counts, steps: CountSteps, elapsed: u32) -> StateVector {
        let scale = self.count_rad / (self.params().period_s * f64::from(elapsed));
        let mut x = self.state();
        x[IDX_W1] = if steps.upper > 0.0 {
            steps.upper * scale
        } else {
            0.0
        };
        x[IDX_W2] = if !self.gate.step_in_range(steps.lower, elapsed) {
            // upper-only mode with implausible lower counts: start at zero slip
            let r = &self.params().rig;
            x[IDX_W1] * r.upper_radius_m / r.lower_radius_m
        } else if steps.lower > 0.0 {
            steps.lower * scale
        } else {
            0.0
        };
        x[IDX_TH1] = self.angle(counts.upper);
        x[IDX_TH2] = self.angle(counts.lower);
        x[IDX_TORQUE] = self.params().initial_brake_torque_nm;
        x
    }

    /// The running phase: the encoder gate decides, the model is propagated over the elapsed
    /// periods (at most [`MAX_GAP_TICKS`]), then the angles are updated with, re-anchored to,
    /// or not told the measurement.
    fn track(&mut self, duty: f64, counts: Counts, elapsed: u32) -> EstimatorOutput {
        let mut health = EstimatorHealth::default();
        // the model's angles lag the counts when fewer periods were propagated than elapsed
        // (now or at an earlier call whose sample was rejected)
        let lagging = self.angles_stale || elapsed > MAX_GAP_TICKS;
        let decision = self.gate.judge(counts, elapsed, lagging);
        health.encoder_fault = self.gate.encoder_fault();
        let angles = WheelAngles {
            upper_rad: self.angle(counts.upper),
            lower_rad: self.angle(counts.lower),
        };
        let propagation = Propagation {
            model: &self.model,
            duty,
            period_s: self.params().period_s,
            predicts: elapsed.min(MAX_GAP_TICKS),
            fallback_covariance: &self.p0,
        };
        let measured = (decision == GateDecision::Update).then_some(angles);
        let nis = self
            .filter
            .get_mut()
            .predict_then_update(&propagation, measured, &mut health);
        if decision != GateDecision::Update {
            health.measurement_rejected = true;
        }
        // a failed predict did not advance the state: its angles lag too
        self.angles_stale =
            (lagging && decision != GateDecision::Reanchor) || health.predict_failed;
        if decision == GateDecision::Reanchor {
            self.reanchor(angles, &mut health);
        }
        self.emit(nis, health)
    }

    /// Re-anchoring: after a long gap the model's angles are up to [`MAX_GAP_TICKS`] periods
    /// of rotation behind, after repeated glitches the counts have a new origin: the angle
    /// states take the measured angles (speeds, torque and alpha keep the model's
    /// propagation). If that fails the angles still lag.
    fn reanchor(&mut self, angles: WheelAngles, health: &mut EstimatorHealth) {
        let ok = self.filter.get_mut().anchor_angles(angles).is_ok();
        health.update_failed |= !ok;
        self.angles_stale |= !ok;
    }

    /// The angle of the centre of a count's quantization cell (rad).
    fn angle(&self, counts: i64) -> f64 {
        (counts as f64 + 0.5) * self.count_rad
    }

    /// The output of this step, kept as `last_output`.
    fn emit(&mut self, nis: Option<f64>, health: EstimatorHealth) -> EstimatorOutput {
        let out = self.output(nis, health);
        self.last_output = out;
        out
    }

    fn output(&self, nis: Option<f64>, mut health: EstimatorHealth) -> EstimatorOutput {
        let x = self.state();
        // borrowed: copied once, into the output
        let p = self.filter.get().covariance();
        let prm = self.params();
        let r = &prm.rig;
        let alpha = x[IDX_ALPHA];
        let w1 = if x[IDX_W1] > 0.0 { x[IDX_W1] } else { 0.0 };
        let w2 = if x[IDX_W2] > 0.0 { x[IDX_W2] } else { 0.0 };
        let v = r.lower_radius_m * w2;
        let slip = if v > 0.0 {
            (v - r.upper_radius_m * w1) / v
        } else {
            0.0
        };
        let alpha_mu = self.model.friction_alpha(alpha);
        health.alpha_at_bound = alpha <= prm.alpha_min || alpha >= prm.alpha_max;
        health.wheel_locked = self.phase == Phase::Running && w1 == 0.0;
        let var_alpha = p[(IDX_ALPHA, IDX_ALPHA)];
        let instantaneous_mu = self.model.instantaneous_mu(&x);
        let loads = self.model.loads_with_mu(&x, instantaneous_mu);
        EstimatorOutput {
            road_alpha: alpha,
            road_alpha_std: if var_alpha > 0.0 {
                fmath::sqrt(var_alpha)
            } else {
                0.0
            },
            scheduling_mu: lugre::steady_state_mu(&prm.lugre, alpha_mu, prm.scheduling_slip, v),
            instantaneous_mu,
            slip,
            normal_force_n: loads.normal_force_n,
            lower_accel_rad_s2: loads.lower_accel_rad_s2,
            state: EstimatedState::from_vector(&x),
            covariance: *p,
            nis,
            health,
        }
    }
}
