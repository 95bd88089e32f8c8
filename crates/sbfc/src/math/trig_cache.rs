//! Sines and cosines of angles close to one whose sine and cosine are known.
//!
//! A simulation evaluates the same trigonometric terms (`sin q1`, `sin(0.7 q̇2)`, `sin 2t`, …)
//! at angles that move by ~10⁻⁴ rad per RK4 stage. A [`TrigCache`] keeps the sine and cosine
//! of one point `x0` of the grid `GRID·ℤ` ([`GRID`] = 2⁻⁹ rad); an angle `x` whose nearest grid
//! point is `x0` is then `x0 + d` with `|d| ≤ 2⁻¹⁰`, and the angle-sum formula with short
//! Taylor series for `sin d`, `cos d` gives `sin x`, `cos x` at about a third of the cost of a
//! full [`sin_cos`] (no argument reduction, no quadrant logic). When `x` moves to another
//! grid cell the cache is refilled with `sin_cos(x0)`, read from a table of the grid points
//! within ±[`TABLE_LIMIT`] ([`grid_sin_cos`]) and computed beyond.
//!
//! The result is a function of `x` alone — the cache only decides how fast it comes — so a
//! simulation's results do not depend on which angles a workspace saw before.
//!
//! Accuracy: `x0` and `d = x − x0` are exact (`|x| ≤` [`CACHE_LIMIT`]); the result is within
//! ≈ 1.5·2⁻⁵³ ≈ 1.7e-16 absolute of the exact `sin x`, `cos x` (see [`sin_cos_add`]), against
//! ≈ 0.5–1 ulp for a direct evaluation. For `|x| >` [`CACHE_LIMIT`], ±∞ and NaN the cache is
//! bypassed and [`sin_cos`] is called, so those behave exactly as there. Zero loses its sign
//! (`sin(−0)` comes out `+0`).

use super::real::Real;
use super::trig::{sin, sin_cos};

/// Spacing of the grid of anchors, 2⁻⁹ rad: every angle is within 2⁻¹⁰ < 10⁻³ of one.
pub const GRID: f64 = 1.0 / 512.0;
pub(super) const GRID_INV: f64 = 512.0;
/// Largest `|x|` served from the grid (beyond, and for NaN, directly): `x·2⁹` stays far below
/// 2⁵¹, so the rounding trick of [`TrigCache`] is exact, and `x − x0` is exact.
pub const CACHE_LIMIT: f64 = 1_073_741_824.0; // 2^30
/// 1.5·2^52: adding it rounds to an integer (round-to-nearest-even) for |v| < 2^51.
pub(super) const TOINT: f64 = 6_755_399_441_055_744.0;

/// Grid cells on each side of 0 whose points take their sine and cosine from a table.
const TABLE_HALF: usize = 1 << 14;
/// Grid points with `|x0| ≤ TABLE_LIMIT` (32 rad) take their sine and cosine from a table.
pub const TABLE_LIMIT: f64 = TABLE_HALF as f64 * GRID;

/// `sin_cos(k·GRID)` for `k = −2¹⁴ … 2¹⁴` (512 KiB, ≈ 0.3 ms), built when the first cache is
/// made ([`prepare_grid_table`]).
static TABLE: std::sync::OnceLock<Box<[[f64; 2]]>> = std::sync::OnceLock::new();

/// The table of [`grid_sin_cos`].
#[inline(always)]
fn grid_table() -> &'static [[f64; 2]] {
    TABLE.get_or_init(|| {
        (0..=2 * TABLE_HALF)
            .map(|i| {
                let (s, c) = sin_cos((i as f64 - TABLE_HALF as f64) * GRID);
                [s, c]
            })
            .collect()
    })
}

/// Builds the table of [`grid_sin_cos`] now if it is not built yet. Every cache calls it when
/// it is made (set-up), so that no step allocates: the first refill would otherwise build it.
#[inline]
pub(super) fn prepare_grid_table() {
    grid_table();
}

/// `sin_cos(x0)` of a grid point `x0 = k·GRID` (finite, not −0): the same function's bits,
/// from the table when `|x0| ≤` [`TABLE_LIMIT`] — a refill is then a load, not a polynomial
/// with its argument reduction, which matters where many lanes refill (docs/performance.md).
#[inline(always)]
pub(super) fn grid_sin_cos(x0: f64) -> (f64, f64) {
    let k = x0 * GRID_INV; // exact: an integer
    if k.abs() <= TABLE_HALF as f64 {
        let [s, c] = grid_table()[(k as i64 + TABLE_HALF as i64) as usize];
        (s, c)
    } else {
        sin_cos(x0)
    }
}

