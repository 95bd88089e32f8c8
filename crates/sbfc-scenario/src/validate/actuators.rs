//! `[actuators]` and `[[faults]]` → the actuators: torque bounds (as written, else ±80 N·m for
//! the presets or ± the URDF effort limits) and each joint's fault events (eq. 3–4).

use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};

use super::Context;
use crate::ScenarioError;
use crate::file::ScenarioFile;
use crate::setup::Robot;
use crate::values::{JointRef, PerJoint};

/// Default torque bound of the presets (N·m): the paper's ±80 N·m.
const PRESET_TORQUE_BOUND: f64 = 80.0;

/// The validated actuators.
pub(crate) struct Validated {
    pub actuators: Actuators,
    /// The fault onsets `(joint, start)`, by time.
    pub onsets: Vec<Onset>,
    /// The torque bounds in use, lower and upper (one number when every joint has the same).
    pub bounds: (PerJoint, PerJoint),
}

pub(crate) fn actuators(
    cx: &Context<'_>,
    s: &ScenarioFile,
    robot: &Robot,
) -> Result<Validated, ScenarioError> {
    let n = robot.dof();
    let defaults = match robot {
        Robot::TwoLink(_) => Ok(vec![
            TorqueLimit::symmetric(PRESET_TORQUE_BOUND).unwrap();
            n
        ]),
        Robot::Chain(c) => TorqueLimit::from_effort_limits(sbfc::dynamics::Manipulator::joints(c)),
    };
    let bound = |key: &str, v: &Option<PerJoint>, pick: fn(&TorqueLimit) -> f64| match v {
        Some(v) => cx.per_joint("actuators", key, v, n),
        None => match &defaults {
            Ok(limits) => Ok(limits.iter().map(pick).collect()),
            Err(e) => Err(cx.fail(
                "actuators",
                key,
                format!("{e} in the URDF: set `actuators.lower` and `actuators.upper`"),
            )),
        },
    };
    let lower = bound("lower", &s.actuators.lower, |l| l.lower)?;
    let upper = bound("upper", &s.actuators.upper, |l| l.upper)?;
    let mut limits = Vec::with_capacity(n);
    for i in 0..n {
        limits.push(TorqueLimit::new(lower[i], upper[i]).map_err(|_| {
            cx.fail(
                "actuators",
                "upper",
                format!(
                    "joint {}: expected lower < upper, got [{}, {}] N·m",
                    i + 1,
                    lower[i],
                    upper[i]
                ),
            )
        })?);
    }
    let (faults, onsets) = faults(cx, s, robot)?;
    let actuators = Actuators::new(faults, limits).expect("one entry per joint");
    Ok(Validated {
        actuators,
        onsets,
        bounds: (compact(lower), compact(upper)),
    })
}

/// One number when every joint has the same value.
fn compact(v: Vec<f64>) -> PerJoint {
    match v.as_slice() {
        [first, rest @ ..] if rest.iter().all(|x| x == first) => PerJoint::All(*first),
        _ => PerJoint::Each(v),
    }
}

/// A fault onset: `(joint, start)`.
type Onset = (usize, f64);

/// Each joint's fault events, and the onsets by time.
fn faults(
    cx: &Context<'_>,
    s: &ScenarioFile,
    robot: &Robot,
) -> Result<(Vec<JointFaults>, Vec<Onset>), ScenarioError> {
    let n = robot.dof();
    let names = robot.joint_names();
    let mut events: Vec<Vec<FaultEvent>> = vec![Vec::new(); n];
    let mut onsets = Vec::new();
    for (i, f) in s.faults.iter().enumerate() {
        let section = format!("faults[{i}]");
        let joint = match &f.joint {
            JointRef::Index(j) if *j <= n => j - 1,
            JointRef::Name(name) if names.contains(name) => {
                names.iter().position(|x| x == name).unwrap()
            }
            other => {
                return Err(cx.fail(
                    &section,
                    "joint",
                    format!("no joint {other}: expected 1..={n} or one of {names:?}"),
                ));
            }
        };
        let event = FaultEvent {
            start: f.start.0,
            end: f.end.map(|e| e.0),
            epsilon_max: f.epsilon_max.0,
            gamma: f.gamma.0,
            t_sat: f.t_sat.0,
        };
        event.validate().map_err(|e| match e {
            sbfc::Error::Invalid { field, .. } => cx.fail(&section, field, e.to_string()),
            other => cx.fail(&section, "", other.to_string()),
        })?;
        onsets.push((joint, event.start));
        events[joint].push(event);
    }
    onsets.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut faults = Vec::with_capacity(n);
    for (j, ev) in events.into_iter().enumerate() {
        faults.push(
            JointFaults::new(ev)
                .map_err(|e| cx.fail("faults", "", format!("joint {}: {e}", j + 1)))?,
        );
    }
    Ok((faults, onsets))
}
