//! Joint limits in the plant: hard position stops and the drive's velocity limit
//! (docs/simulation.md, "Joint limits"). [`JointStops::default`] has none.

/// Per joint position stops `(lower, upper)` and velocity limits; empty lists = none.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct JointStops {
    /// One per joint, or empty.
    pub position: Vec<Option<(f64, f64)>>,
    /// One per joint, or empty: the drive holds `|q̇_i|` to this (rad/s or m/s).
    pub velocity: Vec<Option<f64>>,
}

impl JointStops {
    /// Whether the plant has no stops.
    pub fn is_none(&self) -> bool {
        self.position.iter().all(Option::is_none) && self.velocity.iter().all(Option::is_none)
    }
}
