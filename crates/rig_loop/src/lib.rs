//! # The closed-loop engine
//!
//! One engine couples the simulated rig (`rig_sim::Simulator`) and the real-time controller
//! (`abs_rt::controller::Controller`) tick by tick, and everything that drives or watches a
//! run plugs into it: the command line, the tests, the examples and benches, the telemetry
//! sinks, the Python bindings and the campaigns.
//!
//! * [`RunOptions`] says what a run is (scenario, controller parameters, driver, clock
//!   policy, stop conditions); [`ClosedLoop::run`] runs it and returns a [`RunSummary`].
//! * An [`Observer`] watches: it receives every tick as one plain `Copy` [`TickRecord`] and
//!   the run's [`Event`]s. The CSV writer ([`csv::CsvSink`]), the metrics
//!   ([`metrics::RunMetrics`]) and the timing ([`metrics::StepTiming`]) are observers.
//! * A [`Link`] sits between the rig and the controller: faults (spikes, lost, repeated
//!   samples, a released brake) are links, and links compose.
//! * [`Pacing`] is the clock policy: as fast as possible, or one tick per period against the
//!   wall clock. It only waits.
//! * [`OpenLoop`] drives the rig with a command source instead of the controller, with the
//!   road estimator optionally attached; [`run_open_loop`], [`run_ideal_slip`] and
//!   [`find_lock_threshold`] are the plant's reference runs.
//! * [`Contender`] is a controller chosen at run time: a built-in, or a user slip law
//!   (`abs_rt::controller::SlipLaw`) made fresh for each run by a [`LawFactory`];
//!   [`ClosedLoop::with_law`] and [`ClosedLoop::with_controller`] put any law or whole
//!   controller in the loop.
//! * [`fields`] is the one definition of a tick's telemetry columns, from which every
//!   table and log derives.
//!
//! ```
//! use rig_loop::{ClosedLoop, Fault, FaultKind, RunOptions, on_tick};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let scenario = rig_sim::Scenario::resolve("wet-to-frozen")?;
//! let options = RunOptions::from_scenario(scenario, Some("gs"))?;
//! let lost = Fault::new(FaultKind::Lost, 500, 20); // 20 samples lost from tick 500
//! let mut max_slip = 0.0f64;
//! let summary = ClosedLoop::new(options)?
//!     .with_link(lost)
//!     .run(&mut on_tick(|r| max_slip = max_slip.max(r.sample.truth.slip)));
//! assert!(summary.stop_distance_m > 29.0 && max_slip < 0.3);
//! # Ok(())
//! # }
//! ```
//!
//! Sign convention: that of `lugre` (`v_rel = r2 w2 - r1 w1 >= 0` and `mu >= 0` in
//! braking). Time is counted in ticks of the control period T (1 ms by default); a record's
//! sample is the state at the end of its tick.
#![deny(missing_docs)]

pub mod clock;
pub mod closed_loop;
pub mod config;
pub mod contender;
pub mod csv;
pub mod driver;
pub mod envelope;
mod error;
pub mod events;
pub mod fields;
pub mod fmt;
pub mod link;
pub mod metrics;
pub mod mismatch;
pub mod observer;
pub mod open_loop;
pub mod options;
pub mod plant_runs;
pub mod reachability;
pub mod record;
pub mod summary;

pub use clock::{Pacing, RealtimeReport};
pub use closed_loop::{ClosedLoop, controller_inputs};
pub use contender::{BoxedLaw, Contender, LawFactory};
pub use driver::BrakeSchedule;
pub use error::SetupError;
pub use link::{Direct, Fault, FaultKind, Link, LinkExt};
pub use observer::{Observer, Recorder, RunFinish, RunStart, on_tick};
pub use open_loop::{CommandSource, Constant, OpenLoop};
pub use options::RunOptions;
pub use plant_runs::{
    OpenLoopRun, OpenLoopSummary, find_lock_threshold, record_open_loop, run_ideal_slip,
    run_open_loop,
};
pub use record::{Event, EventKind, TickRecord};
pub use summary::RunSummary;
