//! Joint limits in the plant: hard position stops and the drive's velocity limit
//! (docs/simulation.md, "Joint limits"). [`JointStops::default`] has none.
//!
//! - **Position stops** are *inelastic*: after each RK4 step, a joint that left `[lo, hi]` is
//!   put back on the limit it crossed and its velocity, if it points outward, is set to 0 — a
//!   perfectly damped stop, the limit of a stiff spring-damper as stiffness and damping grow,
//!   with nothing to tune and stable at any step (a spring-damper stiff enough to hold the
//!   joint would make the ODE stiff at the simulator's step).
//! - **Velocity limits** act as a torque-mode drive's speed limiter, after the torque limit
//!   `S(T)` (eq. 7): at a sample where `|q̇_i| ≥ v_i` and `S_i` pushes the joint further in the
//!   direction of `q̇_i` (`S_i q̇_i > 0`), the drive applies `S_i = 0` over the step. The drive
//!   stops adding energy; gravity and the disturbance still act, so `|q̇_i|` may exceed `v_i`
//!   by what they add.

use crate::actuator::ActuatorOutput;
use crate::dynamics::Joint;
use crate::error::{Error, check, check_len};

/// Per joint position stops `(lower, upper)` and velocity limits; empty lists = none.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct JointStops {
    /// One per joint, or empty: stops at `lower ≤ q_i ≤ upper` (rad or m).
    pub position: Vec<Option<(f64, f64)>>,
    /// One per joint, or empty: the drive holds `|q̇_i|` to this (rad/s or m/s).
    pub velocity: Vec<Option<f64>>,
}

impl JointStops {
    /// Whether the plant has no stops.
    pub fn is_none(&self) -> bool {
        !self.has_position() && !self.has_velocity()
    }

    /// Whether some joint has position stops.
    pub fn has_position(&self) -> bool {
        self.position.iter().any(Option::is_some)
    }

    /// Whether some joint has a velocity limit.
    pub fn has_velocity(&self) -> bool {
        self.velocity.iter().any(Option::is_some)
    }

    /// The stops of a robot's joints: their position limits if `position`, their velocity
    /// limits if `velocity` (joints without such a limit get none).
    pub fn from_joints(joints: &[Joint], position: bool, velocity: bool) -> Self {
        Self {
            position: if position {
                joints.iter().map(|j| j.position).collect()
            } else {
                Vec::new()
            },
            velocity: if velocity {
                joints.iter().map(|j| j.velocity).collect()
            } else {
                Vec::new()
            },
        }
    }

    /// Checks the lists for `n` joints: each empty or of length `n`, finite stops with
    /// `lower ≤ upper`, velocity limits > 0.
    pub fn check(&self, n: usize) -> Result<(), Error> {
        if !self.position.is_empty() {
            check_len("stops.position", self.position.len(), n)?;
        }
        if !self.velocity.is_empty() {
            check_len("stops.velocity", self.velocity.len(), n)?;
        }
        for (i, p) in self.position.iter().enumerate() {
            if let Some((lo, hi)) = *p {
                let joint = |e: Error| e.at_joint(i, &format!("joint{}", i + 1));
                check(
                    "stops.position.lower",
                    lo,
                    "a finite stop (rad or m)",
                    f64::is_finite,
                )
                .map_err(joint)?;
                check(
                    "stops.position.upper",
                    hi,
                    "a finite stop ≥ lower (rad or m)",
                    |v| v.is_finite() && v >= lo,
                )
                .map_err(joint)?;
            }
        }
        for (i, v) in self.velocity.iter().enumerate() {
            if let Some(v) = *v {
                check(
                    "stops.velocity",
                    v,
                    "a velocity limit > 0 (rad/s or m/s)",
                    |v| v > 0.0,
                )
                .map_err(|e| e.at_joint(i, &format!("joint{}", i + 1)))?;
            }
        }
        Ok(())
    }

    /// The drive's velocity limit (module docs) on the applied torque of the sample at `q̇`:
    /// `S_i = 0` where `|q̇_i| ≥ v_i` and `S_i q̇_i > 0`; `saturated_i` then says `S_i ≠ T_i`.
    pub fn limit_velocity(&self, qd: &[f64], act: &mut ActuatorOutput) {
        for (i, v) in self.velocity.iter().enumerate() {
            if let Some(v) = *v
                && qd[i].abs() >= v
                && act.s[i] * qd[i] > 0.0
            {
                act.s[i] = 0.0;
                act.saturated[i] = act.t[i] != 0.0;
            }
        }
    }

