//! Sines and cosines of angles close to one whose sine and cosine are known.
//!
//! The four RK4 stages of one simulation step evaluate the same trigonometric terms at angles
//! that differ by `O(h)` (`h = 10⁻⁴` s at 10 kHz). An [`Anchor`] keeps `sin x` and `cos x` of the
//! first stage's angle `x`; a later stage's angle `y` is then `x + d` with `d = y − x`, and
//! [`sin_cos_add`] gives `sin y`, `cos y` by the angle-sum formula with short Taylor series for
//! `sin d` and `cos d`: about a third of the cost of a full [`sin_cos`] (no argument reduction,
//! no quadrant logic).
//!
//! Accuracy: `d = y − x` is exact when `y` and `x` are within a factor 2 of each other
//! (Sterbenz), and otherwise off by at most half an ulp of `max(|x|, |y|) ≤` [`ANCHOR_REACH`]
//! (≤ 1e-18 absolute). The result is within ≈ 1.5·2⁻⁵³ ≈ 1.7e-16 absolute of the exact
//! `sin y`, `cos y` (see [`sin_cos_add`]), against ≈ 0.5–1 ulp for a direct evaluation, and it
//! depends only on `x` and `y`. For `|d| >` [`ANCHOR_REACH`], and for non-finite `x` or `y`,
//! the functions evaluate `sin y` (and `cos y`) directly, so NaN and ±∞ behave as in
//! [`sin`] and [`sin_cos`].

use super::trig::{sin, sin_cos};

/// Largest `|y − x|` evaluated by the angle-sum formula; beyond it, directly. [`sin_cos_add`]
/// keeps its accuracy up to 10⁻² (its Taylor series omit terms below 2⁻⁷⁷ there).
pub const ANCHOR_REACH: f64 = 1e-2;

/// An angle `x` (rad) with its sine and cosine, for evaluating nearby angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    x: f64,
    sin: f64,
    cos: f64,
}

impl Default for Anchor {
    /// The angle 0.
    fn default() -> Self {
        Self {
            x: 0.0,
            sin: 0.0,
            cos: 1.0,
        }
    }
}

/// Largest `|y − x|` for which [`Anchor`] uses the shorter series of [`small_angle_short`].
const SHORT_REACH: f64 = 1e-3;

/// `(sin d − d, cos d − 1)` through `d⁵` and `d⁴`, for `|d| ≤ 10⁻³`: the first omitted
/// terms, `d⁷/7!` and `d⁶/6!`, are < 2·10⁻²⁵ and < 1.4·10⁻²¹ (< 2⁻⁶⁹) there.
#[inline(always)]
fn small_angle_short(d: f64) -> (f64, f64) {
    let d2 = d * d;
    let sm = d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0));
    let cm = d2 * (-0.5 + d2 * (1.0 / 24.0));
    (sm, cm)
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
/// walk in `s² + c²`); re-seed from [`sin_cos`] every so often, or step from a fixed
/// [`Anchor`]. Accuracy degrades quickly for `|d| > 10⁻²`.
#[inline(always)]
pub fn sin_cos_add(s: f64, c: f64, d: f64) -> (f64, f64) {
    let (sm, cm) = small_angle(d);
    let sn = s + (c * d + (c * sm + s * cm));
    let cn = c - (s * d - (c * cm - s * sm));
    (sn, cn)
}

/// `sin(a + d)` alone, the first result of [`sin_cos_add`] (bit for bit).
#[inline(always)]
pub fn sin_add(s: f64, c: f64, d: f64) -> f64 {
    let (sm, cm) = small_angle(d);
    s + (c * d + (c * sm + s * cm))
}

impl Anchor {
    /// The angle `x` with `sin x`, `cos x` from [`sin_cos`].
    #[inline(always)]
    pub fn new(x: f64) -> Self {
        let (sin, cos) = sin_cos(x);
        Self { x, sin, cos }
    }

    /// The angle `x`.
    #[inline]
    pub fn angle(&self) -> f64 {
        self.x
    }

    /// `sin x`, bit-identical to [`sin`]`(x)`.
    #[inline]
    pub fn sin(&self) -> f64 {
        self.sin
    }

    /// `cos x`, bit-identical to [`cos`](super::cos)`(x)`.
    #[inline]
    pub fn cos(&self) -> f64 {
        self.cos
    }

