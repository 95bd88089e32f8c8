//! The [`Problem`]: an immutable box-constrained cost function, and an [`Archive`] wrapper that
//! records every candidate evaluated.

use std::sync::Mutex;

/// A box-constrained minimisation problem.
///
/// Immutable and `Sync`: the executor evaluates the candidates of a generation in parallel from
/// several threads through `&self`. Per-evaluation scratch memory belongs inside `cost` (or in a
/// thread-local), never in `&mut self`.
///
/// Costs: lower is better. A NaN cost is treated as `+∞`; `+∞` is the legal way to say "this
/// candidate diverged" and is counted by the executor, never a crash. (`−∞` is not given a
/// meaning: it would simply be the best cost.)
pub trait Problem: Sync {
    /// `(lower, upper)` for every variable; its length is the problem's dimension.
    fn bounds(&self) -> &[(f64, f64)];

    /// Cost of the candidate `x` (`x.len() == self.bounds().len()`, every `x[j]` inside its bound).
    fn cost(&self, x: &[f64]) -> f64;

    /// Costs of the candidates in the rows of `xs` (`costs.len()` rows of the problem's
    /// dimension) into `costs`, each exactly what [`Problem::cost`] gives for its row: a
    /// problem that evaluates many candidates at once (the batched simulator,
    /// docs/batch.md) overrides it. The default calls `cost` per row.
    fn cost_batch(&self, xs: &[f64], costs: &mut [f64]) {
        let d = self.bounds().len();
        for (c, x) in costs.iter_mut().zip(xs.chunks_exact(d)) {
            *c = self.cost(x);
        }
    }

    /// How many candidates [`Problem::cost_batch`] prefers per call; `1` (the default):
    /// the evaluator calls [`Problem::cost`] per candidate.
    fn batch_size(&self) -> usize {
        1
    }
}

impl<P: Problem + ?Sized> Problem for &P {
    fn bounds(&self) -> &[(f64, f64)] {
        (**self).bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        (**self).cost(x)
    }
    fn cost_batch(&self, xs: &[f64], costs: &mut [f64]) {
        (**self).cost_batch(xs, costs)
    }
    fn batch_size(&self) -> usize {
        (**self).batch_size()
    }
}

/// One evaluated candidate, as recorded by an [`Archive`].
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The candidate.
    pub x: Vec<f64>,
    /// The cost the inner problem returned (before NaN is mapped to `+∞`).
    pub cost: f64,
}

/// A [`Problem`] wrapper that records every candidate it is asked to evaluate.
///
/// Useful for tests ("every candidate ever evaluated lies inside the bounds") and for studies.
/// With parallel evaluation the order of the records follows completion, not the candidate
/// index; it is not reproducible across thread counts, the set of records is.
#[derive(Debug)]
pub struct Archive<P> {
    inner: P,
    records: Mutex<Vec<Evaluation>>,
}

impl<P: Problem> Archive<P> {
    /// Wrap `inner`.
    pub fn new(inner: P) -> Self {
        Self {
            inner,
            records: Mutex::new(Vec::new()),
        }
    }

    /// Every evaluation so far.
    pub fn records(&self) -> Vec<Evaluation> {
        self.records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Number of evaluations so far.
    pub fn len(&self) -> usize {
        self.records.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// `true` before the first evaluation.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The wrapped problem.
    pub fn inner(&self) -> &P {
        &self.inner
    }
}

impl<P: Problem> Problem for Archive<P> {
    fn bounds(&self) -> &[(f64, f64)] {
        self.inner.bounds()
    }

    fn cost(&self, x: &[f64]) -> f64 {
        let cost = self.inner.cost(x);
        self.records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(Evaluation {
                x: x.to_vec(),
                cost,
            });
        cost
    }

    fn cost_batch(&self, xs: &[f64], costs: &mut [f64]) {
        self.inner.cost_batch(xs, costs);
        let d = self.bounds().len();
        let mut records = self.records.lock().unwrap_or_else(|e| e.into_inner());
        for (x, &cost) in xs.chunks_exact(d).zip(&*costs) {
            records.push(Evaluation {
                x: x.to_vec(),
                cost,
            });
        }
    }

    fn batch_size(&self) -> usize {
        self.inner.batch_size()
    }
}
