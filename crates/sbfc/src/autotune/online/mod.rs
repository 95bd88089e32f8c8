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
//! [`LoopState`](crate::sim::LoopState) continues with the controller built by [`Tunable::with_gain_vector`].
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
mod result;
mod search;
mod settings;
mod watch;

pub use estimator::UncertaintyEstimator;
pub use result::{OnlineError, OnlineEvent, OnlineRecord, OnlineResult, OnlineTiming};
pub use settings::{OnlineSettings, OnlineStrategy, RolloutModel, Start};
pub use watch::Watch;

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::control::Tunable;
use crate::dynamics::Manipulator;
use crate::error::Error;
use crate::sim::{self, Outcome, Plant, Task};
use crate::tune::Population;

use settings::{steps_of, validate};

/// An online tuning run of controller `C` on `plant` (module docs).
pub struct OnlineTuner<'a, M: Manipulator, C: Tunable> {
    plant: &'a Plant<M>,
    task: &'a Task,
    base: &'a C,
    settings: &'a OnlineSettings,
    model: Option<M>,
    threads: Option<usize>,
    /// The look-ahead rollouts on the batched simulator ([`OnlineTuner::batched`]).
    rollouts: Option<lookahead::RolloutBatch<M, C>>,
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
            rollouts: None,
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
        let initial = Initial {
            start,
            population,
            rng,
        };
        let run = Run {
            plant: self.plant,
            task: self.task,
            base: self.base,
            settings: s,
            model,
            d,
        };
        match s.strategy {
            OnlineStrategy::Live { window } => {
                run.live(steps_of(window, self.task.dt), initial, observer)
            }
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
                run.lookahead(model, steps, &evaluator, initial, observer, self.rollouts)
            }
        }
    }
}

impl<M, C> OnlineTuner<'_, M, C>
where
    M: crate::dynamics::LaneDynamics + Clone,
    C: Tunable + Clone + 'static,
    C::State: 'static,
{
    /// The look-ahead rollouts in lock-step on the batched simulator when the controller is
    /// SBFC (docs/batch.md): the same result, bit for bit, faster. Other controllers and the
    /// live strategy are unchanged.
    pub fn batched(mut self) -> Self {
        self.rollouts = lookahead::rollout_batch::<M, C>();
        self
    }
}

/// Where a strategy starts: the incumbent, the initial population (flat) and the random
/// numbers that drew them.
struct Initial {
    start: Vec<f64>,
    population: Vec<f64>,
    rng: ChaCha8Rng,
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
    /// The watch on the real loop's cost.
    fn watch(&self) -> Watch {
        let dt = self.task.dt;
        Watch::new(
            self.settings.cost,
            steps_of(self.settings.watch_window, dt),
            dt,
        )
    }

    /// When tuning rests and re-arms.
    fn arming(&self) -> watch::Arming {
        let (s, dt) = (self.settings, self.task.dt);
        watch::Arming::new(s.stall.map(|t| steps_of(t, dt)), s.rearm, dt)
    }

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

/// What both strategies record as they go, and how it becomes the result.
struct Log {
    began: Instant,
    history: Vec<OnlineRecord>,
    events: Vec<OnlineEvent>,
    rollouts: u64,
    rejected: u64,
    /// Wall time spent driving the real loop, which is not the tuner's.
    driving_s: f64,
    worst_update_s: f64,
}

impl Log {
    fn new() -> Self {
        Self {
            began: Instant::now(),
            history: Vec::new(),
            events: Vec::new(),
            rollouts: 0,
            rejected: 0,
            driving_s: 0.0,
            worst_update_s: 0.0,
        }
    }

    /// Counts evaluated candidates and, of them, the rejected or diverged (`+∞`) ones.
    fn count(&mut self, cost: &[f64]) {
        self.rollouts += cost.len() as u64;
        self.rejected += cost.iter().filter(|v| **v == f64::INFINITY).count() as u64;
    }

    /// One history row at time `t`, the population as it stands.
    fn record(&mut self, t: f64, generation: u64, population: &Population, row: Row<'_>) {
        self.history.push(OnlineRecord {
            t,
            generation,
            incumbent_cost: row.incumbent_cost,
            best_cost: population.best_cost(),
            mean_cost: mean_finite(population.costs()),
            infinite: population
                .costs()
                .iter()
                .filter(|c| **c == f64::INFINITY)
                .count(),
            switched: row.switched,
            trusted: row.trusted,
            gains: row.gains.to_vec(),
        });
    }

    fn finish<C>(
        self,
        task: &Task,
        outcome: Outcome,
        active: Active<C>,
        watch: Watch,
        rollout_steps: u64,
    ) -> OnlineResult {
        OnlineResult {
            outcome,
            history: self.history,
            events: self.events,
            final_gains: active.gains,
            switches: active.switches,
            measured: watch.into_measured(),
            rollouts: self.rollouts,
            rejected: self.rejected,
            rollout_steps,
            timing: OnlineTiming {
                tuner_s: (self.began.elapsed().as_secs_f64() - self.driving_s).max(0.0),
                worst_update_s: self.worst_update_s,
                simulated_s: task.time(outcome.samples()),
            },
        }
    }
}

/// The per-strategy part of a history row.
struct Row<'g> {
    incumbent_cost: f64,
    switched: bool,
    trusted: bool,
    gains: &'g [f64],
}

/// Mean of the finite costs (`+∞` if none).
fn mean_finite(cost: &[f64]) -> f64 {
    let (sum, n) = cost
        .iter()
        .filter(|c| c.is_finite())
        .fold((0.0, 0usize), |(s, n), &c| (s + c, n + 1));
    if n > 0 { sum / n as f64 } else { f64::INFINITY }
}
