//! `sbfc tune`: find the controller's gains automatically (SPEC §8), then run them.
//!
//! Episodic mode: each candidate's cost is `J` over the cost window of one closed-loop episode
//! from the scenario's initial state, evaluated in parallel; JAYA, SAMP-JAYA or TLBO propose
//! the candidates. Writes `tuning.csv`, `best_gains.toml`, `convergence.{png,svg}`,
//! `tuning.json` and `tune_state.json` (a checkpoint: `--resume DIR` continues bit-identically),
//! then runs the best gains as `sbfc run` does, into the same folder.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use sbfc::sim::summary::Status;
use sbfc::tune::{AlgorithmState, Checkpoint, GenerationRecord, Progress, StopReason};
use sbfc_scenario::{ControllerKind, Scenario, Search, SearchOptions};

use crate::output::OutputDir;
use crate::plot::{Figure, Panel, Series as Line, render_png, render_svg};
use crate::run::{self, STOP};

/// What `tune_state.json` holds: enough to continue exactly where a tuning stopped.
#[derive(Debug, Serialize, Deserialize)]
pub struct TuneState {
    pub sbfc_version: String,
    /// The scenario file the tuning started from (for relative paths and messages).
    pub scenario_file: PathBuf,
    /// The resolved scenario (TOML, every default filled in): resuming does not depend on the
    /// file having stayed the same.
    pub scenario: String,
    pub checkpoint: Checkpoint<AlgorithmState>,
}

/// `tuning.json`: the settings and the outcome of a tuning, without clock readings.
#[derive(Debug, Serialize)]
struct TuneSummary<'a> {
    sbfc_version: &'static str,
    /// `completed` (a budget, target or stall ended it) or `interrupted`.
    status: &'static str,
    stop_reason: StopReason,
    mode: &'static str,
    algorithm: String,
    population: usize,
    seed: u64,
    episode: f64,
    cost: sbfc::sim::metrics::CostKind,
    cost_window: (f64, f64),
    bounds: &'a [(String, f64, f64)],
    generations: u64,
    evaluations: u64,
    /// Candidates whose episode diverged or were rejected (cost +∞).
    diverged: u64,
    /// The scenario's own gains and their cost on the same episode and window.
    start_gains: std::collections::BTreeMap<String, f64>,
    start_cost: f64,
    /// Best cost of the initial population (generation 0).
    initial_best_cost: f64,
    best_cost: f64,
    best_gains: std::collections::BTreeMap<String, f64>,
    /// Generation in which the final best was found.
    best_generation: u64,
}

/// How `sbfc tune` ended: the exit code of the command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finish {
    /// The budget, target or stall ended the tuning (exit 0).
    Completed,
    /// Ctrl-C (exit 130); everything computed is written.
    Interrupted,
    /// The real loop diverged during online tuning (exit 3); everything computed is written.
    Diverged,
}

impl Finish {
    /// From the status of a run.
    pub fn of_status(status: Status) -> Self {
        match status {
            Status::Completed => Self::Completed,
            Status::Diverged => Self::Diverged,
            Status::Interrupted => Self::Interrupted,
        }
    }
}

/// Options from the command line.
pub struct TuneOptions {
    pub threads: Option<usize>,
    pub quiet: bool,
    /// Skip the final run of the best gains.
    pub no_run: bool,
}

/// `sbfc tune SCENARIO`.
pub fn tune(scenario: &Scenario, out: &Path, opts: &TuneOptions) -> Result<Finish> {
    drive(scenario, out, opts, None)
}

/// `sbfc tune --resume DIR`: the checkpoint must come from this version of sbfc (another
/// version may draw its random numbers or evaluate candidates differently).
pub fn resume(
    dir: &Path,
    budget: &dyn Fn(&mut Scenario) -> Result<()>,
    opts: &TuneOptions,
) -> Result<Finish> {
    let path = dir.join("tune_state.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let state: TuneState = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a tuning checkpoint", path.display()))?;
    if state.sbfc_version != sbfc_scenario::VERSION {
        bail!(
            "{} was written by sbfc {}, this is sbfc {}: resume it with the version that \
             wrote it, or start again",
            path.display(),
            state.sbfc_version,
            sbfc_scenario::VERSION
        );
    }
    let mut scenario = Scenario::parse(&state.scenario_file, &state.scenario, &[])?;
    budget(&mut scenario)?;
    drive(&scenario, dir, opts, Some(state.checkpoint))
}

