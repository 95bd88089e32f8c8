//! `sbfc reproduce cdc2024`: the paper's comparison (Section IV, Table I, Figs. 2–5) from one
//! command. SBFC is tuned with JAYA and each baseline with TLBO at the same evaluation budget on
//! the healthy window; every controller then runs through the whole fault schedule, for both
//! readings of the paper's `sin(t/4π)`. Every number of ours in the report is computed here.

use std::path::Path;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use crate::online_cmd;
use crate::output::OutputDir;
use crate::plot::{Band, Figure, HLine, LineStyle, Panel, Series as Line, VLine, png_bytes};
use crate::report::{Block, html, markdown};
use crate::run::{self, RunResult, STOP};
use crate::scenario;
use crate::tune_cmd::{self, Search};
use sbfc::autotune::{OnlineEvent, OnlineResult};
use sbfc::control::SbfcGains;

const SBFC_NAMES: [&str; 8] = SbfcGains::NAMES;

/// The scenario, built in so that `reproduce` works from any folder.
const CDC2024: &str = include_str!("../../../scenarios/cdc2024.toml");

/// Paper's Table I: (phase, tracking error, tracking speed) for SBFC, Humaloja SGES, Su FTS.
const PAPER: [(&str, [f64; 3], [f64; 3]); 3] = [
    ("healthy", [0.0009, 0.0025, 0.006], [0.13, 0.85, 0.7]),
    ("one_faulty", [0.0012, 0.0031, 0.0071], [1.1, 2.81, 2.2]),
    ("two_faulty", [0.0018, 0.0033, 0.0074], [1.22, 2.93, 2.35]),
];
const PAPER_STABILITY: [&str; 3] = ["UES", "SGES", "FTS"];

/// The two readings of ω (SPEC §4).
const READINGS: [(&str, &str, &str); 2] = [
    ("pi-over-4", "pi/4", "ω = π/4 rad/s"),
    ("one-over-4pi", "1/(4pi)", "ω = 1/(4π) rad/s"),
];

/// Command-line options.
pub struct Options {
    pub quick: bool,
    pub threads: Option<usize>,
    pub quiet: bool,
}

/// One controller of the comparison.
struct Contender {
    key: &'static str,
    label: &'static str,
    /// Column of the paper's Table I it corresponds to.
    paper: usize,
    /// Extra scenario overrides (controller kind, tuning algorithm).
    overrides: Vec<String>,
    tune: Tuning,
}

/// How a contender gets its gains.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Tuning {
    /// The scenario's (the paper's).
    Fixed,
    /// Episodic tuning on the healthy window, then a run.
    Episodic,
    /// Tuned while it runs.
    Online,
}

fn contenders() -> Vec<Contender> {
    vec![
        Contender {
            key: "sbfc-paper",
            label: "SBFC, paper's gains",
            paper: 0,
            overrides: vec![],
            tune: Tuning::Fixed,
        },
        Contender {
            key: "sbfc-tuned",
            label: "SBFC, tuned (JAYA)",
            paper: 0,
            overrides: vec!["tune.algorithm=\"jaya\"".into()],
            tune: Tuning::Episodic,
        },
        Contender {
            key: "sbfc-online",
            label: "SBFC, online (look-ahead JAYA from random gains)",
            paper: 0,
            overrides: vec![
                "tune.mode=\"online\"".into(),
                "tune.strategy=\"lookahead\"".into(),
                "tune.start=\"random\"".into(),
                "seed=1".into(),
            ],
            tune: Tuning::Online,
        },
        Contender {
            key: "humaloja2021-tuned",
            label: "humaloja2021 VDC, tuned (TLBO)",
            paper: 1,
            overrides: vec![
                "controller.kind=\"humaloja2021\"".into(),
                "tune.algorithm=\"tlbo\"".into(),
            ],
            tune: Tuning::Episodic,
        },
        Contender {
            key: "su2020-tuned",
            label: "su2020 stand-in (ISMC), tuned (TLBO)",
            paper: 2,
            overrides: vec![
                "controller.kind=\"su2020\"".into(),
                "tune.algorithm=\"tlbo\"".into(),
            ],
            tune: Tuning::Episodic,
        },
    ]
}

