//! Fast `f64` sine and cosine: Cody–Waite reduction by π/2 plus fdlibm minimax kernels.
//!
//! # Algorithm
//!
//! For `|x| ≤ 2^20·π/2` ([`FAST_PATH_LIMIT`], about 1.647e6):
//!
//! 1. **Quadrant.** `n = rint(x·2/π)` is formed with the round-to-nearest "magic constant"
//!    trick `t = x·(2/π) + 1.5·2^52`: the low bits of `t`'s representation *are* `n`, and
//!    `t − 1.5·2^52` is `n` as an exact `f64`.
//! 2. **Cody–Waite reduction** (W. J. Cody and W. Waite, *Software Manual for the Elementary
//!    Functions*, Prentice-Hall 1980), with the three-part split of π/2 and the exact
//!    round structure of fdlibm / FreeBSD msun `e_rem_pio2.c` (its "medium size" path).
//!    π/2 = `P1 + P2 + P3 + P3T`, where `P1`, `P2`, `P3` carry 33 significant bits each, so for
//!    `|n| ≤ 2^20` every product `n·Pk` is exact, and `x − n·P1` is exact (Sterbenz-like: both
//!    operands are multiples of the same quantum and the result is small). The reduced argument
//!    is returned as a double-double `y0 + y1 ≈ x − n·π/2`, `|y0| ≲ π/4`.
//!    - round 1 uses `P1 + P1T` (π/2 to ~85 bits at `|n| = 2^20`) and is always done;
//!    - round 2 (`P1 + P2 + P2T`, ~118 bits) only if cancellation removed more than 16 bits,
//!      i.e. `expo(x) − expo(y0) > 16`;
//!    - round 3 (`P1 + P2 + P3 + P3T`, ~151 bits) only if it removed more than 49 bits.
//!
//!    Those two branches are taken for a fraction ~2^-16 of random arguments (those within
//!    ~2^-16 relative of a multiple of π/2), so they are essentially always predicted and the
//!    common path is straight-line code. Each round's error is relative to `|x|` (fdlibm's
//!    "good to 85/118/151 bits"), so after the round that is kept the relative error of
//!    `y0 + y1` with respect to `x − nπ/2` is ≲ 2^-85+17 = 2^-68 (round 1 kept: at most 16 bits
//!    cancelled) or ≲ 2^-118+50 = 2^-68 (round 2 kept). Round 3 is needed only where more than
//!    49 bits cancel, and cancellation is bounded: an exhaustive search over every binade of
//!    the fast range (exact integer arithmetic on a 300-bit π/2, all `k ≤ 2^20`) finds the
//!    double closest to a nonzero multiple of π/2 at `x ≈ 29·π/2 ≈ 45.55`, with
//!    `|x − 29·π/2| ≈ 2^-60.5`, i.e. ≤ 66 bits of cancellation; round 3's absolute error there
//!    is ≈ 2^5.5−151 = 2^-145.5, still 2^-85 relative. The reduction therefore contributes
//!    < 2^-60 relative error everywhere, far below 1/100 ulp of the result. (These hardest
//!    inputs, one per binade, are in `tests/trig.rs` with correctly rounded expected values.)
//! 3. **Kernels** on `[−π/4, π/4]`: the fdlibm / FreeBSD msun `k_sin.c` and `k_cos.c` minimax
//!    coefficients, unchanged (Sun Microsystems: "Developed at SunPro, a Sun Microsystems, Inc.
//!    business. Permission to use, copy, modify, and distribute this software is freely
//!    granted, provided that this notice is preserved."). Their polynomial errors are
//!    `|sin(x)/x − (1 + S1x² + … + S6x¹²)| ≤ 2^-58` and
//!    `|cos x − (1 − x²/2 + C1x⁴ + … + C6x¹⁴)| ≤ 2^-58` on `[−π/4, π/4]` (re-checked in
//!    300-bit arithmetic while writing this: 2^-57.99 and 2^-59.8). The evaluation is
//!    reorganised for speed, keeping msun's treatment of the leading terms and of `y1`. With
//!    `z = y0²`, `w = z²`, `v = z·y0`, `h = 1 − z/2`:
//!    - `sin(y0 + y1) ≈ y0 − (v·(−P_s(z)) − y1·h)`, `P_s = S1 + S2z + … + S6z⁵`. This is msun's
//!      `x + v·(S1 + z·r)` plus the first-order tail term `y1·cos y0`; the leading term `y0` is
//!      exact and the correction is at most `0.103·|y0|`, so its few roundings cost a small
//!      fraction of an ulp and the final subtraction adds ≤ 0.5 ulp.
//!    - `cos(y0 + y1) ≈ h + (w·Q_c(z) + (((1 − h) − z/2) − y0·y1))`, `Q_c = C1 + … + C6z⁵`:
//!      msun's `__kernel_cos` reassociated; `(1 − h) − z/2` is the exact rounding error of `h`,
//!      so the result is `h` plus a correction of at most 0.016 and one final rounding.
//!    - Both polynomials are evaluated with Estrin's scheme
//!      `((a0 + a1z) + w(a2 + a3z)) + w²(a4 + a5z)` (dependency chain of 4 operations after `w²`
//!      instead of 10 for Horner). `sin_cos` evaluates sine and cosine in the two lanes of
//!      one SSE2 register (polynomials and tails), performing exactly the same IEEE
//!      operations as the scalar path, so `sin_cos(x) == (sin(x), cos(x))` bit for bit.
//!    - Signed zero: the sine tail is written as `y0 − (…)` and `y1` is computed so that it is
//!      `−0` at `x = ±0`; then the bracket is `+0` and `sin(±0) = ±0` without a branch.
//!
//!    Measured against 200-bit mpmath on 60 000 inputs (uniform in [−π/4, π/4], [−10, 10],
//!    [−1000, 1000]) the largest error is 0.75 ulp (sin) and 0.78 ulp (cos; the worst case
//!    is the sine kernel at an odd quadrant); glibc's on the same inputs is 0.51 ulp. fdlibm's
//!    original evaluation order gives 0.73 / 0.72 ulp: Estrin's scheme with the leading
//!    coefficient inside the first pair costs ~0.05 ulp and saves ~8 cycles of latency (adding
//!    `a0` last, `a0 + z·R`, was measured too: 0.74 ulp, but ~3 ns slower per dependent call).
//! 4. **Quadrant.** `sin` and `cos` branch on `n & 1` and evaluate only the kernel they need,
//!    then flip the sign bit for `n & 2`. For slowly varying angles (the simulation) the
//!    branch is always predicted and this is ~25 % cheaper than `sin_cos`; on random inputs
//!    its mispredictions cost more than evaluating both kernels branch-free would (see the
//!    speed table: prefer `sin_cos` there).
//!    `sin_cos` has no data-dependent branch: it swaps the two lanes and sets the signs with
//!    masks loaded from a 128-byte table indexed by `n & 3` (portable fallback: integer bit
//!    masks).
//!
//! # Accuracy
//!
//! Every result is within 1 ulp of glibc's `sin`/`cos` (what `f64::sin`/`f64::cos` call here):
//! with the two errors adding up to less than 2 ulp (≤ 0.78 and ≤ 0.51 measured), two doubles
//! can only be adjacent or equal. `tests/trig.rs` checks it on 1.25·10⁶ seeded random inputs
//! (`cargo test -p sbfc --test trig -- --nocapture` prints the table), on the hardest
//! reductions against correctly rounded values, and by proptest (40 000 cases). Measured:
//!
//! | inputs                               |       n | max ulp vs std | sin exact | cos exact |
//! |--------------------------------------|--------:|:--------------:|----------:|----------:|
//! | uniform [−π/4, π/4]                  | 200 000 |       1        |   97.08 % |   96.44 % |
//! | uniform [−10, 10]                    | 200 000 |       1        |   96.79 % |   96.78 % |
//! | uniform [−1000, 1000]                | 200 000 |       1        |   96.71 % |   96.69 % |
//! | k·π/2 ± ≤ 40 ulp, \|k\| ≤ 64         | 100 000 |   0 / 1 (cos)  |  100.00 % |   99.98 % |
//! | k·π/2 ± ≤ 40 ulp, \|k\| ≤ 2^20       | 100 000 |       0        |  100.00 % |  100.00 % |
//! | log-uniform 2^-1022 … 2^-20          | 100 000 |       0        |  100.00 % |  100.00 % |
//! | subnormal                            |  50 000 |       0        |  100.00 % |  100.00 % |
//! | uniform [0.9, 1]·limit, both signs   | 100 000 |       1        |   96.74 % |   96.71 % |
//! | log-uniform 2^-30 … 2^20             | 100 000 |       1        |   98.39 % |   98.50 % |
//! | last 1000 doubles below the limit    |   2 000 |       0        |  100.00 % |  100.00 % |
//! | hardest reduction per binade (±)     |     126 | 0 vs exact     |  100.00 % |  100.00 % |
//!
//! ±0 keep their sign, and tiny and subnormal arguments give exactly std's results.
//!
//! # Speed
//!
//! `benches/trig.rs`, inputs uniform in [−10, 10] (16 384 of them, so that branch predictors
//! cannot learn the sequence) or a slowly increasing ramp over the same range ("smooth", like
//! joint angles in a simulation); ns per call, best of 300 runs, default target (SSE2, no
//! FMA), 2-core Xeon VM shared with other builds; glibc may use FMA through its ifuncs:
//!
//! | ns per call                  | std sin | sbfc sin | std cos | sbfc cos | std sin_cos | sbfc sin_cos |
//! |------------------------------|--------:|---------:|--------:|---------:|------------:|-------------:|
//! | latency (dependent chain)    |    26.4 |     18.5 |    24.4 |     18.9 |        35.3 |         23.2 |
//! | throughput, random           |    16.7 |      9.2 |    15.7 |      9.3 |        22.1 |          7.7 |
//! | throughput, smooth           |     7.3 |      5.6 |     7.6 |      5.7 |        10.2 |          7.2 |
//!
//! `sin` and `cos` pay for mispredicting the quadrant-parity branch on random inputs
//! (≈ 3.5 ns); `sin_cos` has no such branch. Stepping an angle with [`sin_cos_add`](super::sin_cos_add) costs
//! ≈ 4.7 ns per step in a dependent chain (criterion, loaded machine), against ≈ 8.6 ns for
//! `sin_cos` of the accumulated angle.
//!
//! # Outside the fast path
//!
//! For `|x| > 2^20·π/2`, ±∞ and NaN the functions call `f64::sin`/`f64::cos` (out of line,
//! `#[cold]`), so their behaviour there is exactly std's. ±0 and subnormals take the fast
//! path and come out exactly as std's: `sin(±0) = ±0`, `sin(x) = x` for tiny `x`, `cos = 1`.

