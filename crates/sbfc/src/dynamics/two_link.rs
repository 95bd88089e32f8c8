//! The planar two-link arm of the case study, moving in a vertical plane (docs/model.md).
//!
//! Angles are measured from the horizontal x axis, gravity acts along −y. Link `i` has mass
//! `m_i`, length `l_i`, centre of mass at `lc_i` from its joint and inertia `I_i` about its
//! centre of mass:
//!
//! ```text
//! M11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2
//! M12 = M21 = m2 (lc2² + l1 lc2 cos q2) + I2,        M22 = m2 lc2² + I2
//! h   = −m2 l1 lc2 sin q2;   C = [[h q̇2, h (q̇1 + q̇2)], [−h q̇1, 0]]
//! G1  = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2),   G2 = m2 lc2 g cos(q1 + q2)
//! ```

use super::{Joint, JointKind, LaneDynamics, Lanes, Manipulator};
use crate::error::{Error, check};
use crate::math::{self, Real, TrigCache2, TrigCacheLanes};

/// Constants of the planar two-link arm (units: kg, m, kg·m², m/s²), checked by
/// [`TwoLink::new`]: finite, non-negative masses, distances and inertias, positive lengths,
/// and a mass matrix that is positive definite at every `q`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TwoLink {
    m: [f64; 2],
    l: [f64; 2],
    lc: [f64; 2],
    inertia: [f64; 2],
    g: f64,
    #[serde(skip)]
    joints: [Joint; 2],
    /// The products of constants of [`Coefficients`], computed once with the constants.
    #[serde(skip)]
    k: Coefficients,
}

impl TwoLink {
    /// An arm with link masses `m` (kg), lengths `l` (m), joint-to-centre-of-mass distances
    /// `lc` (m), inertias about the centres of mass `inertia` (kg·m²) and gravity `g` along −y
    /// (m/s²); an error names the first constant that is not allowed.
    pub fn new(
        m: [f64; 2],
        l: [f64; 2],
        lc: [f64; 2],
        inertia: [f64; 2],
        g: f64,
    ) -> Result<Self, Error> {
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        for (field, v) in [("m1", m[0]), ("m2", m[1])] {
            check(field, v, "a finite mass ≥ 0 (kg)", nonneg)?;
        }
        for (field, v) in [("l1", l[0]), ("l2", l[1])] {
            check(field, v, "a finite length > 0 (m)", |v| {
                v.is_finite() && v > 0.0
            })?;
        }
        for (field, v) in [("lc1", lc[0]), ("lc2", lc[1])] {
            check(field, v, "a finite distance ≥ 0 (m)", nonneg)?;
        }
        for (field, v) in [("I1", inertia[0]), ("I2", inertia[1])] {
            check(field, v, "a finite inertia ≥ 0 (kg·m²)", nonneg)?;
        }
        check("g", g, "a finite acceleration (m/s²)", f64::is_finite)?;
        let arm = Self::unchecked(m, l, lc, inertia, g);
        arm.check_positive_definite()?;
        Ok(arm)
    }

    fn unchecked(m: [f64; 2], l: [f64; 2], lc: [f64; 2], inertia: [f64; 2], g: f64) -> Self {
        let joint = |name: &str| Joint {
            name: name.to_string(),
            kind: JointKind::Continuous,
            position: None,
            velocity: None,
            effort: None,
        };
        let mut arm = Self {
            m,
            l,
            lc,
            inertia,
            g,
            joints: [joint("joint1"), joint("joint2")],
            k: Coefficients::default(),
        };
        arm.k = arm.coefficients();
        arm
    }

    /// Link masses `m1, m2` (kg).
    pub fn masses(&self) -> [f64; 2] {
        self.m
    }

    /// Link lengths `l1, l2` (m).
    pub fn lengths(&self) -> [f64; 2] {
        self.l
    }

    /// Distances `lc1, lc2` from each joint to its link's centre of mass (m).
    pub fn com(&self) -> [f64; 2] {
        self.lc
    }

    /// Inertias `I1, I2` about the centres of mass (kg·m²).
    pub fn inertias(&self) -> [f64; 2] {
        self.inertia
    }

    /// Gravitational acceleration `g` along −y (m/s²).
    pub fn gravity(&self) -> f64 {
        self.g
    }

