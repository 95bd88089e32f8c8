//! Online tuning: the SBFC gains are tuned **while the one real loop runs**, as the paper does
//! (Algorithm 1, lines 11–13; Section IV: "best SBFC gains obtained at 0.13 seconds"). SPEC §8,
//! "Modes: online".
//!
//! [`run_online`] runs the whole task (`task.steps()` samples) on the true plant, every sample
//! seen by the caller's [`sim::Observer`] (whose `Break`, e.g. Ctrl-C, stops the run cleanly with
//! [`Outcome::Interrupted`]). The gains of the [`Sbfc`] switch during the run **without
//! resetting φ̂**: the same [`LoopState`] (plant state, held torque, φ̂) simply continues with a
//! controller built by [`Sbfc::with_gains`]. Sbfc's signals log the active gains, so a time
//! series shows every switch; [`OnlineResult::switches`] lists them.
//!
//! Two strategies ([`OnlineStrategy`]):
//!
//! * **`live`** — candidates take turns driving the real loop, one window each (default
//!   10 ms = 100 samples at 10 kHz), and are scored by the cost `J` of that window
//!   ([`CostKind`], RMS of `ē` by default). Generation 0 is the initial population (member 0 =
//!   the start gains unless switched off, the rest uniform in the bounds, the offline
//!   [`Executor`](super::Executor)'s random-number order); then each JAYA / SAMP-JAYA / TLBO
//!   generation builds its candidates from the population, each drives one window in turn, and
//!   replaces its parent only if its window cost is strictly lower than the parent's **stored**
//!   cost. A generation completes when every candidate of it has had its turn (TLBO: two turns
//!   per learner, teacher then learner phase). A generation is started only if it can finish
//!   before the tuning stops (end of the task, `tune_until`, `max_generations`); from then on
//!   the population best drives the rest. The real loop is one physical loop, so this is
//!   strictly sequential; it costs nothing beyond the run itself.
//!
//!   **Known weakness:** live costs compare *different windows of a changing task* — a candidate
//!   scored while the reference swings, a fault starts or an earlier candidate left a large error
//!   behind is judged on a harder window than its parent was. Stored costs are never refreshed,
//!   so a candidate lucky with an easy window may stay "best". A candidate whose window diverges
//!   ends the run ([`Outcome::Diverged`]: it was the real plant), reported, never a panic.
//!
//! * **`lookahead`** — every update period (default 10 ms), from a clone of the real
//!   [`LoopState`] (the measured plant state, φ̂ and the held torque, at the current sample `k`,
//!   so reference and time are right), every candidate is rolled out over a horizon (default
//!   50 ms) on the **nominal model** [`Plant::nominal`] — the same robot and torque limits
//!   without the disturbance and without faults, which the controller cannot know. At each
//!   update: the current population's costs are refreshed at this state, one optimizer
//!   generation runs (its candidates rolled out the same way, greedy acceptance on the fresh
//!   costs), and the population best drives the real loop until the next update. Rollouts run in
//!   parallel (rayon) into fixed slots; random numbers are drawn only in the serial update step,
//!   so the result is identical with 1 or N threads. A diverging rollout costs `+∞` and is
//!   counted ([`OnlineResult::diverged`]); it never touches the real loop.
//!   `oracle: true` rolls out the **true** plant (disturbance and faults) instead: **for study
//!   only**, a controller cannot have it.
//!
//!   **Known weaknesses:** the nominal model has no disturbance, so rollouts cannot see that
//!   higher gains reject it better, and they tend to pick low gains that leave a larger
//!   steady-state error on the true plant; a horizon of 50 ms is short against φ̂'s time
//!   constant (`1 / (k σ)`, ~100 ms with the paper's gains), so the cost is myopic. Because costs
//!   are refreshed at every update, the best (applied) gains change at almost every update, and
//!   [`OnlineResult::best_found_at`] then lies near the end of the tuning time.
//!
//!   **Cost per update:** `(population + evaluations per generation) × horizon / dt` simulated
//!   steps (JAYA and SAMP-JAYA: `2 × population`, TLBO: `3 × population` rollouts). With the
//!   defaults (population 20, horizon 50 ms, dt 1e-4 s) that is 40 × 500 = 2·10⁴ steps per
//!   10 ms update, i.e. ~200 rollout steps per real step. The paper's 1e-4 s update step
//!   (`period = dt`) is accepted, but then every real step costs 2·10⁴ simulated steps: 2·10⁴
//!   times the work of simulating the loop alone (SPEC §8's "~10⁴×" for 20 candidates). For
//!   scale: the two-link arm costs roughly 0.3–0.5 µs per simulated step on a current desktop
//!   core, so the defaults take about 0.5–1 s of wall time per simulated second and `period = dt`
//!   about 60–100 s. [`OnlineSettings::rollout_steps`] gives the total of a run before
//!   it starts.
//!
//! ```
//! use sbfc::actuator::{Actuators, TorqueLimit};
//! use sbfc::control::{Adaptation, Sbfc, SbfcGains};
//! use sbfc::disturbance::{Disturbance, Entry};
//! use sbfc::dynamics::{Manipulator, TwoLink};
//! use sbfc::reference::{Omega, Reference};
//! use sbfc::sim::{Outcome, Plant, StateBound, Task};
//! use sbfc::tune::{Algorithm, OnlineSettings, OnlineStrategy, run_online};
//!
//! let robot = TwoLink::cdc2024();
//! let i_min_inv = robot.inverse_inertia_bound();
//! let plant = Plant {
//!     actuators: Actuators::healthy(2, TorqueLimit::CDC2024),
//!     robot,
//!     disturbance: Disturbance::Cdc2024,
//!     entry: Entry::Torque,
//! };
//! let task = Task {
//!     reference: Reference::cdc2024(Omega::PiOver4),
//!     q0: vec![0.0; 2],
//!     qd0: vec![0.0; 2],
//!     dt: 1e-4,
//!     duration: 0.1,
//!     control_every: 1,
//!     bound: StateBound::default(),
//! };
//! let sbfc = Sbfc::new(2, SbfcGains::CDC2024, i_min_inv, [0.1, 0.1], Adaptation::Euler)?;
//! let bounds = SbfcGains::CDC2024.to_array().map(|g| (0.5 * g, 2.0 * g)).to_vec();
//! let mut settings = OnlineSettings::new(OnlineStrategy::lookahead(), SbfcGains::CDC2024, bounds);
//! settings.algorithm = Algorithm::Jaya;
//! settings.population = 4;
//! let result = run_online(&plant, &task, &sbfc, &settings, Some(1), &mut ())?;
//! assert_eq!(result.outcome, Outcome::Completed { k: 1000 });
//! assert_eq!(result.history.len(), 10); // one update every 10 ms
//! assert!(result.best_cost.is_finite());
//! # Ok::<(), sbfc::tune::OnlineError>(())
//! ```

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::Algorithm;
use super::error::TuneError;
use super::executor::{Evaluator, initial_positions};
use super::optimizer::{Optimizer, Population, check_bounds, check_positive};
use super::problem::Problem;
use crate::control::{Controller, Sbfc, SbfcGains, SbfcState};
use crate::dynamics::Manipulator;
use crate::error::{Error, check};
use crate::sim::metrics::{CostAccumulator, CostKind};
use crate::sim::{self, LoopState, Outcome, Plant, Simulator, Task};

