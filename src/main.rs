//! The `absrig` command-line program. See the README for the subcommands.

use absrig::cli::{Cli, Command};
use absrig::commands::{curves, estimate, open_loop};
use absrig::report::print_json;
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(1)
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
            println!("absrig: no subcommand given, so running the default demo.");
            println!(
                "The closed-loop ABS controller does not exist yet: this is the wet open-loop demo"
            );
            println!(
                "(constant brake duty {DEMO_DUTY}, below the wet lock threshold of about 0.515)."
            );
            println!("Trajectory: {DEMO_CSV}\n");
            std::fs::create_dir_all("out")?;
            let report = open_loop::run("wet", DEMO_DUTY, Some(std::path::Path::new(DEMO_CSV)))?;
            open_loop::print_text(&report);
            Ok(())
        }
    }
}

/// Duty of the default demo.
const DEMO_DUTY: f64 = 0.5;
/// Trajectory file of the default demo.
const DEMO_CSV: &str = "out/demo-wet-open-loop.csv";
