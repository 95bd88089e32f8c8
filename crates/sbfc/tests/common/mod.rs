//! Helpers shared by the integration tests: each `tests/*.rs` is its own crate and includes
//! this with `mod common;`. Not every test uses every helper, hence `dead_code` is allowed.
//! The counting allocator is apart (`alloc_counter.rs`): a global allocator must be declared
//! only in the binaries that count.

#![allow(dead_code)]

pub mod baselines;
pub mod fixtures;
pub mod problems;

use std::ops::ControlFlow;

use sbfc::control::ControlInput;
use sbfc::sim::metrics::Phase;
use sbfc::sim::{Observer, Sample};

/// Every sample's `q`, `q̇` of a two-joint run, to compare runs bit for bit.
#[derive(Default)]
pub struct Trace(pub Vec<[f64; 4]>);

impl Observer for Trace {
    fn observe(&mut self, x: &Sample<'_>) -> ControlFlow<()> {
        self.0.push([x.q[0], x.q[1], x.qd[0], x.qd[1]]);
        ControlFlow::Continue(())
    }
}

/// `a` equals `b` to 1e-12, relative to `|b|` when `|b| > 1`.
pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

/// Both entries [`close`].
pub fn assert_close2(got: &[f64], want: [f64; 2]) {
    assert!(
        close(got[0], want[0]) && close(got[1], want[1]),
        "{got:?} vs {want:?}"
    );
}

/// A control sample at `t = 0` with period `ts`.
pub fn input<'a>(
    ts: f64,
    q: &'a [f64],
    qd: &'a [f64],
    q_d: &'a [f64],
    qd_d: &'a [f64],
    qdd_d: &'a [f64],
) -> ControlInput<'a> {
    ControlInput {
        t: 0.0,
        ts,
        q,
        qd,
        q_d,
        qd_d,
        qdd_d,
    }
}

/// The phase `[start, end)` s.
pub fn phase(name: &str, start: f64, end: f64) -> Phase {
    Phase {
        name: name.into(),
        start,
        end,
    }
}
