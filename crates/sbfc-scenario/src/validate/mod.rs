//! Validation: the file form → the library objects ([`Setup`]), one section at a time, every
//! cross-field check done; an error names the file, the line when known, the key and what
//! was expected.

mod actuators;
mod controller;
mod metrics;
mod reference;
mod robot;
mod task;
mod tune;

use std::path::Path;

use crate::ScenarioError;
use crate::file::ScenarioFile;
use crate::setup::Setup;
use crate::values::{NonNegative, PerJoint};

pub use robot::read_urdf;

/// Where errors point: the file, and its text for line numbers (none after a typed setter).
pub(crate) struct Context<'a> {
    pub path: &'a Path,
    pub text: Option<&'a str>,
}

impl Context<'_> {
    /// An error about `section.key`.
    pub fn fail(&self, section: &str, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.path.to_path_buf(),
            line: self
                .text
                .and_then(|text| crate::text::locate(text, section, key)),
            key: match (section.is_empty(), key.is_empty()) {
                (true, _) => key.to_string(),
                (false, true) => section.to_string(),
                (false, false) => format!("{section}.{key}"),
            },
            message: message.into(),
        }
    }

    /// One value per joint from `v` (a number for all, or a list of `n`).
    pub fn per_joint(
        &self,
        section: &str,
        key: &str,
        v: &PerJoint,
        n: usize,
    ) -> Result<Vec<f64>, ScenarioError> {
        v.expand(n).map_err(|len| {
            self.fail(
                section,
                key,
                format!("has {len} entries, expected one number or {n} (one per joint)"),
            )
        })
    }
}

/// Cross-field checks and construction of the library objects; returns the file form with
/// what validation resolved (the torque bounds in use) and the objects.
pub(crate) fn validate(
    cx: &Context<'_>,
    mut file: ScenarioFile,
) -> Result<(ScenarioFile, Setup), ScenarioError> {
    let robot = robot::robot(cx, &file.robot)?;
    let actuators::Validated {
        actuators,
        onsets,
        bounds,
    } = actuators::actuators(cx, &file, &robot)?;
    let reference = reference::reference(cx, &file.reference, &robot)?;
    let (disturbance, entry) = reference::disturbance(cx, &file.disturbance, robot.dof())?;
    let task = task::task(cx, &file, reference, &robot)?;
    let (controller, i_min_inv, i_min_auto) =
        controller::controller(cx, &file.controller, &robot, task.control_period())?;
    let evaluation = metrics::evaluation(cx, &file, &task, onsets)?;
    metrics::output(cx, &file.output)?;
    let tune = tune::tune(
        cx,
        &file.tune,
        evaluation.cost_window,
        evaluation.cost,
        file.seed,
        file.controller.kind.default_bounds(),
    )?;
    // The resolved scenario records the torque bounds in use.
    file.actuators.lower = Some(bounds.0);
    file.actuators.upper = Some(bounds.1);
    let setup = Setup {
        robot,
        actuators,
        disturbance,
        entry,
        task,
        controller,
        i_min_inv,
        i_min_auto,
        evaluation,
        decimate: file.output.decimate,
        plots: file.output.plots,
        tune,
    };
    Ok((file, setup))
}

/// A time window `[start, end)` with `end > start` (s).
fn window(
    cx: &Context<'_>,
    section: &'static str,
    key: &'static str,
    [a, b]: [NonNegative; 2],
) -> Result<(f64, f64), ScenarioError> {
    if b.0 > a.0 {
        return Ok((a.0, b.0));
    }
    Err(cx.fail(
        section,
        key,
        format!(
            "expected [start, end] with end > start, got [{}, {}]",
            a.0, b.0
        ),
    ))
}
