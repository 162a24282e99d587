//! The workload of the instruction-count guard (`scripts/instruction_guard.sh`), run under
//! `valgrind --tool=callgrind --collect-atstart=no --toggle-collect=...`, which counts only
//! what the two `#[inline(never)]` functions below execute:
//!
//! * `measured_controller_steps`: `STEPS` consecutive `Controller::step` calls (`gs`) of a
//!   wet stop against the simulated rig, from tick 301 on, on the recorded inputs of that
//!   stop (the controller is warmed up for 300 ticks first, outside the count);
//! * `measured_closed_loop_second`: one simulated second (1000 ticks) of the closed loop
//!   (`gs` on `wet`: driver, plant, engine and controller), the engine built outside the
//!   count.
//!
//! Usage: `step_instructions steps|closed-loop`; prints the number of steps or ticks run,
//! which the guard divides the collected count by.

#[path = "../benches/common/wet_stop.rs"]
mod wet_stop;

use abs_rt::controller::{Controller, ControllerKind, Inputs};
use rig_loop::ClosedLoop;
use std::hint::black_box;
use wet_stop::{warmed_on_wet, wet_stop};

/// Controller steps counted.
const STEPS: usize = 200;

#[inline(never)]
fn measured_controller_steps(controller: &mut Controller, inputs: &[Inputs]) -> f64 {
    let mut acc = 0.0;
    for i in inputs {
        acc += controller.step(black_box(i)).duty;
    }
    acc
}

#[inline(never)]
fn measured_closed_loop_second(engine: &mut ClosedLoop) -> u64 {
    engine.run(&mut ()).steps
}

fn main() {
    let what = std::env::args().nth(1).unwrap_or_default();
    match what.as_str() {
        "steps" => {
            let (mut controller, inputs) = warmed_on_wet(ControllerKind::GainScheduled, STEPS);
            let acc = measured_controller_steps(&mut controller, &inputs);
            assert!(acc.is_finite());
            println!("{STEPS}");
        }
        "closed-loop" => {
            let mut engine = ClosedLoop::new(wet_stop(ControllerKind::GainScheduled, 1.0)).unwrap();
            let ticks = measured_closed_loop_second(&mut engine);
            println!("{ticks}");
        }
        _ => {
            eprintln!("usage: step_instructions steps|closed-loop");
            std::process::exit(2);
        }
    }
}
