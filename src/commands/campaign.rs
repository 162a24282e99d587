//! `absrig campaign`: randomized closed-loop stops drawn from a spec, in parallel (the engine
//! is the `campaign` crate; this module resolves the arguments, drives the progress bar,
//! writes the files and prints).
//!
//! ## Output
//!
//! * Text (default): the counts and the distributions per controller, as Markdown tables.
//! * `--json`: one object, `studies::campaign::CampaignReport` (its module docs list the
//!   keys; `schemas/campaign.schema.json`).
//! * `--out DIR`: `rows.jsonl` (one `campaign::Row` per line, with the draw and its scenario
//!   file), `rows.csv` (`campaign::csv`), `summary.json` (the `--json` object).
//! * `--replay-run K`: run K alone; prints its row (`--json`: exactly its line of
//!   `rows.jsonl`), or with `--print-scenario` its scenario file (TOML; `absrig run --scenario
//!   FILE --controller C` reproduces the row's figures of C); `--out DIR` writes
//!   `DIR/run-K.toml` and `DIR/run-K.json`.
//!
//! Neither the rows nor the summary hold a wall-clock figure: they are the same for any
//! `--jobs`. The wall time and the runs per second are said on stderr at the end, and a
//! progress bar is drawn on stderr while the runs go, only when stderr is a terminal.

use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use campaign::{Row, Spec};

pub use studies::campaign::{CampaignReport, SCHEMA_VERSION, report};

/// What `absrig campaign` was asked.
#[derive(Debug, Clone)]
pub struct CampaignRequest<'a> {
    /// `--spec FILE`; `None`: the built-in `campaigns/default.toml`.
    pub spec: Option<&'a Path>,
    /// `--runs N`.
    pub runs: u64,
    /// `--seed S`.
    pub seed: u64,
    /// `--jobs J`; `None`: the machine's parallelism.
    pub jobs: Option<usize>,
}

/// The spec of `--spec FILE`, or the built-in default.
pub fn load_spec(path: Option<&Path>) -> anyhow::Result<Spec> {
    Ok(match path {
        Some(p) => Spec::from_file(p)?,
        None => Spec::default_spec()?,
    })
}

/// Threads: `--jobs`, else the machine's parallelism.
pub fn jobs(flag: Option<usize>) -> usize {
    flag.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

fn progress_bar(runs: u64) -> indicatif::ProgressBar {
    if !io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(runs),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} runs, {per_sec}, {elapsed_precise} (eta {eta})",
    ) {
        bar.set_style(style);
    }
    bar
}

/// Run the campaign: `runs` draws, each with every controller, on `jobs` threads.
pub fn run(req: &CampaignRequest<'_>) -> anyhow::Result<CampaignReport> {
    let spec = load_spec(req.spec)?;
    let jobs = jobs(req.jobs);
    let indices: Vec<u64> = (0..req.runs).collect();
    let bar = progress_bar(req.runs);
    let started = Instant::now();
    let rows = campaign::run_indices(&spec, req.seed, &indices, jobs, &|_| bar.inc(1))?;
    let wall_s = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let mut report = report(&spec, req.seed, rows);
    (report.wall_s, report.jobs) = (wall_s, jobs);
    Ok(report)
}

/// Run `index` alone.
pub fn replay(spec: Option<&Path>, seed: u64, index: u64) -> anyhow::Result<Row> {
    let spec = load_spec(spec)?;
    Ok(campaign::run_draw(&spec, seed, index))
}

fn create_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("--out {}", dir.display()))
}

fn write(path: PathBuf, text: &str) -> anyhow::Result<()> {
    std::fs::write(&path, text).with_context(|| format!("--out: {}", path.display()))
}

/// `--out DIR` of a campaign: `rows.jsonl`, `rows.csv`, `summary.json`.
pub fn write_out(dir: &Path, report: &CampaignReport) -> anyhow::Result<()> {
    create_dir(dir)?;
    write(dir.join("rows.jsonl"), &campaign::rows_jsonl(&report.rows))?;
    write(dir.join("rows.csv"), &campaign::csv::rows_csv(&report.rows))?;
    write(
        dir.join("summary.json"),
        &format!("{}\n", serde_json::to_string(report)?),
    )
}

/// `--out DIR` of a replay: `run-K.toml` (the scenario file) and `run-K.json` (the row).
pub fn write_replay(dir: &Path, row: &Row) -> anyhow::Result<()> {
    create_dir(dir)?;
    write(
        dir.join(format!("run-{}.toml", row.run)),
        &row.scenario_toml,
    )?;
    write(
        dir.join(format!("run-{}.json", row.run)),
        &campaign::rows_jsonl(std::slice::from_ref(row)),
    )
}