/// Number of SBFC gains searched: `[δ1, δ2, ζ1, ζ2, σ1, σ2, k1, k2]` ([`SbfcGains::NAMES`]).
const D: usize = 8;

/// How the gains are tuned while the loop runs (module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "strategy", rename_all = "snake_case", deny_unknown_fields)]
pub enum OnlineStrategy {
    /// Candidates take turns driving the one real loop for `window` s each (default 10 ms),
    /// scored on that window; a generation completes when every candidate has had its turn.
    Live {
        /// Length of one candidate's turn (s); rounded to whole steps, at least one step.
        window: f64,
    },
    /// Every `period` s (default 10 ms): copy the controller state and the measured plant
    /// state, roll every candidate forward `horizon` s (default 50 ms) on the nominal model,
    /// apply the best.
    Lookahead {
        /// Time between updates (s); rounded to whole steps, at least one step (`dt` is the
        /// paper's setting, at a cost: module docs).
        period: f64,
        /// Length of every rollout (s); rounded to whole steps, at least one step.
        horizon: f64,
        /// Roll out the **true** plant (disturbance and faults) instead of the nominal model.
        /// For study only: a real controller cannot know them.
        #[serde(default)]
        oracle: bool,
    },
}

impl OnlineStrategy {
    /// Default live window (s).
    pub const DEFAULT_WINDOW: f64 = 0.01;
    /// Default look-ahead update period (s).
    pub const DEFAULT_PERIOD: f64 = 0.01;
    /// Default look-ahead horizon (s).
    pub const DEFAULT_HORIZON: f64 = 0.05;

