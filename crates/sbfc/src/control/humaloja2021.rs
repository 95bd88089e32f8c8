//! `humaloja2021`: virtual decomposition control (VDC) with decentralized velocity observers
//! for the planar two-link arm, the semi-globally exponentially stable (SGES) baseline of
//! Table I (docs/baselines.md).
//!
//! Humaloja, Koivumäki, Paunonen, Mattila, *Decentralized observer design for virtual
//! decomposition control*, IEEE TAC 2021, doi:10.1109/TAC.2021.3083573 (arXiv 2002.01292).
//! The paper's text with parameters could not be found; the structure follows the authors'
//! public simulation model of a planar two-link arm as docs/baselines.md describes it. The
//! controller **never reads q̇**: it uses only its observers' estimates `q̂, v̂`.
//!
//! Link `i` carries its mass `m_i` at `lc_i` from its joint (for the presets a point mass at the
//! distal end, `lc_i = l_i`, `I_i = 0`). Link 2's frame sits at joint 2 with x along the link;
//! its spatial velocity is `V = [vx, vy, ω]`.
//!
//! ```text
//! observer, per joint:  e_o = q_i − q̂_i,   dq̂_i/dt = v̂_i + L1 e_o,   dv̂_i/dt = L2 e_o
//! required velocities:  q̇_ir = q̇_id + λ (q_id − q̂_i),   q̈_ir = q̈_id + λ (q̇_id − v̂_i)
//! link 2:  u = [l1 sin q̂2, l1 cos q̂2, 1]ᵀ
//!          V2r = [0, 0, 1]ᵀ q̇_2r + u q̇_1r,   V̂2 = [0, 0, 1]ᵀ v̂_2 + u v̂_1
//!          V̇2r = [l1 (cos q̂2 v̂2 q̇_1r + sin q̂2 q̈_1r), l1 (−sin q̂2 v̂2 q̇_1r + cos q̂2 q̈_1r),
//!                 q̈_1r + q̈_2r]
//!          F2r = M₂ V̇2r + C(V̂2) V2r + K_L (V2r − V̂2) + G₂
//!          M₂ = [[m2, 0, 0], [0, m2, m2 lc2], [0, m2 lc2, m2 lc2² + I2]]
//!          C(V) = ω [[0, −m2, −m2 lc2], [m2, 0, 0], [m2 lc2, 0, 0]]
//!          G₂ = [m2 g sin(q̂1+q̂2), m2 g cos(q̂1+q̂2), m2 lc2 g cos(q̂1+q̂2)]
//!          τ2r = F2r[2]
//! link 1:  τ1r = u · F2r + m1 lc1 g cos q̂1 + (m1 lc1² + I1) q̈_1r + K_L (q̇_1r − v̂_1)
//! joints:  T_c,i = Im q̈_ir + K_J (q̇_ir − v̂_i) + τ_ir
//! ```
//!
//! With exact estimates (`q̂ = q`, `v̂ = q̇`), `x_d = q`, `ẋ_d = q̇` and `Im = 0`, `T_c` is the
//! arm's inverse dynamics `M q̈_d + C q̇ + G` (tested): the virtual power flows add up.
//!
//! # What was inferred (not in any source we could read)
//! - **Model terms from the plant** (D18): `m, l, lc, I, g` are the `TwoLink`'s own;
//!   the public model has 2 where the physics gives `m2 l2² = 1` and `m1 l1² = 1`. `lc, I` are a
//!   generalisation (of point masses at the distal end); for the presets they are `l`
//!   and 0, exactly the point-mass formulas.
//! - **Gravity on link 2's x axis** (I20): first specified as `G₂ = [0, m2 g cos(q̂1+q̂2), …]`;
//!   the physics of a mass supported against gravity along −y in a frame at angle `q1 + q2` gives
//!   `m2 g sin(q̂1+q̂2)` there (without it joint 1's gravity compensation is short by
//!   `m2 l1 g sin q2 sin(q1+q2)`, up to 9.81 N·m). **Decision:** the physical term is the
//!   default ([`VdcGravity::Physical`]); that literal 0 is [`VdcGravity::ZeroX`].
//! - **Observers** (D19, a simplification): one second-order Luenberger observer
//!   per joint on the measured position, not the paper's decentralized design.
//! - **Observer gains** (**Decision** I19): the default is `L1 = 600`, `L2 = 90 000` (poles
//!   at −300 rad/s), not the first-specified 210, 200, with which this kinematic
//!   observer is far too slow for the `K_L, K_J` loop and the arm does not track; the L1, L2
//!   tuning bounds are widened accordingly. See [`Humaloja2021Gains::DEFAULT`].
//! - **Observer start:** the first sample sets `q̂ = q`, `v̂ = 0` (the controller cannot know
//!   `q(0)` before measuring it).
//! - **Observer integrator** (D19): forward Euler at the control rate, like SBFC's φ̂: at
//!   sample `k` the torque uses `q̂_k, v̂_k`, then
//!   `q̂_{k+1} = q̂_k + Ts (v̂_k + L1 e_o,k)`, `v̂_{k+1} = v̂_k + Ts L2 e_o,k`.
//!   [`Controller::check_period`] rejects a period for which this recursion is unstable
//!   (Jury: `Ts L2 < L1`, `Ts L1 − Ts² L2 < 2`, `4 − 2 Ts L1 + Ts² L2 > 0`).
//! - **Derivatives:** `q̈_ir` uses `v̂` for the derivative of `q̂` (I20), and `V̇2r` uses `v̂2` for
//!   the rate of `q̂2` (not `v̂2 + L1 e_o`).
//! - **Coulomb friction:** the public model's `tanh(q̇_ir)` term compensates a friction the
//!   cdc2024 plant does not have; omitted (D18).
//! - **Motor inertia** `Im = 0.1` kg·m² and the required-velocity form are from the public
//!   model; `Im` is a setting ([`Humaloja2021Options`]), not tuned. The cdc2024 plant has no
//!   motor inertia, so `Im q̈_ir` is a small, deliberate model mismatch.
//! - No parameter adaptation: VDC usually adapts the link parameters; this structure uses the
//!   known model, so none is implemented (D18).

