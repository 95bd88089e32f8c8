//! Running a scenario: the closed loop with the metrics recorder attached, its [`Summary`],
//! the record `summary.json` holds, and the time series with the CSV's column names.

use std::ops::ControlFlow;

use serde::Serialize;

use sbfc::control::{SbfcGains, Signal, Tunable};
use sbfc::dynamics::{LaneDynamics, Manipulator};
use sbfc::sim::metrics::{JointMetrics, PhaseMetrics, Recovery};
use sbfc::sim::summary::{Cost, StabilitySummary, Status, Summary};
use sbfc::sim::{Divergence, Observer, Outcome, Plant, Sample, Simulator, StopSummary};

use crate::Scenario;
use crate::file::ScenarioFile;
use crate::setup::Visitor;

/// How a run ended, and its summary.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    pub outcome: Outcome,
    pub summary: Summary,
}

/// `summary.json`: a run's [`Summary`] beside the scenario it ran.
#[derive(Debug, Serialize)]
pub struct SummaryRecord<'a> {
    pub sbfc_version: &'static str,
    pub status: Status,
    /// End of the simulated window `[0, t_stop)` (s).
    pub t_stop: f64,
    pub divergence: Option<Divergence>,
    pub seed: u64,
    pub scenario_file: String,
    /// `I_min⁻¹` used by SBFC and whether it was computed (`auto`).
    pub i_min_inv: f64,
    pub i_min_auto: bool,
    pub phases: &'a [PhaseMetrics],
    pub recoveries: &'a [Recovery],
    pub cost: &'a Cost,
    pub stability: &'a StabilitySummary,
    /// Per-joint figures over the whole run, with `[metrics] per_joint` (docs/metrics.md,
    /// "Per joint").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joints: Option<&'a JointMetrics>,
    /// What the position stops did; only with stops (`[joint_limits] position = true`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_stops: Option<&'a StopSummary>,
    pub scenario: &'a ScenarioFile,
}

impl Scenario {
    /// Runs the scenario's closed loop.
    pub fn run(&self) -> Result<Report, sbfc::Error> {
        self.run_with(&mut ())
    }

    /// Runs the scenario's closed loop, every sample also seen by `observer` (whose `Break`
    /// stops the run: [`Outcome::Interrupted`]).
    pub fn run_with(&self, observer: &mut dyn Observer) -> Result<Report, sbfc::Error> {
        struct Run<'a, 'o> {
            scenario: &'a Scenario,
            observer: &'o mut dyn Observer,
        }
        impl Visitor for Run<'_, '_> {
            type Output = Result<Report, sbfc::Error>;
            fn visit<M: LaneDynamics + Clone + 'static, C: Tunable + Clone + 'static>(
                self,
                robot: &M,
                controller: &C,
            ) -> Self::Output {
                let s = self.scenario;
                let plant = s.setup().plant(robot.clone());
                let gains = s.setup().controller.sbfc_gains();
                s.simulate(
                    &plant,
                    controller.signal_info(),
                    self.observer,
                    |sim, obs| Ok((sim.run(controller, &mut &mut *obs)?, gains)),
                )
            }
        }
        self.visit(Run {
            scenario: self,
            observer,
        })
    }

