//! The [`Optimizer`] trait (one generation per call), the [`Population`] it evolves, and the
//! helpers every algorithm shares: bound checks, clamping, best/worst selection.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize, de::DeserializeOwned};

use super::error::TuneError;

/// A population of `len()` candidates of `dimension()` variables each, with their costs.
///
/// Positions are stored row-major in one flat vector (candidate `i` is
/// `x[i * dimension .. (i + 1) * dimension]`), which is also the layout of the batches handed to
/// the evaluation callback.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Population {
    dimension: usize,
    #[serde(with = "super::serde_exact::vec")]
    x: Vec<f64>,
    #[serde(with = "super::serde_exact::vec")]
    cost: Vec<f64>,
}

impl Population {
    /// Build a population from flat positions and costs.
    ///
    /// # Panics
    /// If `dimension == 0`, or `x.len() != cost.len() * dimension`.
    pub fn new(dimension: usize, x: Vec<f64>, cost: Vec<f64>) -> Self {
        assert!(dimension > 0, "dimension must be positive");
        assert_eq!(
            x.len(),
            cost.len() * dimension,
            "positions do not match costs × dimension"
        );
        Self { dimension, x, cost }
    }

    /// Replace every cost at once (the positions stay), e.g. after re-scoring.
    ///
    /// # Panics
    /// If `cost` does not have one entry per candidate.
    pub fn set_costs(&mut self, cost: &[f64]) {
        assert_eq!(cost.len(), self.cost.len(), "one cost per candidate");
        self.cost.copy_from_slice(cost);
    }

    /// What a resumed checkpoint's population must be: `len() × dimension()` positions, each
    /// finite and inside `bounds`, each cost `+∞` or finite (NaN is mapped to `+∞` before a
    /// population sees it). The error names the member and the value.
    pub(crate) fn check(&self, bounds: &[(f64, f64)]) -> Result<(), TuneError> {
        let invalid = |m: String| Err(TuneError::CheckpointInvalid(m));
        let (n, d) = (self.cost.len(), self.dimension);
        let len = self.x.len();
        if len != n * d {
            let which = if len < n * d {
                format!("member {} has {} of its {d}", len / d, len % d)
            } else {
                format!("{} too many", len - n * d)
            };
            return invalid(format!(
                "the population has {n} costs, so {n} members × {d} variables = {} positions, \
                 but {len} positions ({which})",
                n * d
            ));
        }
        for i in 0..n {
            for (j, (&v, &(lo, hi))) in self.member(i).iter().zip(bounds).enumerate() {
                if !(lo..=hi).contains(&v) {
                    return invalid(format!(
                        "member {i}, variable {j} is {v}, outside its bounds [{lo}, {hi}]"
                    ));
                }
            }
            let c = self.cost[i];
            if c.is_nan() || c == f64::NEG_INFINITY {
                return invalid(format!(
                    "member {i} has cost {c}: a cost is a number or +∞ (diverged)"
                ));
            }
        }
        Ok(())
    }

    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.cost.len()
    }

    /// `true` if there are no candidates.
    pub fn is_empty(&self) -> bool {
        self.cost.is_empty()
    }

    /// Number of variables per candidate.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// Position of candidate `i`.
    pub fn member(&self, i: usize) -> &[f64] {
        &self.x[i * self.dimension..(i + 1) * self.dimension]
    }

    /// Cost of candidate `i`.
    pub fn cost(&self, i: usize) -> f64 {
        self.cost[i]
    }

    /// All costs, by candidate.
    pub fn costs(&self) -> &[f64] {
        &self.cost
    }

    /// All positions, flat and row-major.
    pub fn positions(&self) -> &[f64] {
        &self.x
    }

    /// Index of the lowest cost; ties go to the lowest index. If every cost is `+∞` (all
    /// diverged) this is candidate 0, the only case where an infinite cost is "best".
    pub fn best_index(&self) -> usize {
        best_of(&self.cost, 0..self.len())
    }

    /// Index of the highest cost; ties go to the lowest index.
    pub fn worst_index(&self) -> usize {
        worst_of(&self.cost, 0..self.len())
    }

    /// Lowest cost.
    pub fn best_cost(&self) -> f64 {
        self.cost[self.best_index()]
    }

    /// Greedy acceptance (docs/tuning.md, D16): candidate `i` is replaced by `x` only if `cost` is
    /// strictly lower. Returns whether it was replaced. A diverged (`+∞`) child never replaces its
    /// parent.
    pub fn accept(&mut self, i: usize, x: &[f64], cost: f64) -> bool {
        if cost < self.cost[i] {
            let d = self.dimension;
            self.x[i * d..(i + 1) * d].copy_from_slice(x);
            self.cost[i] = cost;
            true
        } else {
            false
        }
    }

    /// Greedy acceptance of a whole batch: child `i` (row `i` of `x`) against parent `i`.
    pub fn accept_batch(&mut self, x: &[f64], cost: &[f64]) {
        let d = self.dimension;
        for (i, &c) in cost.iter().enumerate() {
            self.accept(i, &x[i * d..(i + 1) * d], c);
        }
    }

    /// Reorder the candidates so that `order[k]` becomes candidate `k`.
    pub(crate) fn permute(&mut self, order: &[usize]) {
        let d = self.dimension;
        let mut x = Vec::with_capacity(self.x.len());
        let mut cost = Vec::with_capacity(self.cost.len());
        for &i in order {
            x.extend_from_slice(&self.x[i * d..(i + 1) * d]);
            cost.push(self.cost[i]);
        }
        self.x = x;
        self.cost = cost;
    }
}

