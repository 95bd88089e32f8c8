//! What an online run is asked to do: the strategy, the rollout model, the start, every
//! setting, and their validation.

use crate::error::{Error, check};
use crate::sim::Task;
use crate::sim::metrics::CostKind;
use crate::tune::{Algorithm, Optimizer, TuneError, check_bounds};

use super::OnlineError;

/// How candidates are scored while the loop runs (module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "strategy", rename_all = "snake_case", deny_unknown_fields)]
pub enum OnlineStrategy {
    /// Candidates drive the real loop in turns, `window` s each, between windows of the
    /// incumbent.
    Live {
        /// Length of one turn (s); rounded to whole steps, at least two.
        window: f64,
    },
    /// Every `period` s, roll the incumbent and the candidates out from a snapshot of the real
    /// loop over `horizon` s on `model`; switch to the best if it wins by the margin.
    Lookahead {
        /// Time between updates (s); rounded to whole steps, at least one.
        period: f64,
        /// Length of every rollout (s); rounded to whole steps, at least two.
        horizon: f64,
        /// What the rollouts simulate.
        #[serde(default)]
        model: RolloutModel,
    },
}

impl OnlineStrategy {
    /// Default live window (s).
    pub const DEFAULT_WINDOW: f64 = 0.2;
    /// Default look-ahead update period (s).
    pub const DEFAULT_PERIOD: f64 = 0.2;
    /// Default look-ahead horizon (s): long against the loop's time constants.
    pub const DEFAULT_HORIZON: f64 = 2.0;

    /// `Live` with the default window.
    pub fn live() -> Self {
        Self::Live {
            window: Self::DEFAULT_WINDOW,
        }
    }

    /// `Lookahead` with the default period, horizon and model.
    pub fn lookahead() -> Self {
        Self::Lookahead {
            period: Self::DEFAULT_PERIOD,
            horizon: Self::DEFAULT_HORIZON,
            model: RolloutModel::default(),
        }
    }

    /// The default population: 20 for look-ahead (rollouts are cheap and parallel); 6 for
    /// live, where every candidate drives the real loop for two windows and a generation
    /// must fit in a few seconds of the task.
    pub fn default_population(&self) -> usize {
        match self {
            Self::Live { .. } => 6,
            Self::Lookahead { .. } => 20,
        }
    }

    /// The default watch window: 0.5 s of the loop for look-ahead; for live, where the watch
    /// sees only the scored part of the incumbent's windows, 0.2 s of those (about a second of
    /// the task).
    pub fn default_watch_window(&self) -> f64 {
        match self {
            Self::Live { .. } => 0.2,
            Self::Lookahead { .. } => 0.5,
        }
    }

    /// `"live"`, `"lookahead"`, `"lookahead-nominal"` or `"lookahead-oracle"`: the label to
    /// print with results.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Live { .. } => "live",
            Self::Lookahead { model, .. } => match model {
                RolloutModel::Estimated { .. } => "lookahead",
                RolloutModel::Nominal => "lookahead-nominal",
                RolloutModel::Oracle => "lookahead-oracle",
            },
        }
    }
}

/// What look-ahead rollouts simulate.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RolloutModel {
    /// The model robot with the known torque limits and the uncertainty estimate
    /// ([`UncertaintyEstimator`](super::UncertaintyEstimator): effectiveness `λ̂` and offset `d̂` per joint) held over the
    /// horizon (the default): what a controller can know.
    Estimated {
        /// Memory of the estimate (s): the time constant of its exponential weights.
        memory: f64,
    },
    /// The model robot with the known limits, no faults and no disturbance.
    Nominal,
    /// The true plant, disturbance and faults included. **For study only.**
    Oracle,
}

impl RolloutModel {
    /// Default memory of the uncertainty estimate (s).
    pub const DEFAULT_MEMORY: f64 = 1.0;
}

impl Default for RolloutModel {
    fn default() -> Self {
        Self::Estimated {
            memory: Self::DEFAULT_MEMORY,
        }
    }
}

/// Where the incumbent starts.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// The tuned controller's own gains ([`Tunable::gain_vector`](crate::control::Tunable::gain_vector)), clamped into the bounds.
    #[default]
    Base,
    /// These gains, clamped into the bounds.
    Gains(Vec<f64>),
    /// Uniform in the bounds, drawn first from the seeded generator (the paper starts from
    /// random gains).
    Random,
}