/// `(sin d − d, cos d − 1)` through `d³` and `d⁴`, for `|d| ≤ 2⁻¹⁰` (half a grid cell): the
/// first omitted terms, `d⁵/5!` and `d⁶/6!`, are < 7.5·10⁻¹⁸ (0.07 ulp of 1) and < 10⁻²⁰
/// there.
/// Generic over the number type so that [`TrigCacheLanes`](super::trig_lanes::TrigCacheLanes)
/// performs the same operations.
#[inline(always)]
pub(super) fn small_angle_short<T: Real>(d: T) -> (T, T) {
    let d2 = d * d;
    let sm = d * d2 * T::splat(-1.0 / 6.0);
    let cm = d2 * (T::splat(-0.5) + d2 * T::splat(1.0 / 24.0));
    (sm, cm)
}

/// `(sin(x0 + d), cos(x0 + d))` from `s = sin x0`, `c = cos x0` and `(sin d − d, cos d − 1)`:
/// the angle sum of [`TrigCache`], one source for every number type.
#[inline(always)]
pub(super) fn angle_sum<T: Real>(s: T, c: T, d: T, (sm, cm): (T, T)) -> (T, T) {
    (
        s + (c * d + (c * sm + s * cm)),
        c - (s * d - (c * cm - s * sm)),
    )
}

/// `(sin d − d, cos d − 1)` by Taylor series through `d⁷` and `d⁸`, for `|d| ≤ 10⁻²`.
#[inline(always)]
fn small_angle(d: f64) -> (f64, f64) {
    let d2 = d * d;
    let sm = d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0)));
    let cm = d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0))));
    (sm, cm)
}

/// `(sin(a + d), cos(a + d))` from `s = sin a`, `c = cos a` and a small increment `d`
/// (`|d| ≤ 10⁻²`), without evaluating any trigonometric function: for stepping an angle
/// whose sine and cosine are already known.
///
/// `sin d − d` and `cos d − 1` are Taylor polynomials (through `d⁷` and `d⁸`; the first
/// omitted terms, `d⁹/9!` and `d¹⁰/10!`, are < 3·10⁻²⁴ at `|d| = 10⁻²`, i.e. < 2^-77), and the
/// angle-sum formulas are arranged as the exact leading value plus one small correction,
/// `sin(a+d) = s + (c·d + (c·(sin d − d) + s·(cos d − 1)))` and
/// `cos(a+d) = c − (s·d − (c·(cos d − 1) − s·(sin d − d)))`, so that only the final addition
/// and the rounding of `c·d` (or `s·d`, at most 10⁻² in size) contribute noticeably.
///
/// Error: with exact `s`, `c` the result is within ~0.5 ulp + 0.01·ulp(1) of the exact value;
/// the rounding already in `s` and `c` (≤ 0.5 ulp each) propagates almost unchanged. The
/// absolute error is therefore ≲ 1.5·2^-53. Measured in `tests/trig.rs` against std's
/// `sin(a + d)`, `cos(a + d)` (400 000 results each for `|d| ≤ 10⁻²` and `|d| ≤ 10⁻⁴`,
/// `a ∈ [−10, 10]`): max absolute difference 1.0·2^-53, ≤ 1 ulp on every result with
/// magnitude ≥ ¼, 99.90 % (`10⁻²`) / 99.998 % (`10⁻⁴`) of all results within 1 ulp and ~75 %
/// identical; the rest are results near a zero of sin or cos, where a fixed absolute error
/// is many ulps of the (small) result. Repeated stepping accumulates these errors (a random
/// walk in `s² + c²`); re-seed from [`sin_cos`] every so often, or use a [`TrigCache`]. Accuracy degrades quickly for `|d| > 10⁻²`.
#[inline(always)]
pub fn sin_cos_add(s: f64, c: f64, d: f64) -> (f64, f64) {
    let (sm, cm) = small_angle(d);
    let sn = s + (c * d + (c * sm + s * cm));
    let cn = c - (s * d - (c * cm - s * sm));
    (sn, cn)
}

/// The sine and cosine of the grid point nearest to the last angle (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrigCache {
    /// The grid point, a multiple of [`GRID`].
    pub(super) x0: f64,
    pub(super) sin: f64,
    pub(super) cos: f64,
}

