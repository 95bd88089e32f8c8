//! `[joint_limits]` → the plant's stops, `[payload]` → the payload, and `[disturbance]
//! kind = "sum"` → the sum of its terms (docs/scenario.md; docs/simulation.md, "Joint limits",
//! "Payload").

use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::Manipulator;
use sbfc::sim::{JointStops, Payload};

use super::Context;
use crate::ScenarioError;
use crate::file::{DisturbanceKind, DisturbanceSection, JointLimitsSection, PayloadSection};
use crate::setup::Robot;

/// The stops of `[joint_limits]` for `robot`, with `q0` inside them. A joint that is to have a
/// stop or a velocity limit needs one from the robot (URDF `<limit>`) or from the section.
pub(crate) fn joint_limits(
    cx: &Context<'_>,
    section: Option<&JointLimitsSection>,
    robot: &Robot,
    q0: &[f64],
) -> Result<JointStops, ScenarioError> {
    let Some(s) = section else {
        return Ok(JointStops::default());
    };
    let n = robot.dof();
    let joints = robot.joints();
    let only = |on: bool, key: &str, v: &Option<_>, switch: &str| match (on, v) {
        (false, Some(_)) => Err(cx.fail(
            "joint_limits",
            key,
            format!("is only used with `{switch} = true`"),
        )),
        _ => Ok(()),
    };
    only(s.position, "lower", &s.lower, "position")?;
    only(s.position, "upper", &s.upper, "position")?;
    only(s.velocity, "max_velocity", &s.max_velocity, "velocity")?;
    let given = |key: &str, v: &Option<_>| match v {
        Some(v) => cx.per_joint("joint_limits", key, v, n).map(Some),
        None => Ok(None),
    };
    let mut stops = JointStops::default();
    if s.position {
        let (lower, upper) = (given("lower", &s.lower)?, given("upper", &s.upper)?);
        for (i, j) in joints.iter().enumerate() {
            let lo = lower.as_ref().map(|v| v[i]).or(j.position.map(|p| p.0));
            let hi = upper.as_ref().map(|v| v[i]).or(j.position.map(|p| p.1));
            let (Some(lo), Some(hi)) = (lo, hi) else {
                let key = if lo.is_none() { "lower" } else { "upper" };
                return Err(cx.fail(
                    "joint_limits",
                    key,
                    format!(
                        "joint {} (`{}`) has no position limits in the robot: give `lower` and \
                         `upper` (rad or m) for every joint",
                        i + 1,
                        j.name
                    ),
                ));
            };
            if lo > hi {
                return Err(cx.fail(
                    "joint_limits",
                    "upper",
                    format!(
                        "joint {} (`{}`): expected lower ≤ upper, got [{lo}, {hi}]",
                        i + 1,
                        j.name
                    ),
                ));
            }
            if !(lo..=hi).contains(&q0[i]) {
                return Err(cx.fail(
                    "initial",
                    "q",
                    format!(
                        "joint {} (`{}`): q(0) = {} is outside its stops [{lo}, {hi}] \
                         (`joint_limits`)",
                        i + 1,
                        j.name,
                        q0[i]
                    ),
                ));
            }
            stops.position.push(Some((lo, hi)));
        }
    }
    if s.velocity {
        let given = given("max_velocity", &s.max_velocity)?;
        for (i, j) in joints.iter().enumerate() {
            let Some(v) = given.as_ref().map(|v| v[i]).or(j.velocity) else {
                return Err(cx.fail(
                    "joint_limits",
                    "max_velocity",
                    format!(
                        "joint {} (`{}`) has no velocity limit in the robot: give \
                         `max_velocity` (rad/s or m/s)",
                        i + 1,
                        j.name
                    ),
                ));
            };
            if v.is_nan() || v <= 0.0 {
                return Err(cx.fail(
                    "joint_limits",
                    "max_velocity",
                    format!(
                        "joint {} (`{}`): expected a velocity limit > 0, got {v}",
                        i + 1,
                        j.name
                    ),
                ));
            }
            stops.velocity.push(Some(v));
        }
    }
    Ok(stops)
}

/// The payload of `[payload]`, checked by building the loaded robot once; a warning if it is
/// picked up after the run's end.
pub(crate) fn payload(
    cx: &Context<'_>,
    section: Option<&PayloadSection>,
    robot: &Robot,
    duration: f64,
) -> Result<Option<Payload>, ScenarioError> {
    let Some(p) = section else {
        return Ok(None);
    };
    let payload = Payload {
        at: p.at.0,
        mass: p.mass.0,
        com: p.com.map(|c| c.0),
    };
    let loaded = match robot {
        Robot::TwoLink(r) => r.with_payload(payload.mass, payload.com).map(drop),
        Robot::Chain(r) => r.with_payload(payload.mass, payload.com).map(drop),
    };
    if let Err(e) = loaded {
        let key = match &e {
            sbfc::Error::Invalid { field, .. } => field.strip_prefix("payload.").unwrap_or("com"),
            _ => "mass",
        };
        return Err(cx.fail("payload", key, e.to_string()));
    }
    if payload.at >= duration {
        cx.warn(
            "payload",
            "at",
            format!(
                "at = {} s is not before the end of the run ({duration} s): the payload is never \
                 picked up",
                payload.at
            ),
        );
    }
    Ok(Some(payload))
}

/// `kind = "sum"`: the terms of `section`, in order, each validated as a `[disturbance]`
/// named `section.terms[i]`. A term may not be a sum or set its own `entry` (the sum enters
/// where the section's `entry` says).
pub(crate) fn sum(
    cx: &Context<'_>,
    section: &str,
    d: &DisturbanceSection,
    n: usize,
) -> Result<Disturbance, ScenarioError> {
    if d.terms.is_empty() {
        return Err(cx.fail(
            section,
            "terms",
            "kind = \"sum\" needs at least one `[[disturbance.terms]]` table",
        ));
    }
    let mut terms = Vec::with_capacity(d.terms.len());
    for (i, term) in d.terms.iter().enumerate() {
        let name = format!("{section}.terms[{i}]");
        if term.kind == DisturbanceKind::Sum {
            return Err(cx.fail(
                &name,
                "kind",
                "a term cannot be a sum: list its terms in the one sum",
            ));
        }
        if term.entry != Entry::Torque {
            return Err(cx.fail(
                &name,
                "entry",
                "a term enters where the sum does: set `disturbance.entry` instead",
            ));
        }
        terms.push(super::reference::disturbance_in(cx, &name, term, n)?.0);
    }
    Ok(Disturbance::Sum(terms))
}
