//! The batched simulator is the scalar simulator, lane by lane and bit for bit
//! (docs/batch.md): every lane's outcome (divergence step, joint and value included), final
//! state, φ̂, cost and peak error equal the scalar run's, at every width, for the `cdc2024`
//! arm and URDF chains, with per-lane gains and faults, saturation, a lane that diverges early,
//! a batch that is not a multiple of the width, snapshots, observers and the options of the
//! loop (`control_every`, exact adaptation, acceleration entry, friction).

mod common;

use std::ops::ControlFlow;

use common::fixtures::{self, fault};
use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::case_study;
use sbfc::control::{Adaptation, Sbfc, SbfcGains, SbfcState};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{LaneDynamics, Manipulator, SerialChain};
use sbfc::sim::batch::{BatchSimulator, Lane, LaneResult, SbfcLoopState, Width, run_sbfc_costs};
use sbfc::sim::metrics::{CostAccumulator, CostKind};
use sbfc::sim::{LoopState, Observer, Outcome, Plant, Sample, Simulator, Task};

const WIDTHS: [Width; 4] = [Width::One, Width::Two, Width::Four, Width::Eight];

/// The largest `‖e1‖∞` over the window's samples (what `LaneResult::peak_e1` reports).
struct Peak {
    window: (u64, u64),
    peak: f64,
}

impl Observer for Peak {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        if (self.window.0..self.window.1).contains(&s.k) {
            self.peak = self.peak.max(s.e1_inf());
        }
        ControlFlow::Continue(())
    }
}

/// Every field of every sample, as text (shortest round-trip: distinct bits, distinct text),
/// and a stop at `stop_at`.
#[derive(Default)]
struct Trace {
    lines: Vec<String>,
    stop_at: Option<u64>,
    signals: bool,
}

impl Observer for Trace {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        let signals = if self.signals { s.signals } else { &[] };
        self.lines.push(format!(
            "{} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
            s.k, s.t, s.q, s.qd, s.q_d, s.qd_d, s.e1, s.e2, s.tc, s.actuators, signals
        ));
        if Some(s.k) == self.stop_at {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    fn wants_signals(&self) -> bool {
        self.signals
    }
}

/// One loop of a test batch: its controller, maybe its own actuators and start.
struct Spec {
    controller: Sbfc,
    actuators: Option<Actuators>,
    start: Option<SbfcLoopState>,
}

impl Spec {
    fn new(controller: Sbfc) -> Self {
        Self {
            controller,
            actuators: None,
            start: None,
        }
    }
}

/// What the scalar simulator gives for `spec`, as a `LaneResult`.
fn scalar<M: Manipulator + Clone>(
    plant: &Plant<M>,
    task: &Task,
    spec: &Spec,
    window: (u64, u64),
    k_end: u64,
    trace: Option<&mut Trace>,
) -> LaneResult {
    let plant = Plant {
        actuators: spec.actuators.clone().unwrap_or(plant.actuators.clone()),
        ..plant.clone()
    };
    let mut sim = Simulator::new(&plant, task).unwrap();
    let mut state = sim.initial_state(&spec.controller).unwrap();
    if let Some(s) = &spec.start {
        state = s.clone();
    }
    let mut obs = (
        (
            CostAccumulator::new(CostKind::Rms, window, task.dt),
            Peak { window, peak: 0.0 },
        ),
        trace,
    );
    let outcome = sim.run_until(&spec.controller, &mut state, k_end, &mut obs);
    LaneResult {
        outcome,
        cost: obs.0.0,
        peak_e1: obs.0.1.peak,
        state,
    }
}

fn lanes(specs: &[Spec]) -> Vec<Lane<'_>> {
    specs
        .iter()
        .map(|s| Lane {
            controller: &s.controller,
            actuators: s.actuators.as_ref(),
            start: s.start.as_ref(),
        })
        .collect()
}

