//! `L` values side by side: the number type of the batched simulator (docs/batch.md).
//!
//! A [`Lanes<L>`] holds one `f64` per closed loop ("lane") and its operators act lane by lane
//! with the same IEEE operation the scalar code performs, so lane `j` of any expression has
//! exactly the bits the scalar expression has on lane `j`'s values. Nothing here reorders,
//! reassociates or fuses: `a * b + c` is a multiplication then an addition, as in scalar
//! Rust (which never contracts to FMA). The loops are written so that LLVM keeps a `Lanes<L>`
//! in SIMD registers (SSE2, AVX2 or AVX-512, whatever the enclosing function was compiled
//! for; see `sim::batch`), and compiles to plain scalar code where there is no SIMD.
//!
//! Branches of the scalar code become [`Mask`]s and [`Lanes::select`]: both sides are
//! computed, each lane keeps the side its own comparison picked, so the bits are the scalar
//! branch's bits. Functions without a SIMD form here (`exp`, `tanh`, …) are applied lane by
//! lane with [`Lanes::map`], which is the scalar function itself.

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// One `f64` per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const L: usize>(pub [f64; L]);

/// One comparison result per lane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(transparent)]
pub struct Mask<const L: usize>(pub [bool; L]);

impl<const L: usize> Default for Lanes<L> {
    #[inline(always)]
    fn default() -> Self {
        Self([0.0; L])
    }
}

impl<const L: usize> Lanes<L> {
    /// `v` in every lane.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; L])
    }

    /// Lane `j` is `f(j)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }

    /// `f` applied to each lane (the scalar function: the same bits).
    #[inline(always)]
    pub fn map(self, mut f: impl FnMut(f64) -> f64) -> Self {
        let mut out = self.0;
        for v in &mut out {
            *v = f(*v);
        }
        Self(out)
    }

    /// Lane `j`'s value.
    #[inline(always)]
    pub fn lane(self, j: usize) -> f64 {
        self.0[j]
    }

    /// `|x|` per lane.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.zip(Self::default(), |a, _| a.abs())
    }

    /// `√x` per lane (correctly rounded, as `f64::sqrt`).
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.zip(Self::default(), |a, _| a.sqrt())
    }

    /// Per lane: `if mask { a } else { b }`.
    #[inline(always)]
    pub fn select(mask: Mask<L>, a: Self, b: Self) -> Self {
        let mut out = b.0;
        for j in 0..L {
            if mask.0[j] {
                out[j] = a.0[j];
            }
        }
        Self(out)
    }

    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = self.0;
        for j in 0..L {
            out[j] = f(out[j], other.0[j]);
        }
        Self(out)
    }

    #[inline(always)]
    fn compare(self, other: Self, f: impl Fn(f64, f64) -> bool) -> Mask<L> {
        let mut out = [false; L];
        for j in 0..L {
            out[j] = f(self.0[j], other.0[j]);
        }
        Mask(out)
    }

    /// `self < other` per lane (false where either is NaN).
    #[inline(always)]
    pub fn lt(self, other: Self) -> Mask<L> {
        self.compare(other, |a, b| a < b)
    }

    /// `self <= other` per lane.
    #[inline(always)]
    pub fn le(self, other: Self) -> Mask<L> {
        self.compare(other, |a, b| a <= b)
    }

    /// `self > other` per lane.
    #[inline(always)]
    pub fn gt(self, other: Self) -> Mask<L> {
        self.compare(other, |a, b| a > b)
    }

    /// `self >= other` per lane.
    #[inline(always)]
    pub fn ge(self, other: Self) -> Mask<L> {
        self.compare(other, |a, b| a >= b)
    }

    /// `self == other` per lane.
    #[inline(always)]
    pub fn eq_lanes(self, other: Self) -> Mask<L> {
        self.compare(other, |a, b| a == b)
    }

    /// `self != other` per lane (true where either is NaN).
    #[inline(always)]
    pub fn ne_lanes(self, other: Self) -> Mask<L> {
        self.compare(other, |a, b| a != b)
    }

    /// Whether each lane is finite.
    #[inline(always)]
    pub fn is_finite(self) -> Mask<L> {
        self.compare(self, |a, _| a.is_finite())
    }
}

