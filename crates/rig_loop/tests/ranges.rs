//! Every key of the plant (and of the estimator's rig) at both ends of its documented range
//! either runs with finite figures or is refused naming a key: the ranges are what the plant
//! and the controller handle (issue "No silent failures": `sigma2_s_per_m = 1e300` ran with
//! `null` figures).

use rig_loop::{ClosedLoop, RunOptions};
use rig_sim::{Scenario, plant_ranges};

/// `key = value` under `[plant]` (or `[estimator]`), as TOML.
fn scenario_with(table: &str, key: &str, value: f64) -> String {
    let (sub, field) = match key.rsplit_once('.') {
        Some((sub, field)) => (format!("{table}.{sub}"), field),
        None => (table.to_string(), key),
    };
    let integer = ["substeps", "encoder_counts_per_rev"].contains(&field);
    let value = if integer {
        format!("{}", value as u64)
    } else {
        format!("{value:e}")
    };
    format!(
        "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_time_s = 0.2\nalpha = 1.0\n\
         [stop]\ntime_limit_s = 0.4\n[{sub}]\n{field} = {value}\n"
    )
}

/// Runs with finite figures, or is refused naming `key`. Returns whether it ran.
fn runs_or_names(text: &str, key: &str) -> bool {
    let refused = |e: &dyn std::fmt::Display| {
        let msg = e.to_string();
        let field = key.rsplit('.').next().unwrap();
        assert!(
            msg.contains(field),
            "{text}: refused without naming {key}: {msg}"
        );
        false
    };
    let scenario = match Scenario::from_toml_str(text, "corner.toml", true) {
        Ok(s) => s,
        Err(e) => return refused(&e),
    };
    let run = RunOptions::new(scenario).and_then(ClosedLoop::new);
    match run {
        Ok(mut run) => {
            let summary = run.run(&mut ());
            assert!(
                summary.non_finite_figures().is_empty(),
                "{text}: not finite: {:?}\n{summary:?}",
                summary.non_finite_figures()
            );
            true
        }
        Err(e) => refused(&e),
    }
}

#[test]
fn every_plant_key_at_both_ends_of_its_range_runs_or_is_refused_by_name() {
    let mut ran = 0;
    for (key, range) in plant_ranges() {
        for value in [range.lo, range.hi] {
            ran += usize::from(runs_or_names(&scenario_with("plant", &key, value), &key));
        }
    }
    // most corners run (the others are refused by the lever, the envelope or the budget)
    assert!(ran > 40, "{ran}");
}

#[test]
fn every_estimator_rig_key_at_both_ends_of_its_range_runs_or_is_refused_by_name() {
    for (key, range) in plant_ranges() {
        if !key.starts_with("rig.") {
            continue;
        }
        for value in [range.lo, range.hi] {
            runs_or_names(&scenario_with("estimator", &key, value), &key);
        }
    }
}
