//! Logs of closed-loop runs, read back through the mcap crate's reader: every message valid
//! against its channel's JSON schema, per-channel counts equal to the ticks, every field equal
//! to the run's own record (reals bit for bit), for every built-in scenario with `gs` and for
//! an `oracle` run fed NaN, +inf, -inf, a NaN with a payload, -0.0 and subnormal friction.

mod common;

use abs_rt::controller::{ControllerKind, ControllerParams, Inputs};
use common::{
    Logged, assert_events_match, assert_log_matches_records, count_with_message_stream, run_info,
    run_logged, scratch, validate_every_message,
};
use rig_log::metadata::{self, keys, names};
use rig_log::{SinkOptions, read_log};
use rig_loop::fields::Group;
use rig_loop::{Direct, Link, RunOptions};
use rig_sim::{BUILTIN_SCENARIOS, PlantParams, Scenario};

const PERIOD_NS: u64 = 1_000_000;

/// Checks one logged run's file every way; returns the log.
fn check_log(name: &str, logged: &Logged, path: &std::path::Path) -> rig_log::Log {
    let report = &logged.report;
    let ticks = logged.recorder.records.len() as u64;
    assert_eq!(ticks, logged.summary.steps, "{name}");
    assert!(report.complete(), "{name}: {report}");
    assert_eq!(report.pushed.records, ticks);
    assert_eq!(report.pushed.events, logged.recorder.events.len() as u64);

    let bytes = std::fs::read(path).unwrap();
    assert_eq!(bytes.len() as u64, report.bytes, "{name}");
    // the mcap crate's streaming reader, apart from rig_log's reader
    let (counts, error) = count_with_message_stream(&bytes);
    assert_eq!(error, None, "{name}");
    let log = read_log(path).unwrap();
    assert!(log.finalized(), "{name}: {:?}", log.truncated);
    let summary = log.summary.as_ref().unwrap();
    for group in Group::ALL {
        let topic = common::topic(group);
        assert_eq!(counts[&topic] as u64, ticks, "{name} {topic}");
        assert_eq!(summary.message_counts[&topic], ticks, "{name} {topic}");
        assert_eq!(report.messages(&topic), Some(ticks), "{name} {topic}");
        let channel = log.channel(&topic).unwrap();
        assert_eq!(
            channel.time_range_ns(),
            Some((PERIOD_NS, ticks * PERIOD_NS)),
            "{name} {topic}"
        );
    }
    let events = logged.recorder.events.len();
    assert_eq!(counts.get("/events").copied().unwrap_or(0), events);
    assert_eq!(summary.time_range_ns, (PERIOD_NS, ticks * PERIOD_NS));

    let checked = validate_every_message(&log);
    assert_eq!(checked as u64, 7 * ticks + events as u64);
    let reals = assert_log_matches_records(&log, &logged.recorder.records, PERIOD_NS);
    assert!(reals > 0);
    assert_events_match(&log, &logged.recorder.events, PERIOD_NS);
    log
}

#[test]
fn every_builtin_scenario_logs_every_tick_exactly() {
    for name in BUILTIN_SCENARIOS {
        let path = scratch(&format!("gs-{name}.mcap"));
        let options =
            RunOptions::from_scenario(Scenario::builtin(name).unwrap(), Some("gs")).unwrap();
        let logged = run_logged(options, Direct, SinkOptions::new(&path, run_info(name)));
        let log = check_log(name, &logged, &path);

        // the first and last events are the brake request and the stop
        let events = &log.channel("/events").unwrap().messages;
        assert!(
            events[0].value["message"]
                .as_str()
                .unwrap()
                .starts_with("brake request")
        );
        assert!(
            events.last().unwrap().value["message"]
                .as_str()
                .unwrap()
                .starts_with("stop")
        );
        if name.contains("-to-") {
            assert!(
                events.iter().any(|m| m.value["message"]
                    .as_str()
                    .unwrap()
                    .starts_with("road change")),
                "{name}"
            );
        }
    }
}

/// Feeds `oracle` non-finite and tiny friction values: NaN, +inf, -inf, a NaN with a payload,
/// -0.0, the smallest subnormal and a larger subnormal, in turn on ticks 300..420.
#[derive(Debug, Clone, Copy, Default)]
struct MuFaults;

const FAULT_VALUES: [u64; 7] = [
    0x7ff8_0000_0000_0000, // NaN
    0x7ff0_0000_0000_0000, // +inf
    0xfff0_0000_0000_0000, // -inf
    0x7ff8_dead_beef_0001, // NaN with a payload
    0x8000_0000_0000_0000, // -0.0
    0x0000_0000_0000_0001, // 5e-324
    0x000f_ffff_ffff_ffff, // largest subnormal
];

impl Link for MuFaults {
    fn to_controller(&mut self, tick: u64, inputs: Option<Inputs>) -> Option<Inputs> {
        let mut inputs = inputs?;
        if (300..420).contains(&tick) {
            inputs.true_mu = f64::from_bits(FAULT_VALUES[(tick % 7) as usize]);
        }
        Some(inputs)
    }
}

