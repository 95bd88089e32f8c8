//! Gain tuning: population-based, derivative-free minimisation over a box (docs/tuning.md; the
//! paper's eq. 25, Remarks 2–3 and Algorithm 1, lines 11–13).
//!
//! This module knows nothing about control (tuning controllers — episodes and online tuning —
//! is [`crate::autotune`], on top of it). It follows argmin's design:
//!
//! * a [`Problem`] is immutable and `Sync`: `bounds()` and `cost(x)`; a NaN cost counts as
//!   `+∞`, and `+∞` is the legal "diverged" cost;
//! * an [`Optimizer`] does one generation per call — [`Jaya`] (Rao 2016), [`SampJaya`]
//!   (Rao & Saroj 2017), [`Tlbo`] (Rao, Savsani & Vakharia 2011);
//! * the [`Executor`] owns the loop: initial population, budgets (generations, evaluations,
//!   wall time, target cost, stall), seed, thread count, stop flag, [`Observer`]s, and
//!   [`Checkpoint`]s that resume bit for bit;
//! * [`Algorithm`] selects one of the three at run time;
//!
//! Every phase is **synchronous**: all candidates of a phase are built from the population as
//! it stood at the phase start and clamped to the bounds; the batch is evaluated in parallel;
//! then each candidate replaces its parent only if its cost is strictly lower. Random numbers
//! are drawn only in the serial update step, from one seeded [`rand_chacha::ChaCha8Rng`], in a
//! documented order (candidate by candidate, variable by variable, `r1` before `r2`), so a run
//! gives the same history with 1 or N threads.
//!
//! Minimising the sphere `Σ (x_j − 1)²` with SAMP-JAYA:
//!
//! ```
//! use sbfc::tune::{Executor, Problem, SampJaya};
//!
//! struct Sphere(Vec<(f64, f64)>);
//! impl Problem for Sphere {
//!     fn bounds(&self) -> &[(f64, f64)] { &self.0 }
//!     fn cost(&self, x: &[f64]) -> f64 { x.iter().map(|v| (v - 1.0).powi(2)).sum() }
//! }
//!
//! let result = Executor::new(&Sphere(vec![(0.01, 5.0); 2]), SampJaya)
//!     .population(12)
//!     .max_evaluations(6000)
//!     .run()
//!     .unwrap();
//! assert!(result.best_cost < 1e-8);
//! ```
//!
//! # Decisions (docs/tuning.md, I11–I14; where the papers leave a choice)
//!
//! * Uniforms are drawn from `[0, 1)` (rand's `StandardUniform` for `f64`: 53 random bits); the
//!   papers write `[0, 1]`, a difference of measure zero.
//! * `lower == upper` is allowed and pins the variable; `lower > upper`, non-finite bounds and
//!   empty bounds are errors; JAYA and SAMP-JAYA also require `lower > 0` (Remark 3), TLBO
//!   takes bounds of any sign.
//! * Remark 3's positivity is kept by positive bounds and clamping, not by redrawing `c`.
//! * NaN costs become `+∞` before anything sees them; `+∞` candidates never replace a parent
//!   and are best only if every candidate is `+∞`. Ties (best or worst) go to the lowest index.
//!   [`GenerationRecord::mean_cost`] is the mean of the finite costs.
//! * Budgets: generations do not count generation 0; evaluations count the initial population
//!   and a generation that would exceed the budget is not started; at least one of generations,
//!   evaluations or wall time must be set, and none may be zero. Stop tests run between
//!   generations in the order target, stall, stop flag, generations, evaluations, wall time.
//! * SAMP-JAYA keeps the population in cost-sorted order after each generation and does not
//!   replace duplicates (Rao & Saroj do); TLBO's learner phase is synchronous (D16); the
//!   TLBO partner is `⌊u (n − 1)⌋`, skipping the learner itself.
//! * Checkpoints store every float as an exact decimal string so that any serde format
//!   round-trips bit for bit (JSON has no `inf`; serde_json parses exactly only with a feature).
//!
//! # References
//! * R. V. Rao, "Jaya: A simple and new optimization algorithm for solving constrained and
//!   unconstrained optimization problems", *Int. J. Ind. Eng. Comput.* 7 (2016) 19–34,
//!   doi:10.5267/j.ijiec.2015.8.004.
//! * R. V. Rao, A. Saroj, "A self-adaptive multi-population based Jaya algorithm for
//!   engineering optimization", *Swarm Evol. Comput.* 37 (2017) 1–26,
//!   doi:10.1016/j.swevo.2017.04.008.
//! * R. V. Rao, V. J. Savsani, D. P. Vakharia, "Teaching–learning-based optimization: a novel
//!   method for constrained mechanical design optimization problems", *Computer-Aided Design*
//!   43 (2011) 303–315, doi:10.1016/j.cad.2010.12.015.

mod algorithm;
mod error;
mod evaluator;
mod executor;
mod jaya;
mod observer;
mod optimizer;
mod problem;
mod samp_jaya;
mod serde_exact;
mod tlbo;

/// Most numbers (candidates × variables) a population may hold: 2²² (32 MiB of positions),
/// far above any useful tuning, and checked before the population is allocated.
pub const MAX_POPULATION_VALUES: usize = 1 << 22;

pub use algorithm::{Algorithm, AlgorithmState};
pub use error::TuneError;
pub(crate) use evaluator::Evaluator;
pub use executor::{Checkpoint, Executor, StopReason, TuneResult};
pub use jaya::Jaya;
pub use observer::{GenerationRecord, Observer, ObserverMode, Progress};
pub(crate) use optimizer::check_positive;
pub use optimizer::{Draw, Generation, Optimizer, Population, check_bounds};
pub use problem::{Archive, Evaluation, Problem};
pub use samp_jaya::{SampJaya, SampJayaState, subpopulation_sizes};
pub use tlbo::{Tlbo, partner};
