//! The `absrig` command-line program. See the README for the subcommands.
//!
//! Exit status (the README's table, checked by `tests/cli_exit_codes.rs`): 0 on success, and
//! also when the reader of stdout goes away before the output is written (`absrig ... | head
//! -c 1`), which ends the program quietly; 1 for a bad value found after parsing (a scenario
//! name or file, a TOML key, a CSV or log path, a full disk on stdout: `error: stdout:
//! <reason>`); 2 for a usage error the argument parser finds (clap's: a flag, a missing value,
//! a value outside a flag's type or list, `--controller` among them); 3 for a run whose log or
//! figures are incomplete (its report is printed first); 130 for Ctrl-C. Writing to stdout or
//! stderr never panics.

use absrig::cli::{CampaignArgs, Cli, Command, RunArgs};
use absrig::commands::{campaign, compare, curves, estimate, log_info, open_loop, replay, run};
use absrig::report::{
    EXIT_INCOMPLETE, EXIT_INTERRUPTED, Interrupted, LogIncomplete, NonFiniteFigures, StdoutError,
    print_json,
};
use clap::Parser;
use std::io::{self, BufWriter, Write};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => return clap_exit(&err),
    };
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    let result = dispatch(cli, &mut out);
    // what was written goes out before any error is said (a run with incomplete figures
    // prints its report, then exits 3)
    let flushed = emit(out.flush());
    let (first, second) = match result {
        Ok(()) => (flushed.err(), None),
        // a failed write to stdout: the flush fails the same way
        Err(err) if err.is::<StdoutError>() => (Some(err), None),
        Err(err) => (Some(err), flushed.err()),
    };
    let mut code = 0;
    for err in [first, second].into_iter().flatten() {
        if err
            .downcast_ref::<StdoutError>()
            .is_some_and(StdoutError::is_broken_pipe)
        {
            continue;
        }
        let _ = writeln!(
            io::stderr(),
            "error: {}",
            studies::error_chain(err.as_ref())
        );
        if code == 0 {
            code = if err.is::<NonFiniteFigures>() || err.is::<LogIncomplete>() {
                EXIT_INCOMPLETE
            } else if err.is::<Interrupted>() {
                EXIT_INTERRUPTED
            } else {
                1
            };
        }
    }
    ExitCode::from(code)
}

/// Print clap's message and give its status: `--help` and `--version` go to stdout (status
/// 0, or 1 if stdout is full), usage errors to stderr (status 2).
fn clap_exit(err: &clap::Error) -> ExitCode {
    let printed = err.print().and_then(|()| io::stdout().flush());
    if err.use_stderr() {
        return ExitCode::from(u8::try_from(err.exit_code()).unwrap_or(2));
    }
    match printed {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(io::stderr(), "error: {}", StdoutError(e));
            ExitCode::from(1)
        }
    }
}

/// A write to stdout, its failure tagged as [`StdoutError`].
fn emit(result: io::Result<()>) -> anyhow::Result<()> {
    result.map_err(|e| StdoutError(e).into())
}

