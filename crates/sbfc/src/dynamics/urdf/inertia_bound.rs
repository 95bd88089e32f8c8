//! `I_min = auto` for URDF chains: `1.1 × max λmax(M(q))` over seeded samples
//! (docs/controller.md I17), at a cost that stays bounded for long chains (docs/model.md,
//! "Long chains").
//!
//! Up to [`DENSE_MAX`] joints this is the default rule, unchanged: 10 000 samples, each a dense
//! eigendecomposition, `O(n³)`. Beyond, a dense eigendecomposition per sample would take
//! minutes (10 000 × `n³`), so each sample's `λmax` comes from [`LANCZOS_STEPS`] Lanczos steps
//! on `M(q)` (`O(n²)` each, like the CRBA that builds `M`), and the number of samples shrinks
//! as `1/n²` so that the total work stays that of a [`DENSE_MAX`]-joint chain. A Ritz value
//! never exceeds `λmax`; the 1.1 safety factor covers it as it covers the states not sampled.

use nalgebra::{DMatrix, DMatrixView, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::dynamics::{INERTIA_SAFETY, INERTIA_SAMPLES, Joint, Manipulator, max_eigenvalue};

use super::{SerialChain, crba};

/// The longest chain bounded by the default rule (dense eigenvalues, 10 000 samples).
const DENSE_MAX: usize = 24;
/// Krylov dimension of the Lanczos estimate of `λmax` (at most `n`).
const LANCZOS_STEPS: usize = 32;
/// Fewest samples of a long chain.
const MIN_SAMPLES: usize = 4;

/// A state drawn uniformly in each joint's [`Joint::sample_range`], into `q`.
pub(crate) fn sample_state(joints: &[Joint], rng: &mut ChaCha8Rng, q: &mut [f64]) {
    for (qi, joint) in q.iter_mut().zip(joints) {
        let (lo, hi) = joint.sample_range();
        *qi = lo + (hi - lo) * rng.random::<f64>();
    }
}

/// Number of samples for a chain of `n > DENSE_MAX` joints: `10 000 · (DENSE_MAX / n)²`, at
/// least [`MIN_SAMPLES`].
fn long_chain_samples(n: usize) -> usize {
    (INERTIA_SAMPLES * DENSE_MAX * DENSE_MAX / (n * n)).max(MIN_SAMPLES)
}

/// Samples and Lanczos steps (`None`: dense eigenvalues) for a chain of `n` joints.
pub(crate) fn sampling(n: usize) -> (usize, Option<usize>) {
    if n <= DENSE_MAX {
        (INERTIA_SAMPLES, None)
    } else {
        (long_chain_samples(n), Some(LANCZOS_STEPS.min(n)))
    }
}

/// `I_min⁻¹` of `chain` (kg·m²); see the module docs.
pub(crate) fn inverse_inertia_bound(chain: &SerialChain) -> f64 {
    let n = chain.dof();
    let (samples, steps) = sampling(n);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut ws = chain.workspace();
    let mut q = vec![0.0; n];
    let mut m = vec![0.0; n * n];
    let mut worst = 0.0_f64;
    for _ in 0..samples {
        sample_state(chain.joints(), &mut rng, &mut q);
        // The root-frame CRBA, not `mass_matrix`: the bound keeps the bits it was published
        // with (docs/performance.md, "URDF chains").
        crba::crba_world(chain, &mut ws, &q, &mut m);
        worst = worst.max(match steps {
            None => max_eigenvalue(n, &m),
            Some(steps) => lanczos_max_eigenvalue(n, &m, steps),
        });
    }
    worst * INERTIA_SAFETY
}

/// The largest Ritz value of the symmetric column-major `n × n` matrix `m` after `steps`
/// Lanczos steps (full reorthogonalisation) from the vector of ones: `≤ λmax(m)`, and equal to
/// it up to rounding when `steps ≥ n`.
fn lanczos_max_eigenvalue(n: usize, m: &[f64], steps: usize) -> f64 {
    let m = DMatrixView::from_slice(m, n, n);
    let steps = steps.min(n);
    let mut basis: Vec<DVector<f64>> = Vec::with_capacity(steps);
    let mut t = DMatrix::zeros(steps, steps);
    let mut v = DVector::from_element(n, 1.0 / (n as f64).sqrt());
    let mut k = 0;
    while k < steps {
        let mut w = m * &v;
        t[(k, k)] = w.dot(&v);
        basis.push(v);
        k += 1;
        // Twice is enough (Kahan's "twice is enough" for Gram–Schmidt).
        for _ in 0..2 {
            for b in &basis {
                let c = w.dot(b);
                w.axpy(-c, b, 1.0);
            }
        }
        let beta = w.norm();
        if k == steps || beta <= f64::EPSILON * t[(k - 1, k - 1)].abs() {
            break; // an invariant subspace: its Ritz values are eigenvalues
        }
        t[(k, k - 1)] = beta;
        t[(k - 1, k)] = beta;
        v = w / beta;
    }
    t.view((0, 0), (k, k))
        .into_owned()
        .symmetric_eigenvalues()
        .max()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With `n` steps the Krylov space is everything: the Ritz value is `λmax`.
    #[test]
    fn lanczos_with_n_steps_is_the_largest_eigenvalue() {
        let n = 9;
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        let spd = &a * a.transpose() + DMatrix::identity(n, n);
        let exact = crate::dynamics::max_eigenvalue(n, spd.as_slice());
        let lanczos = lanczos_max_eigenvalue(n, spd.as_slice(), n);
        assert!(
            (lanczos - exact).abs() <= 1e-12 * exact,
            "{lanczos} vs {exact}"
        );
        assert!(lanczos_max_eigenvalue(n, spd.as_slice(), 3) <= exact * (1.0 + 1e-15));
    }

    #[test]
    fn long_chains_sample_less() {
        assert_eq!(long_chain_samples(DENSE_MAX), INERTIA_SAMPLES);
        assert_eq!(long_chain_samples(1000), 5);
        assert_eq!(long_chain_samples(100_000), MIN_SAMPLES);
    }
}
