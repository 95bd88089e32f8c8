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
    Active, Initial, Log, OnlineError, OnlineEvent, OnlineResult, RolloutModel, Row, Run, search,
};
use crate::actuator::{Actuators, JointFaults};
use crate::control::{Controller, Sbfc, SbfcState, Tunable};
use crate::disturbance::{Disturbance, Entry};
use crate::dynamics::{LaneDynamics, Manipulator};
use crate::sim::batch::{BatchSimulator, Lane, Width};
use crate::sim::metrics::{CostAccumulator, CostKind};
use crate::sim::{self, LoopState, Outcome, Plant, Simulator, Task};
use crate::tune::{Algorithm, Evaluator, Optimizer, Population, Problem};

/// Rolling candidates out from one snapshot: a [`Problem`], so that the offline executor's
/// parallel evaluator runs it (fixed slots, NaN → `+∞`).
pub(super) struct Rollouts<'a, M, C: Controller> {
    plant: &'a Plant<M>,
    task: &'a Task,
    base: &'a C,
    snapshot: &'a LoopState<C::State>,
    /// Scored samples `[from, end)`.
    window: (u64, u64),
    kind: CostKind,
    bounds: &'a [(f64, f64)],
    /// The batched rollouts, when the controller has a lane form ([`rollout_batch`]).
    batch: Option<RolloutBatch<M, C>>,
}

/// [`Rollouts::rollout`] of every row of `xs` at once, into `out` (docs/batch.md).
pub(super) type RolloutBatch<M, C> =
    for<'r, 's> fn(&'s Rollouts<'r, M, C>, &[f64], &mut [Option<(f64, f64)>]);

/// The batched rollouts for SBFC (recognised at run time, as in `Episode::batched`); `None`
/// for other controllers, which roll out one scalar simulation per candidate.
pub(super) fn rollout_batch<M, C>() -> Option<RolloutBatch<M, C>>
where
    M: LaneDynamics,
    C: Tunable + 'static,
    C::State: 'static,
{
    (std::any::TypeId::of::<C>() == std::any::TypeId::of::<Sbfc>())
        .then_some(batched_rollouts::<M, C> as RolloutBatch<M, C>)
}

