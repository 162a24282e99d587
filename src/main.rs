//! The `absrig` command-line program. See the README for the subcommands.

use absrig::cli::{Cli, Command, RunArgs};
use absrig::commands::{compare, curves, estimate, open_loop, run};
use absrig::report::{EXIT_INCOMPLETE, NonFiniteFigures, print_json};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            if err.downcast_ref::<NonFiniteFigures>().is_some() {
                ExitCode::from(EXIT_INCOMPLETE)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Curves(args)) => {
            let report = curves::run(&args)?;
            if args.json {
                print_json(&report)
            } else {
                curves::print_text(&report);
                Ok(())
            }
        }
        Some(Command::OpenLoop(args)) => {
            let report = open_loop::run(&args.scenario, args.duty, args.csv.as_deref())?;
            if args.json {
                print_json(&report)
            } else {
                open_loop::print_text(&report);
                Ok(())
            }
        }
        Some(Command::Run(args)) => run_command(&args),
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
                print_json(&report)
            } else {
                compare::print_text(&report);
                Ok(())
            }
        }
        Some(Command::Estimate(args)) => {
            let report = estimate::run(&args)?;
            if args.json {
                print_json(&report)
            } else {
                estimate::print_text(&report);
                Ok(())
            }
        }
        None => {
            println!(
                "absrig: no subcommand given, so running the main job: a closed-loop ABS stop"
            );
            println!(
                "on the simulated rig (scenario 'wet', 50 -> 10 km/h, gain-scheduled controller 'gs')."
            );
            println!("See `absrig --help` for the other commands.\n");
            run_command(&RunArgs {
                scenario: "wet".into(),
                controller: None,
                json: false,
                csv: Some(DEMO_CSV.into()),
                realtime: false,
            })
        }
    }
}

/// `absrig run` (also the main job, with the demo's arguments).
fn run_command(args: &RunArgs) -> anyhow::Result<()> {
    let report = run::run(&run::RunRequest {
        scenario: &args.scenario,
        controller: args.controller.as_deref(),
        realtime: args.realtime,
        csv: args.csv.as_deref(),
    })?;
    for warning in &report.summary.warnings[report.warned_before_run..] {
        eprintln!("warning: {warning}");
    }
    if args.json {
        print_json(&report)?;
    } else {
        run::print_text(&report, args.csv.as_deref());
    }
    run::check_figures(&report)?;
    Ok(())
}

/// Trajectory file of the default demo.
const DEMO_CSV: &str = "out/run-wet-gs.csv";
