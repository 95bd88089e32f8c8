//! Running many scenarios at once on the batched simulator (docs/batch.md, "Campaigns").
//!
//! Scenarios that differ only in what a lane of [`BatchSimulator`] may differ in — the SBFC
//! controller (gains, `I_min`, φ̂(0), adaptive law), the faults — and in what is computed after
//! the run (phases, metrics, outputs, tuning settings, name, seed) share one plant and one task:
//! they run in lock-step, each with its own metrics recorder, and each [`Report`] has the bits
//! [`Scenario::run`] gives. Everything else runs alone, as `run` does.

use sbfc::control::Controller;
use sbfc::dynamics::LaneDynamics;
use sbfc::sim::batch::{BatchSimulator, Lane};
use sbfc::sim::metrics::Recorder;

use crate::Scenario;
use crate::run::Report;
use crate::setup::{Controllers, Robot};

impl Scenario {
    /// Runs every scenario's closed loop, in lock-step where they can share a batch (module
    /// docs); the reports in the order given, each equal to `scenario.run()`.
    pub fn run_batch(scenarios: &[&Scenario]) -> Vec<Result<Report, sbfc::Error>> {
        let mut reports: Vec<Option<Result<Report, sbfc::Error>>> =
            scenarios.iter().map(|_| None).collect();
        let keys: Vec<Option<String>> = scenarios.iter().map(|s| s.batch_key()).collect();
        for i in 0..scenarios.len() {
            if reports[i].is_some() {
                continue;
            }
            let group: Vec<usize> = match &keys[i] {
                Some(key) => (i..scenarios.len())
                    .filter(|&j| reports[j].is_none() && keys[j].as_ref() == Some(key))
                    .collect(),
                None => vec![i],
            };
            if group.len() == 1 {
                reports[i] = Some(scenarios[i].run());
                continue;
            }
            let members: Vec<&Scenario> = group.iter().map(|&j| scenarios[j]).collect();
            let batch = match &scenarios[i].setup().robot {
                Robot::TwoLink(r) => run_lanes(r, &members),
                Robot::Chain(r) => run_lanes(r, &members),
            };
            match batch {
                Ok(batch) => {
                    for (j, r) in group.into_iter().zip(batch) {
                        reports[j] = Some(Ok(r));
                    }
                }
                // A check that some lane fails: alone, each reports its own error.
                Err(_) => {
                    for j in group {
                        reports[j] = Some(scenarios[j].run());
                    }
                }
            }
        }
        reports
            .into_iter()
            .map(|r| r.expect("every scenario ran"))
            .collect()
    }

    /// What two scenarios must share to run in one batch, `None` for a scenario that runs alone
    /// (a controller other than SBFC). The file with the lanes' own parts and everything used
    /// only after the run left out, and the folder its paths are relative to.
    fn batch_key(&self) -> Option<String> {
        if !matches!(self.setup().controller, Controllers::Sbfc(_)) {
            return None;
        }
        // The lanes measure the exact state and apply commands at once (docs/sensors.md).
        let task = &self.setup().task;
        if !task.sensors.is_ideal() || !task.timing.is_ideal() {
            return None;
        }
        let mut file = self.file().clone();
        file.name.clear();
        file.description.clear();
        // The seed draws `I_min = auto` samples (the lane's controller holds the result) and
        // tuning candidates: neither reaches a plain run's plant or task.
        file.seed = 0;
        file.faults.clear();
        file.controller = Default::default();
        file.phases.clear();
        file.metrics = Default::default();
        file.output = Default::default();
        file.tune = Default::default();
        let folder = self.path().parent().map(|p| p.display().to_string());
        Some(format!("{folder:?}\n{}", toml::to_string(&file).ok()?))
    }
}

/// `scenarios` (one batch key, SBFC) on `robot` in lock-step, each with its own recorder.
fn run_lanes<M: LaneDynamics + Clone>(
    robot: &M,
    scenarios: &[&Scenario],
) -> Result<Vec<Report>, sbfc::Error> {
    let first = scenarios[0].setup();
    let plant = first.plant(robot.clone());
    let task = &first.task;
    let lanes: Vec<Lane<'_>> = scenarios
        .iter()
        .map(|s| match &s.setup().controller {
            Controllers::Sbfc(c) => Lane::new(c).with_actuators(&s.setup().actuators),
            _ => unreachable!("a batch key is SBFC's"),
        })
        .collect();
    let signals = lanes[0].controller.signal_info();
    let n = plant.robot.dof();
    let mut recorders: Vec<Recorder> = scenarios
        .iter()
        .map(|s| {
            s.setup()
                .evaluation
                .recorder(n, task.dt, task.steps() as usize, signals)
        })
        .collect();
    let sim = BatchSimulator::new(&plant, task)?;
    let mut out = sim.results(lanes.len());
    sim.run_observed(&lanes, task.steps(), &mut recorders, &mut out)?;
    Ok(scenarios
        .iter()
        .zip(recorders)
        .zip(out)
        .map(|((s, recorder), lane)| {
            let setup = s.setup();
            let gains = setup.controller.sbfc_gains();
            let summary =
                setup
                    .evaluation
                    .summarize(&recorder, lane.outcome, task.dt, gains.as_ref());
            Report {
                outcome: lane.outcome,
                summary,
            }
        })
        .collect())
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

    #[test]
    fn a_batch_reports_what_each_run_reports_alone() {
        let base = scenario("cdc2024", 1.5);
        let mut gains = base.clone();
        gains.set("controller.gains.delta1", 120.0).unwrap();
        let mut faults = base.clone();
        faults
            .set("faults[0].start", 0.3)
            .unwrap()
            .set("faults[0].t_sat", 20.0)
            .unwrap();
        // Barely any feedback: large errors, saturation.
        let mut weak = base.clone();
        weak.set("controller.gains.delta2", 1.0)
            .unwrap()
            .set("controller.gains.zeta2", 0.01)
            .unwrap();
        let mut pd = base.clone();
        pd.set("controller.kind", "pd_gravity").unwrap();
        let mut other_task = base.clone();
        other_task.set("simulation.control_every", 2).unwrap();
        let ur5 = scenario("ur5_faults", 1.2);
        let mut ur5_gains = ur5.clone();
        ur5_gains.set("controller.gains.k1", 2.0).unwrap();
        let all = [
            &base,
            &ur5,
            &gains,
            &pd,
            &faults,
            &weak,
            &other_task,
            &ur5_gains,
        ];
        assert_eq!(base.batch_key(), gains.batch_key());
        assert_eq!(base.batch_key(), faults.batch_key());
        assert_ne!(base.batch_key(), other_task.batch_key());
        assert_eq!(pd.batch_key(), None);
        // The SBFC runs of the paper's arm do share a batch.
        let arm = [&base, &gains, &faults, &weak];
        let Robot::TwoLink(robot) = &base.setup().robot else {
            panic!("the paper's arm")
        };
        let lanes = run_lanes(robot, &arm).unwrap();
        for (s, r) in arm.iter().zip(lanes) {
            assert_eq!(r, s.run().unwrap());
        }
        let batch = Scenario::run_batch(&all);
        for (s, r) in all.iter().zip(batch) {
            assert_eq!(r.unwrap(), s.run().unwrap(), "{}", s.file().name);
        }
    }
}
