//! PD control with gravity compensation, a baseline of Table I (docs/baselines.md).
//!
//! ```text
//! e = q − x_d,   ė = q̇ − ẋ_d
//! T_c = −K_p e − K_d ė + G0(q)
//! ```
//!
//! `G0` is the gravity torque of the plant's own nominal model (the controller holds a clone of
//! the robot model), so it works for any [`Manipulator`]. **Decision:** two scalar gains shared
//! by all joints, which keeps the tuning vector small. Without the inertial feed-forward it
//! lags a moving reference by about `M(q) ẍ_d / K_p`.

use super::{ControlInput, Controller, Gains, Tunable};
use crate::dynamics::Manipulator;
use crate::error::Error;

/// The two gains of [`PdGravity`], shared by every joint.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdGravityGains {
    /// `K_p` (N·m/rad): joint stiffness; typical 10–10⁴ (default 400).
    pub kp: f64,
    /// `K_d` (N·m·s/rad): joint damping; typical 1–10³ (default 40).
    pub kd: f64,
}

impl PdGravityGains {
    /// **Decision** (docs/baselines.md, I22): on the cdc2024 arm (`M` between 0.64 and 4.24 kg·m²)
    /// ω_n ≈ 10–25 rad/s, damping ratio ≈ 0.5–1.
    pub const DEFAULT: Self = Self {
        kp: 400.0,
        kd: 40.0,
    };

    /// Default TLBO bounds `(name, lower, upper)` (**Decision**): wide and positive.
    pub const BOUNDS: [(&'static str, f64, f64); 2] = [("kp", 0.1, 1e4), ("kd", 0.1, 1e3)];
}

super::gains!(PdGravityGains, "PD + gravity gains", [kp, kd]);

/// PD + gravity compensation for any robot model `M` (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct PdGravity<M> {
    robot: M,
    gains: PdGravityGains,
}

/// The nominal model's workspace (PD + gravity has no dynamics of its own).
#[derive(Clone, Debug)]
pub struct PdGravityState<W> {
    ws: W,
}

impl<M: Manipulator> PdGravity<M> {
    /// A controller using `robot` (the plant's own model) for `G0`.
    pub fn new(robot: M, gains: PdGravityGains) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self { robot, gains })
    }

    /// The gains.
    pub fn gains(&self) -> &PdGravityGains {
        &self.gains
    }

    /// The nominal model.
    pub fn robot(&self) -> &M {
        &self.robot
    }
}

impl<M: Manipulator> Controller for PdGravity<M> {
    type State = PdGravityState<M::Workspace>;

    fn dof(&self) -> usize {
        self.robot.dof()
    }

    fn init_state(&self) -> Self::State {
        PdGravityState {
            ws: self.robot.workspace(),
        }
    }

    #[inline]
    fn step(&self, state: &mut Self::State, x: &ControlInput<'_>, tc: &mut [f64]) {
        debug_assert!(x.q.len() == tc.len());
        let PdGravityGains { kp, kd } = self.gains;
        self.robot.gravity_torque(&mut state.ws, x.q, tc);
        for i in 0..tc.len() {
            let e = x.q[i] - x.q_d[i];
            let e_dot = x.qd[i] - x.qd_d[i];
            tc[i] += -kp * e - kd * e_dot;
        }
    }
}

impl<M: Manipulator + Clone> Tunable for PdGravity<M> {
    type Gains = PdGravityGains;

    fn gains(&self) -> &PdGravityGains {
        &self.gains
    }

    fn with_gains(&self, gains: PdGravityGains) -> Result<Self, Error> {
        Self::new(self.robot.clone(), gains)
    }
}
