//! `sbfc compare SCENARIO --controllers sbfc,computed_torque,…`: run (and optionally tune)
//! several controllers on one scenario, any robot; write a comparison table and overlaid plots.

use std::path::Path;

use anyhow::{Result, bail};
use indicatif::{ProgressBar, ProgressStyle};

use sbfc::tune::Algorithm;
use sbfc_scenario::{ControllerKind, Scenario};

use crate::output::OutputDir;
use crate::plot::{Band, Figure, Panel, Series as Line, VLine, render_png, render_svg};
use crate::report::{Block, html, markdown};
use crate::study::{Contender, Outcome, Tuning, run_contender};

/// Command-line options.
pub struct Options {
    pub controllers: Vec<String>,
    /// Tune each controller first (JAYA for SBFC, TLBO for the others, equal budgets).
    pub tune: bool,
    pub threads: Option<usize>,
    pub quiet: bool,
}

/// Runs the comparison of `scenario`'s controllers into `out`.
pub fn compare(scenario: &Scenario, out: &Path, opts: &Options) -> Result<()> {
    // Every controller, validated for this robot before any long work (e.g. VDC on a URDF arm).
    let mut contenders = Vec::new();
    for name in &opts.controllers {
        let kind: ControllerKind = match name.parse() {
            Ok(k) => k,
            Err(_) => bail!(
                "unknown controller \"{name}\": expected some of {:?}",
                ControllerKind::ALL
                    .iter()
                    .map(|k| k.name())
                    .collect::<Vec<_>>()
            ),
        };
        let algorithm = match kind {
            ControllerKind::Sbfc => Algorithm::Jaya,
            _ => Algorithm::Tlbo,
        };
        let mut s = scenario.clone();
        s.set_controller(kind)?.set_algorithm(algorithm)?;
        contenders.push(Contender {
            key: name.clone(),
            label: name.clone(),
            scenario: s,
            tuning: if opts.tune {
                Tuning::Episodic
            } else {
                Tuning::Fixed
            },
        });
    }
    let progress = if opts.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(contenders.len() as u64);
        bar.set_style(
            ProgressStyle::with_template("{spinner} compare: {pos}/{len} [{bar:30}] {msg}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar
    };
    let mut entries = Vec::new();
    for c in contenders {
        let dir = out.join(&c.key);
        entries.push(run_contender(c, &dir, opts.threads, &|m| {
            progress.set_message(m)
        })?);
        progress.inc(1);
    }
    progress.finish_and_clear();
    write(out, scenario, &entries)?;
    if !opts.quiet {
        print!("{}", markdown(&[table(&entries)]));
        println!("comparison: {}", out.join("compare.md").display());
    }
    Ok(())
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| format!("{v:.5}"))
}

/// One row per controller and phase.
fn table(entries: &[Outcome]) -> Block {
    let header = [
        "controller",
        "phase",
        "tracking error (rad)",
        "tracking speed (s)",
        "RMS ‖e1‖ (rad)",
        "peak |S(T)| (N·m)",
        "saturated",
        "cost J",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for e in entries {
        for p in &e.run.summary().phases {
            rows.push(vec![
                e.key.clone(),
                p.name.clone(),
                format!("{:.5}", p.tracking_error),
                p.tracking_speed
                    .map_or("not settled".into(), |v| format!("{v:.3}")),
                format!("{:.5}", p.rms_e1),
                format!("{:.2}", p.peak_torque),
                format!("{:.2} %", 100.0 * p.saturated_fraction),
                fmt(Some(p.cost)),
            ]);
        }
    }
    Block::Table(header, rows)
}

fn write(out: &Path, scenario: &Scenario, entries: &[Outcome]) -> Result<()> {
    let mut dir = OutputDir::create(out)?;
    let setup = scenario.setup();
    let n = setup.robot.dof();
    let mut blocks = vec![
        Block::Heading(1, format!("Comparison: {}", scenario.name())),
        Block::Paragraph(format!(
            "Scenario {} ({} joints, {} s). Every number was computed by this run.{}",
            scenario.path().display(),
            n,
            setup.task.duration,
            if entries.iter().any(|e| e.search.is_some()) {
                " Each controller was tuned first on the scenario's [tune] window (JAYA for \
                 SBFC, TLBO for the others, the same evaluation budget)."
            } else {
                ""
            }
        )),
        table(entries),
    ];
    for e in entries {
        if let Some(s) = &e.search {
            blocks.push(Block::Paragraph(format!(
                "{}: tuned with {} evaluations ({} diverged): J = {:.6} (default gains {:.6}).",
                e.key, s.result.evaluations, s.result.diverged, s.result.best_cost, s.start_cost
            )));
        }
    }
    let bands: Vec<Band> = setup
        .evaluation
        .phases
        .iter()
        .map(|p| Band::new(p.start, p.end.min(setup.task.duration), p.name.clone()))
        .collect();
    let vlines: Vec<VLine> = setup
        .evaluation
        .onsets
        .iter()
        .map(|&(j, t)| VLine::new(t, format!("fault {}", j + 1)))
        .collect();
    let data: Vec<(Vec<f64>, Vec<f64>)> = entries
        .iter()
        .map(|e| {
            let s = &e.run.series;
            let t = s.column("t").unwrap_or_default();
            let cols: Vec<Vec<f64>> = (1..=n)
                .map(|i| s.column(&format!("e1_{i}")).unwrap_or_default())
                .collect();
            let err = (0..t.len())
                .map(|k| cols.iter().fold(0.0_f64, |m, c| m.max(c[k].abs())))
                .collect();
            (t, err)
        })
        .collect();
    let fig = Figure {
        title: format!("{}: tracking error of each controller", scenario.name()),
        panels: vec![Panel {
            title: "‖e1‖∞".into(),
            x_label: "t [s]".into(),
            y_label: "rad".into(),
            series: entries
                .iter()
                .zip(&data)
                .map(|(e, d)| Line::new(e.key.clone(), &d.0, &d.1))
                .collect(),
            log_y: true,
            bands,
            vlines,
            ..Panel::default()
        }],
        columns: 1,
        panel_size: (1000, 380),
    };
    render_png(&fig, &dir.path("compare_tracking_error.png"))?;
    render_svg(&fig, &dir.path("compare_tracking_error.svg"))?;
    blocks.push(Block::Paragraph(
        "![tracking error](compare_tracking_error.png)".into(),
    ));
    let json: Vec<serde_json::Value> = entries
        .iter()
        .map(|e| {
            serde_json::json!({
                "controller": e.key,
                "phases": e.run.summary().phases,
                "recoveries": e.run.summary().recoveries,
                "gains": e.scenario.file().controller,
                "tuned": e.search.as_ref().map(|s| serde_json::json!({
                    "evaluations": s.result.evaluations,
                    "best_cost": s.result.best_cost,
                    "start_cost": s.start_cost,
                })),
            })
        })
        .collect();
    dir.write(
        "compare.json",
        format!("{:#}\n", serde_json::Value::Array(json)).as_bytes(),
    )?;
    dir.write("compare.md", markdown(&blocks).as_bytes())?;
    dir.write("compare.html", html("sbfc compare", &blocks).as_bytes())?;
    dir.commit()?;
    Ok(())
}
