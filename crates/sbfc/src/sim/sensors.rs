//! What the controller measures: encoder quantisation, noise, bias and the velocity source
//! (docs/sensors.md). [`Sensors::default`] is ideal: the controller sees the exact state.
//!
//! At control sample `m` (step `k = m · control_every`), joint `i` reads
//!
//! - position: `q_m = quantise(q + bias) + n_q`, `quantise(x) = r · round(x / r)` (`r` the
//!   encoder quantum; `r = 0`: not quantised), so `|quantise(x) − x| ≤ r/2`;
//! - velocity from a sensor ([`VelocitySource::Sensor`]): `q̇_m = q̇ + n_q̇`;
//! - velocity without a sensor ([`VelocitySource::Difference`]): filtered backward differences
//!   of `q_m` at the control period `Ts`,
//!   `v_m = α v_{m−1} + (1 − α)(q_m,m − q_m,m−1)/Ts`, `α = exp(−2π f_c Ts)`,
//!   with `v = 0` at the first measurement (no earlier reading to difference).
//!
//! `n_q ~ N(0, noise_q²)` and `n_q̇ ~ N(0, noise_qd²)` come from ChaCha8 stream `m` of
//! [`Sensors::seed`]: per joint, in joint order, two 64-bit words turned by Box–Muller into
//! the pair `(n_q, n_q̇)`. The noise of a sample is thus a function of the seed, the sample
//! index and the joint alone: reproducible, independent of the thread count and of where a run
//! was resumed.

use std::f64::consts::TAU;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::dynamics::Joint;
use crate::error::{Error, check, check_len};

/// One joint's sensor. Every field at 0 is an ideal sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct JointSensor {
    /// Encoder quantum (rad or m per count), `≥ 0`; 0 = not quantised. An encoder of `N`
    /// counts per revolution has `2π / N`.
    pub resolution: f64,
    /// Standard deviation of the Gaussian noise on `q` (rad or m), `≥ 0`.
    pub noise_q: f64,
    /// Standard deviation of the Gaussian noise on `q̇` from a velocity sensor (rad/s or m/s),
    /// `≥ 0`; must be 0 with [`VelocitySource::Difference`] (there is no velocity sensor).
    pub noise_qd: f64,
    /// Constant offset of the position reading (rad or m), added before quantisation.
    pub bias: f64,
}

/// Where the measured `q̇` comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocitySource {
    /// A velocity sensor: the true `q̇`, plus its noise.
    #[default]
    Sensor,
    /// No velocity sensor: first-order low-pass filtered backward differences of the measured
    /// `q` (module docs, docs/sensors.md).
    Difference {
        /// Cut-off `f_c` of the first-order low-pass filter (Hz), `> 0`.
        cutoff: f64,
    },
}

/// The sensors of every joint.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Sensors {
    /// One per joint; empty = ideal sensors on every joint.
    pub joints: Vec<JointSensor>,
    pub velocity: VelocitySource,
    /// Seed of the noise (module docs).
    pub seed: u64,
}

impl Sensors {
    /// Whether the controller sees the exact state.
    pub fn is_ideal(&self) -> bool {
        self.joints.iter().all(|j| *j == JointSensor::default())
            && self.velocity == VelocitySource::Sensor
    }

    /// Checks the settings for a robot with these `joints`: one sensor per joint (or none),
    /// quanta and noise finite and `≥ 0`, biases finite, a cut-off finite and `> 0`, and no
    /// velocity noise without a velocity sensor.
    pub fn check(&self, joints: &[Joint]) -> Result<(), Error> {
        if !self.joints.is_empty() {
            check_len("sensors.joints", self.joints.len(), joints.len())?;
        }
        let difference = matches!(self.velocity, VelocitySource::Difference { .. });
        for (i, (s, j)) in self.joints.iter().zip(joints).enumerate() {
            let non_negative = |v: f64| v.is_finite() && v >= 0.0;
            let at = |e: Error| e.at_joint(i, &j.name);
            check(
                "sensors.resolution",
                s.resolution,
                "a finite quantum ≥ 0 (rad or m per count)",
                non_negative,
            )
            .map_err(at)?;
            check(
                "sensors.noise_q",
                s.noise_q,
                "a finite standard deviation ≥ 0",
                non_negative,
            )
            .map_err(at)?;
            check(
                "sensors.noise_qd",
                s.noise_qd,
                "a finite standard deviation ≥ 0",
                non_negative,
            )
            .map_err(at)?;
            if difference {
                check(
                    "sensors.noise_qd",
                    s.noise_qd,
                    "0: with velocity from differences there is no velocity sensor",
                    |v| v == 0.0,
                )
                .map_err(at)?;
            }
            check("sensors.bias", s.bias, "a finite offset", f64::is_finite).map_err(at)?;
        }
        if let VelocitySource::Difference { cutoff } = self.velocity {
            check(
                "sensors.cutoff",
                cutoff,
                "a finite cut-off frequency > 0 (Hz)",
                |v| v.is_finite() && v > 0.0,
            )?;
        }
        Ok(())
    }