/// What one controller did under one reading.
struct Outcome {
    label: &'static str,
    paper: usize,
    run: RunResult,
    search: Option<Search>,
    /// Online tuning: its result and the figure of its cost and active gains (PNG).
    online: Option<(OnlineResult, Vec<u8>)>,
}

/// Budget and horizon: the full study, or a quick one for tests (< 2 min).
fn overrides(quick: bool, omega: &str) -> Vec<String> {
    let mut o = vec![format!("reference.omega=\"{omega}\"")];
    if quick {
        o.extend(
            [
                "simulation.duration=6",
                "faults[0].start=2",
                "faults[1].start=4",
                "phases[0].end=2",
                "phases[1].start=2",
                "phases[1].end=4",
                "phases[2].start=4",
                "phases[2].end=6",
                "metrics.cost_window=[0.0, 2.0]",
                "tune.episode=2",
                "tune.cost_window=[1.0, 2.0]",
                "tune.population=6",
                "tune.evaluations=30",
            ]
            .map(String::from),
        );
    } else {
        o.extend(["tune.population=20", "tune.evaluations=620"].map(String::from));
    }
    o
}

/// Runs the whole study into `out` and writes `report.md` and `report.html`.
pub fn reproduce(out: &Path, opts: &Options) -> Result<()> {
    let contenders = contenders();
    let stages = (READINGS.len() * contenders.len()) as u64;
    let progress = if opts.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(stages);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} reproduce: stage {pos}/{len} [{bar:30}] {msg} (about {eta} left)",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    };
    let hidden = ProgressBar::hidden();
    let mut all = Vec::new();
    for (key, omega, label) in READINGS {
        let mut outcomes = Vec::new();
        for c in &contenders {
            if STOP.load(std::sync::atomic::Ordering::Relaxed) {
                anyhow::bail!(
                    "interrupted; the runs finished so far are in {}",
                    out.display()
                );
            }
            let mut o = overrides(opts.quick, omega);
            o.extend(c.overrides.iter().cloned());
            let setup = scenario::parse(Path::new("scenarios/cdc2024.toml"), CDC2024, &o)?;
            let dir = out.join(key).join(c.key);
            let (run, search, online) = match (c.tune, &setup.tune.online) {
                (Tuning::Online, Some(online)) => {
                    progress.set_message(format!("{label}: {}", c.label));
                    let tune_opts = tune_cmd::TuneOptions {
                        threads: opts.threads,
                        quiet: true,
                        no_run: false,
                    };
                    let (run, result) = online_cmd::run(&setup, online, &dir, &tune_opts)
                        .with_context(|| format!("{label}: {}", c.label))?;
                    let names: Vec<&str> = setup.tune.bounds.iter().map(|b| b.0.as_str()).collect();
                    let curves = online_cmd::Curves::new(&result, setup.task.duration, names.len());
                    let mut figure = online_cmd::figure(&setup, &names, &result, &curves);
                    figure.title = format!("Fig. 3 (online): cost and active gains ({label})");
                    let png = png_bytes(&figure)?;
                    (run, None, Some((result, png)))
                }
                (tuning, _) => {
                    let (setup, search) = if tuning == Tuning::Episodic {
                        progress.set_message(format!("{label}: tuning {}", c.label));
                        let found = setup.visit(tune_cmd::SearchVisitor {
                            setup: &setup,
                            threads: opts.threads,
                            progress: &hidden,
                        })?;
                        (setup.with_gains(&found.result.best_x)?, Some(found))
                    } else {
                        (setup, None)
                    };
                    progress.set_message(format!("{label}: running {}", c.label));
                    let run = run::run(&setup, &dir, true)
                        .with_context(|| format!("{label}: {}", c.label))?;
                    (run, search, None)
                }
            };
            let outcome = Outcome {
                label: c.label,
                paper: c.paper,
                run,
                search,
                online,
            };
            progress.inc(1);
            outcomes.push(outcome);
        }
        all.push((key, label, outcomes));
    }
    progress.finish_and_clear();
    write_report(out, opts.quick, &all)
}

/// `digits` decimals, or three significant digits for small values (so 3e-5 is not "0.00000").
fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |v| {
        if v != 0.0 && v.abs() < 1e-3 {
            format!("{v:.2e}")
        } else {
            format!("{v:.digits$}")
        }
    })
}