    /// The points of a stick figure at `q` (m), as [`SerialChain::skeleton`]'s: the root, each
    /// joint (the shoulder is at the root), the tip; in the arm's vertical plane as `[x, 0, z]`
    /// with z up (q1 from the horizontal, as the potential energy has it).
    ///
    /// [`SerialChain::skeleton`]: crate::dynamics::SerialChain::skeleton
    pub fn skeleton(&self, q: &[f64]) -> Vec<[f64; 3]> {
        let [l1, l2] = self.l;
        let elbow = [l1 * math::cos(q[0]), 0.0, l1 * math::sin(q[0])];
        let tip = [
            elbow[0] + l2 * math::cos(q[0] + q[1]),
            0.0,
            elbow[2] + l2 * math::sin(q[0] + q[1]),
        ];
        vec![[0.0; 3], [0.0; 3], elbow, tip]
    }

    /// The paper's case study (**Decision** D2, docs/model.md): `l = (1.0, 0.8)` m as the paper
    /// states, one 1 kg point mass at the distal end of each massless link, `g = 9.81`.
    pub fn cdc2024() -> Self {
        Self::unchecked([1.0, 1.0], [1.0, 0.8], [1.0, 0.8], [0.0, 0.0], 9.81)
    }

    /// The arm of Humaloja et al. (2021): as [`TwoLink::cdc2024`] with `l = (1.0, 1.0)` m.
    pub fn humaloja2021() -> Self {
        Self::unchecked([1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [0.0, 0.0], 9.81)
    }

    /// A built-in preset by name: `cdc2024` or `humaloja2021`.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "cdc2024" => Some(Self::cdc2024()),
            "humaloja2021" => Some(Self::humaloja2021()),
            _ => None,
        }
    }

    /// Names of the built-in presets.
    pub const PRESETS: [&'static str; 2] = ["cdc2024", "humaloja2021"];

    /// `M(q)` as `[M11, M12, M22]` from `cos q2`.
    #[inline]
    pub fn mass_entries(&self, c2: f64) -> [f64; 3] {
        self.k.mass_entries(c2)
    }

    /// `C(q, q̇) q̇ + G(q)` from `sin q2`, `cos q1`, `cos(q1 + q2)` and `q̇`.
    #[inline]
    pub fn bias(&self, s2: f64, c1: f64, c12: f64, qd: [f64; 2]) -> [f64; 2] {
        self.k.bias(s2, c1, c12, qd)
    }

    /// The products of constants in `M`, `C` and `G` (kept in `k`).
    fn coefficients(&self) -> Coefficients {
        let [m1, m2] = self.m;
        let [l1, _] = self.l;
        let [lc1, lc2] = self.lc;
        let [i1, i2] = self.inertia;
        Coefficients {
            m1_lc1_sq: m1 * lc1 * lc1,
            m2,
            l1_sq_lc2_sq: l1 * l1 + lc2 * lc2,
            two_l1_lc2: 2.0 * l1 * lc2,
            i1,
            i2,
            m22: m2 * lc2 * lc2 + i2,
            m2_l1_lc2: m2 * l1 * lc2,
            neg_m2_l1_lc2: -m2 * l1 * lc2,
            g1: (m1 * lc1 + m2 * l1) * self.g,
            g2: m2 * lc2 * self.g,
        }
    }

    /// `Ok` if `M(q)` is positive definite for every `q`. `det M` is a concave quadratic in
    /// `cos q2` and `M22` is constant, so `M22 > 0` and `det M > 0` at `cos q2 = ±1` suffice.
    fn check_positive_definite(&self) -> Result<(), Error> {
        let all_finite = self
            .m
            .iter()
            .chain(&self.l)
            .chain(&self.lc)
            .chain(&self.inertia)
            .chain([&self.g])
            .all(|v| v.is_finite());
        if !all_finite {
            return Err(Error::Model("every parameter must be finite".into()));
        }
        for c2 in [-1.0, 1.0] {
            let [m11, m12, m22] = self.mass_entries(c2);
            if !(m22 > 0.0 && m11 * m22 - m12 * m12 > 0.0) {
                return Err(Error::Model(format!(
                    "the mass matrix is singular at cos q2 = {c2} (with point masses, every mass, \
                     length and centre-of-mass distance must be > 0)"
                )));
            }
        }
        Ok(())
    }

    /// Largest eigenvalue of `M` at `cos q2 = c2` (closed form for a symmetric 2 × 2).
    pub fn max_mass_eigenvalue(&self, c2: f64) -> f64 {
        let [a, b, d] = self.mass_entries(c2);
        0.5 * (a + d) + (0.25 * (a - d) * (a - d) + b * b).sqrt()
    }
}

