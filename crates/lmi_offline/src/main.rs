//! `cargo run --release -p lmi_offline -- [--config FILE] [--out FILE] [--json-out FILE] [--json]
//! [--export-sdp FILE] [--blas-threads N]`
//!
//! Solves the scheduled and the quadratic-stability LMI, verifies the result, writes the
//! Rust gain table for `abs_rt` (`--out`) and the JSON export (`--json-out`), and prints a
//! summary (or one JSON object with `--json`). `--export-sdp` also writes the scheduled
//! design's SDP in SDPA sparse format for an independent solver.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use lmi_offline::{
    DesignConfig, GainTable, Mode, VERTICES, load_config, sdp_problem, synthesize, verify,
};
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
    /// Also write the scheduled design's SDP, exactly as Clarabel receives it, in SDPA
    /// sparse format (`.dat-s`, read by CSDP, SDPA and most SDP solvers).
    #[arg(long = "export-sdp", value_name = "FILE")]
    export_sdp: Option<PathBuf>,
    /// OpenBLAS threads for the solves. The program sets them itself (OPENBLAS_NUM_THREADS
    /// is overridden); 1 makes the table reproducible bit for bit.
    #[arg(long = "blas-threads", value_name = "N", default_value_t = 1,
          value_parser = clap::value_parser!(u16).range(1..))]
    blas_threads: u16,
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
    method: lmi_offline::SolveMethod,
    blas_threads: usize,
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
    if !lmi_offline::blas_coretype_pinned() {
        return reexec_with_pinned_kernels();
    }
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// OpenBLAS chose its kernels when it loaded, before `main`: run this program again with
/// `OPENBLAS_CORETYPE` = [`lmi_offline::BLAS_CORETYPE`] (same arguments), so that the table
/// does not depend on the CPU (`blas.rs`).
fn reexec_with_pinned_kernels() -> ExitCode {
    use std::os::unix::process::CommandExt;
    let exe = match std::env::current_exe() {
        Ok(exe) => exe,
        Err(e) => {
            eprintln!("error: cannot find this program to restart it with OPENBLAS_CORETYPE: {e}");
            return ExitCode::from(1);
        }
    };
    let e = std::process::Command::new(exe)
        .args(std::env::args_os().skip(1))
        .env("OPENBLAS_CORETYPE", lmi_offline::BLAS_CORETYPE)
        .exec();
    eprintln!("error: cannot restart with OPENBLAS_CORETYPE: {e}");
    ExitCode::from(1)
}

fn run(args: &Args) -> anyhow::Result<()> {
    let start = Instant::now();
    let default_config = PathBuf::from(WORKSPACE).join("crates/lmi_offline/config/default.toml");
    let config: DesignConfig = load_config(args.config.as_ref().unwrap_or(&default_config))?;
    if let Some(path) = &args.export_sdp {
        let comment = format!(
            "lmi_offline {}: gain-scheduled LQ LMI (scheduled mode), config hash {}; minimize gamma = trace(W) = c'x",
            env!("CARGO_PKG_VERSION"),
            lmi_offline::config_hash(&config)
        );
        let text = sdp_problem(&config, Mode::Scheduled)?.to_sdpa(&comment);
        std::fs::write(path, text)
            .map_err(|e| anyhow::anyhow!("--export-sdp {}: {e}", path.display()))?;
    }
    lmi_offline::set_blas_threads(usize::from(args.blas_threads));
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
        method: config.solver.method,
        blas_threads: lmi_offline::blas_threads(),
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
            "gain-scheduled LQ synthesis, {} vertices, Clarabel {} ({:?} method, {} BLAS thread(s))",
            summary.vertices, summary.status, summary.method, summary.blas_threads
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
