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

#[cfg(test)]
mod tests {
    use sbfc::disturbance::Disturbance;
    use sbfc::sim::StopSide;

    use crate::{Scenario, ScenarioError};

    const BASE: &str = "[robot]\npreset = \"cdc2024\"\n[reference]\nkind = \"cdc2024\"\n\
                        [simulation]\nduration = 1.0\n";

    fn scenario(extra: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(&format!("{BASE}{extra}"), "plant.toml")
    }

    fn error(extra: &str) -> ScenarioError {
        scenario(extra).expect_err("invalid")
    }

    /// A UR5 (URDF position and velocity limits on every joint).
    fn ur5(extra: &str) -> Result<Scenario, ScenarioError> {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/plant.toml");
        let text = format!(
            "[robot]\nurdf = \"../fixtures/urdf/ur5_robot.urdf\"\n[reference]\n\
             kind = \"sinusoid\"\n[simulation]\nduration = 0.1\n{extra}"
        );
        Scenario::from_toml(&text, path)
    }

    #[test]
    fn without_the_sections_the_plant_has_no_limits_and_the_file_does_not_change() {
        let s = scenario("").unwrap();
        assert!(s.setup().stops.is_none());
        assert_eq!(s.setup().payload, None);
        let toml = s.to_toml();
        assert!(
            !toml.contains("joint_limits") && !toml.contains("payload"),
            "{toml}"
        );
        assert!(!toml.contains("terms"), "{toml}");
    }

    #[test]
    fn stops_come_from_the_urdf_or_the_section() {
        let s = ur5("[joint_limits]\nposition = true\nvelocity = true\n").unwrap();
        let joints = s.setup().robot.joints();
        let stops = &s.setup().stops;
        assert_eq!(stops.position.len(), 6);
        for (stop, j) in stops.position.iter().zip(joints) {
            assert_eq!(*stop, j.position);
        }
        assert_eq!(
            stops.velocity,
            joints.iter().map(|j| j.velocity).collect::<Vec<_>>()
        );
        let s = ur5("[joint_limits]\nposition = true\nlower = -1.0\nmax_velocity = 2.0\n");
        assert_eq!(s.unwrap_err().key, "joint_limits.max_velocity");
        let s = ur5("[joint_limits]\nposition = true\nlower = -1.0\n").unwrap();
        let (j, stops) = (&s.setup().robot.joints()[0], &s.setup().stops);
        assert_eq!(stops.position[0], Some((-1.0, j.position.unwrap().1)));
    }

    #[test]
    fn a_preset_needs_explicit_stops_and_they_reach_the_summary() {
        let e = error("[joint_limits]\nposition = true\n");
        assert_eq!(e.key, "joint_limits.lower");
        assert!(e.message.contains("joint1"), "{e}");
        let e = error("[joint_limits]\nvelocity = true\n");
        assert_eq!(e.key, "joint_limits.max_velocity");
        let e = error("[joint_limits]\nposition = true\nlower = 1.0\nupper = -1.0\n");
        assert_eq!(e.key, "joint_limits.upper");
        let e = error("[joint_limits]\nposition = true\nlower = [0.5, -3]\nupper = 3\n");
        assert_eq!(e.key, "initial.q");
        let e = error("[joint_limits]\nposition = true\nlower = [-1, -2, -3]\nupper = 3\n");
        assert_eq!(e.key, "joint_limits.lower");
        // The reference takes joint 1 to −1 rad: a stop at −0.5 holds it there.
        let s = scenario("[joint_limits]\nposition = true\nlower = -0.5\nupper = 3\n").unwrap();
        let report = s.run().unwrap();
        let stops = report.summary.joint_stops.as_ref().expect("stops on");
        assert!(stops.hits >= 1);
        let first = stops.events[0];
        assert_eq!((first.joint, first.side), (0, StopSide::Lower));
        assert!(stops.time_at_stop[0] > 0.0);
        let record = serde_json::to_string(&s.summary_record(&report.summary)).unwrap();
        assert!(record.contains("\"joint_stops\""));
        // Without stops, no such entry.
        let plain = scenario("").unwrap();
        let report = plain.run().unwrap();
        assert_eq!(report.summary.joint_stops, None);
        let record = serde_json::to_string(&plain.summary_record(&report.summary)).unwrap();
        assert!(!record.contains("joint_stops"));
    }

