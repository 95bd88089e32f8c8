//! Tuning a scenario's controller, without files: an episodic search (the optimizer on
//! closed-loop episodes of the scenario) and an online run (the loop tuned while it runs).

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use sbfc::autotune::{Episode, OnlineResult, OnlineTuner};
use sbfc::control::{SbfcGains, Tunable};
use sbfc::dynamics::LaneDynamics;
use sbfc::sim::{Observer, Task};
use sbfc::tune::{
    AlgorithmState, Checkpoint, Executor, ObserverMode, Problem, Progress, TuneError, TuneResult,
};

use crate::Scenario;
use crate::run::Report;
use crate::setup::Visitor;

/// One episodic search: its result, the scenario gains' cost, and the wall time (s).
#[derive(Clone, Debug)]
pub struct Search {
    pub result: TuneResult<AlgorithmState>,
    /// The scenario's own gains and their cost on the same episode and window.
    pub start: Vec<f64>,
    pub start_cost: f64,
    pub elapsed: f64,
}

/// How a search runs: threads, a stop flag (Ctrl-C), a checkpoint to resume from.
#[derive(Default)]
pub struct SearchOptions<'a> {
    /// `None`: rayon's global pool; the result does not depend on it.
    pub threads: Option<usize>,
    pub stop: Option<&'a AtomicBool>,
    pub checkpoint: Option<Checkpoint<AlgorithmState>>,
    /// Sees the checkpoint after every generation (to save it as it goes).
    pub on_checkpoint: Option<&'a mut CheckpointSink<'a>>,
}

/// What [`SearchOptions::on_checkpoint`] calls.
pub type CheckpointSink<'a> = dyn FnMut(&Checkpoint<AlgorithmState>) + 'a;

impl Scenario {
    /// The `[tune]` optimizer on episodes of this scenario (`tune.episode` s from its initial
    /// state, `J` over `tune.cost_window`), starting from its gains; `on_generation` sees
    /// every generation.
    pub fn search(
        &self,
        options: SearchOptions<'_>,
        on_generation: &mut dyn FnMut(&Progress<'_>),
    ) -> Result<Search, sbfc::Error> {
        struct Run<'a, 'o, 'f> {
            scenario: &'a Scenario,
            options: SearchOptions<'o>,
            on_generation: &'f mut dyn FnMut(&Progress<'_>),
        }
        impl Visitor for Run<'_, '_, '_> {
            type Output = Result<Search, sbfc::Error>;
            fn visit<M: LaneDynamics + Clone + 'static, C: Tunable + Clone + 'static>(
                self,
                robot: &M,
                base: &C,
            ) -> Self::Output {
                search(self.scenario, robot, base, self.options, self.on_generation)
            }
        }
        self.visit(Run {
            scenario: self,
            options,
            on_generation,
        })
    }

    /// Tunes the controller online while the scenario runs (the `[tune]` online settings),
    /// every sample also seen by `observer`; `threads` as for [`SearchOptions::threads`].
    pub fn tune_online(
        &self,
        threads: Option<usize>,
        observer: &mut dyn Observer,
    ) -> Result<(Report, OnlineResult), sbfc::Error> {
        struct Run<'a, 'o> {
            scenario: &'a Scenario,
            threads: Option<usize>,
            observer: &'o mut dyn Observer,
        }
        impl Visitor for Run<'_, '_> {
            type Output = Result<(Report, OnlineResult), sbfc::Error>;
            fn visit<M: LaneDynamics + Clone + 'static, C: Tunable + Clone + 'static>(
                self,
                robot: &M,
                base: &C,
            ) -> Self::Output {
                online(self.scenario, robot, base, self.threads, self.observer)
            }
        }
        self.visit(Run {
            scenario: self,
            threads,
            observer,
        })
    }
}