    /// The readings and filter memory of `n` joints at control period `ts` (s), before the
    /// first measurement.
    pub fn state(&self, n: usize, ts: f64) -> SensorState {
        let alpha = match self.velocity {
            VelocitySource::Sensor => 0.0,
            VelocitySource::Difference { cutoff } => crate::math::exp(-TAU * cutoff * ts),
        };
        SensorState {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            previous: vec![0.0; n],
            primed: false,
            alpha,
            ts,
            noisy: self
                .joints
                .iter()
                .any(|j| j.noise_q > 0.0 || j.noise_qd > 0.0),
            rng: ChaCha8Rng::seed_from_u64(self.seed),
        }
    }

    /// Control sample `m`'s readings of the true `(q, q̇)` into `state` (module docs): the
    /// noise of stream `m`, the filter advanced by one control period. Does not allocate.
    pub fn measure(&self, state: &mut SensorState, m: u64, q: &[f64], qd: &[f64]) {
        let n = state.q.len();
        debug_assert!(q.len() == n && qd.len() == n);
        let mut rng = state.rng.clone();
        rng.set_stream(m);
        let ideal = JointSensor::default();
        for i in 0..n {
            let s = self.joints.get(i).unwrap_or(&ideal);
            let (z_q, z_qd) = if state.noisy {
                normal_pair(rng.next_u64(), rng.next_u64())
            } else {
                (0.0, 0.0)
            };
            let q_m = quantise(q[i] + s.bias, s.resolution) + s.noise_q * z_q;
            state.qd[i] = match self.velocity {
                VelocitySource::Sensor => qd[i] + s.noise_qd * z_qd,
                VelocitySource::Difference { .. } if !state.primed => 0.0,
                VelocitySource::Difference { .. } => {
                    let a = state.alpha;
                    a * state.qd[i] + (1.0 - a) * (q_m - state.previous[i]) / state.ts
                }
            };
            state.q[i] = q_m;
            state.previous[i] = q_m;
        }
        state.primed = true;
    }
}

/// `r · round(x / r)`, `x` itself for `r = 0`: the nearest multiple of the quantum (halves away
/// from zero), within `r/2` of `x`.
#[inline]
fn quantise(x: f64, r: f64) -> f64 {
    if r > 0.0 { r * (x / r).round() } else { x }
}

/// Two independent standard normal numbers from two uniform 64-bit words (Box–Muller):
/// `u1 = (⌊a/2¹¹⌋ + ½)/2⁵³ ∈ (0, 1)`, `u2 = ⌊b/2¹¹⌋/2⁵³ ∈ [0, 1)`,
/// `(√(−2 ln u1) cos 2πu2, √(−2 ln u1) sin 2πu2)`.
fn normal_pair(a: u64, b: u64) -> (f64, f64) {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    let u1 = ((a >> 11) as f64 + 0.5) * SCALE;
    let u2 = (b >> 11) as f64 * SCALE;
    let r = (-2.0 * crate::math::ln(u1)).sqrt();
    let (s, c) = crate::math::sin_cos(TAU * u2);
    (r * c, r * s)
}

/// What the sensors read at the last control sample, and the difference filter's memory.
/// Made by [`Sensors::state`]; [`SensorState::reset`] returns it to before the first
/// measurement.
#[derive(Clone, Debug)]
pub struct SensorState {
    q: Vec<f64>,
    qd: Vec<f64>,
    /// `q_m` of the last measurement (the difference filter's memory).
    previous: Vec<f64>,
    /// Whether there was a measurement since the last reset.
    primed: bool,
    /// `α = exp(−2π f_c Ts)` (0 with a velocity sensor).
    alpha: f64,
    ts: f64,
    /// Whether any joint has noise (else no number is drawn).
    noisy: bool,
    /// Stream 0 of the seed, never advanced: each measurement clones it onto its own stream.
    rng: ChaCha8Rng,
}

impl SensorState {
    /// Measured positions `q_m` (rad or m).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Measured velocities `q̇_m` (rad/s or m/s).
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// Whether a measurement was made since [`Sensors::state`] or the last reset.
    pub fn primed(&self) -> bool {
        self.primed
    }

    /// Back to before the first measurement: the difference filter forgets its history.
    pub fn reset(&mut self) {
        self.primed = false;
        self.q.fill(0.0);
        self.qd.fill(0.0);
        self.previous.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantise_rounds_to_the_nearest_count() {
        assert_eq!(quantise(0.26, 0.1), 0.30000000000000004);
        assert_eq!(quantise(0.24, 0.1), 0.2);
        assert_eq!(quantise(-0.26, 0.1), -0.30000000000000004);
        assert_eq!(quantise(0.123, 0.0), 0.123);
    }

    #[test]
    fn normal_pairs_are_finite_at_the_ends_of_the_words() {
        for (a, b) in [(0, 0), (u64::MAX, u64::MAX), (0, u64::MAX), (u64::MAX, 0)] {
            let (x, y) = normal_pair(a, b);
            assert!(x.is_finite() && y.is_finite(), "{a} {b}: {x} {y}");
        }
        // The smallest u1 gives the largest radius √(−2 ln 2⁻⁵⁴) ≈ 8.65.
        let (x, _) = normal_pair(0, 0);
        assert!((x - (-2.0 * (0.5f64).powi(54).ln()).sqrt()).abs() < 1e-12);
    }
}
