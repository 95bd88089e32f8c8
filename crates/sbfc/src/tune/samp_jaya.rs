//! SAMP-JAYA, self-adaptive multi-population JAYA (Rao & Saroj 2017), as docs/tuning.md fixes it.
//!
//! One generation:
//! 1. remember the global best cost `f*`;
//! 2. sort the population by cost (stable: ties keep their index order) — the population stays
//!    in this order afterwards;
//! 3. deal it into `m` contiguous sub-populations (best first); with `n = q m + r`, the first `r`
//!    sub-populations get `q + 1` members, the rest `q`;
//! 4. in every sub-population, build the [JAYA](super::jaya) candidates against that
//!    sub-population's own best and worst; clamp; evaluate all `n` candidates as one batch;
//!    accept greedily (strictly lower cost) — this is the merge;
//! 5. `m ← m + 1` if the new global best is strictly below `f*`, else `m ← m − 1`, clamped to
//!    `1 ≤ m ≤ ⌊n / 2⌋` so every sub-population has at least two members.
//!
//! `m` starts at 2 (the paper's "two collections"). A population of at least 4 is required.
//!
//! **Random-number order:** candidate by candidate in the sorted order (sub-population 1 first),
//! variable by variable, `r1` before `r2`: `2 · n · d` draws per generation.
//!
//! **Departure:** Rao & Saroj also replace duplicate solutions by random ones; we do not
//! (docs/tuning.md, I14).
//!
//! Reference: R. V. Rao, A. Saroj, "A self-adaptive multi-population based Jaya algorithm for
//! engineering optimization", *Swarm Evol. Comput.* 37 (2017) 1–26,
//! doi:10.1016/j.swevo.2017.04.008.

use serde::{Deserialize, Serialize};

use super::error::TuneError;
use super::jaya::jaya_candidates;
use super::optimizer::{Generation, Optimizer, check_positive};

/// The SAMP-JAYA algorithm. One evaluation per candidate per generation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SampJaya;

impl SampJaya {
    /// The algorithm's name in errors and checkpoints.
    pub const NAME: &'static str = "samp-jaya";
    /// Initial number of sub-populations.
    pub const INITIAL_SUBPOPULATIONS: usize = 2;
}

/// What SAMP-JAYA carries between generations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SampJayaState {
    /// Number of sub-populations used by the next generation.
    pub m: usize,
}

/// Sizes of the `m` contiguous sub-populations of a population of `n`: the first `n mod m` get
/// one more member.
pub fn subpopulation_sizes(n: usize, m: usize) -> Vec<usize> {
    let (q, r) = (n / m, n % m);
    (0..m).map(|s| q + usize::from(s < r)).collect()
}

impl Optimizer for SampJaya {
    type State = SampJayaState;

    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn min_population(&self) -> usize {
        4
    }

    fn check_bounds(&self, bounds: &[(f64, f64)]) -> Result<(), TuneError> {
        check_positive(Self::NAME, bounds)
    }

    fn evaluations_per_generation(&self, population: usize) -> u64 {
        population as u64
    }

    fn init_state(&self, population: usize) -> SampJayaState {
        SampJayaState {
            m: Self::INITIAL_SUBPOPULATIONS.clamp(1, (population / 2).max(1)),
        }
    }

    fn generation(&self, state: &mut SampJayaState, g: &mut Generation<'_>) {
        let n = g.population.len();
        let m_max = (n / 2).max(1);
        let m = state.m.clamp(1, m_max);
        let previous_best = g.population.best_cost();

        let p = &mut *g.population;
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| p.cost(a).total_cmp(&p.cost(b)));
        p.permute(&order);

        g.phase(|p, draw, batch| {
            let mut start = 0;
            for size in subpopulation_sizes(n, m) {
                jaya_candidates(p, start..start + size, draw, batch);
                start += size;
            }
        });

        state.m = if g.population.best_cost() < previous_best {
            m + 1
        } else {
            m.saturating_sub(1)
        }
        .clamp(1, m_max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_subpopulations_get_the_remainder() {
        assert_eq!(subpopulation_sizes(7, 3), vec![3, 2, 2]);
        assert_eq!(subpopulation_sizes(8, 3), vec![3, 3, 2]);
        assert_eq!(subpopulation_sizes(8, 4), vec![2, 2, 2, 2]);
        assert_eq!(subpopulation_sizes(5, 1), vec![5]);
    }
}
