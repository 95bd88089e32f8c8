//! The hot loop: one 10 kHz closed-loop step of the `cdc2024` case study (SBFC, faults, limits,
//! disturbance, RK4) and a whole 30 s run. Goal: ≤ 100 ns per step.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::control::{Adaptation, Sbfc, SbfcGains};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{Manipulator, TwoLink};
use sbfc::reference::{Omega, Reference};
use sbfc::sim::metrics::{CostAccumulator, CostKind};
use sbfc::sim::{Plant, Simulator, StateBound, Task};

fn cdc2024() -> (Plant<TwoLink>, Task, Sbfc) {
    let robot = TwoLink::cdc2024();
    let i_min_inv = robot.inverse_inertia_bound();
    let fault = |start, gamma, t_sat| {
        JointFaults::new(vec![FaultEvent {
            start,
            end: None,
            epsilon_max: 0.85,
            gamma,
            t_sat,
        }])
        .unwrap()
    };
    let plant = Plant {
        actuators: Actuators::new(
            vec![fault(10.0, 0.5, 15.0), fault(15.0, 50.0, -10.0)],
            vec![TorqueLimit::CDC2024; 2],
        )
        .unwrap(),
        robot,
        disturbance: Disturbance::Cdc2024,
        entry: Entry::Torque,
    };
    let task = Task {
        reference: Reference::cdc2024(Omega::PiOver4),
        q0: vec![0.0; 2],
        qd0: vec![0.0; 2],
        dt: 1e-4,
        duration: 30.0,
        control_every: 1,
        bound: StateBound::default(),
    };
    let sbfc = Sbfc::new(
        2,
        SbfcGains::CDC2024,
        i_min_inv,
        [0.1, 0.1],
        Adaptation::Euler,
    )
    .unwrap();
    (plant, task, sbfc)
}

fn closed_loop(c: &mut Criterion) {
    let (plant, task, sbfc) = cdc2024();
    let mut sim = Simulator::new(&plant, &task).unwrap();

    // One step, from a state inside the run (the loop wraps around after 30 s of steps).
    let mut state = sim.initial_state(&sbfc).unwrap();
    c.bench_function("cdc2024 closed-loop step", |b| {
        b.iter(|| {
            if state.k >= task.steps() {
                state = sim.initial_state(&sbfc).unwrap();
            }
            let _ = sim.step(&sbfc, &mut state, &mut ());
            black_box(&state.q);
        })
    });

    let mut group = c.benchmark_group("cdc2024 30 s run");
    group.sample_size(10);
    group.bench_function("SBFC, 300 000 steps, cost observer", |b| {
        b.iter(|| {
            let mut cost = CostAccumulator::new(CostKind::Rms, (0, 100_000), task.dt);
            sim.run(&sbfc, &mut cost).unwrap();
            black_box(cost.cost())
        })
    });
    group.finish();
}

criterion_group!(benches, closed_loop);
criterion_main!(benches);
