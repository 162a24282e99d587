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

use abs_rt::controller::{Controller, ControllerKind, ControllerParams, Inputs};
use rig_loop::{ClosedLoop, Recorder, RunOptions};
use rig_sim::{Scenario, StopConditions};
use std::hint::black_box;

/// Ticks of the warm-up of the controller-step workload.
const WARM_UP_TICKS: usize = 300;
/// Controller steps counted.
const STEPS: usize = 200;

fn options(time_limit_s: f64) -> RunOptions {
    let scenario = Scenario::builtin("wet").unwrap();
    let stop = StopConditions {
        time_limit_s,
        ..scenario.stop_conditions()
    };
    RunOptions::with_controller(
        scenario,
        ControllerParams::with_kind(ControllerKind::GainScheduled),
    )
    .stop_conditions(stop)
}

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
            let period = Scenario::builtin("wet").unwrap().plant.period_s;
            let total = WARM_UP_TICKS + STEPS;
            let mut run = Recorder::default();
            ClosedLoop::new(options(total as f64 * period))
                .unwrap()
                .run(&mut run);
            let inputs: Vec<Inputs> = run
                .records
                .iter()
                .map(|r| r.delivered.expect("every sample is delivered"))
                .collect();
            assert_eq!(inputs.len(), total, "the stop ended before the window");
            let mut controller =
                Controller::new(ControllerParams::with_kind(ControllerKind::GainScheduled))
                    .unwrap();
            for i in &inputs[..WARM_UP_TICKS] {
                controller.step(i);
            }
            let acc = measured_controller_steps(&mut controller, &inputs[WARM_UP_TICKS..]);
            assert!(acc.is_finite());
            println!("{STEPS}");
        }
        "closed-loop" => {
            let mut engine = ClosedLoop::new(options(1.0)).unwrap();
            let ticks = measured_closed_loop_second(&mut engine);
            println!("{ticks}");
        }
        _ => {
            eprintln!("usage: step_instructions steps|closed-loop");
            std::process::exit(2);
        }
    }
}
