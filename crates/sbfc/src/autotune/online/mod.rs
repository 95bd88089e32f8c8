//! Online tuning: a controller's gains are tuned **while the one real loop runs**, as the paper
//! does (Algorithm 1, lines 11–13; Section IV: "best SBFC gains obtained at 0.13 seconds").
//!
//! The design, and why (`docs/online-tuning.md` has the measurements behind each choice):
//!
//! * **An incumbent and challengers, compared in pairs.** One set of gains, the *incumbent*,
//!   drives the real loop. The optimizer (JAYA, SAMP-JAYA or TLBO, one generation per update)
//!   proposes *challengers*. A challenger replaces the incumbent only if it is better **on the
//!   same situation** by a margin (default 5 %): `J_challenger < (1 − margin) J_incumbent`. So
//!   tuning never switches to gains that merely met an easier moment of the task.
//! * **Two ways to score.** [`OnlineStrategy::Lookahead`]: at every update (default every
//!   0.2 s) the real loop's state is copied (plant state, held torque, controller state, time)
//!   and the incumbent, the population and the new candidates are all rolled out from that one
//!   snapshot over the same horizon (default 2 s) on a *model* ([`RolloutModel`]); a switch
//!   also must not raise the peak `‖e1‖∞` of the rollout. [`OnlineStrategy::Live`]: the
//!   candidates themselves drive the real loop, one window each, between two windows of the
//!   incumbent (`I C₁ I C₂ I …`); a challenger's score is its window's cost over the geometric
//!   mean of the two incumbent windows beside it, and a challenger must win twice (a second,
//!   confirming trial) before it is crowned. A challenger whose `‖e1‖∞` passes `guard` × the
//!   incumbent's is stopped at once and the incumbent takes over.
//! * **A model that knows what a controller can know.** [`RolloutModel::Estimated`] (the
//!   default) rolls out the scenario's robot (or a deliberately wrong copy of it,
//!   [`OnlineTuner::model`]) with the known torque limits and an **uncertainty estimate**
//!   computed from measurements only ([`UncertaintyEstimator`]): per joint, the torque
//!   `M₀(q) q̈ + C₀(q, q̇) q̇ + G₀(q)` the model needed (`q̈` from differences of the measured
//!   `q̇`) regressed on the command `T_c`, as an effectiveness `λ̂` (the loss of effectiveness
//!   of a fault) and an offset `d̂` (the disturbance, a stuck torque, the model's error),
//!   held over the horizon: the rollouts apply `S(λ̂ T_c) + d̂`. So the model absorbs the
//!   disturbance *and* the actuator faults, which the controller cannot see.
//!   [`RolloutModel::Nominal`] leaves the estimate out; [`RolloutModel::Oracle`] rolls out the
//!   true plant — **for study only**, a real controller cannot have it.
//! * **A model it does not believe blindly.** If the model predicts the incumbent far worse
//!   than the loop measures (`trust` × the last watch cost, default 10×), it is wrong here (a
//!   fault it cannot represent yet, a transient): no switch at that update.
//! * **A cost that rewards convergence.** A rollout (or live window) is scored by `J` over its
//!   later part only, `[score_from × horizon, horizon)` (default: the last 40 %). Scored
//!   from the first sample, a short horizon from the start-up state (1 rad away, torques
//!   saturated) rewards gains that do not correct at all.
//! * **It keeps watching.** Tuning is *armed* at the start. After `stall` seconds without a
//!   switch (default 2 s) it goes *idle*: the incumbent drives and no rollout runs. A
//!   [`Watch`] measures the real loop's cost in consecutive windows (default 0.5 s); while idle,
//!   a window whose cost exceeds `rearm` × the level measured while the tuner settled (default
//!   2×) **re-arms** it — a fault onset is detected from measurements, never from the fault
//!   schedule. Re-arming refreshes the worse half of the population (around the incumbent and
//!   across the box). Every switch, idle and re-arm is an [`OnlineEvent`] with its time and
//!   reason.
//! * **Warm, bounded search.** The initial population is the start gains, log-normal
//!   perturbations of them (`local` of it, spread `spread` in log units), and uniform draws in
//!   the box; every candidate is clamped into the bounds, and a candidate the controller
//!   rejects (e.g. forward Euler would lose φ̂ > 0 at this control period) is never applied.
//!
//! Gains switch without resetting the controller's state (φ̂ for SBFC): the same
//! [`LoopState`] continues with the controller built by [`Tunable::with_gain_vector`].
//! Every sample of the real loop is seen by the caller's [`sim::Observer`], whose `Break`
//! (Ctrl-C) stops the run cleanly with [`Outcome::Interrupted`].
//!
//! **Reproducible.** Random numbers come from one seeded [`ChaCha8Rng`], drawn only in the
//! serial parts; rollouts run in parallel into fixed slots; so the run is bit-identical with 1
//! or N threads. Wall-clock times are measured ([`OnlineTiming`]) but never steer the run.
//!
//! **Cost.** A look-ahead update rolls out `1 + population + evaluations per generation`
//! candidates (JAYA: `2 × population + 1`) over the horizon, so while armed the tuner
//! simulates `(2 n + 1) × horizon / period` seconds of the model per second of the task
//! (defaults: 41 × 2 s / 0.2 s = 410). The two-link model simulates a second in ≈ 1.5 ms on
//! one core, so that is ≈ 0.6 s of computing per second of the task while armed, and idle
//! periods cost nothing: faster than real time on one core.
//! [`OnlineSettings::rollout_steps_per_update`] gives the count; [`OnlineTiming`] measures it.
//! Live tuning costs nothing beyond the loop itself.
//!
//! A simplification to keep in mind on a real robot: the gains chosen from the snapshot at
//! `t` drive from `t` on; a tuner running beside a robot would apply them once computed.
//!
//! ```
//! use sbfc::case_study;
//! use sbfc::control::SbfcGains;
//! use sbfc::reference::Omega;
//! use sbfc::sim::Outcome;
//! use sbfc::autotune::{OnlineSettings, OnlineStrategy, OnlineTuner};
//!
//! let plant = case_study::plant(case_study::FAULT_ONSETS);
//! let task = case_study::task(Omega::PiOver4, 0.5);
//! let sbfc = case_study::sbfc(&plant.robot);
//! let bounds = SbfcGains::CDC2024.to_array().map(|g| (0.5 * g, 2.0 * g)).to_vec();
//! let mut settings = OnlineSettings::new(
//!     OnlineStrategy::Lookahead { period: 0.1, horizon: 0.2, model: Default::default() },
//!     bounds,
//! );
//! settings.population = 4;
//! let result = OnlineTuner::new(&plant, &task, &sbfc, &settings).threads(1).run(&mut ())?;
//! assert_eq!(result.outcome, Outcome::Completed { k: 5000 });
//! assert_eq!(result.history.len(), 5); // one update every 0.1 s
//! # Ok::<(), sbfc::autotune::OnlineError>(())
//! ```