fn drive(
    scenario: &Scenario,
    out: &Path,
    opts: &TuneOptions,
    checkpoint: Option<Checkpoint<AlgorithmState>>,
) -> Result<Finish> {
    if scenario.setup().tune.online.is_some() {
        if checkpoint.is_some() {
            bail!("--resume is for episodic tuning; online tuning is one run of the loop");
        }
        return crate::online_cmd::tune(scenario, out, opts);
    }
    episodic(scenario, out, opts, checkpoint)
}

/// The episodic search of `scenario` with a progress bar: its result, the scenario gains'
/// cost, and the wall time.
pub fn search(
    scenario: &Scenario,
    threads: Option<usize>,
    progress: &ProgressBar,
    checkpoint: Option<Checkpoint<AlgorithmState>>,
) -> Result<Search> {
    let options = SearchOptions {
        threads,
        stop: Some(&STOP),
        checkpoint,
    };
    Ok(scenario.search(options, &mut |p: &Progress<'_>| {
        progress.set_position(p.record.generation);
        progress.set_message(format!("best J = {:.6}", p.record.best_cost));
    })?)
}

fn episodic(
    scenario: &Scenario,
    out: &Path,
    opts: &TuneOptions,
    checkpoint: Option<Checkpoint<AlgorithmState>>,
) -> Result<Finish> {
    let t = &scenario.setup().tune;
    let mut dir = OutputDir::create(out)?;
    let progress = progress_bar(opts.quiet, t.generations);
    let found = search(scenario, opts.threads, &progress, checkpoint)?;
    progress.finish_and_clear();
    let (result, start_cost, elapsed) = (&found.result, found.start_cost, found.elapsed);

    let interrupted = result.stop_reason == StopReason::Interrupted;
    let names = t.names();
    let best_gains = named(&names, &result.best_x);
    write_outputs(&mut dir, scenario, &found, best_gains, interrupted)?;
    let timing = serde_json::json!({
        "wall_time_s": elapsed,
        "evaluations": result.evaluations,
        "evaluations_per_s": result.evaluations as f64 / elapsed,
    });
    dir.write("tune_timing.json", format!("{timing:#}\n").as_bytes())?;
    dir.commit()?;

    if !opts.quiet {
        println!(
            "{} after {} generations, {} evaluations ({} diverged) in {:.1} s",
            if interrupted { "interrupted" } else { "tuned" },
            result.generations,
            result.evaluations,
            result.diverged,
            elapsed
        );
        println!(
            "cost J ({:?} of ē over [{}, {}) s): scenario gains {:.6}, best {:.6}",
            t.cost, t.cost_window.0, t.cost_window.1, start_cost, result.best_cost
        );
        println!("best gains: {}", line(&names, &result.best_x));
    }
    if interrupted {
        if !opts.quiet {
            println!(
                "stopped by Ctrl-C; continue with: sbfc tune --resume {}",
                out.display()
            );
        }
        return Ok(Finish::Interrupted);
    }
    if !opts.no_run {
        let tuned = scenario.with_gains(&result.best_x)?;
        let r = run::run(&tuned, out, opts.quiet)?;
        if !opts.quiet {
            print!("{}", run::table(r.summary()));
            println!("outputs in {}", out.display());
        }
    }
    Ok(Finish::Completed)
}

fn progress_bar(quiet: bool, generations: Option<u64>) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(generations.unwrap_or(0));
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} tuning: generation {pos}/{len} [{bar:30}] {msg} ({eta} left)",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar
}

