//! The [`Executor`]: owns the optimization loop — initial population, budgets, parallel
//! evaluation, observers, checkpoints and resume.
//!
//! Reproducibility: all random numbers come from one [`ChaCha8Rng`] seeded with
//! `seed_from_u64(seed)` and are drawn only in the serial parts (initial population, the
//! optimizer's update step). Evaluations run in parallel but write into fixed slots, so the
//! history does not depend on the thread count. The wall-time budget is the one exception: where
//! it stops a run depends on the machine, so a run stopped by it is not reproducible (its
//! history up to that point is).
//!
//! **Initial population (random-number order):** member 0 is the start point clamped into the
//! bounds (if one is given and not switched off); every other member, candidate by candidate and
//! variable by variable, is `lower + u (upper − lower)` with `u ~ U[0, 1)`. Then the optimizer's
//! draws follow, generation after generation, on the same stream.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::error::TuneError;
use super::evaluator::Evaluator;
use super::observer::{GenerationRecord, Observer, ObserverMode, Progress};
use super::optimizer::{Optimizer, Population, check_bounds, initial_positions};
use super::problem::Problem;

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// The generation budget is used up.
    MaxGenerations,
    /// The next generation would exceed the evaluation budget.
    MaxEvaluations,
    /// The wall-time budget is used up (not reproducible).
    MaxTime,
    /// The best cost reached the target (`best ≤ target`).
    TargetReached,
    /// The best cost did not strictly improve for the configured number of generations.
    Stalled,
    /// The stop flag was raised (e.g. Ctrl-C).
    Interrupted,
}

/// Everything needed to continue a run exactly: population and costs, the optimizer's state,
/// the RNG state, the counters and the history. It holds no clock reading.
///
/// Floats are serialised as exact decimal strings, so a checkpoint written with any serde format
/// resumes bit for bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint<S> {
    /// Name of the optimizer that wrote it.
    pub algorithm: String,
    /// The population after generation `generation`.
    pub population: Population,
    /// The optimizer's state (e.g. SAMP-JAYA's `m`).
    pub state: S,
    /// The random-number generator, positioned after the last draw.
    pub rng: ChaCha8Rng,
    /// Generations completed (0 = only the initial population).
    pub generation: u64,
    /// Evaluations used, the initial population included.
    pub evaluations: u64,
    /// Evaluations so far that returned `+∞` or NaN.
    pub diverged: u64,
    /// Generations since the best cost last strictly improved.
    pub stall: u64,
    /// One row per generation, generation 0 first.
    pub history: Vec<GenerationRecord>,
}

/// The outcome of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneResult<S> {
    /// Best candidate found.
    pub best_x: Vec<f64>,
    /// Its cost (`+∞` only if every candidate diverged).
    pub best_cost: f64,
    /// One row per generation, generation 0 (the initial population) first.
    pub history: Vec<GenerationRecord>,
    /// Generations completed.
    pub generations: u64,
    /// Evaluations used, the initial population included.
    pub evaluations: u64,
    /// Evaluations that returned `+∞` or NaN.
    pub diverged: u64,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// The final state; [`Executor::resume`] it with a larger budget to continue.
    pub checkpoint: Checkpoint<S>,
}

impl<S> TuneResult<S> {
    /// The generation in which the final best cost was first reached (0: the initial
    /// population).
    pub fn best_generation(&self) -> u64 {
        let last = self.history.last().map_or(f64::INFINITY, |r| r.best_cost);
        self.history
            .iter()
            .find(|r| r.best_cost == last)
            .map_or(0, |r| r.generation)
    }
}

type CheckpointSink<'a, S> = Box<dyn FnMut(&Checkpoint<S>) + 'a>;