    /// Runs `drive` on `plant` — a plain run, or online tuning that switches gains — with the
    /// metrics recorder and `observer` attached, then summarises. `signals` are the
    /// controller's; `drive` returns how the run ended and the SBFC gains the rates of eq. 45
    /// are reported for, if any.
    pub fn simulate<M: Manipulator, E>(
        &self,
        plant: &Plant<M>,
        signals: &[Signal],
        observer: &mut dyn Observer,
        drive: impl FnOnce(
            &mut Simulator<'_, M>,
            &mut dyn Observer,
        ) -> Result<(Outcome, Option<SbfcGains>), E>,
    ) -> Result<Report, E>
    where
        E: From<sbfc::Error>,
    {
        let task = &self.setup().task;
        let n = plant.robot.dof();
        let evaluation = &self.setup().evaluation;
        let mut recorder = evaluation.recorder(n, task.dt, task.steps() as usize, signals);
        let (outcome, gains, joint_stops) = {
            let mut observers = (&mut recorder, observer);
            let mut sim = Simulator::new(plant, task)?;
            let (outcome, gains) = drive(&mut sim, &mut observers)?;
            let stops = plant.stops.has_position();
            (
                outcome,
                gains,
                stops.then(|| sim.stop_log().summary(task.dt)),
            )
        };
        let mut summary = evaluation.summarize(&recorder, outcome, task.dt, gains.as_ref());
        summary.joint_stops = joint_stops;
        Ok(Report { outcome, summary })
    }

    /// The record of `summary.json` for a run of this scenario.
    pub fn summary_record<'a>(&'a self, summary: &'a Summary) -> SummaryRecord<'a> {
        SummaryRecord {
            sbfc_version: crate::VERSION,
            status: summary.status,
            t_stop: summary.t_stop,
            divergence: summary.divergence,
            seed: self.seed(),
            scenario_file: self.path().display().to_string(),
            i_min_inv: self.setup().i_min_inv,
            i_min_auto: self.setup().i_min_auto,
            phases: &summary.phases,
            recoveries: &summary.recoveries,
            cost: &summary.cost,
            stability: &summary.stability,
            joints: summary.joints.as_ref(),
            joint_stops: summary.joint_stops.as_ref(),
            scenario: self.file(),
        }
    }
}

/// The time series' column names, joints numbered from 1: `t`, `q1…`, `qd1…`, `q_d1…`,
/// `qd_d1…`, `e1_1…`, `e2_1…`, `Tc1…`, `T1…`, `S1…`, `epsilon1…`, `lambda_bar1…`,
/// `s_max1…`, the controller's signals, `e_bar`.
pub fn column_names(n: usize, signals: &[Signal]) -> Vec<String> {
    let mut names = vec!["t".to_string()];
    for prefix in [
        "q",
        "qd",
        "q_d",
        "qd_d",
        "e1_",
        "e2_",
        "Tc",
        "T",
        "S",
        "epsilon",
        "lambda_bar",
        "s_max",
    ] {
        names.extend((1..=n).map(|i| format!("{prefix}{i}")));
    }
    names.extend(signals.iter().map(|s| s.name.to_string()));
    names.push("e_bar".into());
    names
}

/// One sample as a row of [`column_names`], into `row`.
pub fn row(s: &Sample<'_>, row: &mut Vec<f64>) {
    row.clear();
    row.push(s.t);
    let a = s.actuators;
    for v in [
        s.q,
        s.qd,
        s.q_d,
        s.qd_d,
        s.e1,
        s.e2,
        s.tc,
        &a.t,
        &a.s,
        &a.epsilon,
        &a.lambda_bar,
        &a.s_max,
        s.signals,
    ] {
        row.extend_from_slice(v);
    }
    row.push(s.e_bar());
}

/// Every `every`-th sample, as rows of [`column_names`] (flat, row-major).
#[derive(Clone, Debug, Default)]
pub struct TimeSeries {
    pub names: Vec<String>,
    pub rows: Vec<f64>,
    every: u64,
    row: Vec<f64>,
}

impl TimeSeries {
    /// For `n` joints and the controller's `signals`, keeping every `every`-th sample.
    pub fn new(n: usize, signals: &[Signal], every: u32) -> Self {
        Self {
            names: column_names(n, signals),
            rows: Vec::new(),
            every: u64::from(every.max(1)),
            row: Vec::new(),
        }
    }

    /// Bytes one kept row holds for `n` joints and `signals` (for a memory estimate before a
    /// run).
    pub fn bytes_per_row(n: usize, signals: &[Signal]) -> usize {
        column_names(n, signals).len() * size_of::<f64>()
    }

