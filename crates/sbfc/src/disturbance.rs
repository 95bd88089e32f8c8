//! The unknown disturbance `d(q, q̇, t)`: friction and external load (eq. 3007; docs/task.md,
//! "Disturbance").
//!
//! **Decision** D1 (docs/model.md): `d` enters at torque level, `M q̈ + C q̇ + G = S(T) + d`, which
//! means the same for any robot; [`Entry::Acceleration`] adds it to `q̈` instead, as eq. 13
//! literally writes it.

use crate::math::{TrigCache, TrigCache2, sin};

/// Where the disturbance enters the dynamics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Entry {
    /// `M q̈ + C q̇ + G = S(T) + d` (default).
    #[default]
    Torque,
    /// `q̈ = M⁻¹ (S(T) − C q̇ − G) + d` (eq. 13 as written).
    Acceleration,
}

/// A disturbance model.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Disturbance {
    /// `d = 0`.
    #[default]
    None,
    /// The case study's two-joint disturbance (eq. 3007):
    /// `d = [0.6 sin(0.8 q̇1 q2) + 3 sin(2 t), −1.6 sin(1.8 q2) + 1.3 sin(0.7 q̇2) − 0.2 q2]`.
    Cdc2024,
    /// Per joint `−viscous_i q̇_i − coulomb_i tanh(q̇_i / 0.01) + amplitude_i sin(omega_i t)`:
    /// friction and a periodic load for any robot (N·m, N·m·s/rad, rad/s).
    Friction {
        viscous: Vec<f64>,
        coulomb: Vec<f64>,
        amplitude: Vec<f64>,
        omega: Vec<f64>,
    },
    /// A constant torque per joint (N·m or N): the lumped-uncertainty estimate that online
    /// look-ahead tuning holds over a rollout.
    Constant(Vec<f64>),
}

/// Scratch for [`Disturbance::eval_cached`]: a trigonometric cache per sine, and the last
/// sine of time. Create it with [`Disturbance::workspace`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceWorkspace {
    /// `Cdc2024`: the state's sines `(0.8 q̇1 q2, 0.7 q̇2)` together (they come last in an RK4
    /// stage), `1.8 q2` and `2 t` apart, so that a refill of the time's cache never delays
    /// the state's.
    state: TrigCache2,
    q2: TrigCache,
    time: TrigCache,
    /// The last `2 t` (bits) and its sine: RK4's stages 2 and 3 share their time.
    last_2t: u64,
    sin_2t: f64,
}

impl Default for DisturbanceWorkspace {
    fn default() -> Self {
        Self {
            state: TrigCache2::default(),
            q2: TrigCache::default(),
            time: TrigCache::default(),
            last_2t: f64::NAN.to_bits(),
            sin_2t: f64::NAN,
        }
    }
}

impl Disturbance {
    /// A workspace for [`Disturbance::eval_cached`].
    pub fn workspace(&self) -> DisturbanceWorkspace {
        DisturbanceWorkspace::default()
    }

    /// [`Disturbance::eval`] with the sines from the workspace's trigonometric caches (each within
    /// ≈ 1.7e-16 of exact; a function of `t, q, q̇` alone, whatever `ws` saw before: a sine of
    /// `2 t` is reused only for the same bits of `2 t`).
    #[inline(always)]
    pub fn eval_cached(
        &self,
        ws: &mut DisturbanceWorkspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
        d: &mut [f64],
    ) {
        match self {
            Self::Cdc2024 => {
                let [a0, a1, a2, a3] = Self::cdc2024_angles(t, q, qd);
                if a1.to_bits() != ws.last_2t {
                    (ws.last_2t, ws.sin_2t) = (a1.to_bits(), ws.time.sin(a1));
                }
                let s2 = ws.q2.sin(a2);
                let [s0, s3] = ws.state.sin([a0, a3]);
                Self::cdc2024_from([s0, ws.sin_2t, s2, s3], q, d);
            }
            _ => self.eval(t, q, qd, d),
        }
    }

    /// The arguments of the four sines of eq. 3007: `0.8 q̇1 q2`, `2 t`, `1.8 q2`, `0.7 q̇2`.
    #[inline(always)]
    fn cdc2024_angles(t: f64, q: &[f64], qd: &[f64]) -> [f64; 4] {
        [0.8 * qd[0] * q[1], 2.0 * t, 1.8 * q[1], 0.7 * qd[1]]
    }

    /// Eq. 3007 from the sines of [`Self::cdc2024_angles`].
    #[inline(always)]
    fn cdc2024_from(sines: [f64; 4], q: &[f64], d: &mut [f64]) {
        d[0] = 0.6 * sines[0] + 3.0 * sines[1];
        d[1] = -1.6 * sines[2] + 1.3 * sines[3] - 0.2 * q[1];
    }

    /// Number of joints it is defined for, `None` if any.
    pub fn dof(&self) -> Option<usize> {
        match self {
            Self::None => None,
            Self::Cdc2024 => Some(2),
            Self::Friction { viscous, .. } => Some(viscous.len()),
            Self::Constant(d) => Some(d.len()),
        }
    }

    /// `d(q, q̇, t)` into `d`.
    #[inline]
    pub fn eval(&self, t: f64, q: &[f64], qd: &[f64], d: &mut [f64]) {
        match self {
            Self::None => d.fill(0.0),
            Self::Constant(c) => d.copy_from_slice(c),
            Self::Cdc2024 => {
                let sines = Self::cdc2024_angles(t, q, qd).map(sin);
                Self::cdc2024_from(sines, q, d);
            }
            Self::Friction {
                viscous,
                coulomb,
                amplitude,
                omega,
            } => {
                for i in 0..d.len() {
                    d[i] = -viscous[i] * qd[i] - coulomb[i] * (qd[i] / 0.01).tanh()
                        + amplitude[i] * sin(omega[i] * t);
                }
            }
        }
    }
}
