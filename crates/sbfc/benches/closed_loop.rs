//! The hot loop: one 10 kHz closed-loop step of the `cdc2024` case study (SBFC, faults, limits,
//! disturbance, RK4) and a whole 30 s run. Goal: ≤ 100 ns per step.

#[path = "../tests/common/fixtures.rs"]
mod fixtures;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use sbfc::sim::Simulator;
use sbfc::sim::metrics::{CostAccumulator, CostKind};

fn closed_loop(c: &mut Criterion) {
    let (plant, task, sbfc) = fixtures::case_study(30.0);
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
