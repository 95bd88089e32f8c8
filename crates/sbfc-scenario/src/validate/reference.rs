//! `[reference]` → the desired trajectory (checked against the joint limits), and
//! `[disturbance]` → the unknown torque `d`.

use sbfc::disturbance::{Disturbance, Entry};
use std::path::Path;

use sbfc::reference::{Recorded, RecordedOptions, Reference, Sinusoid, Waypoint};

use super::Context;
use crate::ScenarioError;
use crate::file::{DisturbanceKind, DisturbanceSection, ReferenceKind, ReferenceSection};
use crate::limits::{MAX_DATA_BYTES, read_text};
use crate::setup::Robot;
use crate::values::{Finite, PerJoint};

pub(crate) fn reference(
    cx: &Context<'_>,
    r: &mut ReferenceSection,
    robot: &Robot,
    duration: f64,
) -> Result<Reference, ScenarioError> {
    let n = robot.dof();
    // Keys that belong to other kinds are rejected (`omega` has a default and is ignored).
    let given = [
        ("offset", r.offset.is_some()),
        ("amplitude", r.amplitude.is_some()),
        ("phase", r.phase.is_some()),
        ("waypoints", r.waypoints.is_some()),
        ("v_max", r.v_max.is_some()),
        ("a_max", r.a_max.is_some()),
        ("file", r.file.is_some()),
        ("window", r.window.is_some()),
    ];
    let allowed: &[&str] = match r.kind {
        ReferenceKind::Cdc2024 => &[],
        ReferenceKind::Sinusoid => &["offset", "amplitude", "phase"],
        ReferenceKind::Quintic => &["waypoints"],
        ReferenceKind::Trapezoidal => &["waypoints", "v_max", "a_max"],
        ReferenceKind::Recorded => &["file", "window"],
    };
    if let Some((key, _)) = given.iter().find(|(k, g)| *g && !allowed.contains(k)) {
        let owner = match *key {
            "offset" | "amplitude" | "phase" => "\"sinusoid\"",
            "waypoints" => "\"quintic\" or \"trapezoidal\"",
            "v_max" | "a_max" => "\"trapezoidal\"",
            _ => "\"recorded\"",
        };
        return Err(cx.fail(
            "reference",
            key,
            format!("is only used with kind = {owner}"),
        ));
    }
    let reference = match r.kind {
        ReferenceKind::Cdc2024 => {
            if n != 2 {
                return Err(cx.fail("reference", "kind", "cdc2024 is for two joints"));
            }
            Reference::cdc2024(r.omega.0)
        }
        ReferenceKind::Sinusoid => {
            let get = |key: &str, v: &Option<PerJoint>| match v {
                Some(v) => cx.per_joint("reference", key, v, n),
                None => Ok(vec![0.0; n]),
            };
            let offset = get("offset", &r.offset)?;
            let amplitude = get("amplitude", &r.amplitude)?;
            let phase = get("phase", &r.phase)?;
            let joints = (0..n)
                .map(|i| Sinusoid {
                    offset: offset[i],
                    amplitude: amplitude[i],
                    omega: r.omega.0.value(),
                    phase: phase[i],
                })
                .collect();
            Reference::new(joints).map_err(|e| cx.fail("reference", "", e.to_string()))?
        }
        ReferenceKind::Quintic | ReferenceKind::Trapezoidal => {
            let waypoints = waypoints(cx, r, n)?;
            let made = if r.kind == ReferenceKind::Quintic {
                Reference::quintic(&waypoints)
            } else {
                let v_max = match &r.v_max {
                    Some(v) => cx.per_joint("reference", "v_max", v, n)?,
                    None => {
                        let urdf: Option<Vec<f64>> =
                            robot.joints().iter().map(|j| j.velocity).collect();
                        let v = urdf.ok_or_else(|| {
                            cx.fail(
                                "reference",
                                "v_max",
                                "is required: the robot has no velocity limit for every joint \
                                 (rad/s, one number or one per joint)",
                            )
                        })?;
                        r.v_max = Some(PerJoint::Each(v.clone()));
                        v
                    }
                };
                let Some(a_max) = &r.a_max else {
                    return Err(cx.fail(
                        "reference",
                        "a_max",
                        "is required with kind = \"trapezoidal\" (rad/s², one number or one per \
                         joint)",
                    ));
                };
                let a_max = cx.per_joint("reference", "a_max", a_max, n)?;
                Reference::trapezoidal(&waypoints, &v_max, &a_max)
            };
            made.map_err(|e| cx.fail("reference", "waypoints", e.to_string()))?
        }
        ReferenceKind::Recorded => {
            let Some(file) = &r.file else {
                return Err(cx.fail(
                    "reference",
                    "file",
                    "is required with kind = \"recorded\" (a CSV file, relative to the scenario)",
                ));
            };
            let window = *r.window.get_or_insert(RecordedOptions::default().window);
            let path = cx.path.parent().unwrap_or_else(|| Path::new("")).join(file);
            let fail = |m: String| cx.fail("reference", "file", format!("{}: {m}", path.display()));
            if !path.exists() {
                return Err(fail("not found".into()));
            }
            let text = read_text(&path, MAX_DATA_BYTES, "recorded trajectory")
                .map_err(|e| fail(e.message))?;
            let recording = Recorded::from_csv(&text, &RecordedOptions { window })
                .map_err(|e| fail(e.to_string()))?;
            let reference = Reference::recorded(recording);
            if reference.dof() != n {
                return Err(fail(format!(
                    "{} `q` columns, expected {n} (one per joint)",
                    reference.dof()
                )));
            }
            reference
        }
    };
    // A sinusoid's position span is its offset and amplitude, ω only enters the velocity; a
    // piecewise kind is checked along its path.
    let (position_key, velocity_key) = match r.kind {
        ReferenceKind::Cdc2024 | ReferenceKind::Sinusoid => ("amplitude", "omega"),
        ReferenceKind::Quintic | ReferenceKind::Trapezoidal => ("waypoints", "waypoints"),
        ReferenceKind::Recorded => ("file", "file"),
    };
    reference
        .check_position_limits(robot.joints())
        .map_err(|e| cx.fail("reference", position_key, e.to_string()))?;
    reference
        .check_velocity_limits(robot.joints())
        .map_err(|e| cx.fail("reference", velocity_key, e.to_string()))?;
    if let Some(end) = reference.end_time()
        && end > duration
    {
        cx.warn(
            "simulation",
            "duration",
            format!(
                "the run ends at {duration} s, before the reference's last {} at {end} s",
                if r.kind == ReferenceKind::Recorded {
                    "sample"
                } else {
                    "waypoint"
                }
            ),
        );
    }
    Ok(reference)
}

