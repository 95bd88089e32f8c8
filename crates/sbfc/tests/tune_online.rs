//! Online tuning (SPEC §8 "Modes: online"): `live` and `lookahead`.
//!
//! Short horizons and small populations keep the suite fast.

use std::ops::ControlFlow;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::control::{Adaptation, Sbfc, SbfcGains};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{Manipulator, TwoLink};
use sbfc::reference::{Omega, Reference};
use sbfc::sim::metrics::{CostAccumulator, CostKind};
use sbfc::sim::{Observer, Outcome, Plant, Sample, Simulator, StateBound, Task};
use sbfc::tune::{
    Algorithm, Jaya, OnlineError, OnlineResult, OnlineSettings, OnlineStrategy, Optimizer,
    Population, run_online,
};

// ---------------------------------------------------------------------------------------------
// Fixtures
// ---------------------------------------------------------------------------------------------

const DT: f64 = 1e-4;
/// Index of the first gain in Sbfc's signals (`phi_hat1, phi_hat2, q_norm, delta1, …`).
const GAINS: usize = 3;

/// The cdc2024 arm, 80 N·m limits, optional faults (early, so short runs see them) and the
/// paper's disturbance.
fn cdc_plant(faults: bool) -> Plant<TwoLink> {
    let actuators = if faults {
        let j1 = JointFaults::new(vec![FaultEvent {
            start: 0.05,
            end: None,
            epsilon_max: 0.85,
            gamma: 50.0,
            t_sat: 15.0,
        }])
        .unwrap();
        let j2 = JointFaults::new(vec![FaultEvent {
            start: 0.1,
            end: None,
            epsilon_max: 0.85,
            gamma: 50.0,
            t_sat: -10.0,
        }])
        .unwrap();
        Actuators::new(vec![j1, j2], vec![TorqueLimit::CDC2024; 2]).unwrap()
    } else {
        Actuators::healthy(2, TorqueLimit::CDC2024)
    };
    Plant {
        robot: TwoLink::cdc2024(),
        actuators,
        disturbance: Disturbance::Cdc2024,
        entry: Entry::Torque,
    }
}

/// A plant whose actuators are practically unlimited, so that huge gains make the sampled loop
/// unstable.
fn unlimited_plant() -> Plant<TwoLink> {
    Plant {
        robot: TwoLink::cdc2024(),
        actuators: Actuators::healthy(2, TorqueLimit::symmetric(1e12).unwrap()),
        disturbance: Disturbance::Cdc2024,
        entry: Entry::Torque,
    }
}

fn task(duration: f64) -> Task {
    Task {
        reference: Reference::cdc2024(Omega::PiOver4),
        q0: vec![0.0; 2],
        qd0: vec![0.0; 2],
        dt: DT,
        duration,
        control_every: 1,
        bound: StateBound::default(),
    }
}

fn sbfc(robot: &TwoLink) -> Sbfc {
    Sbfc::new(
        2,
        SbfcGains::CDC2024,
        robot.inverse_inertia_bound(),
        [0.1, 0.1],
        Adaptation::Euler,
    )
    .unwrap()
}

/// `[g/2, 2g]` around the paper's gains.
fn wide_bounds() -> Vec<(f64, f64)> {
    SbfcGains::CDC2024
        .to_array()
        .map(|g| (0.5 * g, 2.0 * g))
        .to_vec()
}

/// Every bound pinned at the paper's gains: the optimizer can only pick them.
fn pinned_bounds() -> Vec<(f64, f64)> {
    SbfcGains::CDC2024.to_array().map(|g| (g, g)).to_vec()
}

/// Pinned, except δ2 ∈ [75, 10⁶]: almost every random δ2 makes the unlimited loop unstable.
fn unstable_bounds() -> Vec<(f64, f64)> {
    let mut b = pinned_bounds();
    b[1] = (75.0, 1e6);
    b
}

fn settings(strategy: OnlineStrategy, bounds: Vec<(f64, f64)>) -> OnlineSettings {
    let mut s = OnlineSettings::new(strategy, SbfcGains::CDC2024, bounds);
    s.algorithm = Algorithm::Jaya;
    s.population = 4;
    s.seed = 7;
    s
}

