//! `[[phases]]` and `[metrics]` → what to measure ([`Evaluation`]), and `[output]`.

use sbfc::sim::Task;
use sbfc::sim::metrics::{Band, Phase};
use sbfc::sim::summary::Evaluation;

use super::{Context, samples_in};
use crate::ScenarioError;
use crate::file::{OutputSection, ScenarioFile};
use crate::setup::Robot;
use crate::values::AutoOr;

pub(crate) fn evaluation(
    cx: &Context<'_>,
    s: &ScenarioFile,
    task: &Task,
    robot: &Robot,
    onsets: Vec<(usize, f64)>,
) -> Result<Evaluation, ScenarioError> {
    let steps = task.steps();
    let mut phases: Vec<Phase> = Vec::new();
    for (i, p) in s.phases.iter().enumerate() {
        let section = format!("phases[{i}]");
        if p.end.0 <= p.start.0 {
            return Err(cx.fail(
                &section,
                "end",
                format!("expected end > start = {}, got {}", p.start.0, p.end.0),
            ));
        }
        if phases.iter().any(|q| q.name == p.name) {
            return Err(cx.fail(&section, "name", format!("\"{}\" is used twice", p.name)));
        }
        if samples_in(task.dt, steps, (p.start.0, p.end.0)) == 0 {
            cx.warn(
                &section,
                "start",
                format!(
                    "phase \"{}\" [{}, {}) s holds no sample of the run [0, {}) s: it is not \
                     measured",
                    p.name, p.start.0, p.end.0, task.duration
                ),
            );
        }
        phases.push(Phase {
            name: p.name.clone(),
            start: p.start.0,
            end: p.end.0,
        });
    }
    for (i, f) in s.faults.iter().enumerate() {
        if samples_in(task.dt, steps, (f.start.0, f64::INFINITY)) == 0 {
            cx.warn(
                &format!("faults[{i}]"),
                "start",
                format!(
                    "the fault starts at {} s, at or after the end of the run ({} s): the run \
                     does not test it",
                    f.start.0, task.duration
                ),
            );
        }
    }
    let m = &s.metrics;
    let cost_window = match m.cost_window {
        Some(w) => super::window(cx, "metrics", "cost_window", w)?,
        None => phases
            .first()
            .map_or((0.0, task.duration), |p| (p.start, p.end)),
    };
    if samples_in(task.dt, steps, cost_window) == 0 {
        let (a, b) = cost_window;
        let what = match (&m.cost_window, phases.first()) {
            (None, Some(p)) => format!(" (by default the first phase, \"{}\")", p.name),
            _ => String::new(),
        };
        return Err(cx.fail(
            "metrics",
            "cost_window",
            format!(
                "[{a}, {b}) s{what} holds no sample of the run [0, {}) s: J would be +∞; set a \
                 window inside the run",
                task.duration
            ),
        ));
    }
    let band = match m.band {
        AutoOr::Auto => Band::Relative {
            fraction: m.band_fraction.0,
            floor: m.band_floor.0,
        },
        AutoOr::Value(b) => Band::Absolute(b),
    };
    Ok(Evaluation {
        phases,
        onsets,
        band,
        cost: m.cost,
        cost_window,
        // The time at a limit counts against the robot's own position limits.
        per_joint: m
            .per_joint
            .then(|| Evaluation::position_limits(robot.joints())),
    })
}

pub(crate) fn output(cx: &Context<'_>, o: &OutputSection) -> Result<(), ScenarioError> {
    if o.decimate == 0 {
        return Err(cx.fail(
            "output",
            "decimate",
            "expected an integer ≥ 1 (write every n-th sample)",
        ));
    }
    Ok(())
}