    /// `Live` with the default window.
    pub fn live() -> Self {
        Self::Live {
            window: Self::DEFAULT_WINDOW,
        }
    }

    /// `Lookahead` on the nominal model with the default period and horizon.
    pub fn lookahead() -> Self {
        Self::Lookahead {
            period: Self::DEFAULT_PERIOD,
            horizon: Self::DEFAULT_HORIZON,
            oracle: false,
        }
    }

    /// `"live"`, `"lookahead"` or `"lookahead-oracle"` (the label to print with results).
    pub fn label(&self) -> &'static str {
        match self {
            Self::Live { .. } => "live",
            Self::Lookahead { oracle: false, .. } => "lookahead",
            Self::Lookahead { oracle: true, .. } => "lookahead-oracle",
        }
    }
}

/// Settings of [`run_online`].
#[derive(Clone, Debug, PartialEq)]
pub struct OnlineSettings {
    pub strategy: OnlineStrategy,
    /// The optimizer (default SAMP-JAYA, the paper's).
    pub algorithm: Algorithm,
    /// Population size (default 20; ≥ 2 for JAYA and TLBO, ≥ 4 for SAMP-JAYA).
    pub population: usize,
    /// Seed of the [`ChaCha8Rng`] (default 0).
    pub seed: u64,
    /// `(lower, upper)` for the 8 gains in [`SbfcGains::NAMES`] order; `0 < lower ≤ upper`
    /// (Remark 3; `lower == upper` pins a gain).
    pub bounds: Vec<(f64, f64)>,
    /// The cost `J` of a window or rollout (default RMS of `ē`).
    pub cost: CostKind,
    /// The scenario's gains: member 0 of the initial population (clamped into the bounds).
    pub start: SbfcGains,
    /// Whether `start` is member 0 (default `true`); otherwise the whole initial population is
    /// uniform in the bounds.
    pub include_start: bool,
    /// Stop tuning after this many optimizer generations (live: not counting generation 0;
    /// look-ahead: one per update); then the best gains drive the rest. `None`: no limit.
    pub max_generations: Option<u64>,
    /// Stop tuning at this time (s): live, no generation starts that would end after it
    /// (generation 0 must fit); look-ahead, no update at or after it. Then the best gains drive
    /// the rest. `None`: tune to the end of the task.
    pub tune_until: Option<f64>,
}

impl OnlineSettings {
    /// Defaults: SAMP-JAYA, population 20, seed 0, RMS cost, start gains included, tuning to
    /// the end of the task.
    pub fn new(strategy: OnlineStrategy, start: SbfcGains, bounds: Vec<(f64, f64)>) -> Self {
        Self {
            strategy,
            algorithm: Algorithm::SampJaya,
            population: 20,
            seed: 0,
            bounds,
            cost: CostKind::Rms,
            start,
            include_start: true,
            max_generations: None,
            tune_until: None,
        }
    }

