//! A payload picked up during a run: a point mass on the last link from a time on, a step in
//! `M` and `G` the controller does not know (docs/simulation.md, "Payload").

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