fn lookahead(period: f64, horizon: f64, oracle: bool) -> OnlineStrategy {
    OnlineStrategy::Lookahead {
        period,
        horizon,
        oracle,
    }
}

/// Every sample, in full: k, q, q̇, T_c, e1, e2, then the controller's signals.
#[derive(Default)]
struct Trace {
    rows: Vec<Vec<f64>>,
    stop_at: Option<u64>,
}

const E1: usize = 7;
const E2: usize = 9;
const SIGNALS: usize = 11;

impl Observer for Trace {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        let mut row = vec![s.k as f64];
        for part in [s.q, s.qd, s.tc, s.e1, s.e2, s.signals] {
            row.extend_from_slice(part);
        }
        self.rows.push(row);
        if self.stop_at == Some(s.k) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

impl Trace {
    fn gains(&self, k: usize) -> [f64; 8] {
        self.rows[k][SIGNALS + GAINS..SIGNALS + GAINS + 8]
            .try_into()
            .unwrap()
    }

    fn phi_hat(&self, k: usize) -> [f64; 2] {
        self.rows[k][SIGNALS..SIGNALS + 2].try_into().unwrap()
    }

    /// `ē` at sample k, as the simulator computes it.
    fn e_bar(&self, k: usize) -> f64 {
        let r = &self.rows[k];
        let s: f64 = r[E1..E1 + 2]
            .iter()
            .chain(&r[E2..E2 + 2])
            .map(|e| e * e)
            .sum();
        s.sqrt()
    }

