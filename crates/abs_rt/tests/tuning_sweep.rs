//! Sensitivity of alpha_settle_s to the alpha process noise and the initial alpha spread
//! (ignored by default; `cargo test -p abs_rt --release --test tuning_sweep -- --ignored
//! --nocapture`). The README quotes it.

mod common;

use abs_rt::EstimatorParams;
use abs_rt::road_estimator::NoiseTuning;
use common::{ROADS, params_from_plant, run};
use rig_sim::Scenario;

#[test]
#[ignore]
fn tuning_sweep() {
    println!(
        "| sd(alpha) per step | initial sd(alpha) | sd(omega1) per step | dry | wet | frozen | mean alpha_hat late (dry/wet/frozen) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for q_alpha in [1e-3, 2e-3, 4e-3] {
        for p0_alpha in [0.3, 0.5] {
            for q_w1 in [0.005, 0.02] {
                let mut cells = Vec::new();
                let mut late = Vec::new();
                for (name, duty) in ROADS {
                    let sc = Scenario::builtin(name).unwrap();
                    let p = EstimatorParams {
                        noise: NoiseTuning {
                            road_alpha: q_alpha,
                            upper_omega_rad_s: q_w1,
                            ..NoiseTuning::DEFAULT
                        },
                        initial_alpha_std: p0_alpha,
                        ..params_from_plant(&sc.plant)
                    };
                    let f = run(&sc, duty, p);
                    cells.push(f.settle_s.map_or("-".to_string(), |s| format!("{s:.3}")));
                    late.push(format!("{:.3}", f.mean_alpha_late));
                }
                println!(
                    "| {q_alpha} | {p0_alpha} | {q_w1} | {} | {} |",
                    cells.join(" | "),
                    late.join(" / ")
                );
            }
        }
    }
}
