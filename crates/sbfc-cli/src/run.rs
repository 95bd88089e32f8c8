//! `sbfc run`: one closed-loop simulation of a scenario, with its time series, summary, plots
//! and a table on stdout.

use std::io::Write;
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use sbfc::control::{Controller, SbfcGains, Tunable};
use sbfc::dynamics::Manipulator;
use sbfc::sim::metrics::{PhaseMetrics, Recorder, Recovery, Stability};
use sbfc::sim::{Divergence, Observer, Outcome, Plant, Sample, Simulator};

use crate::output::OutputDir;
use crate::scenario::{Scenario, Setup, Visitor};

/// Set by Ctrl-C: runs stop after the current sample and keep what they computed.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// The decimated time series: its column names and its rows (also used for the plots).
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub names: Vec<String>,
    pub rows: Vec<f64>,
}

impl Series {
    /// One column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(self.rows.chunks(self.names.len()).map(|r| r[j]).collect())
    }
}

/// Column names of `timeseries.csv`, joints numbered from 1.
fn column_names(n: usize, signals: &[sbfc::control::Signal]) -> Vec<String> {
    let mut names = vec!["t".to_string()];
    for prefix in [
        "q",
        "qd",
        "q_d",
        "qd_d",
        "e1_",
        "e2_",
        "Tc",
        "T",
        "S",
        "epsilon",
        "lambda_bar",
        "s_max",
    ] {
        names.extend((1..=n).map(|i| format!("{prefix}{i}")));
    }
    names.extend(signals.iter().map(|s| s.name.to_string()));
    names.push("e_bar".into());
    names
}

/// Writes every `every`-th sample to the CSV, keeps it for the plots, drives the progress bar
/// and stops on Ctrl-C.
struct Logger<W: Write> {
    every: u64,
    csv: W,
    series: Series,
    row: Vec<f64>,
    line: String,
    progress: ProgressBar,
    error: Option<std::io::Error>,
}

impl<W: Write> Logger<W> {
    fn push_row(&mut self, s: &Sample<'_>) -> std::io::Result<()> {
        use std::fmt::Write as _;
        self.row.clear();
        self.row.push(s.t);
        let a = s.actuators;
        for v in [
            s.q,
            s.qd,
            s.q_d,
            s.qd_d,
            s.e1,
            s.e2,
            s.tc,
            &a.t,
            &a.s,
            &a.epsilon,
            &a.lambda_bar,
            &a.s_max,
            s.signals,
        ] {
            self.row.extend_from_slice(v);
        }
        self.row.push(s.e_bar());
        self.line.clear();
        for (i, v) in self.row.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            let _ = write!(self.line, "{v:?}");
        }
        self.line.push('\n');
        self.series.rows.extend_from_slice(&self.row);
        self.csv.write_all(self.line.as_bytes())
    }
}

impl<W: Write> Observer for Logger<W> {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        if s.k % self.every == 0
            && let Err(e) = self.push_row(s)
        {
            self.error = Some(e);
            return ControlFlow::Break(());
        }
        if s.k % 1000 == 0 {
            self.progress.set_position(s.k);
            if STOP.load(Ordering::Relaxed) {
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    }
}

/// `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub sbfc_version: &'static str,
    /// `completed`, `diverged` or `interrupted`.
    pub status: &'static str,
    /// End of the simulated window `[0, t_stop)` (s).
    pub t_stop: f64,
    pub divergence: Option<Divergence>,
    pub seed: u64,
    pub scenario_file: String,
    /// `I_min⁻¹` used by SBFC and whether it was computed (`auto`).
    pub i_min_inv: f64,
    pub i_min_auto: bool,
    pub phases: Vec<PhaseMetrics>,
    pub recoveries: Vec<Recovery>,
    pub cost: Cost,
    pub stability: StabilitySummary,
    pub scenario: Scenario,
}

/// The cost `J` of the configured window.
#[derive(Debug, Serialize)]
pub struct Cost {
    pub kind: sbfc::sim::metrics::CostKind,
    pub window: (f64, f64),
    pub value: f64,
}