impl Default for TrigCache {
    /// The grid point 0.
    fn default() -> Self {
        prepare_grid_table();
        Self {
            x0: 0.0,
            sin: 0.0,
            cos: 1.0,
        }
    }
}

impl TrigCache {
    /// A cache at the grid point 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// `(x − x0, sin x0, cos x0)` for the grid point `x0` nearest to `x`, refilling the cache
    /// when `x` left its cell; `None` outside the cached range (then evaluate directly).
    ///
    /// The range is checked only on a refill: the cached `x0` is always in range, and an
    /// out-of-range, infinite or NaN `x` never rounds to it (its `x0` is huge, ±∞ or NaN).
    #[inline(always)]
    fn offset(&mut self, x: f64) -> Option<(f64, f64, f64)> {
        // x·2⁹ rounded to an integer (exact for |x·2⁹| < 2⁵¹), times 2⁻⁹.
        let x0 = ((x * GRID_INV + TOINT) - TOINT) * GRID;
        if x0 != self.x0 {
            // NaN compares false: out of range too.
            if x.abs() <= CACHE_LIMIT {
                self.refill(x0);
            } else {
                return None;
            }
        }
        // `self.x0`, not `x0` (the same bits now, as the grid never yields −0): the rounding
        // then only feeds the (predicted) branch, and stays off the data path of the result.
        Some((x - self.x0, self.sin, self.cos))
    }

    #[inline(never)]
    fn refill(&mut self, x0: f64) {
        let (sin, cos) = grid_sin_cos(x0);
        *self = Self { x0, sin, cos };
    }

    /// `sin x`, within ≈ 1.7e-16 of exact (module docs).
    #[inline(always)]
    pub fn sin(&mut self, x: f64) -> f64 {
        match self.offset(x) {
            Some((d, s, c)) => angle_sum(s, c, d, small_angle_short(d)).0,
            None => sin(x),
        }
    }

    /// `(sin x, cos x)`, each within ≈ 1.7e-16 of exact (module docs).
    #[inline(always)]
    pub fn sin_cos(&mut self, x: f64) -> (f64, f64) {
        match self.offset(x) {
            Some((d, s, c)) => angle_sum(s, c, d, small_angle_short(d)),
            None => sin_cos(x),
        }
    }
}

/// Two [`TrigCache`]s side by side (struct of arrays), for two angles evaluated together:
/// written lane by lane so that the compiler can keep both in one SIMD register. Each lane
/// gives exactly the bits of a [`TrigCache`] at the same angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrigCache2 {
    x0: [f64; 2],
    sin: [f64; 2],
    cos: [f64; 2],
}

impl Default for TrigCache2 {
    /// Both at the grid point 0.
    fn default() -> Self {
        prepare_grid_table();
        Self {
            x0: [0.0; 2],
            sin: [0.0; 2],
            cos: [1.0; 2],
        }
    }
}

impl TrigCache2 {
    /// Both caches at the grid point 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// Lane `i` as a [`TrigCache`].
    #[inline(always)]
    fn lane(&self, i: usize) -> TrigCache {
        TrigCache {
            x0: self.x0[i],
            sin: self.sin[i],
            cos: self.cos[i],
        }
    }

    /// Both angles through a [`TrigCache`] each, writing the caches back (the slow path:
    /// a refill or an angle out of range).
    #[inline(never)]
    fn each<T>(&mut self, x: [f64; 2], f: impl Fn(&mut TrigCache, f64) -> T) -> [T; 2] {
        let mut eval = |i: usize| {
            let mut c = self.lane(i);
            let v = f(&mut c, x[i]);
            (self.x0[i], self.sin[i], self.cos[i]) = (c.x0, c.sin, c.cos);
            v
        };
        let a = eval(0);
        [a, eval(1)]
    }

    /// `[x1 − x0_1, x2 − x0_2]` when both angles are in the cached cells.
    #[cfg_attr(all(target_arch = "x86_64", target_feature = "sse2"), allow(dead_code))]
    #[inline(always)]
    fn hits(&self, x: [f64; 2]) -> Option<[f64; 2]> {
        let x0 = [
            ((x[0] * GRID_INV + TOINT) - TOINT) * GRID,
            ((x[1] * GRID_INV + TOINT) - TOINT) * GRID,
        ];
        if x0[0] == self.x0[0] && x0[1] == self.x0[1] {
            // From the cached grid points, as in `TrigCache::offset`.
            Some([x[0] - self.x0[0], x[1] - self.x0[1]])
        } else {
            None
        }
    }

