//! One generation of each algorithm computed by hand from a fixed sequence of random numbers.
//!
//! The expected candidates are written out as explicit arithmetic, in the same operation order
//! as the formulas of docs/tuning.md, so the comparison is exact (`assert_eq!` on `f64`).

use sbfc::tune::{Jaya, Optimizer, Population, SampJaya, SampJayaState, Tlbo};

/// A uniform source replaying `values` in order; panics if asked for more.
struct Replay<'a> {
    values: &'a [f64],
    used: usize,
}

impl<'a> Replay<'a> {
    fn new(values: &'a [f64]) -> Self {
        Self { values, used: 0 }
    }
    fn next(&mut self) -> f64 {
        let v = *self
            .values
            .get(self.used)
            .expect("the optimizer drew more random numbers than expected");
        self.used += 1;
        v
    }
}

/// Runs `step` with `values` as the random numbers and `cost` as the cost function; returns the
/// batches handed to the evaluator.
fn step_with<O: Optimizer>(
    optimizer: &O,
    state: &mut O::State,
    population: &mut Population,
    bounds: &[(f64, f64)],
    values: &[f64],
    cost: impl Fn(&[f64]) -> f64,
) -> Vec<Vec<f64>> {
    let d = bounds.len();
    let mut replay = Replay::new(values);
    let mut batches = Vec::new();
    optimizer.step(
        state,
        population,
        bounds,
        &mut || replay.next(),
        &mut |batch: &[f64], c: &mut [f64]| {
            batches.push(batch.to_vec());
            for (ci, x) in c.iter_mut().zip(batch.chunks_exact(d)) {
                *ci = cost(x);
            }
        },
    );
    assert_eq!(
        replay.used,
        values.len(),
        "not every random number was used"
    );
    batches
}

#[test]
fn jaya_generation_by_hand() {
    let bounds = [(0.1, 10.0), (0.1, 10.0)];
    // Costs given directly: best = candidate 1, worst = candidate 2.
    let mut pop = Population::new(2, vec![1.0, 2.0, 3.0, 1.0, 2.0, 4.0], vec![5.0, 1.0, 9.0]);
    // Candidate by candidate, variable by variable, r1 before r2.
    let r = [
        0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.15, 0.25, 0.35,
    ];
    // Children's costs: 6 (worse), 0.5 (better), 9 (equal → rejected, acceptance is strict).
    let child_cost = |x: &[f64]| {
        if x[0] == 1.0 {
            6.0
        } else if x[0] == 3.6 {
            0.5
        } else {
            9.0
        }
    };
    let batches = step_with(&Jaya, &mut (), &mut pop, &bounds, &r, child_cost);

    // best = (3, 1), worst = (2, 4); positive bounds, so |x| = x.
    let expected = vec![
        1.0 + 0.1 * (3.0 - 1.0) - 0.2 * (2.0 - 1.0),
        2.0 + 0.3 * (1.0 - 2.0) - 0.4 * (4.0 - 2.0),
        3.0 + 0.5 * (3.0 - 3.0) - 0.6 * (2.0 - 3.0),
        // 1 − 2.4 = −1.4, clamped to the lower bound.
        0.1,
        2.0 + 0.9 * (3.0 - 2.0) - 0.15 * (2.0 - 2.0),
        4.0 + 0.25 * (1.0 - 4.0) - 0.35 * (4.0 - 4.0),
    ];
    assert_eq!(batches, vec![expected.clone()]);
    assert_eq!(expected[0], 1.0);
    assert_eq!(expected[2], 3.6);

    assert_eq!(pop.member(0), &[1.0, 2.0]);
    assert_eq!(pop.member(1), &expected[2..4]);
    assert_eq!(pop.member(2), &[2.0, 4.0]);
    assert_eq!(pop.costs(), &[5.0, 0.5, 9.0]);
}

