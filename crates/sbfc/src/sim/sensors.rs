//! What the controller measures: encoder quantisation, noise, bias and the velocity source
//! (docs/sensors.md). [`Sensors::default`] is ideal: the controller sees the exact state.

/// One joint's sensor. Every field at 0 is an ideal sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct JointSensor {
    /// Encoder quantum (rad or m per count); 0 = not quantised.
    pub resolution: f64,
    /// Standard deviation of the Gaussian noise on `q` (rad or m).
    pub noise_q: f64,
    /// Standard deviation of the Gaussian noise on `q̇` from a velocity sensor (rad/s or m/s).
    pub noise_qd: f64,
    /// Constant offset of the position reading (rad or m).
    pub bias: f64,
}

/// Where the measured `q̇` comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocitySource {
    /// A velocity sensor: the true `q̇`, plus its noise.
    #[default]
    Sensor,
    /// No velocity sensor: filtered differences of the measured `q` (docs/sensors.md).
    Difference {
        /// Cut-off of the first-order low-pass filter (Hz).
        cutoff: f64,
    },
}

/// The sensors of every joint.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Sensors {
    /// One per joint; empty = ideal sensors.
    pub joints: Vec<JointSensor>,
    pub velocity: VelocitySource,
    /// Seed of the noise.
    pub seed: u64,
}

impl Sensors {
    /// Whether the controller sees the exact state.
    pub fn is_ideal(&self) -> bool {
        self.joints.iter().all(|j| *j == JointSensor::default())
            && self.velocity == VelocitySource::Sensor
    }
}