    /// Simulated rollout steps one run costs at most, on top of the `task.steps()` real steps:
    /// 0 for `live`; for `lookahead`, updates × (population + evaluations per generation) ×
    /// horizon steps. Lets a caller warn before an expensive run (e.g. `period = dt`).
    pub fn rollout_steps(&self, task: &Task) -> u64 {
        match self.strategy {
            OnlineStrategy::Live { .. } => 0,
            OnlineStrategy::Lookahead {
                period, horizon, ..
            } => {
                let steps = task.steps();
                let end = self.tune_until.map_or(steps, |t| task.index(t).min(steps));
                let period = steps_of(period, task.dt).max(1);
                let mut updates = end.div_ceil(period);
                if let Some(g) = self.max_generations {
                    updates = updates.min(g);
                }
                let per_update = self.population as u64
                    + self.algorithm.evaluations_per_generation(self.population);
                updates * per_update * steps_of(horizon, task.dt)
            }
        }
    }
}

/// One row of the history: after each generation (live) or update (look-ahead).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OnlineRecord {
    /// Live: the end of the generation's last window (when its costs are known). Look-ahead:
    /// the update time, from which the rollouts start and the new best drives the loop (s).
    pub t: f64,
    /// Generations completed: live starts at 0 (the initial population), look-ahead at 1 (each
    /// update refreshes the population and runs one generation).
    pub generation: u64,
    /// Lowest cost in the population (live: on its own window; look-ahead: over the horizon
    /// from this update's state).
    pub best_cost: f64,
    /// Mean of the finite costs in the population (`+∞` if none is finite).
    pub mean_cost: f64,
    /// Members of the population whose cost is `+∞`.
    pub infinite: usize,
    /// The population best, in [`SbfcGains::NAMES`] order.
    pub best_gains: [f64; 8],
    /// Live: the best cost strictly decreased in this generation. Look-ahead: the best (hence
    /// applied) gains changed at this update. Always `true` for the first row.
    pub improved: bool,
}

/// What [`run_online`] returns.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct OnlineResult {
    /// How the real loop ended (`Completed`, or `Diverged` / `Interrupted` with the samples
    /// observed).
    pub outcome: Outcome,
    /// One row per generation (live) or update (look-ahead).
    pub history: Vec<OnlineRecord>,
    /// The final best gains: those that drive the loop once tuning stops.
    pub best_gains: SbfcGains,
    /// Their cost (live: on their own window; look-ahead: their rollout at the last update).
    /// `+∞` if every candidate diverged, or (look-ahead) if no update ran.
    pub best_cost: f64,
    /// When the final best gains were last improved (s): live, the end of the window on which
    /// the best cost was measured; look-ahead, the last update at which the best gains changed.
    pub best_found_at: f64,
    /// `(t, gains)` each time the active gains change, `t` the first sample they drive; the first
    /// entry is `(0, gains of the first sample)`, so the list is the whole gain schedule.
    pub switches: Vec<(f64, SbfcGains)>,
    /// Live: windows driven by a candidate; look-ahead: rollouts simulated.
    pub rollouts: u64,
    /// Of those, how many diverged (live: at most one, it ends the run).
    pub diverged: u64,
}

impl OnlineResult {
    /// The time, after `start`, at which the best gains were last improved within the window
    /// `[start, end)` (s), from the history rows marked `improved`; `None` if none is. SPEC §7
    /// asks for it per phase, next to the settling time.
    pub fn last_improvement_in(&self, start: f64, end: f64) -> Option<f64> {
        self.history
            .iter()
            .rev()
            .find(|r| r.improved && r.t >= start && r.t < end)
            .map(|r| r.t - start)
    }
}

/// Why an online run could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OnlineError {
    /// Plant, task, controller or a time setting is invalid.
    #[error(transparent)]
    Setup(#[from] Error),
    /// Bounds, population or thread settings are invalid.
    #[error(transparent)]
    Tune(#[from] TuneError),
    /// The bounds do not have one entry per SBFC gain.
    #[error("online tuning searches the 8 SBFC gains: got {len} bounds")]
    BoundsDimension {
        /// Number of bounds given.
        len: usize,
    },
    /// Live: the tuning time cannot hold even generation 0 (every member one window).
    #[error(
        "live tuning needs {needed} steps for generation 0 ({population} windows of {window} \
         steps), only {available} are available before tuning stops"
    )]
    TooShort {
        /// Steps generation 0 needs (`population × window`).
        needed: u64,
        /// Steps before tuning stops.
        available: u64,
        /// Population size.
        population: usize,
        /// Window length (steps).
        window: u64,
    },
}