/// Every lane of `specs` at every width equals its scalar run; returns the outcomes.
fn assert_lanes_are_scalar<M: LaneDynamics + Clone>(
    plant: &Plant<M>,
    task: &Task,
    specs: &[Spec],
    window: (u64, u64),
    k_end: u64,
) -> Vec<Outcome> {
    let expected: Vec<String> = specs
        .iter()
        .map(|s| format!("{:?}", scalar(plant, task, s, window, k_end, None)))
        .collect();
    let lanes = lanes(specs);
    for width in WIDTHS {
        let sim = BatchSimulator::new(plant, task)
            .unwrap()
            .with_cost(CostKind::Rms, window)
            .with_width(width);
        let mut out = sim.results(lanes.len());
        sim.run(&lanes, k_end, &mut out).unwrap();
        for (j, (r, e)) in out.iter().zip(&expected).enumerate() {
            assert_eq!(
                &format!("{r:?}"),
                e,
                "lane {j} of {}, {width:?}",
                lanes.len()
            );
        }
    }
    specs
        .iter()
        .map(|s| scalar(plant, task, s, window, k_end, None).outcome)
        .collect()
}

/// Gains spread over the default tuning box (a fixed sequence).
fn gains(i: usize) -> SbfcGains {
    let mut x = SbfcGains::CDC2024.to_array();
    for (j, (v, &(_, lo, hi))) in x.iter_mut().zip(&SbfcGains::BOUNDS).enumerate() {
        let u = ((i * 7 + j * 3) % 11) as f64 / 10.0;
        *v = lo + (hi - lo) * u * u;
    }
    SbfcGains::from_array(x)
}

fn sbfc<M: Manipulator>(robot: &M, g: SbfcGains, adaptation: Adaptation) -> Sbfc {
    Sbfc::new(
        robot.dof(),
        g,
        robot.inverse_inertia_bound(),
        Sbfc::DEFAULT_PHI_HAT0,
        adaptation,
    )
    .unwrap()
}

/// A stuck actuator on joint 1 from `t = 0` (ε = 0.99 towards +80 N·m): the arm runs away.
fn runaway() -> Actuators {
    let stuck = JointFaults::new(vec![FaultEvent {
        start: 0.0,
        end: None,
        epsilon_max: 0.99,
        gamma: 200.0,
        t_sat: 80.0,
    }])
    .unwrap();
    Actuators::new(
        vec![stuck, JointFaults::healthy()],
        vec![TorqueLimit::CDC2024; 2],
    )
    .unwrap()
}

/// A loop that RK4 at 10 kHz cannot integrate: `I_min⁻¹ = 10⁵` behind practically unlimited
/// actuators; its state leaves the bound within a few steps.
fn unstable() -> Spec {
    let c = Sbfc::new(2, SbfcGains::CDC2024, 1e5, [0.1, 0.1], Adaptation::Euler).unwrap();
    Spec {
        actuators: Some(Actuators::healthy(2, TorqueLimit::symmetric(1e12).unwrap())),
        ..Spec::new(c)
    }
}

/// The paper's arm, fault kinds, limits and disturbance (faults brought forward so that a
/// short episode sees both), 11 lanes: the paper's gains, gains across the box, other
/// faults per lane, and a lane that runs away and leaves the velocity bound early.
#[test]
fn cdc2024_lanes_are_the_scalar_runs() {
    let plant = case_study::plant((0.3, 0.8));
    let mut task = fixtures::task(1.2);
    task.bound.qd = 20.0;
    let robot = &plant.robot;
    let mut specs = vec![Spec::new(case_study::sbfc(robot))];
    for i in 0..9 {
        specs.push(Spec::new(sbfc(robot, gains(i), Adaptation::Euler)));
    }
    specs[3].actuators = Some(
        Actuators::new(
            vec![fault(0.1, 5.0, -20.0), fault(0.5, 1.0, 0.0)],
            vec![TorqueLimit::CDC2024; 2],
        )
        .unwrap(),
    );
    specs[5].actuators = Some(plant.actuators.without_faults());
    let mut run_away = Spec::new(case_study::sbfc(robot));
    run_away.actuators = Some(runaway());
    specs.insert(7, run_away);
    specs.insert(2, unstable());
    let outcomes = assert_lanes_are_scalar(&plant, &task, &specs, (2000, 12_000), task.steps());
    let Outcome::Diverged(d) = outcomes[2] else {
        panic!("the unstable lane diverges: {:?}", outcomes[2]);
    };
    assert!(d.k < 1000, "{d:?}");
    assert!(matches!(outcomes[0], Outcome::Completed { .. }));
    assert!(matches!(outcomes[8], Outcome::Completed { .. }));
}