/// Largest `|x|` handled by the inline fast path: `2^20·π/2` (rounded to nearest), ≈ 1.647e6.
///
/// Beyond it (and for ±∞, NaN) [`sin`], [`cos`] and [`sin_cos`] defer to `f64::sin`/`f64::cos`.
pub const FAST_PATH_LIMIT: f64 = f64::from_bits(FAST_PATH_LIMIT_BITS);
const FAST_PATH_LIMIT_BITS: u64 = 0x4139_21FB_5444_2D18; // FRAC_PI_2 with exponent + 20

const ABS_MASK: u64 = 0x7FFF_FFFF_FFFF_FFFF;

// e_rem_pio2.c (FreeBSD msun): 2/π and the three-part split of π/2.
/// 2/π, 53 bits.
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883); // 6.36619772367581382433e-01
/// First 33 bits of π/2.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000); // 1.57079632673412561417e+00
/// π/2 − PIO2_1.
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331); // 6.07710050650619224932e-11
/// Second 33 bits of π/2.
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000); // 6.07710050630396597660e-11
/// π/2 − (PIO2_1 + PIO2_2).
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073); // 2.02226624879595063154e-21
/// Third 33 bits of π/2.
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000); // 2.02226624871116645580e-21
/// π/2 − (PIO2_1 + PIO2_2 + PIO2_3).
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1); // 8.47842766036889956997e-32
/// 1.5·2^52: adding it rounds to an integer (round-to-nearest-even) for |v| < 2^51.
const TOINT: f64 = 6_755_399_441_055_744.0;