    /// `[sin x1, sin x2]`, the bits of [`TrigCache::sin`] lane by lane.
    #[inline(always)]
    pub fn sin(&mut self, x: [f64; 2]) -> [f64; 2] {
        match self.hit(x) {
            Some((sin, _)) => sin,
            None => self.each(x, TrigCache::sin),
        }
    }

    /// `[(sin x1, cos x1), (sin x2, cos x2)]`, the bits of [`TrigCache::sin_cos`] lane by lane.
    #[inline(always)]
    pub fn sin_cos(&mut self, x: [f64; 2]) -> [(f64, f64); 2] {
        match self.hit(x) {
            Some((s, c)) => [(s[0], c[0]), (s[1], c[1])],
            None => self.each(x, TrigCache::sin_cos),
        }
    }

    /// `([sin x1, sin x2], [cos x1, cos x2])` when both angles are in the cached cells (a
    /// caller that needs only the sines leaves the cosines to dead-code elimination).
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    #[inline(always)]
    fn hit(&self, x: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
        let d = self.hits(x)?;
        let (mut s, mut c) = ([0.0; 2], [0.0; 2]);
        for i in 0..2 {
            (s[i], c[i]) = angle_sum(self.sin[i], self.cos[i], d[i], small_angle_short(d[i]));
        }
        Some((s, c))
    }

