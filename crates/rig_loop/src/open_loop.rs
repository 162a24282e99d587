//! [`OpenLoop`]: the simulated rig driven by a command source instead of the controller
//! (constant duty, ideal slip control, a schedule, a feedback law on the truth), with the
//! road estimator optionally watching the encoders (`absrig estimate`).

use abs_rt::{EstimatorInput, EstimatorParams, RoadEstimator};
use rig_sim::{Command, Sample, Scenario, Simulator, StopReason};

use crate::closed_loop::idle_outputs;
use crate::error::SetupError;
use crate::events::EventTracker;
use crate::observer::{Observer, RunFinish, RunStart};
use crate::record::TickRecord;

/// The command of each open-loop tick.
pub trait CommandSource {
    /// The command held over rig tick `tick` (1 for the first step), given the sample of the
    /// previous tick (`None` before the first).
    fn command(&mut self, tick: u64, last: Option<&Sample>) -> Command;
}

/// The same command on every tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constant(pub Command);

impl CommandSource for Constant {
    fn command(&mut self, _tick: u64, _last: Option<&Sample>) -> Command {
        self.0
    }
}

impl<F: FnMut(u64, Option<&Sample>) -> Command> CommandSource for F {
    fn command(&mut self, tick: u64, last: Option<&Sample>) -> Command {
        self(tick, last)
    }
}

/// An open-loop run.
#[derive(Debug, Clone)]
pub struct OpenLoop<S> {
    scenario: Option<Scenario>,
    sim: Simulator,
    source: S,
    estimator: Option<RoadEstimator>,
    events: EventTracker,
    last: Option<Sample>,
    /// The record at which a stop condition first held, once it has.
    stopped: Option<(TickRecord, StopReason)>,
}

impl<S: CommandSource> OpenLoop<S> {
    /// `scenario` from brake onset (the free-rolling equilibrium at its initial speed), driven
    /// by `source`.
    pub fn new(scenario: &Scenario, source: S) -> Self {
        Self {
            scenario: Some(scenario.clone()),
            sim: scenario.simulator(),
            source,
            estimator: None,
            events: EventTracker::new(scenario.road.initial_alpha),
            last: None,
            stopped: None,
        }
    }

    /// A simulator built by hand (another initial state, other stop conditions), driven by
    /// `source`; `initial_alpha` is the road's at the start.
    pub fn from_simulator(sim: Simulator, initial_alpha: f64, source: S) -> Self {
        Self {
            scenario: None,
            sim,
            source,
            estimator: None,
            events: EventTracker::new(initial_alpha),
            last: None,
            stopped: None,
        }
    }

    /// The road estimator runs on the encoder counts and the commanded duty.
    pub fn with_estimator(mut self, params: EstimatorParams) -> Result<Self, SetupError> {
        let est = RoadEstimator::new(params)?;
        self.estimator = Some(est);
        Ok(self)
    }

    /// The simulator (to set a state before the run, e.g. `engage_ideal_slip`).
    pub fn simulator_mut(&mut self) -> &mut Simulator {
        &mut self.sim
    }

    /// The simulator.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// Run until a stop condition holds; returns the last record and the reason. The
    /// simulator reports a stop once: after it (by an earlier `run`, or `run_ticks` past it),
    /// `run` returns that stop again without stepping.
    pub fn run(&mut self, observer: &mut impl Observer) -> (TickRecord, StopReason) {
        if let Some(stopped) = self.stopped {
            return stopped;
        }
        self.start(observer);
        loop {
            let record = self.tick(observer);
            if let Some(reason) = record.sample.stop {
                observer.on_finish(&RunFinish {
                    reason,
                    interrupted: false,
                    last: &record,
                    summary: None,
                });
                return (record, reason);
            }
        }
    }

    /// Run exactly `ticks` ticks, whatever the stop conditions say (a plant test that holds
    /// a state); returns the last record (`None` for 0 ticks).
    pub fn run_ticks(&mut self, ticks: u64, observer: &mut impl Observer) -> Option<TickRecord> {
        self.start(observer);
        (0..ticks).map(|_| self.tick(observer)).last()
    }

    fn start(&mut self, observer: &mut impl Observer) {
        observer.on_start(&RunStart {
            scenario: self.scenario.as_ref(),
            options: None,
            stop: self.scenario.as_ref().map(Scenario::stop_conditions),
            controller: None,
            estimator: self.estimator.as_ref().map(|e| e.params()),
            period_s: self.sim.params().period_s,
        });
    }

    fn tick(&mut self, observer: &mut impl Observer) -> TickRecord {
        let tick = self.sim.tick() + 1;
        let command = self.source.command(tick, self.last.as_ref());
        let sample = self.sim.step(&command);
        self.last = Some(sample);
        let (estimator, true_mu_sched) = match self.estimator.as_mut() {
            Some(est) => {
                let out = est.step(&EstimatorInput {
                    duty: command.brake_duty,
                    upper_counts: sample.measured.upper_counts,
                    lower_counts: sample.measured.lower_counts,
                });
                let t = &sample.truth;
                let lugre = self.sim.params().friction.lugre;
                let slip = est.params().scheduling_slip;
                let mu = lugre::steady_state_mu(&lugre, t.road_alpha, slip, t.road_speed_m_s);
                (Some(out), mu)
            }
            None => (None, f64::NAN),
        };
        let record = TickRecord {
            tick,
            duty_applied: command.brake_duty,
            // an open-loop run is one brake application from start to stop
            brake_request: true,
            sample,
            true_mu_sched,
            delivered: None,
            outputs: idle_outputs(),
            estimator,
            step_ns: 0,
            late_ns: 0,
        };
        if let Some(reason) = sample.stop {
            self.stopped.get_or_insert((record, reason));
        }
        let period_s = self.sim.params().period_s;
        self.events
            .observe(&record, period_s, |e| observer.on_event(e));
        observer.on_tick(&record);
        record
    }
}
