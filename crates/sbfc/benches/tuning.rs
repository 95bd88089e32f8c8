//! Tuning throughput: evaluations per second of a 2 s `cdc2024` episode, scalar and batched
//! (docs/batch.md: a chunk of candidates in lock-step on the batched simulator), the speed-up
//! of parallel evaluation (1 vs 2 threads), and one online look-ahead update with the defaults
//! (41 rollouts of 2 s from a snapshot, against the 0.2 s it has before the next update).
//! Criterion's throughput (`elem/s`) is evaluations per second. The single episode and the
//! batched chunk report the fastest iteration (`iter_custom`), scalar and batched alike: on a
//! shared machine the mean mostly measures the other processes.
//!
//! Run: `cargo bench -p sbfc --bench tuning`.

#[path = "../tests/common/fixtures.rs"]
mod fixtures;

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sbfc::autotune::{Episode, OnlineSettings, OnlineStrategy, OnlineTuner};
use sbfc::control::{Gains, SbfcGains, Tunable};
use sbfc::sim::Task;
use sbfc::sim::metrics::CostKind;
use sbfc::tune::{Executor, Jaya, Problem};

/// `iters` × the fastest of `iters` timed calls of `f`.
fn fastest(iters: u64, mut f: impl FnMut()) -> Duration {
    let mut best = Duration::MAX;
    for _ in 0..iters {
        let start = Instant::now();
        f();
        best = best.min(start.elapsed());
    }
    best * iters as u32
}

fn tuning(c: &mut Criterion) {
    // The default search box of `sbfc tune`.
    let bounds = SbfcGains::default_bounds();
    let (plant, task, sbfc) = fixtures::case_study(2.0);
    let problem = Episode::new(
        &plant,
        &task,
        &sbfc,
        bounds.clone(),
        CostKind::Rms,
        (0.0, 2.0),
    );
    let batched = Episode::new(
        &plant,
        &task,
        &sbfc,
        bounds.clone(),
        CostKind::Rms,
        (0.0, 2.0),
    )
    .batched();
    let gains = sbfc.gain_vector();

    let mut group = c.benchmark_group("tuning");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1));
    group.bench_function("one 2 s cdc2024 episode (20 000 steps)", |b| {
        b.iter_custom(|iters| {
            fastest(iters, || {
                black_box(problem.cost(black_box(&gains)));
            })
        })
    });
    // One chunk of the batched simulator: as many episodes as lanes.
    let chunk = batched.batch_size();
    let xs: Vec<f64> = (0..chunk)
        .flat_map(|i| gains.iter().map(move |g| g * (1.0 + 0.01 * i as f64)))
        .collect();
    let mut costs = vec![0.0; chunk];
    group.throughput(Throughput::Elements(chunk as u64));
    group.bench_function(format!("{chunk} 2 s cdc2024 episodes batched"), |b| {
        b.iter_custom(|iters| {
            fastest(iters, || {
                batched.cost_batch(black_box(&xs), &mut costs);
                black_box(&costs);
            })
        })
    });
    // Initial population + 1 generation of JAYA = 2 × population episodes: 20 (the paper's
    // scale; a generation is not a multiple of the lanes) and 64 (whole chunks on each thread).
    for population in [20, 64] {
        group.throughput(Throughput::Elements(2 * population as u64));
        for (kind, p) in [("scalar", &problem), ("batched", &batched)] {
            for threads in [1, 2] {
                let name = format!(
                    "{} episodes (JAYA, population {population}), {kind}, {threads} thread(s)",
                    2 * population
                );
                group.bench_function(name, |b| {
                    b.iter(|| {
                        Executor::new(p, Jaya)
                            .population(population)
                            .seed(0)
                            .start_point(gains.clone())
                            .threads(threads)
                            .max_generations(1)
                            .run()
                            .unwrap()
                            .best_cost
                    })
                });
            }
        }
    }
    group.throughput(Throughput::Elements(1));
    // One look-ahead update: a 0.2 s task is one update at t = 0 and 2000 real steps.
    let short = Task {
        duration: 0.2,
        ..task.clone()
    };
    let mut online = OnlineSettings::new(OnlineStrategy::lookahead(), bounds);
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