#[test]
fn samp_jaya_two_generations_by_hand() {
    let bounds = [(0.1, 10.0)];
    let f = |x: &[f64]| 10.0 * x[0];
    let x0 = vec![7.0, 1.0, 5.0, 3.0, 2.0, 6.0, 4.0];
    let c0 = x0.iter().map(|v| 10.0 * v).collect();
    let mut pop = Population::new(1, x0, c0);
    let mut state = SampJaya.init_state(7);
    assert_eq!(state, SampJayaState { m: 2 });

    // Generation 1: sorted population 1..7; m = 2 → sub-populations {1,2,3,4} and {5,6,7}.
    let r = [
        0.5, 0.125, 0.25, 0.5, 0.5, 0.25, 0.75, 0.0, // sub-population 1
        0.5, 0.5, 0.5, 0.25, 0.25, 0.9, // sub-population 2
    ];
    let batches = step_with(&SampJaya, &mut state, &mut pop, &bounds, &r, f);
    let expected1 = vec![
        1.0 + 0.5 * (1.0 - 1.0) - 0.125 * (4.0 - 1.0),
        2.0 + 0.25 * (1.0 - 2.0) - 0.5 * (4.0 - 2.0),
        3.0 + 0.5 * (1.0 - 3.0) - 0.25 * (4.0 - 3.0),
        4.0 + 0.75 * (1.0 - 4.0) - 0.0 * (4.0 - 4.0),
        5.0 + 0.5 * (5.0 - 5.0) - 0.5 * (7.0 - 5.0),
        6.0 + 0.5 * (5.0 - 6.0) - 0.25 * (7.0 - 6.0),
        7.0 + 0.25 * (5.0 - 7.0) - 0.9 * (7.0 - 7.0),
    ];
    assert_eq!(batches, vec![expected1.clone()]);
    assert_eq!(expected1, vec![0.625, 0.75, 1.75, 1.75, 4.0, 5.25, 6.5]);
    // Every child is better than its parent; the population is kept in sorted order.
    assert_eq!(pop.positions(), expected1.as_slice());
    // The global best improved (10 → 6.25): m = 3.
    assert_eq!(state, SampJayaState { m: 3 });

    // Generation 2: m = 3 does not divide 7 → sizes 3, 2, 2:
    // {0.625, 0.75, 1.75}, {1.75, 4}, {5.25, 6.5}. All r = 0.5; every child diverges.
    let r = [0.5; 14];
    let batches = step_with(&SampJaya, &mut state, &mut pop, &bounds, &r, |_| {
        f64::INFINITY
    });
    let expected2 = vec![
        // 0.625 − 0.5625 = 0.0625, clamped to the lower bound.
        0.1,
        0.75 + 0.5 * (0.625 - 0.75) - 0.5 * (1.75 - 0.75),
        1.75 + 0.5 * (0.625 - 1.75) - 0.5 * (1.75 - 1.75),
        1.75 + 0.5 * (1.75 - 1.75) - 0.5 * (4.0 - 1.75),
        4.0 + 0.5 * (1.75 - 4.0) - 0.5 * (4.0 - 4.0),
        5.25 + 0.5 * (5.25 - 5.25) - 0.5 * (6.5 - 5.25),
        6.5 + 0.5 * (5.25 - 6.5) - 0.5 * (6.5 - 6.5),
    ];
    assert_eq!(batches, vec![expected2]);
    assert_eq!(pop.positions(), expected1.as_slice(), "nothing accepted");
    // No improvement: m = 2.
    assert_eq!(state, SampJayaState { m: 2 });
}

#[test]
fn samp_jaya_m_stays_within_one_and_half_the_population() {
    let bounds = [(0.1, 10.0)];
    let f = |x: &[f64]| x[0];
    // n = 4: m ≤ 2. An improving generation at m = 2 keeps m = 2.
    let mut pop = Population::new(1, vec![4.0, 3.0, 2.0, 1.5], vec![4.0, 3.0, 2.0, 1.5]);
    let mut state = SampJayaState { m: 2 };
    // Sorted: 1.5, 2, 3, 4 → {1.5, 2}, {3, 4}. r1 = 0, r2 = 0.5 pushes everyone away from the
    // worst of its sub-population.
    let r = [0.0, 0.5, 0.0, 0.5, 0.0, 0.5, 0.0, 0.5];
    step_with(&SampJaya, &mut state, &mut pop, &bounds, &r, f);
    assert_eq!(
        pop.costs(),
        &[1.5 - 0.5 * (2.0 - 1.5), 2.0, 3.0 - 0.5 * (4.0 - 3.0), 4.0]
    );
    assert_eq!(state.m, 2);
    // Three non-improving generations: 2 → 1 → 1 (never 0).
    let r = [0.0; 8];
    step_with(&SampJaya, &mut state, &mut pop, &bounds, &r, f);
    assert_eq!(state.m, 1);
    step_with(&SampJaya, &mut state, &mut pop, &bounds, &r, f);
    assert_eq!(state.m, 1);
}

