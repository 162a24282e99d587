//! Command-line interface: subcommands, flags and validated value parsers.
//!
//! Every numeric flag goes through a parser that rejects NaN, infinities and values outside
//! the documented range with a message naming the value and the range (numbers in their
//! short form, [`fmt_number`]); clap adds the flag's name and the value as typed, and exits
//! with status 2.

use clap::{Args, Parser, Subcommand};

use crate::report::fmt_number;

/// absrig: ABS laboratory rig simulation, road estimation and gain-scheduled slip control.
#[derive(Debug, Parser)]
#[command(name = "absrig", version, about, long_about = None, after_help = MAIN_JOB_HELP)]
pub struct Cli {
    /// Subcommand; without one, the main job runs ([`MAIN_JOB_HELP`]).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// What runs without a subcommand, as the top-level `--help` says it.
pub const MAIN_JOB_HELP: &str = "\
Without a command, absrig runs the main job: a closed-loop ABS stop of the simulated rig
on the built-in scenario 'wet' (50 -> 10 km/h) with the gain-scheduled controller 'gs'.
It prints the summary and writes the run's MCAP log to out/run-wet-gs.mcap, as
`absrig run --scenario wet` does.";

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the steady-state mu-lambda curve of the LuGre model and its peak (Fig. 2).
    Curves(CurvesArgs),
    /// Brake the simulated rig with a constant PWM duty and summarize the stop.
    OpenLoop(OpenLoopArgs),
    /// Brake open loop and run the road estimator (UKF) on the simulated encoder counts.
    Estimate(EstimateArgs),
    /// Closed-loop braking run: the ABS controller against the simulated rig.
    Run(RunArgs),
    /// Every controller on every built-in scenario: the scorecard.
    Compare(CompareArgs),
    /// Re-run the controller on a log's inputs and check every output bit for bit.
    Replay(ReplayArgs),
    /// Channels, message counts, time range and metadata of an MCAP log.
    LogInfo(LogInfoArgs),
    /// Randomized closed-loop stops drawn from a spec, in parallel: the robustness campaign.
    Campaign(CampaignArgs),
}

/// The controllers' names as the parser's possible values of `--controller`: a name outside
/// them is a usage error (status 2), as any other flag value the parser checks.
fn controller_names() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(rig_loop::config::controller_names())
}

/// Most runs of one `absrig campaign` (`campaign::MAX_RUNS`, Python's cap too; beyond, split
/// the indices over machines: Dask, from Python).
pub const CAMPAIGN_RUNS_MAX: u32 = campaign::MAX_RUNS as u32;
const _: () = assert!(campaign::MAX_RUNS <= u32::MAX as u64);

/// Arguments of `absrig campaign`.
#[derive(Debug, Args)]
pub struct CampaignArgs {
    /// Campaign spec (TOML; format in crates/campaign/src/spec.rs). Default: the built-in
    /// campaigns/default.toml.
    #[arg(long, value_name = "FILE")]
    pub spec: Option<std::path::PathBuf>,
    /// Number of runs (draws), run indices 0 to N-1, in [1, 10000000].
    #[arg(long, default_value_t = 100, allow_hyphen_values = true, value_parser = parse_runs)]
    pub runs: u32,
    /// Seed of the draws: run K's draw is a function of (seed, K) alone.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub seed: u64,
    /// Threads, in [1, 1024] (default: the machine's parallelism). The results do not depend
    /// on it.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_jobs)]
    pub jobs: Option<u32>,
    /// Print the summary as one JSON object instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Write rows.jsonl, rows.csv and summary.json here (with --replay-run: run-K.toml and
    /// run-K.json).
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Run only run K (as it runs in the campaign) and print its row.
    #[arg(long = "replay-run", value_name = "K")]
    pub replay_run: Option<u64>,
    /// With --replay-run: print run K's scenario file (TOML) instead of its row.
    #[arg(long = "print-scenario", requires = "replay_run")]
    pub print_scenario: bool,
}

fn parse_runs(text: &str) -> Result<u32, String> {
    parse_count(text, 1, CAMPAIGN_RUNS_MAX)
}

fn parse_jobs(text: &str) -> Result<u32, String> {
    parse_count(text, 1, 1024)
}

/// Arguments of `absrig compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Scenario to score (built-in name or TOML file); repeat for several. Default: the five
    /// built-in scenarios.
    #[arg(long = "scenario")]
    pub scenarios: Vec<String>,
    /// Print one JSON object instead of the Markdown scorecard.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `absrig run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Built-in scenario (dry, wet, frozen, wet-to-frozen, frozen-to-wet) or a scenario TOML file.
    #[arg(long, default_value = "wet")]
    pub scenario: String,
    /// Controller: gs, oracle, lqr-fixed, pi, bang-bang, none (default: the scenario's, else gs).
    #[arg(long, value_parser = controller_names())]
    pub controller: Option<String>,
    /// Print one JSON object instead of the text summary.
    #[arg(long)]
    pub json: bool,
    /// Write the trajectory to this CSV file.
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
    /// Pace the loop against the wall clock (1 tick per period) and report jitter.
    #[arg(long)]
    pub realtime: bool,
    /// Write the MCAP log here (default: `out/run-<scenario>-<controller>.mcap`).
    #[arg(long, value_name = "FILE", conflicts_with = "no_log")]
    pub mcap: Option<std::path::PathBuf>,
    /// Do not write the MCAP log.
    #[arg(long = "no-log")]
    pub no_log: bool,
}

/// Arguments of `absrig replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// An MCAP log written by `absrig run`.
    pub file: std::path::PathBuf,
    /// Print one JSON object instead of the text summary.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `absrig log-info`.