#[test]
fn non_finite_and_subnormal_inputs_round_trip_bit_for_bit() {
    let path = scratch("oracle-faults.mcap");
    let scenario = Scenario::builtin("wet-to-frozen").unwrap();
    let options = RunOptions::from_scenario(scenario, Some("oracle")).unwrap();
    let logged = run_logged(
        options,
        MuFaults,
        SinkOptions::new(&path, run_info("wet-to-frozen")),
    );
    // the faults did reach the controller (which schedules on its estimate where the value
    // is not finite)
    let delivered: Vec<u64> = logged
        .recorder
        .records
        .iter()
        .filter_map(|r| r.delivered.map(|i| i.true_mu.to_bits()))
        .collect();
    for bits in FAULT_VALUES {
        assert!(delivered.contains(&bits), "{bits:#x} not delivered");
    }
    let log = check_log("oracle-faults", &logged, &path);

    // the non-finite form, as documented: absent from the message, bits in `nonfinite`
    let input = &log.channel("/abs/input").unwrap().messages;
    let at = |tick: u64| &input[(tick - 1) as usize].value;
    let nan = at(301); // 301 % 7 == 0
    assert!(nan.get("in_true_mu").is_none());
    assert_eq!(nan["nonfinite"]["in_true_mu"], "0x7ff8000000000000");
    let payload = at(304);
    assert_eq!(payload["nonfinite"]["in_true_mu"], "0x7ff8deadbeef0001");
    let tiny = at(306);
    assert_eq!(tiny["in_true_mu"].as_f64().unwrap().to_bits(), 1);
    assert!(tiny.get("nonfinite").is_none());
    assert_eq!(at(305)["in_true_mu"].as_f64().unwrap().to_bits(), 1 << 63);
}

#[test]
fn metadata_rebuilds_the_run() {
    let path = scratch("metadata-wet.mcap");
    let scenario = Scenario::builtin("wet").unwrap();
    let text = "name = \"wet\"\n[road]\ninitial_alpha = 0.5\n".to_string();
    let options = RunOptions::from_scenario(scenario.clone(), Some("pi")).unwrap();
    let controller = options.controller;
    let mut info = run_info("wet.toml");
    info.scenario_text = Some(text.clone());
    let logged = run_logged(options, Direct, SinkOptions::new(&path, info));
    assert!(logged.report.complete());
    let log = read_log(&path).unwrap();

    let run = |key| log.metadata_value(names::RUN, key).unwrap();
    assert_eq!(run(keys::PROGRAM_VERSION), "0.0.0-test");
    assert_eq!(run(keys::GIT_DESCRIBE), "test");
    assert_eq!(run(keys::SCENARIO_NAME), "wet");
    assert_eq!(run(keys::SCENARIO_ORIGIN), "wet.toml");
    assert_eq!(run(keys::CONTROLLER), "pi");
    assert_eq!(run(keys::PERIOD_NS), "1000000");
    assert_eq!(run(keys::PACING), "AsFastAsPossible");

    // the scenario, as written and resolved
    assert_eq!(
        log.metadata_value(names::SCENARIO, keys::AS_WRITTEN),
        Some(text.as_str())
    );
    let resolved = log
        .metadata_value(names::SCENARIO, keys::RESOLVED_TOML)
        .unwrap();
    assert_eq!(
        Scenario::from_toml_str(resolved, "log", true).unwrap(),
        scenario
    );
    // the parameters deserialize back to the same values
    let plant: PlantParams =
        serde_json::from_str(log.metadata_value(names::PLANT, keys::PARAMS_JSON).unwrap()).unwrap();
    assert_eq!(plant, scenario.plant);
    let params: ControllerParams = serde_json::from_str(
        log.metadata_value(names::CONTROLLER, keys::PARAMS_JSON)
            .unwrap(),
    )
    .unwrap();
    assert_eq!(params, controller);
    assert_eq!(params.kind, ControllerKind::Pi);
    assert_eq!(
        log.metadata_value(names::CONTROLLER, keys::NAME),
        Some("pi")
    );
    let estimator: abs_rt::EstimatorParams = serde_json::from_str(
        log.metadata_value(names::ESTIMATOR, keys::PARAMS_JSON)
            .unwrap(),
    )
    .unwrap();
    assert_eq!(estimator, controller.estimator);
    // the summary written at the end
    let summary: serde_json::Value = serde_json::from_str(
        log.metadata_value(names::SUMMARY, keys::SUMMARY_JSON)
            .unwrap(),
    )
    .unwrap();
    assert_eq!(summary["steps"].as_u64(), Some(logged.summary.steps));
    assert_eq!(
        log.metadata_value(names::SUMMARY, keys::STOP_REASON),
        Some("below-stop-speed")
    );

    // the gain table, attached, and its hash
    let table = log.attachment(metadata::GAIN_TABLE_NAME).unwrap();
    assert_eq!(table.media_type, "application/json");
    let on_disk = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../lmi_offline/gains/gain_table.json"
    ))
    .unwrap();
    assert_eq!(table.data, on_disk);
    assert_eq!(
        run(keys::GAIN_TABLE_FNV1A64),
        format!("{:016x}", metadata::fnv1a64(&on_disk))
    );
}