use super::{ControlInput, Controller, Gains, Signal, SignalKind, Tunable};
use crate::dynamics::{Manipulator, TwoLink};
use crate::error::{Error, check};
use crate::math;

/// The five tunable gains of [`Humaloja2021`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Humaloja2021Gains {
    /// `λ` (1/s): position-error weight in the required velocities; typical 1–100 (default 10).
    pub lambda: f64,
    /// `K_L` (N·s/m for the force rows, N·m·s/rad for the moment row): link-level velocity
    /// feedback on `V_r − V̂`; typical 1–1000 (default 100).
    pub k_l: f64,
    /// `K_J` (N·m·s/rad): joint-level velocity feedback on `q̇_ir − v̂_i`; typical 1–1000
    /// (default 10).
    pub k_j: f64,
    /// `L1` (1/s): observer gain on the position estimate; typical 2 ω_o for observer poles
    /// at −ω_o, 100–10⁴ (default 600; I19: first specified 210).
    pub l1: f64,
    /// `L2` (1/s²): observer gain on the velocity estimate; typical ω_o², 10⁴–10⁷ (default
    /// 90 000; I19: first specified 200). The observer error's poles are the roots of
    /// `s² + L1 s + L2`; the velocity estimate lags by about `(L1/L2) q̈`.
    pub l2: f64,
}

impl Humaloja2021Gains {
    /// The default gains: the first-specified `λ, K_L, K_J` with a faster observer, poles at
    /// −300 rad/s (double): `L1 = 2·300`, `L2 = 300²`.
    ///
    /// **Decision** I19 (docs/baselines.md; first specified: `L1 = 210, L2 = 200`, [`Self::SLOW_OBSERVER`]):
    /// with this kinematic observer those values put a slow pole at `−L2/L1 ≈ −0.95` rad/s
    /// and lag the velocity estimate by `L1/L2 ≈ 1.05 s` times the acceleration, far below the
    /// bandwidth of the `K_L, K_J` velocity loop (≈ 170–500 rad/s on cdc2024); the closed loop
    /// then saturates and does not track (tested: > 1 rad on a slow reference). The public
    /// model's numbers presumably belong to its model-based observer. Poles at −300 rad/s keep
    /// `λ, K_L, K_J` working with a margin (poles at −200 and −210 still saturate
    /// 20 % of the time on a slow reference).
    pub const DEFAULT: Self = Self {
        lambda: 10.0,
        k_l: 100.0,
        k_j: 10.0,
        l1: 600.0,
        l2: 90_000.0,
    };

