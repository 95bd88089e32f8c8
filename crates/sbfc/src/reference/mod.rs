//! Desired joint trajectories `x_d(t)` with analytic `ẋ_d` and `ẍ_d` (eq. 30007).
//!
//! Four kinds (docs/task.md, "Reference"): per-joint sinusoids (the paper's), waypoint moves
//! by quintic polynomials ([`Reference::quintic`]) or synchronous trapezoidal velocity
//! profiles ([`Reference::trapezoidal`]), and a recorded trajectory ([`Reference::recorded`]).
//!
//! A sinusoid joint follows `offset + amplitude · sin(ω t + phase)`. The case study's
//! `x_d = [sin(ω t) − 1, sin(ω t + π/3)]` is [`Reference::cdc2024`]. The paper writes
//! `sin(t / 4π)`; **Decision** D12 (docs/task.md): both readings are offered, [`Omega::PiOver4`]
//! (ω = π/4 rad/s, the cited Humaloja benchmark; the default) and [`Omega::OneOver4Pi`].

use crate::dynamics::Joint;
use crate::error::{Error, check};
use crate::math::{TrigCache, TrigCache2};
use std::f64::consts::PI;

mod recorded;
mod waypoints;

pub use recorded::{Recorded, RecordedOptions};
pub use waypoints::{Quintic, Trapezoidal, Waypoint, trapezoid_min_duration};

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
/// `TrigCache2`, both angles in one SSE2 register; the same bits); for the piecewise kinds the
/// segment last sampled (where the search for the next `t` starts).
#[derive(Clone, Debug)]
pub struct ReferenceWorkspace(Vec<TrigCache>, TrigCache2, usize);

/// A desired trajectory: sinusoids, a waypoint move or a recording.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Reference {
    #[serde(flatten)]
    kind: Kind,
}

/// The kinds of [`Reference`] (one closed set).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
enum Kind {
    /// Per joint `offset + amplitude · sin(ω t + phase)`.
    #[serde(rename = "joints")]
    Sinusoids(Vec<Sinusoid>),
    Quintic(Quintic),
    Trapezoidal(Trapezoidal),
    Recorded(Recorded),
}

/// A trajectory made of segments between knots `t_0 < … < t_m`, held before `t_0` and after
/// `t_m` (at rest: `q̇ = q̈ = 0`).
trait Piecewise {
    /// The knot times, the positions knot-major (`q[j·n + i]`) and the number of joints `n`.
    fn grid(&self) -> (&[f64], &[f64], usize);
    fn knots(&self) -> &[f64] {
        self.grid().0
    }
    fn dof(&self) -> usize {
        self.grid().2
    }
    /// Joint `i`'s position at knot `j`.
    fn knot_q(&self, j: usize, i: usize) -> f64 {
        let (_, q, n) = self.grid();
        q[j * n + i]
    }
    /// `[q, q̇, q̈]` of joint `i` at `τ = t − t_seg ∈ [0, t_{seg+1} − t_seg]`.
    fn eval(&self, seg: usize, i: usize, tau: f64) -> [f64; 3];
}

/// Points per segment at which [`Reference::check_limits`] evaluates a piecewise kind, before
/// refining the extrema between them.
const CHECK_GRID: usize = 32;

