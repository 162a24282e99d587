//! Writing the output: a full disk is an error naming stdout (exit 1), a closed pipe ends
//! the program quietly (exit 0, as documented in the README), and neither panics.

mod common;
use common::{Scratch, absrig_stdout_closed_after, absrig_stdout_full};
use std::process::{Command, Output, Stdio};

/// Exit status 1, one `error: stdout: ...` line naming the reason, no panic.
#[track_caller]
fn assert_stdout_full_error(args: &[&str], out: &Output) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(
        err.contains("error: stdout: No space left on device"),
        "{args:?}: {err}"
    );
}

/// Exit status 0 and nothing on stderr.
#[track_caller]
fn assert_quiet_success(args: &[&str], out: &Output) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    assert!(err.is_empty(), "{args:?}: {err}");
}

#[test]
fn a_full_stdout_is_an_error_naming_stdout() {
    for args in [
        &["curves", "--alpha", "0.5", "--speed-kmh", "50"][..],
        &["curves", "--alpha", "0.5", "--speed-kmh", "50", "--json"],
        &["run", "--json"],
        &["run"],
        &["open-loop", "--duty", "0.5"],
        &["estimate", "--duty", "0.48", "--json"],
        &["--help"],
        &["run", "--help"],
        &["--version"],
    ] {
        assert_stdout_full_error(args, &absrig_stdout_full(args));
    }
}

#[test]
fn the_main_job_stops_at_a_full_stdout_before_running() {
    let dir = Scratch::new("full-default");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_absrig"))
        .current_dir(&dir.0)
        .stdout(full)
        .output()
        .unwrap();
    assert_stdout_full_error(&[], &out);
    assert!(!dir.join("out/run-wet-gs.csv").exists(), "it did not run");
}

#[test]
fn a_pipe_closed_early_ends_the_program_quietly() {
    // 2 MB of output against a 64 KB pipe: the reader closes it while the program writes
    for args in [
        &[
            "curves",
            "--alpha",
            "0.5",
            "--speed-kmh",
            "50",
            "--points",
            "100000",
            "--json",
        ][..],
        &[
            "curves",
            "--alpha",
            "0.5",
            "--speed-kmh",
            "50",
            "--points",
            "100000",
        ],
    ] {
        let (head, out) = absrig_stdout_closed_after(args, 1);
        assert_eq!(head.len(), 1);
        assert_quiet_success(args, &out);
    }
}

#[test]
fn a_pipe_closed_before_the_output_ends_the_program_quietly() {
    for args in [
        &["run", "--json"][..],
        &["run"],
        &["open-loop", "--duty", "0.5"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_absrig"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader is gone before the first write
        let out = child.wait_with_output().unwrap();
        assert_quiet_success(args, &out);
    }
}

#[test]
fn a_full_stderr_does_not_panic() {
    // a warning (a road change after the stop) and an error, with stderr on /dev/full
    let dir = Scratch::new("full-stderr");
    let file = dir.join("late.toml");
    std::fs::write(
        &file,
        "[road]\ninitial_alpha = 0.5\n[[road.changes]]\nat_distance_m = 500.0\nalpha = 1.0\n",
    )
    .unwrap();
    for (args, code) in [
        (
            &["run", "--scenario", file.to_str().unwrap(), "--json"][..],
            0,
        ),
        (&["run", "--scenario", "gravel"], 1),
        (&["run", "--controller"], 2),
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_absrig"))
            .args(args)
            .stderr(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(code), "{args:?}");
    }
}
