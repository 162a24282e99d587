//! What the engine hands its observers: one [`TickRecord`] per simulated tick and the
//! [`Event`]s that mark the run's discrete moments.
//!
//! Both are plain `Copy` data, so a sink may queue them without allocating (the MCAP writer
//! thread of a paced run), and every column of every log derives from them through the field
//! table of [`crate::fields`].

use abs_rt::EstimatorOutput;
use abs_rt::controller::{Inputs, Outputs};
use rig_sim::{Sample, StopReason};

/// Everything known about one tick of the rig, the link and the controller.
///
/// Time runs in ticks of the control period T: the sample is the state at the end of tick
/// `tick`, i.e. at `tick * T` (`sample.truth.time_s`), and `duty_applied` is what the brake
/// held during the tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickRecord {
    /// Tick of the rig (1 after the first step).
    pub tick: u64,
    /// Brake PWM duty commanded to the plant for this tick (the controller's output of the
    /// previous tick after the link, or the open-loop command, as given: the plant clamps it
    /// to `[0, 1]` and treats NaN as 0; not applied in ideal-slip mode).
    pub duty_applied: f64,
    /// The driver requested braking during this tick (closed loop); always `true` in open
    /// loop, which is one brake application from start to stop.
    pub brake_request: bool,
    /// What the rig measured and the simulator's truth at the end of the tick.
    pub sample: Sample,
    /// True scheduling friction `mu(lambda*, v, alpha)` of the plant at the end of the tick
    /// (what `oracle` is fed); NaN where no controller or estimator runs.
    pub true_mu_sched: f64,
    /// The controller's inputs as they reached it, after the link; `None` when the link
    /// delivered nothing this tick (or no controller runs).
    pub delivered: Option<Inputs>,
    /// The controller's outputs of this tick; when nothing was delivered, the last outputs,
    /// still in force. All zero (`Phase::Idle`) in open loop.
    pub outputs: Outputs,
    /// What the road estimator reported beside the outputs on this tick (its state,
    /// covariance, NIS and health); `None` where no estimator runs, or when the controller
    /// did not run on this tick (nothing was delivered).
    pub estimator: Option<EstimatorOutput>,
    /// Wall time of `Controller::step` (ns); 0 when the controller did not run. Not
    /// deterministic: metrics that must replay leave it alone.
    pub step_ns: u64,
    /// How late the wall-clock pacer woke for this tick (ns); 0 when the run is not paced.
    /// Not deterministic either.
    pub late_ns: u64,
}

impl TickRecord {
    /// The controller ran on this tick.
    pub fn stepped(&self) -> bool {
        self.delivered.is_some()
    }

    /// The run ended with this tick.
    pub fn stop(&self) -> Option<StopReason> {
        self.sample.stop
    }
}

/// A discrete moment of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Tick of the rig at whose end it was seen.
    pub tick: u64,
    /// `tick * T` (s).
    pub time_s: f64,
    /// What happened.
    pub kind: EventKind,
}

/// The kinds of [`Event`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// The driver started (`true`) or withdrew (`false`) the brake request.
    BrakeRequest(bool),
    /// A road boundary entered the contact patch during this tick: `boundary_time_s` is the
    /// start of the tick (the change's time as `absrig run` dates it).
    RoadChange {
        /// Start of the tick in which the patch-averaged alpha began to move (s).
        boundary_time_s: f64,
        /// Patch-averaged alpha before the tick.
        alpha_before: f64,
    },
    /// The torque command reached a limit (`true`) or left it (`false`).
    Saturation(bool),
    /// The controller raised (`true`) or cleared (`false`) a fault flag
    /// (`Flags::fault`: stale input, degraded estimator, non-finite value, gain held).
    Fault(bool),
    /// The estimator reported a degraded state (`true`) or recovered (`false`).
    EstimatorDegraded(bool),
    /// A stop condition held at the end of this tick: the last record of the run.
    Stop(StopReason),
}

impl EventKind {
    /// A short label (for logs).
    pub fn label(&self) -> &'static str {
        match self {
            Self::BrakeRequest(true) => "brake request",
            Self::BrakeRequest(false) => "brake released",
            Self::RoadChange { .. } => "road change",
            Self::Saturation(true) => "saturation start",
            Self::Saturation(false) => "saturation end",
            Self::Fault(true) => "fault",
            Self::Fault(false) => "fault cleared",
            Self::EstimatorDegraded(true) => "estimator degraded",
            Self::EstimatorDegraded(false) => "estimator recovered",
            Self::Stop(_) => "stop",
        }
    }
}
