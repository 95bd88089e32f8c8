//! Online tuning: `lookahead` and `live` with paired comparisons, the uncertainty estimate,
//! resting and re-arming, and the promise that tuning never makes the loop worse.
//!
//! Short tasks keep the suite fast; the promise tests use the default settings.

mod common;

use std::ops::ControlFlow;

use common::fixtures::{friction, sine_reference, task};
use common::phase;
use sbfc::actuator::{Actuators, JointFaults, TorqueLimit};
use sbfc::autotune::{
    OnlineEvent, OnlineResult, OnlineSettings, OnlineStrategy, OnlineTuner, RolloutModel, Start,
    UncertaintyEstimator,
};
use sbfc::case_study;
use sbfc::control::{ComputedTorque, ComputedTorqueGains, Controller, Gains, Sbfc, SbfcGains};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{Manipulator, SerialChain, TwoLink};
use sbfc::sim::metrics::{Band, CostKind, Phase, Recorder};
use sbfc::sim::{Observer, Outcome, Plant, Sample, Simulator, Task};

// ---------------------------------------------------------------------------------------------
// Fixtures
// ---------------------------------------------------------------------------------------------

/// Index of the first gain in Sbfc's signals (`phi_hat1, phi_hat2, q_norm, delta1, …`).
const GAINS: usize = 3;

/// The case study with the joint-1 fault at `onsets.0` and the joint-2 fault at `onsets.1`.
fn cdc_plant(onsets: (f64, f64)) -> Plant<TwoLink> {
    case_study::plant(onsets)
}

fn sbfc() -> Sbfc {
    case_study::sbfc(&TwoLink::cdc2024())
}

/// The default SBFC search box of `sbfc tune` (docs/scenario.md).
fn sbfc_bounds() -> Vec<(f64, f64)> {
    SbfcGains::default_bounds()
}

/// Small and quick: population 4, short horizon and windows.
fn quick(strategy: OnlineStrategy) -> OnlineSettings {
    let mut s = OnlineSettings::new(strategy, sbfc_bounds());
    s.population = 4;
    s.seed = 7;
    s
}

/// The case study with the given fault onsets, shortened to `duration` s, and [`quick`]
/// settings for `strategy`.
fn quick_case(
    onsets: (f64, f64),
    duration: f64,
    strategy: OnlineStrategy,
) -> (Plant<TwoLink>, Task, OnlineSettings) {
    (cdc_plant(onsets), task(duration), quick(strategy))
}

fn lookahead(period: f64, horizon: f64) -> OnlineStrategy {
    OnlineStrategy::Lookahead {
        period,
        horizon,
        model: RolloutModel::default(),
    }
}

/// Every sample: k, q, q̇, T_c, e1, e2, then the controller's signals; optionally stops.
#[derive(Default)]
struct Trace {
    rows: Vec<Vec<f64>>,
    stop_at: Option<u64>,
}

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
    threads: usize,
) -> (OnlineResult, Trace) {
    let mut trace = Trace::default();
    let base = sbfc();
    let result = OnlineTuner::new(plant, task, &base, s)
        .threads(threads)
        .run(&mut trace)
        .unwrap();
    (result, trace)
}

