//! Reproducibility: the same seed gives the same history with 1 and 2 threads; a run resumed
//! from a checkpoint (serialised to JSON and back) ends bit-identical to the uninterrupted run.

mod common;

use std::cell::RefCell;

use common::problems::{CostFn, rosenbrock};
use sbfc::tune::{
    Algorithm, AlgorithmState, Checkpoint, Executor, GenerationRecord, Jaya, ObserverMode,
    Optimizer, Problem, Progress, SampJaya, StopReason, Tlbo, TuneError, TuneResult,
};

const BOUNDS: [(f64, f64); 2] = [(0.01, 3.0), (0.01, 3.0)];

/// Rosenbrock with a "diverged" region (cost +∞ for x0 + x1 > 3.5, NaN for x0 > 2.5), so that
/// infinite costs flow through histories and checkpoints too.
fn rough_cost(x: &[f64]) -> f64 {
    if x[0] > 2.5 {
        f64::NAN
    } else if x[0] + x[1] > 3.5 {
        f64::INFINITY
    } else {
        rosenbrock(x)
    }
}

/// [`rough_cost`] on [`BOUNDS`].
fn rough() -> CostFn<fn(&[f64]) -> f64> {
    CostFn(BOUNDS.to_vec(), rough_cost)
}

fn executor<P: Problem, O: Optimizer>(problem: &P, optimizer: O) -> Executor<'_, P, O> {
    Executor::new(problem, optimizer)
        .population(12)
        .seed(7)
        .start_point(vec![2.0, 0.5])
        .max_generations(60)
}

/// Bit-level equality of two histories (f64 `==` would let 0.0 == −0.0 through).
fn assert_same_history(a: &[GenerationRecord], b: &[GenerationRecord]) {
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(b) {
        assert_eq!(ra, rb);
        assert_eq!(ra.best_cost.to_bits(), rb.best_cost.to_bits());
        assert_eq!(ra.mean_cost.to_bits(), rb.mean_cost.to_bits());
        let bits = |r: &GenerationRecord| r.best_x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(ra), bits(rb));
    }
}

fn assert_same_result<S: PartialEq + std::fmt::Debug>(a: &TuneResult<S>, b: &TuneResult<S>) {
    assert_same_history(&a.history, &b.history);
    assert_eq!(
        a.checkpoint, b.checkpoint,
        "population, state, RNG and counters"
    );
    assert_eq!(a.best_x, b.best_x);
    assert_eq!(a.best_cost.to_bits(), b.best_cost.to_bits());
    assert_eq!(a.evaluations, b.evaluations);
    assert_eq!(a.diverged, b.diverged);
    assert_eq!(a.stop_reason, b.stop_reason);
}

fn threads_do_not_matter<O: Optimizer + Clone>(optimizer: O) {
    let problem = rough();
    let one = executor(&problem, optimizer.clone())
        .threads(1)
        .run()
        .unwrap();
    let two = executor(&problem, optimizer.clone())
        .threads(2)
        .run()
        .unwrap();
    let global = executor(&problem, optimizer).run().unwrap();
    assert_same_result(&one, &two);
    assert_same_result(&one, &global);
    assert!(
        one.diverged > 0,
        "the test should exercise diverged candidates"
    );
}

#[test]
fn jaya_same_history_with_1_and_2_threads() {
    threads_do_not_matter(Jaya);
}

#[test]
fn samp_jaya_same_history_with_1_and_2_threads() {
    threads_do_not_matter(SampJaya);
}

#[test]
fn tlbo_same_history_with_1_and_2_threads() {
    threads_do_not_matter(Tlbo);
}

#[test]
fn different_seeds_give_different_runs() {
    let problem = rough();
    let a = executor(&problem, Jaya).run().unwrap();
    let b = executor(&problem, Jaya).seed(8).run().unwrap();
    assert_ne!(a.history, b.history);
}

