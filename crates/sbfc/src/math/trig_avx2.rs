//! Four [`sin_cos`](super::sin_cos) at once with AVX2 (no FMA), for the joint rotations of
//! the AVX2 ABA (`dynamics/urdf/aba_avx2.rs`).
//!
//! Lane by lane it performs the operations of the scalar fast path in the same order: the
//! first Cody–Waite round, both Estrin polynomials, both tails (the cosine in `cos_tail`'s
//! form, which the SSE2 pair negates exactly), then the quadrant's swap and signs as blends
//! and sign-bit masks. If any lane is outside the fast range or needs a second reduction round
//! (a fraction ≈ 2^-16 of random angles, those close to a multiple of π/2), all four are
//! computed by the scalar function. So every lane has `sin_cos`'s bits; the tests compare them.

use std::arch::x86_64::*;

use super::{
    ABS_MASK, COS_COEFFS, FAST_PATH_LIMIT_BITS, INV_PIO2, NEG_SIN_COEFFS, PIO2_1, PIO2_1T, TOINT,
    sin_cos,
};

type V = __m256d;

#[inline]
#[target_feature(enable = "avx2")]
fn splat(v: f64) -> V {
    _mm256_set1_pd(v)
}

/// `((a0 + z a1) + w (a2 + z a3)) + w2 (a4 + z a5)`, as `estrin5`.
#[inline]
#[target_feature(enable = "avx2")]
fn estrin5(a: [f64; 6], z: V, w: V, w2: V) -> V {
    let pair = |i: usize| _mm256_add_pd(splat(a[i]), _mm256_mul_pd(z, splat(a[i + 1])));
    let e01 = _mm256_add_pd(pair(0), _mm256_mul_pd(w, pair(2)));
    _mm256_add_pd(e01, _mm256_mul_pd(w2, pair(4)))
}

/// The 11-bit biased exponents of the lanes, as 64-bit integers.
#[inline]
#[target_feature(enable = "avx2")]
fn exponents(v: V) -> __m256i {
    _mm256_and_si256(
        _mm256_srli_epi64::<52>(_mm256_castpd_si256(v)),
        _mm256_set1_epi64x(0x7FF),
    )
}

/// `(sin x_j, cos x_j)` of the four lanes, each bit-identical to `sin_cos(x[j])`.
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) fn sin_cos_x4(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    let scalar = || {
        let sc = x.map(sin_cos);
        (sc.map(|v| v.0), sc.map(|v| v.1))
    };
    // SAFETY: unaligned loads and stores of four `f64`s from and to local arrays.
    let xv = unsafe { _mm256_loadu_pd(x.as_ptr()) };
    let bits = _mm256_castpd_si256(xv);
    let magnitude = _mm256_and_si256(bits, _mm256_set1_epi64x(ABS_MASK as i64));
    let outside = _mm256_cmpgt_epi64(magnitude, _mm256_set1_epi64x(FAST_PATH_LIMIT_BITS as i64));
    if _mm256_movemask_pd(_mm256_castsi256_pd(outside)) != 0 {
        return scalar();
    }
    // `rem_pio2`'s first round; `n` is in the low bits of `t`.
    let t = _mm256_add_pd(_mm256_mul_pd(xv, splat(INV_PIO2)), splat(TOINT));
    let n = _mm256_castpd_si256(t);
    let fnum = _mm256_sub_pd(t, splat(TOINT));
    let r = _mm256_sub_pd(xv, _mm256_mul_pd(fnum, splat(PIO2_1)));
    let w = _mm256_mul_pd(fnum, splat(PIO2_1T));
    let y0 = _mm256_sub_pd(r, w);
    let cancelled = _mm256_sub_epi64(exponents(xv), exponents(y0));
    if _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpgt_epi64(
        cancelled,
        _mm256_set1_epi64x(16),
    ))) != 0
    {
        return scalar();
    }
    let sign_bit = splat(-0.0);
    let y1 = _mm256_xor_pd(_mm256_sub_pd(w, _mm256_sub_pd(r, y0)), sign_bit);
    // `reduce`, the polynomials and the tails.
    let z = _mm256_mul_pd(y0, y0);
    let ww = _mm256_mul_pd(z, z);
    let hz = _mm256_mul_pd(splat(0.5), z);
    let h = _mm256_sub_pd(splat(1.0), hz);
    let w2 = _mm256_mul_pd(ww, ww);
    let p = estrin5(NEG_SIN_COEFFS, z, ww, w2);
    let q = estrin5(COS_COEFFS, z, ww, w2);
    let v = _mm256_mul_pd(z, y0);
    let s = _mm256_sub_pd(y0, _mm256_sub_pd(_mm256_mul_pd(v, p), _mm256_mul_pd(y1, h)));
    let d = _mm256_sub_pd(
        _mm256_sub_pd(_mm256_sub_pd(splat(1.0), h), hz),
        _mm256_mul_pd(y0, y1),
    );
    let c = _mm256_add_pd(h, _mm256_add_pd(_mm256_mul_pd(ww, q), d));
    // `quadrant`: swap for odd n, then the signs of n & 2 and (n + 1) & 2.
    let one = _mm256_set1_epi64x(1);
    let two = _mm256_set1_epi64x(2);
    let odd = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(n, one), one));
    let sign = |m: __m256i| _mm256_castsi256_pd(_mm256_slli_epi64::<62>(_mm256_and_si256(m, two)));
    let sin = _mm256_xor_pd(_mm256_blendv_pd(s, c, odd), sign(n));
    let cos = _mm256_xor_pd(_mm256_blendv_pd(c, s, odd), sign(_mm256_add_epi64(n, one)));
    let (mut so, mut co) = ([0.0; 4], [0.0; 4]);
    // SAFETY: as above.
    unsafe {
        _mm256_storeu_pd(so.as_mut_ptr(), sin);
        _mm256_storeu_pd(co.as_mut_ptr(), cos);
    }
    (so, co)
}
