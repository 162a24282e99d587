//! Helpers shared by the CLI integration tests.
// Each test binary compiles this module and uses a subset of it.
#![allow(dead_code)]

use std::process::{Command, Output};

/// Run the `absrig` binary with `args`.
pub fn absrig(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_absrig"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Run the `absrig` binary with `args` and require success (stderr shown if not).
#[track_caller]
pub fn absrig_ok(args: &[&str]) -> Output {
    let out = absrig(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The command fails (non-zero exit), does not panic, and its stderr names every needle.
pub fn assert_rejected(args: &[&str], needles: &[&str]) {
    let out = absrig(args);
    assert!(!out.status.success(), "{args:?} was accepted");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for needle in needles {
        assert!(err.contains(needle), "{args:?}: '{needle}' not in: {err}");
    }
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
}

/// A scratch directory under the system temp dir, unique per test process and tag, removed
/// when dropped (also when the test fails).
pub struct Scratch(pub std::path::PathBuf);

impl Scratch {
    /// Create `<tmp>/absrig-<tag>-<pid>`.
    pub fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("absrig-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create the scratch dir");
        Self(dir)
    }

    /// A path inside the directory.
    pub fn join(&self, name: &str) -> std::path::PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Run the `absrig` binary with `args` and its stdout on `/dev/full` (every write fails with
/// "No space left on device"); stderr is captured.
pub fn absrig_stdout_full(args: &[&str]) -> Output {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("open /dev/full");
    Command::new(env!("CARGO_BIN_EXE_absrig"))
        .args(args)
        .stdout(full)
        .output()
        .expect("the binary runs")
}

/// Run the `absrig` binary with `args` and its stdout on a pipe whose reader reads `keep`
/// bytes and then closes it (as `| head -c keep` does); returns the bytes read and the
/// output (stderr captured, stdout empty).
pub fn absrig_stdout_closed_after(args: &[&str], keep: usize) -> (Vec<u8>, Output) {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_absrig"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stdout = child.stdout.take().expect("piped stdout");
    let mut head = vec![0; keep];
    stdout.read_exact(&mut head).expect("read the first bytes");
    drop(stdout);
    let out = child.wait_with_output().expect("the binary ends");
    (head, out)
}