// k_sin.c (FreeBSD msun).
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549); // -1.66666666666666324348e-01
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6); //  8.33333333332248946124e-03
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5); // -1.98412698298579493134e-04
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D); //  2.75573137070700676789e-06
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB); // -2.50507602534068634195e-08
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C); //  1.58969099521155010221e-10

// k_cos.c (FreeBSD msun).
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C); //  4.16666666666666019037e-02
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177); // -1.38888888888741095749e-03
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590); //  2.48015872894767294178e-05
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD); // -2.75573143513906633035e-07
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4); //  2.08757232129817482790e-09
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4); // -1.13596475577881948265e-11

#[inline(always)]
fn biased_exponent(v: f64) -> i32 {
    ((v.to_bits() >> 52) & 0x7FF) as i32
}

/// Cody–Waite reduction, `|x| ≤ FAST_PATH_LIMIT`: returns `(n mod 2^32, y0, y1)` with
/// `y0 + y1 ≈ x − n·π/2`. Transcription of the medium path of msun `e_rem_pio2.c`.
#[inline(always)]
fn rem_pio2(x: f64) -> (u32, f64, f64) {
    let t = x * INV_PIO2 + TOINT;
    // |x·2/π| ≤ 2^20 + tiny, so t ∈ [2^52, 2^53) has ulp 1 and its low mantissa bits are n.
    let n = t.to_bits() as u32;
    let fnum = t - TOINT; // n, exactly
    let mut r = x - fnum * PIO2_1; // exact
    let mut w = fnum * PIO2_1T; // round 1: π/2 to ~85 bits
    let mut y0 = r - w;
    let ex = biased_exponent(x);
    if ex - biased_exponent(y0) > 16 {
        // Round 2, ~118 bits: more than 16 bits cancelled.
        (r, w, y0) = refine(fnum, r, PIO2_2, PIO2_2T);
        if ex - biased_exponent(y0) > 49 {
            // Round 3, ~151 bits.
            (r, w, y0) = refine(fnum, r, PIO2_3, PIO2_3T);
        }
    }
    // y1 = (r − y0) − w, written so that it is −0 (not +0) for x = ±0: see `sin_tail`.
    let y1 = -(w - (r - y0));
    (n, y0, y1)
}

