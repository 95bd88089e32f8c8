//! The unknown disturbance `d(q, q̇, t)`: friction and external load (eq. 3007; docs/task.md,
//! "Disturbance").
//!
//! **Decision** D1 (docs/model.md): `d` enters at torque level, `M q̈ + C q̇ + G = S(T) + d`, which
//! means the same for any robot; [`Entry::Acceleration`] adds it to `q̈` instead, as eq. 13
//! literally writes it.

use crate::math::{TrigCache2, sin, tanh};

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
    /// `d = Σ_j d_j`: the terms evaluated at the same `(t, q, q̇)` and added in order,
    /// `((0 + d_1) + d_2) + …` (so one term alone has its own bits). Terms may be sums.
    Sum(Vec<Disturbance>),
}

/// `Friction`'s periodic load `a sin(ω t)`. Without one (`ω = ±0`, the usual case) the sine
/// is skipped: `sin(±0) = ±0` is `ω t` itself for any finite `t`, so the bits are the same.
#[inline(always)]
pub(crate) fn load(amplitude: f64, omega: f64, t: f64) -> f64 {
    let wt = omega * t;
    amplitude * if omega == 0.0 { wt } else { sin(wt) }
}

/// `Friction`'s torque on one joint: `−viscous q̇ − coulomb tanh(q̇ / 0.01) + load`.
#[inline(always)]
fn friction_torque(viscous: f64, coulomb: f64, load: f64, qd: f64) -> f64 {
    -viscous * qd - coulomb * tanh(qd / 0.01) + load
}

/// `Friction`'s torques `f` (from `[viscous, coulomb, amplitude, omega]`) into `d`: `d_i = f_i`,
/// or `d_i += f_i` with `ADD`.
#[inline(always)]
fn friction<const ADD: bool>(coeffs: [&[f64]; 4], t: f64, qd: &[f64], d: &mut [f64]) {
    let [viscous, coulomb, amplitude, omega] = coeffs;
    let joints = viscous
        .iter()
        .zip(coulomb)
        .zip(amplitude.iter().zip(omega))
        .zip(qd);
    for (d, (((&v, &c), (&a, &w)), &qd)) in d.iter_mut().zip(joints) {
        let f = friction_torque(v, c, load(a, w, t), qd);
        *d = if ADD { *d + f } else { f };
    }
}

/// Scratch for [`Disturbance::eval_cached`]: trigonometric caches for the sines. Create it
/// with [`Disturbance::workspace`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DisturbanceWorkspace {
    /// `Cdc2024`: the sines of the velocities, `(0.8 q̇1 q2, 0.7 q̇2)`, that come last in an
    /// RK4 stage, apart from `(1.8 q2, 2 t)`, known earlier: a refill of the time's or
    /// `q2`'s cell (every ~10 steps) then never delays the velocities' pair.
    late: TrigCache2,
    early: TrigCache2,
}

impl Disturbance {
    /// A workspace for [`Disturbance::eval_cached`].
    pub fn workspace(&self) -> DisturbanceWorkspace {
        DisturbanceWorkspace::default()
    }

