//! The input/output record that the microcontroller replay (`targets/cortex-m7-replay`,
//! `scripts/target_replay.sh`) embeds: `gs` on `wet-to-frozen`, every tick of the closed loop,
//! the controller's inputs and the host's outputs, so that the target can step its own
//! `Controller` over the same inputs and check that it computes the same duty, bit for bit.
//!
//! This test checks that the committed file is exactly what the host computes now. After an
//! intended change of the controller, regenerate it with `ABSRIG_BLESS_TARGET_REPLAY=1 cargo
//! test --test target_replay` (`scripts/bless_replay.sh` does it too).
//!
//! Format (little-endian): a 16-byte header `b"ABSRPL02"`, `u32` tick count, `u32` record
//! size (52), then one record per tick: `u32 tick, i32 upper_counts, i32 lower_counts,
//! f64 true_mu, f64 duty, f64 mu_hat, f64 alpha_hat, u64 digest`, where `digest` is
//! `Outputs::bits_digest` of all output fields (gain, theta, integral, phase, flags, ...).
//! `brake_request` is true throughout.

use rig_loop::{ClosedLoop, Recorder, RunOptions};
use rig_sim::Scenario;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"ABSRPL02";
const RECORD_BYTES: usize = 52;
const SCENARIO: &str = "wet-to-frozen";

fn data_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("targets/cortex-m7-replay/data/wet-to-frozen-gs.bin")
}

fn encode() -> Vec<u8> {
    let mut run = Recorder::default();
    ClosedLoop::new(RunOptions::new(Scenario::builtin(SCENARIO).unwrap()).unwrap())
        .unwrap()
        .run(&mut run);
    let n = u32::try_from(run.records.len()).unwrap();
    let mut bytes = Vec::with_capacity(16 + run.records.len() * RECORD_BYTES);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&n.to_le_bytes());
    bytes.extend_from_slice(&u32::try_from(RECORD_BYTES).unwrap().to_le_bytes());
    for r in &run.records {
        // the inputs as the controller received them
        let m = r.delivered.expect("every sample reaches the controller");
        let tick = u32::try_from(m.tick).expect("tick fits u32");
        let upper = i32::try_from(m.upper_counts).expect("upper_counts fits i32");
        let lower = i32::try_from(m.lower_counts).expect("lower_counts fits i32");
        bytes.extend_from_slice(&tick.to_le_bytes());
        bytes.extend_from_slice(&upper.to_le_bytes());
        bytes.extend_from_slice(&lower.to_le_bytes());
        let out = &r.outputs;
        for v in [m.true_mu, out.duty, out.mu_hat, out.alpha_hat] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend_from_slice(&out.bits_digest().to_le_bytes());
    }
    bytes
}

/// The duty of every record.
fn duties(bytes: &[u8]) -> Vec<f64> {
    bytes[16..]
        .chunks_exact(RECORD_BYTES)
        .map(|r| f64::from_le_bytes(r[20..28].try_into().unwrap()))
        .collect()
}

#[test]
fn the_target_replay_record_matches_the_host() {
    let actual = encode();
    let file = data_file();
    if std::env::var("ABSRIG_BLESS_TARGET_REPLAY").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        std::fs::write(&file, &actual).unwrap();
        return;
    }
    let golden = std::fs::read(&file).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run ABSRIG_BLESS_TARGET_REPLAY=1 cargo test --test target_replay",
            file.display()
        )
    });
    if golden != actual {
        let (g, a) = (duties(&golden), duties(&actual));
        let first = g
            .iter()
            .zip(&a)
            .position(|(x, y)| x.to_bits() != y.to_bits());
        let max = g
            .iter()
            .zip(&a)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        panic!(
            "{} is stale ({} bytes, host {}; {} ticks, host {}; first duty difference at \
             record {first:?}, largest {max:e}): if the change is intended, run \
             ABSRIG_BLESS_TARGET_REPLAY=1 cargo test --test target_replay",
            file.display(),
            golden.len(),
            actual.len(),
            g.len(),
            a.len()
        );
    }
}