/// `sin q1, cos q1, sin q2, cos q2, cos(q1 + q2)`: two fast `sin_cos` calls and the angle-sum
/// formula for `q1 + q2`.
#[inline(always)]
fn trig(q: &[f64]) -> (f64, f64, f64, f64, f64) {
    let (s1, c1) = math::sin_cos(q[0]);
    let (s2, c2) = math::sin_cos(q[1]);
    (s1, c1, s2, c2, c1 * c2 - s1 * s2)
}

/// The products of constants in the formulas of the module docs, each rounded as there, so
/// that `M`, `C q̇ + G` come out with the same bits as the written formulas. `T` is `f64`, or
/// [`Lanes<L>`] (each constant in every lane) for the lane workspace: the arithmetic below is
/// one source for both, so lane `j` has the scalar bits by construction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Coefficients<T = f64> {
    /// `m1 lc1²`
    m1_lc1_sq: T,
    m2: T,
    /// `l1² + lc2²`
    l1_sq_lc2_sq: T,
    /// `2 l1 lc2`
    two_l1_lc2: T,
    i1: T,
    i2: T,
    /// `M22 = m2 lc2² + I2`
    m22: T,
    /// `m2 l1 lc2` and its negation
    m2_l1_lc2: T,
    neg_m2_l1_lc2: T,
    /// `(m1 lc1 + m2 l1) g` and `m2 lc2 g`
    g1: T,
    g2: T,
}

impl Coefficients {
    /// Every constant in every lane.
    #[inline(always)]
    fn splat<T: Real>(&self) -> Coefficients<T> {
        Coefficients {
            m1_lc1_sq: T::splat(self.m1_lc1_sq),
            m2: T::splat(self.m2),
            l1_sq_lc2_sq: T::splat(self.l1_sq_lc2_sq),
            two_l1_lc2: T::splat(self.two_l1_lc2),
            i1: T::splat(self.i1),
            i2: T::splat(self.i2),
            m22: T::splat(self.m22),
            m2_l1_lc2: T::splat(self.m2_l1_lc2),
            neg_m2_l1_lc2: T::splat(self.neg_m2_l1_lc2),
            g1: T::splat(self.g1),
            g2: T::splat(self.g2),
        }
    }
}

impl<T: Real> Coefficients<T> {
    /// `[M11, M12, M22]` from `cos q2`.
    #[inline(always)]
    fn mass_entries(&self, c2: T) -> [T; 3] {
        let m12 = self.m22 + self.m2_l1_lc2 * c2;
        let m11 = self.m1_lc1_sq
            + self.m2 * (self.l1_sq_lc2_sq + self.two_l1_lc2 * c2)
            + self.i1
            + self.i2;
        [m11, m12, self.m22]
    }

    /// `C(q, q̇) q̇ + G(q)` from `sin q2`, `cos q1`, `cos(q1 + q2)` and `q̇`.
    #[inline(always)]
    fn bias(&self, s2: T, c1: T, c12: T, qd: [T; 2]) -> [T; 2] {
        let h = self.neg_m2_l1_lc2 * s2;
        let g2 = self.g2 * c12;
        let g1 = self.g1 * c1 + g2;
        [
            h * qd[1] * (T::splat(2.0) * qd[0] + qd[1]) + g1,
            -h * qd[0] * qd[0] + g2,
        ]
    }

    /// `q̈` from `sin q1, cos q1, sin q2, cos q2`, `q̇` and `τ` (the body of both forward
    /// dynamics, scalar and on lanes).
    #[inline(always)]
    fn forward_dynamics(
        &self,
        (s1, c1): (T, T),
        (s2, c2): (T, T),
        qd: [T; 2],
        tau: [T; 2],
    ) -> [T; 2] {
        let c12 = c1 * c2 - s1 * s2;
        let [m11, m12, m22] = self.mass_entries(c2);
        let [b1, b2] = self.bias(s2, c1, c12, qd);
        let (r1, r2) = (tau[0] - b1, tau[1] - b2);
        let inv_det = T::splat(1.0) / (m11 * m22 - m12 * m12);
        [
            (m22 * r1 - m12 * r2) * inv_det,
            (m11 * r2 - m12 * r1) * inv_det,
        ]
    }
}