/// One more reduction round of `t = x − n·(earlier parts of π/2)` by the next part `hi` and its
/// tail `lo`: the new `(r, w, y0)` of [`rem_pio2`] (msun's rounds 2 and 3, operation for
/// operation).
#[inline(always)]
fn refine(fnum: f64, t: f64, hi: f64, lo: f64) -> (f64, f64, f64) {
    let w = fnum * hi;
    let r = t - w;
    let w = fnum * lo - ((t - r) - w);
    (r, w, r - w)
}

// Kernels. The msun formulas are kept, but written as a polynomial part and a "tail" that
// applies it: `P_s(z) = S1 + S2·z + … + S6·z⁵` and `Q_c(z) = C1 + C2·z + … + C6·z⁵` have the
// same shape, are evaluated with Estrin's scheme (short dependency chains), and `sin_cos`
// evaluates both in the two lanes of one SSE2 register. Scalar and paired evaluation perform
// the same IEEE operations in the same order, so `sin_cos(x)` is bit-identical to
// `(sin(x), cos(x))`. With `z = x²`, `v = z·x`, `h = 1 − z/2`:
//
//   sin(x + y) ≈ x − (v·(−P_s(z)) − y·h)            (msun: x + v·(S1 + z·r), plus y·cos x)
//   cos(x + y) ≈ h + (z²·Q_c(z) + (((1 − h) − z/2) − x·y))   (msun __kernel_cos, reassociated)

