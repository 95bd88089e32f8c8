//! Numerical kernels written for the simulation hot path.
//!
//! - [`trig`]: fast `f64` [`sin`], [`cos`] and [`sin_cos`] (Cody–Waite reduction + fdlibm
//!   kernels), within 1 ulp of `f64::sin`/`f64::cos` and several times faster; on x86-64,
//!   `trig::avx2::sin_cos_x4`, four `sin_cos` at once with AVX2 and the same bits.
//! - [`trig_cache`]: [`sin_cos_add`] steps a known `(sin a, cos a)` by a small angle; a
//!   [`TrigCache`] evaluates slowly moving angles from the nearest point of a fixed grid.
//! - [`trig_lanes`]: [`TrigCacheLanes`], `L` [`TrigCache`]s side by side for the batched
//!   simulator, each lane with a [`TrigCache`]'s bits.
//! - [`exp`](mod@exp), [`ln`](mod@ln), [`tanh`](mod@tanh): [`exp`](fn@exp), [`expm1`],
//!   [`ln`](fn@ln) and [`tanh`](fn@tanh) for faults, adaptation, noise and friction, the same
//!   bits on every CPU.
//! - [`real`]: the number trait ([`Real`]: `f64` and `Lanes<L>`) of kernels shared by both.

// `cos`, `sin_cos_add` and the fast-path limit serve the accuracy tests and the trig benchmark
// (feature `internals`); the simulator uses the rest.
#![cfg_attr(not(feature = "internals"), allow(dead_code, unused_imports))]

pub mod exp;
pub mod lanes;
pub mod ln;
pub mod real;
pub mod tanh;
pub mod trig;
pub mod trig_cache;
pub mod trig_lanes;

pub use exp::{exp, expm1};
pub use ln::ln;
pub use real::Real;
pub use tanh::tanh;
pub use trig::{FAST_PATH_LIMIT, cos, sin, sin_cos};
pub use trig_cache::{TrigCache, TrigCache2, sin_cos_add};
pub use trig_lanes::TrigCacheLanes;

#[cfg(test)]
mod accuracy_tests;
#[cfg(test)]
mod exp_tests;
#[cfg(test)]
mod ln_tests;
#[cfg(test)]
mod tanh_tests;