impl<const L: usize> Mask<L> {
    /// `v` in every lane.
    #[inline(always)]
    pub fn splat(v: bool) -> Self {
        Self([v; L])
    }

    /// Whether any lane is set.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.iter().any(|&m| m)
    }

    /// Whether every lane is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0.iter().all(|&m| m)
    }

    /// Per lane `a && b`.
    #[inline(always)]
    pub fn and(self, other: Self) -> Self {
        let mut out = self.0;
        for j in 0..L {
            out[j] &= other.0[j];
        }
        Self(out)
    }

    /// Per lane `a || b`.
    #[inline(always)]
    pub fn or(self, other: Self) -> Self {
        let mut out = self.0;
        for j in 0..L {
            out[j] |= other.0[j];
        }
        Self(out)
    }

}

impl<const L: usize> std::ops::Not for Mask<L> {
    type Output = Self;
    /// Per lane `!a`.
    #[inline(always)]
    fn not(self) -> Self {
        let mut out = self.0;
        for m in &mut out {
            *m = !*m;
        }
        Self(out)
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $assign:ident, $assign_method:ident, $op:tt) => {
        impl<const L: usize> $trait for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                self.zip(rhs, |a, b| a $op b)
            }
        }
        /// A scalar operand is the same value in every lane.
        impl<const L: usize> $trait<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: f64) -> Self {
                self.zip(Lanes::splat(rhs), |a, b| a $op b)
            }
        }
        impl<const L: usize> $trait<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $method(self, rhs: Lanes<L>) -> Lanes<L> {
                Lanes::splat(self).zip(rhs, |a, b| a $op b)
            }
        }
        impl<const L: usize> $assign for Lanes<L> {
            #[inline(always)]
            fn $assign_method(&mut self, rhs: Self) {
                *self = *self $op rhs;
            }
        }
    };
}

lane_op!(Add, add, AddAssign, add_assign, +);
lane_op!(Sub, sub, SubAssign, sub_assign, -);
lane_op!(Mul, mul, MulAssign, mul_assign, *);
lane_op!(Div, div, DivAssign, div_assign, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.zip(self, |a, _| -a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_are_the_scalar_operators_lane_by_lane() {
        let a = Lanes([0.1, -3.0, 1e300, f64::NAN]);
        let b = Lanes([0.7, 2.5, 1e10, 1.0]);
        type Op = fn(f64, f64) -> f64;
        let ops: [(Op, Lanes<4>); 4] = [
            (|x, y| x + y, a + b),
            (|x, y| x - y, a - b),
            (|x, y| x * y, a * b),
            (|x, y| x / y, a / b),
        ];
        for (f, lanes) in ops {
            for j in 0..4 {
                assert_eq!(lanes.lane(j).to_bits(), f(a.lane(j), b.lane(j)).to_bits());
            }
        }
        assert_eq!((2.0 * a).lane(1), -6.0);
        assert_eq!((a - 1.0).lane(0), 0.1 - 1.0);
    }

    #[test]
    fn select_keeps_each_lanes_side_and_nan_compares_false() {
        let a = Lanes([1.0, 2.0, f64::NAN]);
        let m = a.ge(Lanes::splat(2.0));
        assert_eq!(m, Mask([false, true, false]));
        let s = Lanes::select(m, Lanes::splat(9.0), a);
        assert_eq!(s.0[..2], [1.0, 9.0]);
        assert!(s.0[2].is_nan());
        assert!(a.ne_lanes(a).0[2] && !a.is_finite().0[2]);
        assert!(m.any() && !m.all() && (!m).and(m) == Mask::splat(false));
    }
}