/// Per phase, the tracking error (max ‖e1‖∞ over its last 25 %).
fn tracking_errors(recorder: &Recorder, phases: &[Phase]) -> Vec<f64> {
    phases
        .iter()
        .map(|p| {
            recorder
                .phase(p, Band::default(), CostKind::Rms)
                .unwrap()
                .tracking_error
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// The promise: never worse than the start gains, per phase (default settings)
// ---------------------------------------------------------------------------------------------

/// A closed loop to tune and the phases it is scored on.
type Case = (Plant<TwoLink>, Task, Vec<Phase>);

/// Online tuning from the paper's gains against the paper's gains fixed, per phase; returns
/// the online tracking errors.
fn promise(case: Case, strategy: OnlineStrategy) -> Vec<f64> {
    let (plant, task, phases) = (&case.0, &case.1, &case.2);
    let base = sbfc();
    let steps = task.steps() as usize;
    let mut fixed = Recorder::new(2, task.dt, steps, base.signal_info());
    Simulator::new(plant, task)
        .unwrap()
        .run(&base, &mut fixed)
        .unwrap();
    let settings = OnlineSettings::new(strategy, sbfc_bounds());
    let mut online = Recorder::new(2, task.dt, steps, base.signal_info());
    let result = OnlineTuner::new(plant, task, &base, &settings)
        .run(&mut online)
        .unwrap();
    assert_eq!(result.outcome, Outcome::Completed { k: steps as u64 });
    let (fixed, online) = (
        tracking_errors(&fixed, phases),
        tracking_errors(&online, phases),
    );
    for ((p, f), o) in phases.iter().zip(&fixed).zip(&online) {
        assert!(
            o <= f,
            "{}: phase {}: online {o:.4e} rad > fixed {f:.4e} rad",
            strategy.label(),
            p.name
        );
    }
    online
}

/// The case study shortened: healthy for 6 s.
fn healthy_case() -> Case {
    (
        cdc_plant((100.0, 100.0)),
        task(6.0),
        vec![phase("healthy", 0.0, 6.0)],
    )
}

/// The case study shortened: joint 1 faulty from 4 s, joint 2 from 6 s, 9 s in all.
fn faulty_case() -> Case {
    (
        cdc_plant((4.0, 6.0)),
        task(9.0),
        vec![
            phase("healthy", 0.0, 4.0),
            phase("one_faulty", 4.0, 6.0),
            phase("two_faulty", 6.0, 9.0),
        ],
    )
}

/// The case study itself: 30 s, the paper's phases.
fn case_study() -> Case {
    (
        cdc_plant(case_study::FAULT_ONSETS),
        task(30.0),
        vec![
            phase("healthy", 0.0, 10.0),
            phase("one_faulty", 10.0, 15.0),
            phase("two_faulty", 15.0, 30.0),
        ],
    )
}

#[test]
fn lookahead_never_worse_than_the_start_gains_healthy() {
    promise(healthy_case(), OnlineStrategy::lookahead());
}

#[test]
fn lookahead_never_worse_than_the_start_gains_faulty() {
    promise(faulty_case(), OnlineStrategy::lookahead());
}

/// Live tuning explores on the real loop, so it needs the length of a real task to pay off:
/// the whole case study.
#[test]
fn live_never_worse_than_the_start_gains_on_the_case_study() {
    promise(case_study(), OnlineStrategy::live());
}

// ---------------------------------------------------------------------------------------------
// Look-ahead
// ---------------------------------------------------------------------------------------------

/// With every bound pinned at the paper's gains no challenger can win: the real loop is the
/// plain fixed-gain run, bit for bit, so the rollouts never touch it.
#[test]
fn lookahead_rollouts_do_not_disturb_the_real_loop() {
    let (plant, task, mut s) = quick_case((0.3, 0.4), 0.6, lookahead(0.1, 0.2));
    s.bounds = SbfcGains::CDC2024.to_array().map(|g| (g, g)).to_vec();
    let (result, online) = run(&plant, &task, &s, 1);
    assert_eq!(result.switches.len(), 1, "no switch");
    assert!(result.rollouts > 0);
    let mut fixed = Trace::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc(), &mut fixed)
        .unwrap();
    assert_eq!(online.bits(), fixed.bits());
}

#[test]
fn lookahead_is_thread_count_independent() {
    let (plant, task, s) = quick_case((0.3, 0.5), 0.8, lookahead(0.1, 0.3));
    let (a, ta) = run(&plant, &task, &s, 1);
    let (b, tb) = run(&plant, &task, &s, 2);
    assert!(a.switches.len() > 1, "the case should switch");
    assert_eq!(a.history, b.history);
    assert_eq!(a.events, b.events);
    assert_eq!(a.switches, b.switches);
    assert_eq!(a.measured, b.measured);
    assert_eq!(ta.bits(), tb.bits());
}

#[test]
fn batched_rollouts_change_no_bit_of_the_run() {
    let (plant, task, s) = quick_case((0.3, 0.5), 0.8, lookahead(0.1, 0.3));
    let (a, ta) = run(&plant, &task, &s, 2);
    for threads in [1, 2] {
        let mut tb = Trace::default();
        let base = sbfc();
        let b = OnlineTuner::new(&plant, &task, &base, &s)
            .threads(threads)
            .batched()
            .run(&mut tb)
            .unwrap();
        assert!(a.switches.len() > 1, "the case should switch");
        assert_eq!(a.history, b.history);
        assert_eq!(a.events, b.events);
        assert_eq!(a.switches, b.switches);
        assert_eq!(a.measured, b.measured);
        assert_eq!(ta.bits(), tb.bits());
    }
}

/// Every switch is a paired win by the margin on a trusted model, and the gains drive from
/// the switch's sample on, with φ̂ continuing (never reset).
#[test]
fn lookahead_switches_are_margin_wins_and_keep_phi_hat() {
    let (plant, task, s) = quick_case((100.0, 100.0), 0.8, lookahead(0.1, 0.3));
    let (result, trace) = run(&plant, &task, &s, 1);
    assert!(result.switches.len() > 1);
    for row in &result.history {
        if row.switched {
            assert!(row.trusted);
            assert!(
                row.best_cost < (1.0 - s.margin) * row.incumbent_cost,
                "{row:?}"
            );
        }
    }
    let switches: Vec<_> = result
        .events
        .iter()
        .filter_map(|e| match e {
            OnlineEvent::Switch { t, gains, .. } => Some((*t, gains.clone())),
            _ => None,
        })
        .collect();
    assert_eq!(switches, result.switches[1..].to_vec());
    for (t, gains) in result.switches[1..].iter().filter(|(t, _)| *t > 0.0) {
        let k = task.index(*t) as usize;
        assert_eq!(trace.gains(k).to_vec(), *gains, "gains at t = {t}");
        assert_ne!(trace.gains(k - 1).to_vec(), *gains);
        // φ̂ at k is the Euler step of the previous gains from k − 1: not reset.
        let g = SbfcGains::from_array(trace.gains(k - 1));
        let (phi0, phi1) = (trace.phi_hat(k - 1), trace.phi_hat(k));
        assert_ne!(phi1, [0.1, 0.1]);
        let r = &trace.rows[k - 1];
        let q1_sq: f64 = (0..2).map(|i| r[7 + i] * r[7 + i]).sum();
        let expected =
            phi0[0] + task.dt * (0.5 * g.zeta1 * g.k1 * q1_sq - g.k1 * g.sigma1 * phi0[0]);
        assert!((phi1[0] - expected).abs() <= 1e-12 * expected.abs().max(1.0));
    }
}

/// Candidates that make the (unlimited-torque) loop unstable cost +∞ in their rollouts and
/// never drive the real loop, which completes.
#[test]
fn diverging_rollouts_are_rejected_and_never_applied() {
    let (mut plant, task, mut s) = quick_case((100.0, 100.0), 0.5, lookahead(0.1, 0.2));
    plant.actuators = Actuators::healthy(2, TorqueLimit::symmetric(1e12).unwrap());
    let mut bounds = SbfcGains::CDC2024.to_array().map(|g| (g, g)).to_vec();
    bounds[1] = (75.0, 1e6); // almost every δ2 destabilises the sampled loop
    s.bounds = bounds;
    s.start = Start::Gains(SbfcGains::CDC2024.to_array().to_vec());
    let (result, _) = run(&plant, &task, &s, 1);
    assert_eq!(result.outcome, Outcome::Completed { k: 5000 });
    assert!(result.rejected > 0);
}

#[test]
fn random_start_draws_the_first_incumbent_in_the_bounds() {
    let (plant, task, mut s) = quick_case((100.0, 100.0), 0.3, lookahead(0.1, 0.2));
    s.start = Start::Random;
    s.seed = 1;
    let (a, _) = run(&plant, &task, &s, 1);
    let (b, _) = run(&plant, &task, &s, 1);
    let first = &a.switches[0].1;
    assert_ne!(first.as_slice(), SbfcGains::CDC2024.to_array().as_slice());
    for (g, (lo, hi)) in first.iter().zip(sbfc_bounds()) {
        assert!((lo..=hi).contains(g));
    }
    assert_eq!(a.switches, b.switches);
}

// ---------------------------------------------------------------------------------------------
// Resting and re-arming
// ---------------------------------------------------------------------------------------------

/// On the faulty case the tuner settles, rests, and is re-armed by a measured rise of the cost
/// after the first fault (never before it): the schedule is never read.
#[test]
fn tuning_rests_when_settled_and_rearms_after_a_fault() {
    let (plant, task, _) = faulty_case();
    let s = OnlineSettings::new(OnlineStrategy::lookahead(), sbfc_bounds());
    let (result, _) = run(&plant, &task, &s, 2);
    let idle = result
        .events
        .iter()
        .position(|e| matches!(e, OnlineEvent::Idle { .. }))
        .expect("goes idle");
    let rearm = result
        .events
        .iter()
        .position(|e| matches!(e, OnlineEvent::Rearm { .. }))
        .expect("re-armed");
    assert!(idle < rearm);
    let OnlineEvent::Rearm {
        t,
        measured,
        reference,
    } = result.events[rearm]
    else {
        unreachable!()
    };
    assert!(t > 4.0, "re-armed at {t} s, before the first fault");
    assert!(measured > s.rearm.unwrap() * reference);
    // No update while idle.
    let idle_t = result.events[idle].t();
    assert!(result.history.iter().all(|r| r.t <= idle_t || r.t >= t));
}

// ---------------------------------------------------------------------------------------------
// Live
// ---------------------------------------------------------------------------------------------

#[test]
fn live_switches_at_window_boundaries_and_is_deterministic() {
    let (plant, task, mut s) =
        quick_case((100.0, 100.0), 4.0, OnlineStrategy::Live { window: 0.1 });
    s.stall = None;
    let (a, ta) = run(&plant, &task, &s, 1);
    let (b, tb) = run(&plant, &task, &s, 2);
    assert_eq!(ta.bits(), tb.bits());
    assert_eq!(a.switches, b.switches);
    assert!(a.rollouts > 0);
    // A crowned challenger drives from its switch on (trials in between are other gains).
    for (t, gains) in &a.switches[1..] {
        assert_eq!(ta.gains(task.index(*t) as usize).to_vec(), *gains);
    }
    for e in &a.events {
        if let OnlineEvent::Switch {
            incumbent_cost,
            challenger_cost,
            ..
        } = e
        {
            assert_eq!(*incumbent_cost, 1.0);
            assert!(*challenger_cost < 1.0);
        }
    }
}

#[test]
fn ctrl_c_stops_both_strategies_with_every_sample_observed() {
    let plant = cdc_plant((100.0, 100.0));
    let task = task(1.0);
    for strategy in [lookahead(0.1, 0.2), OnlineStrategy::Live { window: 0.05 }] {
        let s = quick(strategy);
        let mut trace = Trace {
            stop_at: Some(4321),
            ..Trace::default()
        };
        let result = OnlineTuner::new(&plant, &task, &sbfc(), &s)
            .threads(1)
            .run(&mut trace)
            .unwrap();
        assert_eq!(result.outcome, Outcome::Interrupted { k: 4322 });
        assert_eq!(trace.rows.len(), 4322);
    }
}

// ---------------------------------------------------------------------------------------------
// Any robot, any tunable controller
// ---------------------------------------------------------------------------------------------

/// Computed torque (a baseline) on a URDF chain, both strategies.
#[test]
fn baselines_and_urdf_robots_tune_online() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/urdf/two_link.urdf"
    ))
    .unwrap();
    let robot = SerialChain::from_urdf_str(&text, &Default::default()).unwrap();
    let n = robot.dof();
    let plant = Plant {
        actuators: Actuators::healthy(n, TorqueLimit::symmetric(80.0).unwrap()),
        robot: robot.clone(),
        disturbance: friction(n, 0.5, 0.3, 2.0, 2.0),
        entry: Entry::Torque,
        stops: Default::default(),
        payload: None,
    };
    let task = Task {
        reference: sine_reference(&vec![0.2; n], 0.3, 1.0),
        q0: vec![0.2; n],
        qd0: vec![0.3; n],
        ..task(1.0)
    };
    let base =
        ComputedTorque::new(robot.clone(), ComputedTorqueGains { kp: 20.0, kd: 5.0 }).unwrap();
    for strategy in [lookahead(0.2, 0.3), OnlineStrategy::Live { window: 0.05 }] {
        let mut s = OnlineSettings::new(strategy, vec![(1.0, 1000.0), (1.0, 100.0)]);
        s.population = 4;
        let result = OnlineTuner::new(&plant, &task, &base, &s)
            .model(robot.with_mass_scale(1.1))
            .threads(1)
            .run(&mut ())
            .unwrap();
        assert_eq!(result.outcome, Outcome::Completed { k: 10_000 });
        assert_eq!(result.final_gains.len(), 2);
        if let OnlineStrategy::Lookahead { .. } = strategy {
            assert!(result.switches.len() > 1, "the soft start should lose");
        } else {
            assert!(result.rollouts > 0, "challengers drove the loop");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The uncertainty estimate
// ---------------------------------------------------------------------------------------------

/// On a loop with a constant loss of effectiveness, a stuck torque and a constant
/// disturbance, the estimate finds `λ̂ = 1 − ε` and `d̂ = ε T_sat + d` from the samples alone;
/// on the healthy loop `λ̂ = 1` and `d̂ ≈ 0`.
#[test]
fn the_estimate_recovers_effectiveness_and_offset() {
    let (eps, t_sat, d) = ([0.6, 0.3], [5.0, -3.0], [2.0, -1.5]);
    for faulty in [true, false] {
        let robot = TwoLink::cdc2024();
        let faults = if faulty {
            (0..2)
                .map(|i| JointFaults::constant(eps[i], t_sat[i]).unwrap())
                .collect()
        } else {
            vec![JointFaults::healthy(); 2]
        };
        let plant = Plant {
            robot: robot.clone(),
            actuators: Actuators::new(faults, vec![TorqueLimit::CDC2024; 2]).unwrap(),
            disturbance: if faulty {
                Disturbance::Constant(d.to_vec())
            } else {
                Disturbance::None
            },
            entry: Entry::Torque,
            stops: Default::default(),
            payload: None,
        };
        let task = Task {
            q0: vec![-1.0, 0.8],
            ..task(6.0)
        };
        let mut estimator = UncertaintyEstimator::new(
            robot,
            plant.actuators.limits(),
            task.dt,
            task.control_every,
            1.0,
        );
        Simulator::new(&plant, &task)
            .unwrap()
            .run(&sbfc(), &mut estimator)
            .unwrap();
        for i in 0..2 {
            let (lambda, offset) = (estimator.effectiveness()[i], estimator.offset()[i]);
            let (want_l, want_d) = if faulty {
                (1.0 - eps[i], eps[i] * t_sat[i] + d[i])
            } else {
                (1.0, 0.0)
            };
            // The ridge pulls λ̂ a little towards 1 when the commands vary little.
            assert!(
                (lambda - want_l).abs() < 0.06,
                "joint {i}: λ̂ = {lambda}, expected {want_l}"
            );
            assert!(
                (offset - want_d).abs() < 0.5,
                "joint {i}: d̂ = {offset}, expected {want_d}"
            );
        }
    }
}

/// The estimate only reads what a controller can measure: the same samples with other true
/// actuator outputs (ε, S(T)) give the same estimate.
#[test]
fn the_estimate_ignores_the_true_actuator_outputs() {
    let plant = cdc_plant((0.1, 0.2));
    let task = task(0.5);
    let mut a =
        UncertaintyEstimator::new(TwoLink::cdc2024(), plant.actuators.limits(), 1e-4, 1, 1.0);
    let mut b = a.clone();
    struct Scramble<'a, M: Manipulator>(&'a mut UncertaintyEstimator<M>);
    impl<M: Manipulator> Observer for Scramble<'_, M> {
        fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
            let mut act = s.actuators.clone();
            act.epsilon.iter_mut().for_each(|e| *e = 0.5);
            act.s.iter_mut().for_each(|v| *v = 1e9);
            act.lambda_bar.iter_mut().for_each(|v| *v = -1.0);
            self.0.observe(&Sample {
                actuators: &act,
                ..*s
            })
        }
    }
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc(), &mut (&mut a, Scramble(&mut b)))
        .unwrap();
    assert_eq!(a.effectiveness(), b.effectiveness());
    assert_eq!(a.offset(), b.offset());
}

