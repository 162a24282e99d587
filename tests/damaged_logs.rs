//! Damaged and cut-short logs: `absrig log-info` tells them apart, `absrig replay` replays
//! what a cut-short log holds (status 0, "not finalized") and fails on a damaged one, naming
//! the damage; a file that holds no MCAP record is an error naming it.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{Scratch, absrig};

fn run_log(dir: &Path) -> PathBuf {
    let file = dir.join("wet.mcap");
    let out = absrig(&[
        "run",
        "--scenario",
        "wet",
        "--mcap",
        file.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    file
}

fn variant(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path.to_str().unwrap().to_string()
}

fn info(file: &str) -> serde_json::Value {
    let out = absrig(&["log-info", file, "--json"]);
    assert!(
        out.status.success(),
        "{file}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn replay(file: &str) -> Output {
    absrig(&["replay", file])
}

#[test]
fn cut_short_logs_replay_what_they_hold_and_damaged_ones_fail_naming_the_damage() {
    let dir = Scratch::new("damaged-logs");
    let bytes = std::fs::read(run_log(&dir.0)).unwrap();
    let n = bytes.len();
    for percent in [25, 50, 75, 99] {
        let file = variant(
            &dir.0,
            &format!("cut{percent}.mcap"),
            &bytes[..n * percent / 100],
        );
        let i = info(&file);
        // cut in the data section (truncated) or, at 99%, in the summary after it
        assert!(
            i["damaged"].is_null() && i["finalized"] == false,
            "{percent}%: {i}"
        );
        assert_eq!(i["truncated"].is_string(), percent < 99, "{percent}%");
        let out = replay(&file);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{percent}%: {text}");
        assert!(
            text.contains("not finalized (cut short"),
            "{percent}%: {text}"
        );
        assert!(
            text.contains("every output bit for bit equal"),
            "{percent}%: {text}"
        );
    }
    // 4 kB of the middle overwritten: a chunk's CRC or its compression fails there
    let mut chunk = bytes.clone();
    for b in &mut chunk[n / 2..n / 2 + 4096] {
        *b ^= 0x5a;
    }
    let file = variant(&dir.0, "chunk.mcap", &chunk);
    assert!(info(&file)["damaged"].is_string(), "{}", info(&file));
    let out = replay(&file);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the log is damaged:") && err.contains("after"),
        "{err}"
    );
    // the footer record (before the closing magic) overwritten: every tick is there, the
    // summary cannot be read
    let mut footer = bytes.clone();
    for b in &mut footer[n - 28..n - 8] {
        *b ^= 0xff;
    }
    let file = variant(&dir.0, "footer.mcap", &footer);
    let i = info(&file);
    assert!(i["damaged"].as_str().unwrap().contains("footer"), "{i}");
    let out = replay(&file);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("ticks before it replayed bit for bit"));
}

#[test]
fn a_file_without_mcap_records_is_an_error_naming_it() {
    let dir = Scratch::new("not-logs");
    let empty = variant(&dir.0, "empty.mcap", b"");
    let text = variant(&dir.0, "text.mcap", b"hello, this is not a log at all\n");
    let folder = dir.0.to_str().unwrap().to_string();
    for (file, says) in [
        (&empty, "holds no MCAP record"),
        (&text, "not an MCAP log"),
        (&folder, "Is a directory"),
    ] {
        for command in ["log-info", "replay"] {
            let out = absrig(&[command, file]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{command} {file}: {err}");
            assert!(
                err.contains(file.as_str()) && err.contains(says),
                "{command}: {err}"
            );
            // each cause said once
            let first = err.find(says).unwrap();
            assert!(
                !err[first + says.len()..].contains(says),
                "{command}: {err}"
            );
        }
    }
}
