//! The number type of the arithmetic kernels that both the scalar simulator (`f64`) and the
//! batched one ([`Lanes<L>`], one closed loop per lane; docs/batch.md) run.
//!
//! A kernel written once over [`Real`] performs the same IEEE operations in the same order for
//! either type, so lane `j` of its `Lanes<L>` result has exactly the bits of its `f64` result
//! on lane `j`'s inputs: the two paths are identical by construction, not by a test alone.

use std::ops::{Add, Div, Mul, Neg, Sub};

use super::lanes::Lanes;

/// `f64`, or `f64`s side by side, with IEEE `+ − × ÷`, negation and our [`super::sin_cos`].
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The constant `v` (in every lane).
    fn splat(v: f64) -> Self;
    /// `(sin, cos)` by our [`super::sin_cos`] (per lane), as URDF chains' ABA computes its joint
    /// rotations, so that the lanes have its bits.
    fn sin_cos(self) -> (Self, Self);
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        super::sin_cos(self)
    }
}

impl<const L: usize> Real for Lanes<L> {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes::splat(v)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let mut s = self;
        let mut c = self;
        for j in 0..L {
            (s.0[j], c.0[j]) = super::sin_cos(self.0[j]);
        }
        (s, c)
    }
}