    /// Bit patterns of every number, for exact comparisons.
    fn bits(&self) -> Vec<Vec<u64>> {
        self.rows
            .iter()
            .map(|r| r.iter().map(|v| v.to_bits()).collect())
            .collect()
    }
}

fn run(
    plant: &Plant<TwoLink>,
    task: &Task,
    s: &OnlineSettings,
    threads: Option<usize>,
) -> (OnlineResult, Trace) {
    let mut trace = Trace::default();
    let result = run_online(plant, task, &sbfc(&plant.robot), s, threads, &mut trace).unwrap();
    (result, trace)
}

// ---------------------------------------------------------------------------------------------
// Live
// ---------------------------------------------------------------------------------------------

/// Live JAYA, population 5, 10 ms windows, 3 generations: 20 windows (0.2 s) of tuning, then the
/// best drives the rest of the 0.35 s task.
fn live_case() -> (Plant<TwoLink>, Task, OnlineSettings) {
    let mut s = settings(OnlineStrategy::live(), wide_bounds());
    s.population = 5;
    s.max_generations = Some(3);
    (cdc_plant(true), task(0.35), s)
}

const WINDOW: usize = 100;

#[test]
fn live_gains_switch_exactly_at_window_boundaries() {
    let (plant, task, s) = live_case();
    let (result, trace) = run(&plant, &task, &s, None);
    assert_eq!(result.outcome, Outcome::Completed { k: 3500 });
    assert_eq!(result.rollouts, 20);
    assert_eq!(result.diverged, 0);

    let changes: Vec<usize> = (1..trace.rows.len())
        .filter(|&k| trace.gains(k) != trace.gains(k - 1))
        .collect();
    assert!(!changes.is_empty());
    for &k in &changes {
        assert_eq!(k % WINDOW, 0, "gains changed inside a window at k = {k}");
        assert!(
            k <= 20 * WINDOW,
            "gains changed after tuning stopped at k = {k}"
        );
    }
    // The switches list is the gain schedule: (0, first gains), then every change.
    assert_eq!(
        result.switches[0],
        (0.0, SbfcGains::from_array(trace.gains(0)))
    );
    let switch_ks: Vec<usize> = result.switches[1..]
        .iter()
        .map(|(t, _)| task.index(*t) as usize)
        .collect();
    assert_eq!(switch_ks, changes);
    for (t, g) in &result.switches {
        assert_eq!(g.to_array(), trace.gains(task.index(*t) as usize));
    }
    // After tuning the best gains drive the rest.
    assert_eq!(trace.gains(3499), result.best_gains.to_array());
}

#[test]
fn live_switch_does_not_reset_phi_hat() {
    let (plant, task, s) = live_case();
    let (result, trace) = run(&plant, &task, &s, None);
    let ts = task.control_period();
    let mut checked = 0;
    for (t, _) in &result.switches[1..] {
        let k = task.index(*t) as usize;
        // φ̂ at the switch is the previous controller's Euler update from sample k − 1.
        let g = trace.gains(k - 1);
        let [delta1, _, zeta1, zeta2, sigma1, sigma2, k1, k2] = g;
        let phi = trace.phi_hat(k - 1);
        let r = &trace.rows[k - 1];
        let (mut q1_sq, mut q2_sq) = (0.0, 0.0);
        for i in 0..2 {
            let q1 = r[E1 + i];
            let kappa1 = -0.5 * (delta1 + zeta1 * phi[0]) * q1;
            let q2 = r[E2 + i] - kappa1;
            q1_sq += q1 * q1;
            q2_sq += q2 * q2;
        }
        let expected = [
            phi[0] + ts * (0.5 * zeta1 * k1 * q1_sq - k1 * sigma1 * phi[0]),
            phi[1] + ts * (0.5 * zeta2 * k2 * q2_sq - k2 * sigma2 * phi[1]),
        ];
        let got = trace.phi_hat(k);
        for j in 0..2 {
            assert!(
                (got[j] - expected[j]).abs() <= 1e-13 * expected[j].abs(),
                "φ̂{} at the switch k = {k}: {} vs {}",
                j + 1,
                got[j],
                expected[j]
            );
            assert_ne!(got[j], 0.1, "φ̂ was reset at k = {k}");
        }
        checked += 1;
    }
    assert!(checked >= 10);
}

/// Replays the run with the public optimizer: the windows, in order, are exactly the initial
/// population then each generation's candidates (one window each), each scored by J over its
/// own window, with greedy acceptance against the parent's stored cost.
#[test]
fn live_every_candidate_gets_exactly_one_window_per_generation() {
    let (plant, task, s) = live_case();
    let (result, trace) = run(&plant, &task, &s, Some(1));
    let windows = 20;
    let gains: Vec<[f64; 8]> = (0..windows).map(|w| trace.gains(w * WINDOW)).collect();
    let costs: Vec<f64> = (0..windows)
        .map(|w| {
            let mut acc = CostAccumulator::new(
                CostKind::Rms,
                ((w * WINDOW) as u64, ((w + 1) * WINDOW) as u64),
                DT,
            );
            (w * WINDOW..(w + 1) * WINDOW).for_each(|k| acc.push(trace.e_bar(k)));
            acc.cost()
        })
        .collect();
    for (w, g) in gains.iter().enumerate() {
        for k in w * WINDOW..(w + 1) * WINDOW {
            assert_eq!(trace.gains(k), *g);
        }
    }

    // Generation 0: member 0 = the start gains, the rest uniform in the bounds (executor order).
    let n = s.population;
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    assert_eq!(gains[0], SbfcGains::CDC2024.to_array());
    for member in &gains[1..n] {
        for (v, &(lo, hi)) in member.iter().zip(&s.bounds) {
            let u: f64 = rng.random();
            assert_eq!(*v, (lo + u * (hi - lo)).clamp(lo, hi));
        }
    }
    let mut population = Population::new(8, gains[..n].concat(), costs[..n].to_vec());
    assert_eq!(result.history[0].best_cost, population.best_cost());
    let mut next = n;
    for generation in 1..=3 {
        Jaya.step(
            &mut (),
            &mut population,
            &s.bounds,
            &mut || rng.random::<f64>(),
            &mut |batch: &[f64], c: &mut [f64]| {
                for (row, c) in batch.chunks_exact(8).zip(c) {
                    assert_eq!(row, gains[next], "window {next}");
                    *c = costs[next];
                    next += 1;
                }
            },
        );
        let h = &result.history[generation];
        assert_eq!(h.generation, generation as u64);
        assert_eq!(h.best_cost, population.best_cost());
        assert_eq!(h.t, task.time((next * WINDOW) as u64));
    }
    assert_eq!(next, windows);
    assert_eq!(result.history.len(), 4);
    let best = population.best_index();
    assert_eq!(result.best_gains.to_array(), population.member(best));
    assert_eq!(result.best_cost, population.cost(best));
    // Best gains are among the evaluated candidates, found at the end of their window.
    let w = costs.iter().position(|&c| c == result.best_cost).unwrap();
    assert_eq!(gains[w], result.best_gains.to_array());
    assert_eq!(result.best_found_at, task.time(((w + 1) * WINDOW) as u64));
}

#[test]
fn live_is_deterministic() {
    let (plant, task, mut s) = live_case();
    s.algorithm = Algorithm::SampJaya;
    let (a, ta) = run(&plant, &task, &s, None);
    let (b, tb) = run(&plant, &task, &s, Some(2));
    assert_eq!(a, b);
    assert!(ta.bits() == tb.bits());
}

#[test]
fn live_tlbo_gives_every_learner_two_windows_per_generation() {
    let (plant, task, mut s) = live_case();
    s.algorithm = Algorithm::Tlbo;
    s.population = 3;
    s.max_generations = Some(2);
    let (result, _) = run(&plant, &task, &s, None);
    assert_eq!(result.rollouts, 3 + 2 * 2 * 3);
    assert_eq!(result.history.len(), 3);
    assert_eq!(result.history[2].t, task.time(15 * WINDOW as u64));
}

#[test]
fn live_divergent_window_ends_the_run_cleanly() {
    let plant = unlimited_plant();
    let mut s = settings(OnlineStrategy::live(), unstable_bounds());
    s.population = 4;
    let (result, trace) = run(&plant, &task(0.2), &s, None);
    let Outcome::Diverged(d) = result.outcome else {
        panic!("expected a divergence, got {:?}", result.outcome)
    };
    // Member 0 (the start gains) drove window 0 safely; member 1 diverged in window 1.
    assert!((WINDOW as u64..2 * WINDOW as u64).contains(&(d.k - 1)));
    assert_eq!(result.rollouts, 2);
    assert_eq!(result.diverged, 1);
    assert!(result.history.is_empty());
    assert_eq!(trace.rows.len() as u64, d.k);
    assert_eq!(result.best_gains, SbfcGains::CDC2024);
}

#[test]
fn live_rejects_a_task_too_short_for_generation_0() {
    let (plant, _, s) = live_case();
    let err = run_online(&plant, &task(0.04), &sbfc(&plant.robot), &s, None, &mut ()).unwrap_err();
    assert!(matches!(
        err,
        OnlineError::TooShort {
            needed: 500,
            available: 400,
            ..
        }
    ));
}

// ---------------------------------------------------------------------------------------------
// Look-ahead
// ---------------------------------------------------------------------------------------------

#[test]
fn lookahead_rollouts_do_not_disturb_the_real_loop() {
    let plant = cdc_plant(true);
    let task = task(0.3);
    let s = settings(lookahead(0.01, 0.05, false), pinned_bounds());
    let (result, trace) = run(&plant, &task, &s, None);
    assert_eq!(result.outcome, Outcome::Completed { k: 3000 });
    assert_eq!(result.history.len(), 30);
    assert_eq!(result.rollouts, 30 * 8);
    assert_eq!(result.switches, vec![(0.0, SbfcGains::CDC2024)]);

    let mut offline = Trace::default();
    let outcome = Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc(&plant.robot), &mut offline)
        .unwrap();
    assert_eq!(outcome, result.outcome);
    assert!(
        trace.bits() == offline.bits(),
        "real trajectory differs from offline"
    );
}

