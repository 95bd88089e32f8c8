//! Computed-torque control (inverse dynamics with PD feedback), a baseline of Table I
//! (docs/baselines.md).
//!
//! ```text
//! e = q − x_d,   ė = q̇ − ẋ_d
//! a = ẍ_d − K_d ė − K_p e
//! T_c = M0(q) a + C0(q, q̇) q̇ + G0(q)
//! ```
//!
//! `M0, C0, G0` are the plant's own nominal model — the controller holds a clone of the robot
//! model, and evaluates `T_c` as one inverse-dynamics call (RNEA for a URDF chain), so it works
//! for any [`Manipulator`]. On the nominal plant the error obeys `ë + K_d ė + K_p e = 0` on every
//! joint, whatever its inertia: **Decision** — the gains are two scalars shared by all joints
//! (natural frequency `√K_p`, damping ratio `K_d / (2 √K_p)`), which keeps the tuning vector
//! small. The disturbance, faults and torque limits are not modelled.

use super::{ControlInput, Controller, Gains, Tunable};
use crate::dynamics::Manipulator;
use crate::error::Error;

/// The two gains of [`ComputedTorque`], shared by every joint.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComputedTorqueGains {
    /// `K_p` (1/s²): position gain, the square of the closed-loop natural frequency; typical
    /// 10–10⁴ (default 400: ω_n = 20 rad/s).
    pub kp: f64,
    /// `K_d` (1/s): velocity gain, `2 ζ ω_n`; typical 1–10³ (default 40: critically damped
    /// with the default `K_p`).
    pub kd: f64,
}

impl ComputedTorqueGains {
    /// **Decision** (docs/baselines.md, I22): ω_n = 20 rad/s, critically damped.
    pub const DEFAULT: Self = Self {
        kp: 400.0,
        kd: 40.0,
    };

    /// Default TLBO bounds `(name, lower, upper)` (**Decision**): wide, positive, and with
    /// `K_d Ts ≤ 0.1` and `√K_p Ts ≤ 0.01` at 10 kHz, far inside the sampled loop's stability.
    pub const BOUNDS: [(&'static str, f64, f64); 2] = [("kp", 0.1, 1e4), ("kd", 0.1, 1e3)];
}

super::gains!(ComputedTorqueGains, "computed-torque gains", [kp, kd]);

/// Computed-torque controller for any robot model `M` (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct ComputedTorque<M> {
    robot: M,
    gains: ComputedTorqueGains,
}

/// The nominal model's workspace and the commanded acceleration: buffers only, no dynamics
/// (computed torque is static). Allocated in [`Controller::init_state`].
#[derive(Clone, Debug)]
pub struct ComputedTorqueState<W> {
    ws: W,
    a: Vec<f64>,
}

impl<M: Manipulator> ComputedTorque<M> {
    /// A controller using `robot` (the plant's own model) as its nominal model.
    pub fn new(robot: M, gains: ComputedTorqueGains) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self { robot, gains })
    }

    /// The gains.
    pub fn gains(&self) -> &ComputedTorqueGains {
        &self.gains
    }

    /// The nominal model.
    pub fn robot(&self) -> &M {
        &self.robot
    }
}

impl<M: Manipulator> Controller for ComputedTorque<M> {
    type State = ComputedTorqueState<M::Workspace>;

    fn dof(&self) -> usize {
        self.robot.dof()
    }

    fn init_state(&self) -> Self::State {
        ComputedTorqueState {
            ws: self.robot.workspace(),
            a: vec![0.0; self.robot.dof()],
        }
    }

    #[inline]
    fn step(&self, state: &mut Self::State, x: &ControlInput<'_>, tc: &mut [f64]) {
        debug_assert!(x.q.len() == state.a.len() && tc.len() == state.a.len());
        let ComputedTorqueGains { kp, kd } = self.gains;
        for i in 0..state.a.len() {
            let e = x.q[i] - x.q_d[i];
            let e_dot = x.qd[i] - x.qd_d[i];
            state.a[i] = x.qdd_d[i] - kd * e_dot - kp * e;
        }
        self.robot
            .inverse_dynamics(&mut state.ws, x.q, x.qd, &state.a, tc);
    }
}

impl<M: Manipulator + Clone> Tunable for ComputedTorque<M> {
    type Gains = ComputedTorqueGains;

    fn gains(&self) -> &ComputedTorqueGains {
        &self.gains
    }

    fn with_gains(&self, gains: ComputedTorqueGains) -> Result<Self, Error> {
        Self::new(self.robot.clone(), gains)
    }
}
