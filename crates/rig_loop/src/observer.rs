//! Observers: whatever watches a run (a CSV writer, the metrics, timing, a log sink, a test)
//! receives the same plain records, in the same order, and cannot change what the loop does.
//!
//! Per tick the engine calls [`Observer::on_event`] for each event of the tick, then
//! [`Observer::on_tick`]; [`Observer::on_start`] comes before the first tick and
//! [`Observer::on_finish`] after the last. An observer that fails (a full disk) keeps its
//! error and reports it when asked after the run: it never stops the loop.

use crate::record::{Event, TickRecord};
use crate::summary::RunSummary;
use abs_rt::EstimatorParams;
use abs_rt::controller::ControllerParams;
use rig_sim::{Scenario, StopConditions, StopReason};

use crate::options::RunOptions;

/// What a run is, given to [`Observer::on_start`].
#[derive(Debug, Clone, Copy)]
pub struct RunStart<'a> {
    /// The scenario (plant, road, stop conditions); `None` for a simulator built by hand.
    pub scenario: Option<&'a Scenario>,
    /// The closed-loop run's options (driver, pacing, stop conditions); `None` in open loop.
    pub options: Option<&'a RunOptions>,
    /// The stop conditions in force, where known (a simulator built by hand keeps its own).
    pub stop: Option<StopConditions>,
    /// The controller's parameters (closed loop only).
    pub controller: Option<&'a ControllerParams>,
    /// The road estimator's parameters, where one runs.
    pub estimator: Option<&'a EstimatorParams>,
    /// Control period T (s).
    pub period_s: f64,
}

/// How a run ended, given to [`Observer::on_finish`].
#[derive(Debug, Clone, Copy)]
pub struct RunFinish<'a> {
    /// The stop condition that ended it (`TimeLimit` when interrupted).
    pub reason: StopReason,
    /// The run was interrupted from outside (`ClosedLoop::with_interrupt`), not stopped.
    pub interrupted: bool,
    /// The last record.
    pub last: &'a TickRecord,
    /// The closed-loop summary (closed loop only).
    pub summary: Option<&'a RunSummary>,
}

/// Watches a run. Every method has an empty default.
pub trait Observer {
    /// Before the first tick.
    fn on_start(&mut self, start: &RunStart<'_>) {
        let _ = start;
    }

    /// A discrete moment, before the record of its tick.
    fn on_event(&mut self, event: &Event) {
        let _ = event;
    }

    /// One tick.
    fn on_tick(&mut self, record: &TickRecord) {
        let _ = record;
    }

    /// After the last tick.
    fn on_finish(&mut self, finish: &RunFinish<'_>) {
        let _ = finish;
    }
}

/// Watches nothing.
impl Observer for () {}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_start(&mut self, start: &RunStart<'_>) {
        (**self).on_start(start);
    }
    fn on_event(&mut self, event: &Event) {
        (**self).on_event(event);
    }
    fn on_tick(&mut self, record: &TickRecord) {
        (**self).on_tick(record);
    }
    fn on_finish(&mut self, finish: &RunFinish<'_>) {
        (**self).on_finish(finish);
    }
}

impl<O: Observer + ?Sized> Observer for Box<O> {
    fn on_start(&mut self, start: &RunStart<'_>) {
        (**self).on_start(start);
    }
    fn on_event(&mut self, event: &Event) {
        (**self).on_event(event);
    }
    fn on_tick(&mut self, record: &TickRecord) {
        (**self).on_tick(record);
    }
    fn on_finish(&mut self, finish: &RunFinish<'_>) {
        (**self).on_finish(finish);
    }
}

/// An observer that may be absent (a log the user turned off).
impl<O: Observer> Observer for Option<O> {
    fn on_start(&mut self, start: &RunStart<'_>) {
        if let Some(o) = self {
            o.on_start(start);
        }
    }
    fn on_event(&mut self, event: &Event) {
        if let Some(o) = self {
            o.on_event(event);
        }
    }
    fn on_tick(&mut self, record: &TickRecord) {
        if let Some(o) = self {
            o.on_tick(record);
        }
    }
    fn on_finish(&mut self, finish: &RunFinish<'_>) {
        if let Some(o) = self {
            o.on_finish(finish);
        }
    }
}

/// Several observers, each called in order.
impl<O: Observer> Observer for [O] {
    fn on_start(&mut self, start: &RunStart<'_>) {
        self.iter_mut().for_each(|o| o.on_start(start));
    }
    fn on_event(&mut self, event: &Event) {
        self.iter_mut().for_each(|o| o.on_event(event));
    }
    fn on_tick(&mut self, record: &TickRecord) {
        self.iter_mut().for_each(|o| o.on_tick(record));
    }
    fn on_finish(&mut self, finish: &RunFinish<'_>) {
        self.iter_mut().for_each(|o| o.on_finish(finish));
    }
}

impl<O: Observer> Observer for Vec<O> {
    fn on_start(&mut self, start: &RunStart<'_>) {
        self.as_mut_slice().on_start(start);
    }
    fn on_event(&mut self, event: &Event) {
        self.as_mut_slice().on_event(event);
    }
    fn on_tick(&mut self, record: &TickRecord) {
        self.as_mut_slice().on_tick(record);
    }
    fn on_finish(&mut self, finish: &RunFinish<'_>) {
        self.as_mut_slice().on_finish(finish);
    }
}

macro_rules! tuple_observer {
    ($($name:ident . $i:tt),+) => {
        /// Each member in order.
        impl<$($name: Observer),+> Observer for ($($name,)+) {
            fn on_start(&mut self, start: &RunStart<'_>) {
                $(self.$i.on_start(start);)+
            }
            fn on_event(&mut self, event: &Event) {
                $(self.$i.on_event(event);)+
            }
            fn on_tick(&mut self, record: &TickRecord) {
                $(self.$i.on_tick(record);)+
            }
            fn on_finish(&mut self, finish: &RunFinish<'_>) {
                $(self.$i.on_finish(finish);)+
            }
        }
    };
}

tuple_observer!(A.0, B.1);
tuple_observer!(A.0, B.1, C.2);
tuple_observer!(A.0, B.1, C.2, D.3);

/// Keeps every record (and event) in memory: for tests, studies and the bindings. Memory
/// grows with the run (about 1 KB per tick); stream to a file sink for long runs.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// Every record, in order.
    pub records: Vec<TickRecord>,
    /// Every event, in order.
    pub events: Vec<Event>,
}

impl Observer for Recorder {
    fn on_event(&mut self, event: &Event) {
        self.events.push(*event);
    }
    fn on_tick(&mut self, record: &TickRecord) {
        self.records.push(*record);
    }
}

/// A closure called with every record.
#[derive(Debug, Clone, Copy)]
pub struct OnTick<F>(pub F);

impl<F: FnMut(&TickRecord)> Observer for OnTick<F> {
    fn on_tick(&mut self, record: &TickRecord) {
        (self.0)(record);
    }
}

/// `OnTick(f)`: watch every record with a closure.
pub fn on_tick<F: FnMut(&TickRecord)>(f: F) -> OnTick<F> {
    OnTick(f)
}