    /// [`Disturbance::eval`] with the sines from the workspace's trigonometric caches (each within
    /// ≈ 1.7e-16 of exact; a function of `t, q, q̇` alone, whatever `ws` saw before).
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
                let [s2, s1] = ws.early.sin([a2, a1]);
                let [s0, s3] = ws.late.sin([a0, a3]);
                Self::cdc2024_from([s0, s1, s2, s3], q, d);
            }
            Self::Sum(_) => {
                d.fill(0.0);
                self.accumulate(Some(ws), t, q, qd, d);
            }
            _ => self.eval(t, q, qd, d),
        }
    }

    /// `d += self(t, q, q̇)`, with the sines of `Cdc2024` from `ws`'s caches when given (else
    /// exact): each term's value has the bits of its own `eval` / `eval_cached`.
    fn accumulate(
        &self,
        mut ws: Option<&mut DisturbanceWorkspace>,
        t: f64,
        q: &[f64],
        qd: &[f64],
        d: &mut [f64],
    ) {
        match self {
            Self::None => {}
            Self::Constant(c) => {
                for (d, c) in d.iter_mut().zip(c) {
                    *d += c;
                }
            }
            Self::Cdc2024 => {
                let mut e = [0.0; 2];
                match ws {
                    Some(ws) => self.eval_cached(ws, t, q, qd, &mut e),
                    None => self.eval(t, q, qd, &mut e),
                }
                d[0] += e[0];
                d[1] += e[1];
            }
            Self::Friction {
                viscous,
                coulomb,
                amplitude,
                omega,
            } => friction::<true>([viscous, coulomb, amplitude, omega], t, qd, d),
            Self::Sum(terms) => {
                for term in terms {
                    term.accumulate(ws.as_deref_mut(), t, q, qd, d);
                }
            }
        }
    }

    /// Checks that every list has one entry per joint of an `n`-joint robot (terms of a sum
    /// included).
    pub fn check_len(&self, n: usize) -> Result<(), crate::Error> {
        use crate::error::check_len;
        match self {
            Self::None => Ok(()),
            Self::Cdc2024 => check_len("disturbance", 2, n),
            Self::Constant(c) => check_len("disturbance", c.len(), n),
            Self::Friction {
                viscous,
                coulomb,
                amplitude,
                omega,
            } => {
                check_len("disturbance.viscous", viscous.len(), n)?;
                check_len("disturbance.coulomb", coulomb.len(), n)?;
                check_len("disturbance.amplitude", amplitude.len(), n)?;
                check_len("disturbance.omega", omega.len(), n)
            }
            Self::Sum(terms) => terms.iter().try_for_each(|term| term.check_len(n)),
        }
    }

    /// [`Disturbance::eval_cached`] for two joints, on values: nothing of the caller's escapes
    /// to memory (the two-joint RK4 keeps its stage state in registers). `Cdc2024`, `None` and
    /// `Constant` inline; other models through an out-of-line [`Disturbance::eval`].
    #[inline(always)]
    pub fn eval_cached2(
        &self,
        ws: &mut DisturbanceWorkspace,
        t: f64,
        q: [f64; 2],
        qd: [f64; 2],
    ) -> [f64; 2] {
        let mut d = [0.0; 2];
        match self {
            Self::Cdc2024 => self.eval_cached(ws, t, &q, &qd, &mut d),
            Self::None => {}
            Self::Constant(c) => d = [c[0], c[1]],
            Self::Sum(_) => d = self.sum2(ws, t, q, qd),
            _ => d = self.eval2(t, q, qd),
        }
        d
    }

    #[inline(never)]
    fn sum2(&self, ws: &mut DisturbanceWorkspace, t: f64, q: [f64; 2], qd: [f64; 2]) -> [f64; 2] {
        let mut d = [0.0; 2];
        self.eval_cached(ws, t, &q, &qd, &mut d);
        d
    }

    #[inline(never)]
    fn eval2(&self, t: f64, q: [f64; 2], qd: [f64; 2]) -> [f64; 2] {
        let mut d = [0.0; 2];
        self.eval(t, &q, &qd, &mut d);
        d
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
            Self::Sum(terms) => terms.iter().find_map(Self::dof),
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
            } => friction::<false>([viscous, coulomb, amplitude, omega], t, qd, d),
            Self::Sum(_) => {
                d.fill(0.0);
                self.accumulate(None, t, q, qd, d);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Friction on 1 … 9 joints has the bits of the one-joint formula, alone and as a term of
    /// a sum.
    #[test]
    fn friction_has_the_scalar_bits() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for n in 1..=9 {
            for _ in 0..200 {
                let mut draw =
                    |lo: f64, hi: f64| (0..n).map(|_| rng.random_range(lo..hi)).collect::<Vec<_>>();
                let (viscous, coulomb, amplitude) =
                    (draw(0.0, 2.0), draw(0.0, 1.0), draw(-1.0, 1.0));
                let omega = draw(-3.0, 3.0)
                    .into_iter()
                    .map(|w| if w < 0.0 { 0.0 } else { w })
                    .collect();
                let qd = draw(-0.5, 0.5);
                let t = rng.random_range(0.0..10.0);
                let friction = Disturbance::Friction {
                    viscous,
                    coulomb,
                    amplitude,
                    omega,
                };
                let Disturbance::Friction {
                    viscous,
                    coulomb,
                    amplitude,
                    omega,
                } = &friction
                else {
                    unreachable!()
                };
                let want: Vec<u64> = (0..n)
                    .map(|i| {
                        friction_torque(
                            viscous[i],
                            coulomb[i],
                            load(amplitude[i], omega[i], t),
                            qd[i],
                        )
                        .to_bits()
                    })
                    .collect();
                let mut d = vec![f64::NAN; n];
                friction.eval(t, &[0.0; 9][..n], &qd, &mut d);
                assert_eq!(
                    d.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    want,
                    "n = {n}"
                );
                let sum = Disturbance::Sum(vec![friction.clone()]);
                sum.eval(t, &[0.0; 9][..n], &qd, &mut d);
                let plus_zero: Vec<u64> = want
                    .iter()
                    .map(|&b| (0.0 + f64::from_bits(b)).to_bits())
                    .collect();
                assert_eq!(
                    d.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    plus_zero,
                    "sum, n = {n}"
                );
            }
        }
    }

    /// The skipped sine of a load-free joint changes no bit, signed zeros included.
    #[test]
    fn load_without_a_sine_has_the_sines_bits() {
        for amplitude in [0.0, -0.0, 1.5, -2.0, 1e300] {
            for omega in [0.0, -0.0, 3.0] {
                for t in [0.0, 1e-4, 2.5, 1e6, -1.0] {
                    let direct = amplitude * sin(omega * t);
                    assert_eq!(
                        load(amplitude, omega, t).to_bits(),
                        direct.to_bits(),
                        "a = {amplitude}, ω = {omega}, t = {t}"
                    );
                }
            }
        }
    }
}
