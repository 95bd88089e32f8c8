//! `tanh` for the friction model's `tanh(q̇ / 0.01)`: the same bits on every CPU, inline, and
//! about three times faster in a dependent chain than the C library's.
//!
//! # Why our own
//!
//! glibc's `tanh` calls its `expm1`, and glibc picks an FMA build of `expm1` on CPUs that have
//! FMA: the same run gave different bits on different machines (docs/simulation.md,
//! "Determinism"). Its chain is also long (≈ 38 ns per dependent call here, for `|x|` in the
//! 1 … 20 a moving joint gives), and a URDF robot's RK4 step calls it 4 × n times. This one
//! uses only `+ − × ÷` (Rust never contracts them into FMA), so its bits are the same on every
//! CPU and compiler target.
//!
//! # Algorithm
//!
//! `tanh` is odd: with `a = |x|` the result is `±t(a)`, the sign copied from `x` (so
//! `tanh(−0) = −0`), and
//!
//! 1. `a < 1`: `t = a + a·(z·P(z))`, `z = a²`, where `P` is the degree-15 Chebyshev fit
//!    (mpmath `chebyfit`, 60 digits) of `(tanh(√z)/√z − 1)/z` on `[0, 1]`, whose error is
//!    `4.7e-18` (`scripts/tanh_fixtures.py` prints it). The leading term `a` is exact and the
//!    correction is at most `0.24·a`, so its roundings cost a fraction of an ulp. Tiny and
//!    subnormal `a` give `z·P = 0` and `t = a` exactly. `P` is evaluated by Estrin's scheme
//!    (a chain of 7 operations after `z⁸`, not 16).
//! 2. `1 ≤ a < 19.1`: `t = 1 − 2/(e^{2a} + 1)`. `e^{2a} = 2^k e^r` with `k = rint(2a/ln 2)`
//!    and the Cody–Waite reduction `r = (2a − k·ln2_hi) − k·ln2_lo` of fdlibm's `exp` (`ln2_hi`
//!    has 32 significant bits, so `k·ln2_hi` and the first subtraction are exact for these `k`);
//!    `|r| ≤ ln 2 / 2`. `e^r − 1 = r + r²·Q(r)` with `Q` the Taylor polynomial `1/2! + r/3! + … +
//!    r¹¹/13!`, whose truncation error is below `(ln 2/2)¹⁴/14! ≈ 4e-18`; it is evaluated as
//!    `hi − (lo − r²·Q)` so that the rounding of `r` only touches the small terms. Then
//!    `e^{2a} + 1 = (2^k + 1) + 2^k·(e^r − 1)` is one rounding (`2^k + 1` is exact for
//!    `k ≤ 52`, and the product is exact), the quotient a second and `1 − …` a third; the
//!    errors of the quotient shrink with it (`2/(e² + 1) ≈ 0.24` at `a = 1`).
//! 3. `a ≥ 19.1`: `t = 1`. There `1 − tanh a = 2/(e^{2a} + 1) < 5.1e-17 < 2^-54`, half the
//!    spacing of the doubles below 1, so 1 *is* the correctly rounded result (for `+∞` too).
//!    NaN is returned as it came.
//!
//! # Accuracy
//!
//! Measured (`cargo test -p sbfc --lib tanh -- --nocapture` prints it):
//! - against correctly rounded values (mpmath, 100 digits; `fixtures/tanh/mpmath.txt`, 6000
//!   arguments log-uniform over 1e-9 … 30 and around the branch points): at most 1 ulp, and
//!   correctly rounded for most;
//! - against glibc's `tanh` on 10⁶ seeded random arguments: at most 1 ulp apart.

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

/// `Q(r) = 1/2! + r/3! + … + r¹¹/13!`: `e^r = 1 + r + r²·Q(r) + O(r¹⁴)`.
const Q: [f64; 12] = [
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40320.0,
    1.0 / 362880.0,
    1.0 / 3628800.0,
    1.0 / 39916800.0,
    1.0 / 479001600.0,
    1.0 / 6227020800.0,
];

/// Below it, the polynomial; from it, the exponential.
pub(crate) const POLYNOMIAL_BELOW: f64 = 1.0;
/// From it, `tanh` rounds to 1.
pub(crate) const SATURATED_FROM: f64 = 19.1;

// fdlibm e_exp.c: ln 2 split into 32 + 53 bits, and 1/ln 2.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000); // 6.93147180369123816490e-01
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76); // 1.90821492927058770002e-10
const INV_LN2: f64 = f64::from_bits(0x3FF7_1547_652B_82FE); // 1.44269504088896338700e+00
/// 1.5·2^52: adding it rounds to an integer (round-to-nearest-even).
const TOINT: f64 = 6_755_399_441_055_744.0;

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

/// `tanh a` for `1 ≤ a < 19.1`.
#[inline(always)]
fn exponential(a: f64) -> f64 {
    let y = 2.0 * a;
    let t = y * INV_LN2 + TOINT;
    let k = t - TOINT; // rint(2a / ln 2), 3 … 55
    let hi = y - k * LN2_HI; // exact
    let lo = k * LN2_LO;
    let r = hi - lo;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let q = |i: usize| Q[i] + Q[i + 1] * r;
    let poly = (q(0) + r2 * q(2)) + r4 * (q(4) + r2 * q(6)) + r8 * (q(8) + r2 * q(10));
    let expm1_r = hi - (lo - r2 * poly);
    // 2^k: `t`'s low bits are 2^51 + k, and the shift drops the 2^51 (no float-to-int cast,
    // whose saturation checks would lengthen the chain).
    let scale = f64::from_bits(t.to_bits().wrapping_add(1023) << 52);
    1.0 - 2.0 / ((scale + 1.0) + scale * expm1_r)
}
