//! Invalid settings give their errors; budgets, stop flag and start point behave as documented;
//! infinite and NaN costs are counted and never selected as best unless all are infinite.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

mod common;

use common::problems::{CostFn, Sphere};
use sbfc::tune::{
    Archive, Executor, Jaya, ObserverMode, Optimizer, Problem, Progress, SampJaya, StopReason,
    Tlbo, TuneError,
};

fn sphere(d: usize) -> Sphere {
    Sphere::new(d)
}

fn err<O: Optimizer, P: Problem>(e: Executor<'_, P, O>) -> TuneError {
    e.run().expect_err("settings should be rejected")
}

#[test]
fn invalid_bounds() {
    let run = |b: Vec<(f64, f64)>| err(Executor::new(&Sphere(b), Tlbo).max_generations(1));
    assert_eq!(run(vec![]), TuneError::EmptyBounds);
    assert!(matches!(
        run(vec![(0.0, 1.0), (0.0, f64::INFINITY)]),
        TuneError::NonFiniteBound { index: 1, .. }
    ));
    assert!(matches!(
        run(vec![(f64::NAN, 1.0)]),
        TuneError::NonFiniteBound { index: 0, .. }
    ));
    assert!(matches!(
        run(vec![(0.0, 1.0), (3.0, 2.0)]),
        TuneError::InvertedBound {
            index: 1,
            lower: 3.0,
            upper: 2.0
        }
    ));
}

#[test]
fn jaya_family_needs_positive_bounds() {
    let p = Sphere(vec![(0.5, 1.0), (0.0, 1.0)]);
    for e in [
        err(Executor::new(&p, Jaya).max_generations(1)),
        err(Executor::new(&p, SampJaya).max_generations(1)),
    ] {
        assert!(
            matches!(
                e,
                TuneError::NonPositiveBound {
                    index: 1,
                    lower: 0.0,
                    ..
                }
            ),
            "{e}"
        );
    }
    // TLBO has no sign requirement.
    assert!(Executor::new(&p, Tlbo).max_generations(1).run().is_ok());
}

#[test]
fn pinned_variable_is_allowed_and_stays_pinned() {
    let p = Archive::new(Sphere(vec![(0.5, 3.0), (2.0, 2.0)]));
    let r = Executor::new(&p, Jaya).max_generations(10).run().unwrap();
    assert_eq!(r.best_x[1], 2.0);
    assert!(p.records().iter().all(|e| e.x[1] == 2.0));
}

/// `optimizer` refuses a population below `smallest` and runs with `smallest`.
fn smallest_population<O: Optimizer + Copy>(optimizer: O, smallest: usize) {
    let p = sphere(2);
    let too_small = smallest - 1;
    let e = err(Executor::new(&p, optimizer)
        .population(too_small)
        .max_generations(1));
    assert!(
        matches!(e, TuneError::PopulationTooSmall { size, .. } if size == too_small),
        "{e}"
    );
    assert!(
        Executor::new(&p, optimizer)
            .population(smallest)
            .max_generations(1)
            .run()
            .is_ok()
    );
}

#[test]
fn population_too_small() {
    smallest_population(Jaya, 2);
    smallest_population(Tlbo, 2);
    smallest_population(SampJaya, 4);
}

#[test]
fn budgets_must_be_set_and_nonzero() {
    let p = sphere(2);
    let e = || Executor::new(&p, Jaya);
    let cases = [
        (e(), TuneError::NoBudget),
        // Target and stall alone might never end the run.
        (
            e().target_cost(0.0).stall_generations(5),
            TuneError::NoBudget,
        ),
        (
            e().max_generations(0),
            TuneError::ZeroBudget {
                budget: "generation",
            },
        ),
        (
            e().max_evaluations(0),
            TuneError::ZeroBudget {
                budget: "evaluation",
            },
        ),
        (
            e().max_time(Duration::ZERO),
            TuneError::ZeroBudget {
                budget: "wall-time",
            },
        ),
        (
            e().max_generations(5).stall_generations(0),
            TuneError::ZeroBudget { budget: "stall" },
        ),
        (
            e().population(10).max_evaluations(9),
            TuneError::EvaluationBudgetTooSmall {
                budget: 9,
                required: 10,
            },
        ),
        (e().max_generations(5).threads(0), TuneError::ZeroThreads),
    ];
    for (executor, expected) in cases {
        assert_eq!(err(executor), expected);
    }
}

