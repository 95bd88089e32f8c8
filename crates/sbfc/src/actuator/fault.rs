//! Actuator faults `T = T_c + ε (T_sat − T_c)` (eq. 3) with the fault evolution of eq. 4.
//!
//! A joint's faults are a list of [`FaultEvent`]s. Each event drives `ε` towards its
//! `epsilon_max` at rate `γ`, **measured from the event's onset** (**Decision** D3,
//! docs/actuators.md: the paper's `1 − e^{−γ t}` from `t = 0` would already be ≈ 1 when a fault
//! starts at 10 s):
//!
//! ```text
//! ε(t) = ε0 + (ε_max − ε0) (1 − e^{−γ (t − start)})       start ≤ t < end
//! ε(t) = ε_end e^{−γ (t − end)}                           end ≤ t            (healing)
//! ```
//!
//! where `ε0` is the value `ε` had at the onset, so `ε` never jumps: a later event on the same
//! joint supersedes the earlier one from its `start` and continues from the value it finds.
//! Small `γ` gives an incipient fault, large `γ` an abrupt one; `t_sat ≠ 0` is a stuck actuator
//! and `0 < ε < 1` with `t_sat = 0` a loss of effectiveness. `ε = 1` would leave the joint
//! uncontrollable (Remark 1), so `epsilon_max < 1` is required.

use crate::Error;
use crate::math::{exp, expm1};

/// One fault on one actuator.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEvent {
    /// Onset (s). Active from the first sample with `t_k ≥ start`.
    pub start: f64,
    /// When the fault heals (s), `> start`; `None` = never.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
    /// Final fault level `ε_max ∈ [0, 1)` (Remark 1).
    pub epsilon_max: f64,
    /// Evolution rate `γ > 0` (1/s): small = incipient, large = abrupt.
    pub gamma: f64,
    /// Stuck torque `T_sat` (N·m); 0 = pure loss of effectiveness.
    #[serde(default)]
    pub t_sat: f64,
}

impl FaultEvent {
    /// Checks the event's own numbers (Remark 1, `γ > 0`, `end > start`).
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field: &'static str, expected: &'static str, value: f64| {
            Err(Error::Invalid {
                field,
                expected,
                value,
            })
        };
        if !(self.start.is_finite() && self.start >= 0.0) {
            return bad("start", "a finite time ≥ 0 s", self.start);
        }
        if !(0.0..1.0).contains(&self.epsilon_max) {
            return bad(
                "epsilon_max",
                "0 ≤ epsilon_max < 1 (Remark 1: ε = 1 means the joint cannot be controlled)",
                self.epsilon_max,
            );
        }
        if !(self.gamma.is_finite() && self.gamma > 0.0) {
            return bad("gamma", "a finite rate > 0 (1/s)", self.gamma);
        }
        if !self.t_sat.is_finite() {
            return bad("t_sat", "a finite torque (N·m)", self.t_sat);
        }
        if let Some(end) = self.end
            && !(end.is_finite() && end > self.start)
        {
            return bad("end", "a finite time after start (s)", end);
        }
        Ok(())
    }
}

/// An event with the values of `ε` it starts from and heals from, precomputed for continuity.
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    event: FaultEvent,
    /// `ε` at the onset (the value left by the previous event).
    epsilon0: f64,
    /// `ε` at `end`, if the event heals before the next one starts.
    epsilon_end: Option<f64>,
}

impl Segment {
    fn epsilon(&self, t: f64) -> f64 {
        let e = &self.event;
        match (e.end, self.epsilon_end) {
            (Some(end), Some(eps_end)) if t >= end => eps_end * exp(-e.gamma * (t - end)),
            _ => {
                // `math::expm1` (the same bits on every CPU); beyond `γ (t − start) = 40` it
                // returns −1 at once.
                let rise = -expm1(-e.gamma * (t - e.start));
                self.epsilon0 + (e.epsilon_max - self.epsilon0) * rise
            }
        }
    }
}

/// All fault events of one actuator, ordered by onset.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointFaults {
    segments: Vec<Segment>,
}

