//! The optimizer's own time per generation (cheap cost function, population 20, 8 variables):
//! the update step, acceptance and bookkeeping, without the cost of a closed-loop episode. A 2 s
//! episode takes ~2 ms, so one generation of 20 episodes ~40 ms; the optimizer's share must stay
//! far below 1 % of that.

#[path = "../tests/common/problems.rs"]
mod problems;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use problems::Sphere;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sbfc::tune::{Executor, Jaya, Optimizer, Population, Problem, SampJaya, Tlbo};

const N: usize = 20;
const D: usize = 8;

fn initial(problem: &Sphere, rng: &mut ChaCha8Rng) -> Population {
    let mut x = Vec::with_capacity(N * D);
    for _ in 0..N {
        for &(lo, hi) in problem.bounds() {
            x.push(lo + rng.random::<f64>() * (hi - lo));
        }
    }
    let cost = x.chunks_exact(D).map(|r| problem.cost(r)).collect();
    Population::new(D, x, cost)
}

fn bench_step<O: Optimizer>(c: &mut Criterion, name: &str, optimizer: O) {
    let problem = Sphere::new(D);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut population = initial(&problem, &mut rng);
    let mut state = optimizer.init_state(N);
    let mut evaluate = |batch: &[f64], cost: &mut [f64]| {
        for (c, x) in cost.iter_mut().zip(batch.chunks_exact(D)) {
            *c = problem.cost(x);
        }
    };
    c.bench_function(&format!("step/{name}/n20_d8"), |b| {
        b.iter(|| {
            let mut uniform = || rng.random::<f64>();
            optimizer.step(
                &mut state,
                &mut population,
                problem.bounds(),
                &mut uniform,
                &mut evaluate,
            );
            black_box(population.best_cost())
        })
    });
}

fn steps(c: &mut Criterion) {
    bench_step(c, "jaya", Jaya);
    bench_step(c, "samp-jaya", SampJaya);
    bench_step(c, "tlbo", Tlbo);
}

/// The whole executor (history, observers' checks, stop tests) for 100 generations, serial.
fn executor(c: &mut Criterion) {
    let problem = Sphere::new(D);
    c.bench_function("executor/jaya/n20_d8/100_generations", |b| {
        b.iter(|| {
            let r = Executor::new(&problem, Jaya)
                .population(N)
                .threads(1)
                .max_generations(100)
                .run()
                .unwrap();
            black_box(r.best_cost)
        })
    });
}

criterion_group!(benches, steps, executor);
criterion_main!(benches);
