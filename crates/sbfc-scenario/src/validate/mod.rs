//! Validation: the file form → the library objects ([`Setup`]), one section at a time, every
//! cross-field check done; an error names the file, the line when known, the key and what
//! was expected.

mod actuators;
mod controller;
mod metrics;
mod plant;
mod reference;
mod robot;
mod sensors;
mod task;
mod tune;

use std::cell::RefCell;
use std::path::Path;

use crate::ScenarioError;
use crate::file::ScenarioFile;
use crate::limits::{MAX_STEPS, MEMORY_BUDGET, run_memory, size};
use crate::setup::Setup;
use crate::values::{NonNegative, PerJoint};

pub use robot::read_urdf;

/// Where errors point: the file, and its text for line numbers (none after a typed setter);
/// and the warnings found on the way (what is valid but probably not meant).
pub(crate) struct Context<'a> {
    pub path: &'a Path,
    pub text: Option<&'a str>,
    warnings: RefCell<Vec<ScenarioError>>,
}

impl<'a> Context<'a> {
    pub fn new(path: &'a Path, text: Option<&'a str>) -> Self {
        Self {
            path,
            text,
            warnings: RefCell::default(),
        }
    }

    /// A warning about `section.key`, in the form of an error.
    pub fn warn(&self, section: &str, key: &str, message: impl Into<String>) {
        let w = self.fail(section, key, message);
        self.warnings.borrow_mut().push(w);
    }

    /// The warnings, in the order they were found.
    pub fn into_warnings(self) -> Vec<ScenarioError> {
        self.warnings.into_inner()
    }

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
    let duration = file.simulation.duration.0;
    let reference = reference::reference(cx, &mut file.reference, &robot, duration)?;
    let (disturbance, entry) = reference::disturbance(cx, &file.disturbance, robot.dof())?;
    let task = task::task(cx, &file, reference, &robot)?;
    let stops = plant::joint_limits(cx, file.joint_limits.as_ref(), &robot, &task.q0)?;
    let payload = plant::payload(cx, file.payload.as_ref(), &robot, task.duration)?;
    let (controller, i_min_inv, i_min_auto) =
        controller::controller(cx, &file.controller, &robot, task.control_period())?;
    let evaluation = metrics::evaluation(cx, &file, &task, &robot, onsets)?;
    metrics::output(cx, &file.output)?;
    let tune = tune::tune(
        cx,
        &file.tune,
        &evaluation,
        task.dt,
        file.seed,
        file.controller.kind.default_bounds(),
    )?;
    // The resolved scenario records the torque bounds in use.
    file.actuators.lower = Some(bounds.0);
    file.actuators.upper = Some(bounds.1);
    // …and the sensors' cut-off in use.
    sensors::resolve(&mut file.sensors);
    let setup = Setup {
        robot,
        actuators,
        disturbance,
        entry,
        stops,
        payload,
        task,
        controller,
        i_min_inv,
        i_min_auto,
        evaluation,
        decimate: file.output.decimate,
        plots: file.output.plots,
        tune,
    };
    run_limits(cx, &setup)?;
    Ok((file, setup))
}

/// A run's steps and memory inside the limits (docs/scenario.md, "Limits"), checked before
/// the run allocates its record.
fn run_limits(cx: &Context<'_>, setup: &Setup) -> Result<(), ScenarioError> {
    let task = &setup.task;
    let steps = task.duration / task.dt;
    let bytes = run_memory(
        setup.robot.dof(),
        setup.signals(),
        task.steps(),
        setup.decimate,
    );
    let change = "shorten `simulation.duration` or lengthen `simulation.dt`";
    if steps.round() > MAX_STEPS as f64 {
        return Err(cx.fail(
            "simulation",
            "duration",
            format!(
                "duration / dt = {steps:e} steps, more than the 2³¹ a run may have (it would \
                 need ~{} of memory): {change}",
                size(bytes)
            ),
        ));
    }
    if bytes > u128::from(MEMORY_BUDGET) {
        return Err(cx.fail(
            "simulation",
            "duration",
            format!(
                "a run of {} steps needs ~{} of memory, more than the budget of {}: {change}, \
                 or raise `output.decimate`",
                task.steps(),
                size(bytes),
                size(MEMORY_BUDGET)
            ),
        ));
    }
    Ok(())
}

/// The samples `k ∈ [round(a/dt), round(b/dt))` of a window `[a, b)` among the `steps`
/// samples of a run (the metrics' rule, docs/metrics.md).
fn samples_in(dt: f64, steps: u64, (a, b): (f64, f64)) -> u64 {
    let k = |t: f64| ((t / dt).round() as u64).min(steps);
    k(b).saturating_sub(k(a))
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
