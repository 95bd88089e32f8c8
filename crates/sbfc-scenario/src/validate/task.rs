//! `[initial]` and `[simulation]` → the task: initial state (inside the joint limits), step,
//! horizon, control period and divergence bounds.

use sbfc::reference::Reference;
use sbfc::sim::{StateBound, Task};

use super::Context;
use crate::ScenarioError;
use crate::file::ScenarioFile;
use crate::setup::Robot;

pub(crate) fn task(
    cx: &Context<'_>,
    s: &ScenarioFile,
    reference: Reference,
    robot: &Robot,
) -> Result<Task, ScenarioError> {
    let n = robot.dof();
    let q0 = match &s.initial.q {
        Some(v) => cx.per_joint("initial", "q", v, n)?,
        None => vec![0.0; n],
    };
    for (i, (q, j)) in q0.iter().zip(robot.joints()).enumerate() {
        if let Some((lo, hi)) = j.position
            && !(lo..=hi).contains(q)
        {
            return Err(cx.fail(
                "initial",
                "q",
                format!(
                    "joint {} (`{}`): q(0) = {q} is outside the position limits [{lo}, {hi}] \
                     of the URDF",
                    i + 1,
                    j.name
                ),
            ));
        }
    }
    let qd0 = match &s.initial.qd {
        Some(v) => cx.per_joint("initial", "qd", v, n)?,
        None => vec![0.0; n],
    };
    let sim = &s.simulation;
    if sim.control_every == 0 {
        return Err(cx.fail(
            "simulation",
            "control_every",
            "expected an integer ≥ 1 (steps per control sample)",
        ));
    }
    // A run of no step has nothing to measure: every metric would be empty (J = inf).
    if (sim.duration.0 / sim.dt.0).round() < 1.0 {
        return Err(cx.fail(
            "simulation",
            "duration",
            format!(
                "expected a run of at least one step (dt = {} s), got {} s",
                sim.dt.0, sim.duration.0
            ),
        ));
    }
    Ok(Task {
        reference,
        q0,
        qd0,
        dt: sim.dt.0,
        duration: sim.duration.0,
        control_every: sim.control_every,
        bound: StateBound {
            q: sim.max_q.0,
            qd: sim.max_qd.0,
        },
        sensors: super::sensors::sensors(cx, s, robot)?,
        timing: super::sensors::timing(cx, s)?,
    })
}
