//! Grid sweep used to tune the baseline controllers (PI gains, bang-bang band) on the
//! built-in scenarios with ABS work to do: `cargo run --release --example tune_baselines`
//! (about 5 s). The chosen values are the defaults in
//! `abs_rt::controller::ControllerParams::DEFAULT`.
//!
//! PI objective: the smallest mean `slip_rmse` over wet, frozen, wet-to-frozen and
//! frozen-to-wet (one gain set has to serve every road): kp 100, ki 800. The sweep also prints
//! the minimax choice (kp 50, ki 200: worst 0.0168 instead of 0.0187, mean 0.0110 instead of
//! 0.0102) and the best gains for each road on its own, a best case that no single PI
//! reaches: wet wants high gains
//! (kp 800, ki 1600: 0.0031), frozen low ones (kp 50, ki 200: 0.0072), because on frozen the
//! target lies right of the friction peak where the slow unstable slip mode and the 49 ms
//! brake lag limit the gain.

use abs_rt::controller::{ControllerKind, ControllerParams};
use rig_loop::{ClosedLoop, RunOptions};
use rig_sim::Scenario;

const SCENARIOS: [&str; 4] = ["wet", "frozen", "wet-to-frozen", "frozen-to-wet"];

fn rmse(scenarios: &[Scenario], p: ControllerParams) -> Vec<f64> {
    scenarios
        .iter()
        .map(|s| {
            ClosedLoop::new(RunOptions::with_controller(s.clone(), p))
                .unwrap()
                .run(&mut ())
                .slip_rmse
        })
        .collect()
}

fn rounded(r: &[f64]) -> Vec<f64> {
    r.iter().map(|x| (x * 1e4).round() / 1e4).collect()
}

fn main() {
    let scen: Vec<Scenario> = SCENARIOS
        .iter()
        .map(|n| Scenario::builtin(n).unwrap())
        .collect();
    let mut results: Vec<((f64, f64), Vec<f64>)> = Vec::new();
    for kp in [25.0, 50.0, 100.0, 200.0, 400.0, 800.0] {
        for ki in [100.0, 200.0, 400.0, 800.0, 1600.0, 6400.0] {
            let mut p = ControllerParams::with_kind(ControllerKind::Pi);
            p.pi.kp_nm = kp;
            p.pi.ki_nm_per_s = ki;
            let r = rmse(&scen, p);
            println!("pi kp {kp} ki {ki}: {:?}", rounded(&r));
            results.push(((kp, ki), r));
        }
    }
    let mean = |r: &[f64]| r.iter().sum::<f64>() / r.len() as f64;
    let (gains, r) = results
        .iter()
        .min_by(|a, b| mean(&a.1).total_cmp(&mean(&b.1)))
        .unwrap();
    println!(
        "pi smallest mean over the four roads (the default): kp {} ki {}: {:?}",
        gains.0,
        gains.1,
        rounded(r)
    );
    let worst = |r: &[f64]| r.iter().copied().fold(0.0, f64::max);
    let (gains, r) = results
        .iter()
        .min_by(|a, b| worst(&a.1).total_cmp(&worst(&b.1)))
        .unwrap();
    println!(
        "pi minimax over the four roads: kp {} ki {}: {:?}",
        gains.0,
        gains.1,
        rounded(r)
    );
    for (i, name) in SCENARIOS.iter().enumerate() {
        let (gains, r) = results
            .iter()
            .min_by(|a, b| a.1[i].total_cmp(&b.1[i]))
            .unwrap();
        println!(
            "pi best on {name} alone: kp {} ki {}: {:.4}",
            gains.0, gains.1, r[i]
        );
    }
    for band in [0.0, 0.001] {
        let mut p = ControllerParams::with_kind(ControllerKind::BangBang);
        p.bang_bang_band = band;
        println!("bb band {band}: {:?}", rounded(&rmse(&scen, p)));
    }
}
