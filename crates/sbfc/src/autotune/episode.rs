//! Episodic (offline) tuning: each candidate's cost is one closed-loop episode from the task's
//! initial state (docs/tuning.md, "Episodic (offline) tuning").

use std::any::Any;

use crate::control::{Controller, Sbfc, Tunable};
use crate::dynamics::{LaneDynamics, Manipulator};
use crate::sim::batch::{self, BatchSimulator, Lane};
use crate::sim::metrics::{CostAccumulator, CostKind};
use crate::sim::{Outcome, Plant, Simulator, Task};

use crate::tune::Problem;

/// How [`Episode`] evaluates a chunk of candidates at once (set by [`Episode::batched`]).
type BatchCosts<'a, M, C> = fn(&Episode<'a, M, C>, &[f64], &mut [f64]);

/// The cost of a controller's gains: `J` over `window` (samples `[ka, kb)`) of one episode.
/// A candidate the controller rejects (e.g. forward Euler would lose φ̂ > 0) or whose episode
/// diverges costs `+∞`.
pub struct Episode<'a, M: Manipulator, C: Tunable> {
    plant: &'a Plant<M>,
    task: &'a Task,
    base: &'a C,
    bounds: Vec<(f64, f64)>,
    cost: CostKind,
    window: (u64, u64),
    batch: Option<BatchCosts<'a, M, C>>,
}

impl<'a, M: Manipulator, C: Tunable> Episode<'a, M, C> {
    /// `task.duration` is the episode length; `window` is `[start, end)` in seconds.
    pub fn new(
        plant: &'a Plant<M>,
        task: &'a Task,
        base: &'a C,
        bounds: Vec<(f64, f64)>,
        cost: CostKind,
        window: (f64, f64),
    ) -> Self {
        let window = (task.index(window.0), task.index(window.1));
        Self {
            plant,
            task,
            base,
            bounds,
            cost,
            window,
            batch: None,
        }
    }

    /// The controller with gains `x`, if allowed.
    pub fn controller(&self, x: &[f64]) -> Option<C> {
        self.base.with_gain_vector(x).ok()
    }

    /// The same problem evaluating candidates with the batched simulator when the controller
    /// is [`Sbfc`] (docs/batch.md): a chunk of candidates runs in lock-step, one per SIMD
    /// lane, each cost bit for bit the scalar episode's. Other controllers keep the scalar
    /// path (one [`Simulator`] run per candidate).
    ///
    /// The controller type is recognised at run time ([`Any`]): the scalar path needs no
    /// bound beyond [`Manipulator`], so generic callers keep working, and only the callers
    /// that can name `LaneDynamics` opt in.
    pub fn batched(mut self) -> Self
    where
        M: LaneDynamics,
        C: 'static,
    {
        // Tasks the batched simulator refuses (sensors, timing) keep the scalar path.
        if (self.base as &dyn Any).is::<Sbfc>()
            && BatchSimulator::new(self.plant, self.task).is_ok()
        {
            self.batch = Some(batch_costs::<M, C>);
        }
        self
    }

    /// The scalar episode of gains `x`.
    fn scalar_cost(&self, x: &[f64]) -> f64 {
        let Some(controller) = self.controller(x) else {
            return f64::INFINITY;
        };
        let Ok(mut sim) = Simulator::new(self.plant, self.task) else {
            return f64::INFINITY;
        };
        let mut acc = CostAccumulator::new(self.cost, self.window, self.task.dt);
        match sim.run(&controller, &mut acc) {
            Ok(Outcome::Completed { .. }) => acc.cost(),
            _ => f64::INFINITY,
        }
    }
}

/// The candidates' episodes in lock-step (`C` is [`Sbfc`], checked by [`Episode::batched`]).
/// Gains the controller rejects, or that cannot run at the control period, cost `+∞`
/// without a lane.
fn batch_costs<M: LaneDynamics, C: Tunable + 'static>(
    episode: &Episode<'_, M, C>,
    xs: &[f64],
    costs: &mut [f64],
) {
    let Some(base) = (episode.base as &dyn Any).downcast_ref::<Sbfc>() else {
        return episode.scalar_batch(xs, costs);
    };
    let (plant, task) = (episode.plant, episode.task);
    let ts = task.control_period();
    let d = episode.bounds.len();
    let mut controllers = Vec::with_capacity(costs.len());
    let mut slots = Vec::with_capacity(costs.len());
    for (i, x) in xs.chunks_exact(d).enumerate() {
        costs[i] = f64::INFINITY;
        if let Ok(c) = base.with_gain_vector(x)
            && c.check_period(ts).is_ok()
        {
            controllers.push(c);
            slots.push(i);
        }
    }
    // A plant the batch does not simulate (joint stops, a payload, a sum of disturbances):
    // the scalar episodes.
    let Ok(sim) = BatchSimulator::new(plant, task) else {
        return episode.scalar_batch(xs, costs);
    };
    let sim = sim.with_cost(episode.cost, episode.window);
    let lanes: Vec<Lane<'_>> = controllers.iter().map(Lane::new).collect();
    let mut out = sim.results(lanes.len());
    if sim.run(&lanes, task.steps(), &mut out).is_err() {
        return;
    }
    for (slot, r) in slots.into_iter().zip(&out) {
        if let Outcome::Completed { .. } = r.outcome {
            costs[slot] = r.cost.cost();
        }
    }
}

impl<M: Manipulator, C: Tunable> Episode<'_, M, C> {
    fn scalar_batch(&self, xs: &[f64], costs: &mut [f64]) {
        let d = self.bounds.len();
        for (c, x) in costs.iter_mut().zip(xs.chunks_exact(d)) {
            *c = self.scalar_cost(x);
        }
    }
}

impl<M: Manipulator, C: Tunable> Problem for Episode<'_, M, C> {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    /// One candidate: the scalar episode (the batched one has the same bits, and a lone
    /// lane would not fill a chunk).
    fn cost(&self, x: &[f64]) -> f64 {
        self.scalar_cost(x)
    }

    fn cost_batch(&self, xs: &[f64], costs: &mut [f64]) {
        match self.batch {
            Some(batch) => batch(self, xs, costs),
            None => self.scalar_batch(xs, costs),
        }
    }

    /// One chunk of the batched simulator's width when batched, else 1.
    fn batch_size(&self) -> usize {
        match self.batch {
            Some(_) => batch::Width::from_env().lanes(),
            None => 1,
        }
    }
}
