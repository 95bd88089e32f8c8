//! `exp` and `expm1` for the faults' `ε(t)` (eq. 4), the exact adaptation law and the sensor
//! filters: the same bits on every CPU, inline, and without a division.
//!
//! # Why our own
//!
//! glibc picks an FMA build of `exp` and `expm1` on CPUs that have FMA, and the two builds
//! round differently on rare arguments: the same run gave different bits on different machines
//! (docs/simulation.md, "Determinism"). These use only `+ − ×` (Rust never contracts them into
//! FMA), so their bits are the same on every CPU and target. `expm1` is also faster than
//! glibc's (no division); `exp` is slower than glibc's table-driven FMA build, which matters
//! little: the simulation calls it at set-up, for healed faults and in the `exact` law.
//! `cargo bench -p sbfc --bench trig --features internals` (best of 300 runs, arguments uniform
//! in [−10, 10], 2026-12-17): `expm1` 17.0 ns in a dependent chain and 5.7 ns per call
//! independent, glibc's 31.9 and 9.6; `exp` 16.5 and 5.5, glibc's 11.5 and 3.6.
//!
//! # Algorithm
//!
//! Both reduce `x = k ln 2 + r` with `k = rint(x / ln 2)` (the "magic constant" rounding of
//! `math::trig`) and fdlibm's Cody–Waite split of `ln 2` into `ln2_hi` (32 significant bits,
//! so `k·ln2_hi` and `x − k·ln2_hi` are exact for `|k| < 2^21`) and `ln2_lo`: `hi = x −
//! k·ln2_hi`, `lo = k·ln2_lo`, `r = hi − lo`, `|r| ≤ ln 2 / 2 + tiny`. Then
//! `e^r − 1 = r + r²·Q(r)` with `Q` the Taylor polynomial `1/2! + r/3! + … + r¹¹/13!`
//! (truncation error below `(ln 2/2)¹⁴/14! ≈ 4e-18`, Estrin's scheme), kept as
//! `hi − c`, `c = lo − r²·Q`, so that the rounding of `r` only touches the small terms. With
//! `2^k` built from the bits of the rounding constant:
//!
//! - `e^x = 2^k·((1 + hi) − c)`;
//! - `e^x − 1 = ((2^k − 1) + 2^k·hi) − 2^k·c` (`2^k − 1` is exact for `|k| ≤ 53`), and for
//!   `k = 0` simply `hi − c`, which keeps the relative accuracy of tiny `x` (`= x` once `x²`
//!   underflows).
//!
//! In both the large sum is formed by Fast2Sum, its exact rounding error added to the small
//! terms, and the result rounded once: the error is the final rounding plus a small fraction
//! of an ulp.
//!
//! Outside the normal range: `exp` is `+∞` above 709.78 (`e^x` overflows), `0` below −745.14,
//! scaled in two steps where `2^k` is not a normal double (results from 2^1023 up, and
//! subnormal results, which can then be 1 ulp off by double rounding); `expm1` is `+∞` above
//! 709.78 and −1 below −40 (`e^{−40} < 2^-54`: −1 is the correctly rounded result). NaN is
//! returned as it came.
//!
//! # Accuracy
//!
//! Against correctly rounded values (mpmath, 100 digits; `fixtures/libm/exp.txt` and
//! `expm1.txt`, about 6000 arguments each, `scripts/libm_fixtures.py`) both are within 1 ulp:
//! `exp` correctly rounded for 98.2 % of them (glibc's 99.9 %), `expm1` for 97.2 % (glibc's
//! 96.3 %). On 10⁶ seeded random arguments `exp` is within 1 ulp of glibc's and identical to it
//! for 98–99.7 %, `expm1` within 1 ulp (2 are possible) and identical for 91–99 %
//! (`cargo test -p sbfc --lib exp_tests -- --nocapture` prints the tables).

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

// fdlibm e_exp.c: ln 2 split into 32 + 53 bits, 1/ln 2, and the range limits.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000); // 6.93147180369123816490e-01
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76); // 1.90821492927058770002e-10
const INV_LN2: f64 = f64::from_bits(0x3FF7_1547_652B_82FE); // 1.44269504088896338700e+00
/// Above it `e^x` overflows.
pub(crate) const OVERFLOW_ABOVE: f64 = f64::from_bits(0x4086_2E42_FEFA_39EF); // 709.782712893384
/// Below it `e^x` rounds to 0.
pub(crate) const UNDERFLOW_BELOW: f64 = f64::from_bits(0xC087_4910_D52D_3051); // -745.1332191019411
/// Below it `e^x − 1` rounds to −1.
pub(crate) const MINUS_ONE_BELOW: f64 = -40.0;
/// 1.5·2^52: adding it rounds to an integer (round-to-nearest-even).
const TOINT: f64 = 6_755_399_441_055_744.0;