/// Lemma 1 and eq. 45: the guaranteed and the measured rates.
#[derive(Debug, Serialize)]
pub struct StabilitySummary {
    #[serde(flatten)]
    pub measured: Stability,
    /// `Ψ1 = min(δ1, k1 σ1)`.
    pub psi1: Option<f64>,
    /// `Ψ2` with `λ̄_min` over all samples, and over unsaturated samples only.
    pub psi2_all: Option<f64>,
    pub psi2_unsaturated: Option<f64>,
    /// `Ψ2 / 2`, the rate `‖Q‖` is guaranteed to decay at (unsaturated `λ̄_min`).
    pub q_rate_guaranteed: Option<f64>,
}

/// What a run produced, for callers that go on (tables, reports).
pub struct RunResult {
    pub summary: Summary,
    /// The decimated time series (for overlaid figures).
    pub series: Series,
    pub elapsed_s: f64,
}

/// Runs `setup` and writes its outputs into `out`.
pub fn run(setup: &Setup, out: &Path, quiet: bool) -> Result<RunResult> {
    setup.visit(RunVisitor { setup, out, quiet })
}

struct RunVisitor<'a> {
    setup: &'a Setup,
    out: &'a Path,
    quiet: bool,
}

impl Visitor for RunVisitor<'_> {
    type Output = Result<RunResult>;

    fn visit<M: Manipulator + Clone, C: Tunable + Clone>(
        self,
        robot: &M,
        controller: &C,
    ) -> Result<RunResult> {
        run_with(self.setup, robot.clone(), controller, self.out, self.quiet)
    }
}

fn run_with<M: Manipulator, C: Controller>(
    setup: &Setup,
    robot: M,
    controller: &C,
    out: &Path,
    quiet: bool,
) -> Result<RunResult> {
    let plant = Plant {
        robot,
        actuators: setup.actuators.clone(),
        disturbance: setup.disturbance.clone(),
        entry: setup.entry,
    };
    let mut observers = ();
    simulate(
        setup,
        &plant,
        out,
        quiet,
        controller.signal_info(),
        |sim, obs| {
            let mut both = (&mut observers, obs);
            Ok((
                sim.run(controller, &mut both)?,
                setup.controller.sbfc_gains(),
            ))
        },
    )
}

/// Simulates through `drive` (a plain run, or online tuning that switches gains) with the
/// time-series logger and the metrics recorder attached, then writes every output. `drive`
/// returns how the run ended and the SBFC gains the rates of eq. 45 are reported for (the
/// scenario's; online tuning: those driving at the end), if any.
pub fn simulate<M: Manipulator>(
    setup: &Setup,
    plant: &Plant<M>,
    out: &Path,
    quiet: bool,
    signals: &[sbfc::control::Signal],
    drive: impl FnOnce(&mut Simulator<'_, M>, &mut dyn Observer) -> Result<(Outcome, Option<SbfcGains>)>,
) -> Result<RunResult> {
    let task = &setup.task;
    let n = plant.robot.dof();
    let steps = task.steps();
    let mut dir = OutputDir::create(out)?;

    let names = column_names(n, signals);
    let mut csv = dir.writer("timeseries.csv")?;
    writeln!(csv, "{}", names.join(","))?;
    let progress = if quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(steps);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} simulating [{bar:40}] {percent:>3}% ({eta} left)",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    };
    let mut logger = Logger {
        every: u64::from(setup.decimate),
        csv,
        series: Series {
            names,
            rows: Vec::new(),
        },
        row: Vec::new(),
        line: String::new(),
        progress: progress.clone(),
        error: None,
    };
    let mut recorder = Recorder::new(n, task.dt, steps as usize, signals);

    let started = Instant::now();
    let (outcome, gains) = {
        let mut observers = (&mut recorder, &mut logger);
        let mut sim = Simulator::new(plant, task)?;
        drive(&mut sim, &mut observers)?
    };
    let elapsed_s = started.elapsed().as_secs_f64();
    progress.finish_and_clear();
    if let Some(e) = logger.error.take() {
        return Err(e).context("cannot write timeseries.csv");
    }
    logger.csv.flush().context("cannot write timeseries.csv")?;

    let summary = summarize(setup, &recorder, outcome, gains.as_ref());
    let json = serde_json::to_string_pretty(&summary)? + "\n";
    dir.write("summary.json", json.as_bytes())?;
    let timing = serde_json::json!({
        "wall_time_s": elapsed_s,
        "steps": outcome.samples(),
        "ns_per_step": elapsed_s * 1e9 / outcome.samples().max(1) as f64,
    });
    dir.write("timing.json", format!("{timing:#}\n").as_bytes())?;
    if setup.plots {
        crate::figures::write_all(&mut dir, setup, &logger.series)?;
    }
    dir.commit()?;
    Ok(RunResult {
        summary,
        series: logger.series,
        elapsed_s,
    })
}