/// Emit a checkpoint every 7 generations, take the one of generation 21 through JSON, resume
/// it (with 2 threads) and compare with the uninterrupted run.
fn resume_is_bit_identical<O: Optimizer + Clone>(optimizer: O) {
    let problem = rough();
    let saved: RefCell<Vec<String>> = RefCell::new(Vec::new());
    let full = executor(&problem, optimizer.clone())
        .threads(1)
        .checkpoint_every(7, |cp: &Checkpoint<O::State>| {
            saved.borrow_mut().push(serde_json::to_string(cp).unwrap())
        })
        .run()
        .unwrap();
    assert_eq!(full.generations, 60);
    let saved = saved.into_inner();
    assert_eq!(saved.len(), 9, "generations 0, 7, …, 56");

    for json in [&saved[0], &saved[3], &saved[8]] {
        let cp: Checkpoint<O::State> = serde_json::from_str(json).unwrap();
        let resumed = executor(&problem, optimizer.clone())
            .threads(2)
            .seed(12345) // ignored: the RNG comes from the checkpoint
            .resume(cp)
            .unwrap();
        assert_same_result(&full, &resumed);
    }

    // A finished run continues: 30 generations, then resume its final state to 60.
    let half = executor(&problem, optimizer.clone())
        .max_generations(30)
        .run()
        .unwrap();
    assert_eq!(half.stop_reason, StopReason::MaxGenerations);
    let json = serde_json::to_string(&half.checkpoint).unwrap();
    let continued = executor(&problem, optimizer)
        .resume(serde_json::from_str(&json).unwrap())
        .unwrap();
    assert_same_result(&full, &continued);
}

#[test]
fn jaya_resume_is_bit_identical() {
    resume_is_bit_identical(Jaya);
}

#[test]
fn samp_jaya_resume_is_bit_identical() {
    resume_is_bit_identical(SampJaya);
}

#[test]
fn tlbo_resume_is_bit_identical() {
    resume_is_bit_identical(Tlbo);
}

#[test]
fn checkpoint_json_keeps_infinite_costs_and_exact_floats() {
    let problem = rough();
    let r = executor(&problem, SampJaya)
        .max_generations(1)
        .run()
        .unwrap();
    assert!(
        r.checkpoint
            .population
            .costs()
            .iter()
            .any(|c| c.is_infinite())
    );
    let json = serde_json::to_string(&r.checkpoint).unwrap();
    let back: Checkpoint<_> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r.checkpoint);
    let bits = |p: &[f64]| p.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(back.population.positions()),
        bits(r.checkpoint.population.positions())
    );
}

#[test]
fn observers_fire_by_mode() {
    let problem = rough();
    let every: RefCell<Vec<u64>> = RefCell::new(Vec::new());
    let always: RefCell<Vec<u64>> = RefCell::new(Vec::new());
    let best: RefCell<Vec<(u64, f64)>> = RefCell::new(Vec::new());
    let r = executor(&problem, Jaya)
        .observer(
            |p: &Progress<'_>| every.borrow_mut().push(p.record.generation),
            ObserverMode::Every(10),
        )
        .observer(
            |p: &Progress<'_>| always.borrow_mut().push(p.record.generation),
            ObserverMode::Always,
        )
        .observer(
            |p: &Progress<'_>| {
                best.borrow_mut()
                    .push((p.record.generation, p.record.best_cost))
            },
            ObserverMode::NewBest,
        )
        .observer((), ObserverMode::Always)
        .run()
        .unwrap();
    assert_eq!(every.into_inner(), vec![0, 10, 20, 30, 40, 50, 60]);
    assert_eq!(always.into_inner(), (0..=60).collect::<Vec<_>>());
    // NewBest: generation 0, then exactly the generations whose best strictly dropped.
    let expected: Vec<(u64, f64)> = std::iter::once(&r.history[0])
        .chain(
            r.history
                .windows(2)
                .filter(|w| w[1].best_cost < w[0].best_cost)
                .map(|w| &w[1]),
        )
        .map(|h| (h.generation, h.best_cost))
        .collect();
    let best = best.into_inner();
    assert!(best.len() >= 2, "generation 0 and at least one improvement");
    assert_eq!(best, expected);
}

