//! Composite-rigid-body algorithm (Featherstone 2008, §6.2, Table 6.2) for `M(q)`, twice.
//!
//! [`crba`] (what [`mass_matrix`](crate::dynamics::Manipulator::mass_matrix) runs) works in
//! body coordinates, in one backward pass, and forms no world placement; see its docs.
//!
//! [`crba_world`] evaluates it in the root (world) frame as Pinocchio does:
//!
//! ```text
//! ⁰X_i = ⁰X_{i−1} X_i,   I⁰_i = ⁰X_i⁻ᵀ I_i ⁰X_i⁻¹,   S⁰_i = ⁰X_i⁻¹ S_i
//! I^c_i = Σ_{k ≥ i} I⁰_k                     (composite inertia of the subchain from i)
//! M_ji = M_ij = S⁰_jᵀ I^c_i S⁰_i   for j ≤ i
//! ```
//!
//! For a revolute joint `S⁰_i = [z_i; p_i × z_i]` with `z_i` the world axis and `p_i` the world
//! position of the joint; for a prismatic joint `S⁰_i = [0; z_i]`. It is the slower of the two
//! (docs/performance.md, "URDF chains") and stays as the reference of `I_min = auto`: the two agree to
//! rounding, not bit for bit, and the bound's bits feed every simulation that uses it.

use super::spatial::{Motion, Pose, RigidInertia};
use super::{ChainWorkspace, JointAxis, SerialChain};

/// World placements `⁰X_i` of every body into `ws.world` (for the potential energy).
pub(crate) fn world_placements(chain: &SerialChain, ws: &mut ChainWorkspace, q: &[f64]) {
    chain.joint_placements(q, &mut ws.x);
    let mut parent = ws.x[0];
    ws.world[0] = parent;
    for i in 1..chain.bodies.len() {
        parent = parent.compose(&ws.x[i]);
        ws.world[i] = parent;
    }
}

/// The forward pass: every body's world inertia `I⁰_i` into `ws.ic` and world motion subspace
/// `S⁰_i` into `ws.s`.
#[inline(always)]
fn world_inertias_and_subspaces(chain: &SerialChain, ws: &mut ChainWorkspace, q: &[f64]) {
    chain.joint_placements(q, &mut ws.x);
    let mut w = Pose::IDENTITY;
    for (i, body) in chain.bodies.iter().enumerate() {
        w = if i == 0 { ws.x[0] } else { w.compose(&ws.x[i]) };
        ws.ic[i] = w.inertia_to_parent(&body.inertia);
        let z = w.rot.column(2).into_owned();
        ws.s[i] = match body.axis {
            JointAxis::Revolute => Motion {
                w: z,
                v: w.pos.cross(&z),
            },
            JointAxis::Prismatic => Motion {
                w: Default::default(),
                v: z,
            },
        };
    }
}

/// A composite rigid-body inertia `(m, h, i)` as in [`RigidInertia`], with the symmetric `i`
/// kept as its six distinct entries `[xx, yy, zz, xy, xz, yz]`.
#[derive(Clone, Copy)]
struct Composite {
    m: f64,
    h: [f64; 3],
    i: [f64; 6],
}