/// `control_every = 3`, exact and Euler adaptation side by side, `d` entering at acceleration
/// level, friction instead of eq. 3007.
#[test]
fn cdc2024_lanes_with_the_loop_options() {
    let mut plant = case_study::plant((0.2, 0.4));
    plant.entry = Entry::Acceleration;
    plant.disturbance = fixtures::friction(2, 0.8, 0.5, 2.0, 3.0);
    let mut task = fixtures::task(0.8);
    task.control_every = 3;
    let robot = &plant.robot;
    let specs: Vec<Spec> = (0..6)
        .map(|i| {
            let a = [Adaptation::Exact, Adaptation::Euler][i % 2];
            Spec::new(sbfc(robot, gains(i + 2), a))
        })
        .collect();
    assert_lanes_are_scalar(&plant, &task, &specs, (0, 8000), task.steps());
    // All exact, and the constant disturbance of the look-ahead model at torque level.
    plant.entry = Entry::Torque;
    plant.disturbance = Disturbance::Constant(vec![3.0, -1.5]);
    let specs: Vec<Spec> = (0..3)
        .map(|i| Spec::new(sbfc(robot, gains(i), Adaptation::Exact)))
        .collect();
    assert_lanes_are_scalar(&plant, &task, &specs, (100, 5000), task.steps());
}

/// Rollouts from a snapshot of a running loop (the look-ahead's use), with the cost window
/// inside the horizon, and a run that has nothing left to do.
#[test]
fn lanes_from_a_snapshot_are_the_scalar_rollouts() {
    let plant = case_study::plant((0.3, 0.5));
    let task = fixtures::task(1.0);
    let base = case_study::sbfc(&plant.robot);
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut state = sim.initial_state(&base).unwrap();
    sim.run_until(&base, &mut state, 3000, &mut ());
    let specs: Vec<Spec> = (0..5)
        .map(|i| Spec {
            start: Some(state.clone()),
            ..Spec::new(base.with_gains(gains(i)).unwrap())
        })
        .collect();
    assert_lanes_are_scalar(&plant, &task, &specs, (4000, 6000), 6000);
    let outcomes = assert_lanes_are_scalar(&plant, &task, &specs, (4000, 6000), 2000);
    assert_eq!(outcomes[0], Outcome::Completed { k: 3000 });
}

/// Lanes that start at different steps cannot run in lock-step.
#[test]
fn lanes_must_start_together() {
    let plant = fixtures::healthy_cdc2024_plant();
    let task = fixtures::task(0.01);
    let c = case_study::sbfc(&plant.robot);
    let s = LoopState {
        k: 5,
        q: vec![0.0; 2],
        qd: vec![0.0; 2],
        tc: vec![0.0; 2],
        controller: SbfcState { phi_hat: [0.1; 2] },
    };
    let sim = BatchSimulator::new(&plant, &task).unwrap();
    let lanes = [Lane::new(&c), Lane::new(&c).from_state(&s)];
    let mut out = sim.results(2);
    assert!(sim.run(&lanes, 10, &mut out).is_err());
}