/// Settings of an online run. [`OnlineSettings::new`] gives the defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct OnlineSettings {
    pub strategy: OnlineStrategy,
    /// The optimizer (default JAYA, the paper's).
    pub algorithm: Algorithm,
    /// Population size (default: [`OnlineStrategy::default_population`]; ≥ 2 for JAYA and
    /// TLBO, ≥ 4 for SAMP-JAYA).
    pub population: usize,
    /// Seed of the [`ChaCha8Rng`](rand_chacha::ChaCha8Rng) (default 0).
    pub seed: u64,
    /// `(lower, upper)` per gain, in the controller's [`Tunable::gain_names`](crate::control::Tunable::gain_names) order;
    /// `lower ≤ upper`, both `> 0` (Remark 3; `lower == upper` pins a gain).
    pub bounds: Vec<(f64, f64)>,
    /// The cost `J` of a rollout or window (default RMS of `ē`).
    pub cost: CostKind,
    /// The first incumbent (default: the controller's own gains).
    pub start: Start,
    /// A challenger must beat the incumbent by this fraction (default 0.05): `J_c < (1 −
    /// margin) J_i`. In `[0, 1)`.
    pub margin: f64,
    /// Fraction of the initial population (beside the start) drawn around the start gains
    /// (default 0.5); the rest is uniform in the box. In `[0, 1]`.
    pub local: f64,
    /// Spread of those draws: each gain times `exp(spread · z)`, `z ~ N(0, 1)` (default 0.5).
    pub spread: f64,
    /// A rollout or window is scored over `[score_from × length, length)` (default 0.6: its
    /// last 40 %). In `[0, 1)`.
    pub score_from: f64,
    /// Go idle after this long without a switch (s; default 2). `None`: never idle.
    pub stall: Option<f64>,
    /// While idle, re-arm when a watch window's cost exceeds this factor times the level
    /// measured while the tuner settled (default 2; > 1). `None`: never re-arm.
    pub rearm: Option<f64>,
    /// Length of the watch windows (s; default [`OnlineStrategy::default_watch_window`]).
    pub watch_window: f64,
    /// Look-ahead: a model whose rollout of the incumbent costs more than `trust` × the last
    /// measured watch cost is not trusted at this update: no switch (default 10; > 1).
    pub trust: f64,
    /// Live: stop a challenger whose `‖e1‖∞` exceeds `guard` × the largest `‖e1‖∞` of the
    /// incumbent's last window (default 1.2; ≥ 1): exploring on the real loop may cost at
    /// most this much tracking.
    pub guard: f64,
    /// Stop tuning for good after this many updates (look-ahead) or generations (live).
    /// `None` (default): no limit.
    pub max_updates: Option<u64>,
    /// Stop tuning for good at this time (s). `None` (default): tune to the end of the task.
    pub tune_until: Option<f64>,
}

impl OnlineSettings {
    /// The defaults (module docs) for `strategy` within `bounds`, starting from the
    /// controller's own gains.
    pub fn new(strategy: OnlineStrategy, bounds: Vec<(f64, f64)>) -> Self {
        Self {
            strategy,
            algorithm: Algorithm::Jaya,
            population: strategy.default_population(),
            seed: 0,
            bounds,
            cost: CostKind::Rms,
            start: Start::Base,
            margin: 0.05,
            local: 0.5,
            spread: 0.5,
            score_from: 0.6,
            stall: Some(2.0),
            rearm: Some(2.0),
            watch_window: strategy.default_watch_window(),
            trust: 10.0,
            guard: 1.2,
            max_updates: None,
            tune_until: None,
        }
    }

    /// Rollouts of one look-ahead update: the incumbent, the population and one generation's
    /// candidates; 0 for `live`.
    pub fn rollouts_per_update(&self) -> u64 {
        match self.strategy {
            OnlineStrategy::Live { .. } => 0,
            OnlineStrategy::Lookahead { .. } => {
                1 + self.population as u64
                    + self.algorithm.evaluations_per_generation(self.population)
            }
        }
    }