/// `a0 + a1·z + a2·z² + a3·z³ + a4·z⁴ + a5·z⁵` by Estrin's scheme; `w = z²`, `w2 = z⁴`.
#[inline(always)]
fn estrin5(a: [f64; 6], z: f64, w: f64, w2: f64) -> f64 {
    ((a[0] + z * a[1]) + w * (a[2] + z * a[3])) + w2 * (a[4] + z * a[5])
}

/// −S1 … −S6: the sine tail subtracts `v·(−P_s)` (see `sin_tail`).
const NEG_SIN_COEFFS: [f64; 6] = [-S1, -S2, -S3, -S4, -S5, -S6];
const COS_COEFFS: [f64; 6] = [C1, C2, C3, C4, C5, C6];

/// `(−P_s(z), Q_c(z))` (the SSE2 `sin_cos` evaluates the same two, lane by lane).
#[cfg_attr(all(target_arch = "x86_64", target_feature = "sse2"), allow(dead_code))]
#[inline(always)]
fn poly_both_scalar(z: f64, w: f64, w2: f64) -> (f64, f64) {
    (
        estrin5(NEG_SIN_COEFFS, z, w, w2),
        estrin5(COS_COEFFS, z, w, w2),
    )
}

/// Powers and helpers of the reduced argument shared by both kernels.
#[derive(Clone, Copy)]
struct Reduced {
    /// Quadrant `n mod 2^32`.
    n: u32,
    /// Head and tail of `x − nπ/2`.
    y0: f64,
    y1: f64,
    /// `z = y0²`, `w = z²`, `w2 = z⁴`.
    z: f64,
    w: f64,
    w2: f64,
    /// `z/2` and `h = 1 − z/2`.
    hz: f64,
    h: f64,
}

#[inline(always)]
fn reduce(x: f64) -> Reduced {
    let (n, y0, y1) = rem_pio2(x);
    let z = y0 * y0;
    let w = z * z;
    let hz = 0.5 * z;
    Reduced {
        n,
        y0,
        y1,
        z,
        w,
        w2: w * w,
        hz,
        h: 1.0 - hz,
    }
}

/// `sin(y0 + y1)` from `p = −P_s(z)`: `y0 − (v·p − y1·h)`.
///
/// Arranged so that `x = ±0` gives `±0`: then `y1 = −0`, `v·p = ±0`, so the bracket is
/// `(±0) − (−0) = +0` for either sign, and `y0 − (+0) = y0`. (The more natural
/// `y0 + (v·P_s + y1·h)` would return `+0` for `x = −0`.)
#[inline(always)]
fn sin_tail(r: &Reduced, p: f64) -> f64 {
    let v = r.z * r.y0;
    r.y0 - (v * p - r.y1 * r.h)
}

/// `cos(y0 + y1)` from `q = Q_c(z)`.
#[inline(always)]
fn cos_tail(r: &Reduced, q: f64) -> f64 {
    r.h + (r.w * q + (((1.0 - r.h) - r.hz) - r.y0 * r.y1))
}