/// The two-link arm's workspace: a trigonometric cache per joint angle. (The products of
/// constants live in the model, computed once: [`Manipulator::forward_dynamics`] and
/// [`Manipulator::forward_dynamics_near`] are the same call.)
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TwoLinkWorkspace {
    q: TrigCache2,
}

impl Manipulator for TwoLink {
    /// Masses `m` and inertias `I` times `factor`.
    fn with_mass_scale(&self, factor: f64) -> Self {
        let mut arm = self.clone();
        arm.m = self.m.map(|m| m * factor);
        arm.inertia = self.inertia.map(|i| i * factor);
        arm.k = arm.coefficients();
        arm
    }

    /// A point mass `mass` at `com = [x, y, z]` in link 2's frame (origin at the elbow, x along
    /// the link towards the tip, y in the plane of motion, z along the joint axes): link 2
    /// becomes `m2' = m2 + mass`, `lc2' = (m2 lc2 + mass x) / m2'` and, by the parallel-axis
    /// theorem, `I2' = I2 + m2 (lc2 − lc2')² + mass (x − lc2')²` about the new centre of mass.
    /// `z` does not change planar dynamics; `y ≠ 0` (a centre of mass off the link axis, which
    /// the model's formulas do not have) and `lc2' < 0` are refused.
    fn with_payload(&self, mass: f64, com: [f64; 3]) -> Result<Self, Error> {
        check("payload.mass", mass, "a finite mass ≥ 0 (kg)", |v| {
            v.is_finite() && v >= 0.0
        })?;
        for c in com {
            check("payload.com", c, "finite coordinates (m)", f64::is_finite)?;
        }
        check(
            "payload.com",
            com[1],
            "y = 0 for the two-link arm: its link 2's centre of mass is on the link axis (x)",
            |v| v == 0.0,
        )?;
        if mass == 0.0 {
            return Ok(self.clone());
        }
        let [m1, m2] = self.m;
        let [lc1, lc2] = self.lc;
        let [i1, i2] = self.inertia;
        let x = com[0];
        let m2p = m2 + mass;
        let lc2p = (m2 * lc2 + mass * x) / m2p;
        let i2p = i2 + m2 * (lc2 - lc2p) * (lc2 - lc2p) + mass * (x - lc2p) * (x - lc2p);
        check(
            "payload.com",
            lc2p,
            "a payload that leaves link 2's centre of mass at x ≥ 0 (m)",
            |v| v >= 0.0,
        )?;
        Self::new([m1, m2p], self.l, [lc1, lc2p], [i1, i2p], self.g).map(|mut arm| {
            arm.joints = self.joints.clone();
            arm
        })
    }

    type Workspace = TwoLinkWorkspace;

    fn dof(&self) -> usize {
        2
    }

    fn workspace(&self) -> TwoLinkWorkspace {
        TwoLinkWorkspace::default()
    }

    fn joints(&self) -> &[Joint] {
        &self.joints
    }

    fn mass_matrix(&self, _: &mut TwoLinkWorkspace, q: &[f64], m: &mut [f64]) {
        debug_assert!(q.len() == 2 && m.len() == 4);
        let [m11, m12, m22] = self.mass_entries(math::cos(q[1]));
        m.copy_from_slice(&[m11, m12, m12, m22]);
    }

    fn nonlinear_effects(&self, _: &mut TwoLinkWorkspace, q: &[f64], qd: &[f64], h: &mut [f64]) {
        debug_assert!(q.len() == 2 && qd.len() == 2 && h.len() == 2);
        let (_, c1, s2, _, c12) = trig(q);
        h.copy_from_slice(&self.bias(s2, c1, c12, [qd[0], qd[1]]));
    }

    fn gravity_torque(&self, ws: &mut TwoLinkWorkspace, q: &[f64], g: &mut [f64]) {
        self.nonlinear_effects(ws, q, &[0.0, 0.0], g);
    }

