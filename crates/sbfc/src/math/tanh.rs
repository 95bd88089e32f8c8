//! `tanh` for the friction model's `tanh(q̇ / 0.01)`: the same bits on every CPU, inline, and
//! faster than the C library's.
//!
//! # Why our own
//!
//! glibc's `tanh` calls its `expm1`, and glibc picks an FMA build of `expm1` on CPUs that have
//! FMA: the same run gave different bits on different machines (docs/simulation.md,
//! "Determinism"). Its chain is also long (≈ 38 ns per dependent call here, for `|x|` in the
//! 1 … 20 a moving joint gives), and a URDF robot's RK4 step calls it 4 × n times. This one
//! uses only `+ − × ÷` (Rust never contracts them into FMA), so its bits are the same on every
//! CPU and compiler target. `cargo bench -p sbfc --bench trig --features internals` (best of
//! 300 runs, arguments uniform in [−10, 10], 2026-12-17): 22.3 ns in a dependent chain and
//! 5.5 ns per call independent, glibc's 36.5 and 14.4.
//!
//! # Algorithm
//!
//! `tanh` is odd: with `a = |x|` the result is `±t(a)`, the sign copied from `x` (so
//! `tanh(−0) = −0`), and
//!
//! 1. `a < 1`: `t = a + a·(z·P(z))`, `z = a²`, where `P` is the degree-15 Chebyshev fit
//!    (mpmath `chebyfit`, 60 digits) of `(tanh(√z)/√z − 1)/z` on `[0, 1]`, whose error is
//!    `4.7e-18` (`scripts/libm_fixtures.py --fit` prints it). The leading term `a` is exact and the
//!    correction is at most `0.24·a`, so its roundings cost a fraction of an ulp. Tiny and
//!    subnormal `a` give `z·P = 0` and `t = a` exactly. `P` is evaluated by Estrin's scheme
//!    (a chain of 7 operations after `z⁸`, not 16).
//! 2. `1 ≤ a < 19.1`: `t = 1 − 2/(e^{2a} + 1)`, with `e^{2a} = 2^k (1 + s)` from the
//!    reduction of [`super::exp`](mod@super::exp) (`k = rint(2a/ln 2)`, `s = hi − c ≈ e^r − 1`,
//!    `|r| ≤ ln 2 / 2`). Then `e^{2a} + 1 = (2^k + 1) + 2^k·s` is one rounding (`2^k + 1` is exact for `k ≤ 52`, and
//!    the product is exact), the quotient a second and `1 − …` a third; the errors of the
//!    quotient shrink with it (`2/(e² + 1) ≈ 0.24` at `a = 1`).
//! 3. `a ≥ 19.1`: `t = 1`. There `1 − tanh a = 2/(e^{2a} + 1) < 5.1e-17 < 2^-54`, half the
//!    spacing of the doubles below 1, so 1 *is* the correctly rounded result (for `+∞` too).
//!    NaN is returned as it came.
//!
//! # Accuracy
//!
//! Measured (`cargo test -p sbfc --lib tanh -- --nocapture` prints it):
//! - against correctly rounded values (mpmath, 100 digits; `fixtures/libm/tanh.txt`, 6000
//!   arguments, `scripts/libm_fixtures.py`): at most 1 ulp, 96.4 % correctly rounded. glibc's
//!   `tanh` on the same arguments: at most 2 ulp, 80.5 % correctly rounded;
//! - against glibc's on 10⁶ seeded random arguments: at most 2 ulp apart (its error, mostly),
//!   identical for 54 % of `[−1, 1]` and 98 % of `[−20, 20]`.

use super::exp::{reduced, two_to_the_k};

/// `P(z) = c0 + c1 z + … + c15 z¹⁵ ≈ (tanh(√z)/√z − 1)/z` on `[0, 1]` (Chebyshev fit).
const P: [f64; 16] = [
    -0.3333333333333333,
    0.1333333333333309,
    -0.05396825396804637,
    0.02186948852912909,
    -0.008863235404578283,
    0.003592126679366341,
    -0.0014558246920964941,
    0.0005899792946300052,
    -0.00023895705228738225,
    9.646277743313181e-05,
    -3.8389607893147334e-05,
    1.4606131676715378e-05,
    -4.987760317520347e-06,
    1.3791814499083342e-06,
    -2.6330772232959337e-07,
    2.5155023659382105e-08,
];

/// Below it, the polynomial; from it, the exponential.
pub(crate) const POLYNOMIAL_BELOW: f64 = 1.0;
/// From it, `tanh` rounds to 1.
pub(crate) const SATURATED_FROM: f64 = 19.1;

/// The hyperbolic tangent of `x`, within 1 ulp of the correctly rounded value.
#[inline]
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    let t = if a < POLYNOMIAL_BELOW {
        polynomial(a)
    } else if a < SATURATED_FROM {
        exponential(a)
    } else if a >= SATURATED_FROM {
        1.0
    } else {
        return x; // NaN
    };
    t.copysign(x)
}

/// `tanh a` for `0 ≤ a < 1`.
#[inline(always)]
fn polynomial(a: f64) -> f64 {
    let z = a * a;
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let p = |i: usize| P[i] + P[i + 1] * z;
    let q0 = p(0) + z2 * p(2);
    let q1 = p(4) + z2 * p(6);
    let q2 = p(8) + z2 * p(10);
    let q3 = p(12) + z2 * p(14);
    let poly = (q0 + z4 * q1) + z8 * (q2 + z4 * q3);
    a + a * (z * poly)
}

/// `tanh a` for `1 ≤ a < 19.1`: `1 − 2/(e^{2a} + 1)`, `e^{2a} = 2^k (1 + hi − c)` by
/// [`super::exp`](mod@super::exp)'s reduction.
#[inline(always)]
fn exponential(a: f64) -> f64 {
    let (t, hi, c) = reduced(2.0 * a);
    let scale = two_to_the_k(t, 0); // k = 3 … 55
    1.0 - 2.0 / ((scale + 1.0) + scale * (hi - c))
}
