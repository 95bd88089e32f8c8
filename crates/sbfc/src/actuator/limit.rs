//! The torque limit `S(T) = s1 T + s2` (eq. 6–9).
//!
//! ```text
//! s1 = 1 / (|T| + 1)            if T ≥ T̄ or T ≤ T̲, else 1                       (eq. 8)
//! s2 = T̄ − T / (|T| + 1)        if T ≥ T̄
//!      T̲ − T / (|T| + 1)        if T ≤ T̲,                else 0                  (eq. 9)
//! ```
//!
//! `S` is exactly a clamp to `[T̲, T̄]` (eq. 6). The `s1, s2` form is kept because the proof uses
//! it (eq. 11: `λ̄ = s1 (1 − ε)`). In floating point `s1 T + s2` can land one ulp outside the
//! bound, so the saturated branches return the bound itself: the applied torque never exceeds
//! the limit, faulty actuator or not.

use crate::error::check;

/// Torque bounds `[T̲, T̄]` of one actuator (N·m).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TorqueLimit {
    /// Lower bound `T̲` (N·m).
    pub lower: f64,
    /// Upper bound `T̄` (N·m).
    pub upper: f64,
}

/// One evaluation of the limit: the coefficients of eq. 8–9 and the applied torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limited {
    /// `s1` of eq. 8.
    pub s1: f64,
    /// `s2` of eq. 9.
    pub s2: f64,
    /// `S(T)`, always inside `[T̲, T̄]` for non-NaN `T`.
    pub torque: f64,
}

impl TorqueLimit {
    /// The paper's ±80 N·m.
    pub const CDC2024: Self = Self {
        lower: -80.0,
        upper: 80.0,
    };

    /// Bounds with `lower < upper`, both finite.
    pub fn new(lower: f64, upper: f64) -> Result<Self, crate::Error> {
        check("lower", lower, "a finite torque (N·m)", f64::is_finite)?;
        check("upper", upper, "a finite torque (N·m)", f64::is_finite)?;
        check("upper", upper, "upper > lower", |u| u > lower)?;
        Ok(Self { lower, upper })
    }

    /// `±` each joint's effort limit (URDF `<limit effort>`): the default torque bounds of a
    /// URDF robot. The error names a joint without a positive effort limit.
    pub fn from_effort_limits(
        joints: &[crate::dynamics::Joint],
    ) -> Result<Vec<Self>, crate::Error> {
        joints
            .iter()
            .enumerate()
            .map(|(i, j)| match j.effort {
                Some(e) if e > 0.0 && e.is_finite() => Self::symmetric(e),
                _ => Err(crate::Error::Model(
                    "no positive effort limit to take the torque bound from".into(),
                )
                .at_joint(i, &j.name)),
            })
            .collect()
    }

    /// Symmetric bounds `±bound`.
    pub fn symmetric(bound: f64) -> Result<Self, crate::Error> {
        Self::new(-bound, bound)
    }

    /// `S(T)` with its coefficients (eq. 7–9). A NaN torque stays NaN so that the simulator
    /// reports the divergence.
    #[inline]
    pub fn apply(&self, t: f64) -> Limited {
        let bound = if t >= self.upper {
            self.upper
        } else if t <= self.lower {
            self.lower
        } else {
            return Limited {
                s1: 1.0,
                s2: 0.0,
                torque: t,
            };
        };
        let s1 = 1.0 / (t.abs() + 1.0);
        Limited {
            s1,
            s2: bound - t * s1,
            torque: bound,
        }
    }
}