/// Index in `range` of the lowest cost, ties → lowest index (strict `<`, so `+∞` only wins when
/// all are `+∞`).
pub(crate) fn best_of(cost: &[f64], range: std::ops::Range<usize>) -> usize {
    let mut best = range.start;
    for i in range {
        if cost[i] < cost[best] {
            best = i;
        }
    }
    best
}

/// Index in `range` of the highest cost, ties → lowest index.
pub(crate) fn worst_of(cost: &[f64], range: std::ops::Range<usize>) -> usize {
    let mut worst = range.start;
    for i in range {
        if cost[i] > cost[worst] {
            worst = i;
        }
    }
    worst
}

/// A population-based optimizer doing one generation per [`Optimizer::step`] call
/// (the argmin `Solver` shape: the executor owns the loop, budgets and checkpoints).
///
/// Contract of `step` (docs/tuning.md, D16): every phase is synchronous — build all candidates of
/// the phase from the population as it stood at the phase start, clamp them to the bounds, hand the
/// whole batch to `evaluate` once, then accept greedily. Random numbers come only from `uniform`
/// (U[0, 1)), drawn in the serial update step in the order the implementation documents, so the
/// result cannot depend on how `evaluate` parallelises.
pub trait Optimizer {
    /// What the algorithm carries between generations (e.g. SAMP-JAYA's `m`); part of a
    /// checkpoint.
    type State: Clone + std::fmt::Debug + PartialEq + Serialize + DeserializeOwned;

    /// Short name (`"jaya"`, `"samp-jaya"`, `"tlbo"`), used in errors and checkpoints.
    fn name(&self) -> &'static str;

    /// Smallest population the algorithm works with.
    fn min_population(&self) -> usize;

    /// Algorithm-specific bound requirements, beyond the common ones (non-empty, finite,
    /// `lower ≤ upper`) that [`check_bounds`] enforces.
    fn check_bounds(&self, bounds: &[(f64, f64)]) -> Result<(), TuneError> {
        let _ = bounds;
        Ok(())
    }

    /// Evaluations one generation costs for a population of `population` candidates.
    fn evaluations_per_generation(&self, population: usize) -> u64;

    /// State before the first generation.
    fn init_state(&self, population: usize) -> Self::State;

    /// Whether `state` can belong to this optimizer (checked when a checkpoint is resumed).
    fn state_matches(&self, state: &Self::State) -> bool {
        let _ = state;
        true
    }

    /// One generation on `g` (the contract above).
    fn generation(&self, state: &mut Self::State, g: &mut Generation<'_>);

    /// One generation: [`Optimizer::generation`] on the pieces.
    ///
    /// `evaluate(batch, costs)` must write into `costs[i]` the cost of candidate row `i` of the
    /// flat, row-major `batch` (`costs.len()` rows); NaN must already be mapped to `+∞`.
    fn step<U, E>(
        &self,
        state: &mut Self::State,
        population: &mut Population,
        bounds: &[(f64, f64)],
        uniform: &mut U,
        evaluate: &mut E,
    ) where
        U: FnMut() -> f64,
        E: FnMut(&[f64], &mut [f64]),
    {
        let mut g = Generation {
            population,
            bounds,
            uniform,
            evaluate,
        };
        self.generation(state, &mut g);
    }
}

/// What one generation works on: the population it evolves, the box, the uniform random
/// numbers (U[0, 1)) and the batch evaluation.
pub struct Generation<'g> {
    pub population: &'g mut Population,
    pub bounds: &'g [(f64, f64)],
    pub uniform: &'g mut dyn FnMut() -> f64,
    pub evaluate: &'g mut dyn FnMut(&[f64], &mut [f64]),
}

impl Generation<'_> {
    /// One synchronous phase of any algorithm: `build` writes every candidate from the
    /// population as it stands into the batch (row `i` is the child of member `i`), drawing
    /// from `uniform`, the batch is evaluated, then each child replaces its parent only if
    /// strictly better.
    pub fn phase(&mut self, build: impl FnOnce(&Population, &mut Draw<'_>, &mut [f64])) {
        let population = &mut *self.population;
        let n = population.len();
        let mut batch = vec![0.0; n * population.dimension()];
        let mut cost = vec![0.0; n];
        let mut draw = Draw {
            bounds: self.bounds,
            uniform: &mut *self.uniform,
        };
        build(population, &mut draw, &mut batch);
        (self.evaluate)(&batch, &mut cost);
        population.accept_batch(&batch, &cost);
    }
}

