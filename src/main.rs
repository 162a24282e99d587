//! The `absrig` command-line program. See the README for the subcommands.

use absrig::cli::{Cli, Command};
use absrig::commands::curves;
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
        None => {
            println!("absrig: no subcommand given; printing the wet-road curve at 50 km/h.");
            println!("(The closed-loop demo will replace this once the simulator exists.)\n");
            let args = absrig::cli::CurvesArgs {
                alpha: lugre::RoadPreset::Wet.alpha(),
                speed_kmh: 50.0,
                points: 21,
                json: false,
            };
            curves::print_text(&curves::run(&args)?);
            Ok(())
        }
    }
}
