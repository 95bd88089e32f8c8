//! The look-ahead strategy: paired rollouts from snapshots of the real loop (module docs of
//! [`super`]).
//!
//! At an update at sample `k` (every `period` samples while armed): take the snapshot; set the
//! model's uncertainty to the current `d̂`; roll out the population (its costs are refreshed
//! at this snapshot) and the incumbent (unless it is a member) in one parallel batch; run one
//! optimizer generation on the same snapshot (greedy acceptance on fresh costs); switch to the
//! population best if `J_best < (1 − margin) J_incumbent`; then the real loop runs to the
//! next update. Every rollout covers `[k, k + horizon)` and is scored over
//! `[k + ⌊score_from · horizon⌋, k + horizon)`.

use std::time::Instant;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::estimator::UncertaintyEstimator;
use super::watch::{Arming, Watch};
use super::{
    Active, OnlineError, OnlineEvent, OnlineRecord, OnlineResult, OnlineTiming, RolloutModel, Run,
    mean_finite, search, steps_of,
};
use crate::actuator::{Actuators, JointFaults};
use crate::control::{Controller, Tunable};
use crate::disturbance::{Disturbance, Entry};
use crate::dynamics::Manipulator;
use crate::sim::metrics::{CostAccumulator, CostKind};
use crate::sim::{self, LoopState, Outcome, Plant, Simulator, Task};
use crate::tune::{Evaluator, Optimizer, Population, Problem};

/// Rolling candidates out from one snapshot: a [`Problem`], so that the offline executor's
/// parallel evaluator runs it (fixed slots, NaN → `+∞`).
struct Rollouts<'a, M, C: Controller> {
    plant: &'a Plant<M>,
    task: &'a Task,
    base: &'a C,
    snapshot: &'a LoopState<C::State>,
    /// Scored samples `[from, end)`.
    window: (u64, u64),
    kind: CostKind,
    bounds: &'a [(f64, f64)],
}

impl<M: Manipulator, C: Tunable> Rollouts<'_, M, C> {
    /// `(J, peak ‖e1‖∞)` over the scored window of a rollout from the snapshot with gains `x`;
    /// `None` if the controller rejects them or the rollout diverges.
    fn rollout(&self, x: &[f64]) -> Option<(f64, f64)> {
        let controller = self.base.with_gain_vector(x).ok()?;
        let mut sim = Simulator::new(self.plant, self.task).ok()?;
        // Checks the control period (e.g. SBFC's forward-Euler condition) and sizes buffers.
        sim.initial_state(&controller).ok()?;
        let mut state = self.snapshot.clone();
        let mut acc = (
            CostAccumulator::new(self.kind, self.window, self.task.dt),
            PeakError::new(self.window),
        );
        match sim.run_until(&controller, &mut state, self.window.1, &mut acc) {
            Outcome::Completed { .. } => Some((acc.0.cost(), acc.1.peak)),
            _ => None,
        }
    }
}

impl<M: Manipulator, C: Tunable> Problem for Rollouts<'_, M, C> {
    fn bounds(&self) -> &[(f64, f64)] {
        self.bounds
    }

    /// `J` of [`Rollouts::rollout`]; `+∞` if there is none.
    fn cost(&self, x: &[f64]) -> f64 {
        self.rollout(x).map_or(f64::INFINITY, |(j, _)| j)
    }
}

/// The same rollouts, scored by their peak `‖e1‖∞` instead (for the switch test).
struct Peaks<'r, 'a, M, C: Controller>(&'r Rollouts<'a, M, C>);

impl<M: Manipulator, C: Tunable> Problem for Peaks<'_, '_, M, C> {
    fn bounds(&self) -> &[(f64, f64)] {
        self.0.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
        self.0.rollout(x).map_or(f64::INFINITY, |(_, peak)| peak)
    }
}

/// The largest `‖e1‖∞` over the samples `[from, end)`.
struct PeakError {
    window: (u64, u64),
    peak: f64,
}

impl PeakError {
    fn new(window: (u64, u64)) -> Self {
        Self { window, peak: 0.0 }
    }
}

impl sim::Observer for PeakError {
    #[inline]
    fn observe(&mut self, s: &sim::Sample<'_>) -> std::ops::ControlFlow<()> {
        if (self.window.0..self.window.1).contains(&s.k) {
            self.peak = self.peak.max(s.e1_inf());
        }
        std::ops::ControlFlow::Continue(())
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        false
    }
}

