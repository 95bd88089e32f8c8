//! `[reference]` → the desired trajectory (checked against the joint limits), and
//! `[disturbance]` → the unknown torque `d`.

use sbfc::disturbance::{Disturbance, Entry};
use sbfc::reference::{Reference, Sinusoid};

use super::Context;
use crate::ScenarioError;
use crate::file::{DisturbanceKind, DisturbanceSection, ReferenceKind, ReferenceSection};
use crate::setup::Robot;
use crate::values::PerJoint;

pub(crate) fn reference(
    cx: &Context<'_>,
    r: &ReferenceSection,
    robot: &Robot,
) -> Result<Reference, ScenarioError> {
    let n = robot.dof();
    let reference = match r.kind {
        ReferenceKind::Cdc2024 => {
            if n != 2 {
                return Err(cx.fail("reference", "kind", "cdc2024 is for two joints"));
            }
            for (key, v) in [
                ("offset", &r.offset),
                ("amplitude", &r.amplitude),
                ("phase", &r.phase),
            ] {
                if v.is_some() {
                    return Err(cx.fail("reference", key, "is only used with kind = \"sinusoid\""));
                }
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
    };
    // ω only enters the velocity; the position span is the offset and amplitude.
    reference
        .check_position_limits(robot.joints())
        .map_err(|e| cx.fail("reference", "amplitude", e.to_string()))?;
    reference
        .check_velocity_limits(robot.joints())
        .map_err(|e| cx.fail("reference", "omega", e.to_string()))?;
    Ok(reference)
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