/// A reference may exceed a limit by this much (rad, rad/s) before the check fails: rounding of
/// a waypoint placed exactly at a limit.
const LIMIT_SLACK: f64 = 1e-9;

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
        Ok(Self {
            kind: Kind::Sinusoids(joints),
        })
    }

    /// Through `waypoints` by quintic segments (docs/task.md, "Quintic"): `q`, `q̇` (the
    /// waypoint's `qd`, default 0) and `q̈ = 0` at both ends of each; the first waypoint held
    /// before its time (its time ≥ 0), the last after. Times strictly increasing.
    pub fn quintic(waypoints: &[Waypoint]) -> Result<Self, Error> {
        Ok(Self {
            kind: Kind::Quintic(Quintic::new(waypoints)?),
        })
    }

    /// Through `waypoints` by synchronous trapezoidal velocity profiles from rest to rest
    /// (docs/task.md, "Trapezoidal"): per segment and joint accelerate at `a_max`, cruise,
    /// decelerate at `a_max`, arriving at the waypoint's time; the cruise speed must stay within
    /// `v_max` (rad/s, rad/s², per joint). An infeasible segment's error names the segment, the
    /// joint and the shortest feasible duration.
    pub fn trapezoidal(
        waypoints: &[Waypoint],
        v_max: &[f64],
        a_max: &[f64],
    ) -> Result<Self, Error> {
        Ok(Self {
            kind: Kind::Trapezoidal(Trapezoidal::new(waypoints, v_max, a_max)?),
        })
    }

    /// A recorded trajectory (docs/task.md, "Recorded").
    pub fn recorded(recording: Recorded) -> Self {
        Self {
            kind: Kind::Recorded(recording),
        }
    }

    /// The piecewise kinds, as one trait object.
    fn piecewise(&self) -> Option<&dyn Piecewise> {
        match &self.kind {
            Kind::Sinusoids(_) => None,
            Kind::Quintic(p) => Some(p),
            Kind::Trapezoidal(p) => Some(p),
            Kind::Recorded(p) => Some(p),
        }
    }

    /// When the reference comes to rest for good (s): the last waypoint's or sample's time;
    /// `None` for sinusoids.
    pub fn end_time(&self) -> Option<f64> {
        self.piecewise().and_then(|p| p.knots().last().copied())
    }

    /// `x_d = [sin(ω t) − 1, sin(ω t + π/3)]` (eq. 30007).
    pub fn cdc2024(omega: Omega) -> Self {
        let omega = omega.value();
        Self {
            kind: Kind::Sinusoids(vec![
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
            ]),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        match &self.kind {
            Kind::Sinusoids(joints) => joints.len(),
            Kind::Quintic(p) => p.dof(),
            Kind::Trapezoidal(p) => p.dof(),
            Kind::Recorded(p) => p.dof(),
        }
    }

    /// `Ok` if the reference stays inside every joint's position and velocity limits (the
    /// robot cannot follow it outside them: without stops it would be tracked through the
    /// robot's own structure); the error names the joint and the limit.
    pub fn check_limits(&self, joints: &[Joint]) -> Result<(), Error> {
        self.check_position_limits(joints)?;
        self.check_velocity_limits(joints)
    }

    /// The position half of [`Reference::check_limits`] (a sinusoid's offset and amplitude; a
    /// piecewise kind's extrema, with the time).
    pub fn check_position_limits(&self, joints: &[Joint]) -> Result<(), Error> {
        let sinusoids = match &self.kind {
            Kind::Sinusoids(s) => s,
            _ => return self.check_piecewise(joints, false),
        };
        for (i, (r, j)) in sinusoids.iter().zip(joints).enumerate() {
            let moving = r.omega != 0.0;
            let amplitude = if moving { r.amplitude.abs() } else { 0.0 };
            let (low, high) = if moving {
                (r.offset - amplitude, r.offset + amplitude)
            } else {
                let at = r.offset + r.amplitude * crate::math::sin(r.phase);
                (at, at)
            };
            if let Some((lo, hi)) = j.position
                && (low < lo || high > hi)
            {
                let e = Error::Model(format!(
                    "the reference spans [{low}, {high}], outside the position limits \
                     [{lo}, {hi}] (the robot cannot go there: with `[joint_limits]` it would sit on its stops): change its offset or \
                     amplitude"
                ));
                return Err(e.at_joint(i, &j.name));
            }
        }
        Ok(())
    }

    /// The velocity half of [`Reference::check_limits`] (a sinusoid's amplitude times ω; a
    /// piecewise kind's extrema of `|q̇|`, with the time).
    pub fn check_velocity_limits(&self, joints: &[Joint]) -> Result<(), Error> {
        let sinusoids = match &self.kind {
            Kind::Sinusoids(s) => s,
            _ => return self.check_piecewise(joints, true),
        };
        for (i, (r, j)) in sinusoids.iter().zip(joints).enumerate() {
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

    /// A piecewise kind's check of the position (`velocity = false`) or velocity limits: the
    /// positions at the knots first (the error gives the waypoint's or sample's time), then
    /// each segment at [`CHECK_GRID`] + 1 points and, between two of them where `q̇` (for the
    /// position) or `q̈` (for the velocity) changes sign, the extremum found by bisection; the
    /// error gives the time of the worst value of the first segment outside the limits.
    #[cold]
    fn check_piecewise(&self, joints: &[Joint], velocity: bool) -> Result<(), Error> {
        let Some(p) = self.piecewise() else {
            return Ok(());
        };
        let knots = p.knots();
        let what = if velocity { "velocity" } else { "position" };
        for (i, j) in joints.iter().enumerate().take(p.dof()) {
            let (lo, hi) = match (velocity, j.position, j.velocity) {
                (false, Some(range), _) => range,
                (true, _, Some(v)) => (-v, v),
                _ => continue,
            };
            let fail = |t: f64, value: f64| {
                let e = Error::Model(format!(
                    "at t = {t} s the reference's {what} {value} is outside the {what} limits \
                     [{lo}, {hi}] (the robot cannot go there: with `[joint_limits]` it would sit on its stops): move the waypoints or \
                     give the segment more time"
                ));
                e.at_joint(i, &j.name)
            };
            let outside = |v: f64| v < lo - LIMIT_SLACK || v > hi + LIMIT_SLACK;
            if !velocity && let Some(k) = (0..knots.len()).find(|&k| outside(p.knot_q(k, i))) {
                return Err(fail(knots[k], p.knot_q(k, i)));
            }
            let k = usize::from(velocity);
            for seg in 0..knots.len() - 1 {
                let span = knots[seg + 1] - knots[seg];
                let at = |tau: f64| p.eval(seg, i, tau);
                let (value, slope) = (|x: [f64; 3]| x[k], |x: [f64; 3]| x[k + 1]);
                // The lowest and highest values with their τ.
                let (mut low, mut high) = ((f64::INFINITY, 0.0), (f64::NEG_INFINITY, 0.0));
                let mut seen = |tau: f64, v: f64| {
                    if v < low.0 {
                        low = (v, tau);
                    }
                    if v > high.0 {
                        high = (v, tau);
                    }
                };
                let mut prev = (0.0, at(0.0));
                for g in 0..=CHECK_GRID {
                    let tau = span * g as f64 / CHECK_GRID as f64;
                    let x = at(tau);
                    seen(tau, value(x));
                    let (t0, x0) = prev;
                    if g > 0 && slope(x0).signum() != slope(x).signum() {
                        // Bisection for the zero of the slope: the extremum in between.
                        let (mut a, mut b) = (t0, tau);
                        for _ in 0..60 {
                            let m = 0.5 * (a + b);
                            if slope(at(m)).signum() == slope(x0).signum() {
                                a = m;
                            } else {
                                b = m;
                            }
                        }
                        seen(a, value(at(a)));
                    }
                    prev = (tau, x);
                }
                for (v, tau) in [high, low] {
                    if outside(v) {
                        return Err(fail(knots[seg] + tau, v));
                    }
                }
            }
        }
        Ok(())
    }

    /// The sinusoids of a sinusoid reference (the paper's among them); `None` for the others.
    pub fn sinusoids(&self) -> Option<&[Sinusoid]> {
        match &self.kind {
            Kind::Sinusoids(s) => Some(s),
            _ => None,
        }
    }

    /// [`Reference::sample`] of a kind other than sinusoids, out of the sinusoids' hot path.
    #[inline(never)]
    fn sample_other(
        &self,
        hint: &mut usize,
        t: f64,
        q_d: &mut [f64],
        qd_d: &mut [f64],
        qdd_d: &mut [f64],
    ) {
        if let Some(p) = self.piecewise() {
            Self::sample_piecewise(p, hint, t, q_d, qd_d, qdd_d);
        }
    }

    /// A piecewise kind's sample: the segment holding `t` (searched from `hint`, updated), or
    /// the hold before the first knot / after the last.
    #[inline(never)]
    fn sample_piecewise(
        p: &dyn Piecewise,
        hint: &mut usize,
        t: f64,
        q_d: &mut [f64],
        qd_d: &mut [f64],
        qdd_d: &mut [f64],
    ) {
        let knots = p.knots();
        let last = knots.len() - 1;
        let n = p.dof();
        let hold = |j: usize, q_d: &mut [f64], qd_d: &mut [f64], qdd_d: &mut [f64]| {
            for i in 0..n {
                (q_d[i], qd_d[i], qdd_d[i]) = (p.knot_q(j, i), 0.0, 0.0);
            }
        };
        if t < knots[0] || t.is_nan() {
            return hold(0, q_d, qd_d, qdd_d);
        }
        if t >= knots[last] {
            return hold(last, q_d, qd_d, qdd_d);
        }
        let h = *hint;
        let seg = if h < last && knots[h] <= t && t < knots[h + 1] {
            h
        } else if h + 1 < last && knots[h + 1] <= t && t < knots[h + 2] {
            h + 1
        } else {
            knots.partition_point(|&k| k <= t) - 1
        };
        *hint = seg;
        let tau = t - knots[seg];
        for i in 0..n {
            [q_d[i], qd_d[i], qdd_d[i]] = p.eval(seg, i, tau);
        }
    }

    /// `x_d(t), ẋ_d(t), ẍ_d(t)` into the three slices.
    #[inline]
    pub fn sample(&self, t: f64, q_d: &mut [f64], qd_d: &mut [f64], qdd_d: &mut [f64]) {
        let joints = match &self.kind {
            Kind::Sinusoids(joints) => joints,
            _ => return self.sample_other(&mut 0, t, q_d, qd_d, qdd_d),
        };
        for (i, s) in joints.iter().enumerate() {
            let sc = crate::math::sin_cos(s.omega * t + s.phase);
            s.write(sc, &mut q_d[i], &mut qd_d[i], &mut qdd_d[i]);
        }
    }

    /// Scratch for [`Reference::sample_cached`].
    pub fn workspace(&self) -> ReferenceWorkspace {
        let trig = match &self.kind {
            Kind::Sinusoids(joints) => joints.len(),
            _ => 0,
        };
        ReferenceWorkspace(vec![TrigCache::new(); trig], TrigCache2::new(), 0)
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
        // One compare for the sinusoids (the paper's study); the other kinds out of line.
        let joints = match &self.kind {
            Kind::Sinusoids(joints) => joints,
            _ => return self.sample_other(&mut ws.2, t, q_d, qd_d, qdd_d),
        };
        let out = (q_d, qd_d, qdd_d);
        if let [a, b] = &joints[..] {
            let [sa, sb] = ws.1.sin_cos([a.omega * t + a.phase, b.omega * t + b.phase]);
            a.write(sa, &mut out.0[0], &mut out.1[0], &mut out.2[0]);
            b.write(sb, &mut out.0[1], &mut out.1[1], &mut out.2[1]);
        } else {
            each(joints.len(), joints, &mut ws.0, t, out);
        }
    }
}
