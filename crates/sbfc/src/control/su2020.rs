//! `su2020`: a **stand-in** for the finite-time-stable (FTS) baseline of Table I
//! (docs/baselines.md).
//!
//! The paper compares with Su et al. (2020), a finite-time controller whose exact law could not
//! be found. **Decision** D20: this is a standard nonsingular *integral terminal sliding
//! mode* controller of the same class — a stand-in, not the cited paper's controller, and every
//! report and plot must say so.
//!
//! ```text
//! e = q − x_d,   ė = q̇ − ẋ_d,   sig^a(x) = |x|^a sign(x)  (elementwise)
//! s = ė + ∫₀ᵗ (k1 sig^α1(e) + k2 sig^α2(ė)) dτ − ė(0),      α1 = α2 / (2 − α2),  0 < α2 < 1
//! T_c = M0(q) (ẍ_d − k1 sig^α1(e) − k2 sig^α2(ė) − K s − η sat(s/φ)) + C0(q, q̇) q̇ + G0(q)
//! ```
//!
//! `M0, C0, G0` are the plant's own nominal model (no disturbance, no faults); `T_c` is one
//! inverse-dynamics call, so it works for any [`Manipulator`]. On the nominal plant
//! `ṡ = −K s − η sat(s/φ)` and `s(0) = 0`: the error starts on the sliding surface
//! `ë = −k1 sig^α1(e) − k2 sig^α2(ė)`, which converges in finite time; `sat` (a boundary layer
//! of width φ) replaces `sign` to avoid chattering. Gains are scalars shared by all joints.
//!
//! **Discretisation** (I21; the integral advanced at the control rate, like SBFC's φ̂): the
//! state is `z = ∫ … − ė(0)`. At the first sample `z_0 = −ė_0` (so `s_0 = 0`); at sample `k`,
//! `s_k = ė_k + z_k`, `T_c` uses `s_k`, then forward Euler
//! `z_{k+1} = z_k + Ts (k1 sig^α1(e_k) + k2 sig^α2(ė_k))` with the sample's `e_k, ė_k`.

use super::{ControlInput, Controller, Gains, Signal, SignalKind, Tunable};
use crate::dynamics::Manipulator;
use crate::error::{Error, check};

/// `sig^a(x) = |x|^a sign(x)`; `sig^a(0) = 0`.
#[inline]
pub fn sig(x: f64, a: f64) -> f64 {
    x.abs().powf(a).copysign(x)
}

/// `sat(x) = clamp(x, −1, 1)`.
#[inline]
pub fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// The six gains of the [`Su2020`] stand-in, shared by every joint.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Su2020Gains {
    /// `k1` (rad^(1−α1)/s²): weight of `sig^α1(e)` on the sliding surface; typical 1–500
    /// (default 25).
    pub k1: f64,
    /// `k2` (rad^(1−α2)/s^(2−α2)): weight of `sig^α2(ė)`; typical 1–500 (default 10).
    pub k2: f64,
    /// `α2` (dimensionless): exponent on `ė`, in (0, 1); `α1 = α2/(2 − α2)`; default 0.7.
    pub alpha2: f64,
    /// `K` (1/s): linear reaching gain on `s`; typical 1–500 (default 20).
    pub k: f64,
    /// `η` (rad/s²): switching gain, the disturbance bound it rejects divided by the inertia;
    /// typical 0.1–500 (default 2).
    pub eta: f64,
    /// `φ` (rad/s): boundary-layer width of `sat(s/φ)`; typical 1e-3–1 (default 0.05).
    pub phi: f64,
}

impl Su2020Gains {
    /// The defaults (docs/baselines.md, D20).
    pub const DEFAULT: Self = Self {
        k1: 25.0,
        k2: 10.0,
        alpha2: 0.7,
        k: 20.0,
        eta: 2.0,
        phi: 0.05,
    };