    /// The index and value of the first `q_i` outside its stops, if any.
    pub fn outside(&self, q: &[f64]) -> Option<(usize, f64)> {
        self.position
            .iter()
            .zip(q)
            .enumerate()
            .find_map(|(i, (p, &q))| match *p {
                Some((lo, hi)) if !(lo..=hi).contains(&q) => Some((i, q)),
                _ => None,
            })
    }
}

/// Which stop of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopSide {
    Lower,
    Upper,
}

/// A joint arriving at one of its stops.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StopEvent {
    /// Index of the sample at which the joint is first at the stop (after step `k − 1`).
    pub k: u64,
    /// `t_k` (s).
    pub t: f64,
    /// Joint index (0-based); written counting from 1, like [`Divergence::joint`].
    ///
    /// [`Divergence::joint`]: super::Divergence::joint
    #[serde(serialize_with = "super::outcome::one_based")]
    pub joint: usize,
    pub side: StopSide,
}

/// What the position stops did in a run, as `summary.json` records it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StopSummary {
    /// Arrivals at a stop (all of them).
    pub hits: u64,
    /// Per joint, the time it was held at a stop (s).
    pub time_at_stop: Vec<f64>,
    /// The first [`StopLog::CAP`] arrivals.
    pub events: Vec<StopEvent>,
}

/// What the stops did during a run: the first [`StopLog::CAP`] arrivals, the count of all,
/// and per joint the number of steps after which it was held at a stop.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StopLog {
    events: Vec<StopEvent>,
    hits: u64,
    steps_at_stop: Vec<u64>,
    /// Per joint: the stop it was held at after the last step.
    at: Vec<Option<StopSide>>,
}

impl StopLog {
    /// Most events kept (the count goes on beyond it).
    pub const CAP: usize = 1024;

    /// An empty log for `n` joints (allocates the event list once, when `position`).
    pub(crate) fn new(n: usize, position: bool) -> Self {
        Self {
            events: Vec::with_capacity(if position { Self::CAP } else { 0 }),
            hits: 0,
            steps_at_stop: vec![0; n],
            at: vec![None; n],
        }
    }

    /// Back to empty, keeping the buffers.
    pub(crate) fn clear(&mut self) {
        self.events.clear();
        self.hits = 0;
        self.steps_at_stop.fill(0);
        self.at.fill(None);
    }

    /// The first [`StopLog::CAP`] arrivals at a stop, in time order.
    pub fn events(&self) -> &[StopEvent] {
        &self.events
    }

    /// The number of arrivals at a stop (all of them, also beyond [`StopLog::CAP`]).
    pub fn hits(&self) -> u64 {
        self.hits
    }

    /// Per joint, the number of steps after which it was held at a stop (× `dt`: the time
    /// spent at a stop).
    pub fn steps_at_stop(&self) -> &[u64] {
        &self.steps_at_stop
    }

    /// The log as a summary, for a step of `dt` (s).
    pub fn summary(&self, dt: f64) -> StopSummary {
        StopSummary {
            hits: self.hits,
            time_at_stop: self.steps_at_stop.iter().map(|&k| k as f64 * dt).collect(),
            events: self.events.clone(),
        }
    }

    /// The inelastic stops (module docs) on the state after a step, `(q, q̇)` at sample `k`,
    /// time `t`: every joint outside `[lo, hi]` is put on the limit with its outward velocity
    /// set to 0; an arrival (a joint held that was not held at that stop after the previous
    /// step) is logged.
    pub(crate) fn apply(
        &mut self,
        stops: &JointStops,
        k: u64,
        t: f64,
        q: &mut [f64],
        qd: &mut [f64],
    ) {
        for (i, p) in stops.position.iter().enumerate() {
            let Some((lo, hi)) = *p else { continue };
            let side = if q[i] < lo {
                q[i] = lo;
                qd[i] = qd[i].max(0.0);
                Some(StopSide::Lower)
            } else if q[i] > hi {
                q[i] = hi;
                qd[i] = qd[i].min(0.0);
                Some(StopSide::Upper)
            } else {
                None
            };
            if let Some(side) = side {
                self.steps_at_stop[i] += 1;
                if self.at[i] != Some(side) {
                    self.hits += 1;
                    if self.events.len() < Self::CAP {
                        self.events.push(StopEvent {
                            k,
                            t,
                            joint: i,
                            side,
                        });
                    }
                }
            }
            self.at[i] = side;
        }
    }
}