/// A URDF arm tracking sines about mid-range, with friction, its effort limits and a fault.
fn urdf_case(robot: SerialChain, duration: f64) -> (Plant<SerialChain>, Task) {
    let n = robot.dof();
    let offsets = fixtures::mid_range(&robot);
    let q0 = offsets.iter().map(|o| o + 0.05).collect();
    let plant = fixtures::urdf_plant(
        robot,
        fault(0.02, 50.0, 5.0),
        fixtures::friction(n, 0.5, 0.2, 1.0, 2.0),
    );
    (plant, fixtures::urdf_task(&offsets, q0, duration))
}

/// URDF gains that track (those of the Panda benchmark) and spread ones.
fn urdf_specs(robot: &SerialChain, count: usize) -> Vec<Spec> {
    (0..count)
        .map(|i| {
            let g = if i == 0 {
                fixtures::PANDA_GAINS
            } else {
                gains(i)
            };
            let a = [Adaptation::Euler, Adaptation::Exact][i % 2];
            Spec::new(sbfc(robot, g, a))
        })
        .collect()
}

#[test]
fn ur5_lanes_are_the_scalar_runs() {
    let (plant, task) = urdf_case(fixtures::ur5(), 0.15);
    let mut specs = urdf_specs(&plant.robot, 5);
    specs[2].actuators = Some(plant.actuators.without_faults());
    assert_lanes_are_scalar(&plant, &task, &specs, (100, 1500), task.steps());
}

#[test]
fn panda_lanes_are_the_scalar_runs() {
    let (plant, mut task) = urdf_case(fixtures::panda(), 0.1);
    task.control_every = 2;
    let specs = urdf_specs(&plant.robot, 3);
    assert_lanes_are_scalar(&plant, &task, &specs, (0, 1000), task.steps());
}

/// A URDF chain of two joints runs the kernel of any chain (`Vec`s; only the two-link type
/// fixes `n = 2`), with the case study's actuators and disturbance.
#[test]
fn two_joint_urdf_lanes_are_the_scalar_runs() {
    let cdc = case_study::plant((0.1, 0.2));
    let plant = Plant {
        robot: SerialChain::from_urdf_str(
            include_str!("../../../fixtures/urdf/two_link.urdf"),
            &Default::default(),
        )
        .unwrap(),
        actuators: cdc.actuators,
        disturbance: cdc.disturbance,
        entry: cdc.entry,
        stops: cdc.stops,
        payload: cdc.payload,
    };
    let task = fixtures::task(0.3);
    let specs: Vec<Spec> = (0..5)
        .map(|i| Spec::new(sbfc(&plant.robot, gains(i), Adaptation::Euler)))
        .collect();
    assert_lanes_are_scalar(&plant, &task, &specs, (0, 3000), task.steps());
}

/// A scalar observer per lane sees exactly the scalar simulator's samples (signals and
/// actuator outputs included), and its `Break` stops that lane alone.
#[test]
fn observers_see_the_scalar_samples() {
    let plant = case_study::plant((0.05, 0.1));
    let task = fixtures::task(0.25);
    let robot = &plant.robot;
    let mut specs: Vec<Spec> = (0..5)
        .map(|i| Spec::new(sbfc(robot, gains(i), Adaptation::Euler)))
        .collect();
    specs[4].actuators = Some(runaway());
    let window = (0, task.steps());
    let traces = |specs: &[Spec]| -> Vec<Trace> {
        (0..specs.len())
            .map(|j| Trace {
                stop_at: (j == 1).then_some(1234),
                signals: j != 2,
                ..Trace::default()
            })
            .collect()
    };
    let mut expected = traces(&specs);
    let results: Vec<String> = specs
        .iter()
        .zip(&mut expected)
        .map(|(s, t)| {
            format!(
                "{:?}",
                scalar(&plant, &task, s, window, task.steps(), Some(t))
            )
        })
        .collect();
    assert!(
        results[1].contains("Interrupted { k: 1235 }"),
        "{}",
        results[1]
    );
    assert!(
        expected
            .iter()
            .flat_map(|t| &t.lines)
            .any(|l| l.contains("true")),
        "the limit is active"
    );
    let lanes = lanes(&specs);
    for width in [Width::Two, Width::Four] {
        let sim = BatchSimulator::new(&plant, &task)
            .unwrap()
            .with_cost(CostKind::Rms, window)
            .with_width(width);
        let mut out = sim.results(lanes.len());
        let mut got = traces(&specs);
        sim.run_observed(&lanes, task.steps(), &mut got, &mut out)
            .unwrap();
        for j in 0..specs.len() {
            assert_eq!(format!("{:?}", out[j]), results[j], "lane {j}, {width:?}");
            assert_eq!(got[j].lines, expected[j].lines, "lane {j}, {width:?}");
        }
    }
}

