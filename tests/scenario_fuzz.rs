//! Mutated scenario files never panic, never give a silently incomplete run, and every
//! rejection names a key (issue "No silent failures", must-show).
//!
//! The base file is a scenario around `scenarios/rig-default.toml` (every plant key, under
//! `[plant]`), with every scenario and estimator key, three `[[faults]]` entries and a short
//! `[stop] time_limit_s`. Each
//! case applies one to three mutations: a random key's value replaced by an extreme or
//! wrong-typed literal (`0`, `-1`, `1e300`, `5e-324`, `nan`, `inf`, `"NaN"`, huge integers,
//! `true`, an array), a key deleted, or a table header duplicated. Through the library
//! (`Scenario::from_toml_str`, `RunOptions::new`, `ClosedLoop::run`, under `catch_unwind`)
//! and, for fewer cases, through the binary (`absrig run --scenario FILE --json`):
//!
//! * no panic;
//! * an accepted run has every figure finite except the documented `null`s
//!   (`RunSummary::non_finite_figures`; in the JSON, `null` only where the schema allows it);
//! * a rejection is `Display` text that names a key of the mutated file (its dotted key, or
//!   `key = ` for a top-level one) or the file itself (for a TOML error).
//!
//! Seeded (proptest `RngSeed::Fixed`), no regression files: the case counts and seeds are
//! [`LIBRARY_CASES`] / [`LIBRARY_SEED`] and [`BINARY_CASES`] / [`BINARY_SEED`] (README,
//! "Scenario fuzzing").

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use rig_loop::{ClosedLoop, RunOptions};
use rig_sim::Scenario;

/// Cases through the library.
const LIBRARY_CASES: u32 = 3000;
/// Seed of the library cases.
const LIBRARY_SEED: u64 = 20_260_101;
/// Cases through the binary.
const BINARY_CASES: u32 = 150;
/// Seed of the binary cases.
const BINARY_SEED: u64 = 20_260_102;

/// The literals a value is replaced by.
const LITERALS: [&str; 14] = [
    "0",
    "-1",
    "1e300",
    "-1e300",
    "5e-324",
    "nan",
    "inf",
    "\"NaN\"",
    "9223372036854775807",
    "99999999999999999999",
    "true",
    "[1.0]",
    "\"wet\"",
    "1",
];

/// The base scenario: scenario and estimator keys, and `rig-default.toml` under `[plant]`.
fn base_scenario() -> String {
    let rig = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/rig-default.toml"
    ))
    .unwrap();
    let mut text = String::from(
        "name = \"fuzz\"\ninitial_speed_kmh = 50.0\ncontroller = \"gs\"\n\
         [road]\ninitial_alpha = 0.5\ntransition = \"blend\"\n\
         [[road.changes]]\nat_time_s = 0.1\nalpha = 1.0\n\
         [[road.changes]]\nat_distance_m = 2.0\nalpha = 0.3\n\
         [stop]\nspeed_kmh = 10.0\ntime_limit_s = 0.25\nlocked_for_s = 0.2\n\
         [estimator]\ninitial_alpha = 0.5\nmeasurement = \"both\"\nmodel = \"average-lumped\"\n\
         period_s = 0.001\nencoder_counts_per_rev = 4096\n\
         [estimator.rig]\nupper_radius_m = 0.0995\nlower_radius_m = 0.099\n\
         upper_inertia_kg_m2 = 7.53e-3\nlower_inertia_kg_m2 = 25.60e-3\n\
         upper_viscous_nm_s = 1.1874e-4\nlower_viscous_nm_s = 2.1468e-4\n\
         upper_static_nm = 0.0032\nlower_static_nm = 0.0925\nlever_torque_nm = 19.62\n\
         lever_length_m = 0.370\nlever_angle_deg = 65.61\n\
         [[faults]]\nkind = \"brake-fraction\"\nat_time_s = 0.1\nduration_s = 0.05\nfraction = 0.5\n\
         [[faults]]\nkind = \"encoder-bias\"\nat_time_s = 0.15\nwheel = \"upper\"\noffset_counts = 100\n\
         [[faults]]\nkind = \"encoder-scale\"\nat_time_s = 0.2\nwheel = \"lower\"\nscale = 1.5\n\
         [plant]\n",
    );
    for line in rig.lines() {
        let line = line.split('#').next().unwrap().trim_end();
        match line.strip_prefix('[') {
            Some(table) => text.push_str(&format!("[plant.{table}\n")),
            None if !line.is_empty() => text.push_str(&format!("{line}\n")),
            None => {}
        }
    }
    text
}

/// The dotted keys and tables of a TOML text as written (`plant.rig.lever_length_m`,
/// `road.changes[1].alpha`, `road.changes[1]`, `initial_speed_kmh`), line by line.
fn dotted_keys(text: &str) -> Vec<String> {
    let mut table = String::new();
    let mut arrays: Vec<(String, usize)> = Vec::new();
    let mut keys = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            let n = match arrays.iter_mut().find(|(a, _)| a == name) {
                Some((_, n)) => {
                    *n += 1;
                    *n
                }
                None => {
                    arrays.push((name.to_string(), 0));
                    0
                }
            };
            table = format!("{name}[{n}]");
            keys.push(table.clone());
        } else if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = name.to_string();
            keys.push(table.clone());
        } else if let Some((key, _)) = line.split_once(" = ") {
            keys.push(if table.is_empty() {
                key.to_string()
            } else {
                format!("{table}.{key}")
            });
        }
    }
    keys
}

