//! `L` [`TrigCache`]s side by side, for the batched simulator (one closed loop per lane;
//! docs/batch.md).
//!
//! Lane `j` of every result has exactly the bits a [`TrigCache`] gives for lane `j`'s angle —
//! and since a `TrigCache`'s result is a function of the angle alone, exactly the bits of the
//! scalar simulator's cache at the same angle, whatever the other lanes hold. The common case
//! (every lane still in its grid cell) is straight-line lane-wide arithmetic: the rounding to
//! the grid, a mask of the lanes whose grid point changed, and the angle sum of
//! [`TrigCache`]. Only when some lane left its cell does an out-of-line path run, per lane and
//! only on those lanes: a lane in the cached range is refilled with the scalar
//! sine and cosine of its new grid point (as [`TrigCache`] refills), a lane out of range
//! (`|x| >` [`CACHE_LIMIT`], ±∞, NaN) keeps its cache and its result is replaced by the scalar
//! [`sin`] / [`sin_cos`] of the angle (as [`TrigCache`] bypasses itself).

use super::lanes::{Lanes, Mask};
use super::trig::{sin, sin_cos};
#[cfg(doc)]
use super::trig_cache::TrigCache;
use super::trig_cache::{
    CACHE_LIMIT, GRID, GRID_INV, TOINT, angle_sum, grid_sin_cos, prepare_grid_table,
    small_angle_short,
};

/// The sine and cosine of the grid point nearest to the last angle, per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrigCacheLanes<const L: usize> {
    /// The grid points, multiples of [`GRID`](super::trig_cache::GRID).
    x0: Lanes<L>,
    sin: Lanes<L>,
    cos: Lanes<L>,
}

impl<const L: usize> Default for TrigCacheLanes<L> {
    /// Every lane at the grid point 0.
    fn default() -> Self {
        prepare_grid_table();
        Self {
            x0: Lanes::splat(0.0),
            sin: Lanes::splat(0.0),
            cos: Lanes::splat(1.0),
        }
    }
}

impl<const L: usize> TrigCacheLanes<L> {
    /// Every lane at the grid point 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// `x − x0` per lane, refilling the lanes that left their cell; the mask marks the lanes
    /// out of the cached range (their offset is meaningless: evaluate them directly).
    #[inline(always)]
    fn offset(&mut self, x: Lanes<L>) -> (Lanes<L>, Option<Mask<L>>) {
        // As `TrigCache::offset`: x·2⁹ rounded to an integer, times 2⁻⁹.
        let x0 = ((x * GRID_INV + TOINT) - TOINT) * GRID;
        let moved = x0.ne_lanes(self.x0);
        let direct = if moved.any() {
            Some(self.refill(&x, &x0, moved))
        } else {
            None
        };
        (x - self.x0, direct)
    }

    /// The lanes in `moved`: a refill from their grid point, or (out of range) marked direct.
    #[inline(never)]
    fn refill(&mut self, x: &Lanes<L>, x0: &Lanes<L>, moved: Mask<L>) -> Mask<L> {
        let mut direct = Mask::splat(false);
        // Over the moved lanes only (usually one): no branch per lane on which ones moved.
        let mut bits = (0..L).fold(0u64, |b, j| b | (u64::from(moved.0[j]) << j));
        while bits != 0 {
            let j = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            // NaN fails the comparison: out of range too.
            if x.0[j].abs() <= CACHE_LIMIT {
                let (s, c) = grid_sin_cos(x0.0[j]);
                (self.x0.0[j], self.sin.0[j], self.cos.0[j]) = (x0.0[j], s, c);
            } else {
                direct.0[j] = true;
            }
        }
        direct
    }

    /// `sin x` per lane: the bits of [`TrigCache::sin`] lane by lane.
    #[inline(always)]
    pub fn sin(&mut self, x: Lanes<L>) -> Lanes<L> {
        let (d, direct) = self.offset(x);
        let mut s = angle_sum(self.sin, self.cos, d, small_angle_short(d)).0;
        if let Some(direct) = direct
            && direct.any()
        {
            direct_sin(&mut s, &x, direct);
        }
        s
    }

    /// `(sin x, cos x)` per lane: the bits of [`TrigCache::sin_cos`] lane by lane.
    #[inline(always)]
    pub fn sin_cos(&mut self, x: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        let (d, direct) = self.offset(x);
        let (mut s, mut c) = angle_sum(self.sin, self.cos, d, small_angle_short(d));
        if let Some(direct) = direct
            && direct.any()
        {
            direct_sin_cos(&mut s, &mut c, &x, direct);
        }
        (s, c)
    }
}

/// The lanes out of the cached range: [`sin`] of the angle.
#[cold]
#[inline(never)]
fn direct_sin<const L: usize>(s: &mut Lanes<L>, x: &Lanes<L>, direct: Mask<L>) {
    for j in 0..L {
        if direct.0[j] {
            s.0[j] = sin(x.0[j]);
        }
    }
}