#[test]
fn tlbo_generation_by_hand() {
    let bounds = [(-2.0, 10.0), (-10.0, 10.0)];
    let f = |x: &[f64]| x[0] * x[0] + x[1] * x[1];
    // Costs 5, 9, 2: the teacher is candidate 2 = (−1, 1); the mean is (1, 1).
    let mut pop = Population::new(2, vec![1.0, 2.0, 3.0, 0.0, -1.0, 1.0], vec![5.0, 9.0, 2.0]);
    let r = [
        // Teacher phase, learner by learner: T_F's uniform, then r per variable.
        0.3, 0.5, 0.25, // T_F = round(1.3) = 1
        0.7, 0.25, 0.5, // T_F = round(1.7) = 2
        0.5, 0.5, 0.5, // T_F = round(1.5) = 2
        // Learner phase, learner by learner: partner's uniform, then r per variable.
        0.9, 0.5, 0.5, // learner 0: ⌊0.9·2⌋ = 1 ≥ 0 → partner 2
        0.2, 0.5, 0.25, // learner 1: ⌊0.4⌋ = 0 < 1 → partner 0
        0.6, 0.5, 0.5, // learner 2: ⌊1.2⌋ = 1 < 2 → partner 1
    ];
    let batches = step_with(&Tlbo, &mut (), &mut pop, &bounds, &r, f);
    assert_eq!(batches.len(), 2, "two phases, two batches");

    let (t, mean) = ([-1.0, 1.0], [1.0, 1.0]);
    let teacher = vec![
        1.0 + 0.5 * (t[0] - 1.0 * mean[0]),
        2.0 + 0.25 * (t[1] - 1.0 * mean[1]),
        3.0 + 0.25 * (t[0] - 2.0 * mean[0]),
        0.0 + 0.5 * (t[1] - 2.0 * mean[1]),
        // −1 + 0.5 (−1 − 2) = −2.5, clamped to −2.
        -2.0,
        1.0 + 0.5 * (t[1] - 2.0 * mean[1]),
    ];
    assert_eq!(batches[0], teacher);
    assert_eq!(teacher[..4], [0.0, 2.0, 2.25, -0.5]);
    // After the teacher phase: (0, 2) f = 4 and (2.25, −0.5) f = 5.3125 accepted; (−2, 0.5)
    // f = 4.25 > 2 rejected.

    let learner = vec![
        // 0 (f 4) vs partner 2 (f 2): partner better → x0 + r (x2 − x0).
        0.0 + 0.5 * (-1.0 - 0.0),
        2.0 + 0.5 * (1.0 - 2.0),
        // 1 (f 5.3125) vs partner 0 at the phase start, (0, 2) f 4 → x1 + r (x0 − x1).
        2.25 + 0.5 * (0.0 - 2.25),
        -0.5 + 0.25 * (2.0 - -0.5),
        // 2 (f 2) vs partner 1 (f 5.3125): 2 is better → x2 + r (x2 − x1); −2.625 → −2.
        -2.0,
        1.0 + 0.5 * (1.0 - -0.5),
    ];
    assert_eq!(batches[1], learner);
    assert_eq!(learner[..4], [-0.5, 1.5, 1.125, 0.125]);

    assert_eq!(pop.positions(), &[-0.5, 1.5, 1.125, 0.125, -1.0, 1.0]);
    assert_eq!(pop.costs(), &[2.5, 1.28125, 2.0]);
}
