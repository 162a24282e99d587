//! Grid sweep used to tune the baseline controllers (PI gains, bang-bang band) on the
//! built-in scenarios: `cargo run --release --example tune_baselines`. The chosen values are
//! the defaults in `abs_rt::controller::ControllerParams::DEFAULT`.

use abs_rt::controller::{ControllerKind, ControllerParams};
use absrig::commands::run::run_closed_loop;
use rig_sim::Scenario;
fn main() {
    let scen: Vec<Scenario> = ["wet", "frozen", "wet-to-frozen", "frozen-to-wet"]
        .iter()
        .map(|n| Scenario::builtin(n).unwrap())
        .collect();
    for kp in [60.0, 100.0, 160.0, 250.0] {
        for ki in [400.0, 800.0, 1600.0, 3200.0] {
            let mut p = ControllerParams::with_kind(ControllerKind::Pi);
            p.pi.kp_nm = kp;
            p.pi.ki_nm_per_s = ki;
            let r: Vec<f64> = scen
                .iter()
                .map(|s| {
                    run_closed_loop(s, p, false, false)
                        .unwrap()
                        .report
                        .slip_rmse
                })
                .collect();
            println!(
                "pi kp {kp} ki {ki}: {:?}",
                r.iter()
                    .map(|x| (x * 1e4).round() / 1e4)
                    .collect::<Vec<_>>()
            );
        }
    }
    for band in [0.0, 0.001] {
        let mut p = ControllerParams::with_kind(ControllerKind::BangBang);
        p.bang_bang_band = band;
        let r: Vec<f64> = scen
            .iter()
            .map(|s| {
                run_closed_loop(s, p, false, false)
                    .unwrap()
                    .report
                    .slip_rmse
            })
            .collect();
        println!(
            "bb band {band}: {:?}",
            r.iter()
                .map(|x| (x * 1e4).round() / 1e4)
                .collect::<Vec<_>>()
        );
    }
}