    /// The first-specified values (I19), from the public model: `λ = 10, K_L = 100, K_J = 10,
    /// L1 = 210, L2 = 200`. Too slow an observer for this controller (see [`Self::DEFAULT`]).
    pub const SLOW_OBSERVER: Self = Self {
        lambda: 10.0,
        k_l: 100.0,
        k_j: 10.0,
        l1: 210.0,
        l2: 200.0,
    };

    /// Default TLBO bounds `(name, lower, upper)`: [0.1, 1000] for `λ, K_L, K_J`;
    /// **Decision** (I19): `L1 ∈ [0.1, 10⁴]` (1/s, `Ts L1 ≤ 1` at 10 kHz) and `L2 ∈ [0.1, 10⁷]`
    /// (1/s², observer poles up to ≈ 3000 rad/s), because within the first-specified [0.1, 1000]
    /// the observer is at most ≈ 30 rad/s fast and no gains track (best found ≈ 0.2 rad on the
    /// cdc2024 healthy phase). Candidates whose Euler observer is unstable at the control
    /// period are rejected by [`Controller::check_period`].
    pub const BOUNDS: [(&'static str, f64, f64); 5] = [
        ("lambda", 0.1, 1000.0),
        ("k_l", 0.1, 1000.0),
        ("k_j", 0.1, 1000.0),
        ("l1", 0.1, 1e4),
        ("l2", 0.1, 1e7),
    ];

    /// The first-specified bounds (I19): [0.1, 1000] for every gain (see [`Self::BOUNDS`]).
    pub const NARROW_BOUNDS: [(&'static str, f64, f64); 5] = [
        ("lambda", 0.1, 1000.0),
        ("k_l", 0.1, 1000.0),
        ("k_j", 0.1, 1000.0),
        ("l1", 0.1, 1000.0),
        ("l2", 0.1, 1000.0),
    ];
}

super::gains!(
    Humaloja2021Gains,
    "humaloja2021 gains",
    [lambda, k_l, k_j, l1, l2]
);

/// The gravity vector of link 2's required force (module docs, "What was inferred").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VdcGravity {
    /// `[m2 g sin(q̂1+q̂2), m2 g cos(q̂1+q̂2), m2 lc2 g cos(q̂1+q̂2)]`: exact gravity compensation.
    #[default]
    Physical,
    /// `[0, m2 g cos(q̂1+q̂2), m2 lc2 g cos(q̂1+q̂2)]`, as first specified (I20).
    ZeroX,
}

/// Fixed (not tuned) settings of [`Humaloja2021`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Humaloja2021Options {
    /// `Im` (kg·m²): motor inertia of the joint model, ≥ 0; default 0.1 (public model).
    pub im: f64,
    /// Link 2's gravity vector; default [`VdcGravity::Physical`].
    pub gravity: VdcGravity,
}

impl Default for Humaloja2021Options {
    fn default() -> Self {
        Self {
            im: 0.1,
            gravity: VdcGravity::Physical,
        }
    }
}

/// VDC with decentralized observers for the planar two-link arm (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Humaloja2021 {
    /// `m1, m2` (kg), `l1` (m), `lc1, lc2` (m), `I1, I2` (kg·m²), `g` (m/s²) from the arm.
    m: [f64; 2],
    l1: f64,
    lc: [f64; 2],
    inertia: [f64; 2],
    g: f64,
    options: Humaloja2021Options,
    gains: Humaloja2021Gains,
}

/// The observers' estimates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Humaloja2021State {
    /// `q̂` (rad).
    pub q_hat: [f64; 2],
    /// `v̂` (rad/s).
    pub v_hat: [f64; 2],
    /// `false` until the first sample has set `q̂ = q`, `v̂ = 0`.
    pub started: bool,
}

