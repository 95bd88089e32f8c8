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
    /// Joint index (0-based); written counting from 1.
    #[serde(serialize_with = "one_based")]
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

/// Writes a 0-based joint index counting from 1, as scenario files, CSV columns, tables and
/// messages count joints (docs/scenario.md, I5): one numbering in every output.
pub(crate) fn one_based<S: serde::Serializer>(joint: &usize, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u64(*joint as u64 + 1)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::metrics::Recovery;

    /// Issue 10: `divergence.joint` counted from 0 in `summary.json` while the CLI said
    /// "joint 1"; the JSON now counts from 1 like the scenario file, and so do `recoveries`.
    #[test]
    fn divergence_joint_in_summary_json_counts_from_1_like_the_cli() {
        let d = Divergence {
            k: 3,
            t: 0.25,
            joint: 0,
            quantity: Quantity::Velocity,
            value: f64::INFINITY,
        };
        let json = serde_json::to_value(d).unwrap();
        assert_eq!(json["joint"], 1, "{json}");
        assert!(d.to_string().contains("joint 1 "), "{d}");
        let r = Recovery {
            joint: 1,
            start: 15.0,
            threshold: 1e-3,
            recovery_time: None,
        };
        assert_eq!(serde_json::to_value(r).unwrap()["joint"], 2);
    }
}
