//! What the model misses, estimated from measurements only: per joint an actuator
//! **effectiveness** `λ̂` and a lumped **offset** `d̂`.
//!
//! The true loop obeys `M q̈ + C q̇ + G = S(T) + d` with faulty actuators,
//! `T = (1 − ε) T_c + ε T_sat` (eq. 3), so unsaturated `S(T) = λ̄ T_c + s_max` (eq. 11, 99). A
//! controller knows its model robot `M₀, C₀, G₀`, its own command `T_c` and the torque limits.
//! At control sample `k` (period `Ts`) it can compute the torque its model says was needed,
//!
//! ```text
//! y_k = M₀(q̄) q̈_k + C₀(q̄, q̄̇) q̄̇ + G₀(q̄),   q̈_k = (q̇_k − q̇_{k−1}) / Ts,   q̄ = (q_k + q_{k−1}) / 2
//! ```
//!
//! (`q̄̇` likewise), and regress it on the command `u = T_c,k−1` held over the interval:
//! `y ≈ λ̂ u + d̂`. Per joint, exponentially weighted sums (memory `τ`: weights
//! `e^{−(k−j) Ts / τ}`) of the samples whose command was inside the limits give
//!
//! ```text
//! λ̂ = (S_uy + ρ) / (S_uu + ρ)  clamped into [0.02, 1],    d̂ = ȳ − λ̂ ū
//! ```
//!
//! with `ū, ȳ` the weighted means, `S_uu, S_uy` the weighted (co)variances and `ρ = (0.025 T̄)²`
//! a ridge that pulls `λ̂` towards 1 (healthy) unless the commands vary enough to show
//! otherwise. One sample gives `λ̂ = 1`, `d̂ = y − u`: the plain lumped uncertainty. `d̂`
//! absorbs the disturbance, a stuck torque and the model's own error; `λ̂` the loss of
//! effectiveness. Nothing here reads `ε`, `d` or the true `S(T)`. Samples with a command at
//! or beyond a limit are skipped: there the applied torque no longer follows the command, and
//! the estimate holds its last value.
//!
//! The rollout model then applies `S(λ̂ T_c) + d̂`: a constant fault `ε̂ = 1 − λ̂` before the
//! known limits, and `d̂` as a constant torque after them.

use std::ops::ControlFlow;

use crate::actuator::TorqueLimit;
use crate::dynamics::Manipulator;
use crate::sim::{Observer, Sample};

/// Lowest effectiveness the estimate reports (Remark 1: `ε = 1` would be uncontrollable).
pub const MIN_EFFECTIVENESS: f64 = 0.02;

/// Exponentially weighted sums of one joint's samples: weight, `u`, `u²`, `y`, `u y`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sums {
    w: f64,
    u: f64,
    uu: f64,
    y: f64,
    uy: f64,
}

/// The estimate `(λ̂, d̂)` (module docs), updated at every control sample it observes.
#[derive(Clone, Debug)]
pub struct UncertaintyEstimator<M: Manipulator> {
    robot: M,
    ws: M::Workspace,
    limits: Vec<TorqueLimit>,
    every: u64,
    ts: f64,
    /// Weight of the past per control sample, `e^{−Ts/τ}`.
    beta: f64,
    /// `q`, `q̇` and `T_c` at the previous control sample.
    prev: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    q_mid: Vec<f64>,
    qd_mid: Vec<f64>,
    qdd: Vec<f64>,
    y: Vec<f64>,
    sums: Vec<Sums>,
    effectiveness: Vec<f64>,
    offset: Vec<f64>,
}

impl<M: Manipulator> UncertaintyEstimator<M> {
    /// For a controller that assumes `robot` with actuator `limits`, sampling every
    /// `control_every` steps of `dt`, with memory `memory` (s; > 0).
    pub fn new(robot: M, limits: &[TorqueLimit], dt: f64, control_every: u32, memory: f64) -> Self {
        let n = robot.dof();
        let ts = dt * f64::from(control_every);
        let z = || vec![0.0; n];
        Self {
            ws: robot.workspace(),
            robot,
            limits: limits.to_vec(),
            every: u64::from(control_every),
            ts,
            beta: crate::math::exp(-ts / memory),
            prev: None,
            q_mid: z(),
            qd_mid: z(),
            qdd: z(),
            y: z(),
            sums: vec![Sums::default(); n],
            effectiveness: vec![1.0; n],
            offset: z(),
        }
    }

    /// `λ̂` per joint, in `[0.02, 1]`; 1 before the first estimate.
    pub fn effectiveness(&self) -> &[f64] {
        &self.effectiveness
    }

    /// `d̂` per joint (N·m or N); 0 before the first estimate.
    pub fn offset(&self) -> &[f64] {
        &self.offset
    }

    fn update(&mut self, s: &Sample<'_>) {
        let Some((q0, qd0, u0)) = &mut self.prev else {
            self.prev = Some((s.q.to_vec(), s.qd.to_vec(), s.tc.to_vec()));
            return;
        };
        let n = s.q.len();
        for i in 0..n {
            self.q_mid[i] = 0.5 * (s.q[i] + q0[i]);
            self.qd_mid[i] = 0.5 * (s.qd[i] + qd0[i]);
            self.qdd[i] = (s.qd[i] - qd0[i]) / self.ts;
        }
        self.robot.inverse_dynamics(
            &mut self.ws,
            &self.q_mid,
            &self.qd_mid,
            &self.qdd,
            &mut self.y,
        );
        for i in 0..n {
            let (u, y, limit) = (u0[i], self.y[i], self.limits[i]);
            if !(u > limit.lower && u < limit.upper && y.is_finite()) {
                continue;
            }
            let b = self.beta;
            let m = &mut self.sums[i];
            m.w = b * m.w + 1.0;
            m.u = b * m.u + u;
            m.uu = b * m.uu + u * u;
            m.y = b * m.y + y;
            m.uy = b * m.uy + u * y;
            let (u_mean, y_mean) = (m.u / m.w, m.y / m.w);
            let s_uu = (m.uu / m.w - u_mean * u_mean).max(0.0);
            let s_uy = m.uy / m.w - u_mean * y_mean;
            let ridge = (0.025 * limit.upper.abs().max(limit.lower.abs())).powi(2);
            let lambda = ((s_uy + ridge) / (s_uu + ridge)).clamp(MIN_EFFECTIVENESS, 1.0);
            self.effectiveness[i] = lambda;
            self.offset[i] = y_mean - lambda * u_mean;
        }
        q0.copy_from_slice(s.q);
        qd0.copy_from_slice(s.qd);
        u0.copy_from_slice(s.tc);
    }
}

impl<M: Manipulator> Observer for UncertaintyEstimator<M> {
    #[inline]
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        if self.every == 1 || s.k.is_multiple_of(self.every) {
            self.update(s);
        }
        ControlFlow::Continue(())
    }

    #[inline]
    fn wants_signals(&self) -> bool {
        false
    }
}