    /// `sin y` for `y` near the anchor (module docs): within ≈ 1.7e-16 of the exact value.
    #[inline(always)]
    pub fn sin_near(&self, y: f64) -> f64 {
        let d = y - self.x;
        let (s, c) = (self.sin, self.cos);
        if d.abs() <= SHORT_REACH {
            let (sm, cm) = small_angle_short(d);
            s + (c * d + (c * sm + s * cm))
        } else if d.abs() <= ANCHOR_REACH {
            sin_add(s, c, d)
        } else {
            sin(y)
        }
    }

    /// `(sin y, cos y)` for `y` near the anchor (module docs).
    #[inline(always)]
    pub fn sin_cos_near(&self, y: f64) -> (f64, f64) {
        let d = y - self.x;
        let (s, c) = (self.sin, self.cos);
        if d.abs() <= SHORT_REACH {
            let (sm, cm) = small_angle_short(d);
            (
                s + (c * d + (c * sm + s * cm)),
                c - (s * d - (c * cm - s * sm)),
            )
        } else if d.abs() <= ANCHOR_REACH {
            sin_cos_add(s, c, d)
        } else {
            sin_cos(y)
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

    /// Near the anchor: within 2e-16 of std's `sin y`, `cos y` (std is within 0.5 ulp ≤ 1.1e-16
    /// of the exact values, the angle sum within 1.7e-16); beyond [`ANCHOR_REACH`], the direct
    /// evaluation bit for bit.
    #[test]
    fn near_matches_direct() {
        let mut rng = 0x9E37_79B9_7F4A_7C15;
        let mut worst: f64 = 0.0;
        for _ in 0..200_000 {
            let x = 40.0 * uniform(&mut rng) - 20.0;
            let scale = [1e-6, 1e-4, 1e-3, 1e-2][(uniform(&mut rng) * 4.0) as usize];
            let y = x + scale * (2.0 * uniform(&mut rng) - 1.0);
            let a = Anchor::new(x);
            let (s, c) = a.sin_cos_near(y);
            assert_eq!(a.sin_near(y).to_bits(), s.to_bits());
            worst = worst.max((s - y.sin()).abs()).max((c - y.cos()).abs());
        }
        assert!(worst <= 2e-16, "worst = {worst:e}");
        for (x, y) in [(0.0, 0.010_000_1), (1.0, 1.5), (3.0, -3.0), (0.5, 200.0)] {
            let a = Anchor::new(x);
            assert_eq!(a.sin_near(y).to_bits(), sin(y).to_bits(), "{x} → {y}");
            let (s, c) = a.sin_cos_near(y);
            assert_eq!((s.to_bits(), c.to_bits()), {
                let (s, c) = sin_cos(y);
                (s.to_bits(), c.to_bits())
            });
        }
    }

    /// The short series agrees with the long one to ≈ 1e-20 where it is used.
    #[test]
    fn short_series_is_enough() {
        let mut d = -SHORT_REACH;
        while d <= SHORT_REACH {
            let (a, b) = (small_angle_short(d), small_angle(d));
            assert!(
                (a.0 - b.0).abs() <= 1e-24 && (a.1 - b.1).abs() <= 2e-21,
                "d = {d:e}"
            );
            d += SHORT_REACH / 5000.0;
        }
    }

    /// Angles around zero (where `y − x` need not be exact) and across it.
    #[test]
    fn near_zero_and_signs() {
        for (x, y) in [(1e-3, -2e-3), (-5e-3, 4e-3), (0.0, 1e-300), (1e-20, 0.0)] {
            let a = Anchor::new(x);
            assert!(
                (a.sin_near(y) - y.sin()).abs() <= 2e-18,
                "{x} → {y}: {:e}",
                a.sin_near(y) - y.sin()
            );
            let (s, c) = a.sin_cos_near(y);
            assert!((s - y.sin()).abs() <= 2e-18 && (c - y.cos()).abs() <= 2e-16);
        }
        assert_eq!(Anchor::default(), Anchor::new(0.0));
    }

    /// NaN and ±∞ take the direct path.
    #[test]
    fn non_finite() {
        let a = Anchor::new(1.0);
        assert!(a.sin_near(f64::NAN).is_nan());
        assert!(a.sin_near(f64::INFINITY).is_nan());
        let (s, c) = a.sin_cos_near(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let bad = Anchor::new(f64::NAN);
        assert_eq!(bad.sin_near(0.5), sin(0.5));
    }
}
