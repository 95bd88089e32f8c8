//! Observers: per-generation progress for logging, plotting or live display.
//!
//! `()` is the no-op observer, so "no observer" costs nothing; any
//! `FnMut(&Progress<'_>)` closure is an observer too.

use serde::{Deserialize, Serialize};

use super::serde_exact;

/// Summary of the population after one generation (generation 0 = the initial population).
///
/// One row of the run's history. It holds no clock reading, so it is reproducible.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    /// Generation number; 0 is the initial population.
    pub generation: u64,
    /// Evaluations used so far, the initial population included.
    pub evaluations: u64,
    /// Lowest cost in the population.
    #[serde(with = "serde_exact::scalar")]
    pub best_cost: f64,
    /// Mean of the finite costs in the population (`+∞` if none is finite).
    #[serde(with = "serde_exact::scalar")]
    pub mean_cost: f64,
    /// Highest cost in the population (`+∞` if any candidate diverged).
    #[serde(with = "serde_exact::scalar")]
    pub worst_cost: f64,
    /// Position of the best candidate.
    #[serde(with = "serde_exact::vec")]
    pub best_x: Vec<f64>,
    /// Candidates of the population whose cost is `+∞` (diverged).
    pub infinite: usize,
    /// Evaluations so far that returned `+∞` or NaN, the initial population included.
    pub diverged: u64,
}

/// What an observer is shown.
#[derive(Clone, Copy, Debug)]
pub struct Progress<'a> {
    /// Name of the algorithm.
    pub algorithm: &'static str,
    /// The generation just completed.
    pub record: &'a GenerationRecord,
    /// Whether the best cost strictly improved in this generation (always `true` for
    /// generation 0).
    pub new_best: bool,
}

/// Receives progress after generations selected by its [`ObserverMode`].
pub trait Observer {
    /// Called after a selected generation.
    fn observe(&mut self, progress: &Progress<'_>);
}

impl Observer for () {
    #[inline]
    fn observe(&mut self, _progress: &Progress<'_>) {}
}

impl<F: FnMut(&Progress<'_>)> Observer for F {
    fn observe(&mut self, progress: &Progress<'_>) {
        self(progress)
    }
}

/// When an observer is called.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ObserverMode {
    /// After every generation.
    Always,
    /// After generations `0, n, 2n, …`; `Every(0)` never fires.
    Every(u64),
    /// After generation 0 and every generation whose best cost strictly improved.
    NewBest,
    /// Never.
    Never,
}

impl ObserverMode {
    /// Whether an observer in this mode is called after `generation`.
    pub fn fires(self, generation: u64, new_best: bool) -> bool {
        match self {
            ObserverMode::Always => true,
            ObserverMode::Every(n) => n > 0 && generation.is_multiple_of(n),
            ObserverMode::NewBest => new_best,
            ObserverMode::Never => false,
        }
    }
}