/// Both kernels, `(sin(y0 + y1), cos(y0 + y1))`, one lane at a time (portable path).
#[cfg_attr(all(target_arch = "x86_64", target_feature = "sse2"), allow(dead_code))]
#[inline(always)]
fn kernels_scalar(r: &Reduced) -> (f64, f64) {
    let (p, q) = poly_both_scalar(r.z, r.w, r.w2);
    (sin_tail(r, p), cos_tail(r, q))
}

/// Swap mask and sign masks by quadrant `n & 3` for the SSE2 `sin_cos`: lane 0 is sine,
/// lane 1 cosine; `(sin, cos)(y + nπ/2) = (s, c), (c, −s), (−s, −c), (−c, s)`.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[repr(C, align(16))]
struct QuadrantMasks([[u64; 2]; 8]);

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
static QUADRANT_MASKS: QuadrantMasks = {
    const SWAP: [u64; 2] = [u64::MAX, u64::MAX];
    const KEEP: [u64; 2] = [0, 0];
    const SIGN: u64 = 1 << 63;
    // Pairs (swap mask, sign mask) for n & 3 = 0, 1, 2, 3.
    QuadrantMasks([
        KEEP,
        [0, 0],
        SWAP,
        [0, SIGN],
        KEEP,
        [SIGN, SIGN],
        SWAP,
        [SIGN, 0],
    ])
};

/// `sin_cos` on the fast path with SSE2: both polynomials and both tails in the two lanes of
/// one register, then the quadrant swap and signs by masks from a 128-byte table. Performs
/// the same IEEE operations as `quadrant(n, kernels_scalar(r))`, so the bits are identical
/// (the cosine lane computes `h − (w·(−Q_c) − D)`, the exact negation of `cos_tail`'s
/// `h + (w·Q_c + D)`, so that both lanes have the shape `a − (b·p − c)`).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn sin_cos_sse2(r: &Reduced) -> (f64, f64) {
    use core::arch::x86_64::{
        _mm_add_pd, _mm_and_pd, _mm_castsi128_pd, _mm_cvtsd_f64, _mm_load_si128, _mm_mul_pd,
        _mm_set_pd, _mm_set1_pd, _mm_shuffle_pd, _mm_sub_pd, _mm_unpackhi_pd, _mm_xor_pd,
    };
    let q = (r.n & 3) as usize;
    // SAFETY: SSE2 is enabled (this function exists only with `target_feature = "sse2"`);
    // the two loads read entries 2q and 2q + 1 < 8 of a 16-byte-aligned static table.
    unsafe {
        let c = |i: usize| _mm_set_pd(-COS_COEFFS[i], NEG_SIN_COEFFS[i]);
        let zv = _mm_set1_pd(r.z);
        let e0 = _mm_add_pd(c(0), _mm_mul_pd(zv, c(1)));
        let e1 = _mm_add_pd(c(2), _mm_mul_pd(zv, c(3)));
        let e2 = _mm_add_pd(c(4), _mm_mul_pd(zv, c(5)));
        let e01 = _mm_add_pd(e0, _mm_mul_pd(_mm_set1_pd(r.w), e1));
        let p = _mm_add_pd(e01, _mm_mul_pd(_mm_set1_pd(r.w2), e2)); // (−P_s, −Q_c)
        let d = ((1.0 - r.h) - r.hz) - r.y0 * r.y1;
        let a = _mm_set_pd(r.h, r.y0);
        let b = _mm_set_pd(r.w, r.z * r.y0);
        let cc = _mm_set_pd(d, r.y1 * r.h);
        let sc = _mm_sub_pd(a, _mm_sub_pd(_mm_mul_pd(b, p), cc)); // (sin y, cos y)
        let table = QUADRANT_MASKS.0.as_ptr();
        let swap = _mm_castsi128_pd(_mm_load_si128(table.add(2 * q).cast()));
        let sign = _mm_castsi128_pd(_mm_load_si128(table.add(2 * q + 1).cast()));
        let cs = _mm_shuffle_pd::<1>(sc, sc);
        let out = _mm_xor_pd(_mm_xor_pd(sc, sign), _mm_and_pd(_mm_xor_pd(sc, cs), swap));
        (_mm_cvtsd_f64(out), _mm_cvtsd_f64(_mm_unpackhi_pd(out, out)))
    }
}

