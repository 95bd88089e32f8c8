//! The report's figures: Fig. 2 (fault levels), Figs. 3 and 5 (cost integrand and tracking
//! error, healthy and faulty), Fig. 4 (torques), the tuning convergence, and Fig. 3's online
//! counterpart.

use anyhow::Result;

use sbfc_scenario::values::PerJoint;

use super::Study;
use crate::plot::{Band, Figure, HLine, LineStyle, Panel, Series as Line, VLine, png_bytes};
use crate::report::Block;
use crate::run::RunResult;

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

pub(super) fn figures(key: &str, label: &str, studies: &[Study]) -> Result<Vec<Block>> {
    let mut blocks = Vec::new();
    let outcomes: Vec<&crate::study::Outcome> = studies.iter().map(|s| &s.outcome).collect();
    let first = &outcomes[0].run;
    let scenario = outcomes[0].scenario.file();
    let phases: Vec<(String, f64, f64)> = scenario
        .phases
        .iter()
        .map(|p| (p.name.clone(), p.start.0, p.end.0))
        .collect();
    let end = first.summary().t_stop;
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
                .map(|(o, d)| Line::new(o.label.clone(), &d.0, if pick == 0 { &d.1 } else { &d.2 }))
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
    let bound = scenario_bound(outcomes[0]);
    let panels = (0..2)
        .map(|j| Panel {
            title: format!("joint {} applied torque S(T)", j + 1),
            x_label: "t [s]".into(),
            y_label: "N·m".into(),
            series: outcomes
                .iter()
                .zip(&torques)
                .map(|(o, d)| Line::new(o.label.clone(), &d[j].0, &d[j].1))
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
                    o.label.as_str(),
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
    for study in studies {
        let o = &study.outcome;
        if let Some(png) = &study.online_figure {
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

fn scenario_bound(o: &crate::study::Outcome) -> (f64, f64) {
    let a = &o.scenario.file().actuators;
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
