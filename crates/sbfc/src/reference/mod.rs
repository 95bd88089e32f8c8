//! Desired joint trajectories `x_d(t)` with analytic `ẋ_d` and `ẍ_d` (eq. 30007).
//!
//! Each joint follows `offset + amplitude · sin(ω t + phase)`. The case study's
//! `x_d = [sin(ω t) − 1, sin(ω t + π/3)]` is [`Reference::cdc2024`]. The paper writes
//! `sin(t / 4π)`; **Decision** D12 (docs/task.md): both readings are offered, [`Omega::PiOver4`]
//! (ω = π/4 rad/s, the cited Humaloja benchmark; the default) and [`Omega::OneOver4Pi`].

use crate::dynamics::Joint;
use crate::error::{Error, check};
use crate::math::{TrigCache, TrigCache2};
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

impl Sinusoid {
    /// `x_d, ẋ_d, ẍ_d` from `(sin, cos)` of the angle `omega t + phase`.
    #[inline(always)]
    fn write(&self, (sin, cos): (f64, f64), q_d: &mut f64, qd_d: &mut f64, qdd_d: &mut f64) {
        *q_d = self.offset + self.amplitude * sin;
        *qd_d = self.amplitude * self.omega * cos;
        *qdd_d = -self.amplitude * self.omega * self.omega * sin;
    }
}

/// Scratch of [`Reference::sample_cached`]: a trigonometric cache per joint (for two joints a
/// `TrigCache2`, both angles in one SSE2 register; the same bits).
#[derive(Clone, Debug)]
pub struct ReferenceWorkspace(Vec<TrigCache>, TrigCache2);

/// A per-joint sinusoidal reference.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Reference {
    joints: Vec<Sinusoid>,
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
        Ok(Self { joints })
    }

    /// `x_d = [sin(ω t) − 1, sin(ω t + π/3)]` (eq. 30007).
    pub fn cdc2024(omega: Omega) -> Self {
        let omega = omega.value();
        Self {
            joints: vec![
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
            ],
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The sinusoids.
    /// `Ok` if the reference stays inside every joint's position and velocity limits (the
    /// simulator has no joint stops, so a reference outside them would be tracked through the
    /// robot's own structure); the error names the joint and the limit.
    pub fn check_limits(&self, joints: &[Joint]) -> Result<(), Error> {
        self.check_position_limits(joints)?;
        self.check_velocity_limits(joints)
    }

    /// The position half of [`Reference::check_limits`] (its offset and amplitude).
    pub fn check_position_limits(&self, joints: &[Joint]) -> Result<(), Error> {
        for (i, (r, j)) in self.joints.iter().zip(joints).enumerate() {
            let moving = r.omega != 0.0;
            let amplitude = if moving { r.amplitude.abs() } else { 0.0 };
            let (low, high) = if moving {
                (r.offset - amplitude, r.offset + amplitude)
            } else {
                let at = r.offset + r.amplitude * r.phase.sin();
                (at, at)
            };
            if let Some((lo, hi)) = j.position
                && (low < lo || high > hi)
            {
                let e = Error::Model(format!(
                    "the reference spans [{low}, {high}], outside the position limits \
                     [{lo}, {hi}] (the simulator has no joint stops): change its offset or \
                     amplitude"
                ));
                return Err(e.at_joint(i, &j.name));
            }
        }
        Ok(())
    }

    /// The velocity half of [`Reference::check_limits`] (its amplitude times ω).
    pub fn check_velocity_limits(&self, joints: &[Joint]) -> Result<(), Error> {
        for (i, (r, j)) in self.joints.iter().zip(joints).enumerate() {
            let speed = r.amplitude.abs() * r.omega;
            if let Some(v) = j.velocity
                && speed > v
            {
                let e = Error::Model(format!(
                    "the reference's peak velocity |amplitude|·ω = {speed} exceeds the \
                     velocity limit {v}"
                ));
                return Err(e.at_joint(i, &j.name));
            }
        }
        Ok(())
    }

    pub fn joints(&self) -> &[Sinusoid] {
        &self.joints
    }

    /// `x_d(t), ẋ_d(t), ẍ_d(t)` into the three slices.
    #[inline]
    pub fn sample(&self, t: f64, q_d: &mut [f64], qd_d: &mut [f64], qdd_d: &mut [f64]) {
        for (i, s) in self.joints.iter().enumerate() {
            let sc = crate::math::sin_cos(s.omega * t + s.phase);
            s.write(sc, &mut q_d[i], &mut qd_d[i], &mut qdd_d[i]);
        }
    }

    /// Scratch for [`Reference::sample_cached`].
    pub fn workspace(&self) -> ReferenceWorkspace {
        ReferenceWorkspace(vec![TrigCache::new(); self.joints.len()], TrigCache2::new())
    }

    /// [`Reference::sample`] with `sin`, `cos` of each joint's angle from its cache in `ws`
    /// (within ≈ 1.7e-16 of exact; a function of `t` alone, whatever the caches saw before).
    #[inline]
    pub fn sample_cached(
        &self,
        ws: &mut ReferenceWorkspace,
        t: f64,
        q_d: &mut [f64],
        qd_d: &mut [f64],
        qdd_d: &mut [f64],
    ) {
        // The same loop for any `n`; with `n = 2` a constant the compiler unrolls it.
        #[inline(always)]
        fn each(
            n: usize,
            joints: &[Sinusoid],
            caches: &mut [TrigCache],
            t: f64,
            (q_d, qd_d, qdd_d): (&mut [f64], &mut [f64], &mut [f64]),
        ) {
            let (joints, caches) = (&joints[..n], &mut caches[..n]);
            let (q_d, qd_d, qdd_d) = (&mut q_d[..n], &mut qd_d[..n], &mut qdd_d[..n]);
            for i in 0..n {
                let (s, cache) = (&joints[i], &mut caches[i]);
                let sc = cache.sin_cos(s.omega * t + s.phase);
                s.write(sc, &mut q_d[i], &mut qd_d[i], &mut qdd_d[i]);
            }
        }
        let out = (q_d, qd_d, qdd_d);
        if let [a, b] = &self.joints[..] {
            let [sa, sb] = ws.1.sin_cos([a.omega * t + a.phase, b.omega * t + b.phase]);
            a.write(sa, &mut out.0[0], &mut out.1[0], &mut out.2[0]);
            b.write(sb, &mut out.0[1], &mut out.1[1], &mut out.2[1]);
        } else {
            each(self.joints.len(), &self.joints, &mut ws.0, t, out);
        }
    }
}