fn dispatch(cli: Cli, out: &mut impl Write) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Curves(args)) => {
            let report = curves::run(&args)?;
            if args.json {
                print_json(out, &report)
            } else {
                emit(curves::print_text(out, &report))
            }
        }
        Some(Command::OpenLoop(args)) => {
            let report = open_loop::run(&args.scenario, args.duty, args.csv.as_deref())?;
            if args.json {
                print_json(out, &report)
            } else {
                emit(open_loop::print_text(out, &report))
            }
        }
        Some(Command::Run(args)) => run_command(out, &args),
        Some(Command::Replay(args)) => {
            let report = replay::run(&args.file)?;
            if args.json {
                print_json(out, &report)?;
            } else {
                emit(replay::print_text(out, &report))?;
            }
            replay::check(&report)
        }
        Some(Command::LogInfo(args)) => {
            let report = log_info::run(&args.file)?;
            if args.json {
                print_json(out, &report)
            } else {
                emit(log_info::print_text(out, &report))
            }
        }
        Some(Command::Campaign(args)) => campaign_command(out, &args),
        Some(Command::Compare(args)) => {
            let report = if args.scenarios.is_empty() {
                compare::run_builtin()?
            } else {
                let scenarios = args
                    .scenarios
                    .iter()
                    .map(|s| rig_sim::Scenario::resolve(s))
                    .collect::<Result<Vec<_>, _>>()?;
                compare::run(&scenarios)?
            };
            if args.json {
                print_json(out, &report)
            } else {
                emit(compare::print_text(out, &report))
            }
        }
        Some(Command::Estimate(args)) => {
            let report = estimate::run(&args)?;
            if args.json {
                print_json(out, &report)
            } else {
                emit(estimate::print_text(out, &report))
            }
        }
        None => {
            // said (and flushed) before the run, so a full or closed stdout stops it here
            emit(
                writeln!(
                    out,
                    "absrig: no subcommand given, so running the main job: a closed-loop ABS stop"
                )
                .and_then(|()| {
                    writeln!(
                        out,
                        "on the simulated rig (scenario 'wet', 50 -> 10 km/h, gain-scheduled controller 'gs')."
                    )
                })
                .and_then(|()| writeln!(out, "See `absrig --help` for the other commands.\n"))
                .and_then(|()| out.flush()),
            )?;
            run_command(
                out,
                &RunArgs {
                    scenario: "wet".into(),
                    controller: None,
                    json: false,
                    csv: None,
                    realtime: false,
                    mcap: None,
                    no_log: false,
                },
            )
        }
    }
}

/// `absrig run` (also the main job, with the demo's arguments).
fn run_command(out: &mut impl Write, args: &RunArgs) -> anyhow::Result<()> {
    let log = match (&args.mcap, args.no_log) {
        (_, true) => run::LogTarget::Off,
        (Some(path), false) => run::LogTarget::File(path),
        (None, false) => run::LogTarget::Default,
    };
    let report = run::run(&run::RunRequest {
        scenario: &args.scenario,
        controller: args.controller.as_deref(),
        realtime: args.realtime,
        csv: args.csv.as_deref(),
        log,
    })?;
    for warning in &report.summary.warnings[report.warned_before_run..] {
        let _ = writeln!(io::stderr(), "warning: {warning}");
    }
    if args.json {
        print_json(out, &report)?;
    } else {
        emit(run::print_text(out, &report, args.csv.as_deref()))?;
    }
    run::check_outcome(&report)?;
    run::check_figures(&report)?;
    Ok(())
}

/// `absrig campaign` (and its `--replay-run`).
fn campaign_command(out: &mut impl Write, args: &CampaignArgs) -> anyhow::Result<()> {
    if let Some(k) = args.replay_run {
        let row = campaign::replay(args.spec.as_deref(), args.seed, k)?;
        if let Some(dir) = &args.out {
            campaign::write_replay(dir, &row)?;
        }
        return if args.print_scenario {
            emit(write!(out, "{}", row.scenario_toml))
        } else if args.json {
            emit(write!(
                out,
                "{}",
                ::campaign::rows_jsonl(std::slice::from_ref(&row))
            ))
        } else {
            emit(campaign::print_row(out, &row))
        };
    }
    let report = campaign::run(&campaign::CampaignRequest {
        spec: args.spec.as_deref(),
        runs: u64::from(args.runs),
        seed: args.seed,
        jobs: args.jobs.map(|j| j as usize),
    })?;
    if let Some(dir) = &args.out {
        campaign::write_out(dir, &report)?;
    }
    let _ = writeln!(io::stderr(), "{}", campaign::timing_line(&report));
    if args.json {
        print_json(out, &report)
    } else {
        emit(campaign::print_text(out, &report))
    }
}
