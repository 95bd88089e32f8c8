//! Signals to a running `sbfc`, and the check that an output folder is complete and consistent
//! or clearly unfinished (docs/simulation.md, "Outputs"): every visible file is whole, a
//! marker's data agree with it, and nothing else is left but hidden temporary files and the
//! lock.

use std::path::Path;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// Sends `signal` (`INT`, `TERM`, `KILL`) to `child`.
pub fn signal(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args(["-s", signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill -s {signal} failed");
}

/// Waits until `child` has locked `out` (so its signal handler is in place); false if it
/// exited first.
pub fn wait_for_lock(child: &mut Child, out: &Path) -> bool {
    let started = Instant::now();
    while !out.join(".sbfc.lock").exists() {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "{out:?} never locked"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    true
}

/// The names of the entries of `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

/// Every temporary (`.partial`) file under `dir`, at any depth.
pub fn partial_files(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for name in names(dir) {
        let path = dir.join(&name);
        if path.is_dir() {
            found.extend(partial_files(&path));
        } else if name.ends_with(".partial") {
            found.push(path.display().to_string());
        }
    }
    found
}

/// The markers: a folder (part) is complete when it has one (docs/simulation.md, "Outputs").
pub const MARKERS: [&str; 4] = ["summary.json", "tuning.json", "compare.json", "report.md"];

/// Checks `dir` and its subfolders; returns the markers found (none: unfinished), or what is
/// wrong.
pub fn check_folder(dir: &Path) -> Result<Vec<String>, String> {
    let mut markers = Vec::new();
    for name in names(dir) {
        let path = dir.join(&name);
        if path.is_dir() {
            markers.extend(check_folder(&path)?);
            continue;
        }
        if name.starts_with('.') {
            if name == ".sbfc.lock" || name.ends_with(".partial") {
                continue;
            }
            return Err(format!("unexpected hidden file {path:?}"));
        }
        check_file(&path).map_err(|e| format!("{path:?}: {e}"))?;
        if MARKERS.contains(&name.as_str()) {
            markers.push(path.display().to_string());
        }
    }
    if dir.join("summary.json").is_file() {
        check_run(dir)?;
    }
    if dir.join("tuning.json").is_file() && dir.join("tuning.csv").is_file() {
        check_tuning(dir)?;
    }
    Ok(markers)
}

/// A visible file is whole: JSON parses, a CSV has its header's column count on every row, a
/// PNG ends with its IEND chunk, an SVG with `</svg>`.
fn check_file(path: &Path) -> Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let text = || String::from_utf8(bytes.clone()).map_err(|e| e.to_string());
    match path.extension().and_then(|e| e.to_str()) {
        Some("json") => serde_json::from_slice::<serde_json::Value>(&bytes)
            .map(|_| ())
            .map_err(|e| e.to_string()),
        Some("csv") => csv_rows(&text()?).map(|_| ()),
        Some("png") => (bytes.starts_with(b"\x89PNG\r\n\x1a\n")
            && bytes.ends_with(b"IEND\xaeB`\x82"))
        .then_some(())
        .ok_or_else(|| "not a whole PNG".into()),
        Some("svg") => text()?
            .trim_end()
            .ends_with("</svg>")
            .then_some(())
            .ok_or_else(|| "not a whole SVG".into()),
        Some("md" | "html" | "toml") => text()?
            .ends_with('\n')
            .then_some(())
            .ok_or_else(|| "no final newline".into()),
        _ => Ok(()),
    }
}

/// The data rows of a CSV text, each with the header's column count.
fn csv_rows(text: &str) -> Result<usize, String> {
    let mut lines = text.lines();
    let header = lines.next().ok_or("no header")?.split(',').count();
    let mut rows = 0;
    for (i, line) in lines.enumerate() {
        let n = line.split(',').count();
        if n != header {
            return Err(format!(
                "row {} has {n} columns, the header {header}",
                i + 1
            ));
        }
        rows += 1;
    }
    if !text.ends_with('\n') {
        return Err("no final newline".into());
    }
    Ok(rows)
}

fn read_json(path: &Path) -> Result<serde_json::Value, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path:?}: {e}"))?;
    serde_json::from_str(&text).map_err(|e| format!("{path:?}: {e}"))
}

/// A run's files agree with its `summary.json`: a known status, and (same commit) the time
/// series has one row per 10th of `timing.json`'s steps.
fn check_run(dir: &Path) -> Result<(), String> {
    let summary = read_json(&dir.join("summary.json"))?;
    let status = summary["status"].as_str().unwrap_or("");
    if !["completed", "interrupted", "diverged"].contains(&status) {
        return Err(format!("{dir:?}: summary.json status {status:?}"));
    }
    let (csv, timing) = (dir.join("timeseries.csv"), dir.join("timing.json"));
    if !csv.is_file() || !timing.is_file() {
        return Err(format!("{dir:?}: summary.json without its time series"));
    }
    let steps = read_json(&timing)?["steps"].as_u64().unwrap_or(0);
    let rows = csv_rows(&std::fs::read_to_string(&csv).unwrap())?;
    if rows as u64 != steps.div_ceil(10) {
        return Err(format!(
            "{dir:?}: {rows} rows in timeseries.csv for {steps} steps"
        ));
    }
    Ok(())
}

/// An episodic tuning's `tuning.csv` has one row per generation, generation 0 included.
fn check_tuning(dir: &Path) -> Result<(), String> {
    let tuning = read_json(&dir.join("tuning.json"))?;
    if tuning["mode"] != "episodic" {
        return Ok(());
    }
    let generations = tuning["generations"].as_u64().unwrap_or(0);
    let rows = csv_rows(&std::fs::read_to_string(dir.join("tuning.csv")).unwrap())?;
    if rows as u64 != generations + 1 {
        return Err(format!(
            "{dir:?}: {rows} rows in tuning.csv for {generations} generations"
        ));
    }
    Ok(())
}