/// The wall-time line said on stderr after a campaign.
pub fn timing_line(r: &CampaignReport) -> String {
    let per_run = r.summary.controllers.len() + 1;
    format!(
        "campaign: {} runs ({} closed-loop stops each, the bound included) in {:.1} s on {} \
         threads: {:.1} runs/s",
        r.summary.runs,
        per_run,
        r.wall_s,
        r.jobs,
        r.summary.runs as f64 / r.wall_s.max(1e-9)
    )
}

fn cell(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| "-".to_string(), |x| format!("{x:.decimals$}"))
}

/// The summary as Markdown tables (the README's).
pub fn print_text(out: &mut impl Write, r: &CampaignReport) -> io::Result<()> {
    let s = &r.summary;
    writeln!(
        out,
        "campaign '{}' ({}), seed {}: {} runs, {} invalid draws, {} with the target slip \
         reachable, {} with road changes",
        s.spec,
        r.spec_origin,
        s.seed,
        s.runs,
        s.invalid_draws,
        s.reachable_runs,
        s.road_change_runs
    )?;
    writeln!(
        out,
        "bound (oracle, brake released at each change): locks in {} runs, lock p95 {} s, max {} s",
        s.bound.lock_runs,
        cell(s.bound.wheel_lock_s.p95, 3),
        cell(s.bound.wheel_lock_s.max, 3)
    )?;
    writeln!(out)?;
    writeln!(
        out,
        "| controller | runs | lock | lock beyond bound | nan | panic | error | fault | degraded | time limit | coast |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    for (name, c) in &s.controllers {
        writeln!(
            out,
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.runs,
            c.lock_runs,
            c.lock_runs_beyond_bound,
            c.nan_runs,
            c.panic_runs,
            c.error_runs,
            c.fault_runs,
            c.degraded_runs,
            c.time_limit_runs,
            c.coast_runs
        )?;
    }
    writeln!(out)?;
    writeln!(out, "| controller | figure | median | p95 | max | runs |")?;
    writeln!(out, "|---|---|---|---|---|---|")?;
    for (name, c) in &s.controllers {
        for (figure, d, decimals) in [
            ("slip_rmse", &c.slip_rmse, 4),
            ("slip_rmse (reachable)", &c.slip_rmse_reachable, 4),
            ("max_slip", &c.max_slip, 3),
            ("recovery_s", &c.recovery_s, 3),
            ("wheel_lock_s", &c.wheel_lock_s, 3),
            ("stop vs oracle", &c.stop_vs_oracle, 4),
            ("stop vs none", &c.stop_vs_none, 4),
        ] {
            writeln!(
                out,
                "| {name} | {figure} | {} | {} | {} | {} |",
                cell(d.median, decimals),
                cell(d.p95, decimals),
                cell(d.max, decimals),
                d.count
            )?;
        }
    }
    Ok(())
}

/// A replayed run as text: its draw's class and each controller's figures.
pub fn print_row(out: &mut impl Write, row: &Row) -> io::Result<()> {
    writeln!(
        out,
        "run {} of campaign '{}' (seed {}): {} road changes, target slip {}",
        row.run,
        row.spec,
        row.seed,
        row.road_changes,
        match row.reachable {
            Some(true) => "reachable",
            Some(false) => "unreachable",
            None => "n/a",
        }
    )?;
    if let Some(e) = &row.invalid_draw {
        return writeln!(out, "invalid draw: {e}");
    }
    if let Some(b) = &row.bound {
        writeln!(
            out,
            "bound: lock {} s, released {} s",
            cell(b.wheel_lock_s, 3),
            cell(b.released_s, 3)
        )?;
    }
    writeln!(
        out,
        "| controller | status | stop | stop (m) | slip RMSE | max slip | lock (s) | recovery (s) | faults | degraded | longest release (s) |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    for r in &row.results {
        writeln!(
            out,
            "| {} | {:?} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.controller,
            r.status,
            r.stop_reason.as_deref().unwrap_or("-"),
            cell(r.stop_distance_m, 3),
            cell(r.slip_rmse, 5),
            cell(r.max_slip, 3),
            cell(r.wheel_lock_s, 3),
            cell(r.recovery_s, 3),
            r.faults,
            r.degraded_ticks,
            cell(r.longest_release_s, 3)
        )?;
    }
    Ok(())
}