impl JointFaults {
    /// A healthy actuator.
    pub fn healthy() -> Self {
        Self::default()
    }

    /// A fault present since before `t = 0` at the constant level `epsilon ∈ [0, 1)`, stuck at
    /// `t_sat`: what an estimate of a fault describes (e.g. online tuning's rollout model).
    /// Its one event has `start = −∞`.
    pub fn constant(epsilon: f64, t_sat: f64) -> Result<Self, Error> {
        let event = FaultEvent {
            start: 0.0,
            end: None,
            epsilon_max: epsilon,
            gamma: 1.0,
            t_sat,
        };
        event.validate()?;
        Ok(Self {
            segments: vec![Segment {
                event: FaultEvent {
                    start: f64::NEG_INFINITY,
                    ..event
                },
                epsilon0: epsilon,
                epsilon_end: None,
            }],
        })
    }

    /// Validates and orders the events; a later event supersedes an earlier one from its start.
    pub fn new(mut events: Vec<FaultEvent>) -> Result<Self, Error> {
        for e in &events {
            e.validate()?;
        }
        events.sort_by(|a, b| a.start.total_cmp(&b.start));
        if let Some(w) = events.windows(2).find(|w| w[0].start == w[1].start) {
            return Err(Error::Invalid {
                field: "start",
                expected: "distinct onsets for the events of one joint",
                value: w[1].start,
            });
        }
        let mut segments: Vec<Segment> = Vec::with_capacity(events.len());
        for (i, event) in events.iter().enumerate() {
            let epsilon0 = segments.last().map_or(0.0, |s| s.epsilon(event.start));
            let next_start = events.get(i + 1).map_or(f64::INFINITY, |n| n.start);
            let mut segment = Segment {
                event: event.clone(),
                epsilon0,
                epsilon_end: None,
            };
            if let Some(end) = event.end.filter(|&end| end < next_start) {
                segment.epsilon_end = Some(segment.epsilon(end));
            }
            segments.push(segment);
        }
        Ok(Self { segments })
    }

    /// The events, ordered by onset.
    pub fn events(&self) -> impl Iterator<Item = &FaultEvent> {
        self.segments.iter().map(|s| &s.event)
    }

    /// `(ε(t), T_sat(t))`: `(0, 0)` before the first onset.
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64) {
        match self.segments.iter().rev().find(|s| t >= s.event.start) {
            Some(s) => (s.epsilon(t), s.event.t_sat),
            None => (0.0, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constant fault has its level at every time, negative ones included.
    #[test]
    fn constant_fault_is_constant() {
        let f = JointFaults::constant(0.3, 2.0).unwrap();
        for t in [-1e9, -1.0, 0.0, 1e-4, 10.0, 1e9] {
            assert_eq!(f.at(t), (0.3, 2.0), "t = {t}");
        }
        assert!(JointFaults::constant(1.0, 0.0).is_err());
        assert!(JointFaults::constant(-0.1, 0.0).is_err());
    }

    /// A risen fault is at its level exactly: `1 − e^{−x}` rounds to 1 from `x ≈ 37.4`, and
    /// `−expm1(−x)` is 1 from there on, as glibc's is.
    #[test]
    fn rise_is_exactly_one_once_risen() {
        let mut x = 37.5;
        while x < 800.0 {
            assert_eq!(-expm1(-x), 1.0, "x = {x}");
            assert_eq!(-(-x).exp_m1(), 1.0, "x = {x}");
            x = x * 1.000_37 + 1e-9;
        }
        assert_eq!(-expm1(-f64::INFINITY), 1.0);
        // And the event's ε after the cut is the same as by the formula.
        let s = JointFaults::new(vec![FaultEvent {
            start: 1.0,
            end: None,
            epsilon_max: 0.85,
            gamma: 50.0,
            t_sat: 1.0,
        }])
        .unwrap();
        for t in [1.79, 1.8, 1.800_000_1, 2.0, 30.0] {
            let rise = -expm1(-50.0 * (t - 1.0_f64));
            assert_eq!(s.at(t).0, 0.0 + (0.85 - 0.0) * rise, "t = {t}");
        }
    }
}
