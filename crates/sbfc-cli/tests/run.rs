//! `sbfc run` end to end on a shortened `cdc2024`: the files, their contents and the metrics;
//! divergence and Ctrl-C keep what was computed; reruns are bit-identical.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{
    assert_files, assert_same_files, assert_success, interrupt_after, last_time, on_cdc2024,
    read_json,
};

fn out_dir(name: &str) -> PathBuf {
    common::out_dir("run", name)
}

fn run(out: &Path, sets: &[&str]) -> Output {
    let mut cmd = on_cdc2024("run", out);
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    cmd.output().unwrap()
}

fn summary(out: &Path) -> serde_json::Value {
    read_json(&out.join("summary.json"))
}

/// Healthy 0–2 s, one faulty 2–3 s, two faulty 3–4 s: every phase and fault, 4 s simulated.
const SHORT: &[&str] = &[
    "simulation.duration=4",
    "faults[0].start=2",
    "faults[1].start=3",
    "phases[0].end=2",
    "phases[1].start=2",
    "phases[1].end=3",
    "phases[2].start=3",
    "phases[2].end=4",
    "metrics.cost_window=[0.0, 2.0]",
];

#[test]
fn short_cdc2024_writes_every_output_with_sane_metrics() {
    let out = out_dir("short");
    assert_success(&run(&out, SHORT));

    assert_files(&out, &["timeseries.csv", "summary.json", "timing.json"]);
    for stem in [
        "joints",
        "tracking_error",
        "torques",
        "faults",
        "adaptation",
    ] {
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        assert!(png.len() > 10_000, "{stem}.png is suspiciously small");
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("t [s]"), "{stem}.svg");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // Time series: header, decimation by 10 → 4000 rows, every torque inside the bound.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "t",
        "q1",
        "qd2",
        "q_d1",
        "qd_d2",
        "e1_1",
        "e2_2",
        "Tc1",
        "T2",
        "S1",
        "epsilon2",
        "lambda_bar1",
        "s_max2",
        "phi_hat1",
        "phi_hat2",
        "e_bar",
    ] {
        assert!(
            header.contains(&col),
            "column {col} missing from {header:?}"
        );
    }
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4000);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for r in &rows {
        assert!(r.iter().all(|v| v.is_finite()));
        assert!(r[col("S1")].abs() <= 80.0 && r[col("S2")].abs() <= 80.0);
        assert!(
            r[col("phi_hat1")] > 0.0 && r[col("phi_hat2")] > 0.0,
            "Lemma 1"
        );
    }
    assert_eq!(rows[1][0], 10.0 * 1e-4);
    // The abrupt fault on joint 2 starts at 3 s: ε2 = 0 before, ≈ 0.85 soon after.
    let eps2 = |t: f64| rows[(t * 1000.0) as usize][col("epsilon2")];
    assert_eq!(eps2(2.9), 0.0);
    assert!((eps2(3.5) - 0.85).abs() < 1e-6);

    // Summary: status, the three phases with finite metrics, recoveries, cost, Lemma 1.
    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["t_stop"], 4.0);
    let phases = s["phases"].as_array().unwrap();
    let names: Vec<&str> = phases.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["healthy", "one_faulty", "two_faulty"]);
    let healthy = &phases[0];
    let e = healthy["tracking_error"].as_f64().unwrap();
    assert!(e > 0.0 && e < 0.05, "healthy tracking error {e}");
    let speed = healthy["tracking_speed"].as_f64().unwrap();
    assert!(speed > 0.3 && speed < 2.0, "tracking speed {speed}");
    assert_eq!(healthy["peak_torque"].as_f64().unwrap(), 80.0);
    assert_eq!(s["recoveries"].as_array().unwrap().len(), 2);
    assert!(s["cost"]["value"].as_f64().unwrap().is_finite());
    assert_eq!(s["stability"]["lemma1"], true);
    assert!((s["i_min_inv"].as_f64().unwrap() - 4.745124725).abs() < 1e-9);
    assert_eq!(s["scenario"]["controller"]["gains"]["delta1"], 62.0);
    assert!(s["sbfc_version"].is_string());
    // No clock reading in the result files; timings live in timing.json.
    assert!(
        !std::fs::read_to_string(out.join("summary.json"))
            .unwrap()
            .contains("wall")
    );
}