impl Composite {
    #[inline(always)]
    fn of(y: &RigidInertia) -> Self {
        let i = &y.i;
        Composite {
            m: y.m,
            h: [y.h.x, y.h.y, y.h.z],
            i: [
                i[(0, 0)],
                i[(1, 1)],
                i[(2, 2)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 2)],
            ],
        }
    }

    /// `self + Xᵀ c X` for the placement `x` of `c`'s frame in `self`'s (eq. 2.66, as
    /// [`Pose::inertia_to_parent`]): with `h_r = R h`, `g = h_r + m p / 2`,
    /// `h' = h_r + m p` and `I' = R I Rᵀ − (g pᵀ + p gᵀ) + 2 (p·g) 1`.
    #[inline(always)]
    fn add_from_child(&mut self, x: &Pose, c: &Composite) {
        let r = |a: usize, b: usize| x.rot[(a, b)];
        let p = [x.pos.x, x.pos.y, x.pos.z];
        let [xx, yy, zz, xy, xz, yz] = c.i;
        // t = R I (I symmetric), then the six entries of t Rᵀ.
        let t: [[f64; 3]; 3] = std::array::from_fn(|a| {
            [
                r(a, 0) * xx + r(a, 1) * xy + r(a, 2) * xz,
                r(a, 0) * xy + r(a, 1) * yy + r(a, 2) * yz,
                r(a, 0) * xz + r(a, 1) * yz + r(a, 2) * zz,
            ]
        });
        let e = |a: usize, b: usize| t[a][0] * r(b, 0) + t[a][1] * r(b, 1) + t[a][2] * r(b, 2);
        let hr: [f64; 3] =
            std::array::from_fn(|a| r(a, 0) * c.h[0] + r(a, 1) * c.h[1] + r(a, 2) * c.h[2]);
        let mp = [c.m * p[0], c.m * p[1], c.m * p[2]];
        let g = [
            hr[0] + 0.5 * mp[0],
            hr[1] + 0.5 * mp[1],
            hr[2] + 0.5 * mp[2],
        ];
        let d = 2.0 * (p[0] * g[0] + p[1] * g[1] + p[2] * g[2]);
        let s = |a: usize, b: usize| g[a] * p[b] + p[a] * g[b];
        self.m += c.m;
        for k in 0..3 {
            self.h[k] += hr[k] + mp[k];
        }
        self.i[0] += e(0, 0) - s(0, 0) + d;
        self.i[1] += e(1, 1) - s(1, 1) + d;
        self.i[2] += e(2, 2) - s(2, 2) + d;
        self.i[3] += e(0, 1) - s(0, 1);
        self.i[4] += e(0, 2) - s(0, 2);
        self.i[5] += e(1, 2) - s(1, 2);
    }

    /// `I S` for the joint's `S` (eq. 2.63): a column of `[i [h]×; [h]×ᵀ m1]`.
    #[inline(always)]
    fn column(&self, axis: JointAxis) -> [f64; 6] {
        let h = &self.h;
        match axis {
            JointAxis::Revolute => [self.i[4], self.i[5], self.i[2], -h[1], h[0], 0.0],
            JointAxis::Prismatic => [h[1], -h[0], 0.0, 0.0, 0.0, self.m],
        }
    }
}

/// `M(q)`, column-major `n × n`, into `m`: the composite-rigid-body algorithm in body
/// coordinates (Featherstone 2008, §6.2, Table 6.2), one backward pass:
///
/// ```text
/// I^c_i = I_i + X_{i+1}ᵀ I^c_{i+1} X_{i+1}        (the subchain from i, in frame i)
/// F_i = I^c_i S_i,   M_ij = M_ji = S_jᵀ (X_{j+1}ᵀ ⋯ X_iᵀ F_i)   for j ≤ i
/// ```
///
/// Every `S_i` is `[ẑ; 0]` or `[0; ẑ]`, so `F_i` is a column of `I^c_i` and `S_jᵀ F` one
/// component of `F`. At joint `j` the columns `F_i`, `i ≥ j`, are all in frame `j` and go to
/// frame `j − 1` together; no world placement is formed.
pub(crate) fn crba(chain: &SerialChain, ws: &mut ChainWorkspace, q: &[f64], m: &mut [f64]) {
    let n = chain.bodies.len();
    assert!(q.len() == n && m.len() == n * n);
    if n == 0 {
        return;
    }
    chain.joint_placements(q, &mut ws.x);
    let cols = &mut ws.columns[..n];
    let mut composite = Composite::of(&chain.bodies[n - 1].inertia);
    for j in (0..n).rev() {
        let axis = chain.bodies[j].axis;
        cols[j] = composite.column(axis);
        // Row and column j: S_jᵀ F_i for i ≥ j.
        let pick = match axis {
            JointAxis::Revolute => 2,
            JointAxis::Prismatic => 5,
        };
        for (i, f) in cols.iter().enumerate().skip(j) {
            m[i + n * j] = f[pick];
            m[j + n * i] = f[pick];
        }
        if j == 0 {
            break;
        }
        // Every F_i, i ≥ j, to frame j − 1: f' = R f, n' = R n + p × f'; into frame 0 only
        // the component row 0 of M needs.
        let x = &ws.x[j];
        let r = |a: usize, b: usize| x.rot[(a, b)];
        let p = &x.pos;
        let rv = |a: usize, v: [f64; 3]| r(a, 0) * v[0] + r(a, 1) * v[1] + r(a, 2) * v[2];
        if j > 1 {
            for f in &mut cols[j..] {
                let (vn, vf) = ([f[0], f[1], f[2]], [f[3], f[4], f[5]]);
                let g = [rv(0, vf), rv(1, vf), rv(2, vf)];
                *f = [
                    rv(0, vn) + (p.y * g[2] - p.z * g[1]),
                    rv(1, vn) + (p.z * g[0] - p.x * g[2]),
                    rv(2, vn) + (p.x * g[1] - p.y * g[0]),
                    g[0],
                    g[1],
                    g[2],
                ];
            }
        } else {
            for f in &mut cols[1..] {
                let (vn, vf) = ([f[0], f[1], f[2]], [f[3], f[4], f[5]]);
                match chain.bodies[0].axis {
                    JointAxis::Revolute => f[2] = rv(2, vn) + (p.x * rv(1, vf) - p.y * rv(0, vf)),
                    JointAxis::Prismatic => f[5] = rv(2, vf),
                }
            }
        }
        let child = composite;
        composite = Composite::of(&chain.bodies[j - 1].inertia);
        composite.add_from_child(x, &child);
    }
}