#[test]
fn algorithm_enum_runs_exactly_like_the_concrete_optimizers() {
    let problem = rough();
    let a = executor(&problem, SampJaya).run().unwrap();
    let b = executor(&problem, Algorithm::SampJaya).run().unwrap();
    assert_same_history(&a.history, &b.history);
    assert_eq!(
        b.checkpoint.state,
        AlgorithmState::SampJaya(a.checkpoint.state)
    );
    let a = executor(&problem, Tlbo).run().unwrap();
    let b = executor(&problem, Algorithm::Tlbo).run().unwrap();
    assert_same_history(&a.history, &b.history);
    let a = executor(&problem, Jaya).run().unwrap();
    let b = executor(&problem, "jaya".parse::<Algorithm>().unwrap())
        .run()
        .unwrap();
    assert_same_history(&a.history, &b.history);
}

#[test]
fn mismatched_checkpoints_are_rejected() {
    let problem = rough();
    let jaya = executor(&problem, Jaya).max_generations(2).run().unwrap();
    let mismatch = |e: TuneError, what: &str| {
        assert!(
            matches!(e, TuneError::CheckpointMismatch { field, .. } if field == what),
            "{e}"
        )
    };
    // Same state type (), other algorithm.
    let e = executor(&problem, Tlbo)
        .resume(jaya.checkpoint.clone())
        .unwrap_err();
    mismatch(e, "algorithm");
    // Other dimension.
    let wide = CostFn(vec![(0.01, 3.0); 3], |x: &[f64]| x.iter().sum());
    let e = Executor::new(&wide, Jaya)
        .max_generations(5)
        .resume(jaya.checkpoint.clone())
        .unwrap_err();
    mismatch(e, "dimension");
    // Right name, wrong state.
    let samp = executor(&problem, Algorithm::SampJaya)
        .max_generations(2)
        .run()
        .unwrap();
    let mut cp = samp.checkpoint;
    cp.state = AlgorithmState::Tlbo;
    let e = executor(&problem, Algorithm::SampJaya)
        .resume(cp)
        .unwrap_err();
    mismatch(e, "optimizer state");
}

/// The stall counter is part of the checkpoint: resuming in the middle of a stall stops at the
/// same generation as the uninterrupted run.
#[test]
fn resume_in_the_middle_of_a_stall() {
    let problem = rough();
    let saved: RefCell<Vec<Checkpoint<()>>> = RefCell::new(Vec::new());
    let full = executor(&problem, Jaya)
        .stall_generations(5)
        .checkpoint_every(1, |cp: &Checkpoint<()>| saved.borrow_mut().push(cp.clone()))
        .run()
        .unwrap();
    assert_eq!(full.stop_reason, StopReason::Stalled);
    let saved = saved.into_inner();
    let mid = saved
        .iter()
        .find(|cp| cp.stall >= 2)
        .expect("a checkpoint inside a stall")
        .clone();
    let resumed = executor(&problem, Jaya)
        .stall_generations(5)
        .resume(mid)
        .unwrap();
    assert_same_result(&full, &resumed);
}

