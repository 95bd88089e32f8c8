//! TLBO, teaching–learning-based optimization (Rao, Savsani & Vakharia 2011), as docs/tuning.md
//! fixes it. The paper uses it to tune the baselines of Table I.
//!
//! One generation is two synchronous phases, each: build all `n` candidates from the population
//! at the phase start, clamp, evaluate the batch, accept greedily (strictly lower cost).
//!
//! **Teacher phase.** With `x_teacher` the best candidate (ties → lowest index) and `mean` the
//! per-variable mean of the population, both taken before the phase:
//!
//! ```text
//! x'_i = x_i + r ⊙ (x_teacher − T_F · mean),   T_F = round(1 + U[0, 1)) ∈ {1, 2} per learner
//! ```
//!
//! **Learner phase.** For each learner `i` a partner `j ≠ i`, uniform:
//!
//! ```text
//! x'_i = x_i + r ⊙ (x_i − x_j)   if f(x_i) < f(x_j)
//! x'_i = x_i + r ⊙ (x_j − x_i)   otherwise
//! ```
//!
//! **Decision D16 (docs/tuning.md), a documented departure:** the learner phase is synchronous —
//! partners and their costs are taken from the population at the start of the learner phase (after
//! the teacher phase's acceptance), not updated learner by learner as in the sequential original.
//! This is what allows the batch to be evaluated in parallel.
//!
//! **Random-number order:** teacher phase, learner by learner: `T_F`'s uniform, then `r_j` for
//! `j = 0 … d−1`; learner phase, learner by learner: the partner's uniform `u`, then `r_j` for
//! `j = 0 … d−1`. The partner is `j = ⌊u (n − 1)⌋`, incremented by one if `j ≥ i` (uniform over
//! the `n − 1` others). `2 n (d + 1)` draws per generation; `2 n` evaluations.
//!
//! Reference: R. V. Rao, V. J. Savsani, D. P. Vakharia, "Teaching–learning-based optimization: a
//! novel method for constrained mechanical design optimization problems", *Computer-Aided
//! Design* 43 (2011) 303–315, doi:10.1016/j.cad.2010.12.015.

use super::optimizer::{Draw, Generation, Optimizer, Population};

/// The TLBO algorithm. Stateless; two evaluations per learner per generation. Bounds only need
/// to be finite (no sign requirement).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tlbo;

impl Tlbo {
    /// The algorithm's name in errors and checkpoints.
    pub const NAME: &'static str = "tlbo";
}

/// Partner of learner `i` among `n` from a uniform `u ∈ [0, 1)`: uniform over `{0…n−1} \ {i}`.
pub fn partner(i: usize, n: usize, u: f64) -> usize {
    debug_assert!(n >= 2 && i < n);
    // `min` guards against u rounding to exactly 1.
    let j = ((u * (n - 1) as f64) as usize).min(n - 2);
    if j >= i { j + 1 } else { j }
}

/// Teacher-phase candidates of the whole population into `batch`.
fn teacher_candidates(population: &Population, draw: &mut Draw<'_>, batch: &mut [f64]) {
    let (n, d) = (population.len(), population.dimension());
    let teacher = population.member(population.best_index());
    let mut mean = vec![0.0; d];
    for i in 0..n {
        for (m, &x) in mean.iter_mut().zip(population.member(i)) {
            *m += x;
        }
    }
    for m in &mut mean {
        *m /= n as f64;
    }
    for i in 0..n {
        let x = population.member(i);
        let out = &mut batch[i * d..(i + 1) * d];
        let t_f = (1.0 + draw.uniform()).round();
        for j in 0..d {
            let r = draw.uniform();
            out[j] = x[j] + r * (teacher[j] - t_f * mean[j]);
        }
        draw.clamp(out);
    }
}

/// Learner-phase candidates of the whole population into `batch`.
fn learner_candidates(population: &Population, draw: &mut Draw<'_>, batch: &mut [f64]) {
    let (n, d) = (population.len(), population.dimension());
    for i in 0..n {
        let p = partner(i, n, draw.uniform());
        let (xi, xp) = (population.member(i), population.member(p));
        let i_better = population.cost(i) < population.cost(p);
        let out = &mut batch[i * d..(i + 1) * d];
        for j in 0..d {
            let r = draw.uniform();
            let step = if i_better {
                xi[j] - xp[j]
            } else {
                xp[j] - xi[j]
            };
            out[j] = xi[j] + r * step;
        }
        draw.clamp(out);
    }
}

impl Optimizer for Tlbo {
    type State = ();

    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn min_population(&self) -> usize {
        2
    }

    fn evaluations_per_generation(&self, population: usize) -> u64 {
        2 * population as u64
    }

    fn init_state(&self, _population: usize) -> Self::State {}

    fn generation(&self, _state: &mut (), g: &mut Generation<'_>) {
        g.phase(teacher_candidates);
        g.phase(learner_candidates);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partner_is_uniform_over_the_others() {
        // n = 4, learner 1: u in [0, 1/3) → 0, [1/3, 2/3) → 2, [2/3, 1) → 3.
        assert_eq!(partner(1, 4, 0.0), 0);
        assert_eq!(partner(1, 4, 0.34), 2);
        assert_eq!(partner(1, 4, 0.7), 3);
        assert_eq!(partner(1, 4, 0.999_999_999_999_999_9), 3);
        assert_eq!(partner(0, 2, 0.0), 1);
        assert_eq!(partner(1, 2, 0.9), 0);
    }
}