/// Rollout costs are J over the horizon from the real state on the nominal plant (oracle: the
/// true plant), checked bit for bit at the first two updates.
#[test]
fn lookahead_rolls_out_the_nominal_model_unless_oracle() {
    let plant = cdc_plant(true);
    let task = task(0.2);
    let base = sbfc(&plant.robot);
    let expected = |rollout_plant: &Plant<TwoLink>, k: u64| {
        let mut real = Simulator::new(&plant, &task).unwrap();
        let mut state = real.initial_state(&base).unwrap();
        real.run_until(&base, &mut state, k, &mut ());
        let mut sim = Simulator::new(rollout_plant, &task).unwrap();
        sim.initial_state(&base).unwrap();
        let mut acc = CostAccumulator::new(CostKind::Rms, (k, k + 500), DT);
        sim.run_until(&base, &mut state, k + 500, &mut acc);
        acc.cost()
    };
    let nominal = plant.nominal();
    let s = settings(lookahead(0.01, 0.05, false), pinned_bounds());
    let (r, _) = run(&plant, &task, &s, Some(2));
    let s = settings(lookahead(0.01, 0.05, true), pinned_bounds());
    let (oracle, _) = run(&plant, &task, &s, Some(2));
    for (update, k) in [(0, 0), (1, 100), (10, 1000)] {
        assert_eq!(
            r.history[update].best_cost,
            expected(&nominal, k),
            "update {update}"
        );
        assert_eq!(
            oracle.history[update].best_cost,
            expected(&plant, k),
            "oracle update {update}"
        );
        assert_ne!(
            r.history[update].best_cost,
            oracle.history[update].best_cost
        );
    }
    assert_eq!(
        OnlineStrategy::Lookahead {
            period: 0.01,
            horizon: 0.05,
            oracle: true
        }
        .label(),
        "lookahead-oracle"
    );
}

