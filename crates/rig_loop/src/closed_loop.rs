//! [`ClosedLoop`]: the simulated rig and `abs_rt`'s controller, coupled tick by tick.
//!
//! One tick: the driver decides the brake request and the drive motor; the controller's last
//! duty goes through the link to the brake; the simulator advances one period; the sample
//! (encoder counts only, plus the true friction that `oracle` reads) goes through the link
//! to the controller, which steps once if anything arrived; the record of the tick goes to
//! the metrics, the timing and the caller's observer. The clock policy may wait before the
//! controller's step; nothing else depends on it.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use abs_rt::controller::{BrakeController, Controller, Flags, Inputs, Outputs, Phase, SlipLaw};
use rig_sim::{Command, Sample};

use crate::clock::{Pacing, WallClock};
use crate::envelope;
use crate::error::SetupError;
use crate::events::EventTracker;
use crate::link::{Direct, Fault, Link};
use crate::metrics::{RunMetrics, StepTiming};
use crate::observer::{Observer, RunFinish, RunStart};
use crate::options::RunOptions;
use crate::record::TickRecord;
use crate::summary::RunSummary;

/// The closed-loop engine. [`ClosedLoop::run`] runs the scenario from brake onset (a fresh
/// simulator and a reset controller each call) to its stop condition.
///
/// The controller is `abs_rt`'s [`Controller`] with the built-in law of the options
/// ([`ClosedLoop::new`]), with any other slip law ([`ClosedLoop::with_law`]), or any
/// [`BrakeController`] ([`ClosedLoop::with_controller`]).
#[derive(Debug, Clone)]
pub struct ClosedLoop<L = Direct, C = Controller> {
    options: RunOptions,
    /// The controller as the last run left it (reset at the start of every run).
    controller: C,
    link: L,
    /// The scenario's encoder faults ([`crate::config::sensor_faults`]), next to the rig
    /// (before `link`); its plant faults are the simulator's.
    sensor_faults: Vec<Fault>,
    /// Found before the run (see [`crate::envelope`]).
    warnings: Vec<String>,
    /// Set from outside (a Ctrl-C handler) to end the run after the current tick.
    interrupt: Option<Arc<AtomicBool>>,
}

/// `RunSummary::stop_reason` of a run ended by [`ClosedLoop::with_interrupt`]'s flag.
pub const INTERRUPTED: &str = "interrupted";

impl ClosedLoop<Direct> {
    /// A run of `options`, with nothing between the rig and the controller. Refused outside
    /// the controller's speed envelope and above the work budget ([`crate::envelope`]).
    pub fn new(options: RunOptions) -> Result<Self, SetupError> {
        options.scenario.validate()?;
        let controller = Controller::new(options.controller)?;
        Self::with_controller(options, controller)
    }
}

impl<S: SlipLaw> ClosedLoop<Direct, Controller<S>> {
    /// A run of `options` whose controller runs `law` on its braking ticks (everything else
    /// as [`ClosedLoop::new`]: `options.controller` configures the controller around it).
    ///
    /// ```
    /// use abs_rt::controller::{LawContext, LawOutput, SlipLaw};
    /// use rig_loop::{ClosedLoop, RunOptions};
    ///
    /// /// A constant brake torque, below the largest.
    /// struct HoldTorque(f64);
    ///
    /// impl SlipLaw for HoldTorque {
    ///     fn name(&self) -> &str {
    ///         "hold"
    ///     }
    ///     fn reset(&mut self) {}
    ///     fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
    ///         LawOutput::torque(self.0.min(ctx.max_torque_nm()))
    ///     }
    /// }
    ///
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// let scenario = rig_sim::Scenario::resolve("wet")?;
    /// let summary = ClosedLoop::with_law(RunOptions::for_law(scenario)?, HoldTorque(3.0))?
    ///     .run(&mut ());
    /// assert_eq!(summary.controller, "hold");
    /// assert!(summary.supervised && summary.law_invalid_ticks == 0);
    /// # Ok(())
    /// # }
    /// ```
    pub fn with_law(options: RunOptions, law: S) -> Result<Self, SetupError> {
        options.scenario.validate()?;
        let controller = Controller::with_law(options.controller, law)?;
        Self::with_controller(options, controller)
    }
}

impl<C: BrakeController> ClosedLoop<Direct, C> {
    /// A run of `options` with `controller` in the loop (`options.controller` still says
    /// what the run's checks and metrics assume of it: the target slip, its model of the
    /// rig). Refused as [`ClosedLoop::new`] refuses.
    pub fn with_controller(options: RunOptions, controller: C) -> Result<Self, SetupError> {
        options.scenario.validate()?;
        let stop = options.stop();
        envelope::check_stop_conditions(&stop)?;
        let mut warnings =
            envelope::check_closed_loop(&options.scenario, &stop, &options.controller)?;
        warnings.extend(envelope::check_work(
            &options.scenario,
            &stop,
            envelope::CONTROLLER_STEP_COST_S,
        )?);
        let sensor_faults = crate::config::sensor_faults(&options.scenario);
        Ok(Self {
            options,
            controller,
            link: Direct,
            sensor_faults,
            warnings,
            interrupt: None,
        })
    }
}

impl<L: Link, C: BrakeController> ClosedLoop<L, C> {
    /// The same run with `link` between the rig and the controller.
    pub fn with_link<M: Link>(self, link: M) -> ClosedLoop<M, C> {
        ClosedLoop {
            options: self.options,
            controller: self.controller,
            link,
            sensor_faults: self.sensor_faults,
            warnings: self.warnings,
            interrupt: self.interrupt,
        }
    }

