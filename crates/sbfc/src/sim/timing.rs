//! When a command reaches the actuators: a measurement-to-actuation delay and its jitter
//! (docs/simulation.md, "Timing"). [`Timing::default`] applies each command at its own sample.

/// Delay and jitter of the control loop. The control rate itself is `Task::control_every`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Timing {
    /// A command computed at a control sample reaches the actuators this many control periods
    /// later.
    pub delay: u32,
    /// Up to this many extra plant steps, drawn uniformly per command (seeded).
    pub jitter: u32,
    /// Seed of the jitter.
    pub seed: u64,
}

impl Timing {
    /// Whether each command is applied at its own sample.
    pub fn is_ideal(&self) -> bool {
        self.delay == 0 && self.jitter == 0
    }
}