#[test]
fn lookahead_is_identical_with_1_and_2_threads() {
    let plant = cdc_plant(true);
    let task = task(0.3);
    let mut s = settings(lookahead(0.01, 0.03, false), wide_bounds());
    s.algorithm = Algorithm::SampJaya;
    let (a, ta) = run(&plant, &task, &s, Some(1));
    let (b, tb) = run(&plant, &task, &s, Some(2));
    assert_eq!(a, b);
    assert!(ta.bits() == tb.bits());
    assert!(a.switches.len() > 1, "the tuner never changed the gains");
    // Each update's best is applied from the update on.
    for h in &a.history {
        assert_eq!(ta.gains(task.index(h.t) as usize), h.best_gains);
    }
}

#[test]
fn lookahead_divergent_rollouts_cost_infinity_and_are_counted() {
    let plant = unlimited_plant();
    let task = task(0.05);
    let s = settings(lookahead(0.01, 0.02, false), unstable_bounds());
    let (result, trace) = run(&plant, &task, &s, None);
    // The real loop is never touched by a diverging rollout.
    assert_eq!(result.outcome, Outcome::Completed { k: 500 });
    assert_eq!(trace.rows.len(), 500);
    assert_eq!(result.rollouts, 5 * 8);
    assert!(result.diverged >= 3, "diverged = {}", result.diverged);
    let first = &result.history[0];
    assert!(first.infinite >= 1);
    assert!(first.best_cost.is_finite());
    assert!(first.mean_cost.is_finite());
    assert!(result.best_cost.is_finite());
}

#[test]
fn tuning_stops_at_tune_until_or_max_generations_then_the_best_drives() {
    let plant = cdc_plant(false);
    let task = task(0.3);
    // Look-ahead: updates at 0, 10, …, 90 ms only.
    let mut s = settings(lookahead(0.01, 0.02, false), wide_bounds());
    s.tune_until = Some(0.1);
    let (r, trace) = run(&plant, &task, &s, None);
    assert_eq!(r.history.len(), 10);
    assert_eq!(r.history.last().unwrap().t, task.time(900));
    assert_eq!(r.rollouts, 10 * 8);
    assert_eq!(r.rollouts * 200, s.rollout_steps(&task));
    assert!(r.switches.iter().all(|(t, _)| *t < 0.1));
    for k in 900..3000 {
        assert_eq!(trace.gains(k), r.best_gains.to_array());
    }
    // The same with a generation budget.
    s.tune_until = None;
    s.max_generations = Some(10);
    let (r2, trace2) = run(&plant, &task, &s, None);
    assert_eq!(r2, r);
    assert!(trace2.bits() == trace.bits());

    // Live, 4 windows of 10 ms per generation: generation 0 ends at 40 ms, generation g at
    // 40 (g + 1) ms; with tune_until = 0.13 s, generations 1 and 2 fit (they end at 80 and
    // 120 ms), generation 3 would end at 160 ms.
    let mut s = settings(OnlineStrategy::live(), wide_bounds());
    s.tune_until = Some(0.13);
    let (r, trace) = run(&plant, &task, &s, None);
    assert_eq!(r.history.len(), 3);
    assert_eq!(r.rollouts, 12);
    assert_eq!(s.rollout_steps(&task), 0);
    for k in 1200..3000 {
        assert_eq!(trace.gains(k), r.best_gains.to_array());
    }
}