#[test]
fn invalid_start_point() {
    let p = sphere(2);
    assert_eq!(
        err(Executor::new(&p, Jaya)
            .max_generations(1)
            .start_point(vec![1.0])),
        TuneError::StartPointDimension {
            len: 1,
            dimension: 2
        }
    );
    assert!(matches!(
        err(Executor::new(&p, Jaya)
            .max_generations(1)
            .start_point(vec![1.0, f64::NAN])),
        TuneError::NonFiniteStartPoint { index: 1, .. }
    ));
}

#[test]
fn start_point_is_member_zero_clamped_unless_switched_off() {
    let p = Archive::new(sphere(3));
    Executor::new(&p, Jaya)
        .population(5)
        .threads(1)
        .start_point(vec![2.0, -7.0, 9.0])
        .max_generations(1)
        .run()
        .unwrap();
    // Serial evaluation: records are in candidate order; member 0 is the clamped start point.
    assert_eq!(p.records()[0].x, vec![2.0, 0.01, 5.0]);

    let q = Archive::new(sphere(3));
    Executor::new(&q, Jaya)
        .population(5)
        .threads(1)
        .start_point(vec![2.0, -7.0, 9.0])
        .include_start_point(false)
        .max_generations(1)
        .run()
        .unwrap();
    assert!(q.records()[..5].iter().all(|e| e.x != vec![2.0, 0.01, 5.0]));
}

#[test]
fn the_start_point_is_never_beaten_by_a_worse_result() {
    // The optimum itself as the start point: the result is exactly it.
    let p = sphere(4);
    let r = Executor::new(&p, SampJaya)
        .start_point(vec![1.0; 4])
        .max_generations(20)
        .run()
        .unwrap();
    assert_eq!(r.best_cost, 0.0);
    assert_eq!(r.best_x, vec![1.0; 4]);
}

#[test]
fn evaluation_budget_stops_before_it_would_be_exceeded() {
    let p = Archive::new(sphere(2));
    // TLBO: 10 initial + 20 per generation. 75 → 10 + 3·20 = 70, a 4th would need 90.
    let r = Executor::new(&p, Tlbo)
        .population(10)
        .max_evaluations(75)
        .run()
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::MaxEvaluations);
    assert_eq!((r.generations, r.evaluations), (3, 70));
    assert_eq!(p.len(), 70);
    // Exactly enough for 3 generations also stops at 3.
    let r = Executor::new(&p, Tlbo)
        .population(10)
        .max_evaluations(70)
        .run()
        .unwrap();
    assert_eq!((r.generations, r.evaluations), (3, 70));
}

#[test]
fn generation_budget_and_history_rows() {
    let p = sphere(2);
    let r = Executor::new(&p, Jaya)
        .population(8)
        .max_generations(7)
        .run()
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::MaxGenerations);
    assert_eq!(r.generations, 7);
    assert_eq!(r.evaluations, 8 * 8);
    let gens: Vec<u64> = r.history.iter().map(|h| h.generation).collect();
    assert_eq!(gens, (0..=7).collect::<Vec<_>>());
    assert_eq!(r.history[0].evaluations, 8);
    assert_eq!(r.history.last().unwrap().best_cost, r.best_cost);
}

#[test]
fn target_cost_stops_the_run() {
    let p = sphere(2);
    let r = Executor::new(&p, Jaya)
        .max_generations(10_000)
        .target_cost(1e-4)
        .run()
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::TargetReached);
    assert!(r.best_cost <= 1e-4);
    let before = &r.history[r.history.len() - 2];
    assert!(
        before.best_cost > 1e-4,
        "it stopped at the first generation reaching the target"
    );
}