    /// Simulated steps of one look-ahead update (rollouts × horizon); 0 for `live`.
    pub fn rollout_steps_per_update(&self, dt: f64) -> u64 {
        match self.strategy {
            OnlineStrategy::Live { .. } => 0,
            OnlineStrategy::Lookahead { horizon, .. } => {
                self.rollouts_per_update() * steps_of(horizon, dt)
            }
        }
    }
}

/// `Ok` if the settings can run on `task` with `d` gains and `threads`.
pub(super) fn validate(
    task: &Task,
    s: &OnlineSettings,
    d: usize,
    threads: Option<usize>,
) -> Result<(), OnlineError> {
    if s.bounds.len() != d {
        return Err(OnlineError::BoundsDimension {
            len: s.bounds.len(),
            gains: d,
        });
    }
    check_bounds(&s.bounds)?;
    s.algorithm.check_bounds(&s.bounds)?;
    // Gains are positive whatever the algorithm (Remark 3; TLBO alone would accept any sign).
    crate::tune::check_positive("online tuning", &s.bounds)?;
    let minimum = s.algorithm.min_population();
    if s.population < minimum {
        return Err(TuneError::PopulationTooSmall {
            algorithm: s.algorithm.name(),
            size: s.population,
            minimum,
        }
        .into());
    }
    if threads == Some(0) {
        return Err(TuneError::ZeroThreads.into());
    }
    if let Start::Gains(g) = &s.start
        && g.len() != d
    {
        return Err(OnlineError::StartDimension {
            len: g.len(),
            gains: d,
        });
    }
    check("dt", task.dt, "a finite step > 0 (s)", |v| {
        v.is_finite() && v > 0.0
    })?;
    check("margin", s.margin, "a fraction in [0, 1)", |v| {
        (0.0..1.0).contains(&v)
    })?;
    check("local", s.local, "a fraction in [0, 1]", |v| {
        (0.0..=1.0).contains(&v)
    })?;
    check(
        "spread",
        s.spread,
        "a finite spread ≥ 0 (log units)",
        |v| v.is_finite() && v >= 0.0,
    )?;
    check("score_from", s.score_from, "a fraction in [0, 1)", |v| {
        (0.0..1.0).contains(&v)
    })?;
    check("trust", s.trust, "a factor > 1", |v| v > 1.0)?;
    check("guard", s.guard, "a finite factor ≥ 1", |v| {
        v.is_finite() && v >= 1.0
    })?;
    if let Some(v) = s.stall {
        check("stall", v, "a finite time > 0 (s)", |v| {
            v.is_finite() && v > 0.0
        })?;
    }
    if let Some(v) = s.rearm {
        check("rearm", v, "a finite factor > 1", |v| {
            v.is_finite() && v > 1.0
        })?;
    }
    if let Some(t) = s.tune_until {
        check("tune_until", t, "a finite time ≥ 0 (s)", |v| {
            v.is_finite() && v >= 0.0
        })?;
    }
    if s.max_updates == Some(0) {
        return Err(TuneError::ZeroBudget { budget: "update" }.into());
    }
    check_steps("watch_window", s.watch_window, task.dt, 1.0)?;
    match s.strategy {
        OnlineStrategy::Live { window } => check_steps("window", window, task.dt, 2.0)?,
        OnlineStrategy::Lookahead {
            period,
            horizon,
            model,
        } => {
            check_steps("period", period, task.dt, 1.0)?;
            check_steps("horizon", horizon, task.dt, 2.0)?;
            if let RolloutModel::Estimated { memory } = model {
                check("memory", memory, "a finite time > 0 (s)", |v| {
                    v.is_finite() && v > 0.0
                })?;
            }
        }
    }
    Ok(())
}

/// `round(t / dt)`.
pub(super) fn steps_of(t: f64, dt: f64) -> u64 {
    (t / dt).round().max(0.0) as u64
}

/// `Ok` if `t` is finite and at least `min` steps long.
fn check_steps(field: &'static str, t: f64, dt: f64, min: f64) -> Result<(), Error> {
    let expected = if min > 1.0 {
        "a finite time of at least two steps dt (s)"
    } else {
        "a finite time of at least one step dt (s)"
    };
    check(field, t, expected, |v| {
        v.is_finite() && (v / dt).round() >= min
    })
}
