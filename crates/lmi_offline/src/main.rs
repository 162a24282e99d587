//! `cargo run --release -p lmi_offline -- [--config FILE] [--out FILE] [--json-out FILE] [--json]`
//!
//! Solves the scheduled and the quadratic-stability LMI, verifies the result, writes the
//! Rust gain table for `abs_rt` (`--out`) and the JSON export (`--json-out`), and prints a
//! summary (or one JSON object with `--json`).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use lmi_offline::{DesignConfig, GainTable, Mode, VERTICES, load_config, synthesize, verify};
use serde::Serialize;

/// Offline gain synthesis for the ABS rig (LMI over 64 vertices, Clarabel).
#[derive(Debug, Parser)]
#[command(name = "lmi_offline", version, about)]
struct Args {
    /// Synthesis inputs (TOML); default: the checked-in crates/lmi_offline/config/default.toml.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Rust gain table to write (default crates/abs_rt/src/gain_table.rs; "-" to skip).
    #[arg(long)]
    out: Option<PathBuf>,
    /// JSON export to write (default crates/lmi_offline/gains/gain_table.json; "-" to skip).
    #[arg(long = "json-out")]
    json_out: Option<PathBuf>,
    /// Print one JSON object on stdout instead of the text summary.
    #[arg(long)]
    json: bool,
}

/// `--json` keys.
#[derive(Debug, Serialize)]
struct Summary {
    version: &'static str,
    schema_version: u32,
    config_hash: String,
    gamma: f64,
    gamma_quadratic: Option<f64>,
    status: String,
    iterations: u32,
    solve_s: f64,
    wall_s: f64,
    vertices: usize,
    eps: f64,
    min_vertex_margin: f64,
    grid_points: usize,
    grid_worst_decrease: f64,
    grid_worst_pole: f64,
    grid_worst_damping_with_lag: f64,
    full_worst_pole: f64,
    full_worst_at: [f64; 4],
}

const WORKSPACE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(args: &Args) -> anyhow::Result<()> {
    let start = Instant::now();
    let default_config = PathBuf::from(WORKSPACE).join("crates/lmi_offline/config/default.toml");
    let config: DesignConfig = load_config(args.config.as_ref().unwrap_or(&default_config))?;
    let scheduled = synthesize(&config, Mode::Scheduled)?;
    let quadratic = synthesize(&config, Mode::Quadratic).ok();
    let check = verify(&config, &scheduled)?;
    let table = GainTable::new(&config, &scheduled, quadratic.as_ref(), check.clone())?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(WORKSPACE).join("crates/abs_rt/src/gain_table.rs"));
    if out.as_os_str() != "-" {
        std::fs::write(&out, table.rust_source())
            .map_err(|e| anyhow::anyhow!("--out {}: {e}", out.display()))?;
    }
    let json_out = args.json_out.clone().unwrap_or_else(|| {
        PathBuf::from(WORKSPACE).join("crates/lmi_offline/gains/gain_table.json")
    });
    if json_out.as_os_str() != "-" {
        let text = serde_json::to_string_pretty(&table)?;
        std::fs::write(&json_out, text + "\n")
            .map_err(|e| anyhow::anyhow!("--json-out {}: {e}", json_out.display()))?;
    }
    let summary = Summary {
        version: env!("CARGO_PKG_VERSION"),
        schema_version: 1,
        config_hash: table.config_hash.clone(),
        gamma: scheduled.gamma,
        gamma_quadratic: quadratic.as_ref().map(|q| q.gamma),
        status: scheduled.status.clone(),
        iterations: scheduled.iterations,
        solve_s: scheduled.solve_s,
        wall_s: start.elapsed().as_secs_f64(),
        vertices: VERTICES,
        eps: config.weights.eps,
        min_vertex_margin: check.min_vertex_margin,
        grid_points: check.grid_points,
        grid_worst_decrease: check.grid_worst_decrease,
        grid_worst_pole: check.grid_worst_pole,
        grid_worst_damping_with_lag: check.grid_worst_damping_with_lag,
        full_worst_pole: check.full_worst_pole,
        full_worst_at: check.full_worst_at,
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "gain-scheduled LQ synthesis, {} vertices, Clarabel {}",
            summary.vertices, summary.status
        );
        println!("  gamma (scheduled)        {:.6e}", summary.gamma);
        match summary.gamma_quadratic {
            Some(g) => println!("  gamma (quadratic)        {g:.6e}"),
            None => println!("  gamma (quadratic)        infeasible"),
        }
        println!(
            "  iterations / solve       {} / {:.3} s",
            summary.iterations, summary.solve_s
        );
        println!(
            "  min vertex margin        {:.3e} (must be <= -eps = {:.1e})",
            summary.min_vertex_margin, -summary.eps
        );
        println!(
            "  grid ({} points):   worst decrease {:.3} 1/s, worst pole {:.3} 1/s, worst damping {:.3}",
            summary.grid_points,
            summary.grid_worst_decrease,
            summary.grid_worst_pole,
            summary.grid_worst_damping_with_lag
        );
        println!(
            "  full linearization:      worst pole {:.3} 1/s at {:.1} km/h, alpha {:.3}, mu {:.3}, dmu/dlambda {:.3}",
            summary.full_worst_pole,
            summary.full_worst_at[0],
            summary.full_worst_at[1],
            summary.full_worst_at[2],
            summary.full_worst_at[3]
        );
        println!(
            "  gain table: {}  export: {}",
            out.display(),
            json_out.display()
        );
    }
    Ok(())
}
