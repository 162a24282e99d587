//! The MCAP log of `absrig run` (issue "MCAP telemetry"): written by default, replayed bit for
//! bit (every built-in scenario with every controller, and inputs with NaN, infinities and
//! subnormals), an altered value caught with its tick and field, Ctrl-C and write errors
//! handled, `log-info`.

mod common;
use common::{Scratch, absrig};

use absrig::commands::{replay, run};
use rig_loop::{ClosedLoop, Link, RunOptions};

fn run_logged(scenario: &str, controller: &str, mcap: &std::path::Path) -> run::RunReport {
    run::run(&run::RunRequest {
        scenario,
        controller: Some(controller),
        realtime: false,
        csv: None,
        log: run::LogTarget::File(mcap),
    })
    .unwrap()
}

#[test]
fn every_builtin_scenario_and_controller_replays_bit_for_bit() {
    let dir = Scratch::new("mcap-replay");
    for scenario in rig_sim::BUILTIN_SCENARIOS {
        for controller in rig_loop::config::controller_names() {
            let file = dir.join(&format!("{scenario}-{controller}.mcap"));
            let report = run_logged(scenario, controller, &file);
            assert_eq!(report.log.log_path.as_deref(), file.to_str());
            assert_eq!((report.log.log_dropped, report.log.log_lost), (0, 0));
            let r = replay::run(&file).unwrap();
            assert!(
                r.finalized && r.gain_table_matches,
                "{scenario} {controller}"
            );
            assert_eq!(r.ticks, report.summary.steps, "{scenario} {controller}");
            assert_eq!(
                r.mismatches, 0,
                "{scenario} {controller}: {:?}",
                r.first_mismatch
            );
            // every field of the three channels on every tick
            let checked = rig_loop::fields::FIELDS
                .iter()
                .filter(|f| {
                    use rig_loop::fields::Group::{Control, Estimator, Schedule};
                    matches!(f.group, Control | Schedule | Estimator)
                })
                .count() as u64;
            assert_eq!(r.compared, checked * r.ticks);
        }
    }
}

/// `true_mu` is the one real among the controller's inputs: NaN, +inf, -inf, subnormals and
/// -0 go into the log and come back exactly (oracle reads it).
#[test]
fn non_finite_and_subnormal_inputs_replay_bit_for_bit() {
    struct OddTrueMu;
    impl Link for OddTrueMu {
        fn to_controller(
            &mut self,
            tick: u64,
            inputs: Option<abs_rt::controller::Inputs>,
        ) -> Option<abs_rt::controller::Inputs> {
            const ODD: [f64; 6] = [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                5e-324,
                -2.2e-308,
                -0.0,
            ];
            inputs.map(|mut i| {
                if (300..420).contains(&tick) {
                    i.true_mu = ODD[(tick % 6) as usize];
                }
                i
            })
        }
    }
    let dir = Scratch::new("mcap-odd");
    let file = dir.join("odd.mcap");
    let scenario = rig_sim::Scenario::builtin("wet-to-frozen").unwrap();
    let options = RunOptions::from_scenario(scenario, Some("oracle")).unwrap();
    let info = rig_log::RunInfo {
        program_version: absrig::VERSION.into(),
        scenario_origin: Some("wet-to-frozen".into()),
        ..rig_log::RunInfo::default()
    };
    let mut sink = rig_log::McapSink::create(rig_log::SinkOptions::new(&file, info)).unwrap();
    ClosedLoop::new(options)
        .unwrap()
        .with_link(OddTrueMu)
        .run(&mut sink);
    assert!(sink.finish().unwrap().complete());
    let r = replay::run(&file).unwrap();
    assert_eq!(r.mismatches, 0, "{:?}", r.first_mismatch);
    // the log holds the odd values as the controller received them
    let log = rig_log::read_log(&file).unwrap();
    let input = log.channel("/abs/input").unwrap();
    let mu = |tick: usize| rig_log::decode_real(&input.messages[tick - 1].value, "in_true_mu");
    assert!(mu(300).unwrap().is_nan());
    assert_eq!(mu(301).unwrap(), f64::INFINITY);
    assert_eq!(mu(303).unwrap().to_bits(), 5e-324f64.to_bits());
    assert_eq!(mu(305).unwrap().to_bits(), (-0.0f64).to_bits());
}

