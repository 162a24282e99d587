//! The log of a user law's run replays with the same law bit for bit, and with another law
//! names the first output that differs.

use abs_rt::controller::{LawContext, LawOutput, SlipLaw};
use rig_loop::{ClosedLoop, RunOptions};
use rig_sim::Scenario;

/// A proportional slip law with a gain of `k` N m per unit slip around 3 N m.
struct Proportional(f64);

impl SlipLaw for Proportional {
    fn name(&self) -> &str {
        "proportional"
    }
    fn reset(&mut self) {}
    fn command(&mut self, ctx: &LawContext<'_>) -> LawOutput {
        LawOutput::torque(3.0 - self.0 * ctx.slip_error())
    }
}

#[test]
fn a_user_laws_log_replays_with_the_law_and_a_changed_gain_is_named() {
    let path = std::env::temp_dir().join(format!("absrig-replay-law-{}.mcap", std::process::id()));
    let info = rig_log::RunInfo {
        program_version: studies::VERSION.into(),
        git_describe: None,
        scenario_origin: Some("wet".into()),
        scenario_text: None,
    };
    let mut sink = rig_log::McapSink::create(rig_log::SinkOptions::new(&path, info)).unwrap();
    let options = RunOptions::for_law(Scenario::builtin("wet").unwrap()).unwrap();
    ClosedLoop::with_law(options, Proportional(40.0))
        .unwrap()
        .run(&mut sink);
    assert!(sink.finish().unwrap().complete());
    let log = rig_log::read_log(&path).unwrap();
    let same = studies::replay::replay_log_with_law(&log, Proportional(40.0)).unwrap();
    assert_eq!(
        (same.mismatches, same.controller.as_str()),
        (0, "proportional")
    );
    assert!(same.steps > 2000 && same.compared > 100_000, "{same:?}");
    let other = studies::replay::replay_log_with_law(&log, Proportional(41.0)).unwrap();
    let first = other.first_mismatch.expect("a mismatch");
    // the command: the duty, the first field of the channel
    assert_eq!(
        (first.channel.as_str(), first.field),
        ("/abs/control", "duty")
    );
    assert!(first.tick > 0 && other.mismatches > 0);
    std::fs::remove_file(&path).unwrap();
}