/// `round(t / dt)`.
fn steps_of(t: f64, dt: f64) -> u64 {
    (t / dt).round().max(0.0) as u64
}

/// `Ok` if `t` is finite and at least one step long.
fn check_steps(field: &'static str, t: f64, dt: f64) -> Result<(), Error> {
    check(field, t, "a finite time of at least one step dt (s)", |v| {
        v.is_finite() && (v / dt).round() >= 1.0
    })
}

fn gains_of(x: &[f64]) -> SbfcGains {
    let mut g = [0.0; D];
    g.copy_from_slice(x);
    SbfcGains::from_array(g)
}

/// Mean of the finite costs (`+∞` if none).
fn mean_finite(cost: &[f64]) -> f64 {
    let (sum, n) = cost
        .iter()
        .filter(|c| c.is_finite())
        .fold((0.0, 0usize), |(s, n), &c| (s + c, n + 1));
    if n > 0 { sum / n as f64 } else { f64::INFINITY }
}

fn record(t: f64, generation: u64, population: &Population, improved: bool) -> OnlineRecord {
    let best = population.best_index();
    let mut best_gains = [0.0; D];
    best_gains.copy_from_slice(population.member(best));
    OnlineRecord {
        t,
        generation,
        best_cost: population.cost(best),
        mean_cost: mean_finite(population.costs()),
        infinite: population
            .costs()
            .iter()
            .filter(|c| **c == f64::INFINITY)
            .count(),
        best_gains,
        improved,
    }
}

/// The gain schedule of the real loop: the active controller and its switches.
struct Active {
    gains: SbfcGains,
    controller: Sbfc,
    switches: Vec<(f64, SbfcGains)>,
}

impl Active {
    fn new(base: &Sbfc, gains: SbfcGains) -> Result<Self, Error> {
        Ok(Self {
            gains,
            controller: base.with_gains(gains)?,
            switches: vec![(0.0, gains)],
        })
    }

    /// Make `gains` drive the loop from time `t` on (a no-op if they already do).
    fn set(&mut self, base: &Sbfc, gains: SbfcGains, t: f64) -> Result<(), Error> {
        if gains != self.gains {
            self.controller = base.with_gains(gains)?;
            self.gains = gains;
            self.switches.push((t, gains));
        }
        Ok(())
    }
}

/// Tune the SBFC gains while the loop runs (module docs): the whole task on `plant`, every
/// sample seen by `observer`. `base` gives everything but the gains (`I_min⁻¹`, φ̂(0), the
/// adaptation law). `threads`: look-ahead rollouts in rayon's global pool (`None`), the calling
/// thread (`Some(1)`) or a dedicated pool; the result does not depend on it. Live tuning is
/// sequential and ignores it.
///
/// Errors are setup errors only; a divergence or an interruption of the real loop is reported
/// in [`OnlineResult::outcome`].
pub fn run_online<M: Manipulator + Clone, O: sim::Observer>(
    plant: &Plant<M>,
    task: &Task,
    base: &Sbfc,
    settings: &OnlineSettings,
    threads: Option<usize>,
    observer: &mut O,
) -> Result<OnlineResult, OnlineError> {
    validate(task, base, settings, threads)?;
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let start = settings.start.to_array();
    let start = settings.include_start.then_some(&start[..]);
    let x0 = initial_positions(&mut rng, settings.population, &settings.bounds, start);
    match settings.strategy {
        OnlineStrategy::Live { window } => {
            let window = steps_of(window, task.dt);
            live(plant, task, base, settings, window, x0, rng, observer)
        }
        OnlineStrategy::Lookahead {
            period,
            horizon,
            oracle,
        } => {
            let rollout_plant = if oracle {
                plant.clone()
            } else {
                plant.nominal()
            };
            let steps = (steps_of(period, task.dt), steps_of(horizon, task.dt));
            let evaluator = Evaluator::new(threads)?;
            lookahead(
                plant,
                &rollout_plant,
                task,
                base,
                settings,
                steps,
                &evaluator,
                x0,
                rng,
                observer,
            )
        }
    }
}