/// Sign bit (as a mask) for quadrant `n`: set when `n & 2 != 0`.
#[inline(always)]
fn sign_of(n: u32) -> u64 {
    u64::from(n & 2) << 62
}

/// `(sin(y + nπ/2), cos(y + nπ/2))` from `s = sin y`, `c = cos y`: swap for odd `n`, then
/// fix the signs, with bit masks (no data-dependent branch). Portable path.
#[cfg_attr(all(target_arch = "x86_64", target_feature = "sse2"), allow(dead_code))]
#[inline(always)]
fn quadrant(n: u32, s: f64, c: f64) -> (f64, f64) {
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let swap = (sb ^ cb) & u64::from(n & 1).wrapping_neg();
    (
        f64::from_bits(sb ^ swap ^ sign_of(n)),
        f64::from_bits(cb ^ swap ^ sign_of(n.wrapping_add(1))),
    )
}

#[cold]
#[inline(never)]
fn sin_fallback(x: f64) -> f64 {
    x.sin()
}

#[cold]
#[inline(never)]
fn cos_fallback(x: f64) -> f64 {
    x.cos()
}

#[cold]
#[inline(never)]
fn sin_cos_fallback(x: f64) -> (f64, f64) {
    (x.sin(), x.cos())
}

#[inline(always)]
fn in_fast_range(x: f64) -> bool {
    x.to_bits() & ABS_MASK <= FAST_PATH_LIMIT_BITS
}

/// Sine of `x` (radians); within 1 ulp of `f64::sin`, identical to it outside
/// `|x| ≤` [`FAST_PATH_LIMIT`] and on ±∞/NaN. See the module docs for the method.
#[inline]
pub fn sin(x: f64) -> f64 {
    shifted_sin(x, 0, sin_fallback)
}

/// Cosine of `x` (radians); within 1 ulp of `f64::cos`, identical to it outside
/// `|x| ≤` [`FAST_PATH_LIMIT`] and on ±∞/NaN. See the module docs for the method.
#[inline]
pub fn cos(x: f64) -> f64 {
    shifted_sin(x, 1, cos_fallback)
}

/// `sin(x + phase·π/2)`: the sine (`phase` 0) or the cosine (1), `fallback` outside the fast
/// range.
#[inline(always)]
fn shifted_sin(x: f64, phase: u32, fallback: fn(f64) -> f64) -> f64 {
    if !in_fast_range(x) {
        return fallback(x);
    }
    let r = reduce(x);
    let m = r.n.wrapping_add(phase);
    // sin(y + mπ/2) = s, c, −s, −c for m ≡ 0, 1, 2, 3. Only the kernel needed is evaluated.
    let v = if m & 1 == 0 {
        sin_tail(&r, estrin5(NEG_SIN_COEFFS, r.z, r.w, r.w2))
    } else {
        cos_tail(&r, estrin5(COS_COEFFS, r.z, r.w, r.w2))
    };
    f64::from_bits(v.to_bits() ^ sign_of(m))
}

/// `(sin x, cos x)`, bit-identical to `(sin(x), cos(x))` but sharing the reduction, `x²` and
/// (on x86-64) one SSE2 evaluation of both polynomials.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !in_fast_range(x) {
        return sin_cos_fallback(x);
    }
    let r = reduce(x);
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    return sin_cos_sse2(&r);
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    {
        let (s, c) = kernels_scalar(&r);
        quadrant(r.n, s, c)
    }
}

#[cfg(target_arch = "x86_64")]
#[path = "trig_avx2.rs"]
pub(crate) mod avx2;

#[cfg(test)]
#[path = "trig_tests.rs"]
mod tests;