/// A model that predicts the incumbent far worse than the loop measures (`trust` × the last
/// watch cost) is wrong here, e.g. about a fault it cannot represent yet. Without a
/// measurement there is nothing to contradict it.
fn trusts(incumbent_cost: f64, measured: Option<f64>, trust: f64) -> bool {
    measured.is_none_or(|j| incumbent_cost <= trust * j)
}

/// The paired test: the challenger wins if it beats the incumbent by the margin on the same
/// snapshot.
fn wins(challenger_cost: f64, incumbent_cost: f64, margin: f64) -> bool {
    challenger_cost < (1.0 - margin) * incumbent_cost
}

#[allow(clippy::too_many_arguments)]
pub(super) fn run<M, C, O>(
    run: &Run<'_, M, C>,
    model: RolloutModel,
    (period, horizon): (u64, u64),
    evaluator: &Evaluator,
    start: Vec<f64>,
    x0: Vec<f64>,
    mut rng: ChaCha8Rng,
    observer: &mut O,
) -> Result<OnlineResult, OnlineError>
where
    M: Manipulator + Clone,
    C: Tunable + Clone,
    O: sim::Observer,
{
    let began = Instant::now();
    let (s, task, d) = (run.settings, run.task, run.d);
    let n = s.population;
    let steps = task.steps();
    let tune_end = run.tune_end();
    let mut sim = Simulator::new(run.plant, task)?;
    let mut active = Active::new(run.base, start)?;
    let mut state = sim.initial_state(&active.controller)?;

    let mut rollout_plant = match model {
        RolloutModel::Oracle => run.plant.clone(),
        RolloutModel::Nominal | RolloutModel::Estimated { .. } => Plant {
            robot: run.model.clone(),
            actuators: run.plant.actuators.without_faults(),
            disturbance: Disturbance::None,
            entry: Entry::Torque,
        },
    };
    Simulator::new(&rollout_plant, task)?;
    let mut estimator = match model {
        RolloutModel::Estimated { memory } => Some(UncertaintyEstimator::new(
            run.model.clone(),
            run.plant.actuators.limits(),
            task.dt,
            task.control_every,
            memory,
        )),
        _ => None,
    };
    let mut watch = Watch::new(s.cost, steps_of(s.watch_window, task.dt), task.dt);
    let mut arming = Arming::new(s.stall.map(|t| steps_of(t, task.dt)), s.rearm, task.dt);

    let mut population = Population::new(d, x0, vec![f64::INFINITY; n]);
    let mut opt_state = s.algorithm.init_state(n);
    let mut history: Vec<OnlineRecord> = Vec::new();
    let mut events: Vec<OnlineEvent> = Vec::new();
    let (mut rollouts, mut rejected) = (0u64, 0u64);
    let mut updates = 0u64;
    let mut worst_update = 0.0_f64;
    let mut real_loop_s = 0.0;
    let mut batch: Vec<f64> = Vec::with_capacity((n + 1) * d);
    let mut cost = vec![0.0; n + 1];
    let count = |c: &[f64], rollouts: &mut u64, rejected: &mut u64| {
        *rollouts += c.len() as u64;
        *rejected += c.iter().filter(|v| **v == f64::INFINITY).count() as u64;
    };

    let outcome = loop {
        let k = state.k;
        if k >= steps {
            break Outcome::Completed { k };
        }
        if arming.armed() && (k >= tune_end || s.max_updates.is_some_and(|m| updates >= m)) {
            arming.finish(k, &mut events);
        }
        if arming.armed() {
            let update_began = Instant::now();
            let t = task.time(k);
            if let Some(e) = &estimator {
                let faults = e
                    .effectiveness()
                    .iter()
                    .map(|l| JointFaults::constant(1.0 - l, 0.0))
                    .collect::<Result<Vec<_>, _>>()?;
                rollout_plant.actuators =
                    Actuators::new(faults, run.plant.actuators.limits().to_vec())?;
                rollout_plant.disturbance = Disturbance::Constant(e.offset().to_vec());
            }
            let snapshot = state.clone();
            let problem = Rollouts {
                plant: &rollout_plant,
                task,
                base: run.base,
                snapshot: &snapshot,
                window: (run.score_start(k, horizon), k + horizon),
                kind: s.cost,
                bounds: &s.bounds,
            };
            // The population and the incumbent, from this snapshot, in one batch.
            let member = (0..n).find(|&i| population.member(i) == active.gains.as_slice());
            batch.clear();
            batch.extend_from_slice(population.positions());
            if member.is_none() {
                batch.extend_from_slice(&active.gains);
            }
            let m = batch.len() / d;
            evaluator.evaluate(&problem, d, &batch, &mut cost[..m]);
            count(&cost[..m], &mut rollouts, &mut rejected);
            let incumbent_cost = member.map_or(cost[n], |i| cost[i]);
            population = Population::new(d, population.positions().to_vec(), cost[..n].to_vec());
            let mut uniform = || rng.random::<f64>();
            s.algorithm.step(
                &mut opt_state,
                &mut population,
                &s.bounds,
                &mut uniform,
                &mut |x: &[f64], c: &mut [f64]| {
                    evaluator.evaluate(&problem, d, x, c);
                    count(c, &mut rollouts, &mut rejected);
                },
            );
            updates += 1;
            let best = population.best_index();
            let best_cost = population.cost(best);
            let measured = watch.measured().last().map(|&(_, j)| j);
            let trusted = trusts(incumbent_cost, measured, s.trust);
            let mut switched = trusted && wins(best_cost, incumbent_cost, s.margin);
            if switched {
                // …and never at the price of position accuracy: the challenger's peak
                // `‖e1‖∞` over the scored window must not exceed the incumbent's.
                let pair = [active.gains.as_slice(), population.member(best)].concat();
                let mut peak = [0.0; 2];
                evaluator.evaluate(&Peaks(&problem), d, &pair, &mut peak);
                rollouts += 2;
                switched = peak[1] <= peak[0];
            }
            if switched {
                let gains = population.member(best).to_vec();
                active.set(run.base, &gains, t)?;
                arming.switched(k);
                events.push(OnlineEvent::Switch {
                    t,
                    incumbent_cost,
                    challenger_cost: best_cost,
                    gains,
                });
            }
            history.push(OnlineRecord {
                t,
                generation: updates,
                incumbent_cost,
                best_cost,
                mean_cost: mean_finite(population.costs()),
                infinite: population
                    .costs()
                    .iter()
                    .filter(|c| **c == f64::INFINITY)
                    .count(),
                switched,
                trusted,
                gains: active.gains.clone(),
            });
            arming.maybe_idle(k, &watch, &mut events);
            worst_update = worst_update.max(update_began.elapsed().as_secs_f64());
        }
        let k_end = (k + period).min(steps);
        let segment = Instant::now();
        let outcome = sim.run_until(
            &active.controller,
            &mut state,
            k_end,
            &mut (&mut estimator, (&mut watch, &mut *observer)),
        );
        real_loop_s += segment.elapsed().as_secs_f64();
        if !matches!(outcome, Outcome::Completed { .. }) {
            break outcome;
        }
        if arming.maybe_rearm(state.k, &watch, &mut events) {
            population = search::refresh(&mut rng, s, &population, &active.gains);
        }
    };

    let rollout_steps = rollouts * horizon;
    let simulated_s = task.time(outcome.samples());
    Ok(OnlineResult {
        outcome,
        history,
        events,
        final_gains: active.gains,
        switches: active.switches,
        measured: watch.into_measured(),
        rollouts,
        rejected,
        rollout_steps,
        timing: OnlineTiming {
            tuner_s: (began.elapsed().as_secs_f64() - real_loop_s).max(0.0),
            worst_update_s: worst_update,
            simulated_s,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_challenger_must_win_by_the_margin() {
        assert!(wins(0.94, 1.0, 0.05));
        assert!(!wins(0.95, 1.0, 0.05));
        assert!(!wins(1.0, 1.0, 0.0));
        assert!(!wins(f64::INFINITY, f64::INFINITY, 0.05));
        assert!(wins(1.0, f64::INFINITY, 0.05));
    }

    #[test]
    fn a_model_contradicted_by_the_measurements_is_not_trusted() {
        assert!(trusts(5.0, None, 10.0));
        assert!(trusts(10.0, Some(1.0), 10.0));
        assert!(!trusts(10.1, Some(1.0), 10.0));
        assert!(!trusts(f64::INFINITY, Some(1.0), 10.0));
        assert!(trusts(0.001, Some(1.0), 10.0));
    }
}
