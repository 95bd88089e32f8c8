//! JAYA (Rao 2016), the paper's eq. 25 and Algorithm 1, line 13.
//!
//! For every candidate `k` and variable `j`, with the best and worst candidates taken from the
//! population at the start of the generation (ties → lowest index):
//!
//! ```text
//! x'_kj = x_kj + r1 (x_best,j − |x_kj|) − r2 (x_worst,j − |x_kj|),   r1, r2 ~ U[0, 1)
//! ```
//!
//! then `x'_k` is clamped to the bounds, the whole batch is evaluated, and `x'_k` replaces `x_k`
//! only if its cost is strictly lower (docs/tuning.md, D16). JAYA has no algorithm-specific
//! parameter.
//!
//! **Random-number order:** candidate by candidate (`k = 0, 1, …`), variable by variable
//! (`j = 0, 1, …`), `r1` before `r2`: `2 · n · d` draws per generation.
//!
//! **Bounds:** positive and finite (Remark 3: the SBFC gains are positive), checked by
//! [`Optimizer::check_bounds`]. With positive bounds `|x_kj| = x_kj`; the absolute value is kept
//! as Rao writes it (and as Algorithm 1, line 13 does with `‖c‖`).
//!
//! **Decision:** Remark 3 suggests keeping `c_new > 0` by drawing `c` larger than
//! `(r2 c_worst − r1 c_best) / (1 − r1 + r2)`; we keep every candidate positive (and finite)
//! the way every algorithm does instead (docs/tuning.md, I11): positive bounds and clamping, so no
//! random draw is rejected or repeated and the random-number order stays fixed.
//!
//! Reference: R. V. Rao, "Jaya: A simple and new optimization algorithm for solving constrained
//! and unconstrained optimization problems", *Int. J. Ind. Eng. Comput.* 7 (2016) 19–34,
//! doi:10.5267/j.ijiec.2015.8.004.

use std::ops::Range;

use super::error::TuneError;
use super::optimizer::{
    Draw, Generation, Optimizer, Population, best_of, check_positive, worst_of,
};

/// The JAYA algorithm (Rao 2016). Stateless; one evaluation per candidate per generation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Jaya;

impl Jaya {
    /// The algorithm's name in errors and checkpoints.
    pub const NAME: &'static str = "jaya";
}

/// Write into `batch` (flat, same rows as `population`) the JAYA candidates of the rows in
/// `range`, moving against the best and worst of `range` only. Draws `r1, r2` per element,
/// row by row, variable by variable.
pub(crate) fn jaya_candidates(
    population: &Population,
    range: Range<usize>,
    draw: &mut Draw<'_>,
    batch: &mut [f64],
) {
    let d = population.dimension();
    let best = population.member(best_of(population.costs(), range.clone()));
    let worst = population.member(worst_of(population.costs(), range.clone()));
    for k in range {
        let x = population.member(k);
        let out = &mut batch[k * d..(k + 1) * d];
        for j in 0..d {
            let r1 = draw.uniform();
            let r2 = draw.uniform();
            let a = x[j].abs();
            out[j] = x[j] + r1 * (best[j] - a) - r2 * (worst[j] - a);
        }
        draw.clamp(out);
    }
}

impl Optimizer for Jaya {
    type State = ();

    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn min_population(&self) -> usize {
        2
    }

    fn check_bounds(&self, bounds: &[(f64, f64)]) -> Result<(), TuneError> {
        check_positive(Self::NAME, bounds)
    }

    fn evaluations_per_generation(&self, population: usize) -> u64 {
        population as u64
    }

    fn init_state(&self, _population: usize) -> Self::State {}

    fn generation(&self, _state: &mut (), g: &mut Generation<'_>) {
        g.phase(|p, draw, batch| jaya_candidates(p, 0..p.len(), draw, batch));
    }
}
