//! `sbfc campaign`: the table does not depend on the number of threads, and a campaign killed
//! mid-way and run again ends with the same table as one never stopped.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::thread::sleep;
use std::time::{Duration, Instant};

use common::{out_dir, repo, sbfc};

/// `campaigns/small.toml` with absolute paths and runs of `duration` s, in a folder of its own.
fn campaign(test: &str, duration: f64) -> PathBuf {
    let dir = out_dir(test, "campaign");
    fs::create_dir_all(&dir).unwrap();
    let text = fs::read_to_string(repo().join("campaigns/small.toml"))
        .unwrap()
        .replace(
            "\"../scenarios/cdc2024.toml\"",
            &format!("{:?}", repo().join("scenarios/cdc2024.toml")),
        )
        .replace(
            "\"small_gains.toml\"",
            &format!("{:?}", repo().join("campaigns/small_gains.toml")),
        )
        .replace(
            "\"simulation.duration\" = 1.0",
            &format!("\"simulation.duration\" = {duration:?}"),
        )
        .replace(
            "\"metrics.cost_window\" = [0.0, 1.0]",
            &format!("\"metrics.cost_window\" = [0.0, {duration:?}]"),
        )
        .replace("end = 1.0 }", &format!("end = {duration:?} }}"));
    let path = dir.join("c.toml");
    fs::write(&path, text).unwrap();
    path
}

fn run(file: &Path, out: &Path, threads: &str) -> std::process::Output {
    sbfc()
        .args(["campaign", "run"])
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--threads", threads, "--quiet"])
        .output()
        .unwrap()
}

#[test]
fn the_table_is_the_same_on_one_thread_and_on_two() {
    let file = campaign("campaign-threads", 0.6);
    let (one, two) = (
        out_dir("campaign-threads", "one"),
        out_dir("campaign-threads", "two"),
    );
    for (out, threads) in [(&one, "1"), (&two, "2")] {
        let o = run(&file, out, threads);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let table = fs::read(one.join("results.csv")).unwrap();
    assert_eq!(table, fs::read(two.join("results.csv")).unwrap());
    let text = String::from_utf8(table).unwrap();
    assert_eq!(text.lines().count(), 25);
    assert!(
        text.lines()
            .skip(1)
            .all(|l| l.split(',').nth(2) == Some("completed")),
        "{text}"
    );
}

#[test]
fn a_killed_campaign_run_again_ends_with_the_uninterrupted_table() {
    let file = campaign("campaign-kill", 1.5);
    let whole = out_dir("campaign-kill", "whole");
    assert!(run(&file, &whole, "2").status.success());
    let cut = out_dir("campaign-kill", "cut");
    let mut child = sbfc()
        .args(["campaign", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&cut)
        .args(["--threads", "1", "--quiet"])
        .spawn()
        .unwrap();
    // Kill it once a few rows are in the journal, before the end.
    let started = Instant::now();
    let rows = || {
        fs::read_to_string(cut.join("journal.csv"))
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0)
    };
    while rows() < 3 && started.elapsed() < Duration::from_secs(60) {
        sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = rows();
    assert!((3..24).contains(&kept), "{kept} rows when killed");
    assert!(
        !cut.join("results.csv").exists(),
        "no table before every run is done"
    );
    // A kill can cut a row: the restart drops the partial line.
    let mut journal = fs::OpenOptions::new()
        .append(true)
        .open(cut.join("journal.csv"))
        .unwrap();
    std::io::Write::write_all(&mut journal, b"23,99,comp").unwrap();
    drop(journal);
    let o = run(&file, &cut, "2");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        fs::read(cut.join("results.csv")).unwrap(),
        fs::read(whole.join("results.csv")).unwrap()
    );
    let journal = fs::read_to_string(cut.join("journal.csv")).unwrap();
    assert_eq!(journal.lines().count(), 25, "each run once");
}

#[test]
fn check_prints_the_runs_the_axes_and_run_0() {
    let o = sbfc()
        .args(["campaign", "check"])
        .arg(repo().join("campaigns/small.toml"))
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.starts_with("small: 24 runs of "), "{text}");
    assert!(
        text.contains("kind           2 levels: incipient, stuck"),
        "{text}"
    );
    assert!(text.contains("run 0 is: sbfc run "), "{text}");
}

#[test]
fn every_shipped_campaign_passes_check() {
    let mut paths: Vec<PathBuf> = fs::read_dir(repo().join("campaigns"))
        .unwrap()
        .map(|e| e.unwrap().path())
        // A campaign names its scenario; the gain sets are read through it.
        .filter(|p| fs::read_to_string(p).unwrap().contains("\nscenario = "))
        .collect();
    paths.sort();
    assert!(paths.len() >= 2, "{paths:?}");
    for path in paths {
        let o = sbfc()
            .args(["campaign", "check"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn another_campaign_in_the_same_folder_is_refused() {
    let a = campaign("campaign-other", 0.6);
    let out = out_dir("campaign-other", "out");
    assert!(run(&a, &out, "2").status.success());
    let b = a.with_file_name("b.toml");
    fs::write(
        &b,
        fs::read_to_string(&a)
            .unwrap()
            .replace("seed = 1", "seed = 2"),
    )
    .unwrap();
    let o = run(&b, &out, "2");
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds another campaign"));
}