/// `x = k ln 2 + r`: returns `(t, hi, c)` with `k` in the low bits of `t` (`t = 1.5·2^52 + k`)
/// and `e^r − 1 ≈ hi − c`, `hi = x − k·ln2_hi` exact and `c` small. Valid for `|x| ≤ 745.2`.
#[inline(always)]
pub(crate) fn reduced(x: f64) -> (f64, f64, f64) {
    let t = x * INV_LN2 + TOINT;
    let k = t - TOINT;
    let hi = x - k * LN2_HI; // exact
    let lo = k * LN2_LO;
    let r = hi - lo;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let q = |i: usize| Q[i] + Q[i + 1] * r;
    let poly = (q(0) + r2 * q(2)) + r4 * (q(4) + r2 * q(6)) + r8 * (q(8) + r2 * q(10));
    (t, hi, lo - r2 * poly)
}

/// `(m + 2^k·hi) − 2^k·c` with one rounding of the large part: `m + 2^k·hi` by Fast2Sum (exact
/// error term, as `|m| ≥ |2^k·hi|`), the small terms added to the error, then once to the sum.
#[inline(always)]
fn plus_scaled(m: f64, scale: f64, hi: f64, c: f64) -> f64 {
    let p = scale * hi; // exact
    let u = m + p;
    let err = (m - u) + p; // exact
    u + (err - scale * c)
}

/// `2^(k + offset)` for the `k` of [`reduced`]'s `t`, while `k + offset` is a normal exponent:
/// `t`'s low bits are `2^51 + k`, and the shift drops the `2^51` (no float-to-int cast, whose
/// saturation checks would lengthen the chain).
#[inline(always)]
pub(crate) fn two_to_the_k(t: f64, offset: i64) -> f64 {
    f64::from_bits(t.to_bits().wrapping_add((1023 + offset) as u64) << 52)
}

/// `k` of [`reduced`]'s `t`.
#[inline(always)]
fn k_of(t: f64) -> i64 {
    t.to_bits() as i64 - TOINT.to_bits() as i64
}

/// `e^x`, within 1 ulp of the correctly rounded value (normal results).
#[inline]
pub fn exp(x: f64) -> f64 {
    if x < UNDERFLOW_BELOW {
        return 0.0; // a healed fault long after it healed, for one
    }
    if x > OVERFLOW_ABOVE || x.is_nan() {
        return overflow_or_nan(x);
    }
    let (t, hi, c) = reduced(x);
    // 2^k (1 + hi − c), the 1 + hi kept exact until the last rounding.
    let times = |scale: f64| plus_scaled(scale, scale, hi, c);
    match k_of(t) {
        -1021..=1023 => times(two_to_the_k(t, 0)),
        // 2^1024 is not a double: 2·2^1023 (1 + s).
        1024.. => 2.0 * times(two_to_the_k(t, -1)),
        // Subnormal results: 2^(k + 1000) (1 + s), then 2^−1000.
        _ => times(two_to_the_k(t, 1000)) * f64::from_bits(0x0170_0000_0000_0000),
    }
}

/// `exp` and `expm1` of an `x` above [`OVERFLOW_ABOVE`] (`+∞`) or NaN (itself).
#[cold]
#[inline(never)]
fn overflow_or_nan(x: f64) -> f64 {
    if x > OVERFLOW_ABOVE { f64::INFINITY } else { x } // NaN
}

/// `e^x − 1`, within 1 ulp of the correctly rounded value.
#[inline]
pub fn expm1(x: f64) -> f64 {
    if x < MINUS_ONE_BELOW {
        return -1.0; // a fault's −γ (t − start) once it has risen, for one
    }
    if x > OVERFLOW_ABOVE || x.is_nan() {
        return overflow_or_nan(x);
    }
    if x == 0.0 {
        return x; // −0 as well: `(1 − 1) + 1·(−0)` would be +0
    }
    let (t, hi, c) = reduced(x);
    match k_of(t) {
        // e^r − 1 itself: one rounding.
        0 => hi - c,
        // 2^1024 is not a double; the −1 is far below the result's half ulp.
        1024.. => {
            let scale = two_to_the_k(t, -1);
            2.0 * plus_scaled(scale, scale, hi, c)
        }
        // (2^k − 1) + 2^k (hi − c); 2^k − 1 is exact for |k| ≤ 53.
        _ => {
            let scale = two_to_the_k(t, 0);
            plus_scaled(scale - 1.0, scale, hi, c)
        }
    }
}
