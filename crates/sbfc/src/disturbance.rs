//! The unknown disturbance `d(q, q̇, t)`: friction and external load (eq. 3007; SPEC §1, §5).
//!
//! **Decision** (SPEC §1): `d` enters at torque level, `M q̈ + C q̇ + G = S(T) + d`, which means
//! the same for any robot; [`Entry::Acceleration`] adds it to `q̈` instead, as eq. 13 literally
//! writes it.

use crate::math::sin;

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
}

impl Disturbance {
    /// Number of joints it is defined for, `None` if any.
    pub fn dof(&self) -> Option<usize> {
        match self {
            Self::None => None,
            Self::Cdc2024 => Some(2),
            Self::Friction { viscous, .. } => Some(viscous.len()),
        }
    }

    /// `d(q, q̇, t)` into `d`.
    #[inline]
    pub fn eval(&self, t: f64, q: &[f64], qd: &[f64], d: &mut [f64]) {
        match self {
            Self::None => d.fill(0.0),
            Self::Cdc2024 => {
                d[0] = 0.6 * sin(0.8 * qd[0] * q[1]) + 3.0 * sin(2.0 * t);
                d[1] = -1.6 * sin(1.8 * q[1]) + 1.3 * sin(0.7 * qd[1]) - 0.2 * q[1];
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