/// The executor's documented random-number order, end to end: `seed_from_u64(seed)`; member 0
/// = the clamped start point; members 1.. uniform, candidate by candidate, variable by
/// variable; then the optimizer's draws on the same stream.
#[test]
fn executor_random_number_order() {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use sbfc::tune::{Archive, Population};

    let problem = Archive::new(rough());
    let r = executor(&problem, Jaya)
        .threads(1)
        .max_generations(1)
        .run()
        .unwrap();

    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut x = vec![2.0, 0.5];
    for _ in 1..12 {
        for &(lo, hi) in &BOUNDS {
            x.push(lo + rng.random::<f64>() * (hi - lo));
        }
    }
    let clean = |c: f64| if c.is_nan() { f64::INFINITY } else { c };
    let cost: Vec<f64> = x
        .chunks(2)
        .map(|m| clean(problem.inner().cost(m)))
        .collect();
    let records = problem.records();
    let initial: Vec<f64> = records[..12].iter().flat_map(|e| e.x.clone()).collect();
    assert_eq!(initial, x);

    let mut pop = Population::new(2, x, cost);
    Jaya.step(
        &mut (),
        &mut pop,
        &BOUNDS,
        &mut || rng.random::<f64>(),
        &mut |batch: &[f64], c: &mut [f64]| {
            for (ci, m) in c.iter_mut().zip(batch.chunks(2)) {
                *ci = clean(problem.inner().cost(m));
            }
        },
    );
    assert_eq!(&pop, &r.checkpoint.population);
    assert_eq!(rng, r.checkpoint.rng);
}

/// A stop flag raised by the `k`-th evaluation (counting from 1), in the middle of a
/// generation, as a Ctrl-C would.
struct StopAt<'a> {
    flag: &'a std::sync::atomic::AtomicBool,
    k: usize,
    count: std::sync::atomic::AtomicUsize,
}

impl Problem for StopAt<'_> {
    fn bounds(&self) -> &[(f64, f64)] {
        &BOUNDS
    }
    fn cost(&self, x: &[f64]) -> f64 {
        use std::sync::atomic::Ordering;
        if self.count.fetch_add(1, Ordering::SeqCst) + 1 == self.k {
            self.flag.store(true, Ordering::SeqCst);
        }
        rough_cost(x)
    }
}

fn a_stop_inside_a_generation_keeps_the_last_whole_one<O: Optimizer + Clone>(optimizer: O) {
    use std::sync::atomic::{AtomicBool, AtomicUsize};
    let full = executor(&rough(), optimizer.clone())
        .threads(1)
        .run()
        .unwrap();
    // Generation 0 is 12 evaluations; the 40th is inside a later generation.
    let flag = AtomicBool::new(false);
    let stopping = StopAt {
        flag: &flag,
        k: 40,
        count: AtomicUsize::new(0),
    };
    let cut = executor(&stopping, optimizer.clone())
        .threads(1)
        .stop_flag(&flag)
        .run()
        .unwrap();
    assert_eq!(cut.stop_reason, StopReason::Interrupted);
    // The evaluations stop at once: none after the flag.
    assert_eq!(stopping.count.load(std::sync::atomic::Ordering::SeqCst), 40);
    let g = cut.generations as usize;
    assert!((1..60).contains(&g));
    assert_same_history(&cut.history, &full.history[..=g]);
    assert!(
        cut.evaluations < 40,
        "the cut generation's evaluations are not counted"
    );
    let resumed = executor(&rough(), optimizer)
        .threads(2)
        .resume(cut.checkpoint)
        .unwrap();
    assert_same_result(&full, &resumed);
}

#[test]
fn ctrl_c_during_a_long_generation_stops_at_once_and_resumes_bit_identical() {
    a_stop_inside_a_generation_keeps_the_last_whole_one(Jaya);
    a_stop_inside_a_generation_keeps_the_last_whole_one(Tlbo);
    a_stop_inside_a_generation_keeps_the_last_whole_one(SampJaya);
}

#[test]
fn ctrl_c_during_the_initial_population_keeps_nothing() {
    use std::sync::atomic::{AtomicBool, AtomicUsize};
    let flag = AtomicBool::new(false);
    let stopping = StopAt {
        flag: &flag,
        k: 5,
        count: AtomicUsize::new(0),
    };
    let e = executor(&stopping, Jaya)
        .threads(1)
        .stop_flag(&flag)
        .run()
        .unwrap_err();
    assert!(matches!(e, TuneError::Interrupted), "{e}");
    assert_eq!(stopping.count.load(std::sync::atomic::Ordering::SeqCst), 5);
}
