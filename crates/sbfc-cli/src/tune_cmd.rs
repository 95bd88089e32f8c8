//! `sbfc tune`: find the controller's gains automatically (SPEC §8), then run them.
//!
//! Episodic mode: each candidate's cost is `J` over the cost window of one closed-loop episode
//! from the scenario's initial state, evaluated in parallel; JAYA, SAMP-JAYA or TLBO propose
//! the candidates. Writes `tuning.csv`, `best_gains.toml`, `convergence.{png,svg}`,
//! `tuning.json` and `tune_state.json` (a checkpoint: `--resume DIR` continues bit-identically),
//! then runs the best gains as `sbfc run` does, into the same folder.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use sbfc::autotune::Episode;
use sbfc::control::Tunable;
use sbfc::dynamics::Manipulator;
use sbfc::sim::{Plant, Task};
use sbfc::tune::{
    AlgorithmState, Checkpoint, Executor, GenerationRecord, ObserverMode, Problem, Progress,
    StopReason, TuneResult,
};

use crate::output::OutputDir;
use crate::plot::{Figure, Panel, Series as Line, render_png, render_svg};
use crate::run::{self, STOP};
use crate::scenario::{self, Setup, Visitor};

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
    /// From the `status` of a run's summary.
    pub fn of_status(status: &str) -> Self {
        match status {
            "completed" => Self::Completed,
            "diverged" => Self::Diverged,
            _ => Self::Interrupted,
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
pub fn tune(setup: &Setup, out: &Path, opts: &TuneOptions) -> Result<Finish> {
    drive(setup, out, opts, None)
}

/// `sbfc tune --resume DIR`.
pub fn resume(dir: &Path, overrides: &[String], opts: &TuneOptions) -> Result<Finish> {
    let path = dir.join("tune_state.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let state: TuneState = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a tuning checkpoint", path.display()))?;
    let setup = scenario::parse(&state.scenario_file, &state.scenario, overrides)?;
    drive(&setup, dir, opts, Some(state.checkpoint))
}

fn drive(
    setup: &Setup,
    out: &Path,
    opts: &TuneOptions,
    checkpoint: Option<Checkpoint<AlgorithmState>>,
) -> Result<Finish> {
    if let Some(online) = &setup.tune.online {
        if checkpoint.is_some() {
            bail!("--resume is for episodic tuning; online tuning is one run of the loop");
        }
        return crate::online_cmd::tune(setup, online, out, opts);
    }
    setup.visit(Episodic {
        setup,
        out,
        opts,
        checkpoint,
    })
}

struct Episodic<'a> {
    setup: &'a Setup,
    out: &'a Path,
    opts: &'a TuneOptions,
    checkpoint: Option<Checkpoint<AlgorithmState>>,
}

impl Visitor for Episodic<'_> {
    type Output = Result<Finish>;

    fn visit<M: Manipulator + Clone, C: Tunable + Clone>(
        self,
        robot: &M,
        base: &C,
    ) -> Result<Finish> {
        episodic(
            self.setup,
            robot.clone(),
            base,
            self.out,
            self.opts,
            self.checkpoint,
        )
    }
}

/// One episodic search: its result, the scenario gains' cost, and the wall time.
pub struct Search {
    pub result: TuneResult<AlgorithmState>,
    pub start: Vec<f64>,
    pub start_cost: f64,
    pub elapsed: f64,
}

/// Runs the optimizer of `setup.tune` on episodes of `setup` for the controller `base`, within
/// `bounds` (one per gain of `base`), from a checkpoint if given.
pub fn search<M: Manipulator, C: Tunable>(
    setup: &Setup,
    robot: M,
    base: &C,
    bounds: Vec<(f64, f64)>,
    threads: Option<usize>,
    progress: &ProgressBar,
    checkpoint: Option<Checkpoint<AlgorithmState>>,
) -> Result<Search> {
    let t = &setup.tune;
    let plant = Plant {
        robot,
        actuators: setup.actuators.clone(),
        disturbance: setup.disturbance.clone(),
        entry: setup.entry,
    };
    let task = Task {
        duration: t.episode,
        ..setup.task.clone()
    };
    let problem = Episode::new(&plant, &task, base, bounds, t.cost, t.cost_window);
    let start = base.gain_vector();
    let start_cost = problem.cost(&start);
    let started = Instant::now();
    let mut exec = Executor::new(&problem, t.algorithm)
        .population(t.population)
        .seed(setup.scenario.seed)
        .start_point(start.clone())
        .include_start_point(t.include_start)
        .stop_flag(&STOP)
        .observer(
            |p: &Progress<'_>| {
                progress.set_position(p.record.generation);
                progress.set_message(format!("best J = {:.6}", p.record.best_cost));
            },
            ObserverMode::Always,
        );
    if let Some(threads) = threads {
        exec = exec.threads(threads);
    }
    if let Some(g) = t.generations {
        exec = exec.max_generations(g);
    }
    if let Some(e) = t.evaluations {
        exec = exec.max_evaluations(e);
    }
    if let Some(s) = t.stall {
        exec = exec.stall_generations(s);
    }
    if let Some(c) = t.target {
        exec = exec.target_cost(c);
    }
    let result = match checkpoint {
        Some(cp) => exec.resume(cp),
        None => exec.run(),
    }
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(Search {
        result,
        start,
        start_cost,
        elapsed: started.elapsed().as_secs_f64(),
    })
}