/// `[[reference.waypoints]]` → the library's waypoints, each `q` (and `qd`) one per joint.
fn waypoints(
    cx: &Context<'_>,
    r: &ReferenceSection,
    n: usize,
) -> Result<Vec<Waypoint>, ScenarioError> {
    let Some(list) = &r.waypoints else {
        return Err(cx.fail(
            "reference",
            "waypoints",
            "is required: `[[reference.waypoints]]` tables with `t` (s) and `q` (rad, one per \
             joint)",
        ));
    };
    let mut out = Vec::with_capacity(list.len());
    for (j, w) in list.iter().enumerate() {
        let values = |v: &[Finite], what: &str| {
            if v.len() == n {
                Ok(v.iter().map(|x| x.0).collect::<Vec<f64>>())
            } else {
                Err(cx.fail(
                    "reference",
                    "waypoints",
                    format!(
                        "waypoint {} (t = {} s): `{what}` has {} entries, expected {n} (one per \
                         joint)",
                        j + 1,
                        w.t.0,
                        v.len()
                    ),
                ))
            }
        };
        let q = values(&w.q, "q")?;
        let qd = match &w.qd {
            Some(v) if r.kind == ReferenceKind::Quintic => Some(values(v, "qd")?),
            Some(_) => {
                return Err(cx.fail(
                    "reference",
                    "waypoints",
                    format!(
                        "waypoint {}: `qd` is only used with kind = \"quintic\" (a trapezoidal \
                         move is from rest to rest)",
                        j + 1
                    ),
                ));
            }
            None => None,
        };
        out.push(Waypoint { t: w.t.0, q, qd });
    }
    Ok(out)
}

pub(crate) fn disturbance(
    cx: &Context<'_>,
    d: &DisturbanceSection,
    n: usize,
) -> Result<(Disturbance, Entry), ScenarioError> {
    disturbance_in(cx, "disturbance", d, n)
}

/// [`disturbance`] of the section named `section` (`disturbance`, or a term of a sum).
pub(crate) fn disturbance_in(
    cx: &Context<'_>,
    section: &str,
    d: &DisturbanceSection,
    n: usize,
) -> Result<(Disturbance, Entry), ScenarioError> {
    if d.kind != DisturbanceKind::Sum && !d.terms.is_empty() {
        return Err(cx.fail(section, "terms", "is only used with kind = \"sum\""));
    }
    let friction_keys = [
        ("viscous", &d.viscous),
        ("coulomb", &d.coulomb),
        ("amplitude", &d.amplitude),
        ("omega", &d.omega),
    ];
    let disturbance = match d.kind {
        DisturbanceKind::None | DisturbanceKind::Cdc2024 | DisturbanceKind::Sum => {
            if let Some((key, _)) = friction_keys.iter().find(|(_, v)| v.is_some()) {
                return Err(cx.fail(section, key, "is only used with kind = \"friction\""));
            }
            match d.kind {
                DisturbanceKind::None => Disturbance::None,
                DisturbanceKind::Sum => super::plant::sum(cx, section, d, n)?,
                _ if n == 2 => Disturbance::Cdc2024,
                _ => return Err(cx.fail(section, "kind", "cdc2024 is for two joints")),
            }
        }
        DisturbanceKind::Friction => {
            let mut v = Vec::new();
            for (key, value) in friction_keys {
                v.push(match value {
                    Some(x) => cx.per_joint(section, key, x, n)?,
                    None => vec![0.0; n],
                });
            }
            let [viscous, coulomb, amplitude, omega] = <[Vec<f64>; 4]>::try_from(v).unwrap();
            Disturbance::Friction {
                viscous,
                coulomb,
                amplitude,
                omega,
            }
        }
    };
    Ok((disturbance, d.entry))
}