/// Owns the loop around an [`Optimizer`] on a [`Problem`] (argmin's `Executor`).
///
/// ```
/// use sbfc::tune::{Executor, Jaya, Problem, StopReason};
///
/// struct Sphere(Vec<(f64, f64)>);
/// impl Problem for Sphere {
///     fn bounds(&self) -> &[(f64, f64)] { &self.0 }
///     fn cost(&self, x: &[f64]) -> f64 { x.iter().map(|v| (v - 1.0).powi(2)).sum() }
/// }
///
/// let problem = Sphere(vec![(0.01, 5.0); 3]);
/// let result = Executor::new(&problem, Jaya)
///     .population(10)
///     .seed(0)
///     .start_point(vec![2.0, 2.0, 2.0])
///     .max_generations(300)
///     .target_cost(1e-6)
///     .run()
///     .unwrap();
/// assert_eq!(result.stop_reason, StopReason::TargetReached);
/// assert!(result.best_cost <= 1e-6);
/// assert_eq!(result.history[0].generation, 0);
/// ```
pub struct Executor<'a, P: Problem + ?Sized, O: Optimizer> {
    problem: &'a P,
    optimizer: O,
    population: usize,
    seed: u64,
    start_point: Option<Vec<f64>>,
    include_start_point: bool,
    max_generations: Option<u64>,
    max_evaluations: Option<u64>,
    max_time: Option<Duration>,
    target_cost: Option<f64>,
    stall_generations: Option<u64>,
    threads: Option<usize>,
    stop: Option<&'a AtomicBool>,
    observers: Vec<(Box<dyn Observer + 'a>, ObserverMode)>,
    checkpoints: Option<(u64, CheckpointSink<'a, O::State>)>,
}

impl<'a, P: Problem + ?Sized, O: Optimizer> Executor<'a, P, O> {
    /// Default population size.
    pub const DEFAULT_POPULATION: usize = 20;

    /// An executor for `optimizer` on `problem`: population 20, seed 0, no start point, no
    /// budget yet (at least one of generations, evaluations or wall time must be set), rayon's
    /// global pool.
    pub fn new(problem: &'a P, optimizer: O) -> Self {
        Self {
            problem,
            optimizer,
            population: Self::DEFAULT_POPULATION,
            seed: 0,
            start_point: None,
            include_start_point: true,
            max_generations: None,
            max_evaluations: None,
            max_time: None,
            target_cost: None,
            stall_generations: None,
            threads: None,
            stop: None,
            observers: Vec::new(),
            checkpoints: None,
        }
    }

    /// Population size (≥ 2 for JAYA and TLBO, ≥ 4 for SAMP-JAYA).
    pub fn population(mut self, size: usize) -> Self {
        self.population = size;
        self
    }

    /// Seed of the [`ChaCha8Rng`] (`seed_from_u64`). Ignored by [`Executor::resume`], which
    /// restores the RNG from the checkpoint.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// A start point (e.g. the scenario's gains). By default it becomes member 0 of the initial
    /// population, clamped into the bounds, so the result is never worse than it.
    pub fn start_point(mut self, x: Vec<f64>) -> Self {
        self.start_point = Some(x);
        self
    }

    /// Whether the start point is member 0 (default `true`). With `false` (or no start point)
    /// the whole initial population is uniform in the bounds.
    pub fn include_start_point(mut self, include: bool) -> Self {
        self.include_start_point = include;
        self
    }

    /// Stop after this many generations (generation 0, the initial population, not counted).
    pub fn max_generations(mut self, generations: u64) -> Self {
        self.max_generations = Some(generations);
        self
    }

    /// Stop before a generation that would exceed this many evaluations (initial population
    /// included).
    pub fn max_evaluations(mut self, evaluations: u64) -> Self {
        self.max_evaluations = Some(evaluations);
        self
    }

    /// Stop after this wall time (counted from the call to `run`, initial population included),
    /// checked between generations. **Not reproducible**: where it stops depends on the
    /// machine. On resume the clock restarts: the checkpoint holds no clock reading.
    pub fn max_time(mut self, time: Duration) -> Self {
        self.max_time = Some(time);
        self
    }

    /// Stop as soon as the best cost is `≤ target`.
    pub fn target_cost(mut self, target: f64) -> Self {
        self.target_cost = Some(target);
        self
    }

    /// Stop when the best cost has not strictly improved for `generations` generations.
    pub fn stall_generations(mut self, generations: u64) -> Self {
        self.stall_generations = Some(generations);
        self
    }

    /// Evaluate in a dedicated rayon pool of `threads` threads (`1` = in the calling thread).
    /// Without this call, rayon's global pool is used. The result does not depend on it.
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads);
        self
    }

    /// A flag checked before every candidate's evaluation; raising it (e.g. from a Ctrl-C
    /// handler) stops the run at once with [`StopReason::Interrupted`]. The generation it cuts
    /// short is discarded, so the result and its checkpoint are those of the last whole
    /// generation and a resume redoes the cut one bit for bit; raised before the initial
    /// population is whole, the run ends with [`TuneError::Interrupted`].
    pub fn stop_flag(mut self, flag: &'a AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// Add an observer called according to `mode`.
    pub fn observer(mut self, observer: impl Observer + 'a, mode: ObserverMode) -> Self {
        self.observers.push((Box::new(observer), mode));
        self
    }

    /// Emit a checkpoint after generations `0, every, 2·every, …` (`every ≥ 1`; 0 disables).
    pub fn checkpoint_every(
        mut self,
        every: u64,
        sink: impl FnMut(&Checkpoint<O::State>) + 'a,
    ) -> Self {
        self.checkpoints = (every > 0).then(|| (every, Box::new(sink) as CheckpointSink<'a, _>));
        self
    }

    /// Validate the settings, evaluate the initial population and run until a budget, the
    /// target, the stall limit or the stop flag ends it.
    pub fn run(mut self) -> Result<TuneResult<O::State>, TuneError> {
        let started = Instant::now();
        self.validate()?;
        let evaluator = self.evaluator()?;
        let bounds = self.problem.bounds();
        let (n, d) = (self.population, bounds.len());

        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let start = self
            .start_point
            .as_deref()
            .filter(|_| self.include_start_point);
        let x = initial_positions(&mut rng, n, bounds, start);
        let mut cost = vec![0.0; n];
        evaluator.evaluate(self.problem, d, &x, &mut cost, self.stop);
        if self.stopped() {
            return Err(TuneError::Interrupted);
        }
        let diverged = count_infinite(&cost) as u64;
        let population = Population::new(d, x, cost);

        let mut cp = Checkpoint {
            algorithm: self.optimizer.name().to_owned(),
            state: self.optimizer.init_state(n),
            rng,
            generation: 0,
            evaluations: n as u64,
            diverged,
            stall: 0,
            history: Vec::new(),
            population,
        };
        let record = record(&cp);
        cp.history.push(record);
        self.after_generation(&cp, true);
        self.drive(cp, &evaluator, started)
    }

    /// Continue from `checkpoint` with this executor's budgets (which count from the start of
    /// the original run: generations and evaluations are totals). A run resumed from the
    /// checkpoint of generation `g` ends bit-identical to the uninterrupted run.
    pub fn resume(
        mut self,
        checkpoint: Checkpoint<O::State>,
    ) -> Result<TuneResult<O::State>, TuneError> {
        let started = Instant::now();
        let n = checkpoint.population.len();
        self.population = n;
        self.validate()?;
        let mismatch = |field, expected: String, found: String| TuneError::CheckpointMismatch {
            field,
            expected,
            found,
        };
        if checkpoint.algorithm != self.optimizer.name() {
            return Err(mismatch(
                "algorithm",
                self.optimizer.name().to_owned(),
                checkpoint.algorithm,
            ));
        }
        if !self.optimizer.state_matches(&checkpoint.state) {
            return Err(mismatch(
                "optimizer state",
                self.optimizer.name().to_owned(),
                format!("{:?}", checkpoint.state),
            ));
        }
        let d = self.problem.bounds().len();
        if checkpoint.population.dimension() != d {
            return Err(mismatch(
                "dimension",
                d.to_string(),
                checkpoint.population.dimension().to_string(),
            ));
        }
        checkpoint.population.check(self.problem.bounds())?;
        if checkpoint.history.len() as u64 != checkpoint.generation.saturating_add(1) {
            return Err(mismatch(
                "history length",
                checkpoint.generation.saturating_add(1).to_string(),
                checkpoint.history.len().to_string(),
            ));
        }
        self.check_counters(&checkpoint)?;
        let evaluator = self.evaluator()?;
        self.drive(checkpoint, &evaluator, started)
    }

    /// The counters of `cp` are those of a run that reached its generation: every generation
    /// in the history once, in order, and the evaluations those generations cost.
    fn check_counters(&self, cp: &Checkpoint<O::State>) -> Result<(), TuneError> {
        let invalid = |m: String| Err(TuneError::CheckpointInvalid(m));
        if let Some((k, r)) = cp
            .history
            .iter()
            .enumerate()
            .find(|(k, r)| r.generation != *k as u64)
        {
            return invalid(format!(
                "history row {k} is for generation {}, expected {k}",
                r.generation
            ));
        }
        let n = cp.population.len() as u64;
        let per_generation = self.optimizer.evaluations_per_generation(n as usize);
        let expected = cp
            .generation
            .checked_mul(per_generation)
            .and_then(|e| e.checked_add(n));
        if expected != Some(cp.evaluations)
            || cp.history.last().map(|r| r.evaluations) != Some(cp.evaluations)
        {
            return invalid(format!(
                "{} evaluations after generation {} of a population of {n}, expected {} \
                 ({n} + {per_generation} per generation), the last history row saying the same",
                cp.evaluations,
                cp.generation,
                expected.map_or("more than 2⁶⁴".into(), |e| e.to_string())
            ));
        }
        if cp.diverged > cp.evaluations || cp.stall > cp.generation {
            return invalid(format!(
                "{} diverged of {} evaluations and a stall of {} generations after generation {}",
                cp.diverged, cp.evaluations, cp.stall, cp.generation
            ));
        }
        let best = cp.population.best_cost();
        let recorded = cp.history.last().map_or(best, |r| r.best_cost);
        if recorded.to_bits() != best.to_bits() {
            return invalid(format!(
                "the population's best cost is {best}, the last history row says {recorded}"
            ));
        }
        Ok(())
    }

    fn validate(&self) -> Result<(), TuneError> {
        let bounds = self.problem.bounds();
        check_bounds(bounds)?;
        self.optimizer.check_bounds(bounds)?;
        let minimum = self.optimizer.min_population();
        if self.population < minimum {
            return Err(TuneError::PopulationTooSmall {
                algorithm: self.optimizer.name(),
                size: self.population,
                minimum,
            });
        }
        if self
            .population
            .checked_mul(bounds.len())
            .is_none_or(|v| v > super::MAX_POPULATION_VALUES)
        {
            return Err(TuneError::PopulationTooLarge {
                size: self.population,
                dimension: bounds.len(),
                maximum: super::MAX_POPULATION_VALUES,
            });
        }
        if self.max_generations.is_none()
            && self.max_evaluations.is_none()
            && self.max_time.is_none()
        {
            return Err(TuneError::NoBudget);
        }
        if self.max_generations == Some(0) {
            return Err(TuneError::ZeroBudget {
                budget: "generation",
            });
        }
        if self.max_time == Some(Duration::ZERO) {
            return Err(TuneError::ZeroBudget {
                budget: "wall-time",
            });
        }
        if self.stall_generations == Some(0) {
            return Err(TuneError::ZeroBudget { budget: "stall" });
        }
        match self.max_evaluations {
            Some(0) => {
                return Err(TuneError::ZeroBudget {
                    budget: "evaluation",
                });
            }
            Some(budget) if budget < self.population as u64 => {
                return Err(TuneError::EvaluationBudgetTooSmall {
                    budget,
                    required: self.population as u64,
                });
            }
            _ => {}
        }
        if self.threads == Some(0) {
            return Err(TuneError::ZeroThreads);
        }
        if let Some(start) = &self.start_point {
            if start.len() != bounds.len() {
                return Err(TuneError::StartPointDimension {
                    len: start.len(),
                    dimension: bounds.len(),
                });
            }
            if let Some((index, &value)) = start.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(TuneError::NonFiniteStartPoint { index, value });
            }
        }
        Ok(())
    }

    fn evaluator(&self) -> Result<Evaluator, TuneError> {
        Evaluator::new(self.threads)
    }

    /// Whether the stop flag is raised.
    fn stopped(&self) -> bool {
        self.stop.is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// The stop test run before every generation, in this order: target, stall, stop flag,
    /// generations, evaluations, wall time.
    fn stop_reason(&self, cp: &Checkpoint<O::State>, started: Instant) -> Option<StopReason> {
        let best = cp.population.best_cost();
        if self.target_cost.is_some_and(|t| best <= t) {
            return Some(StopReason::TargetReached);
        }
        if self.stall_generations.is_some_and(|s| cp.stall >= s) {
            return Some(StopReason::Stalled);
        }
        if self.stopped() {
            return Some(StopReason::Interrupted);
        }
        if self.max_generations.is_some_and(|g| cp.generation >= g) {
            return Some(StopReason::MaxGenerations);
        }
        let next = cp.evaluations
            + self
                .optimizer
                .evaluations_per_generation(cp.population.len());
        if self.max_evaluations.is_some_and(|e| next > e) {
            return Some(StopReason::MaxEvaluations);
        }
        if self.max_time.is_some_and(|t| started.elapsed() >= t) {
            return Some(StopReason::MaxTime);
        }
        None
    }

    fn drive(
        mut self,
        mut cp: Checkpoint<O::State>,
        evaluator: &Evaluator,
        started: Instant,
    ) -> Result<TuneResult<O::State>, TuneError> {
        let bounds = self.problem.bounds();
        let d = bounds.len();
        let stop_reason = loop {
            if let Some(reason) = self.stop_reason(&cp, started) {
                break reason;
            }
            let previous_best = cp.population.best_cost();
            // What a generation changes, to be put back if the stop flag cuts it short: the
            // checkpoint then is the last whole generation, and a resume redoes this one.
            let before = (
                cp.population.clone(),
                cp.state.clone(),
                cp.rng.clone(),
                cp.evaluations,
                cp.diverged,
            );
            {
                let Checkpoint {
                    population,
                    state,
                    rng,
                    evaluations,
                    diverged,
                    ..
                } = &mut cp;
                let problem = self.problem;
                let mut uniform = || rng.random::<f64>();
                let stop = self.stop;
                let mut evaluate = |batch: &[f64], cost: &mut [f64]| {
                    evaluator.evaluate(problem, d, batch, cost, stop);
                    *evaluations += cost.len() as u64;
                    *diverged += count_infinite(cost) as u64;
                };
                self.optimizer
                    .step(state, population, bounds, &mut uniform, &mut evaluate);
            }
            if self.stopped() {
                (cp.population, cp.state, cp.rng, cp.evaluations, cp.diverged) = before;
                break StopReason::Interrupted;
            }
            cp.generation += 1;
            let new_best = cp.population.best_cost() < previous_best;
            cp.stall = if new_best { 0 } else { cp.stall + 1 };
            let row = record(&cp);
            cp.history.push(row);
            self.after_generation(&cp, new_best);
        };
        let best = cp.population.best_index();
        Ok(TuneResult {
            best_x: cp.population.member(best).to_vec(),
            best_cost: cp.population.cost(best),
            history: cp.history.clone(),
            generations: cp.generation,
            evaluations: cp.evaluations,
            diverged: cp.diverged,
            stop_reason,
            checkpoint: cp,
        })
    }

    fn after_generation(&mut self, cp: &Checkpoint<O::State>, new_best: bool) {
        let record = cp.history.last().expect("history has generation 0");
        let progress = Progress {
            algorithm: self.optimizer.name(),
            record,
            new_best,
        };
        for (observer, mode) in &mut self.observers {
            if mode.fires(cp.generation, new_best) {
                observer.observe(&progress);
            }
        }
        if let Some((every, sink)) = &mut self.checkpoints
            && cp.generation.is_multiple_of(*every)
        {
            sink(cp);
        }
    }
}

fn count_infinite(cost: &[f64]) -> usize {
    cost.iter().filter(|&&c| c == f64::INFINITY).count()
}

fn record<S>(cp: &Checkpoint<S>) -> GenerationRecord {
    let p = &cp.population;
    let best = p.best_index();
    let (sum, finite) = p
        .costs()
        .iter()
        .filter(|c| c.is_finite())
        .fold((0.0, 0usize), |(s, k), &c| (s + c, k + 1));
    GenerationRecord {
        generation: cp.generation,
        evaluations: cp.evaluations,
        best_cost: p.cost(best),
        mean_cost: if finite > 0 {
            sum / finite as f64
        } else {
            f64::INFINITY
        },
        worst_cost: p.cost(p.worst_index()),
        best_x: p.member(best).to_vec(),
        infinite: count_infinite(p.costs()),
        diverged: cp.diverged,
    }
}

#[cfg(test)]
mod tests {
    //! Resume refuses a checkpoint whose content no run can reach (issue 10): each test edits
    //! a real checkpoint the way a damaged or hand-edited file would.

    use super::*;
    use crate::tune::Jaya;

    struct Sphere(Vec<(f64, f64)>);
    impl Problem for Sphere {
        fn bounds(&self) -> &[(f64, f64)] {
            &self.0
        }
        fn cost(&self, x: &[f64]) -> f64 {
            x.iter().map(|v| (v - 1.0).powi(2)).sum()
        }
    }

    fn sphere() -> Sphere {
        Sphere(vec![(0.01, 5.0); 3])
    }

    fn executor(p: &Sphere) -> Executor<'_, Sphere, Jaya> {
        Executor::new(p, Jaya)
            .population(4)
            .seed(1)
            .max_generations(6)
    }

    /// The checkpoint after 2 of [`executor`]'s generations, as JSON.
    fn after_two(p: &Sphere) -> serde_json::Value {
        let cp = executor(p).max_generations(2).run().unwrap().checkpoint;
        serde_json::to_value(&cp).unwrap()
    }

    /// The checkpoint after 2 generations, edited by `edit`, then resumed.
    fn resume_edited(edit: impl Fn(&mut serde_json::Value)) -> TuneError {
        let p = sphere();
        let mut v = after_two(&p);
        edit(&mut v);
        let cp: Checkpoint<()> = serde_json::from_value(v).unwrap();
        executor(&p).resume(cp).unwrap_err()
    }

    fn message(e: TuneError) -> String {
        assert!(matches!(e, TuneError::CheckpointInvalid(_)), "{e:?}");
        e.to_string()
    }

    #[test]
    fn resume_rejects_nan_gains() {
        let e = message(resume_edited(|v| v["population"]["x"][4] = "NaN".into()));
        assert!(e.contains("member 1, variable 1 is NaN"), "{e}");
    }

    #[test]
    fn resume_rejects_negative_gains() {
        let e = message(resume_edited(|v| v["population"]["x"][2] = "-3".into()));
        assert!(
            e.contains("member 0, variable 2 is -3, outside its bounds [0.01, 5]"),
            "{e}"
        );
    }

    #[test]
    fn resume_rejects_nan_costs() {
        let e = message(resume_edited(|v| v["population"]["cost"][3] = "NaN".into()));
        assert!(e.contains("member 3 has cost NaN"), "{e}");
    }

    #[test]
    fn short_population_vector_names_the_member() {
        let e = message(resume_edited(|v| {
            v["population"]["x"].as_array_mut().unwrap().pop();
        }));
        assert!(
            e.contains("4 members × 3 variables = 12 positions, but 11 positions"),
            "{e}"
        );
        assert!(e.contains("member 3 has 2 of its 3"), "{e}");
    }

    #[test]
    fn resume_rejects_inconsistent_counters() {
        let e = message(resume_edited(|v| v["evaluations"] = 100.into()));
        assert!(e.contains("100 evaluations after generation 2"), "{e}");
        let e = message(resume_edited(|v| v["history"][1]["generation"] = 5.into()));
        assert!(e.contains("history row 1 is for generation 5"), "{e}");
        let e = message(resume_edited(|v| v["stall"] = 9.into()));
        assert!(e.contains("a stall of 9 generations"), "{e}");
    }

    #[test]
    fn huge_population_is_refused_before_allocation() {
        let p = sphere();
        let e = executor(&p).population(100_000_000).run().unwrap_err();
        assert!(
            matches!(
                e,
                TuneError::PopulationTooLarge {
                    size: 100_000_000,
                    dimension: 3,
                    ..
                }
            ),
            "{e:?}"
        );
    }

    #[test]
    fn an_unedited_checkpoint_resumes() {
        let p = sphere();
        let full = executor(&p).run().unwrap();
        let resumed = executor(&p)
            .resume(serde_json::from_value(after_two(&p)).unwrap())
            .unwrap();
        assert_eq!(resumed.checkpoint, full.checkpoint);
    }
}
