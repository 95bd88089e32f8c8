//! A payload picked up during a run: a point mass on the last link from a time on, a step in
//! `M` and `G` the controller does not know (docs/simulation.md, "Payload").
//!
//! The simulator builds the loaded robot once ([`Manipulator::with_payload`]) and integrates
//! with it from the first sample `k` with `t_k ≥ at` on: the step from `t_k` to `t_{k+1}` is the
//! first with the payload. Before it, every operation is the unloaded run's.
//!
//! [`Manipulator::with_payload`]: crate::dynamics::Manipulator::with_payload

use crate::error::{Error, check};

/// A point mass `mass` at `com` in the last link's frame, carried from `at` on.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Payload {
    /// Time it is picked up (s).
    pub at: f64,
    /// kg
    pub mass: f64,
    /// Position in the last link's frame (m).
    pub com: [f64; 3],
}

impl Payload {
    /// Checks that the numbers are usable: `at` finite, `mass ≥ 0` finite, `com` finite.
    pub fn check(&self) -> Result<(), Error> {
        check("payload.at", self.at, "a finite time (s)", f64::is_finite)?;
        check("payload.mass", self.mass, "a finite mass ≥ 0 (kg)", |v| {
            v.is_finite() && v >= 0.0
        })?;
        for c in self.com {
            check("payload.com", c, "finite coordinates (m)", f64::is_finite)?;
        }
        Ok(())
    }
}
