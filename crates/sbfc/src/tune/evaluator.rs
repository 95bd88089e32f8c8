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
            let rows = b * d;
            match self {
                Evaluator::Serial => cost.chunks_mut(b).zip(batch.chunks(rows)).for_each(chunk),
                Evaluator::Global => cost
                    .par_chunks_mut(b)
                    .zip(batch.par_chunks(rows))
                    .for_each(chunk),
                Evaluator::Pool(pool) => pool.install(|| {
                    cost.par_chunks_mut(b)
                        .zip(batch.par_chunks(rows))
                        .for_each(chunk)
                }),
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
