//! Errors of the tuning module.

use thiserror::Error;

/// Why a tuning run could not be set up or resumed.
///
/// Every variant carries the values that make it actionable (which variable, which bound, what
/// was required).
#[derive(Clone, Debug, PartialEq, Error)]
pub enum TuneError {
    /// The problem has no variables.
    #[error("the search space is empty: the problem has no bounds")]
    EmptyBounds,
    /// A bound is NaN or infinite.
    #[error("bound of variable {index} is not finite: [{lower}, {upper}]")]
    NonFiniteBound {
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// `lower > upper` (`lower == upper` is allowed and pins the variable).
    #[error("bound of variable {index} is inverted: lower {lower} > upper {upper}")]
    InvertedBound {
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// JAYA and SAMP-JAYA search positive gains only (paper, Remark 3): `lower` must be `> 0`.
    #[error(
        "{algorithm} needs positive bounds (Remark 3): variable {index} has lower bound {lower}"
    )]
    NonPositiveBound {
        /// Algorithm name.
        algorithm: &'static str,
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
    },
    /// The population is too small for the algorithm.
    #[error("{algorithm} needs a population of at least {minimum}, got {size}")]
    PopulationTooSmall {
        /// Algorithm name.
        algorithm: &'static str,
        /// Requested population size.
        size: usize,
        /// Smallest allowed size.
        minimum: usize,
    },
    /// None of the generation, evaluation or wall-time budgets was set, so the run might never end.
    #[error("no budget: set a generation, evaluation or wall-time budget")]
    NoBudget,
    /// A budget was set to zero.
    #[error("the {budget} budget is zero")]
    ZeroBudget {
        /// `"generation"`, `"evaluation"`, `"wall-time"` or `"stall"`.
        budget: &'static str,
    },
    /// The evaluation budget cannot even pay for the initial population.
    #[error("the evaluation budget {budget} is smaller than the initial population ({required})")]
    EvaluationBudgetTooSmall {
        /// Requested evaluation budget.
        budget: u64,
        /// Evaluations the initial population needs.
        required: u64,
    },
    /// The start point has the wrong number of variables.
    #[error("the start point has {len} variables, the problem has {dimension}")]
    StartPointDimension {
        /// Length of the start point.
        len: usize,
        /// Number of variables of the problem.
        dimension: usize,
    },
    /// The start point has a NaN or infinite entry.
    #[error("start point variable {index} is not finite: {value}")]
    NonFiniteStartPoint {
        /// Variable index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// A thread count of zero was requested.
    #[error("the thread count must be at least 1")]
    ZeroThreads,
    /// The dedicated rayon pool could not be built.
    #[error("could not build the evaluation thread pool: {0}")]
    ThreadPool(String),
    /// The population would hold more numbers than [`MAX_POPULATION_VALUES`] (it is allocated
    /// before anything runs).
    ///
    /// [`MAX_POPULATION_VALUES`]: super::MAX_POPULATION_VALUES
    #[error(
        "a population of {size} candidates × {dimension} variables is {} numbers, more than \
         the {maximum} a population may hold",
        *size as u128 * *dimension as u128
    )]
    PopulationTooLarge {
        /// Requested population size.
        size: usize,
        /// Variables per candidate.
        dimension: usize,
        /// Most numbers (candidates × variables) allowed.
        maximum: usize,
    },
    /// A checkpoint's content is not a state the executor can reach (a value outside the
    /// bounds, a NaN cost, counters that disagree): it was edited or damaged.
    #[error("the checkpoint is not a valid state: {0}")]
    CheckpointInvalid(String),
    /// The stop flag was raised before the initial population was evaluated: there is no
    /// generation to keep (a later stop ends the run with [`StopReason::Interrupted`]).
    ///
    /// [`StopReason::Interrupted`]: super::StopReason::Interrupted
    #[error("interrupted while the initial population was evaluated: no generation to keep")]
    Interrupted,
    /// A checkpoint does not fit the problem or the optimizer it is resumed with.
    #[error("checkpoint does not match: {field} is {found}, expected {expected}")]
    CheckpointMismatch {
        /// What differs.
        field: &'static str,
        /// What the executor expects.
        expected: String,
        /// What the checkpoint holds.
        found: String,
    },
}
