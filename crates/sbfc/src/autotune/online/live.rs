//! The live strategy: candidates drive the one real loop in turns, each between two windows of
//! the incumbent (module docs of [`super`]).
//!
//! A *trial* of candidate `c`: `c` drives one window, then the incumbent drives one. The
//! trial's score is `J_c / sqrt(J_before · J_after)`: the cost of `c`'s window over the
//! geometric mean of the costs of the incumbent windows just before and just after it (each
//! scored over the window's later part, `[⌊score_from · window⌋, window)`, so that the state a
//! window inherits matters less). Every score is therefore *relative to the incumbent on the
//! same stretch of the task* — a drift of the task's difficulty cancels to first order — and
//! the incumbent's own score is 1.
//!
//! **The guard.** The real loop must not pay for exploring: a challenger is stopped at the
//! first sample where `‖e1‖∞` passes `guard` × its largest value in the incumbent's window
//! just before (default 1.2), its score is `+∞`, and the incumbent takes over.
//!
//! The [`Watch`] measures the incumbent's windows only (the level tuning defends and the
//! re-arming compares against is the incumbent's, not the explorers').
//!
//! Generation 0 trials the initial population (the start member is the incumbent, score 1);
//! each generation then trials the optimizer's candidates in order, with greedy acceptance on
//! the scores. After a generation, if the population best scores below `1 − margin`, it is
//! trialled once more, and crowned only if the geometric mean of its two scores is below
//! `1 − margin` and the second is below 1. Then every stored score is divided by that mean,
//! so the scores stay relative to the incumbent. A generation starts only if it can finish
//! before tuning stops. Going idle is checked before every trial and ends the generation
//! there; a trial that scores below 1 (it beat the incumbent once) restarts the stall clock
//! like a switch, so tuning rests soon when every challenger loses and keeps going while
//! some win. Idle, the incumbent drives window after window.

use std::ops::ControlFlow;
use std::time::Instant;

use rand::RngExt;

use super::watch::{Arming, Watch};
use super::{Active, Initial, Log, OnlineError, OnlineEvent, OnlineResult, Row, Run, search};
use crate::control::Tunable;
use crate::dynamics::Manipulator;
use crate::sim::metrics::CostAccumulator;
use crate::sim::{self, LoopState, Outcome, Sample, Simulator};
use crate::tune::{Optimizer, Population};

/// One window on the real loop: `J` over its scored part, the largest `‖e1‖∞`, and the
/// guard's limit on it.
struct Span {
    acc: CostAccumulator,
    e1_max: f64,
    limit: f64,
    tripped: bool,
}

impl sim::Observer for Span {
    #[inline]
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        let _ = self.acc.observe(s);
        let e1 = s.e1_inf();
        self.e1_max = self.e1_max.max(e1);
        if e1 > self.limit {
            self.tripped = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        false
    }
}

/// Passes the samples from `from` on to the watch: the scored part of an incumbent window.
struct Scored<'w> {
    from: u64,
    watch: &'w mut Watch,
}

impl sim::Observer for Scored<'_> {
    #[inline]
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        if s.k >= self.from {
            let _ = self.watch.observe(s);
        }
        ControlFlow::Continue(())
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        false
    }
}

/// Remembers whether the wrapped observer asked to stop (Ctrl-C), as opposed to the guard.
struct Flagged<'o, O> {
    inner: &'o mut O,
    broke: bool,
}

impl<O: sim::Observer> sim::Observer for Flagged<'_, O> {
    #[inline]
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        let flow = self.inner.observe(s);
        self.broke |= flow.is_break();
        flow
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        self.inner.wants_signals()
    }
}

/// A window's outcome: `J` of its scored part (`+∞` if stopped by the guard) and its largest
/// `‖e1‖∞`.
#[derive(Clone, Copy)]
struct Window {
    cost: f64,
    e1_max: f64,
}

/// The real loop while candidates take turns.
struct Live<'r, 'a, 'o, M: Manipulator, C: Tunable, O> {
    run: &'r Run<'a, M, C>,
    sim: Simulator<'a, M>,
    state: LoopState<C::State>,
    incumbent: Active<C>,
    watch: Watch,
    arming: Arming,
    observer: Flagged<'o, O>,
    window: u64,
    /// How the run ended early (divergence, interruption); then nothing more is driven.
    stopped: Option<Outcome>,
    /// The incumbent's last window, right before the next trial.
    last: Option<Window>,
    log: Log,
}