fn episodic<M: Manipulator, C: Tunable>(
    setup: &Setup,
    robot: M,
    base: &C,
    out: &Path,
    opts: &TuneOptions,
    checkpoint: Option<Checkpoint<AlgorithmState>>,
) -> Result<Finish> {
    let t = &setup.tune;
    let mut dir = OutputDir::create(out)?;
    let progress = progress_bar(opts.quiet, t.generations);
    let bounds = t.bounds.iter().map(|b| (b.1, b.2)).collect();
    let Search {
        result,
        start,
        start_cost,
        elapsed,
    } = search(
        setup,
        robot,
        base,
        bounds,
        opts.threads,
        &progress,
        checkpoint,
    )?;
    progress.finish_and_clear();

    let interrupted = result.stop_reason == StopReason::Interrupted;
    let names: Vec<&str> = t.bounds.iter().map(|b| b.0.as_str()).collect();
    let best_gains = named(&names, &result.best_x);
    write_outputs(
        &mut dir,
        setup,
        &result,
        &start,
        start_cost,
        best_gains,
        interrupted,
    )?;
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
        let tuned = setup.with_gains(&result.best_x)?;
        let r = run::run(&tuned, out, opts.quiet)?;
        if !opts.quiet {
            print!("{}", run::table(&r.summary));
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
    setup: &Setup,
    result: &TuneResult<AlgorithmState>,
    start: &[f64],
    start_cost: f64,
    best_gains: std::collections::BTreeMap<String, f64>,
    interrupted: bool,
) -> Result<()> {
    let t = &setup.tune;
    let history = &result.history;

    // tuning.csv: one row per generation.
    let mut csv = dir.writer("tuning.csv")?;
    let names: Vec<&str> = t.bounds.iter().map(|b| b.0.as_str()).collect();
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
        setup.scenario.seed,
        result.best_cost,
        t.cost,
        t.cost_window.0,
        t.cost_window.1,
        t.episode,
        start_cost,
        match setup.scenario.controller.kind.as_str() {
            "sbfc" => "gains",
            kind => kind,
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
        title: format!("{}: tuning with {}", setup.scenario.name, t.algorithm),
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
        seed: setup.scenario.seed,
        episode: t.episode,
        cost: t.cost,
        cost_window: t.cost_window,
        bounds: &t.bounds,
        generations: result.generations,
        evaluations: result.evaluations,
        diverged: result.diverged,
        start_gains: named(
            &t.bounds.iter().map(|b| b.0.as_str()).collect::<Vec<_>>(),
            start,
        ),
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
        scenario_file: std::fs::canonicalize(&setup.file).unwrap_or_else(|_| setup.file.clone()),
        scenario: toml_string(&setup.scenario)?,
        checkpoint: result.checkpoint.clone(),
    };
    dir.write(
        "tune_state.json",
        (serde_json::to_string_pretty(&state)? + "\n").as_bytes(),
    )?;
    Ok(())
}

fn toml_string(s: &scenario::Scenario) -> Result<String> {
    toml::to_string(s).context("cannot serialise the resolved scenario")
}

/// The first generation whose best cost equals the final best.
fn best_generation(history: &[GenerationRecord]) -> u64 {
    let last = history.last().map_or(f64::INFINITY, |r| r.best_cost);
    history
        .iter()
        .find(|r| r.best_cost == last)
        .map_or(0, |r| r.generation)
}

/// [`search`] through the scenario's own robot and controller, with its `[tune]` bounds.
pub struct SearchVisitor<'a> {
    pub setup: &'a Setup,
    pub threads: Option<usize>,
    pub progress: &'a ProgressBar,
}

impl Visitor for SearchVisitor<'_> {
    type Output = Result<Search>;

    fn visit<M: Manipulator + Clone, C: Tunable + Clone>(
        self,
        robot: &M,
        controller: &C,
    ) -> Self::Output {
        let bounds = self.setup.tune.bounds.iter().map(|b| (b.1, b.2)).collect();
        search(
            self.setup,
            robot.clone(),
            controller,
            bounds,
            self.threads,
            self.progress,
            None,
        )
    }
}