    /// One column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(self.rows.chunks(self.names.len()).map(|r| r[j]).collect())
    }
}

impl Observer for TimeSeries {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        if s.k.is_multiple_of(self.every) {
            row(s, &mut self.row);
            self.rows.extend_from_slice(&self.row);
        }
        ControlFlow::Continue(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(name: &str, duration: f64) -> Scenario {
        let path = format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut s = Scenario::from_file(path).unwrap();
        s.set_duration(duration).unwrap();
        s
    }

    fn summary_json(s: &Scenario) -> serde_json::Value {
        let report = s.run().unwrap();
        serde_json::to_value(s.summary_record(&report.summary)).unwrap()
    }

    /// Issue 14: `[metrics] per_joint = true` adds a `joints` block to each phase and one over
    /// the run, and changes nothing else; `false` (the default) writes `summary.json` as before,
    /// without any trace of the key.
    #[test]
    fn per_joint_adds_the_joints_blocks_and_nothing_else() {
        // ur5_faults's cost window starts at 1 s.
        for (name, duration) in [("cdc2024", 0.2), ("ur5_faults", 1.1)] {
            let base = scenario(name, duration);
            let plain = summary_json(&base);
            let mut off = base.clone();
            off.set("metrics.per_joint", false).unwrap();
            assert_eq!(
                serde_json::to_string(&summary_json(&off)).unwrap(),
                serde_json::to_string(&plain).unwrap(),
                "{name}"
            );
            assert!(plain.get("joints").is_none(), "{name}");
            assert!(
                plain["scenario"]["metrics"].get("per_joint").is_none(),
                "{name}"
            );
            for p in plain["phases"].as_array().unwrap() {
                assert!(p.get("joints").is_none(), "{name}: {p}");
            }

            let mut on = base.clone();
            on.set("metrics.per_joint", true).unwrap();
            let mut with = summary_json(&on);
            assert_eq!(with["scenario"]["metrics"]["per_joint"], true);
            let n = base.setup().robot.dof();
            let run = with["joints"].clone();
            for key in [
                "rms_e1",
                "max_e1",
                "rms_torque",
                "energy",
                "time_at_limit",
                "saturated_samples",
            ] {
                assert_eq!(run[key].as_array().map(Vec::len), Some(n), "{name} {key}");
            }
            // The time at a limit is null exactly for the joints without position limits.
            for (j, joint) in base.setup().robot.joints().iter().enumerate() {
                assert_eq!(
                    run["time_at_limit"][j].is_null(),
                    joint.position.is_none(),
                    "{name} joint {j}"
                );
            }
            // Stripped of what per_joint adds, the summary is the plain one.
            let obj = with.as_object_mut().unwrap();
            obj.remove("joints");
            obj["scenario"]["metrics"]
                .as_object_mut()
                .unwrap()
                .remove("per_joint");
            let phases = obj["phases"].as_array_mut().unwrap();
            assert!(!phases.is_empty());
            for p in phases {
                assert!(p["joints"].is_object(), "{name}: {p}");
                p.as_object_mut().unwrap().remove("joints");
            }
            assert_eq!(with, plain, "{name}");
        }
    }

    /// The run's block is that of every sample: with one phase covering the whole run, the
    /// phase's block and the run's are the same figures.
    #[test]
    fn per_joint_over_the_run_is_the_whole_run_phase() {
        let mut s = scenario("cdc2024", 0.2);
        s.set("metrics.per_joint", true).unwrap();
        let report = s.run().unwrap();
        let first = &report.summary.phases[0];
        assert_eq!(first.start, 0.0);
        assert!(first.end >= 0.2);
        assert_eq!(first.joints, report.summary.joints);
        let m = report.summary.joints.unwrap();
        assert!(m.energy.iter().all(|&e| e > 0.0), "{m:?}");
        assert!(m.rms_e1.iter().zip(&m.max_e1).all(|(r, x)| r <= x), "{m:?}");
    }
}
