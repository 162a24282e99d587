//! Bring your own controller: a sliding-mode slip law ([`law::SlidingMode`]) scored next to
//! the built-in controllers on the five built-in scenarios, then compared with them in a
//! robustness campaign of 200 draws.
//!
//! ```text
//! cargo run --release --example sliding_mode            # scorecard and 200 draws
//! cargo run --release --example sliding_mode -- 20      # fewer draws
//! ```

mod law;

use rig_loop::{Contender, LawFactory};
use rig_sim::{BUILTIN_SCENARIOS, Scenario};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let draws: u64 = match std::env::args().nth(1) {
        Some(n) => n.parse().map_err(|e| format!("draws = {n:?}: {e}"))?,
        None => 200,
    };
    let sliding = LawFactory::new("sliding-mode", law::SlidingMode::default);
    let mut contenders = Contender::builtins();
    contenders.push(Contender::Law(sliding.clone()));
    for name in BUILTIN_SCENARIOS {
        let scenario = Scenario::builtin(name).ok_or("a built-in scenario")?;
        for c in &contenders {
            let s = c.run(&scenario, &mut ())?;
            println!(
                "{name:14} {:13} stop {:.3} m rmse {:.5} lock {:.3} rec {:?} sat {:.2} faults {} invalid {}",
                s.controller,
                s.stop_distance_m,
                s.slip_rmse,
                s.wheel_lock_s,
                s.recovery_s,
                s.saturated_frac,
                s.faults,
                s.law_invalid_ticks
            );
        }
    }
    let spec = campaign::Spec::default_spec()?;
    let indices: Vec<u64> = (0..draws).collect();
    let rows = campaign::run_indices_with(&spec, 1, &indices, 2, &[Contender::Law(sliding)], &|_| {})?;
    let summary = campaign::summarize(&spec.name, 1, &rows);
    println!("{}", serde_json::to_string_pretty(&summary)?);
    Ok(())
}