fn search<M: LaneDynamics + Clone + 'static, C: Tunable + Clone + 'static>(
    scenario: &Scenario,
    robot: &M,
    base: &C,
    options: SearchOptions<'_>,
    on_generation: &mut dyn FnMut(&Progress<'_>),
) -> Result<Search, sbfc::Error> {
    let setup = scenario.setup();
    let t = &setup.tune;
    let plant = setup.plant(robot.clone());
    let task = Task {
        duration: t.episode,
        ..setup.task.clone()
    };
    let problem = Episode::new(&plant, &task, base, t.boxes(), t.cost, t.cost_window).batched();
    let start = base.gain_vector();
    let start_cost = problem.cost(&start);
    let started = Instant::now();
    let mut exec = Executor::new(&problem, t.algorithm)
        .population(t.population)
        .seed(scenario.seed())
        .start_point(start.clone())
        .include_start_point(t.include_start)
        .observer(|p: &Progress<'_>| on_generation(p), ObserverMode::Always);
    if let Some(stop) = options.stop {
        exec = exec.stop_flag(stop);
    }
    if let Some(threads) = options.threads {
        exec = exec.threads(threads);
    }
    if let Some(g) = t.generations {
        exec = exec.max_generations(g);
    }
    if let Some(e) = t.evaluations {
        exec = exec.max_evaluations(e);
    }
    if let Some(s) = t.stall {
        exec = exec.stall_generations(s);
    }
    if let Some(c) = t.target {
        exec = exec.target_cost(c);
    }
    if let Some(sink) = options.on_checkpoint {
        exec = exec.checkpoint_every(1, sink);
    }
    let result = match options.checkpoint {
        // The executor resumes any population size; the scenario fixes one.
        Some(cp) if cp.population.len() != t.population => Err(TuneError::CheckpointMismatch {
            field: "population size",
            expected: t.population.to_string(),
            found: cp.population.len().to_string(),
        }),
        Some(cp) => exec.resume(cp),
        None => exec.run(),
    }?;
    Ok(Search {
        result,
        start,
        start_cost,
        elapsed: started.elapsed().as_secs_f64(),
    })
}

fn online<M: LaneDynamics + Clone + 'static, C: Tunable + Clone + 'static>(
    scenario: &Scenario,
    robot: &M,
    base: &C,
    threads: Option<usize>,
    observer: &mut dyn Observer,
) -> Result<(Report, OnlineResult), sbfc::Error> {
    let setup = scenario.setup();
    let online =
        setup.tune.online.as_ref().ok_or_else(|| {
            sbfc::Error::Model("the scenario's tune.mode is not \"online\"".into())
        })?;
    let plant = setup.plant(robot.clone());
    let mut tuner = OnlineTuner::new(&plant, &setup.task, base, &online.settings)
        .model(robot.with_mass_scale(online.model_mass_scale))
        .batched();
    if let Some(t) = threads {
        tuner = tuner.threads(t);
    }
    let mut result = None;
    let report = scenario.simulate(&plant, base.signal_info(), observer, |_, obs| {
        let r = tuner.run(&mut &mut *obs)?;
        let outcome = r.outcome;
        // The rates of eq. 45 for the gains driving at the end.
        let gains = setup
            .controller
            .sbfc_gains()
            .and_then(|_| <[f64; 8]>::try_from(r.final_gains.as_slice()).ok())
            .map(SbfcGains::from_array);
        result = Some(r);
        Ok::<_, sbfc::Error>((outcome, gains))
    })?;
    Ok((report, result.expect("set by the run")))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `cdc2024` tuned on 0.2 s episodes, one generation, `population` candidates.
    fn short(population: usize) -> Scenario {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/cdc2024.toml");
        let mut s = Scenario::from_file(path).unwrap();
        s.set_duration(0.2)
            .unwrap()
            .set_tune_episode(0.2, (0.1, 0.2))
            .unwrap()
            .set_population(population)
            .unwrap()
            .set_generations(1)
            .unwrap();
        s
    }

    #[test]
    fn resume_with_another_population_size_is_rejected() {
        let cp = short(4)
            .search(SearchOptions::default(), &mut |_| {})
            .unwrap()
            .result
            .checkpoint;
        let options = SearchOptions {
            checkpoint: Some(cp),
            ..SearchOptions::default()
        };
        let e = short(6).search(options, &mut |_| {}).unwrap_err();
        assert!(
            e.to_string().contains("population size is 4, expected 6"),
            "{e}"
        );
    }
}