// ---------------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------------

#[test]
fn invalid_settings_are_clear_errors() {
    let plant = cdc_plant((100.0, 100.0));
    let task = task(0.2);
    let base = sbfc();
    let check = |edit: &dyn Fn(&mut OnlineSettings), needle: &str| {
        let mut s = quick(lookahead(0.1, 0.1));
        edit(&mut s);
        let err = OnlineTuner::new(&plant, &task, &base, &s)
            .run(&mut ())
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "`{needle}` not in `{err}`");
    };
    check(&|s| s.margin = 1.0, "margin");
    check(&|s| s.score_from = -0.1, "score_from");
    check(&|s| s.guard = 0.9, "guard");
    check(&|s| s.rearm = Some(1.0), "rearm");
    check(&|s| s.bounds.pop().map(|_| ()).unwrap(), "8 gains");
    check(&|s| s.population = 1, "population");
    check(&|s| s.start = Start::Gains(vec![1.0; 3]), "start gains");
    check(
        &|s| {
            s.strategy = OnlineStrategy::Lookahead {
                period: 0.1,
                horizon: 0.0,
                model: RolloutModel::Oracle,
            }
        },
        "horizon",
    );
    // Forward Euler at 10 kHz with k2 σ2 Ts = 19: the controller refuses the start gains.
    check(
        &|s| {
            s.bounds[7] = (0.1, 1e5);
            s.start = Start::Gains(vec![62.0, 75.0, 0.2, 3.5, 5.6, 1.9, 1.4, 1e5]);
        },
        "rejected",
    );
}