fn validate(
    task: &Task,
    base: &Sbfc,
    s: &OnlineSettings,
    threads: Option<usize>,
) -> Result<(), OnlineError> {
    if s.bounds.len() != D {
        return Err(OnlineError::BoundsDimension {
            len: s.bounds.len(),
        });
    }
    check_bounds(&s.bounds)?;
    s.algorithm.check_bounds(&s.bounds)?;
    // Gains are positive whatever the algorithm (Remark 3; TLBO alone would accept any sign).
    check_positive("online SBFC tuning", &s.bounds)?;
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
    s.start.validate()?;
    if let Some(t) = s.tune_until {
        check("tune_until", t, "a finite time ≥ 0 (s)", |v| {
            v.is_finite() && v >= 0.0
        })?;
    }
    // The Euler condition k σ Ts < 1 grows with k and σ: the upper corner is the worst case.
    let upper = SbfcGains::from_array(std::array::from_fn(|j| s.bounds[j].1));
    base.with_gains(upper)?
        .check_period(task.control_period())?;
    check("dt", task.dt, "a finite step > 0 (s)", |v| {
        v.is_finite() && v > 0.0
    })?;
    match s.strategy {
        OnlineStrategy::Live { window } => {
            check_steps("window", window, task.dt)?;
        }
        OnlineStrategy::Lookahead {
            period, horizon, ..
        } => {
            check_steps("period", period, task.dt)?;
            check_steps("horizon", horizon, task.dt)?;
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Live
// ---------------------------------------------------------------------------------------------

/// The real loop while candidates take turns.
struct LiveLoop<'a, 'o, M: Manipulator, O> {
    sim: Simulator<'a, M>,
    task: &'a Task,
    base: &'a Sbfc,
    state: LoopState<SbfcState>,
    active: Active,
    observer: &'o mut O,
    window: u64,
    kind: CostKind,
    /// How the run ended early (divergence, interruption); then no more windows are driven.
    stopped: Option<Outcome>,
    rollouts: u64,
    diverged: u64,
    /// Lowest cost ever measured and the end of its window.
    best_seen: f64,
    best_found_at: f64,
}

impl<M: Manipulator, O: sim::Observer> LiveLoop<'_, '_, M, O> {
    /// Each row of `batch` drives the real loop for one window, in row order; its cost is `J`
    /// over that window. After a stop, the remaining rows get `+∞` without driving.
    fn drive(&mut self, batch: &[f64], cost: &mut [f64]) {
        for (x, c) in batch.chunks_exact(D).zip(cost.iter_mut()) {
            *c = f64::INFINITY;
            if self.stopped.is_some() {
                continue;
            }
            let k = self.state.k;
            let t = self.task.time(k);
            // Candidates lie in positive finite bounds, so `with_gains` cannot fail.
            if self.active.set(self.base, gains_of(x), t).is_err() {
                continue;
            }
            let k_end = k + self.window;
            let mut acc = CostAccumulator::new(self.kind, (k, k_end), self.task.dt);
            let outcome = self.sim.run_until(
                &self.active.controller,
                &mut self.state,
                k_end,
                &mut (&mut acc, &mut *self.observer),
            );
            self.rollouts += 1;
            match outcome {
                Outcome::Completed { .. } => {
                    let j = acc.cost();
                    *c = if j.is_nan() { f64::INFINITY } else { j };
                    if *c == f64::INFINITY {
                        self.diverged += 1;
                    }
                    if *c < self.best_seen {
                        self.best_seen = *c;
                        self.best_found_at = self.task.time(k_end);
                    }
                }
                Outcome::Diverged(_) => {
                    self.diverged += 1;
                    self.stopped = Some(outcome);
                }
                Outcome::Interrupted { .. } => self.stopped = Some(outcome),
            }
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn live<M: Manipulator, O: sim::Observer>(
    plant: &Plant<M>,
    task: &Task,
    base: &Sbfc,
    s: &OnlineSettings,
    window: u64,
    x0: Vec<f64>,
    mut rng: ChaCha8Rng,
    observer: &mut O,
) -> Result<OnlineResult, OnlineError> {
    let n = s.population;
    let steps = task.steps();
    let tune_end = s.tune_until.map_or(steps, |t| task.index(t).min(steps));
    let needed = n as u64 * window;
    if needed > tune_end {
        return Err(OnlineError::TooShort {
            needed,
            available: tune_end,
            population: n,
            window,
        });
    }
    let mut sim = Simulator::new(plant, task)?;
    let active = Active::new(base, gains_of(&x0[..D]))?;
    let state = sim.initial_state(&active.controller)?;
    let mut lp = LiveLoop {
        sim,
        task,
        base,
        state,
        active,
        observer,
        window,
        kind: s.cost,
        stopped: None,
        rollouts: 0,
        diverged: 0,
        best_seen: f64::INFINITY,
        best_found_at: 0.0,
    };

    // Generation 0: every initial member drives one window.
    let mut cost = vec![0.0; n];
    lp.drive(&x0, &mut cost);
    let mut population = Population::new(D, x0, cost);
    let mut history = Vec::new();
    if lp.stopped.is_none() {
        history.push(record(task.time(lp.state.k), 0, &population, true));
    }

    let per_generation = s.algorithm.evaluations_per_generation(n) * window;
    let mut opt_state = s.algorithm.init_state(n);
    let mut generation = 0;
    while lp.stopped.is_none()
        && s.max_generations.is_none_or(|g| generation < g)
        && lp.state.k + per_generation <= tune_end
    {
        let previous_best = population.best_cost();
        let mut uniform = || rng.random::<f64>();
        s.algorithm.step(
            &mut opt_state,
            &mut population,
            &s.bounds,
            &mut uniform,
            &mut |batch: &[f64], cost: &mut [f64]| lp.drive(batch, cost),
        );
        if lp.stopped.is_some() {
            break; // an incomplete generation gets no history row
        }
        generation += 1;
        let improved = population.best_cost() < previous_best;
        history.push(record(
            task.time(lp.state.k),
            generation,
            &population,
            improved,
        ));
    }

    // Tuning is over: the best drives the rest.
    let best = population.best_index();
    let best_gains = gains_of(population.member(best));
    let outcome = match lp.stopped {
        Some(outcome) => outcome,
        None => {
            let t = task.time(lp.state.k);
            lp.active.set(base, best_gains, t)?;
            lp.sim.run_until(
                &lp.active.controller,
                &mut lp.state,
                steps,
                &mut *lp.observer,
            )
        }
    };
    Ok(OnlineResult {
        outcome,
        history,
        best_gains,
        best_cost: population.cost(best),
        best_found_at: lp.best_found_at,
        switches: lp.active.switches,
        rollouts: lp.rollouts,
        diverged: lp.diverged,
    })
}

// ---------------------------------------------------------------------------------------------
// Look-ahead
// ---------------------------------------------------------------------------------------------

/// Rolling candidates out from one snapshot of the real loop: a [`Problem`] so that the
/// offline executor's parallel evaluator runs it (fixed slots, NaN → `+∞`).
struct Rollouts<'a, M> {
    plant: &'a Plant<M>,
    task: &'a Task,
    base: &'a Sbfc,
    snapshot: &'a LoopState<SbfcState>,
    horizon: u64,
    kind: CostKind,
    bounds: &'a [(f64, f64)],
}

impl<M: Manipulator> Problem for Rollouts<'_, M> {
    fn bounds(&self) -> &[(f64, f64)] {
        self.bounds
    }

    /// `J` over `[k, k + horizon)` from the snapshot at `k` with gains `x`; `+∞` if it diverges.
    fn cost(&self, x: &[f64]) -> f64 {
        let Ok(controller) = self.base.with_gains(gains_of(x)) else {
            return f64::INFINITY;
        };
        // Validated in `run_online`; a fresh simulator is a few small buffers, negligible
        // against `horizon` RK4 steps.
        let Ok(mut sim) = Simulator::new(self.plant, self.task) else {
            return f64::INFINITY;
        };
        if sim.initial_state(&controller).is_err() {
            return f64::INFINITY;
        }
        let mut state = self.snapshot.clone();
        let k = state.k;
        let mut acc = CostAccumulator::new(self.kind, (k, k + self.horizon), self.task.dt);
        match sim.run_until(&controller, &mut state, k + self.horizon, &mut acc) {
            Outcome::Completed { .. } => acc.cost(),
            _ => f64::INFINITY,
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn lookahead<M: Manipulator, O: sim::Observer>(
    plant: &Plant<M>,
    rollout_plant: &Plant<M>,
    task: &Task,
    base: &Sbfc,
    s: &OnlineSettings,
    (period, horizon): (u64, u64),
    evaluator: &Evaluator,
    x0: Vec<f64>,
    mut rng: ChaCha8Rng,
    observer: &mut O,
) -> Result<OnlineResult, OnlineError> {
    let n = s.population;
    let steps = task.steps();
    let tune_end = s.tune_until.map_or(steps, |t| task.index(t).min(steps));
    Simulator::new(rollout_plant, task)?;
    let mut sim = Simulator::new(plant, task)?;
    let mut active = Active::new(base, gains_of(&x0[..D]))?;
    let mut state = sim.initial_state(&active.controller)?;

    let mut population = Population::new(D, x0, vec![f64::INFINITY; n]);
    let mut opt_state = s.algorithm.init_state(n);
    let mut history: Vec<OnlineRecord> = Vec::new();
    let (mut rollouts, mut diverged) = (0u64, 0u64);
    let mut best_found_at = 0.0;
    let mut updates = 0u64;
    let mut cost = vec![0.0; n];
    let count = |c: &[f64], rollouts: &mut u64, diverged: &mut u64| {
        *rollouts += c.len() as u64;
        *diverged += c.iter().filter(|v| **v == f64::INFINITY).count() as u64;
    };

    let outcome = loop {
        let k = state.k;
        if k >= steps {
            break Outcome::Completed { k };
        }
        if k < tune_end && s.max_generations.is_none_or(|g| updates < g) {
            let t = task.time(k);
            let snapshot = state.clone();
            let problem = Rollouts {
                plant: rollout_plant,
                task,
                base,
                snapshot: &snapshot,
                horizon,
                kind: s.cost,
                bounds: &s.bounds,
            };
            // Refresh the population's costs at this state, then one generation.
            evaluator.evaluate(&problem, D, population.positions(), &mut cost);
            count(&cost, &mut rollouts, &mut diverged);
            population = Population::new(D, population.positions().to_vec(), cost.clone());
            let mut uniform = || rng.random::<f64>();
            s.algorithm.step(
                &mut opt_state,
                &mut population,
                &s.bounds,
                &mut uniform,
                &mut |batch: &[f64], c: &mut [f64]| {
                    evaluator.evaluate(&problem, D, batch, c);
                    count(c, &mut rollouts, &mut diverged);
                },
            );
            updates += 1;
            let best = gains_of(population.member(population.best_index()));
            let improved = history.is_empty() || best != active.gains;
            if improved {
                best_found_at = t;
            }
            history.push(record(t, updates, &population, improved));
            active.set(base, best, t)?;
        }
        let k_end = (k + period).min(steps);
        match sim.run_until(&active.controller, &mut state, k_end, observer) {
            Outcome::Completed { .. } => {}
            other => break other,
        }
    };

    let best_cost = history.last().map_or(f64::INFINITY, |r| r.best_cost);
    Ok(OnlineResult {
        outcome,
        history,
        best_gains: active.gains,
        best_cost,
        best_found_at,
        switches: active.switches,
        rollouts,
        diverged,
    })
}