mod estimator;
mod live;
mod lookahead;
mod search;
mod watch;

pub use estimator::UncertaintyEstimator;
pub use watch::Watch;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::control::Tunable;
use crate::dynamics::Manipulator;
use crate::error::{Error, check};
use crate::sim::metrics::CostKind;
use crate::sim::{self, Outcome, Plant, Task};
use crate::tune::{Algorithm, Optimizer, TuneError, check_bounds};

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
    /// ([`UncertaintyEstimator`]: effectiveness `λ̂` and offset `d̂` per joint) held over the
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
    /// The tuned controller's own gains ([`Tunable::gain_vector`]), clamped into the bounds.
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
    /// Seed of the [`ChaCha8Rng`] (default 0).
    pub seed: u64,
    /// `(lower, upper)` per gain, in the controller's [`Tunable::gain_names`] order;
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

/// One row of the history: after each look-ahead update, or each live generation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OnlineRecord {
    /// Look-ahead: the snapshot time. Live: the end of the generation's last trial (s).
    pub t: f64,
    /// Updates (look-ahead) or generations (live) so far, this one included; live
    /// generation 0 is the initial population.
    pub generation: u64,
    /// Look-ahead: the incumbent's rollout cost from this snapshot. Live: 1, the reference of
    /// the relative scores.
    pub incumbent_cost: f64,
    /// The best challenger's cost on the same footing (look-ahead: rollout cost; live: its
    /// score relative to the incumbent).
    pub best_cost: f64,
    /// Mean of the finite costs of the population.
    pub mean_cost: f64,
    /// Members of the population whose cost is `+∞`.
    pub infinite: usize,
    /// Whether the incumbent changed at this row.
    pub switched: bool,
    /// Look-ahead: whether the model was trusted (it predicted the incumbent's cost within
    /// `trust` × the last measured cost); a switch needs it. Live: always.
    pub trusted: bool,
    /// The incumbent after this row.
    pub gains: Vec<f64>,
}

