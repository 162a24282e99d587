//! # MCAP telemetry of absrig runs
//!
//! A run of `rig_loop` written to an [MCAP](https://mcap.dev) file that Foxglove opens and
//! plots without setup, and read back bit for bit.
//!
//! * [`channels`]: one JSON channel per telemetry group of [`rig_loop::fields::FIELDS`]
//!   (`/rig/truth`, `/rig/measurement`, `/abs/input`, `/abs/control`, `/abs/schedule`,
//!   `/abs/estimator`, `/abs/timing`) with a generated JSON schema, and `/events` as
//!   `foxglove.Log` messages with Foxglove's published schema.
//! * [`real`]: reals in shortest round-trip form; non-finite reals (which JSON cannot
//!   hold) left out and their IEEE-754 bits given in a per-message `nonfinite` object;
//!   [`decode_real`] reads either back.
//! * [`encode`]: records and events to JSON messages, without I/O. **Time base**: a message's
//!   log time and publish time are the simulation time of its tick, `tick * period_ns`
//!   nanoseconds since brake onset ([`encode::log_time_ns`]): the same on every channel for
//!   one tick, monotonic, never the wall clock.
//! * [`metadata`]: the scenario (as written and resolved), the plant, controller and
//!   estimator parameters, the program's version and `git describe`, the gain table's hash
//!   as MCAP metadata, the gain table JSON as an attachment.
//! * [`writer`]: [`LogWriter`], the file of one run written synchronously (zstd chunks,
//!   message indexes, summary and footer).
//! * [`sink`]: [`McapSink`], the log as a `rig_loop` [`Observer`](rig_loop::Observer):
//!   the loop only pushes `Copy` records into a bounded queue, a writer thread writes, and a
//!   write error never stops or slows the loop ([`QueueMode`], [`SinkOptions`],
//!   [`LogReport`]).
//! * [`reader`]: [`read_log`], a separate code path over the mcap crate's reader, also for
//!   truncated files.
//!
//! ```no_run
//! use rig_log::{McapSink, QueueMode, RunInfo, SinkOptions};
//! use rig_loop::{ClosedLoop, RunOptions};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let options = RunOptions::new(rig_sim::Scenario::resolve("wet")?)?;
//! let run = RunInfo {
//!     program_version: env!("CARGO_PKG_VERSION").into(),
//!     scenario_origin: Some("wet".into()),
//!     ..RunInfo::default()
//! };
//! let queue = QueueMode::for_pacing(options.pacing);
//! // fails here, before the run, if the file cannot be created
//! let mut sink = McapSink::create(SinkOptions::new("out/run-wet-gs.mcap", run).queue(queue))?;
//! let summary = ClosedLoop::new(options)?.run(&mut sink);
//! let report = sink.finish()?;
//! if !report.complete() {
//!     eprintln!("{report}"); // dropped or lost items, or the write error
//! }
//! let log = rig_log::read_log(std::path::Path::new("out/run-wet-gs.mcap"))?;
//! assert_eq!(log.channel("/abs/control").unwrap().message_count() as u64, summary.steps);
//! # Ok(())
//! # }
//! ```
#![deny(missing_docs)]

pub mod channels;
mod dest;
pub mod encode;
mod error;
pub mod hooks;
pub mod metadata;
pub mod options;
pub mod reader;
pub mod real;
pub mod report;
pub mod sink;
mod thread;
pub mod writer;

pub use error::LogError;
pub use hooks::{TestHooks, WriterGate};
pub use metadata::RunInfo;
pub use options::{QueueMode, SinkOptions};
pub use reader::{Log, LoggedAttachment, LoggedChannel, LoggedMessage, read_log, read_log_bytes};
pub use real::{FieldError, decode_real};
pub use report::{ChannelCount, ItemCounts, LogReport};
pub use sink::McapSink;
pub use writer::{LogWriter, WriterOptions};
