//! Helpers shared by the CLI tests (each `tests/*.rs` includes this with `mod common;`): the
//! binary, the repository's files, output folders, and reading what a run wrote. Not every
//! test uses every helper, hence `dead_code` is allowed.

#![allow(dead_code)]

pub mod folder;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (scenarios, fixtures).
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `scenarios/{name}` of the repository.
pub fn scenario(name: &str) -> PathBuf {
    repo().join("scenarios").join(name)
}

/// The `sbfc` binary, to be given arguments.
pub fn sbfc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sbfc"))
}

/// `sbfc {subcommand} scenarios/cdc2024.toml --out {out} --quiet`, to be given more arguments.
pub fn on_cdc2024(subcommand: &str, out: &Path) -> Command {
    let mut cmd = sbfc();
    cmd.arg(subcommand)
        .arg(scenario("cdc2024.toml"))
        .arg("--out")
        .arg(out)
        .arg("--quiet");
    cmd
}

/// A fresh output folder `sbfc-{test}-{pid}-{name}` in the temp dir, not yet created; it stays
/// after the test, for a look at what a failing run wrote.
pub fn out_dir(test: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sbfc-{test}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A scratch folder `sbfc-{name}-…`, removed when dropped.
pub fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("sbfc-{name}-"))
        .tempdir()
        .unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The command succeeded; otherwise its error output is the message.
pub fn assert_success(o: &Output) {
    assert!(o.status.success(), "{}", stderr(o));
}

pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The time (first column) of the last row of a CSV file.
pub fn last_time(csv: &Path) -> f64 {
    let text = std::fs::read_to_string(csv).unwrap();
    let last = text.lines().last().unwrap();
    last.split(',').next().unwrap().parse().unwrap()
}

/// Starts `cmd` and sends it SIGINT (Ctrl-C) after `ms` milliseconds; it must exit with 130.
pub fn interrupt_after(cmd: &mut Command, ms: u64) {
    let mut child = cmd.spawn().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(ms));
    assert!(
        Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    assert_eq!(child.wait().unwrap().code(), Some(130));
}

/// Each of `files` exists in the folder `dir`.
pub fn assert_files(dir: &Path, files: &[&str]) {
    for f in files {
        assert!(dir.join(f).is_file(), "{f} missing in {dir:?}");
    }
}

/// Each of `files` is byte for byte the same in the folders `a` and `b`.
pub fn assert_same_files(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        let read = |d: &Path| std::fs::read(d.join(f)).unwrap();
        assert!(read(a) == read(b), "{f} differs between {a:?} and {b:?}");
    }
}