/// What happened, when and why.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum OnlineEvent {
    /// A challenger won: from `t` on it drives the loop.
    Switch {
        t: f64,
        /// The incumbent's cost and the challenger's on the same footing (look-ahead: rollouts
        /// from one snapshot; live: the challenger's relative scores of its two trials, the
        /// incumbent's being 1).
        incumbent_cost: f64,
        challenger_cost: f64,
        gains: Vec<f64>,
    },
    /// No challenger won for `stall` s: tuning rests; `reference` is the highest watch cost
    /// measured while it settled.
    Idle { t: f64, reference: f64 },
    /// A watch window's cost rose past `rearm` × `reference`: tuning resumes.
    Rearm {
        t: f64,
        measured: f64,
        reference: f64,
    },
    /// Tuning stopped for good (`max_updates` or `tune_until`).
    Finished { t: f64 },
}

impl OnlineEvent {
    /// When it happened (s).
    pub fn t(&self) -> f64 {
        match *self {
            Self::Switch { t, .. }
            | Self::Idle { t, .. }
            | Self::Rearm { t, .. }
            | Self::Finished { t } => t,
        }
    }
}

/// Wall-clock measurements of a run (not reproducible; they never steer it).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct OnlineTiming {
    /// Time spent tuning: rollouts and optimizer (look-ahead), bookkeeping (live) (s).
    pub tuner_s: f64,
    /// The longest single look-ahead update (s).
    pub worst_update_s: f64,
    /// Simulated time of the real loop (s).
    pub simulated_s: f64,
}

impl OnlineTiming {
    /// Tuner wall time per simulated second: below 1 is faster than real time.
    pub fn real_time_factor(&self) -> f64 {
        if self.simulated_s > 0.0 {
            self.tuner_s / self.simulated_s
        } else {
            0.0
        }
    }
}

/// What an online run returns.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OnlineResult {
    /// How the real loop ended (`Completed`, or `Diverged` / `Interrupted` with the samples
    /// observed).
    pub outcome: Outcome,
    /// One row per look-ahead update or live generation.
    pub history: Vec<OnlineRecord>,
    /// Switches, idles and re-arms, in time order.
    pub events: Vec<OnlineEvent>,
    /// `(t, gains)` each time the active gains change, `t` the first sample they drive; the
    /// first entry is `(0, start gains)`, so the list is the whole gain schedule.
    pub switches: Vec<(f64, Vec<f64>)>,
    /// The watch windows' costs on the real loop: `(end of window, J)`.
    pub measured: Vec<(f64, f64)>,
    /// The gains driving the loop at the end.
    pub final_gains: Vec<f64>,
    /// Look-ahead: rollouts simulated. Live: challenger windows driven.
    pub rollouts: u64,
    /// Of those, how many diverged (look-ahead) or were stopped by the guard (live).
    pub rejected: u64,
    /// Simulated steps of rollouts (look-ahead; 0 for live).
    pub rollout_steps: u64,
    /// Wall-clock measurements.
    #[serde(skip)]
    pub timing: OnlineTiming,
}

impl OnlineResult {
    /// Time of the last switch at or before `t` (s): when the gains driving at `t` were
    /// found; `None` if the start gains still drive.
    pub fn found_at(&self, t: f64) -> Option<f64> {
        self.switches
            .iter()
            .skip(1)
            .take_while(|(ts, _)| *ts <= t)
            .last()
            .map(|(ts, _)| *ts)
    }

    /// The time, after `start`, of the last switch in `[start, end)` (s); `None` if there is
    /// none. Reported per phase beside the settling time (the paper's "0.13 s" is such a time).
    pub fn last_switch_in(&self, start: f64, end: f64) -> Option<f64> {
        self.switches
            .iter()
            .skip(1)
            .rev()
            .find(|(t, _)| *t >= start && *t < end)
            .map(|(t, _)| t - start)
    }
}

/// Why an online run could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OnlineError {
    /// Plant, task, controller or a setting is invalid.
    #[error(transparent)]
    Setup(#[from] Error),
    /// Bounds, population or thread settings are invalid.
    #[error(transparent)]
    Tune(#[from] TuneError),
    /// The bounds do not have one entry per gain.
    #[error("the controller has {gains} gains: got {len} bounds")]
    BoundsDimension { len: usize, gains: usize },
    /// The start gains do not have one entry per gain.
    #[error("the controller has {gains} gains: got {len} start gains")]
    StartDimension { len: usize, gains: usize },
    /// The start gains are not allowed by the controller.
    #[error("the start gains are rejected: {0}")]
    StartRejected(Error),
}

/// An online tuning run of controller `C` on `plant` (module docs).
pub struct OnlineTuner<'a, M: Manipulator, C: Tunable> {
    plant: &'a Plant<M>,
    task: &'a Task,
    base: &'a C,
    settings: &'a OnlineSettings,
    model: Option<M>,
    threads: Option<usize>,
}