#[test]
fn reruns_are_bit_identical() {
    let (a, b) = (out_dir("rerun-a"), out_dir("rerun-b"));
    for dir in [&a, &b] {
        assert_success(&run(dir, &["simulation.duration=1"]));
    }
    // summary.json names its output-independent scenario file: identical too.
    assert_same_files(&a, &b, &["timeseries.csv", "summary.json"]);
}

#[test]
fn divergence_stops_with_time_joint_and_value_and_keeps_the_files() {
    let out = out_dir("diverge");
    // A velocity bound of 0.5 rad/s is crossed during the initial transient.
    let o = run(&out, &["simulation.duration=2", "simulation.max_qd=0.5"]);
    assert_eq!(o.status.code(), Some(3), "{}", common::stderr(&o));
    let s = summary(&out);
    assert_eq!(s["status"], "diverged");
    let d = &s["divergence"];
    assert_eq!(d["quantity"], "velocity");
    // Issue 15, item 7: joints count from 1 here as in the message (`joint 2 q̇ = …`).
    assert_eq!(d["joint"], 2);
    assert!(d["value"].as_f64().unwrap().abs() > 0.5);
    let t_stop = s["t_stop"].as_f64().unwrap();
    assert!(t_stop > 0.0 && t_stop < 2.0);
    assert_eq!(d["t"].as_f64().unwrap(), t_stop);
    // The time series ends just before the stop.
    let last_t = last_time(&out.join("timeseries.csv"));
    assert!(last_t < t_stop && t_stop - last_t <= 10.0 * 1e-4 + 1e-12);
}

#[test]
fn ctrl_c_keeps_what_was_computed() {
    let out = out_dir("interrupt");
    // Long, but inside the memory budget (docs/scenario.md, "Limits").
    let long = ["--set", "simulation.duration=5000"];
    interrupt_after(on_cdc2024("run", &out).args(long), 1500);
    let s = summary(&out);
    assert_eq!(s["status"], "interrupted");
    let t_stop = s["t_stop"].as_f64().unwrap();
    assert!(t_stop > 0.0 && t_stop < 5000.0);
    assert!(out.join("timeseries.csv").is_file());
}

#[test]
fn a_failing_run_leaves_no_file_that_looks_complete() {
    let out = out_dir("fail");
    // The output folder is a file: nothing can be written, and nothing is left behind.
    std::fs::write(&out, "not a folder").unwrap();
    let o = run(&out, &["simulation.duration=0.1"]);
    assert!(!o.status.success());
    assert!(common::stderr(&o).contains("output folder"));
    std::fs::remove_file(&out).unwrap();
}

/// Issue 15, item 5: a rerun into the folder of a finished run replaces it, and says so (the
/// README's second example used to overwrite the first without a word).
#[test]
fn a_rerun_into_the_same_folder_says_it_replaces_the_previous_run() {
    let out = out_dir("rerun");
    let noisy = || {
        common::sbfc()
            .arg("run")
            .arg(common::scenario("cdc2024.toml"))
            .arg("--out")
            .arg(&out)
            .args(["--set", "simulation.duration=0.1"])
            .output()
            .unwrap()
    };
    let first = noisy();
    assert_success(&first);
    assert!(!common::stderr(&first).contains("replacing"));
    let second = noisy();
    assert_success(&second);
    let note = format!("note: replacing the previous run in {}", out.display());
    assert!(
        common::stderr(&second).contains(&note),
        "{}",
        common::stderr(&second)
    );
}

/// Issue 14: `metrics.per_joint = true` prints the per-joint table, shows it on the run's page
/// and writes the `joints` blocks (per phase and over the run) into `summary.json`.
#[test]
fn per_joint_metrics_are_printed_and_written() {
    let out = out_dir("per_joint");
    // Not quiet: the table is printed.
    let mut cmd = common::sbfc();
    cmd.arg("run")
        .arg(common::scenario("cdc2024.toml"))
        .arg("--out")
        .arg(&out);
    for set in [
        "simulation.duration=0.3",
        "metrics.per_joint=true",
        "output.plots=false",
    ] {
        cmd.arg("--set").arg(set);
    }
    let output = cmd.output().unwrap();
    assert_success(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("per joint"), "{stdout}");
    assert!(stdout.contains("whole run"), "{stdout}");
    let s = summary(&out);
    assert_eq!(
        s["joints"]["energy"].as_array().map(Vec::len),
        Some(2),
        "{s}"
    );
    assert_eq!(
        s["phases"][0]["joints"]["time_at_limit"],
        serde_json::json!([null, null])
    );
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(page.contains("<h2>Per joint</h2>"), "{page}");
}
