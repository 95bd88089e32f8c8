//! Desired joint trajectories `x_d(t)` with analytic `ẋ_d` and `ẍ_d` (eq. 30007).
//!
//! Each joint follows `offset + amplitude · sin(ω t + phase)`. The case study's
//! `x_d = [sin(ω t) − 1, sin(ω t + π/3)]` is [`Reference::cdc2024`]. The paper writes
//! `sin(t / 4π)`; **Decision** (SPEC §4): both readings are offered, [`Omega::PiOver4`]
//! (ω = π/4 rad/s, the cited Humaloja benchmark; the default) and [`Omega::OneOver4Pi`].

use crate::error::{Error, check};
use std::f64::consts::PI;

/// The frequency of the case study's reference, by reading of the paper's `sin(t/4π)`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Omega {
    /// ω = π/4 rad/s (period 8 s).
    PiOver4,
    /// ω = 1/(4π) rad/s (period ≈ 79 s).
    OneOver4Pi,
    /// Any other ω (rad/s).
    Value(f64),
}

impl Omega {
    /// ω in rad/s.
    pub fn value(self) -> f64 {
        match self {
            Self::PiOver4 => PI / 4.0,
            Self::OneOver4Pi => 1.0 / (4.0 * PI),
            Self::Value(w) => w,
        }
    }
}

/// One joint's sinusoid `offset + amplitude · sin(omega t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Sinusoid {
    /// rad
    pub offset: f64,
    /// rad
    pub amplitude: f64,
    /// rad/s
    pub omega: f64,
    /// rad
    pub phase: f64,
}

/// A per-joint sinusoidal reference.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Reference {
    joints: Vec<Sinusoid>,
    /// `(sin phase, cos phase)` per joint: [`Reference::sample`] evaluates
    /// `sin(ω t + phase)` by the angle sum from `sin_cos(ω t)`, shared by joints with the same ω.
    #[serde(skip)]
    phases: Vec<(f64, f64)>,
}

impl Reference {
    /// Finite numbers, `omega ≥ 0`.
    pub fn new(joints: Vec<Sinusoid>) -> Result<Self, Error> {
        for s in &joints {
            let finite = |v: f64| v.is_finite();
            check("offset", s.offset, "a finite angle (rad)", finite)?;
            check("amplitude", s.amplitude, "a finite angle (rad)", finite)?;
            check("omega", s.omega, "a finite frequency ≥ 0 (rad/s)", |w| {
                w.is_finite() && w >= 0.0
            })?;
            check("phase", s.phase, "a finite angle (rad)", finite)?;
        }
        Ok(Self::from_joints(joints))
    }

    fn from_joints(joints: Vec<Sinusoid>) -> Self {
        let phases = joints.iter().map(|s| s.phase.sin_cos()).collect();
        Self { joints, phases }
    }

    /// `x_d = [sin(ω t) − 1, sin(ω t + π/3)]` (eq. 30007).
    pub fn cdc2024(omega: Omega) -> Self {
        let omega = omega.value();
        Self::from_joints(vec![
            Sinusoid {
                offset: -1.0,
                amplitude: 1.0,
                omega,
                phase: 0.0,
            },
            Sinusoid {
                offset: 0.0,
                amplitude: 1.0,
                omega,
                phase: PI / 3.0,
            },
        ])
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The sinusoids.
    pub fn joints(&self) -> &[Sinusoid] {
        &self.joints
    }

    /// `x_d(t), ẋ_d(t), ẍ_d(t)` into the three slices.
    ///
    /// `sin(ω t + phase)` and its cosine come from `sin_cos(ω t)` by the angle-sum formula
    /// with the phase's precomputed sine and cosine (one `sin_cos` for consecutive joints
    /// with the same ω; within ≈ 2e-16 of the direct evaluation, exactly `sin_cos(ω t)` for a
    /// zero phase).
    #[inline]
    pub fn sample(&self, t: f64, q_d: &mut [f64], qd_d: &mut [f64], qdd_d: &mut [f64]) {
        let mut last: Option<(f64, (f64, f64))> = None;
        for (i, (s, &(sp, cp))) in self.joints.iter().zip(&self.phases).enumerate() {
            let (s0, c0) = match last {
                Some((omega, sc)) if omega == s.omega => sc,
                _ => {
                    let sc = crate::math::sin_cos(s.omega * t);
                    last = Some((s.omega, sc));
                    sc
                }
            };
            let sin = s0 * cp + c0 * sp;
            let cos = c0 * cp - s0 * sp;
            q_d[i] = s.offset + s.amplitude * sin;
            qd_d[i] = s.amplitude * s.omega * cos;
            qdd_d[i] = -s.amplitude * s.omega * s.omega * sin;
        }
    }
}