/// What building candidates draws on: the box to clamp into and the random numbers.
pub struct Draw<'d> {
    pub bounds: &'d [(f64, f64)],
    pub uniform: &'d mut dyn FnMut() -> f64,
}

impl Draw<'_> {
    /// The next `u ~ U[0, 1)`.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.uniform)()
    }

    /// Clamp a candidate into the box.
    #[inline]
    pub fn clamp(&self, x: &mut [f64]) {
        clamp_into(x, self.bounds);
    }
}

/// The checks every algorithm needs: at least one variable, finite bounds, `lower ≤ upper`.
///
/// **Decision:** `lower == upper` is allowed; it pins that variable (useful to freeze one gain).
pub fn check_bounds(bounds: &[(f64, f64)]) -> Result<(), TuneError> {
    if bounds.is_empty() {
        return Err(TuneError::EmptyBounds);
    }
    for (index, &(lower, upper)) in bounds.iter().enumerate() {
        if !lower.is_finite() || !upper.is_finite() {
            return Err(TuneError::NonFiniteBound {
                index,
                lower,
                upper,
            });
        }
        if lower > upper {
            return Err(TuneError::InvertedBound {
                index,
                lower,
                upper,
            });
        }
    }
    Ok(())
}

/// Remark 3 of the paper: gains are positive, so JAYA-family bounds must have `lower > 0`.
pub(crate) fn check_positive(
    algorithm: &'static str,
    bounds: &[(f64, f64)],
) -> Result<(), TuneError> {
    for (index, &(lower, _)) in bounds.iter().enumerate() {
        if lower <= 0.0 {
            return Err(TuneError::NonPositiveBound {
                algorithm,
                index,
                lower,
            });
        }
    }
    Ok(())
}

/// Clamp `x[j]` into `bounds[j]` for every `j`.
#[inline]
pub(crate) fn clamp_into(x: &mut [f64], bounds: &[(f64, f64)]) {
    for (v, &(lo, hi)) in x.iter_mut().zip(bounds) {
        *v = v.clamp(lo, hi);
    }
}

/// The initial population's positions, flat and row-major, in the random-number order of the
/// module docs: member 0 is `start` clamped into the bounds (if given), every other member
/// `lower + u (upper − lower)`, candidate by candidate, variable by variable.
pub(crate) fn initial_positions(
    rng: &mut ChaCha8Rng,
    n: usize,
    bounds: &[(f64, f64)],
    start: Option<&[f64]>,
) -> Vec<f64> {
    let d = bounds.len();
    let mut x = vec![0.0; n * d];
    let mut first = 0;
    if let Some(start) = start {
        x[..d].copy_from_slice(start);
        clamp_into(&mut x[..d], bounds);
        first = 1;
    }
    for row in x.chunks_exact_mut(d).skip(first) {
        for (v, &(lo, hi)) in row.iter_mut().zip(bounds) {
            let u: f64 = rng.random();
            // The clamp only guards against rounding past `hi`.
            *v = (lo + u * (hi - lo)).clamp(lo, hi);
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_and_worst_break_ties_by_lowest_index() {
        let p = Population::new(1, vec![0.0; 5], vec![3.0, 1.0, 7.0, 1.0, 7.0]);
        assert_eq!(p.best_index(), 1);
        assert_eq!(p.worst_index(), 2);
    }

    #[test]
    fn infinite_costs_are_never_best_unless_all_are() {
        let inf = f64::INFINITY;
        let p = Population::new(1, vec![0.0; 3], vec![inf, 5.0, inf]);
        assert_eq!(p.best_index(), 1);
        assert_eq!(p.worst_index(), 0);
        let all = Population::new(1, vec![0.0; 3], vec![inf, inf, inf]);
        assert_eq!(all.best_index(), 0);
    }

    #[test]
    fn acceptance_is_strict() {
        let mut p = Population::new(1, vec![1.0, 2.0], vec![1.0, 2.0]);
        assert!(!p.accept(0, &[9.0], 1.0));
        assert!(!p.accept(1, &[9.0], f64::INFINITY));
        assert!(p.accept(1, &[9.0], 1.5));
        assert_eq!(p.member(1), &[9.0]);
        assert_eq!(p.member(0), &[1.0]);
    }

    #[test]
    fn bound_checks() {
        assert_eq!(check_bounds(&[]), Err(TuneError::EmptyBounds));
        assert!(matches!(
            check_bounds(&[(0.0, 1.0), (f64::NAN, 1.0)]),
            Err(TuneError::NonFiniteBound { index: 1, .. })
        ));
        assert!(matches!(
            check_bounds(&[(0.0, f64::INFINITY)]),
            Err(TuneError::NonFiniteBound { index: 0, .. })
        ));
        assert!(matches!(
            check_bounds(&[(2.0, 1.0)]),
            Err(TuneError::InvertedBound { index: 0, .. })
        ));
        assert_eq!(check_bounds(&[(1.0, 1.0), (-3.0, 2.0)]), Ok(()));
        assert!(matches!(
            check_positive("jaya", &[(1.0, 2.0), (0.0, 1.0)]),
            Err(TuneError::NonPositiveBound { index: 1, .. })
        ));
    }
}
