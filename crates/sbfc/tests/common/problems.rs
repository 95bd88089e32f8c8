//! Test problems for the optimizers, shifted so that their optimum lies inside positive bounds
//! (JAYA's Remark 3). Benchmarks include this file with `#[path]`.

#![allow(dead_code)]

use sbfc::tune::Problem;

/// The sphere `Σ (x_j − 1)²` over the given box: optimum 0 at `(1, …, 1)`.
pub struct Sphere(pub Vec<(f64, f64)>);

impl Sphere {
    /// On `[0.01, 5]^d`.
    pub fn new(d: usize) -> Self {
        Self(vec![(0.01, 5.0); d])
    }
}

impl Problem for Sphere {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.0
    }
    fn cost(&self, x: &[f64]) -> f64 {
        x.iter().map(|v| (v - 1.0) * (v - 1.0)).sum()
    }
}

/// Rosenbrock's `(1 − x)² + 100 (y − x²)²`: optimum 0 at `(1, 1)`.
pub fn rosenbrock(x: &[f64]) -> f64 {
    (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
}

/// [`rosenbrock`] over the given box.
pub struct Rosenbrock(pub [(f64, f64); 2]);

impl Problem for Rosenbrock {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.0
    }
    fn cost(&self, x: &[f64]) -> f64 {
        rosenbrock(x)
    }
}

/// Any cost function over a box, for a problem that only one test needs.
pub struct CostFn<F>(pub Vec<(f64, f64)>, pub F);

impl<F: Fn(&[f64]) -> f64 + Sync> Problem for CostFn<F> {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.0
    }
    fn cost(&self, x: &[f64]) -> f64 {
        (self.1)(x)
    }
}