#[derive(Debug, Args)]
pub struct LogInfoArgs {
    /// An MCAP log written by `absrig run`.
    pub file: std::path::PathBuf,
    /// Print one JSON object instead of the text summary.
    #[arg(long)]
    pub json: bool,
}

pub use studies::{MeasureArg, ModelArg, SPEED_KMH_MAX, SPEED_KMH_MIN};

/// Arguments of `absrig estimate`.
#[derive(Debug, Args)]
pub struct EstimateArgs {
    /// Built-in scenario or scenario TOML file.
    #[arg(long, default_value = "wet")]
    pub scenario: String,
    /// Brake PWM duty in [0, 1].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_duty)]
    pub duty: f64,
    /// Encoders used by the estimator (default: the scenario's `[estimator] measurement`, else
    /// both).
    #[arg(long, value_enum)]
    pub measure: Option<MeasureArg>,
    /// Friction model of the estimator (default: the scenario's `[estimator] model`, else
    /// lumped).
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Initial road estimate alpha_hat, in [0.05, 2] (default: the scenario's `[estimator]
    /// initial_alpha`, else 0.5).
    #[arg(long = "initial-alpha", allow_hyphen_values = true, value_parser = parse_alpha)]
    pub initial_alpha: Option<f64>,
    /// Print one JSON object instead of the text summary.
    #[arg(long)]
    pub json: bool,
    /// Write the trajectory (one row per tick) to this CSV file.
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
}

/// Arguments of `absrig open-loop`.
#[derive(Debug, Args)]
pub struct OpenLoopArgs {
    /// Built-in scenario (dry, wet, frozen, wet-to-frozen, frozen-to-wet) or a scenario TOML file.
    #[arg(long, default_value = "wet")]
    pub scenario: String,
    /// Brake PWM duty in [0, 1] (the brake has a dead zone below 0.415).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_duty)]
    pub duty: f64,
    /// Print one JSON object instead of the text summary.
    #[arg(long)]
    pub json: bool,
    /// Write the trajectory (one row per tick) to this CSV file.
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
}

/// Arguments of `absrig curves`.
#[derive(Debug, Args)]
pub struct CurvesArgs {
    /// Road parameter alpha (0.11 dry, 0.5 wet, 1.0 frozen), in [0.05, 2].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_alpha)]
    pub alpha: f64,
    /// Road speed r2*omega2 in km/h, in [0.1, 200].
    #[arg(long = "speed-kmh", allow_hyphen_values = true, value_parser = parse_speed_kmh)]
    pub speed_kmh: f64,
    /// Number of slip points from 0 to 1 inclusive, in [2, 100001].
    #[arg(long, default_value_t = 101, allow_hyphen_values = true, value_parser = parse_points)]
    pub points: u32,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Parse a finite `f64`, naming the problem.
pub fn parse_finite(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("'{text}' is not a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("'{text}' is not a finite number"))
    }
}

/// Parse a finite `f64` in `[lo, hi]` (`lo_open` excludes `lo`).
pub fn parse_in_range(text: &str, lo: f64, lo_open: bool, hi: f64) -> Result<f64, String> {
    let value = parse_finite(text)?;
    let ok_lo = if lo_open { value > lo } else { value >= lo };
    if ok_lo && value <= hi {
        Ok(value)
    } else {
        let open = if lo_open { "(" } else { "[" };
        Err(format!(
            "{} is outside the allowed range {open}{}, {}]",
            fmt_number(value),
            fmt_number(lo),
            fmt_number(hi)
        ))
    }
}

/// Parse a whole number in `[lo, hi]`, naming the problem.
pub fn parse_count(text: &str, lo: u32, hi: u32) -> Result<u32, String> {
    let value = parse_finite(text)?;
    if value.fract() != 0.0 {
        return Err(format!(
            "'{text}' is not a whole number (allowed range [{lo}, {hi}])"
        ));
    }
    if value >= f64::from(lo) && value <= f64::from(hi) {
        // whole and within u32
        Ok(value as u32)
    } else {
        Err(format!(
            "{} is outside the allowed range [{lo}, {hi}]",
            fmt_number(value)
        ))
    }
}

fn parse_points(text: &str) -> Result<u32, String> {
    parse_count(text, 2, 100_001)
}

fn parse_alpha(text: &str) -> Result<f64, String> {
    parse_in_range(text, lugre::ALPHA_MIN, false, lugre::ALPHA_MAX)
}

fn parse_duty(text: &str) -> Result<f64, String> {
    parse_in_range(text, 0.0, false, 1.0)
}

fn parse_speed_kmh(text: &str) -> Result<f64, String> {
    parse_in_range(text, SPEED_KMH_MIN, false, SPEED_KMH_MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsers_reject_bad_numbers() {
        assert!(parse_alpha("nan").unwrap_err().contains("not a finite"));
        assert!(parse_alpha("inf").is_err());
        assert!(parse_alpha("abc").unwrap_err().contains("not a number"));
        assert!(parse_alpha("3").unwrap_err().contains("outside"));
        assert_eq!(parse_alpha("0.5"), Ok(0.5));
        assert!(parse_speed_kmh("-5").is_err());
        assert!(parse_speed_kmh("0").is_err());
        assert!(parse_speed_kmh("5e-324").is_err());
        assert_eq!(parse_speed_kmh("0.1"), Ok(0.1));
        assert_eq!(parse_speed_kmh("50"), Ok(50.0));
        assert_eq!(parse_points("101"), Ok(101));
        assert!(parse_points("-1").unwrap_err().contains("outside"));
        assert!(parse_points("99999999999999999999999").is_err());
        assert!(parse_points("2.5").unwrap_err().contains("whole"));
    }
}
