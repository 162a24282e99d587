//! The workload the step's bench (`benches/controller_step.rs`) and the instruction-count
//! guard's program (`examples/step_instructions.rs`) share: a closed-loop wet stop against the
//! simulated rig (`rig_loop`), a controller warmed up on its first ticks, and the recorded
//! inputs of the ticks after them.

use abs_rt::controller::{Controller, ControllerKind, ControllerParams, Inputs};
use rig_loop::{ClosedLoop, Recorder, RunOptions};
use rig_sim::{Scenario, StopConditions};

/// Ticks of the warm-up.
pub const WARM_UP_TICKS: usize = 300;

/// The built-in `wet` stop with `kind`, ended after `time_limit_s` of simulated time.
pub fn wet_stop(kind: ControllerKind, time_limit_s: f64) -> RunOptions {
    let scenario = Scenario::builtin("wet").unwrap();
    let stop = StopConditions {
        time_limit_s,
        ..scenario.stop_conditions()
    };
    RunOptions::with_controller(scenario, ControllerParams::with_kind(kind)).stop_conditions(stop)
}

/// A `kind` controller stepped over the first [`WARM_UP_TICKS`] ticks of the wet stop, and
/// the inputs of the `steps` ticks after them (the controller is pure, so it is in the state
/// the stop's own controller had there).
pub fn warmed_on_wet(kind: ControllerKind, steps: usize) -> (Controller, Vec<Inputs>) {
    let period = Scenario::builtin("wet").unwrap().plant.period_s;
    let total = WARM_UP_TICKS + steps;
    let mut run = Recorder::default();
    ClosedLoop::new(wet_stop(kind, total as f64 * period))
        .unwrap()
        .run(&mut run);
    let inputs: Vec<Inputs> = run
        .records
        .iter()
        .map(|r| r.delivered.expect("every sample is delivered"))
        .collect();
    assert_eq!(inputs.len(), total, "the stop ended before the window");
    let mut controller = Controller::new(ControllerParams::with_kind(kind)).unwrap();
    for i in &inputs[..WARM_UP_TICKS] {
        controller.step(i);
    }
    (controller, inputs[WARM_UP_TICKS..].to_vec())
}