    /// The run ends after the tick during which `flag` is set (a Ctrl-C handler sets it):
    /// the observers get the last record and `on_finish` as at a stop, and the summary's
    /// `stop_reason` is [`INTERRUPTED`].
    pub fn with_interrupt(mut self, flag: Arc<AtomicBool>) -> Self {
        self.interrupt = Some(flag);
        self
    }

    /// The run's options.
    pub fn options(&self) -> &RunOptions {
        &self.options
    }

    /// What the checks before the run found (also the first of the summary's warnings).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The link (as the last run left it).
    pub fn link(&self) -> &L {
        &self.link
    }

    /// The controller as the last run left it (its state at the stop), or as built before
    /// the first run.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The controller, to change it between runs.
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.controller
    }

    /// Run to the stop, reporting every tick to `observer`; returns the summary.
    pub fn run(&mut self, observer: &mut impl Observer) -> RunSummary {
        let opts = &self.options;
        let scenario = &opts.scenario;
        let period_s = scenario.plant.period_s;
        // with the scenario's plant faults
        let mut sim = scenario.simulator_until(opts.stop());
        let controller = &mut self.controller;
        controller.reset();
        let lugre = scenario.plant.friction.lugre;
        let target = opts.controller.target_slip;
        let mut metrics = RunMetrics::new(scenario, &opts.controller)
            .labelled(controller.name(), controller.policy())
            .with_warnings(self.warnings.clone());
        let mut timing = StepTiming::default();
        let mut events = EventTracker::new(scenario.road.initial_alpha);
        let stop = opts.stop();
        self.link.reset();
        self.sensor_faults.reset();
        observer.on_start(&RunStart {
            scenario: Some(scenario),
            options: Some(opts),
            stop: Some(stop),
            controller: Some(&opts.controller),
            estimator: Some(&opts.controller.estimator),
            period_s,
        });
        // started after the observers' setup, which is not the loop's to pay for
        let mut clock = (opts.pacing == Pacing::WallClock).then(WallClock::start);
        let last_tick = envelope::tick_limit(&stop, period_s);
        let (mut duty, mut outputs) = (0.0, idle_outputs());
        loop {
            let tick = sim.tick() + 1;
            let action = opts.brake.action(tick, scenario);
            let duty_applied = self
                .sensor_faults
                .to_plant(tick, self.link.to_plant(tick, duty));
            let sample = sim.step(&Command {
                brake_duty: duty_applied,
                drive: action.drive,
                ideal_slip: None,
            });
            let t = sample.truth;
            let true_mu = lugre::steady_state_mu(&lugre, t.road_alpha, target, t.road_speed_m_s);
            let inputs = controller_inputs(&sample, action.brake_request, true_mu);
            let sampled = self.sensor_faults.to_controller(tick, Some(inputs));
            let delivered = self.link.to_controller(tick, sampled);
            let late_ns = clock
                .as_mut()
                .map_or(0, |c| c.wait_until(t.time_s - period_s));
            let mut step_ns = 0;
            if let Some(inputs) = &delivered {
                let t0 = Instant::now();
                outputs = controller.step(inputs);
                step_ns = t0.elapsed().as_nanos() as u64;
                duty = outputs.duty;
            }
            if let Some(c) = clock.as_mut() {
                c.finished_by(t.time_s);
            }
            let record = TickRecord {
                tick,
                duty_applied,
                brake_request: action.brake_request,
                sample,
                true_mu_sched: true_mu,
                delivered,
                outputs,
                estimator: delivered.and(controller.last_estimate()).copied(),
                step_ns,
                late_ns,
            };
            events.observe(&record, period_s, |e| {
                metrics.on_event(e);
                observer.on_event(e);
            });
            metrics.on_tick(&record);
            timing.on_tick(&record);
            observer.on_tick(&record);
            // the simulator's time limit ends every run; the cap guards against a simulator
            // that would not (a stop it reported before, on a repeated call)
            let interrupted = self
                .interrupt
                .as_ref()
                .is_some_and(|flag| flag.load(Ordering::Relaxed));
            let stop_reason = sample
                .stop
                .or(((tick >= last_tick) || interrupted).then_some(rig_sim::StopReason::TimeLimit));
            if let Some(reason) = stop_reason {
                let mut summary = metrics.summary(timing.times(), clock.map(|c| c.report()));
                if interrupted && sample.stop.is_none() {
                    summary.stop_reason = INTERRUPTED;
                }
                observer.on_finish(&RunFinish {
                    reason,
                    interrupted: summary.stop_reason == INTERRUPTED,
                    last: &record,
                    summary: Some(&summary),
                });
                return summary;
            }
        }
    }
}

/// The controller's inputs for a simulator sample: its tick and encoder counts (only what the
/// rig measures), the brake request, and the true scheduling friction (read by `oracle`
/// only; NaN where it is not known).
pub fn controller_inputs(sample: &Sample, brake_request: bool, true_mu: f64) -> Inputs {
    Inputs {
        tick: sample.measured.tick,
        upper_counts: sample.measured.upper_counts,
        lower_counts: sample.measured.lower_counts,
        brake_request,
        true_mu,
    }
}

/// The outputs before the controller's first step: brake released, everything zero.
pub fn idle_outputs() -> Outputs {
    Outputs {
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
        flags: Flags::default(),
    }
}