/// One mutation of a scenario's lines.
#[derive(Debug, Clone)]
enum Mutation {
    /// The value of the `n`-th `key = value` line (modulo their count) replaced.
    Value(usize, &'static str),
    /// The `n`-th `key = value` line deleted.
    Delete(usize),
    /// The `n`-th table header (and the first key under it) repeated at the end.
    DuplicateTable(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        6 => (any::<usize>(), 0..LITERALS.len()).prop_map(|(n, v)| Mutation::Value(n, LITERALS[v])),
        2 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::DuplicateTable),
    ]
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for m in mutations {
        let keyed: Vec<usize> = (0..lines.len())
            .filter(|&i| lines[i].contains(" = "))
            .collect();
        let headers: Vec<usize> = (0..lines.len())
            .filter(|&i| lines[i].starts_with('['))
            .collect();
        match *m {
            Mutation::Value(n, literal) if !keyed.is_empty() => {
                let i = keyed[n % keyed.len()];
                let key = lines[i].split(" = ").next().unwrap().to_string();
                lines[i] = format!("{key} = {literal}");
            }
            Mutation::Delete(n) if !keyed.is_empty() => {
                lines.remove(keyed[n % keyed.len()]);
            }
            Mutation::DuplicateTable(n) if !headers.is_empty() => {
                let i = headers[n % headers.len()];
                let mut copy = vec![lines[i].clone()];
                if let Some(next) = lines.get(i + 1).filter(|l| l.contains(" = ")) {
                    copy.push(next.clone());
                }
                lines.extend(copy);
            }
            _ => {}
        }
    }
    lines.join("\n") + "\n"
}

/// The message names a key or table of `text` (dotted; `key =` or `key (` for a top-level
/// key or table) or the file `origin`, and is `Display` text, not `Debug`.
fn names_a_key(message: &str, text: &str, origin: &str) -> bool {
    let debug_like = message.contains(" { ") || message.contains("Some(");
    let named = message.contains(origin)
        || dotted_keys(text).iter().any(|k| {
            if k.contains('.') {
                message.contains(k.as_str())
            } else {
                message.contains(&format!("{k} =")) || message.contains(&format!("{k} ("))
            }
        });
    named && !debug_like
}

/// A mutated scenario through the library: no panic, finite figures, or a rejection naming
/// a key.
fn check_library(text: &str) -> Result<bool, TestCaseError> {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let scenario =
            Scenario::from_toml_str(text, "fuzz.toml", true).map_err(|e| e.to_string())?;
        let options = RunOptions::new(scenario).map_err(|e| e.to_string())?;
        let mut run = ClosedLoop::new(options).map_err(|e| e.to_string())?;
        Ok::<_, String>(run.run(&mut ()))
    }));
    let Ok(result) = outcome else {
        return Err(TestCaseError::fail(format!("panicked on:\n{text}")));
    };
    match result {
        Ok(summary) => {
            prop_assert!(
                summary.non_finite_figures().is_empty(),
                "accepted with non-finite figures {:?}:\n{text}",
                summary.non_finite_figures()
            );
            Ok(true)
        }
        Err(message) => {
            prop_assert!(
                names_a_key(&message, text, "fuzz.toml"),
                "the rejection names no key of the file: {message}\n{text}"
            );
            Ok(false)
        }
    }
}

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    }
}

#[test]
fn the_base_scenario_runs() {
    let text = base_scenario();
    let keys = dotted_keys(&text);
    assert!(keys.len() > 50, "{keys:?}");
    assert!(keys.contains(&"plant.friction.lugre.sigma2_s_per_m".to_string()));
    assert!(keys.contains(&"road.changes[1].at_distance_m".to_string()));
    assert!(keys.contains(&"faults[2].scale".to_string()));
    assert!(
        check_library(&text).unwrap(),
        "the base scenario is refused"
    );
}

#[test]
fn mutated_scenarios_never_panic_and_say_what_is_wrong() {
    let base = base_scenario();
    let mut runner = TestRunner::new(config(LIBRARY_CASES, LIBRARY_SEED));
    let (accepted, refused) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    runner
        .run(&proptest::collection::vec(mutation(), 1..=3), |m| {
            let ran = check_library(&mutate(&base, &m))?;
            let count = if ran { &accepted } else { &refused };
            count.set(count.get() + 1);
            Ok(())
        })
        .unwrap();
    eprintln!("{} accepted, {} refused", accepted.get(), refused.get());
    // both paths are exercised
    assert!(accepted.get() >= 200 && refused.get() >= 1000);
}

#[test]
fn mutated_scenarios_through_the_binary() {
    let base = base_scenario();
    let dir = common::Scratch::new("fuzz");
    let file = dir.join("fuzz.toml");
    let path = file.to_str().unwrap().to_string();
    let documented_nulls = [
        "slip_rmse",
        "slip_within_002",
        "recovery_s",
        "alpha_settle_s",
    ];
    let mut runner = TestRunner::new(config(BINARY_CASES, BINARY_SEED));
    runner
        .run(&proptest::collection::vec(mutation(), 1..=3), |m| {
            let text = mutate(&base, &m);
            std::fs::write(&file, &text).unwrap();
            let out = common::absrig(&["run", "--scenario", &path, "--json"]);
            let err = String::from_utf8_lossy(&out.stderr);
            prop_assert!(!err.contains("panicked"), "panicked: {err}\n{text}");
            match out.status.code() {
                Some(0) => {
                    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
                    for (key, value) in json.as_object().unwrap() {
                        prop_assert!(
                            !value.is_null() || documented_nulls.contains(&key.as_str()),
                            "{key} is null with exit 0:\n{text}"
                        );
                    }
                }
                Some(1) => prop_assert!(
                    names_a_key(&err, &text, &path),
                    "the rejection names no key of the file: {err}\n{text}"
                ),
                other => prop_assert!(false, "exit {other:?}: {err}\n{text}"),
            }
            Ok(())
        })
        .unwrap();
}
