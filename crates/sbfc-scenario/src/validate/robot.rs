//! `[robot]` → the model: a preset with its overrides, or a URDF file (relative to the
//! scenario file) with its locked joints and gravity.

use std::path::Path;

use sbfc::dynamics::{ChainOptions, SerialChain, TwoLink};

use super::Context;
use crate::ScenarioError;
use crate::file::RobotSection;
use crate::setup::Robot;
use crate::values::GravityValue;

pub(crate) fn robot(cx: &Context<'_>, r: &RobotSection) -> Result<Robot, ScenarioError> {
    match (&r.preset, &r.urdf) {
        (Some(_), Some(_)) => {
            Err(cx.fail("robot", "urdf", "give either `preset` or `urdf`, not both"))
        }
        (None, None) => Err(cx.fail(
            "robot",
            "",
            format!(
                "expected `preset = \"…\"` (one of {:?}) or `urdf = \"path/to/robot.urdf\"`",
                TwoLink::PRESETS
            ),
        )),
        (Some(preset), None) => preset_robot(cx, r, preset),
        (None, Some(urdf)) => urdf_robot(cx, r, urdf),
    }
}

fn preset_robot(cx: &Context<'_>, r: &RobotSection, preset: &str) -> Result<Robot, ScenarioError> {
    let base = TwoLink::preset(preset).ok_or_else(|| {
        cx.fail(
            "robot",
            "preset",
            format!(
                "unknown preset \"{preset}\", expected one of {:?}",
                TwoLink::PRESETS
            ),
        )
    })?;
    if !r.locked_joints.is_empty() {
        return Err(cx.fail("robot", "locked_joints", "is only used with `urdf`"));
    }
    let g = match r.gravity {
        Some(GravityValue::Magnitude(g)) => g,
        Some(GravityValue::Vector(_)) => {
            return Err(cx.fail(
                "robot",
                "gravity",
                "the two-link presets move in a vertical x–y plane with gravity along −y: give \
                 its magnitude, e.g. `gravity = 9.81`",
            ));
        }
        None => base.gravity(),
    };
    let pick = |v: Option<[f64; 2]>, d: [f64; 2]| v.unwrap_or(d);
    TwoLink::new(
        pick(r.masses.map(|v| v.map(|x| x.0)), base.masses()),
        pick(r.lengths.map(|v| v.map(|x| x.0)), base.lengths()),
        pick(r.com.map(|v| v.map(|x| x.0)), base.com()),
        pick(r.inertias.map(|v| v.map(|x| x.0)), base.inertias()),
        g,
    )
    .map(Robot::TwoLink)
    .map_err(|e| cx.fail("robot", "", e.to_string()))
}

fn urdf_robot(cx: &Context<'_>, r: &RobotSection, urdf: &str) -> Result<Robot, ScenarioError> {
    for (key, set) in [
        ("masses", r.masses.is_some()),
        ("lengths", r.lengths.is_some()),
        ("com", r.com.is_some()),
        ("inertias", r.inertias.is_some()),
    ] {
        if set {
            return Err(cx.fail(
                "robot",
                key,
                "is only used with `preset` (a URDF robot's links come from its file)",
            ));
        }
    }
    let options = ChainOptions {
        gravity: match r.gravity {
            None => ChainOptions::default().gravity,
            Some(GravityValue::Magnitude(g)) => [0.0, 0.0, -g],
            Some(GravityValue::Vector(v)) => v,
        },
        locked_joints: r
            .locked_joints
            .iter()
            .map(|(name, v)| (name.clone(), v.0))
            .collect(),
    };
    let file = cx.path.parent().unwrap_or_else(|| Path::new("")).join(urdf);
    let chain = read_urdf(&file, &options).map_err(|message| {
        let key = if message.contains("locked joint") {
            "locked_joints"
        } else {
            "urdf"
        };
        cx.fail("robot", key, message)
    })?;
    for w in chain.warnings() {
        cx.warn("robot", "urdf", w.clone());
    }
    Ok(Robot::Chain(chain))
}

/// Reads a URDF file into a chain; the message names the file and what is wrong.
pub fn read_urdf(file: &Path, options: &ChainOptions) -> Result<SerialChain, String> {
    if !file.exists() {
        return Err(format!("{}: not found", file.display()));
    }
    let text = crate::limits::read_text(file, crate::limits::MAX_DATA_BYTES, "URDF file")
        .map_err(|e| e.to_string())?;
    SerialChain::from_urdf_str(&text, options).map_err(|e| format!("{}: {e}", file.display()))
}
