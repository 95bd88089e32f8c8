//! Episodic (offline) tuning: each candidate's cost is one closed-loop episode from the task's
//! initial state (docs/tuning.md, "Episodic (offline) tuning").

use crate::control::Tunable;
use crate::dynamics::Manipulator;
use crate::sim::metrics::{CostAccumulator, CostKind};
use crate::sim::{Outcome, Plant, Simulator, Task};

use crate::tune::Problem;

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
        }
    }

    /// The controller with gains `x`, if allowed.
    pub fn controller(&self, x: &[f64]) -> Option<C> {
        self.base.with_gain_vector(x).ok()
    }
}

impl<M: Manipulator, C: Tunable> Problem for Episode<'_, M, C> {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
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
