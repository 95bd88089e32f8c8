//! How a run ends: completed, interrupted, or diverged (time, joint and value).

use super::StateBound;

/// Which part of the state left its bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Position,
    Velocity,
}

/// The state at `t` became non-finite or left its bound.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Divergence {
    /// Index of the first bad state.
    pub k: u64,
    /// Its time (s).
    pub t: f64,
    /// Joint index (0-based).
    pub joint: usize,
    pub quantity: Quantity,
    pub value: f64,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.quantity {
            Quantity::Position => "q",
            Quantity::Velocity => "q̇",
        };
        write!(
            f,
            "diverged at t = {:.4} s: joint {} {} = {}",
            self.t,
            self.joint + 1,
            what,
            self.value
        )
    }
}

/// How a run ended. Samples `0 … k−1` were observed, i.e. `[0, t_stop)`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// All `N` steps were taken.
    Completed { k: u64 },
    /// The state diverged at step `k`.
    Diverged(Divergence),
    /// An observer stopped the run; `k` samples were observed.
    Interrupted { k: u64 },
}

impl Outcome {
    /// Number of samples observed.
    pub fn samples(&self) -> u64 {
        match *self {
            Self::Completed { k } | Self::Interrupted { k } => k,
            Self::Diverged(d) => d.k,
        }
    }
}

/// The first joint whose position or velocity is non-finite or beyond the bound.
#[inline]
pub(super) fn divergence(q: &[f64], qd: &[f64], bound: StateBound) -> Option<Divergence> {
    // `|v| ≤ b` is false for NaN too: one comparison per number on the common path.
    let inside = |v: &[f64], b: f64| v.iter().all(|x| x.abs() <= b);
    if inside(q, bound.q) && inside(qd, bound.qd) {
        return None;
    }
    first_divergence(q, qd, bound)
}

/// The slow path of [`divergence`]: which joint and which quantity.
#[cold]
#[inline(never)]
fn first_divergence(q: &[f64], qd: &[f64], bound: StateBound) -> Option<Divergence> {
    let bad = |v: f64, b: f64| v.is_nan() || v.abs() > b;
    let at = |joint, quantity, value| Divergence {
        k: 0,
        t: 0.0,
        joint,
        quantity,
        value,
    };
    for (i, (&qi, &qdi)) in q.iter().zip(qd).enumerate() {
        if bad(qi, bound.q) {
            return Some(at(i, Quantity::Position, qi));
        }
        if bad(qdi, bound.qd) {
            return Some(at(i, Quantity::Velocity, qdi));
        }
    }
    None
}