fn write_report(out: &Path, quick: bool, all: &[(&str, &str, Vec<Outcome>)]) -> Result<()> {
    let mut blocks = vec![
        Block::Heading(
            1,
            "Table I and Figs. 2–5 of Heydari Shahna & Mattila (CDC 2024), reproduced by sbfc"
                .into(),
        ),
        Block::Paragraph(format!(
            "sbfc {} — {}. Every number in the \"ours\" columns was computed by this run; the \
             paper's values are copied from its Table I. SBFC is tuned with JAYA on the healthy \
             window; tuned baselines use TLBO at the same evaluation budget. The paper's \
             \"tracking speed\" is compared with our settling time; beside it, for the faulty \
             rows, our recovery time after each fault (SPEC §7). Note: the paper's 0.13 s is the \
             time at which its online JAYA found the best gains, not a settling time; from \
             q(0) = 0 the 80 N·m limit makes settling in 0.13 s impossible.",
            env!("CARGO_PKG_VERSION"),
            if quick {
                "QUICK run: shortened horizon (healthy 0–2 s, one faulty 2–4 s, two faulty 4–6 s) and a tiny tuning budget, for tests; the numbers are not the study's"
            } else {
                "full study: 30 s at 10 kHz, the cdc2024 fault schedule, 620 closed-loop evaluations per tuned controller"
            }
        )),
    ];
    let mut dir = OutputDir::create(out)?;
    for (key, label, outcomes) in all {
        blocks.push(Block::Heading(2, format!("Table I — {label}")));
        blocks.push(table_one(outcomes));
        blocks.extend(figures(&mut dir, key, label, outcomes)?);
        blocks.push(Block::Heading(3, format!("Gains — {label}")));
        blocks.extend(gains(outcomes));
        blocks.push(Block::Heading(3, format!("Rates of eq. 45 — {label}")));
        blocks.push(rates(outcomes));
    }
    blocks.push(Block::Heading(2, "Decisions".into()));
    blocks.push(Block::Code(
        include_str!("../../../docs/paper-notes.md").to_string(),
    ));
    for b in &blocks {
        if let Block::Figure { file, png, .. } = b {
            dir.write(file, png)?;
        }
    }
    dir.write("report.md", markdown(&blocks).as_bytes())?;
    dir.write(
        "report.html",
        html("sbfc: Table I reproduced", &blocks).as_bytes(),
    )?;
    dir.commit()?;
    Ok(())
}

/// Table I with the paper's value and ours side by side: per method of the paper, its column,
/// then each of our controllers of that method.
fn table_one(outcomes: &[Outcome]) -> Block {
    const METHOD: [&str; 3] = ["SBFC", "Humaloja 2021 (SGES)", "Su 2020 (FTS)"];
    let mut columns: Vec<(usize, Option<&Outcome>)> = Vec::new();
    for method in 0..3 {
        let ours: Vec<&Outcome> = outcomes.iter().filter(|o| o.paper == method).collect();
        if ours.is_empty() {
            continue;
        }
        columns.push((method, None));
        columns.extend(ours.into_iter().map(|o| (method, Some(o))));
    }
    let mut header = vec!["Actuators".to_string(), "Criterion".to_string()];
    for (method, o) in &columns {
        header.push(match o {
            None => format!("paper: {}", METHOD[*method]),
            Some(o) => format!("ours: {}", o.label),
        });
    }
    let mut rows = vec![];
    let mut stability = vec!["Generic".into(), "Stability".into()];
    for (method, o) in &columns {
        stability.push(
            match o.and_then(|o| o.run.summary.stability.psi2_unsaturated) {
                Some(p) => format!("{} (Ψ2 = {p:.3}/s unsat.)", PAPER_STABILITY[*method]),
                None => PAPER_STABILITY[*method].into(),
            },
        );
    }
    rows.push(stability);
    for (i, (phase, err, speed)) in PAPER.iter().enumerate() {
        let mut e_row = vec![phase.to_string(), "Tracking error (rad)".into()];
        let mut s_row = vec![phase.to_string(), "Tracking speed (s)".into()];
        for (method, o) in &columns {
            let Some(o) = o else {
                e_row.push(format!("{}", err[*method]));
                s_row.push(format!("{}", speed[*method]));
                continue;
            };
            let m = o.run.summary.phases.iter().find(|p| p.name == *phase);
            e_row.push(fmt(m.map(|m| m.tracking_error), 5));
            let settle = m.and_then(|m| m.tracking_speed);
            let mut cell = match (m, settle) {
                (None, _) => "—".to_string(),
                (Some(_), None) => "not settled".into(),
                (Some(_), Some(v)) => format!("settling {v:.3}"),
            };
            // Online tuning: when its final healthy gains were found (the paper's 0.13 s).
            if i == 0
                && let Some((r, _)) = &o.online
                && let Some((_, found)) = online_cmd::best_gains_found_at(r, &o.run.summary)
            {
                cell += &format!(
                    "; best gains found at {}",
                    found.map_or("0 (start)".into(), |t| format!("{t:.2}"))
                );
            }
            // The faults whose onset lies in this phase: our recovery times.
            if i > 0
                && let Some(m) = m
            {
                for r in &o.run.summary.recoveries {
                    if r.start >= m.start && r.start < m.end {
                        cell += &format!(
                            "; recovery j{} {}",
                            r.joint + 1,
                            r.recovery_time
                                .map_or("not recovered".into(), |v| format!("{v:.3}"))
                        );
                    }
                }
            }
            s_row.push(cell);
        }
        rows.push(e_row);
        rows.push(s_row);
    }
    Block::Table(header, rows)
}