fn summarize(
    setup: &Setup,
    recorder: &Recorder,
    outcome: Outcome,
    gains: Option<&SbfcGains>,
) -> Summary {
    let task = &setup.task;
    let phases: Vec<PhaseMetrics> = setup
        .phases
        .iter()
        .filter_map(|p| recorder.phase(p, setup.band, setup.cost))
        .collect();
    let healthy = phases.first().map_or(0.0, |p| p.tracking_error);
    // Faults that start after the end of the simulated window have nothing to recover from.
    let t_stop = task.time(outcome.samples());
    let onsets: Vec<(usize, f64)> = setup
        .onsets
        .iter()
        .copied()
        .filter(|&(_, start)| start < t_stop)
        .collect();
    let recoveries = recorder.recoveries(&onsets, (2.0 * healthy).max(1e-4));
    let measured = recorder.stability(setup.phases.first());
    let psi = |l: Option<f64>| Some(gains?.psi2(l?));
    let stability = StabilitySummary {
        psi1: gains.map(|g| g.psi1()),
        psi2_all: psi(measured.lambda_bar_min),
        psi2_unsaturated: psi(measured.lambda_bar_min_unsaturated),
        q_rate_guaranteed: psi(measured.lambda_bar_min_unsaturated).map(|p| p / 2.0),
        measured,
    };
    let (status, divergence) = match outcome {
        Outcome::Completed { .. } => ("completed", None),
        Outcome::Diverged(d) => ("diverged", Some(d)),
        Outcome::Interrupted { .. } => ("interrupted", None),
    };
    let (a, b) = setup.cost_window;
    Summary {
        sbfc_version: env!("CARGO_PKG_VERSION"),
        status,
        t_stop,
        divergence,
        seed: setup.scenario.seed,
        scenario_file: setup.file.display().to_string(),
        i_min_inv: setup.i_min_inv,
        i_min_auto: setup.i_min_auto,
        phases,
        recoveries,
        cost: Cost {
            kind: setup.cost,
            window: setup.cost_window,
            value: recorder.cost(setup.cost, a, b),
        },
        stability,
        scenario: setup.scenario.clone(),
    }
}

/// The per-phase table printed after a run.
pub fn table(summary: &Summary) -> String {
    let mut s = format!(
        "{:<14} {:>16} {:>18} {:>16} {:>12}\n",
        "phase", "tracking error", "tracking speed", "peak |S(T)|", "saturated"
    );
    for p in &summary.phases {
        let speed = p
            .tracking_speed
            .map_or("not settled".to_string(), |v| format!("{v:.4} s"));
        s += &format!(
            "{:<14} {:>12.6} rad {:>18} {:>12.2} N·m {:>11.2}%\n",
            p.name,
            p.tracking_error,
            speed,
            p.peak_torque,
            100.0 * p.saturated_fraction
        );
    }
    for r in &summary.recoveries {
        let t = r
            .recovery_time
            .map_or("not recovered".to_string(), |v| format!("{v:.4} s"));
        s += &format!(
            "fault on joint {} at {} s: recovery to {:.2e} rad: {}\n",
            r.joint + 1,
            r.start,
            r.threshold,
            t
        );
    }
    s += &format!(
        "cost J ({:?} of ē over [{}, {}) s) = {:.6}\n",
        summary.cost.kind, summary.cost.window.0, summary.cost.window.1, summary.cost.value
    );
    if let Some(d) = &summary.divergence {
        s += &format!("{d}\n");
    }
    s
}
