//! Known optima from seed 0, within stated budgets, and "every candidate ever evaluated is
//! inside the bounds".
//!
//! The functions are shifted so that their optimum lies inside positive bounds (JAYA's
//! Remark 3): the sphere `Σ (x_j − 1)²` on `[0.01, 5]^d`, optimum 0 at `(1, …, 1)`; Rosenbrock
//! `(1 − x)² + 100 (y − x²)²` on `[0.01, 3]²`, optimum 0 at `(1, 1)`.

mod common;

use common::problems::{Rosenbrock, Sphere};
use proptest::prelude::*;
use sbfc::tune::{Archive, Executor, Jaya, Optimizer, Problem, SampJaya, Tlbo, TuneResult};

const SPHERE_DIM: usize = 4;
const POPULATION: usize = 20;
/// Evaluation budgets, the same for every algorithm (TLBO spends 2 per learner and
/// generation, JAYA 1: equal evaluation budgets, docs/tuning.md "TLBO"). From seed 0 the sphere
/// reaches 1e-8 after ~1.6k (JAYA), ~5.8k (SAMP-JAYA), ~1.5k (TLBO) evaluations; Rosenbrock
/// reaches cost 1e-7 after ~5.3k, ~5.5k, ~4.7k.
const SPHERE_EVALUATIONS: u64 = 10_000;
const ROSENBROCK_EVALUATIONS: u64 = 20_000;

fn run<O: Optimizer, P: Problem>(
    problem: &P,
    optimizer: O,
    evaluations: u64,
) -> TuneResult<O::State> {
    Executor::new(problem, optimizer)
        .population(POPULATION)
        .seed(0)
        .max_evaluations(evaluations)
        .run()
        .unwrap()
}

fn sphere_optimum<O: Optimizer>(optimizer: O) {
    let problem = Sphere::new(SPHERE_DIM);
    let r = run(&problem, optimizer, SPHERE_EVALUATIONS);
    assert!(r.evaluations <= SPHERE_EVALUATIONS);
    assert!(
        r.best_cost <= 1e-8,
        "best cost {:e} at {:?}",
        r.best_cost,
        r.best_x
    );
    assert_eq!(r.best_cost, problem.cost(&r.best_x));
}

fn rosenbrock_optimum<O: Optimizer>(optimizer: O) {
    let problem = Rosenbrock([(0.01, 3.0); 2]);
    let r = run(&problem, optimizer, ROSENBROCK_EVALUATIONS);
    assert!(r.evaluations <= ROSENBROCK_EVALUATIONS);
    let err = r.best_x.iter().map(|v| (v - 1.0).abs()).fold(0.0, f64::max);
    assert!(err <= 1e-3, "‖x − (1,1)‖∞ = {err:e} at {:?}", r.best_x);
}

#[test]
fn jaya_sphere() {
    sphere_optimum(Jaya);
}

#[test]
fn samp_jaya_sphere() {
    sphere_optimum(SampJaya);
}

#[test]
fn tlbo_sphere() {
    sphere_optimum(Tlbo);
}

#[test]
fn jaya_rosenbrock() {
    rosenbrock_optimum(Jaya);
}

#[test]
fn samp_jaya_rosenbrock() {
    rosenbrock_optimum(SampJaya);
}

#[test]
fn tlbo_rosenbrock() {
    rosenbrock_optimum(Tlbo);
}

/// The best cost never increases from one generation to the next (greedy acceptance).
#[test]
fn best_cost_is_monotone() {
    let problem = Rosenbrock([(0.01, 3.0); 2]);
    let r = run(&problem, SampJaya, 4_000);
    assert_eq!(r.history.len() as u64, r.generations + 1);
    for w in r.history.windows(2) {
        assert!(w[1].best_cost <= w[0].best_cost);
        assert!(w[1].evaluations == w[0].evaluations + POPULATION as u64);
    }
}

fn all_inside<O: Optimizer>(optimizer: O, seed: u64, bounds: Vec<(f64, f64)>, start: Vec<f64>) {
    let archive = Archive::new(Sphere(bounds.clone()));
    let r = Executor::new(&archive, optimizer)
        .population(6)
        .seed(seed)
        .start_point(start)
        .max_generations(15)
        .threads(1)
        .run()
        .unwrap();
    let records = archive.records();
    assert_eq!(records.len() as u64, r.evaluations);
    for e in &records {
        for (v, &(lo, hi)) in e.x.iter().zip(&bounds) {
            assert!(lo <= *v && *v <= hi, "{v} outside [{lo}, {hi}]");
        }
    }
}

/// Positive bounds (JAYA needs them), some of them pinned (`lower == upper`), and a start point
/// that may lie outside (it is clamped).
fn positive_bounds() -> impl Strategy<Value = (Vec<(f64, f64)>, Vec<f64>)> {
    prop::collection::vec(
        (1e-3..100.0f64, 0.0..100.0f64, prop::bool::weighted(0.1)),
        1..5,
    )
    .prop_flat_map(|spec| {
        let bounds: Vec<(f64, f64)> = spec
            .iter()
            .map(|&(lo, w, pinned)| (lo, if pinned { lo } else { lo + w }))
            .collect();
        let n = bounds.len();
        (Just(bounds), prop::collection::vec(-50.0..250.0f64, n))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn jaya_candidates_stay_in_bounds(seed in any::<u64>(), (b, s) in positive_bounds()) {
        all_inside(Jaya, seed, b, s);
    }

    #[test]
    fn samp_jaya_candidates_stay_in_bounds(seed in any::<u64>(), (b, s) in positive_bounds()) {
        all_inside(SampJaya, seed, b, s);
    }

    #[test]
    fn tlbo_candidates_stay_in_bounds(
        seed in any::<u64>(),
        (b, s) in positive_bounds(),
        shift in -200.0..0.0f64,
    ) {
        // TLBO accepts bounds of any sign.
        let b: Vec<_> = b.iter().map(|&(lo, hi)| (lo + shift, hi + shift)).collect();
        all_inside(Tlbo, seed, b, s);
    }
}