/// Time window `[a, b)` of a run's decimated series.
fn window(run: &RunResult, column: &str, a: f64, b: f64) -> (Vec<f64>, Vec<f64>) {
    let t = run.series.column("t").unwrap_or_default();
    let y = run.series.column(column).unwrap_or_default();
    t.iter()
        .zip(&y)
        .filter(|(t, _)| **t >= a && **t < b)
        .map(|(t, y)| (*t, *y))
        .unzip()
}

fn e1_inf(run: &RunResult, n: usize) -> Vec<f64> {
    let cols: Vec<Vec<f64>> = (1..=n)
        .map(|i| run.series.column(&format!("e1_{i}")).unwrap_or_default())
        .collect();
    (0..cols[0].len())
        .map(|k| cols.iter().fold(0.0_f64, |m, c| m.max(c[k].abs())))
        .collect()
}

fn figures(
    _dir: &mut OutputDir,
    key: &str,
    label: &str,
    outcomes: &[Outcome],
) -> Result<Vec<Block>> {
    let mut blocks = Vec::new();
    let first = &outcomes[0].run;
    let scenario = &first.summary.scenario;
    let phases: Vec<(String, f64, f64)> = scenario
        .phases
        .iter()
        .map(|p| (p.name.clone(), p.start.0, p.end.0))
        .collect();
    let end = first.summary.t_stop;
    let healthy_end = phases.first().map_or(end, |p| p.2.min(end));
    let bands: Vec<Band> = phases
        .iter()
        .map(|(n, a, b)| Band::new(*a, b.min(end), n.clone()))
        .collect();
    let vlines: Vec<VLine> = scenario
        .faults
        .iter()
        .map(|f| VLine::new(f.start.0, format!("fault {}", f.joint)))
        .collect();
    let mut fig = |file: String, caption: String, figure: Figure| -> Result<()> {
        blocks.push(Block::Figure {
            png: png_bytes(&figure)?,
            file,
            caption,
        });
        Ok(())
    };

    // Fig. 2: the fault schedule.
    let (t, e1) = window(first, "epsilon1", 0.0, end);
    let (_, e2) = window(first, "epsilon2", 0.0, end);
    fig(
        format!("fig2_faults_{key}.png"),
        format!("Fig. 2 — actuator fault levels ε(t), {label}"),
        Figure {
            title: format!("Fig. 2: actuator faults ({label})"),
            panels: vec![Panel {
                title: "fault levels".into(),
                x_label: "t [s]".into(),
                y_label: "ε".into(),
                series: vec![
                    Line::new("ε1 (joint 1)", &t, &e1),
                    Line::new("ε2 (joint 2)", &t, &e2),
                ],
                bands: bands.clone(),
                vlines: vlines.clone(),
                y_range: Some((-0.02, 1.02)),
                ..Panel::default()
            }],
            columns: 1,
            panel_size: (900, 300),
        },
    )?;

    // Figs. 3 and 5: cost integrand ē and tracking error, healthy and faulty.
    for (number, what, a, b) in [
        (3, "healthy", 0.0, healthy_end),
        (5, "under faults", healthy_end, end),
    ] {
        if b <= a {
            continue;
        }
        let data: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = outcomes
            .iter()
            .map(|o| {
                let (t, ebar) = window(&o.run, "e_bar", a, b);
                let all_t = o.run.series.column("t").unwrap_or_default();
                let err = e1_inf(&o.run, 2);
                let err: Vec<f64> = all_t
                    .iter()
                    .zip(err)
                    .filter(|(t, _)| **t >= a && **t < b)
                    .map(|(_, e)| e)
                    .collect();
                (t, ebar, err)
            })
            .collect();
        let panel = |title: &str, y: &str, pick: usize| Panel {
            title: title.into(),
            x_label: "t [s]".into(),
            y_label: y.into(),
            series: outcomes
                .iter()
                .zip(&data)
                .map(|(o, d)| Line::new(o.label, &d.0, if pick == 0 { &d.1 } else { &d.2 }))
                .collect(),
            log_y: true,
            bands: bands.clone(),
            vlines: vlines.clone(),
            ..Panel::default()
        };
        fig(
            format!("fig{number}_{key}.png"),
            format!("Fig. {number} — (a) cost integrand ē and (b) tracking error, {what}, {label}"),
            Figure {
                title: format!("Fig. {number}: {what} ({label})"),
                panels: vec![
                    panel("(a) cost integrand ē = sqrt(‖e1‖² + ‖e2‖²)", "ē", 0),
                    panel("(b) tracking error ‖e1‖∞", "rad", 1),
                ],
                columns: 1,
                panel_size: (900, 300),
            },
        )?;
    }

    // Fig. 4: applied torques of every controller with the bounds.
    let torques: Vec<Vec<(Vec<f64>, Vec<f64>)>> = outcomes
        .iter()
        .map(|o| {
            (1..=2)
                .map(|j| window(&o.run, &format!("S{j}"), 0.0, end))
                .collect()
        })
        .collect();
    let bound = scenario_bound(first);
    let panels = (0..2)
        .map(|j| Panel {
            title: format!("joint {} applied torque S(T)", j + 1),
            x_label: "t [s]".into(),
            y_label: "N·m".into(),
            series: outcomes
                .iter()
                .zip(&torques)
                .map(|(o, d)| Line::new(o.label, &d[j].0, &d[j].1))
                .collect(),
            hlines: vec![
                HLine::new(bound.1, format!("{} N·m", bound.1)),
                HLine::new(bound.0, format!("{} N·m", bound.0)),
            ],
            bands: bands.clone(),
            vlines: vlines.clone(),
            y_range: Some((1.25 * bound.0, 1.25 * bound.1)),
            ..Panel::default()
        })
        .collect();
    fig(
        format!("fig4_torques_{key}.png"),
        format!("Fig. 4 — torques of healthy and faulty joints with the bounds, {label}"),
        Figure {
            title: format!("Fig. 4: torques ({label})"),
            panels,
            columns: 1,
            panel_size: (900, 300),
        },
    )?;

    // Tuning convergence.
    let conv: Vec<(&str, Vec<f64>, Vec<f64>)> = outcomes
        .iter()
        .filter_map(|o| {
            o.search.as_ref().map(|s| {
                let h = &s.result.history;
                (
                    o.label,
                    h.iter().map(|r| r.evaluations as f64).collect(),
                    h.iter().map(|r| r.best_cost).collect(),
                )
            })
        })
        .collect();
    if !conv.is_empty() {
        fig(
            format!("convergence_{key}.png"),
            format!("Tuning convergence: best cost J against evaluations, {label}"),
            Figure {
                title: format!("tuning convergence ({label})"),
                panels: vec![Panel {
                    title: "best J of the population".into(),
                    x_label: "closed-loop evaluations".into(),
                    y_label: "J".into(),
                    series: conv
                        .iter()
                        .map(|(l, x, y)| Line::new(*l, x, y).style(LineStyle::Solid))
                        .collect(),
                    log_y: true,
                    ..Panel::default()
                }],
                columns: 1,
                panel_size: (900, 320),
            },
        )?;
    }
    // Fig. 3's online counterpart: the tuner's measured cost and the active gains over time.
    for o in outcomes {
        if let Some((_, png)) = &o.online {
            blocks.push(Block::Figure {
                png: png.clone(),
                file: format!("fig3_online_{key}.png"),
                caption: format!(
                    "Fig. 3 (online) — {}: the real loop's measured cost J over 0.5 s windows, \
                     the incumbent's rollout cost at each update, and the active gains, {label}",
                    o.label
                ),
            });
        }
    }

    Ok(blocks)
}