    #[test]
    fn keys_of_a_switch_that_is_off_are_refused() {
        let e = error("[joint_limits]\nlower = -1.0\n");
        assert_eq!(e.key, "joint_limits.lower");
        assert!(e.message.contains("position = true"), "{e}");
        let e = error("[joint_limits]\nmax_velocity = 1.0\n");
        assert_eq!(e.key, "joint_limits.max_velocity");
    }

    #[test]
    fn a_payload_is_read_checked_and_warned_about() {
        let s = scenario("[payload]\nmass = 2.0\nat = 0.5\ncom = [0.8, 0, 0]\n").unwrap();
        let p = s.setup().payload.unwrap();
        assert_eq!((p.mass, p.at, p.com), (2.0, 0.5, [0.8, 0.0, 0.0]));
        assert!(s.warnings().is_empty());
        let default_com = scenario("[payload]\nmass = 2.0\nat = 0.5\n").unwrap();
        assert_eq!(default_com.setup().payload.unwrap().com, [0.0; 3]);
        let e = error("[payload]\nmass = 2.0\nat = 0.5\ncom = [0.8, 0.1, 0]\n");
        assert_eq!(e.key, "payload.com");
        assert!(e.line.is_some());
        let e = error("[payload]\nmass = -2.0\nat = 0.5\n");
        assert!(e.message.contains("≥ 0"), "{e}");
        let late = scenario("[payload]\nmass = 2.0\nat = 1.0\n").unwrap();
        assert_eq!(late.warnings()[0].key, "payload.at");
        // It reaches the plant: the run differs from the unloaded one.
        let plain = scenario("").unwrap().run().unwrap();
        let loaded = s.run().unwrap();
        assert_ne!(plain.summary.cost, loaded.summary.cost);
        assert!(ur5("[payload]\nmass = 1.0\nat = 0.05\ncom = [0, 0.1, 0.2]\n").is_ok());
    }

    #[test]
    fn a_sum_of_disturbances_is_its_terms_in_order() {
        let s = scenario(
            "[disturbance]\nkind = \"sum\"\n[[disturbance.terms]]\nkind = \"cdc2024\"\n\
             [[disturbance.terms]]\nkind = \"friction\"\nviscous = [0.1, 0.2]\n",
        )
        .unwrap();
        let Disturbance::Sum(terms) = &s.setup().disturbance else {
            panic!("a sum")
        };
        assert_eq!(terms.len(), 2);
        assert_eq!(terms[0], Disturbance::Cdc2024);
        assert!(
            matches!(&terms[1], Disturbance::Friction { viscous, .. } if viscous == &[0.1, 0.2])
        );
        assert!(s.to_toml().contains("[[disturbance.terms]]"));
        let e = error("[disturbance]\nkind = \"sum\"\n");
        assert_eq!(e.key, "disturbance.terms");
        let e = error(
            "[disturbance]\nkind = \"sum\"\n[[disturbance.terms]]\nkind = \"cdc2024\"\n\
             [[disturbance.terms]]\nkind = \"friction\"\nviscous = [0.1, 0.2, 0.3]\n",
        );
        assert_eq!(e.key, "disturbance.terms[1].viscous");
        assert!(e.line.is_some());
        let e = error("[disturbance]\nkind = \"sum\"\n[[disturbance.terms]]\nkind = \"sum\"\n");
        assert_eq!(e.key, "disturbance.terms[0].kind");
        let e = error(
            "[disturbance]\nkind = \"sum\"\n[[disturbance.terms]]\nkind = \"cdc2024\"\n\
             entry = \"acceleration\"\n",
        );
        assert_eq!(e.key, "disturbance.terms[0].entry");
        let e = error(
            "[disturbance]\nkind = \"friction\"\n[[disturbance.terms]]\nkind = \"cdc2024\"\n",
        );
        assert_eq!(e.key, "disturbance.terms");
    }
}
