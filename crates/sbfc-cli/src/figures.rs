//! The plots of a run, each as PNG and SVG: joint positions against the reference, the tracking
//! error on a log axis, torques with their bounds, the fault levels ε(t) (the paper's Fig. 2)
//! and the adaptive estimates φ̂.

use anyhow::Result;

use crate::output::OutputDir;
use crate::plot::{
    Band, Figure, HLine, LineStyle, Panel, Series as Line, VLine, render_png, render_svg,
};
use sbfc_scenario::{Scenario, TimeSeries as Series};

/// Phases as shaded bands and fault onsets as vertical lines, shared by every time plot.
struct Marks {
    bands: Vec<Band>,
    vlines: Vec<VLine>,
}

impl Marks {
    fn new(scenario: &Scenario) -> Self {
        let setup = scenario.setup();
        Self {
            bands: setup
                .evaluation
                .phases
                .iter()
                .map(|p| Band::new(p.start, p.end.min(setup.task.duration), &p.name))
                .collect(),
            vlines: setup
                .evaluation
                .onsets
                .iter()
                .map(|&(j, t)| VLine::new(t, format!("fault {}", j + 1)))
                .collect(),
        }
    }

    fn panel<'a>(&self, title: String, y_label: &str, series: Vec<Line<'a>>) -> Panel<'a> {
        Panel {
            title,
            x_label: "t [s]".into(),
            y_label: y_label.into(),
            series,
            bands: self.bands.clone(),
            vlines: self.vlines.clone(),
            ..Panel::default()
        }
    }
}

/// Writes one figure as `stem.png` and `stem.svg` through the output folder.
fn save(dir: &mut OutputDir, fig: &Figure, stem: &str) -> Result<()> {
    render_png(fig, &dir.path(&format!("{stem}.png")))?;
    render_svg(fig, &dir.path(&format!("{stem}.svg")))
}

/// A figure of one panel per joint, in a grid of two columns beyond three joints.
fn grid<'a>(title: &str, panels: Vec<Panel<'a>>) -> Figure<'a> {
    let columns = if panels.len() > 3 { 2 } else { 1 };
    Figure {
        title: title.into(),
        panels,
        columns,
        panel_size: (900, 300),
    }
}

/// Every figure of a run.
pub fn write_all(dir: &mut OutputDir, scenario: &Scenario, series: &Series) -> Result<()> {
    let setup = scenario.setup();
    let n = setup.robot.dof();
    let col = |name: &str| series.column(name).unwrap_or_default();
    let t = col("t");
    let marks = Marks::new(scenario);
    let joint =
        |prefix: &str| -> Vec<Vec<f64>> { (1..=n).map(|i| col(&format!("{prefix}{i}"))).collect() };
    let name = scenario.name();
    // Panel titles: "joint 2", with the robot's own name when it has one ("panda_joint2").
    let names = setup.robot.joint_names();
    let title = |i: usize| match names.get(i) {
        Some(n) if *n != format!("joint{}", i + 1) => format!("joint {} ({n})", i + 1),
        _ => format!("joint {}", i + 1),
    };

    // Joint positions against the reference.
    let (q, q_d) = (joint("q"), joint("q_d"));
    let panels = (0..n)
        .map(|i| {
            marks.panel(
                title(i),
                "q [rad]",
                vec![
                    Line::new("q_d (reference)", &t, &q_d[i])
                        .style(LineStyle::Dashed)
                        .color(6),
                    Line::new("q", &t, &q[i]).color(0),
                ],
            )
        })
        .collect();
    save(
        dir,
        &grid(&format!("{name}: joint positions"), panels),
        "joints",
    )?;

    // Tracking error ‖e1‖∞ on a log axis.
    let e1 = joint("e1_");
    let e1_inf: Vec<f64> = (0..t.len())
        .map(|k| e1.iter().fold(0.0_f64, |m, e| m.max(e[k].abs())))
        .collect();
    let mut panel = marks.panel(
        "tracking error".into(),
        "‖e1‖∞ [rad]",
        vec![Line::new("‖e1‖∞", &t, &e1_inf).color(1)],
    );
    panel.log_y = true;
    save(
        dir,
        &grid(&format!("{name}: tracking error"), vec![panel]),
        "tracking_error",
    )?;

    // Torques with the bounds: applied S(T), and the commanded T_c clipped to the view.
    let (s, tc) = (joint("S"), joint("Tc"));
    let limits = setup.actuators.limits();
    let panels = (0..n)
        .map(|i| {
            let (lo, hi) = (limits[i].lower, limits[i].upper);
            let margin = 0.25 * (hi - lo);
            let mut p = marks.panel(
                title(i),
                "torque [N·m]",
                vec![
                    Line::new("T_c (commanded)", &t, &tc[i])
                        .style(LineStyle::Dotted)
                        .color(5),
                    Line::new("S(T) (applied)", &t, &s[i]).color(0),
                ],
            );
            p.hlines = vec![
                HLine::new(hi, format!("upper {hi} N·m")),
                HLine::new(lo, format!("lower {lo} N·m")),
            ];
            p.y_range = Some((lo - margin, hi + margin));
            p
        })
        .collect();
    save(dir, &grid(&format!("{name}: torques"), panels), "torques")?;

    // Fault levels ε(t) (Fig. 2).
    // Only the joints with fault events (all of them if none has): with 6–7 joints, lines at
    // ε = 0 would hide each other and crowd the legend.
    let eps = joint("epsilon");
    let mut faulty: Vec<usize> = setup.evaluation.onsets.iter().map(|&(j, _)| j).collect();
    faulty.sort_unstable();
    faulty.dedup();
    if faulty.is_empty() {
        faulty = (0..n).collect();
    }
    let lines = faulty
        .iter()
        .map(|&i| {
            let label = match names.get(i) {
                Some(n) if *n != format!("joint{}", i + 1) => format!("ε{} ({n})", i + 1),
                _ => format!("ε{} (joint {})", i + 1, i + 1),
            };
            Line::new(label, &t, &eps[i]).color(i)
        })
        .collect();
    let mut panel = marks.panel("actuator faults".into(), "ε", lines);
    panel.y_range = Some((-0.02, 1.02));
    save(
        dir,
        &grid(&format!("{name}: fault levels"), vec![panel]),
        "faults",
    )?;

    // Adaptive estimates φ̂ (SBFC only).
    let phi: Vec<(String, Vec<f64>)> = series
        .names
        .iter()
        .filter(|c| c.starts_with("phi_hat"))
        .map(|c| (c.replace("phi_hat", "φ̂"), col(c)))
        .collect();
    if !phi.is_empty() {
        let lines = phi
            .iter()
            .map(|(label, y)| Line::new(label, &t, y))
            .collect();
        let mut panel = marks.panel("adaptive laws (eq. 21, 212)".into(), "φ̂", lines);
        panel.log_y = true;
        save(
            dir,
            &grid(&format!("{name}: adaptive estimates"), vec![panel]),
            "adaptation",
        )?;
    }
    Ok(())
}
