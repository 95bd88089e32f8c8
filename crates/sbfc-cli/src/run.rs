//! `sbfc run`: one closed-loop simulation of a scenario, with its time series, summary, plots
//! and a table on stdout. [`Outputs`] is the part every command that runs a loop shares (a
//! plain run, online tuning): the time-series writer, the progress bar, Ctrl-C, and the files
//! written once the run has ended.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::ProgressBar;

use sbfc::sim::metrics::{CostKind, JointMetrics};
use sbfc::sim::summary::Summary;
use sbfc::sim::{Observer, Sample};
use sbfc_scenario::{Report, Scenario, TimeSeries};

use crate::output::OutputDir;
use crate::progress::{self, Span};

/// Set by Ctrl-C: runs stop after the current sample and keep what they computed.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Writes every `every`-th sample to the CSV, keeps it for the plots, drives the progress bar
/// and stops on Ctrl-C.
struct Logger {
    every: u64,
    csv: BufWriter<File>,
    series: TimeSeries,
    row: Vec<f64>,
    line: String,
    progress: ProgressBar,
    /// In a study: the run's stretch of the study's bar, in samples.
    span: Option<Span>,
    error: Option<std::io::Error>,
}

impl Logger {
    fn push_row(&mut self, s: &Sample<'_>) -> std::io::Result<()> {
        use std::fmt::Write as _;
        sbfc_scenario::row(s, &mut self.row);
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

impl Observer for Logger {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        if s.k.is_multiple_of(self.every)
            && let Err(e) = self.push_row(s)
        {
            self.error = Some(e);
            return ControlFlow::Break(());
        }
        if s.k.is_multiple_of(1000) {
            match &self.span {
                Some(span) => span.set(s.k),
                None => self.progress.set_position(s.k),
            }
            if STOP.load(Ordering::Relaxed) {
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    }
}

/// What a run produced, for callers that go on (tables, reports).
pub struct RunResult {
    pub report: Report,
    /// The decimated time series (for overlaid figures).
    pub series: TimeSeries,
    pub elapsed_s: f64,
}

impl RunResult {
    /// The run's summary.
    pub fn summary(&self) -> &Summary {
        &self.report.summary
    }
}

/// The outputs of one run being written: the folder, the time-series logger (an
/// [`Observer`] to attach to the loop), and the clock.
pub struct Outputs {
    dir: OutputDir,
    logger: Logger,
    started: Instant,
}

impl Outputs {
    /// Starts the outputs of a run of `scenario` in `out`: its progress in `span` (a study's
    /// bar) if given, else on its own bar unless `quiet`.
    pub fn begin_in(
        scenario: &Scenario,
        out: &Path,
        quiet: bool,
        span: Option<Span>,
    ) -> Result<Self> {
        let setup = scenario.setup();
        let steps = setup.task.steps();
        let mut dir = OutputDir::create(out, "summary.json")?;
        let series = TimeSeries::new(setup.robot.dof(), setup.signals(), setup.decimate);
        let mut csv = dir.writer("timeseries.csv")?;
        writeln!(csv, "{}", series.names.join(","))?;
        let template = "{spinner} simulating [{bar:40}] {percent:>3}% ({eta} left)";
        let progress = progress::bar(quiet || span.is_some(), steps, template);
        Ok(Self {
            dir,
            logger: Logger {
                every: u64::from(setup.decimate),
                csv,
                series,
                row: Vec::new(),
                line: String::new(),
                progress,
                span,
                error: None,
            },
            started: Instant::now(),
        })
    }

    /// The observer that writes the time series.
    pub fn observer(&mut self) -> &mut dyn Observer {
        &mut self.logger
    }

    /// Writes `summary.json`, `timing.json` and the plots of the run that ended with `report`.
    pub fn finish(self, scenario: &Scenario, report: Report) -> Result<RunResult> {
        let Self {
            mut dir,
            mut logger,
            started,
        } = self;
        let elapsed_s = started.elapsed().as_secs_f64();
        logger.progress.finish_and_clear();
        if let Some(span) = &logger.span {
            span.finish();
        }
        if let Some(e) = logger.error.take() {
            return Err(e).context("cannot write timeseries.csv");
        }
        logger.csv.flush().context("cannot write timeseries.csv")?;
        dir.write_json("summary.json", &scenario.summary_record(&report.summary))?;
        let samples = report.outcome.samples();
        let timing = serde_json::json!({
            "wall_time_s": elapsed_s,
            "steps": samples,
            "ns_per_step": elapsed_s * 1e9 / samples.max(1) as f64,
        });
        dir.write_json("timing.json", &timing)?;
        if scenario.setup().plots {
            crate::figures::write_all(&mut dir, scenario, &logger.series)?;
            let setup = scenario.setup();
            let limits = setup.actuators.limits();
            let page =
                crate::animation::page(scenario.name(), &setup.robot, limits, &logger.series);
            dir.write("animation.html", page.as_bytes())?;
        }
        let page = crate::run_page::page(scenario, &report.summary, |f| dir.will_write(f));
        dir.write("index.html", page.as_bytes())?;
        dir.commit()?;
        Ok(RunResult {
            report,
            series: logger.series,
            elapsed_s,
        })
    }
}

/// Runs `scenario` and writes its outputs into `out`.
pub fn run(scenario: &Scenario, out: &Path, quiet: bool) -> Result<RunResult> {
    run_in(scenario, out, quiet, None)
}

/// As [`run`], the progress shown in `span` (a study's bar) if given.
pub fn run_in(
    scenario: &Scenario,
    out: &Path,
    quiet: bool,
    span: Option<Span>,
) -> Result<RunResult> {
    let mut outputs = Outputs::begin_in(scenario, out, quiet, span)?;
    let report = scenario.run_with(outputs.observer())?;
    outputs.finish(scenario, report)
}

/// The per-joint figures of each phase and of the whole run (`[metrics] per_joint`,
/// docs/metrics.md, "Per joint"), joints counted from 1; empty without them.
fn joint_table(summary: &Summary) -> String {
    let blocks: Vec<(&str, &JointMetrics)> = summary
        .phases
        .iter()
        .filter_map(|p| Some((p.name.as_str(), p.joints.as_ref()?)))
        .chain(summary.joints.as_ref().map(|m| ("whole run", m)))
        .collect();
    if blocks.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "{:<14} {:>5} {:>16} {:>16} {:>16} {:>14} {:>12} {:>10}\n",
        "per joint", "joint", "RMS e1", "max |e1|", "RMS S", "energy", "at limit", "saturated"
    );
    for (name, m) in blocks {
        for j in 0..m.rms_e1.len() {
            let at_limit = m.time_at_limit[j].map_or("–".to_string(), |t| format!("{t:.4} s"));
            s += &format!(
                "{:<14} {:>5} {:>12.6} rad {:>12.6} rad {:>12.3} N·m {:>12.4} J {:>12} {:>10}\n",
                name,
                j + 1,
                m.rms_e1[j],
                m.max_e1[j],
                m.rms_torque[j],
                m.energy[j],
                at_limit,
                m.saturated_samples[j]
            );
        }
    }
    s
}

/// The per-phase table printed after a run.
pub fn table(summary: &Summary) -> String {
    let mut s = format!(
        "{:<14} {:>16} {:>18} {:>16} {:>12}\n",
        "phase", "tracking error", "tracking speed", "peak |S(T)|", "saturated"
    );
    for p in &summary.phases {
        s += &format!(
            "{:<14} {:>12.6} rad {:>18} {:>12.2} N·m {:>11.2}%\n",
            p.name,
            p.tracking_error,
            seconds_or(p.tracking_speed, "not settled"),
            p.peak_torque,
            100.0 * p.saturated_fraction
        );
    }
    s += &joint_table(summary);
    use sbfc::sim::summary::TRACKED_MAX;
    let healthy = summary.phases.first().map_or(0.0, |p| p.tracking_error);
    let unrecovered = if healthy <= TRACKED_MAX {
        "not recovered".to_string()
    } else {
        format!(
            "not recovered (the arm never tracked: {} error {healthy:.3} rad > {TRACKED_MAX})",
            summary.phases[0].name
        )
    };
    for r in &summary.recoveries {
        s += &format!(
            "fault on joint {} at {} s: recovery to {:.2e} rad: {}\n",
            r.joint + 1,
            r.start,
            r.threshold,
            seconds_or(r.recovery_time, &unrecovered)
        );
    }
    s += &format!(
        "{} = {:.6}\n",
        cost_label(summary.cost.kind, summary.cost.window),
        summary.cost.value
    );
    if let Some(d) = &summary.divergence {
        s += &format!("{d}\n");
    }
    s
}

/// The one way a cost is named in every printout: `cost J (RMS of ē over [2, 10) s)`, its
/// window always given (docs/tuning.md, "One cost per run").
pub fn cost_label(kind: CostKind, window: (f64, f64)) -> String {
    format!("cost J ({kind} of ē over [{}, {}) s)", window.0, window.1)
}

/// A time of the table (`0.1234 s`), or `missing` when the run never reached it.
fn seconds_or(v: Option<f64>, missing: &str) -> String {
    v.map_or(missing.to_string(), |v| format!("{v:.4} s"))
}
