//! # Robustness campaigns
//!
//! A campaign runs many randomized closed-loop stops of the rig: each run's scenario is
//! drawn from a [`Spec`] (ranges of plant parameters apart from the controller's nominal
//! model, sensors, roads with changes, speeds, the estimator's prior; the checked-in default
//! is `campaigns/default.toml`), and on each draw the compared controllers (`gs`,
//! `lqr-fixed`, `pi` by default), `oracle`, full braking (`none`) and the physical bound
//! ([`bound`]) run through the engine of `rig_loop`.
//!
//! * **Reproducible.** The draw of run `k` is a function of `(seed, k)` and the spec alone
//!   ([`draw`]), each run is independent, and a [`Row`] holds no wall-clock figure: the rows
//!   and the [`Summary`] are the same for any number of threads ([`run_indices`]'s `jobs`),
//!   any split of the indices over processes or machines (Dask, from Python), and for a run
//!   replayed alone ([`run_draw`]). A row carries its scenario file (`scenario_toml`), which
//!   `absrig run --scenario FILE` runs exactly.
//! * **Sans-I/O.** The engine takes a spec (text or file), indices and a seed, and returns
//!   rows and a summary; printing, progress bars and files are the caller's
//!   ([`run_indices`]'s `progress` callback is called once per finished run).
//! * **Nothing hidden.** Each controller's run is under `catch_unwind` (a panic is counted,
//!   with its message in the row), a setup error is counted with its message, a non-finite
//!   figure is named (`RunSummary::non_finite_figures`).
//!
//! ```
//! let spec = campaign::Spec::default_spec()?;
//! let rows = campaign::run_indices(&spec, 1, &[3], 1, &|_| {})?;
//! assert_eq!(rows[0], campaign::run_draw(&spec, 1, 3));
//! let summary = campaign::summarize(&spec.name, 1, &rows);
//! assert_eq!(summary.runs, 1);
//! # Ok::<(), campaign::CampaignError>(())
//! ```
#![deny(missing_docs)]

pub mod bound;
pub mod csv;
pub mod draw;
mod error;
pub mod row;
pub mod spec;
pub mod summary;

pub use draw::{Draw, DrawValue};
pub use error::{CampaignError, SpecError};
pub use row::{BoundResult, Row, RunResult, Status, run_draw, run_draw_with};
pub use spec::{DEFAULT_SPEC, Dist, Spec};
pub use summary::{ControllerSummary, Distribution, Summary, summarize};

use rayon::prelude::*;

/// Most runs a campaign takes (the command line's `--runs`, Python's `runs`): checked before
/// anything is allocated for them.
pub const MAX_RUNS: u64 = 10_000_000;

/// Most threads [`run_indices`] takes.
pub const MAX_JOBS: usize = 1024;

/// Runs `indices` of the campaign of `spec` with seed `seed` on `jobs` threads (a rayon
/// pool of its own), calling `progress` after each run (from the thread that ran it). The
/// rows come back in the order of `indices`; each is [`run_draw`]`(spec, seed, index)`.
pub fn run_indices(
    spec: &Spec,
    seed: u64,
    indices: &[u64],
    jobs: usize,
    progress: &(dyn Fn(&Row) + Sync),
) -> Result<Vec<Row>, CampaignError> {
    run_indices_with(spec, seed, indices, jobs, &[], progress)
}

/// [`run_indices`] with `extra` compared too ([`run_draw_with`]).
pub fn run_indices_with(
    spec: &Spec,
    seed: u64,
    indices: &[u64],
    jobs: usize,
    extra: &[rig_loop::Contender],
    progress: &(dyn Fn(&Row) + Sync),
) -> Result<Vec<Row>, CampaignError> {
    if jobs == 0 || jobs > MAX_JOBS {
        return Err(CampaignError::Request {
            what: "jobs",
            value: jobs as u64,
            message: format!("use 1 to {MAX_JOBS} threads"),
        });
    }
    let names: Vec<String> = spec
        .contenders(extra)
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    if let Some(twice) = names
        .iter()
        .enumerate()
        .find_map(|(i, n)| names[..i].contains(n).then_some(n))
    {
        return Err(CampaignError::DuplicateController(twice.clone()));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("campaign-{i}"))
        .build()
        .map_err(|e| CampaignError::Pool(e.to_string()))?;
    Ok(pool.install(|| {
        indices
            .par_iter()
            .map(|&index| {
                let row = run_draw_with(spec, seed, index, extra);
                progress(&row);
                row
            })
            .collect()
    }))
}

/// Rows as JSON lines (one object per line, in the order given).
pub fn rows_jsonl(rows: &[Row]) -> String {
    let mut out = String::new();
    for row in rows {
        out.push_str(&serde_json::to_string(row).expect("a row serializes"));
        out.push('\n');
    }
    out
}

/// Rows from JSON lines (as [`rows_jsonl`] writes them); blank lines are skipped.
pub fn rows_from_jsonl(text: &str) -> Result<Vec<Row>, CampaignError> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| CampaignError::Rows(format!("line {}: {e}", i + 1)))
        })
        .collect()
}
