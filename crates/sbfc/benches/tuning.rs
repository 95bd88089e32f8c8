//! Tuning throughput: evaluations per second of a 2 s `cdc2024` episode, the speed-up of
//! parallel evaluation (1 vs 2 threads), and one online look-ahead update with the defaults
//! (41 rollouts of 2 s from a snapshot, against the 0.2 s it has before the next update).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sbfc::autotune::{Episode, OnlineSettings, OnlineStrategy, OnlineTuner};
use sbfc::case_study;
use sbfc::control::{Sbfc, Tunable};
use sbfc::dynamics::TwoLink;
use sbfc::reference::Omega;
use sbfc::sim::metrics::CostKind;
use sbfc::sim::{Plant, Task};
use sbfc::tune::{Executor, Jaya, Problem};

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
    let plant = case_study::plant(case_study::FAULT_ONSETS);
    let sbfc = case_study::sbfc(&plant.robot);
    (plant, case_study::task(Omega::PiOver4, 2.0), sbfc)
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
    // One look-ahead update: a 0.2 s task is one update at t = 0 and 2000 real steps.
    let short = Task {
        duration: 0.2,
        ..task.clone()
    };
    let mut online = OnlineSettings::new(OnlineStrategy::lookahead(), BOUNDS.to_vec());
    online.stall = None;
    for threads in [1, 2] {
        group.bench_function(
            format!("one look-ahead update (41 rollouts × 2 s), {threads} thread(s)"),
            |b| {
                b.iter(|| {
                    OnlineTuner::new(&plant, &short, &sbfc, &online)
                        .threads(threads)
                        .run(&mut ())
                        .unwrap()
                        .rollouts
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, tuning);
criterion_main!(benches);
