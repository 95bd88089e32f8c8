//! The hot loop does not allocate (docs/controller.md, "No allocation"). A counting global allocator — alone in this test binary — counts the
//! allocations made by the current thread while counting is switched on.

#[path = "common/alloc_counter.rs"]
mod alloc_counter;
mod common;

use alloc_counter::{allocations, assert_counter_counts};
use common::fixtures::{cdc2024_plant, fault, task};
use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::case_study;
use sbfc::control::{Adaptation, ControlInput, Controller, Sbfc, SbfcGains};
use sbfc::dynamics::{Manipulator, TwoLink};
use sbfc::sim::Simulator;
use sbfc::sim::metrics::{CostAccumulator, CostKind, Recorder};

/// The full cdc2024 closed loop — SBFC (eq. 14–24), faults on both joints (eq. 3–4, incl. a
/// healing and a superseding event), the torque limit (eq. 6–9), the disturbance (eq. 3007),
/// the two-link dynamics and RK4 — allocates nothing in `Simulator::step` over 10 000 steps
/// after set-up, with the `()` observer, a `CostAccumulator` and a pre-sized `Recorder`.
/// The first assertion proves the counter works, so a zero cannot be vacuous.
#[test]
fn simulator_step_does_not_allocate() {
    assert_counter_counts();

    let faults = vec![
        JointFaults::new(vec![
            FaultEvent {
                start: 0.1,
                end: Some(0.3),
                epsilon_max: 0.85,
                gamma: 5.0,
                t_sat: 15.0,
            },
            FaultEvent {
                start: 0.5,
                end: None,
                epsilon_max: 0.6,
                gamma: 50.0,
                t_sat: 0.0,
            },
        ])
        .unwrap(),
        fault(0.2, 50.0, -10.0),
    ];
    let plant = cdc2024_plant(faults);
    let i_min_inv = plant.robot.inverse_inertia_bound();
    let task = task(3.0);
    for adaptation in [Adaptation::Euler, Adaptation::Exact] {
        let sbfc = Sbfc::new(2, SbfcGains::CDC2024, i_min_inv, [0.1, 0.1], adaptation).unwrap();
        let mut sim = Simulator::new(&plant, &task).unwrap();

        let mut state = sim.initial_state(&sbfc).unwrap();
        let n = allocations(|| {
            for _ in 0..10_000 {
                sim.step(&sbfc, &mut state, &mut ()).unwrap();
            }
        });
        assert_eq!(n, 0, "{adaptation:?}, `()` observer");
        assert_eq!(state.k, 10_000);

        let mut cost = CostAccumulator::new(CostKind::Rms, (0, 30_000), task.dt);
        let n = allocations(|| {
            for _ in 0..10_000 {
                sim.step(&sbfc, &mut state, &mut cost).unwrap();
            }
        });
        assert_eq!(n, 0, "{adaptation:?}, CostAccumulator");
        assert!(cost.cost().is_finite());

        let mut rec = Recorder::new(2, task.dt, 10_000, sbfc.signal_info());
        let n = allocations(|| {
            for _ in 0..10_000 {
                sim.step(&sbfc, &mut state, &mut rec).unwrap();
            }
        });
        assert_eq!(n, 0, "{adaptation:?}, pre-sized Recorder");
        assert_eq!(rec.len(), 10_000);
        // The faults and the limit were active during the counted steps.
        assert!(state.q.iter().all(|q| q.is_finite()));
    }
}

/// The pieces on their own, called directly: `Sbfc::step`, `Actuators::apply`, the two-link
/// `forward_dynamics`/`inverse_dynamics`/`mass_matrix`.
#[test]
fn components_do_not_allocate() {
    let robot = TwoLink::cdc2024();
    let sbfc = case_study::sbfc(&robot);
    let act = Actuators::new(
        vec![
            JointFaults::new(vec![FaultEvent {
                start: 0.0,
                end: Some(1.0),
                epsilon_max: 0.5,
                gamma: 3.0,
                t_sat: 2.0,
            }])
            .unwrap(),
            JointFaults::healthy(),
        ],
        vec![TorqueLimit::CDC2024; 2],
    )
    .unwrap();
    let mut out = act.output();
    let mut s = sbfc.init_state();
    let (mut tc, mut qdd, mut tau, mut m) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 4]);
    let mut ws = robot.workspace();
    let n = allocations(|| {
        for k in 0..10_000 {
            let t = k as f64 * 1e-4;
            let q = [t.sin(), t.cos()];
            let qd = [0.3, -0.1];
            let zero = [0.0, 0.0];
            let x = ControlInput {
                t,
                ..common::input(1e-4, &q, &qd, &zero, &zero, &zero)
            };
            sbfc.step(&mut s, &x, &mut tc);
            act.apply(t, &tc, &mut out);
            robot.forward_dynamics(&mut ws, &q, &qd, &out.s, &mut qdd);
            robot.inverse_dynamics(&mut ws, &q, &qd, &qdd, &mut tau);
            robot.mass_matrix(&mut ws, &q, &mut m);
        }
    });
    assert_eq!(n, 0);
    assert!(tau.iter().all(|v| v.is_finite()));
}

/// With joint stops that act at every step, velocity limits, a payload picked up during the
/// counted steps and a sum of disturbances, `Simulator::step` still allocates nothing: the stop
/// log is allocated once, capped, and the loaded robot is built in `Simulator::new`.
#[test]
fn a_step_with_joint_limits_a_payload_and_a_sum_does_not_allocate() {
    use sbfc::disturbance::Disturbance;
    use sbfc::sim::{JointStops, Payload, StopLog};
    let (mut plant, task, sbfc) = common::fixtures::case_study(3.0);
    plant.disturbance = Disturbance::Sum(vec![
        Disturbance::Cdc2024,
        Disturbance::Constant(vec![0.5, -0.5]),
    ]);
    // Stops 1 mrad around the start: joint 1 rattles between them.
    plant.stops = JointStops {
        position: vec![Some((-1e-3, 1e-3)), Some((-3.0, 3.0))],
        velocity: vec![Some(0.5); 2],
    };
    plant.payload = Some(Payload {
        at: 0.5,
        mass: 1.0,
        com: [0.8, 0.0, 0.0],
    });
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut state = sim.initial_state(&sbfc).unwrap();
    let n = allocations(|| {
        for _ in 0..20_000 {
            sim.step(&sbfc, &mut state, &mut ()).unwrap();
        }
    });
    assert_eq!(n, 0);
    assert!(sim.stop_log().hits() > 0);
    assert!(sim.stop_log().events().len() <= StopLog::CAP);
    assert!(state.q[0].abs() <= 1e-3);
}
