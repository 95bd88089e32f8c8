//! The [`Evaluator`]: a batch of candidates' costs, serially or in parallel, each written to
//! its own slot so that results do not depend on the thread count.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::error::TuneError;
use super::problem::Problem;

/// How a batch is evaluated.
pub(crate) enum Evaluator {
    /// In the calling thread (`threads(1)`).
    Serial,
    /// In rayon's global pool.
    Global,
    /// In a dedicated pool.
    Pool(rayon::ThreadPool),
}

impl Evaluator {
    /// `None`: rayon's global pool; `Some(1)`: the calling thread; `Some(t)`: a dedicated pool
    /// (`t ≥ 1` is the caller's check).
    pub(crate) fn new(threads: Option<usize>) -> Result<Self, TuneError> {
        Ok(match threads {
            None => Evaluator::Global,
            Some(1) => Evaluator::Serial,
            Some(t) => Evaluator::Pool(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .map_err(|e| TuneError::ThreadPool(e.to_string()))?,
            ),
        })
    }

    /// Costs of every row of `batch` into `cost` (NaN → `+∞`), each in its own slot. Once
    /// `stop` is raised the rows not yet started are skipped (`+∞`): the caller discards a
    /// batch the flag cut short, so a long generation stops at once.
    ///
    /// A problem with a [`Problem::batch_size`] `b > 1` is given chunks of up to `b` rows
    /// ([`Problem::cost_batch`]), the chunks evaluated in parallel; every cost is still its
    /// row's own (the chunking changes no value), so results do not depend on the thread
    /// count or on `b`.
    pub(crate) fn evaluate<P: Problem + ?Sized>(
        &self,
        problem: &P,
        d: usize,
        batch: &[f64],
        cost: &mut [f64],
        stop: Option<&AtomicBool>,
    ) {
        let stopped = || stop.is_some_and(|f| f.load(Ordering::Relaxed));
        let b = problem.batch_size();
        if b > 1 {
            let chunk = |(c, x): (&mut [f64], &[f64])| {
                if stopped() {
                    c.fill(f64::INFINITY);
                    return;
                }
                problem.cost_batch(x, c);
                for v in c.iter_mut().filter(|v| v.is_nan()) {
                    *v = f64::INFINITY;
                }
            };
            let threads = match self {
                Evaluator::Serial => 1,
                Evaluator::Global => rayon::current_num_threads(),
                Evaluator::Pool(pool) => pool.current_num_threads(),
            };
            let chunks = chunks(cost, batch, d, b, threads);
            match self {
                Evaluator::Serial => chunks.into_iter().for_each(chunk),
                Evaluator::Global => chunks.into_par_iter().for_each(chunk),
                Evaluator::Pool(pool) => pool.install(|| chunks.into_par_iter().for_each(chunk)),
            }
            return;
        }
        let eval = |(c, x): (&mut f64, &[f64])| {
            if stopped() {
                *c = f64::INFINITY;
                return;
            }
            let v = problem.cost(x);
            *c = if v.is_nan() { f64::INFINITY } else { v };
        };
        match self {
            Evaluator::Serial => cost.iter_mut().zip(batch.chunks_exact(d)).for_each(eval),
            Evaluator::Global => cost
                .par_iter_mut()
                .zip(batch.par_chunks_exact(d))
                .for_each(eval),
            Evaluator::Pool(pool) => pool.install(|| {
                cost.par_iter_mut()
                    .zip(batch.par_chunks_exact(d))
                    .for_each(eval)
            }),
        }
    }
}

/// The rows cut into one contiguous share per thread, each share into chunks of at most `b`
/// rows: the threads get equal work even when the batch is not a multiple of `b` (20
/// candidates, chunks of 8, 2 threads: 8 + 2 each, not 8 + 4 and 8). Only the speed depends
/// on the cut.
fn chunks<'c, 'x>(
    mut cost: &'c mut [f64],
    mut batch: &'x [f64],
    d: usize,
    b: usize,
    threads: usize,
) -> Vec<(&'c mut [f64], &'x [f64])> {
    let m = cost.len();
    let share = m.div_ceil(threads.max(1)).max(1);
    let mut out = Vec::with_capacity(m.div_ceil(b) + threads);
    let mut left_in_share = share;
    while !cost.is_empty() {
        let len = b.min(left_in_share).min(cost.len());
        let (c, rest) = std::mem::take(&mut cost).split_at_mut(len);
        let (x, xs) = batch.split_at(len * d);
        out.push((c, x));
        (cost, batch) = (rest, xs);
        left_in_share -= len;
        if left_in_share == 0 {
            left_in_share = share;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_share_the_rows_between_threads() {
        let sizes = |m: usize, b: usize, threads: usize| {
            let mut cost = vec![0.0; m];
            let batch = vec![0.0; 3 * m];
            let c = chunks(&mut cost, &batch, 3, b, threads);
            assert!(c.iter().all(|(c, x)| x.len() == 3 * c.len()));
            c.iter().map(|(c, _)| c.len()).collect::<Vec<_>>()
        };
        assert_eq!(sizes(20, 8, 1), [8, 8, 4]);
        assert_eq!(sizes(20, 8, 2), [8, 2, 8, 2]);
        assert_eq!(sizes(16, 8, 2), [8, 8]);
        assert_eq!(sizes(5, 8, 2), [3, 2]);
        assert_eq!(sizes(1, 8, 4), [1]);
        assert_eq!(sizes(0, 8, 2), Vec::<usize>::new());
    }
}
