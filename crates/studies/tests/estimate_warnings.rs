//! The estimation study returns the warnings the command line says (a long run's work
//! budget, `rig_loop::envelope::check_work`) instead of printing them.

use rig_sim::Scenario;
use studies::estimate::{Estimate, EstimateSettings, run_scenario};

const SETTINGS: EstimateSettings = EstimateSettings {
    duty: 0.44,
    measure: None,
    model: None,
    initial_alpha: None,
};

/// A stop of a few seconds whose time limit (600 s of 300 sub-steps a tick) would take over
/// a minute: above the warning level, below the limit.
fn long_scenario() -> Scenario {
    Scenario::from_toml_str(
        "name = \"long\"\n[road]\ninitial_alpha = 1.0\n[stop]\ntime_limit_s = 600\n\
         [plant]\nsubsteps = 300\n",
        "test",
        true,
    )
    .unwrap()
}

#[test]
fn a_long_estimate_returns_the_work_budget_warning() {
    let scenario = long_scenario();
    let expected = rig_loop::envelope::check_work(
        &scenario,
        &scenario.stop_conditions(),
        rig_loop::envelope::ESTIMATOR_STEP_COST_S,
    )
    .unwrap()
    .expect("the scenario is above the warning level");
    assert!(expected.contains("time_limit_s = 600"), "{expected}");
    let study = Estimate::new(&scenario, &SETTINGS).unwrap();
    assert_eq!(study.warnings(), std::slice::from_ref(&expected));
    let report = study.run(&mut ());
    assert_eq!(report.warnings, vec![expected.clone()]);
    assert_eq!(report.scenario, "long");
    assert!(report.steps > 0 && report.stop_time_s < 600.0, "{report:?}");
    // the warnings are beside the figures, not among the JSON keys
    let json = serde_json::to_value(&report).unwrap();
    assert!(json.get("warnings").is_none(), "{json}");
    // in one call, the same
    let again = run_scenario(&scenario, &SETTINGS, &mut ()).unwrap();
    assert_eq!(again.warnings, vec![expected]);
}

#[test]
fn a_short_estimate_has_no_warning() {
    let scenario = Scenario::builtin("frozen").unwrap();
    let report = run_scenario(&scenario, &SETTINGS, &mut ()).unwrap();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    assert_eq!(report.header.version, env!("CARGO_PKG_VERSION"));
    assert_eq!(report.header.command, "estimate");
}

#[test]
fn an_oversized_estimate_is_refused_naming_the_keys() {
    let scenario = Scenario::from_toml_str(
        "[road]\ninitial_alpha = 0.5\n[stop]\ntime_limit_s = 600\n[plant]\nperiod_s = 1e-5\n\
         substeps = 1000\n",
        "test",
        true,
    )
    .unwrap();
    let e = Estimate::new(&scenario, &SETTINGS).unwrap_err();
    let text = studies::error_chain(&e);
    assert!(
        text.contains("substeps = 1000") && text.contains(" h on"),
        "{text}"
    );
}