    /// Default TLBO bounds `(name, lower, upper)` (docs/baselines.md, D20).
    pub const BOUNDS: [(&'static str, f64, f64); 6] = [
        ("k1", 0.1, 500.0),
        ("k2", 0.1, 500.0),
        ("alpha2", 0.1, 0.95),
        ("k", 0.1, 500.0),
        ("eta", 0.1, 500.0),
        ("phi", 1e-3, 1.0),
    ];

    /// `α1 = α2 / (2 − α2)`, in (0, 1) when `α2` is.
    pub fn alpha1(&self) -> f64 {
        self.alpha2 / (2.0 - self.alpha2)
    }
}

/// Every gain finite and `> 0`, and `0 < α2 < 1`.
fn validate(g: &Su2020Gains) -> Result<(), Error> {
    for (name, value) in Su2020Gains::NAMES.iter().zip(g.to_array()) {
        if *name == "alpha2" {
            check(name, value, "an exponent in (0, 1)", |v| v > 0.0 && v < 1.0)?;
        } else {
            check(name, value, "a finite gain > 0", |v| {
                v.is_finite() && v > 0.0
            })?;
        }
    }
    Ok(())
}

super::gains!(
    Su2020Gains,
    "su2020 gains",
    [k1, k2, alpha2, k, eta, phi],
    validate = validate
);

/// The integral terminal sliding-mode stand-in for Su et al. (2020) (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Su2020<M> {
    robot: M,
    gains: Su2020Gains,
}

/// The sliding-surface integral and the nominal model's buffers.
#[derive(Clone, Debug)]
pub struct Su2020State<W> {
    /// `z = ∫₀ᵗ (k1 sig^α1(e) + k2 sig^α2(ė)) dτ − ė(0)` per joint (rad/s), so `s = ė + z`.
    pub z: Vec<f64>,
    /// `false` until the first sample has set `z_0 = −ė_0`.
    pub started: bool,
    ws: W,
    a: Vec<f64>,
}

impl<M: Manipulator> Su2020<M> {
    /// A controller using `robot` (the plant's own model) as its nominal model.
    pub fn new(robot: M, gains: Su2020Gains) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self { robot, gains })
    }

    /// The gains.
    pub fn gains(&self) -> &Su2020Gains {
        &self.gains
    }

    /// The nominal model.
    pub fn robot(&self) -> &M {
        &self.robot
    }

    /// `s_i` at this sample given the state (the first sample has `s = 0`).
    #[inline]
    fn surface(state: &Su2020State<M::Workspace>, x: &ControlInput<'_>, i: usize) -> f64 {
        if state.started {
            (x.qd[i] - x.qd_d[i]) + state.z[i]
        } else {
            0.0
        }
    }
}

impl<M: Manipulator> Controller for Su2020<M> {
    type State = Su2020State<M::Workspace>;

    fn dof(&self) -> usize {
        self.robot.dof()
    }

    fn init_state(&self) -> Self::State {
        let n = self.robot.dof();
        Su2020State {
            z: vec![0.0; n],
            started: false,
            ws: self.robot.workspace(),
            a: vec![0.0; n],
        }
    }

    #[inline]
    fn step(&self, state: &mut Self::State, x: &ControlInput<'_>, tc: &mut [f64]) {
        let n = state.z.len();
        debug_assert!(x.q.len() == n && tc.len() == n);
        let g = &self.gains;
        let alpha1 = g.alpha1();
        if !state.started {
            for i in 0..n {
                state.z[i] = -(x.qd[i] - x.qd_d[i]);
            }
            state.started = true;
        }
        for i in 0..n {
            let e = x.q[i] - x.q_d[i];
            let e_dot = x.qd[i] - x.qd_d[i];
            let s = e_dot + state.z[i];
            let surface_rate = g.k1 * sig(e, alpha1) + g.k2 * sig(e_dot, g.alpha2);
            state.a[i] = x.qdd_d[i] - surface_rate - g.k * s - g.eta * sat(s / g.phi);
            state.z[i] += x.ts * surface_rate;
        }
        self.robot
            .inverse_dynamics(&mut state.ws, x.q, x.qd, &state.a, tc);
    }

    fn signal_info(&self) -> &'static [Signal] {
        const SIGNALS: [Signal; 1] = [Signal::new("s_norm", SignalKind::Other)];
        &SIGNALS
    }

    /// `‖s‖` at the sample (rad/s).
    fn signals(&self, state: &Self::State, x: &ControlInput<'_>, out: &mut [f64]) {
        let sq: f64 = (0..state.z.len())
            .map(|i| Self::surface(state, x, i).powi(2))
            .sum();
        out[0] = sq.sqrt();
    }
}

impl<M: Manipulator + Clone> Tunable for Su2020<M> {
    type Gains = Su2020Gains;

    fn gains(&self) -> &Su2020Gains {
        &self.gains
    }

    fn with_gains(&self, gains: Su2020Gains) -> Result<Self, Error> {
        Self::new(self.robot.clone(), gains)
    }
}
