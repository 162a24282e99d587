//! The build script's OpenBLAS detection (`build/detect.rs`, included here as it is by
//! `build.rs`), against temporary library directories with and without the library.

#[path = "../build/detect.rs"]
mod detect;

use std::path::PathBuf;

/// A fresh temporary directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lmi-detect-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn finds_openblas_only_where_it_is() {
    let without = temp_dir("without");
    std::fs::write(without.join("libblas.so"), b"").unwrap();
    std::fs::write(without.join("libopenblas.so.0"), b"").unwrap(); // the runtime package only
    let shared = temp_dir("shared");
    std::fs::write(shared.join("libopenblas.so"), b"").unwrap();
    let static_only = temp_dir("static");
    std::fs::write(static_only.join("libopenblas.a"), b"").unwrap();

    assert_eq!(
        detect::find_library("openblas", std::slice::from_ref(&without)),
        None
    );
    assert_eq!(detect::find_library("openblas", &[]), None);
    assert_eq!(
        detect::find_library("openblas", &[without.clone(), shared.clone()]),
        Some(shared.join("libopenblas.so"))
    );
    assert_eq!(
        detect::find_library("openblas", std::slice::from_ref(&static_only)),
        Some(static_only.join("libopenblas.a"))
    );
    // the directory of the file, not a file named like a directory
    std::fs::create_dir_all(without.join("libopenblas.a")).unwrap();
    assert_eq!(
        detect::find_library("openblas", std::slice::from_ref(&without)),
        None
    );

    // LIBRARY_PATH is searched first; missing directories are dropped, each is listed once
    let library_path = std::env::join_paths([&without, &shared, &without.join("nope")]).unwrap();
    let dirs = detect::search_dirs(
        Some(&library_path),
        &[],
        std::slice::from_ref(&shared),
        "none",
    );
    assert_eq!(
        dirs[..2],
        [
            without.canonicalize().unwrap(),
            shared.canonicalize().unwrap()
        ]
    );
    assert_eq!(
        dirs.iter()
            .filter(|d| **d == shared.canonicalize().unwrap())
            .count(),
        1
    );
    assert!(detect::find_library("openblas", &dirs).is_some());
    let dirs = detect::search_dirs(Some(without.as_os_str()), &[], &[], "none");
    assert!(dirs.contains(&without.canonicalize().unwrap()));

    for dir in [without, shared, static_only] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn the_message_names_the_library_and_the_install_command() {
    let searched = [
        PathBuf::from("/usr/lib/x86_64-linux-gnu"),
        PathBuf::from("/usr/lib"),
    ];
    let message = detect::missing_library_message("openblas", "libopenblas-dev", &searched);
    for needle in [
        "libopenblas.so",
        "libopenblas.a",
        "OpenBLAS",
        "sudo apt-get install libopenblas-dev",
        "/usr/lib/x86_64-linux-gnu, /usr/lib",
        "the application builds without it",
    ] {
        assert!(message.contains(needle), "'{needle}' not in:\n{message}");
    }
    // the install command on a line of its own, to copy
    assert!(
        message
            .lines()
            .any(|l| l.trim() == "sudo apt-get install libopenblas-dev")
    );
}

#[test]
fn compiler_and_rustflags_directories() {
    let output = "install: /usr/lib/gcc/x86_64-linux-gnu/12/\nprograms: =/usr/bin/\n\
                  libraries: =/usr/lib/gcc/x86_64-linux-gnu/12/:/lib/x86_64-linux-gnu/:/usr/lib/\n";
    assert_eq!(
        detect::parse_search_dirs(output),
        [
            PathBuf::from("/usr/lib/gcc/x86_64-linux-gnu/12/"),
            PathBuf::from("/lib/x86_64-linux-gnu/"),
            PathBuf::from("/usr/lib/"),
        ]
    );
    assert!(detect::parse_search_dirs("no such line").is_empty());
    let flags = [
        "-C",
        "opt-level=2",
        "-Lnative=/opt/a",
        "-L",
        "/opt/b",
        "-L/opt/c",
    ]
    .join("\x1f");
    assert_eq!(
        detect::rustflags_dirs(&flags),
        [
            PathBuf::from("/opt/a"),
            PathBuf::from("/opt/b"),
            PathBuf::from("/opt/c")
        ]
    );
    assert!(detect::rustflags_dirs("").is_empty());
    assert!(detect::is_in(
        &PathBuf::from("/opt/a/libopenblas.so"),
        &[PathBuf::from("/opt/a")]
    ));
    assert!(!detect::is_in(
        &PathBuf::from("/opt/b/libopenblas.so"),
        &[PathBuf::from("/opt/a")]
    ));
}