impl Humaloja2021 {
    /// A controller whose model terms are `arm`'s own `m, l1, lc, I, g`.
    pub fn new(
        arm: &TwoLink,
        gains: Humaloja2021Gains,
        options: Humaloja2021Options,
    ) -> Result<Self, Error> {
        gains.validate()?;
        check(
            "im",
            options.im,
            "a finite motor inertia ≥ 0 (kg·m²)",
            |v| v.is_finite() && v >= 0.0,
        )?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        check("m1", arm.masses()[0], "a finite mass > 0 (kg)", positive)?;
        check("m2", arm.masses()[1], "a finite mass > 0 (kg)", positive)?;
        check("l1", arm.lengths()[0], "a finite length > 0 (m)", positive)?;
        check("lc1", arm.com()[0], "a finite distance > 0 (m)", positive)?;
        check("lc2", arm.com()[1], "a finite distance > 0 (m)", positive)?;
        for v in arm.inertias() {
            check("inertia", v, "a finite inertia ≥ 0 (kg·m²)", |v| {
                v.is_finite() && v >= 0.0
            })?;
        }
        check(
            "g",
            arm.gravity(),
            "a finite gravitational acceleration (m/s²)",
            f64::is_finite,
        )?;
        Ok(Self {
            m: arm.masses(),
            l1: arm.lengths()[0],
            lc: arm.com(),
            inertia: arm.inertias(),
            g: arm.gravity(),
            options,
            gains,
        })
    }

    /// The two-link arm behind a generic robot model, `None` for any other robot (a URDF
    /// chain): lets code generic over [`Manipulator`] build this controller, or refuse it
    /// with a clear error, since VDC is only implemented for the planar two-link arm.
    pub fn arm_of<M: Manipulator + 'static>(robot: &M) -> Option<&TwoLink> {
        (robot as &dyn std::any::Any).downcast_ref::<TwoLink>()
    }

    /// The gains.
    pub fn gains(&self) -> &Humaloja2021Gains {
        &self.gains
    }

    /// The fixed settings.
    pub fn options(&self) -> &Humaloja2021Options {
        &self.options
    }

    /// The estimates this sample uses: the state's, or `(q, 0)` at the first sample.
    #[inline]
    fn estimates(state: &Humaloja2021State, x: &ControlInput<'_>) -> ([f64; 2], [f64; 2]) {
        if state.started {
            (state.q_hat, state.v_hat)
        } else {
            ([x.q[0], x.q[1]], [0.0, 0.0])
        }
    }

    /// `T_c` from the estimates `(q̂, v̂)` and the reference (module docs).
    #[inline]
    fn torque(&self, q_hat: [f64; 2], v_hat: [f64; 2], x: &ControlInput<'_>) -> [f64; 2] {
        let Humaloja2021Gains {
            lambda, k_l, k_j, ..
        } = self.gains;
        let [m1, m2] = self.m;
        let [lc1, lc2] = self.lc;
        let [i1, i2] = self.inertia;
        let (l1, g) = (self.l1, self.g);

        // Required joint velocities and accelerations.
        let mut qr_dot = [0.0; 2];
        let mut qr_ddot = [0.0; 2];
        for i in 0..2 {
            qr_dot[i] = x.qd_d[i] + lambda * (x.q_d[i] - q_hat[i]);
            qr_ddot[i] = x.qdd_d[i] + lambda * (x.qd_d[i] - v_hat[i]);
        }

        // Link 2: velocities in its frame.
        let (s1, c1) = math::sin_cos(q_hat[0]);
        let (s2, c2) = math::sin_cos(q_hat[1]);
        let (s12, c12) = (s1 * c2 + c1 * s2, c1 * c2 - s1 * s2);
        let u = [l1 * s2, l1 * c2, 1.0];
        let v2r = [u[0] * qr_dot[0], u[1] * qr_dot[0], qr_dot[0] + qr_dot[1]];
        let v2_hat = [u[0] * v_hat[0], u[1] * v_hat[0], v_hat[0] + v_hat[1]];
        let v2r_dot = [
            l1 * (c2 * v_hat[1] * qr_dot[0] + s2 * qr_ddot[0]),
            l1 * (-s2 * v_hat[1] * qr_dot[0] + c2 * qr_ddot[0]),
            qr_ddot[0] + qr_ddot[1],
        ];
        let omega = v2_hat[2];
        let gravity_x = match self.options.gravity {
            VdcGravity::Physical => m2 * g * s12,
            VdcGravity::ZeroX => 0.0,
        };
        let f2r = [
            m2 * v2r_dot[0]
                + omega * (-m2 * v2r[1] - m2 * lc2 * v2r[2])
                + k_l * (v2r[0] - v2_hat[0])
                + gravity_x,
            m2 * v2r_dot[1]
                + m2 * lc2 * v2r_dot[2]
                + omega * m2 * v2r[0]
                + k_l * (v2r[1] - v2_hat[1])
                + m2 * g * c12,
            m2 * lc2 * v2r_dot[1]
                + (m2 * lc2 * lc2 + i2) * v2r_dot[2]
                + omega * m2 * lc2 * v2r[0]
                + k_l * (v2r[2] - v2_hat[2])
                + m2 * lc2 * g * c12,
        ];
        let tau2r = f2r[2];

        // Link 1: link 2's required force carried through joint 2, plus its own mass.
        let tau1r = u[0] * f2r[0]
            + u[1] * f2r[1]
            + u[2] * f2r[2]
            + m1 * lc1 * g * c1
            + (m1 * lc1 * lc1 + i1) * qr_ddot[0]
            + k_l * (qr_dot[0] - v_hat[0]);

        // Joints.
        let im = self.options.im;
        let tau_r = [tau1r, tau2r];
        let mut tc = [0.0; 2];
        for i in 0..2 {
            tc[i] = im * qr_ddot[i] + k_j * (qr_dot[i] - v_hat[i]) + tau_r[i];
        }
        tc
    }
}

