//! Numerical kernels written for the simulation hot path.
//!
//! - [`trig`]: fast `f64` [`sin`], [`cos`] and [`sin_cos`] (Cody–Waite reduction + fdlibm
//!   kernels), within 1 ulp of `f64::sin`/`f64::cos` and several times faster.
//! - [`anchor`]: [`sin_cos_add`] steps a known `(sin a, cos a)` by a small angle; an
//!   [`Anchor`] evaluates angles near one whose sine and cosine are known (the RK4 stages).

pub mod anchor;
pub mod trig;

pub use anchor::{ANCHOR_REACH, Anchor, sin_add, sin_cos_add};
pub use trig::{FAST_PATH_LIMIT, cos, sin, sin_cos};