impl<M: Manipulator, C: Tunable, O: sim::Observer> Live<'_, '_, '_, M, C, O> {
    /// Drives one window with `candidate` (or the incumbent), stopped if `‖e1‖∞` passes
    /// `limit`. The watch sees the scored part of the incumbent's windows only: the level
    /// tuning defends is the incumbent's own. `None` if the task is over or the run stopped.
    fn drive(&mut self, candidate: Option<&C>, limit: f64) -> Option<Window> {
        let task = self.run.task;
        let k0 = self.state.k;
        if self.stopped.is_some() || k0 >= task.steps() {
            return None;
        }
        let k1 = (k0 + self.window).min(task.steps());
        let from = self.run.score_start(k0, k1 - k0);
        let mut span = Span {
            acc: CostAccumulator::new(self.run.settings.cost, (from, k1), task.dt),
            e1_max: 0.0,
            limit,
            tripped: false,
        };
        let began = Instant::now();
        let outcome = match candidate {
            Some(c) => {
                self.sim
                    .run_until(c, &mut self.state, k1, &mut (&mut span, &mut self.observer))
            }
            None => {
                let mut watch = Scored {
                    from,
                    watch: &mut self.watch,
                };
                self.sim.run_until(
                    &self.incumbent.controller,
                    &mut self.state,
                    k1,
                    &mut (&mut span, (&mut watch, &mut self.observer)),
                )
            }
        };
        self.log.driving_s += began.elapsed().as_secs_f64();
        match outcome {
            Outcome::Completed { .. } => Some(Window {
                cost: span.acc.cost(),
                e1_max: span.e1_max,
            }),
            Outcome::Interrupted { .. } if span.tripped && !self.observer.broke => Some(Window {
                cost: f64::INFINITY,
                e1_max: span.e1_max,
            }),
            other => {
                self.stopped = Some(other);
                None
            }
        }
    }

    /// One window of the incumbent; remembered as the `before` of the next trial.
    fn incumbent_window(&mut self) -> Option<Window> {
        let w = self.drive(None, f64::INFINITY);
        self.last = w;
        w
    }

    /// A trial of `x` (module docs): its score relative to the incumbent, `+∞` if rejected,
    /// stopped by the guard, or the run ended.
    fn trial(&mut self, x: &[f64]) -> f64 {
        let before = match self.last {
            Some(w) => w,
            None => match self.incumbent_window() {
                Some(w) => w,
                None => return f64::INFINITY,
            },
        };
        let ts = self.run.task.control_period();
        let Ok(candidate) = self
            .run
            .base
            .with_gain_vector(x)
            .and_then(|c| c.check_period(ts).map(|()| c))
        else {
            self.log.rejected += 1;
            return f64::INFINITY;
        };
        self.log.rollouts += 1;
        let limit = self.run.settings.guard * before.e1_max.max(1e-9);
        let Some(challenger) = self.drive(Some(&candidate), limit) else {
            return f64::INFINITY;
        };
        if challenger.cost == f64::INFINITY {
            self.log.rejected += 1;
        }
        let after = self.incumbent_window();
        // The geometric mean of the two: a drift of the task's difficulty cancels to first
        // order, and a challenger that leaves a bad state behind (a costly `after`) gains
        // only its square root.
        let reference = match after {
            Some(a) if a.cost.is_finite() => (before.cost * a.cost).sqrt(),
            _ => before.cost,
        };
        if challenger.cost.is_finite() && reference.is_finite() && reference > 0.0 {
            challenger.cost / reference
        } else {
            f64::INFINITY
        }
    }
}