    fn inverse_dynamics(
        &self,
        _: &mut TwoLinkWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) {
        debug_assert!(qdd.len() == 2 && tau.len() == 2);
        let (_, c1, s2, c2, c12) = trig(q);
        let [m11, m12, m22] = self.mass_entries(c2);
        let [b1, b2] = self.bias(s2, c1, c12, [qd[0], qd[1]]);
        tau[0] = m11 * qdd[0] + m12 * qdd[1] + b1;
        tau[1] = m12 * qdd[0] + m22 * qdd[1] + b2;
    }

    /// `sin q_i`, `cos q_i` from the workspace's trigonometric caches (within ≈ 1.7e-16 of exact);
    /// keeps the products of the model's constants for [`Self::forward_dynamics_near`].
    #[inline(always)]
    fn forward_dynamics(
        &self,
        ws: &mut TwoLinkWorkspace,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) {
        self.forward_dynamics_near(ws, q, qd, tau, qdd);
    }

    /// As [`Self::forward_dynamics`] (the same call).
    #[inline(always)]
    fn forward_dynamics_near(
        &self,
        ws: &mut TwoLinkWorkspace,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) {
        debug_assert!(q.len() == 2 && tau.len() == 2 && qdd.len() == 2);
        let [t1, t2] = ws.q.sin_cos([q[0], q[1]]);
        let [a1, a2] = self
            .k
            .forward_dynamics(t1, t2, [qd[0], qd[1]], [tau[0], tau[1]]);
        (qdd[0], qdd[1]) = (a1, a2);
    }

    fn kinetic_energy(&self, _: &mut TwoLinkWorkspace, q: &[f64], qd: &[f64]) -> f64 {
        let [m11, m12, m22] = self.mass_entries(math::cos(q[1]));
        0.5 * (m11 * qd[0] * qd[0] + 2.0 * m12 * qd[0] * qd[1] + m22 * qd[1] * qd[1])
    }

    fn potential_energy(&self, _: &mut TwoLinkWorkspace, q: &[f64]) -> f64 {
        let [m1, m2] = self.m;
        let [l1, _] = self.l;
        let [lc1, lc2] = self.lc;
        let (s1, s12) = (math::sin(q[0]), math::sin(q[0] + q[1]));
        self.g * (m1 * lc1 * s1 + m2 * (l1 * s1 + lc2 * s12))
    }

    /// Exact: `M` is affine in `cos q2` and `λmax` is convex, so the maximum over all `q` is
    /// at `cos q2 = ±1` (docs/controller.md, D8).
    fn inverse_inertia_bound(&self) -> f64 {
        self.max_mass_eigenvalue(1.0)
            .max(self.max_mass_eigenvalue(-1.0))
    }
}

/// The lane workspace of [`TwoLink`]: a `TrigCacheLanes` per joint angle (lane `j` of each
/// has the bits of the scalar workspace's `TrigCache2` lane) and the products of constants
/// in every lane (broadcast by the `FIRST` call).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TwoLinkLanes<const L: usize> {
    q1: TrigCacheLanes<L>,
    q2: TrigCacheLanes<L>,
    k: Coefficients<Lanes<L>>,
}

/// The scalar forward dynamics on whole lanes: the same trigonometric caches and the same
/// `Coefficients` arithmetic, so lane `j` has the bits of [`Manipulator::forward_dynamics`]
/// (`FIRST`) or [`Manipulator::forward_dynamics_near`] for lane `j`'s `(q, q̇, τ)`.
impl LaneDynamics for TwoLink {
    const FIXED_DOF: Option<usize> = Some(2);

    type LaneWorkspace<const L: usize> = TwoLinkLanes<L>;

    fn lane_workspace<const L: usize>(&self) -> TwoLinkLanes<L> {
        TwoLinkLanes::default()
    }