fn scenario_bound(run: &RunResult) -> (f64, f64) {
    use crate::scenario::values::PerJoint;
    let a = &run.summary.scenario.actuators;
    let first = |p: &PerJoint| match p {
        PerJoint::All(v) => *v,
        PerJoint::Each(v) => v.first().copied().unwrap_or(0.0),
    };
    // The study's arm is a preset: ±80 N·m unless the scenario sets other bounds.
    (
        a.lower.as_ref().map_or(-80.0, first),
        a.upper.as_ref().map_or(80.0, first),
    )
}

fn gains(outcomes: &[Outcome]) -> Vec<Block> {
    let mut blocks = Vec::new();
    for o in outcomes {
        let c = &o.run.summary.scenario.controller;
        let table = match c.kind.as_str() {
            "humaloja2021" => toml::Value::try_from(c.humaloja2021),
            "su2020" => toml::Value::try_from(c.su2020),
            "computed_torque" => toml::Value::try_from(c.computed_torque),
            "pd_gravity" => toml::Value::try_from(c.pd_gravity),
            _ => toml::Value::try_from(c.gains),
        };
        let mut text = format!("{}: ", o.label);
        if let Ok(toml::Value::Table(t)) = table {
            text += &t
                .iter()
                .map(|(k, v)| format!("{k} = {:.4}", v.as_float().unwrap_or(f64::NAN)))
                .collect::<Vec<_>>()
                .join(", ");
        }
        if let Some(s) = &o.search {
            text += &format!(
                ". Tuned with {} evaluations ({} diverged): J = {:.3e} (default gains: {:.3e}).",
                s.result.evaluations, s.result.diverged, s.result.best_cost, s.start_cost
            );
        }
        if let Some((r, _)) = &o.online {
            let count = |f: fn(&OnlineEvent) -> bool| r.events.iter().filter(|e| f(e)).count();
            text = format!(
                "{}: gains driving at the end: {}. Tuned online from random gains (seed 1): {} \
                 updates, {} rollouts, {} switches, {} rests, {} re-arms (the real-time factor, \
                 a wall-clock measurement, is in the run's tune_timing.json).",
                o.label,
                r.final_gains
                    .iter()
                    .zip(SBFC_NAMES)
                    .map(|(v, n)| format!("{n} = {v:.4}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                r.history.len(),
                r.rollouts,
                r.switches.len() - 1,
                count(|e| matches!(e, OnlineEvent::Idle { .. })),
                count(|e| matches!(e, OnlineEvent::Rearm { .. })),
            );
        }
        blocks.push(Block::Paragraph(text));
    }
    blocks
}

fn rates(outcomes: &[Outcome]) -> Block {
    let header = [
        "controller",
        "Ψ1 (1/s)",
        "Ψ2, all samples",
        "Ψ2, unsaturated",
        "guaranteed ‖Q‖ rate Ψ2/2",
        "measured ‖Q‖ rate",
        "min φ̂ (Lemma 1)",
    ]
    .map(String::from)
    .to_vec();
    let rows = outcomes
        .iter()
        .map(|o| {
            let s = &o.run.summary.stability;
            let min_phi = s
                .measured
                .phi_hat_min
                .iter()
                .map(|(n, v)| format!("{n} {v:.2e}"))
                .collect::<Vec<_>>()
                .join(", ");
            vec![
                o.label.to_string(),
                fmt(s.psi1, 3),
                fmt(s.psi2_all, 5),
                fmt(s.psi2_unsaturated, 3),
                fmt(s.q_rate_guaranteed, 3),
                s.measured.decay.map_or(
                    "not measurable (saturated until ‖Q‖ settles)".into(),
                    |d| format!("{:.3} over [{:.3}, {:.3}) s", d.rate, d.from, d.to),
                ),
                min_phi,
            ]
        })
        .collect();
    Block::Table(header, rows)
}