impl<M: Manipulator, C: Tunable, O: sim::Observer> Live<'_, '_, '_, M, C, O> {
    /// A trial of `x` while tuning is armed (`+∞` once it rests: going idle is checked first).
    /// A trial that beat the incumbent (score below 1) keeps tuning armed: the stall clock
    /// restarts as after a switch.
    fn armed_trial(&mut self, x: &[f64]) -> f64 {
        self.arming
            .maybe_idle(self.state.k, &self.watch, &mut self.log.events);
        if !self.arming.armed() {
            return f64::INFINITY;
        }
        let score = self.trial(x);
        if score < 1.0 {
            self.arming.switched(self.state.k);
        }
        score
    }

    /// After a generation: confirm and crown its best, write its history row, maybe rest.
    fn close(&mut self, generation: u64, population: &mut Population) -> Result<(), OnlineError> {
        let switched = self.arming.armed() && self.crown(population)?;
        let row = Row {
            incumbent_cost: 1.0,
            switched,
            trusted: true,
            gains: &self.incumbent.gains,
        };
        let t = self.run.task.time(self.state.k);
        self.log.record(t, generation, population, row);
        self.arming
            .maybe_idle(self.state.k, &self.watch, &mut self.log.events);
        Ok(())
    }

    /// Confirms and crowns the population best if it beat the incumbent (module docs).
    /// Returns whether the incumbent changed.
    fn crown(&mut self, population: &mut Population) -> Result<bool, OnlineError> {
        let s = self.run.settings;
        let best = population.best_index();
        let first = population.cost(best);
        let x = population.member(best).to_vec();
        if first >= 1.0 - s.margin || x == self.incumbent.gains {
            return Ok(false);
        }
        let second = self.trial(&x);
        let mut cost = population.costs().to_vec();
        let confirmed = (first * second).sqrt() < 1.0 - s.margin && second < 1.0;
        if self.stopped.is_some() || !confirmed {
            cost[best] = first.max(second);
            population.set_costs(&cost);
            return Ok(false);
        }
        let k = self.state.k;
        let t = self.run.task.time(k);
        self.incumbent.set(self.run.base, &x, t)?;
        // The next trial compares against windows of the new incumbent.
        self.last = None;
        self.arming.switched(k);
        self.log.events.push(OnlineEvent::Switch {
            t,
            incumbent_cost: 1.0,
            challenger_cost: first.max(second),
            gains: x,
        });
        let scale = (first * second).sqrt();
        for c in &mut cost {
            *c /= scale;
        }
        cost[best] = 1.0;
        population.set_costs(&cost);
        Ok(true)
    }
}

impl<M: Manipulator + Clone, C: Tunable + Clone> Run<'_, M, C> {
    /// The live strategy over the whole task (module docs).
    pub(super) fn live<O: sim::Observer>(
        &self,
        window: u64,
        initial: Initial,
        observer: &mut O,
    ) -> Result<OnlineResult, OnlineError> {
        let run = self;
        let (s, task, d) = (run.settings, run.task, run.d);
        let n = s.population;
        let steps = task.steps();
        let tune_end = run.tune_end();
        let mut sim = Simulator::new(run.plant, task)?;
        let incumbent = Active::new(run.base, initial.start)?;
        let state = sim.initial_state(&incumbent.controller)?;
        let mut lp = Live {
            run,
            sim,
            state,
            incumbent,
            watch: run.watch(),
            arming: run.arming(),
            observer: Flagged {
                inner: observer,
                broke: false,
            },
            window,
            stopped: None,
            last: None,
            log: Log::new(),
        };

        // Generation 0: the start member is the incumbent; every other member is trialled.
        let (x0, mut rng) = (initial.population, initial.rng);
        let mut cost = vec![1.0; n];
        for i in 1..n {
            cost[i] = lp.armed_trial(&x0[i * d..(i + 1) * d]);
        }
        let mut population = Population::new(d, x0, cost);
        let mut generation = 0;
        let mut opt_state = s.algorithm.init_state(n);
        if lp.stopped.is_none() {
            lp.close(generation, &mut population)?;
        }
        // Windows one generation needs: two per candidate, a confirming trial, one to start.
        let per_generation = (2 * s.algorithm.evaluations_per_generation(n) + 3) * window;
        while lp.stopped.is_none() && lp.state.k < steps {
            let k = lp.state.k;
            if lp.arming.armed()
                && (k + per_generation > tune_end || s.max_updates.is_some_and(|m| generation >= m))
            {
                lp.arming.finish(k, &mut lp.log.events);
            }
            if lp.arming.armed() {
                let mut uniform = || rng.random::<f64>();
                s.algorithm.step(
                    &mut opt_state,
                    &mut population,
                    &s.bounds,
                    &mut uniform,
                    &mut |batch: &[f64], c: &mut [f64]| {
                        // Going idle ends the generation: its remaining candidates are not
                        // tried (and so never replace their parents).
                        for (x, c) in batch.chunks_exact(d).zip(c.iter_mut()) {
                            *c = lp.armed_trial(x);
                        }
                    },
                );
                if lp.stopped.is_some() {
                    break; // an incomplete generation gets no history row
                }
                generation += 1;
                lp.close(generation, &mut population)?;
            } else {
                lp.incumbent_window();
                if lp
                    .arming
                    .maybe_rearm(lp.state.k, &lp.watch, &mut lp.log.events)
                {
                    population = search::refresh(&mut rng, s, &population, &lp.incumbent.gains);
                }
            }
        }

        let outcome = lp.stopped.unwrap_or(Outcome::Completed { k: lp.state.k });
        Ok(lp.log.finish(task, outcome, lp.incumbent, lp.watch, 0))
    }
}
