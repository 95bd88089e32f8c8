//! Episodic tuning throughput: evaluations per second of a 2 s `cdc2024` episode, the speed-up
//! of parallel evaluation (1 vs 2 threads), and the optimizer's own time per generation.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::control::{Adaptation, Sbfc, SbfcGains, Tunable};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{Manipulator, TwoLink};
use sbfc::reference::{Omega, Reference};
use sbfc::sim::metrics::CostKind;
use sbfc::sim::{Plant, StateBound, Task};
use sbfc::tune::{Episode, Executor, Jaya, Problem};

const BOUNDS: [(f64, f64); 8] = [
    (1.0, 200.0),
    (1.0, 200.0),
    (0.01, 10.0),
    (0.01, 10.0),
    (0.1, 20.0),
    (0.1, 20.0),
    (0.1, 10.0),
    (0.1, 10.0),
];

fn setup() -> (Plant<TwoLink>, Task, Sbfc) {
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
        duration: 2.0,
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

fn tuning(c: &mut Criterion) {
    let (plant, task, sbfc) = setup();
    let problem = Episode::new(
        &plant,
        &task,
        &sbfc,
        BOUNDS.to_vec(),
        CostKind::Rms,
        (0.0, 2.0),
    );
    let gains = sbfc.gain_vector();

    let mut group = c.benchmark_group("tuning");
    group.sample_size(10);
    group.bench_function("one 2 s cdc2024 episode (20 000 steps)", |b| {
        b.iter(|| black_box(problem.cost(black_box(&gains))))
    });
    // Initial population + 1 generation of JAYA = 40 episodes.
    for threads in [1, 2] {
        group.bench_function(
            format!("40 episodes (JAYA, population 20), {threads} thread(s)"),
            |b| {
                b.iter(|| {
                    Executor::new(&problem, Jaya)
                        .population(20)
                        .seed(0)
                        .start_point(gains.clone())
                        .threads(threads)
                        .max_generations(1)
                        .run()
                        .unwrap()
                        .best_cost
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, tuning);
criterion_main!(benches);