/// The costs of whole episodes equal the scalar `J` (and `+∞` for what the task rejects).
#[test]
fn episode_costs_are_the_scalar_costs() {
    let plant = case_study::plant((0.2, 0.3));
    let task = fixtures::task(0.5);
    let robot = &plant.robot;
    let mut controllers: Vec<Sbfc> = (0..7)
        .map(|i| sbfc(robot, gains(i), Adaptation::Euler))
        .collect();
    // Forward Euler at this period would lose φ̂ > 0: rejected, +∞.
    let mut g = SbfcGains::CDC2024;
    (g.k1, g.sigma1) = (10.0, 1.0e4);
    controllers.push(sbfc(robot, g, Adaptation::Euler));
    let window = (500, 5000);
    let mut costs = vec![0.0; controllers.len()];
    run_sbfc_costs(
        &plant,
        &task,
        &controllers,
        CostKind::Std,
        window,
        &mut costs,
    )
    .unwrap();
    for (c, got) in controllers.iter().zip(&costs) {
        let mut sim = Simulator::new(&plant, &task).unwrap();
        let mut acc = CostAccumulator::new(CostKind::Std, window, task.dt);
        let expected = match sim.run(c, &mut acc) {
            Ok(Outcome::Completed { .. }) => acc.cost(),
            _ => f64::INFINITY,
        };
        assert_eq!(got.to_bits(), expected.to_bits());
    }
    assert_eq!(costs[7], f64::INFINITY);
}

/// Episodic tuning with the batched evaluator gives the scalar tuner's result (best gains,
/// history, counts), on 1 and 2 threads; every candidate's cost is the scalar episode's.
#[test]
fn batched_tuning_is_the_scalar_tuning() {
    use sbfc::autotune::Episode;
    use sbfc::control::{Gains, Tunable};
    use sbfc::tune::{Archive, Executor, Jaya, Problem};
    let plant = case_study::plant((0.1, 0.2));
    let task = fixtures::task(0.3);
    let base = case_study::sbfc(&plant.robot);
    let bounds = SbfcGains::default_bounds();
    let episode = || {
        Episode::new(
            &plant,
            &task,
            &base,
            bounds.clone(),
            CostKind::Rms,
            (0.05, 0.3),
        )
    };
    let run = |problem: &dyn Problem, threads: usize| {
        let r = Executor::new(problem, Jaya)
            .population(11)
            .seed(7)
            .start_point(base.gain_vector())
            .threads(threads)
            .max_generations(2)
            .run()
            .unwrap();
        format!(
            "{:?} {:?} {:?} {} {}",
            r.best_x, r.best_cost, r.history, r.evaluations, r.diverged
        )
    };
    let scalar_problem = episode();
    assert_eq!(scalar_problem.batch_size(), 1);
    let expected = run(&scalar_problem, 1);
    let batched = Archive::new(episode().batched());
    assert!(batched.batch_size() > 1);
    for threads in [1, 2] {
        assert_eq!(run(&batched, threads), expected, "{threads} thread(s)");
    }
    for e in batched.records().iter().take(12) {
        assert_eq!(
            e.cost.to_bits(),
            scalar_problem.cost(&e.x).to_bits(),
            "{:?}",
            e.x
        );
    }
}
