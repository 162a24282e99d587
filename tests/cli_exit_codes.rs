//! The README's table of exit statuses: each row's example gives its status.

use std::process::{Command, Stdio};
use std::time::Duration;

fn readme_rows() -> Vec<(i32, String)> {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let table = readme
        .split("| status | when | example |")
        .nth(1)
        .expect("the README's exit status table");
    table
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let example = cells[3]
                .split('`')
                .nth(1)
                .expect("an example in backquotes");
            (cells[1].parse().unwrap(), example.to_string())
        })
        .collect()
}

#[test]
fn every_documented_status_is_what_its_example_gives() {
    let rows = readme_rows();
    let statuses: Vec<i32> = rows.iter().map(|(s, _)| *s).collect();
    assert_eq!(statuses, [0, 1, 2, 3, 130]);
    let dir = std::env::temp_dir().join(format!("absrig-exit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (status, example) in rows {
        let mut words = example.split_whitespace();
        assert_eq!(words.next(), Some("absrig"));
        let child = Command::new(env!("CARGO_BIN_EXE_absrig"))
            .args(words)
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        if status == 130 {
            std::thread::sleep(Duration::from_millis(700));
            let killed = Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status()
                .unwrap();
            assert!(killed.success());
        }
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(status), "{example}: {err}");
        assert!(!err.contains("panicked"), "{example}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