#[test]
fn stall_stops_the_run() {
    // A flat cost never improves: stop after exactly `stall` generations.
    let p = CostFn(vec![(1.0, 2.0)], |_: &[f64]| 1.0);
    let r = Executor::new(&p, SampJaya)
        .max_generations(100)
        .stall_generations(6)
        .run()
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::Stalled);
    assert_eq!(r.generations, 6);
}

#[test]
fn wall_time_stops_the_run() {
    let slow = |x: &[f64]| {
        std::thread::sleep(Duration::from_millis(1));
        x[0]
    };
    let p = CostFn(vec![(1.0, 2.0)], slow);
    let r = Executor::new(&p, Jaya)
        .population(4)
        .threads(1)
        .max_time(Duration::from_millis(30))
        .run()
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::MaxTime);
    assert!(r.generations < 30, "{}", r.generations);
}

#[test]
fn stop_flag_interrupts_between_generations() {
    let p = sphere(2);
    let flag = AtomicBool::new(false);
    // Raise the flag from an observer after generation 4: the run ends after generation 4.
    let r = Executor::new(&p, Jaya)
        .max_generations(1000)
        .stop_flag(&flag)
        .observer(
            |pr: &Progress<'_>| {
                if pr.record.generation == 4 {
                    flag.store(true, Ordering::Relaxed)
                }
            },
            ObserverMode::Always,
        )
        .run()
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::Interrupted);
    assert_eq!(r.generations, 4);
}

/// `+∞` where `x0 > 1.5`, NaN where `x1 > 1.5`.
fn diverging(bounds: Vec<(f64, f64)>) -> CostFn<impl Fn(&[f64]) -> f64 + Sync> {
    CostFn(bounds, |x: &[f64]| {
        if x[0] > 1.5 {
            f64::INFINITY
        } else if x[1] > 1.5 {
            f64::NAN
        } else {
            x[0] + x[1]
        }
    })
}

#[test]
fn infinite_and_nan_costs_are_counted_and_never_best() {
    for seed in 0..5 {
        let p = Archive::new(diverging(vec![(0.1, 2.0), (0.1, 2.0)]));
        let r = Executor::new(&p, Jaya)
            .seed(seed)
            .population(10)
            .max_generations(30)
            .run()
            .unwrap();
        let records = p.records();
        let diverged = records.iter().filter(|e| !e.cost.is_finite()).count() as u64;
        assert!(diverged > 0);
        assert_eq!(r.diverged, diverged);
        assert_eq!(r.history.last().unwrap().diverged, diverged);
        assert!(r.best_cost.is_finite());
        assert!(r.best_x[0] <= 1.5 && r.best_x[1] <= 1.5);
        let h0 = &r.history[0];
        if h0.infinite > 0 {
            assert_eq!(h0.worst_cost, f64::INFINITY);
            assert!(h0.mean_cost.is_finite(), "mean over the finite costs");
        }
    }
}

#[test]
fn all_infinite_is_reported_not_a_crash() {
    let p = diverging(vec![(1.6, 2.0), (0.1, 2.0)]);
    let r = Executor::new(&p, Tlbo)
        .population(6)
        .max_generations(3)
        .run()
        .unwrap();
    assert_eq!(r.best_cost, f64::INFINITY);
    assert_eq!(r.diverged, r.evaluations);
    assert_eq!(r.history[3].infinite, 6);
    assert_eq!(r.history[3].mean_cost, f64::INFINITY);
}

#[test]
fn a_nan_start_point_is_not_kept_as_best() {
    // Member 0 (the start point) costs NaN (or +∞): it must count as +∞, not stick as "best".
    let p = diverging(vec![(0.1, 2.0), (0.1, 2.0)]);
    for start in [vec![1.0, 1.9], vec![1.9, 1.0]] {
        let r = Executor::new(&p, Jaya)
            .start_point(start.clone())
            .max_generations(5)
            .run()
            .unwrap();
        assert!(r.history[0].best_cost.is_finite());
        assert_ne!(r.history[0].best_x, start);
        assert!(r.history[0].diverged >= 1);
        assert!(r.best_cost.is_finite());
    }
}