/// `M(q)` as [`crba`] gives it up to rounding, in the root frame (the module docs): the
/// reference for `I_min = auto` ([`super::inertia_bound`]), whose bits — and so every
/// simulation with `i_min = "auto"` — were fixed with it. Column-major `n × n`, into `m`.
pub(crate) fn crba_world(chain: &SerialChain, ws: &mut ChainWorkspace, q: &[f64], m: &mut [f64]) {
    let n = chain.bodies.len();
    debug_assert!(q.len() == n && m.len() == n * n);
    world_inertias_and_subspaces(chain, ws, q);
    // Backward: I^c_i = I⁰_i + I^c_{i+1}, then row/column i of M.
    let mut composite = RigidInertia::ZERO;
    for i in (0..n).rev() {
        composite = composite.add(&ws.ic[i]);
        let f = composite.apply(&ws.s[i]);
        for (j, sj) in ws.s[..=i].iter().enumerate() {
            let mji = sj.dot(&f);
            m[j + n * i] = mji;
            m[i + n * j] = mji;
        }
    }
}

/// The diagonal of `M(q)` into `diag`, in `O(n)`: `M_ii = S⁰_iᵀ I^c_i S⁰_i`, as [`crba_world`]
/// computes it.
pub(crate) fn crba_diagonal(
    chain: &SerialChain,
    ws: &mut ChainWorkspace,
    q: &[f64],
    diag: &mut [f64],
) {
    let n = chain.bodies.len();
    debug_assert!(q.len() == n && diag.len() == n);
    world_inertias_and_subspaces(chain, ws, q);
    let mut composite = RigidInertia::ZERO;
    for i in (0..n).rev() {
        composite = composite.add(&ws.ic[i]);
        diag[i] = ws.s[i].dot(&composite.apply(&ws.s[i]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Manipulator;
    use crate::dynamics::urdf::ChainOptions;

    /// The body-frame and root-frame algorithms agree to rounding (UR5; the mixed chain has
    /// prismatic joints, a prismatic first joint among them).
    #[test]
    fn body_frame_equals_root_frame() {
        for urdf in [
            include_str!("../../../../../fixtures/urdf/ur5_robot.urdf"),
            include_str!("../../../../../fixtures/urdf/mixed.urdf"),
        ] {
            let chain = SerialChain::from_urdf_str(urdf, &ChainOptions::default()).unwrap();
            let n = chain.dof();
            let mut ws = chain.workspace();
            let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
            for k in 0..50 {
                let q: Vec<f64> = (0..n)
                    .map(|i| (0.37 * (k * n + i) as f64).sin() * 2.5)
                    .collect();
                crba(&chain, &mut ws, &q, &mut a);
                crba_world(&chain, &mut ws, &q, &mut b);
                let scale = b.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).abs() <= 1e-14 * scale, "{x} vs {y}");
                }
            }
        }
    }
}