    #[inline(always)]
    fn forward_dynamics_lanes<const L: usize, const FIRST: bool>(
        &self,
        ws: &mut TwoLinkLanes<L>,
        q: &[Lanes<L>],
        qd: &[Lanes<L>],
        tau: &[Lanes<L>],
        qdd: &mut [Lanes<L>],
    ) {
        debug_assert!(q.len() == 2 && qd.len() == 2 && tau.len() == 2 && qdd.len() == 2);
        if FIRST {
            ws.k = self.k.splat();
        }
        let t1 = ws.q1.sin_cos(q[0]);
        let t2 = ws.q2.sin_cos(q[1]);
        let [a1, a2] =
            ws.k.forward_dynamics(t1, t2, [qd[0], qd[1]], [tau[0], tau[1]]);
        (qdd[0], qdd[1]) = (a1, a2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded xorshift stream in `[0, 1)`.
    fn uniform(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Lane `j` against a scalar workspace per lane fed the same sequence: RK4-like groups of
    /// one `forward_dynamics` and three `forward_dynamics_near`, on slowly moving states with
    /// jumps (cache refills), on both arms, the mass-scaled one among them. `inline(always)`:
    /// inside a `#[target_feature]` function it is compiled with that function's features.
    #[inline(always)]
    fn lanes_are_scalar<const L: usize>(arm: &TwoLink, seed: u64) {
        let mut rng = seed;
        let mut r = |scale: f64| scale * (2.0 * uniform(&mut rng) - 1.0);
        let mut lanes = arm.lane_workspace::<L>();
        let mut scalar = [arm.workspace(); L];
        let mut q = [Lanes::<L>::from_fn(|j| 0.1 * j as f64), Lanes::splat(-1.0)];
        for i in 0..20_000 {
            for qi in &mut q {
                *qi = Lanes::from_fn(|j| qi.0[j] + r(3e-4));
            }
            if i % 37 == 0 {
                q[i % 2].0[i % L] = r(50.0);
            }
            let qd = [Lanes::from_fn(|_| r(5.0)), Lanes::from_fn(|_| r(5.0))];
            let tau = [Lanes::from_fn(|_| r(100.0)), Lanes::from_fn(|_| r(100.0))];
            let mut qdd = [Lanes::splat(0.0); 2];
            if i % 4 == 0 {
                arm.forward_dynamics_lanes::<L, true>(&mut lanes, &q, &qd, &tau, &mut qdd);
            } else {
                arm.forward_dynamics_lanes::<L, false>(&mut lanes, &q, &qd, &tau, &mut qdd);
            }
            for (j, ws) in scalar.iter_mut().enumerate() {
                let at = |v: &[Lanes<L>; 2]| [v[0].0[j], v[1].0[j]];
                let mut want = [0.0; 2];
                if i % 4 == 0 {
                    arm.forward_dynamics(ws, &at(&q), &at(&qd), &at(&tau), &mut want);
                } else {
                    arm.forward_dynamics_near(ws, &at(&q), &at(&qd), &at(&tau), &mut want);
                }
                let got = at(&qdd);
                assert_eq!(
                    got.map(f64::to_bits),
                    want.map(f64::to_bits),
                    "lane {j}, i = {i}"
                );
            }
        }
    }

    #[test]
    fn forward_dynamics_lanes_has_the_scalar_bits() {
        let arms = [
            TwoLink::cdc2024(),
            TwoLink::humaloja2021().with_mass_scale(1.3),
            TwoLink::new([2.0, 0.7], [0.9, 0.6], [0.4, 0.3], [0.05, 0.02], 9.81).unwrap(),
        ];
        for (k, arm) in arms.iter().enumerate() {
            let seed = 0x9E37_79B9_7F4A_7C15 ^ k as u64;
            lanes_are_scalar::<1>(arm, seed);
            lanes_are_scalar::<2>(arm, seed);
            lanes_are_scalar::<4>(arm, seed);
            lanes_are_scalar::<8>(arm, seed);
        }
    }

    /// The same with the lanes compiled for AVX2 and AVX-512, as the batched simulator
    /// compiles them (where the CPU has them).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn forward_dynamics_lanes_has_the_scalar_bits_with_avx() {
        #[target_feature(enable = "avx2")]
        fn avx2(arm: &TwoLink) {
            lanes_are_scalar::<4>(arm, 0x5151_7777_2222_9999);
        }
        #[target_feature(enable = "avx512f")]
        fn avx512(arm: &TwoLink) {
            lanes_are_scalar::<8>(arm, 0x1212_3434_5656_7878);
        }
        let arm = TwoLink::new([2.0, 0.7], [0.9, 0.6], [0.4, 0.3], [0.05, 0.02], 9.81).unwrap();
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            unsafe { avx2(&arm) };
        }
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F.
            unsafe { avx512(&arm) };
        }
    }
}