    /// [`Self::hit`] in the two lanes of SSE2 registers: the same IEEE operations as
    /// [`Self::hits`], [`small_angle_short`] and [`angle_sum`] on each lane (so the same
    /// bits), with one packed comparison and one branch for both cells.
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    #[inline(always)]
    fn hit(&self, x: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
        use core::arch::x86_64::{
            _mm_add_pd, _mm_cmpneq_pd, _mm_loadu_pd, _mm_movemask_pd, _mm_mul_pd, _mm_set1_pd,
            _mm_storeu_pd, _mm_sub_pd,
        };
        // SAFETY: SSE2 is enabled (this function exists only with `target_feature = "sse2"`);
        // the loads and stores touch `[f64; 2]`s only (unaligned forms).
        unsafe {
            let k = _mm_set1_pd;
            let xv = _mm_loadu_pd(x.as_ptr());
            let rounded = _mm_sub_pd(_mm_add_pd(_mm_mul_pd(xv, k(GRID_INV)), k(TOINT)), k(TOINT));
            let x0 = _mm_loadu_pd(self.x0.as_ptr());
            // `!=` is true for NaN too, as in `hits`.
            if _mm_movemask_pd(_mm_cmpneq_pd(_mm_mul_pd(rounded, k(GRID)), x0)) != 0 {
                return None;
            }
            let d = _mm_sub_pd(xv, x0);
            let d2 = _mm_mul_pd(d, d);
            let sm = _mm_mul_pd(_mm_mul_pd(d, d2), k(-1.0 / 6.0));
            let cm = _mm_mul_pd(d2, _mm_add_pd(k(-0.5), _mm_mul_pd(d2, k(1.0 / 24.0))));
            let (s, c) = (
                _mm_loadu_pd(self.sin.as_ptr()),
                _mm_loadu_pd(self.cos.as_ptr()),
            );
            let sin = _mm_add_pd(
                s,
                _mm_add_pd(
                    _mm_mul_pd(c, d),
                    _mm_add_pd(_mm_mul_pd(c, sm), _mm_mul_pd(s, cm)),
                ),
            );
            let cos = _mm_sub_pd(
                c,
                _mm_sub_pd(
                    _mm_mul_pd(s, d),
                    _mm_sub_pd(_mm_mul_pd(c, cm), _mm_mul_pd(s, sm)),
                ),
            );
            let (mut so, mut co) = ([0.0; 2], [0.0; 2]);
            _mm_storeu_pd(so.as_mut_ptr(), sin);
            _mm_storeu_pd(co.as_mut_ptr(), cos);
            Some((so, co))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded xorshift stream in `[0, 1)`.
    fn uniform(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The table holds `sin_cos`'s own bits at every grid point it covers, and the points
    /// just beyond it (computed) have them too: a refill's bits do not depend on the table.
    #[test]
    fn grid_table_is_sin_cos() {
        let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
        let half = TABLE_HALF as i64;
        for k in -half - 3..=half + 3 {
            let x0 = k as f64 * GRID;
            assert_eq!(bits(grid_sin_cos(x0)), bits(sin_cos(x0)), "k = {k}");
        }
        assert_eq!(TABLE_LIMIT, half as f64 * GRID);
        for x0 in [1e3, -1e3, 0.5 * CACHE_LIMIT, -CACHE_LIMIT] {
            assert_eq!(bits(grid_sin_cos(x0)), bits(sin_cos(x0)), "x0 = {x0}");
        }
    }

    /// Within 2e-16 of std's `sin x`, `cos x` (std is within 0.5 ulp ≤ 1.1e-16 of the exact
    /// values, the angle sum within 1.7e-16), on random angles (mostly refills) and on a slow
    /// walk (mostly hits); and a function of `x` alone: a fresh cache gives the same bits.
    #[test]
    fn matches_direct_and_is_pure() {
        let mut rng = 0x9E37_79B9_7F4A_7C15;
        let mut cache = TrigCache::new();
        let mut worst: f64 = 0.0;
        let mut x = -3.0;
        for i in 0..400_000 {
            let y = if i % 2 == 0 {
                x += 1e-4 * uniform(&mut rng);
                x
            } else {
                let scale = [1e-3, 1.0, 30.0, 1e6][(uniform(&mut rng) * 4.0) as usize];
                scale * (2.0 * uniform(&mut rng) - 1.0)
            };
            let (s, c) = cache.sin_cos(y);
            assert_eq!(cache.sin(y).to_bits(), s.to_bits());
            let fresh = TrigCache::new().sin_cos(y);
            assert_eq!(
                (fresh.0.to_bits(), fresh.1.to_bits()),
                (s.to_bits(), c.to_bits())
            );
            worst = worst.max((s - y.sin()).abs()).max((c - y.cos()).abs());
        }
        assert!(worst <= 2e-16, "worst = {worst:e}");
    }

    /// Each lane of a [`TrigCache2`] gives the bits of a [`TrigCache`]: both hit, one or both
    /// refill, one lane out of range or NaN.
    #[test]
    fn pair_is_two_caches() {
        let mut rng = 0x1234_5678_9ABC_DEF1;
        let mut pair = TrigCache2::new();
        let (mut x, mut y) = (0.3, -7.0);
        for i in 0..200_000 {
            x += 3e-4 * uniform(&mut rng);
            y -= 1e-4 * uniform(&mut rng);
            let v = match i % 97 {
                0 => [x, f64::NAN],
                1 => [1e12, y],
                2 => [100.0 * uniform(&mut rng), y],
                _ => [x, y],
            };
            let s = pair.sin(v);
            let sc = pair.sin_cos(v);
            for k in 0..2 {
                let want = TrigCache::new().sin_cos(v[k]);
                assert_eq!(s[k].to_bits(), want.0.to_bits(), "{v:?}");
                assert_eq!(
                    (sc[k].0.to_bits(), sc[k].1.to_bits()),
                    (want.0.to_bits(), want.1.to_bits())
                );
            }
        }
    }

    /// The short series agrees with the long one to < 7.5e-18 on the whole cell.
    #[test]
    fn short_series_is_enough() {
        let mut d = -GRID / 2.0;
        while d <= GRID / 2.0 {
            let (a, b) = (small_angle_short(d), small_angle(d));
            assert!(
                (a.0 - b.0).abs() <= 7.5e-18 && (a.1 - b.1).abs() <= 1e-20,
                "d = {d:e}"
            );
            d += GRID / 5000.0;
        }
    }

    /// Cell boundaries (ties round to even; there the omitted `d⁵/5!` is ≈ 7.4e-18), tiny
    /// angles, and the direct path beyond the range
    /// and for ±∞ and NaN.
    #[test]
    fn edges() {
        let mut cache = TrigCache::new();
        for x in [
            GRID / 2.0,
            -GRID / 2.0,
            1.5 * GRID,
            1e-300,
            -1e-20,
            0.0,
            -0.0,
        ] {
            let (s, c) = cache.sin_cos(x);
            assert!(
                (s - x.sin()).abs() <= 1e-17 && (c - x.cos()).abs() <= 2e-16,
                "{x:e}"
            );
        }
        for x in [CACHE_LIMIT * 2.0, -1e300, f64::INFINITY, f64::NAN] {
            let (s, c) = cache.sin_cos(x);
            let (ds, dc) = sin_cos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (ds.to_bits(), dc.to_bits()),
                "{x:e}"
            );
            assert_eq!(cache.sin(x).to_bits(), sin(x).to_bits());
        }
        // A NaN does not poison the cache.
        assert!((cache.sin(0.5) - 0.5f64.sin()).abs() <= 2e-16);
    }
}