/// The rollouts of SBFC candidates from the snapshot in lock-step on the batched simulator:
/// each lane bit for bit [`Rollouts::rollout`]'s scalar run (its cost window and peak error).
fn batched_rollouts<M, C>(r: &Rollouts<'_, M, C>, xs: &[f64], out: &mut [Option<(f64, f64)>])
where
    M: LaneDynamics,
    C: Tunable + 'static,
    C::State: 'static,
{
    use std::any::Any;
    // Tasks the batched simulator refuses (an oracle's sensors or timing) roll out scalar.
    let (Some(base), Some(snapshot), Ok(sim)) = (
        (r.base as &dyn Any).downcast_ref::<Sbfc>(),
        (r.snapshot as &dyn Any).downcast_ref::<LoopState<SbfcState>>(),
        BatchSimulator::new(r.plant, r.task),
    ) else {
        for (o, x) in out.iter_mut().zip(xs.chunks_exact(r.bounds.len())) {
            *o = r.rollout(x);
        }
        return;
    };
    let ts = r.task.control_period();
    let mut controllers = Vec::with_capacity(out.len());
    let mut slots = Vec::with_capacity(out.len());
    for (i, x) in xs.chunks_exact(r.bounds.len()).enumerate() {
        out[i] = None;
        if let Ok(c) = base.with_gain_vector(x)
            && c.check_period(ts).is_ok()
        {
            controllers.push(c);
            slots.push(i);
        }
    }
    let sim = sim.with_cost(r.kind, r.window);
    let lanes: Vec<Lane<'_>> = controllers
        .iter()
        .map(|c| Lane::new(c).from_state(snapshot))
        .collect();
    let mut results = sim.results(lanes.len());
    if sim.run(&lanes, r.window.1, &mut results).is_err() {
        return;
    }
    for (slot, res) in slots.into_iter().zip(&results) {
        if let Outcome::Completed { .. } = res.outcome {
            out[slot] = Some((res.cost.cost(), res.peak_e1));
        }
    }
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

impl<M: Manipulator, C: Tunable> Rollouts<'_, M, C> {
    /// `pick` of the rollout of every row of `xs` (batched if possible) into `costs`.
    fn scores(&self, xs: &[f64], costs: &mut [f64], pick: fn((f64, f64)) -> f64) {
        match self.batch {
            Some(batch) => {
                let mut out = vec![None; costs.len()];
                batch(self, xs, &mut out);
                for (c, o) in costs.iter_mut().zip(out) {
                    *c = o.map_or(f64::INFINITY, pick);
                }
            }
            None => {
                for (c, x) in costs.iter_mut().zip(xs.chunks_exact(self.bounds.len())) {
                    *c = self.rollout(x).map_or(f64::INFINITY, pick);
                }
            }
        }
    }

    /// A chunk of the batched simulator's width when batched, else 1.
    fn chunk(&self) -> usize {
        self.batch.map_or(1, |_| Width::from_env().lanes())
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

    fn cost_batch(&self, xs: &[f64], costs: &mut [f64]) {
        self.scores(xs, costs, |(j, _)| j);
    }

    fn batch_size(&self) -> usize {
        self.chunk()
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

    fn cost_batch(&self, xs: &[f64], costs: &mut [f64]) {
        self.0.scores(xs, costs, |(_, peak)| peak);
    }

    fn batch_size(&self) -> usize {
        self.0.chunk()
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

/// The optimizer's side of the look-ahead: the rollout model, the population and its
/// bookkeeping between updates.
struct Lookahead<'a, M: Manipulator, C: Controller> {
    run: &'a Run<'a, M, C>,
    evaluator: &'a Evaluator,
    /// Rollout length in samples.
    horizon: u64,
    /// The robot, limits and estimated uncertainty the rollouts assume.
    plant: Plant<M>,
    /// The task the rollouts run: the real loop's, with ideal sensors and timing unless the
    /// model is the oracle (docs/sensors.md, "Rollouts").
    task: Task,
    estimator: Option<UncertaintyEstimator<M>>,
    population: Population,
    opt_state: <Algorithm as Optimizer>::State,
    /// Positions of one batch: the population and maybe the incumbent.
    batch: Vec<f64>,
    cost: Vec<f64>,
    updates: u64,
    /// The batched rollouts, if the caller has them ([`Run::lookahead`]).
    rollouts: Option<RolloutBatch<M, C>>,
}

impl<'a, M, C> Lookahead<'a, M, C>
where
    M: Manipulator + Clone,
    C: Tunable + Clone,
{
    fn new(
        run: &'a Run<'a, M, C>,
        model: RolloutModel,
        horizon: u64,
        evaluator: &'a Evaluator,
        x0: Vec<f64>,
    ) -> Result<Self, OnlineError> {
        let (s, task, d) = (run.settings, run.task, run.d);
        let n = s.population;
        let plant = match model {
            RolloutModel::Oracle => run.plant.clone(),
            RolloutModel::Nominal | RolloutModel::Estimated { .. } => Plant {
                robot: run.model.clone(),
                actuators: run.plant.actuators.without_faults(),
                disturbance: Disturbance::None,
                entry: Entry::Torque,
                stops: Default::default(),
                payload: None,
            },
        };
        // A model is what the controller assumes: the exact state, applied at once. Only the
        // oracle simulates the real sensors and timing.
        let rollout_task = match model {
            RolloutModel::Oracle => task.clone(),
            RolloutModel::Nominal | RolloutModel::Estimated { .. } => Task {
                sensors: Default::default(),
                timing: Default::default(),
                ..task.clone()
            },
        };
        Simulator::new(&plant, &rollout_task)?;
        let estimator = match model {
            RolloutModel::Estimated { memory } => Some(UncertaintyEstimator::new(
                run.model.clone(),
                run.plant.actuators.limits(),
                task.dt,
                task.control_every,
                memory,
            )),
            _ => None,
        };
        Ok(Self {
            run,
            evaluator,
            horizon,
            plant,
            task: rollout_task,
            estimator,
            population: Population::new(d, x0, vec![f64::INFINITY; n]),
            opt_state: s.algorithm.init_state(n),
            batch: Vec::with_capacity((n + 1) * d),
            cost: vec![0.0; n + 1],
            updates: 0,
            rollouts: None,
        })
    }

    /// One update at the snapshot `state` (module docs): maybe switches `active`.
    fn update(
        &mut self,
        state: &LoopState<C::State>,
        active: &mut Active<C>,
        watch: &Watch,
        arming: &mut Arming,
        log: &mut Log,
        rng: &mut ChaCha8Rng,
    ) -> Result<(), OnlineError> {
        let (run, s, d) = (self.run, self.run.settings, self.run.d);
        let n = s.population;
        let k = state.k;
        let t = run.task.time(k);
        if let Some(e) = &self.estimator {
            let faults = e
                .effectiveness()
                .iter()
                .map(|l| JointFaults::constant(1.0 - l, 0.0))
                .collect::<Result<Vec<_>, _>>()?;
            self.plant.actuators = Actuators::new(faults, run.plant.actuators.limits().to_vec())?;
            self.plant.disturbance = Disturbance::Constant(e.offset().to_vec());
        }
        let problem = Rollouts {
            plant: &self.plant,
            task: &self.task,
            base: run.base,
            snapshot: state,
            window: (run.score_start(k, self.horizon), k + self.horizon),
            kind: s.cost,
            bounds: &s.bounds,
            batch: self.rollouts,
        };
        // The population and the incumbent, from this snapshot, in one batch.
        let population = &mut self.population;
        let member = (0..n).find(|&i| population.member(i) == active.gains.as_slice());
        self.batch.clear();
        self.batch.extend_from_slice(population.positions());
        if member.is_none() {
            self.batch.extend_from_slice(&active.gains);
        }
        let m = self.batch.len() / d;
        let cost = &mut self.cost[..m];
        self.evaluator
            .evaluate(&problem, d, &self.batch, cost, None);
        log.count(cost);
        let incumbent_cost = member.map_or(self.cost[n], |i| self.cost[i]);
        population.set_costs(&self.cost[..n]);
        let mut uniform = || rng.random::<f64>();
        s.algorithm.step(
            &mut self.opt_state,
            population,
            &s.bounds,
            &mut uniform,
            &mut |x: &[f64], c: &mut [f64]| {
                self.evaluator.evaluate(&problem, d, x, c, None);
                log.count(c);
            },
        );
        self.updates += 1;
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
            self.evaluator
                .evaluate(&Peaks(&problem), d, &pair, &mut peak, None);
            log.rollouts += 2;
            switched = peak[1] <= peak[0];
        }
        if switched {
            let gains = population.member(best).to_vec();
            active.set(run.base, &gains, t)?;
            arming.switched(k);
            log.events.push(OnlineEvent::Switch {
                t,
                incumbent_cost,
                challenger_cost: best_cost,
                gains,
            });
        }
        let row = Row {
            incumbent_cost,
            switched,
            trusted,
            gains: &active.gains,
        };
        log.record(t, self.updates, population, row);
        Ok(())
    }
}

impl<M: Manipulator + Clone, C: Tunable + Clone> Run<'_, M, C> {
    /// The look-ahead strategy over the whole task (module docs), the rollouts batched by
    /// `rollouts` if given (from [`rollout_batch`]; the same results, bit for bit).
    pub(super) fn lookahead<O: sim::Observer>(
        &self,
        model: RolloutModel,
        (period, horizon): (u64, u64),
        evaluator: &Evaluator,
        initial: Initial,
        observer: &mut O,
        rollouts: Option<RolloutBatch<M, C>>,
    ) -> Result<OnlineResult, OnlineError> {
        let run = self;
        let mut log = Log::new();
        let (s, task) = (run.settings, run.task);
        let steps = task.steps();
        let tune_end = run.tune_end();
        let mut sim = Simulator::new(run.plant, task)?;
        let mut active = Active::new(run.base, initial.start)?;
        let mut state = sim.initial_state(&active.controller)?;
        let mut tuner = Lookahead::new(run, model, horizon, evaluator, initial.population)?;
        tuner.rollouts = rollouts;
        let mut rng = initial.rng;
        let mut watch = run.watch();
        let mut arming = run.arming();

        let outcome = loop {
            let k = state.k;
            if k >= steps {
                break Outcome::Completed { k };
            }
            if arming.armed()
                && (k >= tune_end || s.max_updates.is_some_and(|m| tuner.updates >= m))
            {
                arming.finish(k, &mut log.events);
            }
            if arming.armed() {
                let began = Instant::now();
                tuner.update(&state, &mut active, &watch, &mut arming, &mut log, &mut rng)?;
                arming.maybe_idle(k, &watch, &mut log.events);
                log.worst_update_s = log.worst_update_s.max(began.elapsed().as_secs_f64());
            }
            let k_end = (k + period).min(steps);
            let segment = Instant::now();
            let outcome = sim.run_until(
                &active.controller,
                &mut state,
                k_end,
                &mut (&mut tuner.estimator, (&mut watch, &mut *observer)),
            );
            log.driving_s += segment.elapsed().as_secs_f64();
            if !matches!(outcome, Outcome::Completed { .. }) {
                break outcome;
            }
            if arming.maybe_rearm(state.k, &watch, &mut log.events) {
                tuner.population = search::refresh(&mut rng, s, &tuner.population, &active.gains);
            }
        };
        let rollout_steps = log.rollouts * horizon;
        Ok(log.finish(task, outcome, active, watch, rollout_steps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Batched rollouts from a snapshot (costs and peaks, through the parallel evaluator)
    /// are the scalar rollouts bit for bit, rejected gains included.
    #[test]
    fn batched_rollouts_are_the_scalar_rollouts() {
        use crate::control::{Gains, SbfcGains};
        let plant = crate::case_study::plant((0.1, 0.3));
        let task = crate::case_study::task(crate::reference::Omega::PiOver4, 1.0);
        let base = crate::case_study::sbfc(&plant.robot);
        let mut sim = Simulator::new(&plant, &task).unwrap();
        let mut state = sim.initial_state(&base).unwrap();
        sim.run_until(&base, &mut state, 2000, &mut ());
        let bounds = SbfcGains::default_bounds();
        let rollouts = |batch| Rollouts {
            plant: &plant,
            task: &task,
            base: &base,
            snapshot: &state,
            window: (2500, 4000),
            kind: CostKind::Rms,
            bounds: &bounds,
            batch,
        };
        let (scalar, batched) = (rollouts(None), rollouts(rollout_batch::<_, Sbfc>()));
        assert!(batched.batch.is_some() && batched.batch_size() > 1);
        let d = bounds.len();
        let mut xs: Vec<f64> = (0..11)
            .flat_map(|i| {
                let b = &bounds;
                (0..d).map(move |j| b[j].0 + (b[j].1 - b[j].0) * ((i * 3 + j) % 7) as f64 / 7.0)
            })
            .collect();
        // Forward Euler would lose φ̂ > 0 at this period: no lane, +∞.
        (xs[4], xs[6]) = (1e4, 10.0);
        for threads in [1, 2] {
            let evaluator = Evaluator::new(Some(threads)).unwrap();
            let mut got = [vec![0.0; 11], vec![0.0; 11]];
            let mut expected = got.clone();
            evaluator.evaluate(&batched, d, &xs, &mut got[0], None);
            evaluator.evaluate(&Peaks(&batched), d, &xs, &mut got[1], None);
            for (i, x) in xs.chunks_exact(d).enumerate() {
                expected[0][i] = scalar.cost(x);
                expected[1][i] = Peaks(&scalar).cost(x);
            }
            let bits =
                |v: &[Vec<f64>; 2]| v.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&expected), "{threads} thread(s)");
            assert_eq!(got[0][0], f64::INFINITY);
            assert!(got[0][1..].iter().all(|c| c.is_finite()), "{got:?}");
        }
    }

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