#[test]
fn interruption_stops_both_strategies_cleanly() {
    let plant = cdc_plant(false);
    let task = task(0.3);
    for strategy in [OnlineStrategy::live(), OnlineStrategy::lookahead()] {
        let s = settings(strategy, wide_bounds());
        let mut trace = Trace {
            stop_at: Some(1234),
            ..Trace::default()
        };
        let r = run_online(&plant, &task, &sbfc(&plant.robot), &s, None, &mut trace).unwrap();
        assert_eq!(
            r.outcome,
            Outcome::Interrupted { k: 1235 },
            "{}",
            strategy.label()
        );
        assert_eq!(trace.rows.len(), 1235);
    }
}

#[test]
fn settings_are_validated() {
    let plant = cdc_plant(false);
    let task = task(0.1);
    let base = sbfc(&plant.robot);
    let mut s = settings(OnlineStrategy::lookahead(), wide_bounds());
    s.bounds.pop();
    let err = run_online(&plant, &task, &base, &s, None, &mut ()).unwrap_err();
    assert_eq!(err, OnlineError::BoundsDimension { len: 7 });
    let mut s = settings(lookahead(0.00001, 0.05, false), wide_bounds());
    assert!(matches!(
        run_online(&plant, &task, &base, &s, None, &mut ()),
        Err(OnlineError::Setup(_))
    ));
    s.strategy = OnlineStrategy::lookahead();
    s.algorithm = Algorithm::Tlbo;
    s.bounds[0] = (0.0, 1.0);
    assert!(matches!(
        run_online(&plant, &task, &base, &s, None, &mut ()),
        Err(OnlineError::Tune(_))
    ));
}

// ---------------------------------------------------------------------------------------------
// The cdc2024 case study
// ---------------------------------------------------------------------------------------------

#[test]
fn cdc2024_two_second_lookahead_run() {
    let plant = cdc_plant(false);
    let task = task(2.0);
    let mut s = OnlineSettings::new(
        OnlineStrategy::lookahead(),
        SbfcGains::CDC2024,
        wide_bounds(),
    );
    s.population = 6;
    let (result, trace) = run(&plant, &task, &s, None);
    assert_eq!(result.outcome, Outcome::Completed { k: 20_000 });
    assert_eq!(trace.rows.len(), 20_000);
    assert_eq!(result.history.len(), 200);
    assert_eq!(result.rollouts, 200 * 12);
    assert_eq!(result.rollouts * 500, s.rollout_steps(&task));
    assert!(result.best_cost.is_finite());
    let last = result.history.iter().rev().find(|h| h.improved).unwrap();
    assert_eq!(result.best_found_at, last.t);
    assert!((0.0..2.0).contains(&result.best_found_at));
    assert_eq!(
        result.last_improvement_in(0.0, 2.0),
        Some(result.best_found_at)
    );
    assert_eq!(result.switches.last().unwrap().1, result.best_gains);
    assert_eq!(result.switches.last().unwrap().0, result.best_found_at);
    eprintln!(
        "cdc2024 lookahead 2 s: best J = {:.3e} found at {:.3} s, {} switches, best gains {:?}",
        result.best_cost,
        result.best_found_at,
        result.switches.len(),
        result.best_gains
    );
}

/// Manual measurement (not part of the suite: wall time is not reproducible):
/// `cargo test -p sbfc --test tune_online --release -- --ignored --nocapture`.
#[test]
#[ignore]
fn timing_cdc2024_two_second_lookahead_population_10() {
    let plant = cdc_plant(false);
    let task = task(2.0);
    let mut s = OnlineSettings::new(
        OnlineStrategy::lookahead(),
        SbfcGains::CDC2024,
        wide_bounds(),
    );
    s.population = 10;
    for threads in [Some(1), None] {
        let started = std::time::Instant::now();
        let (result, _) = run(&plant, &task, &s, threads);
        eprintln!(
            "lookahead 2 s, population 10, threads {threads:?}: {:.3} s wall, {} rollouts \
             ({} rollout steps), best J {:.3e} found at {:.2} s",
            started.elapsed().as_secs_f64(),
            result.rollouts,
            s.rollout_steps(&task),
            result.best_cost,
            result.best_found_at
        );
    }
}