impl Controller for Humaloja2021 {
    type State = Humaloja2021State;

    fn dof(&self) -> usize {
        2
    }

    /// The forward-Euler observer must be stable at `ts` (module docs).
    fn check_period(&self, ts: f64) -> Result<(), Error> {
        let (a, b) = (ts * self.gains.l1, ts * ts * self.gains.l2);
        check(
            "Ts L2 / L1",
            ts * self.gains.l2 / self.gains.l1,
            "< 1 so that the forward-Euler observer is stable (lower L2 or the control period)",
            |v| v < 1.0,
        )?;
        check(
            "Ts L1 - Ts^2 L2",
            a - b,
            "< 2 so that the forward-Euler observer is stable (lower L1 or the control period)",
            |v| v < 2.0,
        )?;
        check(
            "4 - 2 Ts L1 + Ts^2 L2",
            4.0 - 2.0 * a + b,
            "> 0 so that the forward-Euler observer is stable (lower L1 or the control period)",
            |v| v > 0.0,
        )
    }

    fn init_state(&self) -> Humaloja2021State {
        Humaloja2021State {
            q_hat: [0.0; 2],
            v_hat: [0.0; 2],
            started: false,
        }
    }

    #[inline]
    fn step(&self, state: &mut Humaloja2021State, x: &ControlInput<'_>, tc: &mut [f64]) {
        debug_assert!(x.q.len() == 2 && tc.len() == 2);
        let (q_hat, v_hat) = Self::estimates(state, x);
        tc.copy_from_slice(&self.torque(q_hat, v_hat, x));
        let Humaloja2021Gains { l1, l2, .. } = self.gains;
        for i in 0..2 {
            let e_o = x.q[i] - q_hat[i];
            state.q_hat[i] = q_hat[i] + x.ts * (v_hat[i] + l1 * e_o);
            state.v_hat[i] = v_hat[i] + x.ts * (l2 * e_o);
        }
        state.started = true;
    }

    fn signal_info(&self) -> &'static [Signal] {
        use SignalKind::Other;
        const SIGNALS: [Signal; 4] = [
            Signal::new("q_hat1", Other),
            Signal::new("q_hat2", Other),
            Signal::new("v_hat1", Other),
            Signal::new("v_hat2", Other),
        ];
        &SIGNALS
    }

    /// The estimates this sample uses (before the observer update).
    fn signals(&self, state: &Humaloja2021State, x: &ControlInput<'_>, out: &mut [f64]) {
        let (q_hat, v_hat) = Self::estimates(state, x);
        out[..2].copy_from_slice(&q_hat);
        out[2..4].copy_from_slice(&v_hat);
    }
}

impl Tunable for Humaloja2021 {
    type Gains = Humaloja2021Gains;

    fn gains(&self) -> &Humaloja2021Gains {
        &self.gains
    }

    fn with_gains(&self, gains: Humaloja2021Gains) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self {
            gains,
            ..self.clone()
        })
    }
}