/// The lanes out of the cached range: [`sin_cos`] of the angle.
#[cold]
#[inline(never)]
fn direct_sin_cos<const L: usize>(
    s: &mut Lanes<L>,
    c: &mut Lanes<L>,
    x: &Lanes<L>,
    direct: Mask<L>,
) {
    for j in 0..L {
        if direct.0[j] {
            (s.0[j], c.0[j]) = sin_cos(x.0[j]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::trig_cache::TrigCache;
    use super::*;

    /// A seeded xorshift stream in `[0, 1)`.
    fn uniform(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Lane by lane, `sin` and `sin_cos` against a scalar [`TrigCache`] per lane that saw the
    /// same angles (its bits are a function of the angle alone; a fresh one is checked too).
    fn check<const L: usize>(
        lanes: &mut TrigCacheLanes<L>,
        scalar: &mut [TrigCache; L],
        x: Lanes<L>,
    ) {
        let s = lanes.sin(x);
        let (s2, c2) = lanes.sin_cos(x);
        for j in 0..L {
            let want = scalar[j].sin_cos(x.0[j]);
            let bits = |v: (f64, f64)| (v.0.to_bits(), v.1.to_bits());
            assert_eq!(bits((s2.0[j], c2.0[j])), bits(want), "lane {j} of {x:?}");
            assert_eq!(s.0[j].to_bits(), scalar[j].sin(x.0[j]).to_bits(), "{x:?}");
            assert_eq!(bits(TrigCache::new().sin_cos(x.0[j])), bits(want));
        }
    }

    /// Slowly moving angles (mostly hits, a lane crossing a cell now and then), jumps of one
    /// lane or all, and lanes out of range among lanes in range. `inline(always)`: inside a
    /// `#[target_feature]` function it is compiled with that function's features.
    #[inline(always)]
    fn walk<const L: usize>(seed: u64) {
        let mut rng = seed;
        let mut lanes = TrigCacheLanes::<L>::new();
        let mut scalar = [TrigCache::new(); L];
        let mut x = Lanes::<L>::from_fn(|j| 0.3 * j as f64 - 1.0);
        let odd = [
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            2.0 * CACHE_LIMIT,
            -1e300,
        ];
        for i in 0..50_000 {
            for j in 0..L {
                x.0[j] += (2e-4 * j as f64 + 1e-4) * (uniform(&mut rng) - 0.3);
            }
            let mut v = x;
            match i % 53 {
                0 => v.0[i % L] = 100.0 * (2.0 * uniform(&mut rng) - 1.0),
                1 => v = Lanes::from_fn(|_| 30.0 * (2.0 * uniform(&mut rng) - 1.0)),
                2 => v.0[(i / 53) % L] = odd[(i / 53) % odd.len()],
                3 => v = Lanes::from_fn(|j| odd[(i + j) % odd.len()]),
                _ => {}
            }
            check(&mut lanes, &mut scalar, v);
        }
    }

    #[test]
    fn each_lane_is_a_trig_cache() {
        walk::<1>(0x9E37_79B9_7F4A_7C15);
        walk::<2>(0x1234_5678_9ABC_DEF1);
        walk::<4>(0x0F0F_1234_AAAA_5555);
        walk::<8>(0xDEAD_BEEF_0123_4567);
    }

    /// The same compiled for AVX2 and AVX-512, as the batched simulator compiles it.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn each_lane_is_a_trig_cache_with_avx() {
        #[target_feature(enable = "avx2")]
        fn avx2() {
            walk::<4>(0x2468_ACE0_1357_9BDF);
        }
        #[target_feature(enable = "avx512f")]
        fn avx512() {
            walk::<8>(0x0BAD_F00D_1234_5678);
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            unsafe { avx2() };
        }
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F.
            unsafe { avx512() };
        }
    }

    /// Zero of both signs, cell boundaries, the range limit and beyond, ±∞ and NaN, in every
    /// lane position; a NaN lane leaves its cache usable.
    #[test]
    fn edges() {
        fn edges_for<const L: usize>() {
            let xs = [
                0.0,
                -0.0,
                GRID / 2.0,
                -GRID / 2.0,
                1.5 * GRID,
                CACHE_LIMIT,
                -CACHE_LIMIT,
                f64::from_bits(CACHE_LIMIT.to_bits() + 1),
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1e-300,
                0.5,
            ];
            let mut lanes = TrigCacheLanes::<L>::new();
            let mut scalar = [TrigCache::new(); L];
            for (i, _) in xs.iter().enumerate() {
                for shift in 0..L {
                    let v = Lanes::from_fn(|j| xs[(i + j * (shift + 1)) % xs.len()]);
                    check(&mut lanes, &mut scalar, v);
                    check(&mut lanes, &mut scalar, Lanes::splat(0.5));
                }
            }
        }
        edges_for::<1>();
        edges_for::<2>();
        edges_for::<4>();
        edges_for::<8>();
    }
}