impl<'a, M, C> OnlineTuner<'a, M, C>
where
    M: Manipulator + Clone,
    C: Tunable + Clone,
{
    /// Tune `base`'s gains on `plant` over `task` with `settings`. `base` gives everything but
    /// the gains.
    pub fn new(
        plant: &'a Plant<M>,
        task: &'a Task,
        base: &'a C,
        settings: &'a OnlineSettings,
    ) -> Self {
        Self {
            plant,
            task,
            base,
            settings,
            model: None,
            threads: None,
        }
    }

    /// The robot the rollouts and the uncertainty estimate assume (default: the plant's own):
    /// e.g. a copy with wrong masses, to study a wrong model.
    pub fn model(mut self, robot: M) -> Self {
        self.model = Some(robot);
        self
    }

    /// Rollouts in rayon's global pool (`None`, the default), the calling thread (`Some(1)`)
    /// or a dedicated pool. The result does not depend on it.
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads);
        self
    }

    /// Runs the whole task, every real sample seen by `observer`. Errors are setup errors
    /// only; a divergence or an interruption of the real loop is in [`OnlineResult::outcome`].
    pub fn run<O: sim::Observer>(&self, observer: &mut O) -> Result<OnlineResult, OnlineError> {
        let s = self.settings;
        let d = self.base.gain_names().len();
        validate(self.task, s, d, self.threads)?;
        let model = self
            .model
            .clone()
            .unwrap_or_else(|| self.plant.robot.clone());
        crate::error::check_len("model robot", model.dof(), self.plant.robot.dof())?;
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
        let start = search::start(&mut rng, s, &self.base.gain_vector());
        self.base
            .with_gain_vector(&start)
            .and_then(|c| c.check_period(self.task.control_period()).map(|()| c))
            .map_err(OnlineError::StartRejected)?;
        let population = search::initial_population(&mut rng, s, &start);
        let run = Run {
            plant: self.plant,
            task: self.task,
            base: self.base,
            settings: s,
            model,
            d,
        };
        match s.strategy {
            OnlineStrategy::Live { window } => live::run(
                &run,
                steps_of(window, self.task.dt),
                start,
                population,
                rng,
                observer,
            ),
            OnlineStrategy::Lookahead {
                period,
                horizon,
                model,
            } => {
                let evaluator = crate::tune::Evaluator::new(self.threads)?;
                let steps = (
                    steps_of(period, self.task.dt),
                    steps_of(horizon, self.task.dt),
                );
                lookahead::run(
                    &run, model, steps, &evaluator, start, population, rng, observer,
                )
            }
        }
    }
}

/// Everything a strategy needs, checked.
struct Run<'a, M, C> {
    plant: &'a Plant<M>,
    task: &'a Task,
    base: &'a C,
    settings: &'a OnlineSettings,
    /// The robot a controller assumes.
    model: M,
    /// Number of gains.
    d: usize,
}

impl<M, C> Run<'_, M, C> {
    /// The first sample at which tuning has stopped for good.
    fn tune_end(&self) -> u64 {
        let steps = self.task.steps();
        self.settings
            .tune_until
            .map_or(steps, |t| self.task.index(t).min(steps))
    }

    /// The sample where a window of `len` samples starting at `k` begins to be scored.
    fn score_start(&self, k: u64, len: u64) -> u64 {
        k + ((len as f64 * self.settings.score_from).floor() as u64).min(len - 1)
    }
}

fn validate(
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
fn steps_of(t: f64, dt: f64) -> u64 {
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

/// Mean of the finite costs (`+∞` if none).
fn mean_finite(cost: &[f64]) -> f64 {
    let (sum, n) = cost
        .iter()
        .filter(|c| c.is_finite())
        .fold((0.0, 0usize), |(s, n), &c| (s + c, n + 1));
    if n > 0 { sum / n as f64 } else { f64::INFINITY }
}

/// The gain schedule of the real loop: the active controller and its switches.
struct Active<C> {
    gains: Vec<f64>,
    controller: C,
    switches: Vec<(f64, Vec<f64>)>,
}

impl<C: Tunable> Active<C> {
    fn new(base: &C, gains: Vec<f64>) -> Result<Self, Error> {
        Ok(Self {
            controller: base.with_gain_vector(&gains)?,
            switches: vec![(0.0, gains.clone())],
            gains,
        })
    }

    /// Make `gains` drive the loop from time `t` on (a no-op if they already do).
    fn set(&mut self, base: &C, gains: &[f64], t: f64) -> Result<(), Error> {
        if gains != self.gains.as_slice() {
            self.controller = base.with_gain_vector(gains)?;
            self.gains = gains.to_vec();
            self.switches.push((t, self.gains.clone()));
        }
        Ok(())
    }
}
