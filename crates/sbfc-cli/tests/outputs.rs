//! Output folders are written whole or not at all on every exit path (docs/simulation.md,
//! "Outputs"; issue 10, items 1–3): one regression test per reported bug.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::Duration;

use common::folder::{check_folder, names, partial_files, signal, wait_for_lock};
use common::{on_cdc2024, read_json, stderr};

fn out_dir(name: &str) -> PathBuf {
    common::out_dir("outputs", name)
}

/// `sbfc run cdc2024.toml --out out` for `duration` s of simulated time, started.
fn spawn_run(out: &Path, duration: &str, extra: &[&str]) -> Child {
    on_cdc2024("run", out)
        .args(["--set", &format!("simulation.duration={duration}")])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for `child`: its exit code and its error output.
fn finish(child: Child) -> (Option<i32>, String) {
    let o = child.wait_with_output().unwrap();
    (o.status.code(), stderr(&o))
}

/// The folder is complete: a marker, every file whole, no temporary file, no lock.
fn assert_complete(out: &Path) {
    let markers = check_folder(out).unwrap();
    assert!(!markers.is_empty(), "no marker in {:?}", names(out));
    assert!(partial_files(out).is_empty(), "{:?}", partial_files(out));
    assert!(!out.join(".sbfc.lock").exists());
}

#[test]
fn two_runs_on_one_out_folder_do_not_corrupt_it() {
    let out = out_dir("two-writers");
    let mut first = spawn_run(&out, "30", &[]);
    assert!(wait_for_lock(&mut first, &out));
    let second = spawn_run(&out, "1", &["--set", "controller.gains.delta1=80"]);
    let (code, message) = finish(second);
    assert_eq!(code, Some(1), "{message}");
    assert!(
        message.contains("is being written by another sbfc process (pid ")
            && message.contains(&first.id().to_string())
            && message.contains("choose another --out"),
        "{message}"
    );
    assert_eq!(finish(first).0, Some(0));
    assert_complete(&out);
    assert_eq!(read_json(&out.join("summary.json"))["t_stop"], 30.0);
}

/// A long run sent `signals` at once once it is under way: it must stop with 130 and leave a
/// complete folder; its summary.
fn interrupted_run(name: &str, signals: &[&str]) -> serde_json::Value {
    let out = out_dir(name);
    let mut child = spawn_run(&out, "300", &[]);
    assert!(wait_for_lock(&mut child, &out));
    std::thread::sleep(Duration::from_millis(200));
    for s in signals {
        signal(&child, s);
    }
    let (code, message) = finish(child);
    assert_eq!(code, Some(130), "{message}");
    assert_complete(&out);
    read_json(&out.join("summary.json"))
}

#[test]
fn double_sigint_leaves_no_partial_files() {
    // GNU `timeout -s INT` signals the process and then its group: two SIGINTs at once.
    let summary = interrupted_run("double-sigint", &["INT", "INT"]);
    assert_eq!(summary["status"], "interrupted");
}

#[test]
fn sigterm_keeps_what_was_computed() {
    let summary = interrupted_run("sigterm", &["TERM"]);
    assert_eq!(summary["status"], "interrupted");
    assert!(summary["t_stop"].as_f64().unwrap() < 300.0);
}

#[test]
fn a_late_second_sigint_aborts_and_leaves_no_partial_files() {
    // A tuning stops before its next episode, and an episode of 1500 s runs for seconds even
    // on a fast core, so the second SIGINT, 1.3 s after the first, comes while the first is
    // still being honoured.
    let out = out_dir("late-sigint");
    let mut child = on_cdc2024("tune", &out)
        .args(["--population", "4", "--threads", "1", "--no-run"])
        .args([
            "--set",
            "simulation.duration=1500",
            "--set",
            "tune.episode=1500",
        ])
        .args(["--set", "tune.cost_window=[0.0, 1500.0]"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    assert!(wait_for_lock(&mut child, &out));
    signal(&child, "INT");
    std::thread::sleep(Duration::from_millis(1300));
    signal(&child, "INT");
    let (code, message) = finish(child);
    assert_eq!(code, Some(130), "{message}");
    assert!(message.contains("interrupted again"), "{message}");
    assert!(names(&out).is_empty(), "{:?}", names(&out));
}

#[test]
fn failed_rename_leaves_no_complete_looking_file() {
    let out = out_dir("failed-rename");
    std::fs::create_dir_all(out.join("summary.json")).unwrap();
    let (code, message) = finish(spawn_run(&out, "0.5", &[]));
    assert_eq!(code, Some(1), "{message}");
    assert!(
        message.contains("summary.json") && message.contains("a folder is in the way"),
        "{message}"
    );
    assert_eq!(names(&out), ["summary.json"]);
}

#[test]
fn a_killed_writer_leaves_a_folder_the_next_run_completes() {
    let out = out_dir("killed");
    let mut child = spawn_run(&out, "300", &[]);
    assert!(wait_for_lock(&mut child, &out));
    std::thread::sleep(Duration::from_millis(100));
    signal(&child, "KILL");
    let _ = finish(child);
    assert!(check_folder(&out).unwrap().is_empty(), "{:?}", names(&out));
    assert!(
        !partial_files(&out).is_empty(),
        "the killed run left no temporary file"
    );
    let (code, message) = finish(spawn_run(&out, "0.5", &[]));
    assert_eq!(code, Some(0), "{message}");
    assert_complete(&out);
}

#[test]
fn a_first_sigint_stops_a_command_that_writes_nothing() {
    // `check` blocked reading a FIFO nobody writes: only the signal can end it.
    let dir = common::scratch("fifo");
    let fifo = dir.path().join("scenario.toml");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let mut child = common::sbfc()
        .arg("check")
        .arg(&fifo)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, "INT");
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(5) {
            child.kill().unwrap();
            panic!("sbfc check ignored the first SIGINT");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let (code, message) = finish(child);
    assert_eq!(code, Some(130), "{message}");
    assert!(message.contains("interrupted"), "{message}");
}

/// `command` started with its output folder `out`, sent one SIGINT 300 ms after it took the
/// folder's lock: its exit code and error output.
fn interrupted_once(mut command: std::process::Command, out: &Path) -> (Option<i32>, String) {
    let mut child = command
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    assert!(wait_for_lock(&mut child, out));
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, "INT");
    finish(child)
}

#[test]
fn an_interrupted_reproduce_exits_130_and_writes_no_report() {
    let out = out_dir("reproduce-interrupted");
    let mut command = common::sbfc();
    command
        .args(["reproduce", "cdc2024", "--quick", "--quiet", "--out"])
        .arg(&out);
    let (code, message) = interrupted_once(command, &out);
    assert_eq!(code, Some(130), "{message}");
    assert!(
        message.contains("interrupted: no report or comparison written"),
        "{message}"
    );
    assert!(!out.join("report.md").exists());
    check_folder(&out).unwrap();
}

#[test]
fn a_huge_population_honours_the_first_ctrl_c() {
    // 10 000 candidates: the initial population alone is minutes of episodes. The first SIGINT
    // must stop it at once, keep nothing (no generation is whole) and say so.
    let out = out_dir("huge-population");
    let mut command = on_cdc2024("tune", &out);
    command.args(["--population", "10000", "--threads", "1"]);
    let started = std::time::Instant::now();
    let (code, message) = interrupted_once(command, &out);
    assert_eq!(code, Some(130), "{message}");
    assert!(message.contains("nothing to keep"), "{message}");
    // Not a timed test of speed: minutes of work left undone would show as minutes here.
    let elapsed = started.elapsed();
    assert!(elapsed < Duration::from_secs(30), "{elapsed:?}");
    assert!(names(&out).is_empty(), "{:?}", names(&out));
}

#[test]
fn an_interrupted_compare_exits_130_and_writes_no_comparison() {
    // Before: the runs cut short were tabulated and compare.json (the marker) was written.
    let out = out_dir("compare-interrupted");
    let mut command = on_cdc2024("compare", &out);
    command.args(["--controllers", "sbfc,pd_gravity", "--tune"]);
    let (code, message) = interrupted_once(command, &out);
    assert_eq!(code, Some(130), "{message}");
    assert!(
        message.contains("no report or comparison written"),
        "{message}"
    );
    assert!(!out.join("compare.json").exists());
    check_folder(&out).unwrap();
}