/// One logged value changed (the duty of tick 1000, by one bit): replay names the tick and
/// the field.
#[test]
fn an_altered_value_is_a_mismatch_naming_tick_and_field() {
    let dir = Scratch::new("mcap-altered");
    let file = dir.join("wet.mcap");
    run_logged("wet", "gs", &file);
    let altered = dir.join("altered.mcap");
    rewrite_with(&file, &altered, |topic, value| {
        if topic == "/abs/control" && value["tick"] == 1000 {
            let duty = value["duty"].as_f64().unwrap();
            value["duty"] = serde_json::json!(f64::from_bits(duty.to_bits() + 1));
        }
    });
    let r = replay::run(&altered).unwrap();
    let m = r.first_mismatch.as_ref().expect("a mismatch");
    assert_eq!(
        (m.tick, m.channel.as_str(), m.field),
        (1000, "/abs/control", "duty")
    );
    assert_eq!(r.mismatches, 1);
    let out = absrig(&["replay", altered.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("tick 1000") && err.contains("/abs/control.duty"),
        "{err}"
    );
    assert!(absrig(&["replay", file.to_str().unwrap()]).status.success());
}

/// Copy an MCAP file message by message (same schemas, channels, metadata, attachments),
/// letting `edit` change the JSON of any message.
fn rewrite_with(
    from: &std::path::Path,
    to: &std::path::Path,
    mut edit: impl FnMut(&str, &mut serde_json::Value),
) {
    let bytes = std::fs::read(from).unwrap();
    let mut out =
        mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(to).unwrap())).unwrap();
    let mut ids = std::collections::HashMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let channel = &message.channel;
        let id = *ids.entry(channel.id).or_insert_with(|| {
            let schema = channel.schema.as_ref().unwrap();
            let schema_id = out
                .add_schema(&schema.name, &schema.encoding, &schema.data)
                .unwrap();
            out.add_channel(
                schema_id,
                &channel.topic,
                &channel.message_encoding,
                &channel.metadata,
            )
            .unwrap()
        });
        let mut value: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        edit(&channel.topic, &mut value);
        out.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: id,
                sequence: message.sequence,
                log_time: message.log_time,
                publish_time: message.publish_time,
            },
            &serde_json::to_vec(&value).unwrap(),
        )
        .unwrap();
    }
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    for index in &summary.metadata_indexes {
        let metadata = mcap::read::metadata(&bytes, index).unwrap();
        out.write_metadata(&metadata).unwrap();
    }
    out.finish().unwrap();
}

/// Ctrl-C (SIGINT) during a paced run: the run ends at the interrupt with its summary, the log
/// is finalized and holds every tick up to it, the status is 130.
#[test]
fn an_interrupted_run_leaves_a_finalized_log() {
    let dir = Scratch::new("mcap-sigint");
    let file = dir.join("frozen.mcap");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_absrig"))
        .args([
            "run",
            "--scenario",
            "frozen",
            "--realtime",
            "--json",
            "--mcap",
        ])
        .arg(&file)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["stop_reason"], "interrupted");
    let steps = v["steps"].as_u64().unwrap();
    assert!(steps > 100 && steps < 4000, "{steps}");
    let log = rig_log::read_log(&file).unwrap();
    assert!(log.finalized(), "{:?}", log.truncated);
    for channel in log.channels.iter().filter(|c| c.topic != "/events") {
        let ticks: Vec<u64> = channel
            .messages
            .iter()
            .map(|m| m.value["tick"].as_u64().unwrap())
            .collect();
        assert_eq!(ticks, (1..=steps).collect::<Vec<_>>(), "{}", channel.topic);
    }
}

/// A log that cannot be written to the end (a full disk) never stops the run: the summary is
/// printed with what was lost, the error is said once, the status is 3.
#[test]
fn a_failing_log_gives_status_3_and_the_summary() {
    let out = absrig(&["run", "--scenario", "wet", "--json", "--mcap", "/dev/full"]);
    assert_eq!(out.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["stop_reason"], "below-stop-speed");
    assert!(v["log_lost"].as_u64().unwrap() > 0, "{v}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("log is incomplete") && !err.contains("panicked"),
        "{err}"
    );
}

/// An unwritable log path is an error before the run; `--no-log` writes none.
#[test]
fn the_log_path_is_checked_before_the_run_and_can_be_turned_off() {
    let out = absrig(&[
        "run",
        "--scenario",
        "wet",
        "--mcap",
        "/proc/absrig-test.mcap",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--mcap /proc/absrig-test.mcap"), "{err}");
    let dir = Scratch::new("mcap-off");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_absrig"))
        .args(["run", "--scenario", "dry", "--json", "--no-log"])
        .current_dir(&dir.0)
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["log_path"].is_null());
    assert!(!dir.join("out").exists());
    // by default the log goes to out/run-<scenario>-<controller>.mcap
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_absrig"))
        .args(["run", "--scenario", "dry", "--controller", "pi", "--json"])
        .current_dir(&dir.0)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["log_path"], "out/run-dry-pi.mcap");
    assert!(dir.join("out/run-dry-pi.mcap").exists());
}

#[test]
fn log_info_lists_channels_counts_and_metadata() {
    let dir = Scratch::new("mcap-info");
    let file = dir.join("dry.mcap");
    let report = run_logged("dry", "gs", &file);
    let out = absrig(&["log-info", file.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["finalized"], true);
    let channels = v["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 8);
    for c in channels.iter().filter(|c| c["topic"] != "/events") {
        assert_eq!(c["messages"].as_u64(), Some(report.summary.steps), "{c}");
    }
    assert_eq!(v["metadata"]["absrig.run"]["controller"], "gs");
    assert_eq!(v["attachments"][0]["name"], "gain_table.json");
}