/// `name = value, …`
fn line(names: &[&str], values: &[f64]) -> String {
    names
        .iter()
        .zip(values)
        .map(|(n, v)| format!("{n} = {v:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `{name: value}` for the JSON summary.
fn named(names: &[&str], values: &[f64]) -> std::collections::BTreeMap<String, f64> {
    names
        .iter()
        .map(|n| n.to_string())
        .zip(values.iter().copied())
        .collect()
}

fn write_outputs(
    dir: &mut OutputDir,
    scenario: &Scenario,
    search: &Search,
    best_gains: std::collections::BTreeMap<String, f64>,
    interrupted: bool,
) -> Result<()> {
    let (result, start, start_cost) = (&search.result, &search.start, search.start_cost);
    let t = &scenario.setup().tune;
    let history = &result.history;

    // tuning.csv: one row per generation.
    let mut csv = dir.writer("tuning.csv")?;
    let names = t.names();
    writeln!(
        csv,
        "generation,evaluations,best_cost,mean_cost,worst_cost,infinite,diverged,{}",
        names.join(",")
    )?;
    for r in history {
        let x: Vec<String> = r.best_x.iter().map(|v| format!("{v:?}")).collect();
        writeln!(
            csv,
            "{},{},{:?},{:?},{:?},{},{},{}",
            r.generation,
            r.evaluations,
            r.best_cost,
            r.mean_cost,
            r.worst_cost,
            r.infinite,
            r.diverged,
            x.join(",")
        )?;
    }
    csv.flush()?;

    // best_gains.toml: ready to paste into a scenario.
    let mut toml = format!(
        "# Best gains of `sbfc tune` ({} , population {}, seed {}): J = {:?} ({:?} of ē over \
         [{}, {}) s of a {} s episode); the scenario's gains had J = {:?}.\n[controller.{}]\n",
        t.algorithm,
        t.population,
        scenario.seed(),
        result.best_cost,
        t.cost,
        t.cost_window.0,
        t.cost_window.1,
        t.episode,
        start_cost,
        match scenario.file().controller.kind {
            ControllerKind::Sbfc => "gains",
            kind => kind.name(),
        }
    );
    for (n, v) in t.bounds.iter().zip(&result.best_x) {
        toml += &format!("{} = {v:?}\n", n.0);
    }
    dir.write("best_gains.toml", toml.as_bytes())?;

    // convergence plot.
    let generation: Vec<f64> = history.iter().map(|r| r.generation as f64).collect();
    let best: Vec<f64> = history.iter().map(|r| r.best_cost).collect();
    let mean: Vec<f64> = history.iter().map(|r| r.mean_cost).collect();
    let fig = Figure {
        title: format!("{}: tuning with {}", scenario.name(), t.algorithm),
        panels: vec![Panel {
            title: format!(
                "cost J ({:?} of ē over [{}, {}) s)",
                t.cost, t.cost_window.0, t.cost_window.1
            ),
            x_label: "generation".into(),
            y_label: "J".into(),
            series: vec![
                Line::new("best", &generation, &best).color(1),
                Line::new("population mean (finite)", &generation, &mean).color(0),
            ],
            log_y: true,
            ..Panel::default()
        }],
        columns: 1,
        panel_size: (900, 360),
    };
    render_png(&fig, &dir.path("convergence.png"))?;
    render_svg(&fig, &dir.path("convergence.svg"))?;

    // tuning.json and the checkpoint.
    let best_generation = best_generation(history);
    let summary = TuneSummary {
        sbfc_version: env!("CARGO_PKG_VERSION"),
        status: if interrupted {
            "interrupted"
        } else {
            "completed"
        },
        stop_reason: result.stop_reason,
        mode: "episodic",
        algorithm: t.algorithm.to_string(),
        population: t.population,
        seed: scenario.seed(),
        episode: t.episode,
        cost: t.cost,
        cost_window: t.cost_window,
        bounds: &t.bounds,
        generations: result.generations,
        evaluations: result.evaluations,
        diverged: result.diverged,
        start_gains: named(&t.names(), start),
        start_cost,
        initial_best_cost: history.first().map_or(f64::INFINITY, |r| r.best_cost),
        best_cost: result.best_cost,
        best_gains,
        best_generation,
    };
    dir.write(
        "tuning.json",
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;
    let state = TuneState {
        sbfc_version: env!("CARGO_PKG_VERSION").into(),
        // Absolute, so that a URDF path relative to the scenario resolves from any folder.
        scenario_file: std::fs::canonicalize(scenario.path())
            .unwrap_or_else(|_| scenario.path().to_path_buf()),
        scenario: scenario.to_toml(),
        checkpoint: result.checkpoint.clone(),
    };
    dir.write(
        "tune_state.json",
        (serde_json::to_string_pretty(&state)? + "\n").as_bytes(),
    )?;
    Ok(())
}

/// The first generation whose best cost equals the final best.
fn best_generation(history: &[GenerationRecord]) -> u64 {
    let last = history.last().map_or(f64::INFINITY, |r| r.best_cost);
    history
        .iter()
        .find(|r| r.best_cost == last)
        .map_or(0, |r| r.generation)
}
