//! Articulated-body algorithm (Featherstone 2008, §7.3, Table 7.1) for forward dynamics
//! `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))` in `O(n)`, in body coordinates:
//!
//! ```text
//! pass 1 (i = 1 … n):  v_i = X_i v_{i−1} + S_i q̇_i,   c_i = v_i × S_i q̇_i,
//!                      I^A_i = I_i,   p^A_i = v_i ×* I_i v_i
//! pass 2 (i = n … 1):  U_i = I^A_i S_i,   D_i = S_iᵀ U_i,   u_i = τ_i − S_iᵀ p^A_i
//!                      I^a = I^A_i − U_i U_iᵀ / D_i,   p^a = p^A_i + I^a c_i + U_i u_i / D_i
//!                      I^A_{i−1} += X_iᵀ I^a X_i,      p^A_{i−1} += X_iᵀ p^a
//! pass 3 (i = 1 … n):  a' = X_i a_{i−1} + c_i,   q̈_i = (u_i − U_iᵀ a') / D_i,   a_i = a' + S_i q̈_i
//! ```
//!
//! with `a_0 = −a_g` (gravity as a fictitious base acceleration).

use super::rnea::{add_s, project};
use super::spatial::{ArticulatedInertia, Motion, cross_z};
use super::{ChainWorkspace, JointAxis, SerialChain};

/// `q̈` into `qdd`.
pub(crate) fn aba(
    chain: &SerialChain,
    ws: &mut ChainWorkspace,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) {
    let n = chain.bodies.len();
    debug_assert!(q.len() == n && qd.len() == n && tau.len() == n && qdd.len() == n);
    chain.joint_placements(q, &mut ws.x);
    for (i, body) in chain.bodies.iter().enumerate() {
        let x = ws.x[i];
        let mut v = if i == 0 {
            Motion::ZERO
        } else {
            x.motion_to_child(&ws.v[i - 1])
        };
        let s = qd[i];
        let c = match body.axis {
            JointAxis::Revolute => {
                v.w.z += s;
                Motion {
                    w: cross_z(&v.w, s),
                    v: cross_z(&v.v, s),
                }
            }
            JointAxis::Prismatic => {
                v.v.z += s;
                Motion {
                    w: Default::default(),
                    v: cross_z(&v.w, s),
                }
            }
        };
        ws.pa[i] = v.cross_force(&body.inertia.apply(&v));
        ws.ia[i] = ArticulatedInertia::from_rigid(&body.inertia);
        ws.v[i] = v;
        ws.c[i] = c;
    }
    for i in (0..n).rev() {
        let axis = chain.bodies[i].axis;
        let ia = &ws.ia[i];
        let u_vec = match axis {
            JointAxis::Revolute => ia.apply_rz(),
            JointAxis::Prismatic => ia.apply_pz(),
        };
        let d = project(axis, &u_vec);
        let u = tau[i] - project(axis, &ws.pa[i]);
        ws.u[i] = u_vec;
        ws.d[i] = d;
        ws.uu[i] = u;
        if i > 0 {
            let ia_a = ia.project(&u_vec, d);
            let k = u / d;
            let mut pa = ws.pa[i];
            pa += ia_a.apply(&ws.c[i]);
            pa.n += u_vec.n * k;
            pa.f += u_vec.f * k;
            let x = ws.x[i];
            let ia_parent = x.articulated_to_parent(&ia_a);
            ws.ia[i - 1].add_assign(&ia_parent);
            ws.pa[i - 1] += x.force_to_parent(&pa);
        }
    }
    let mut ap = Motion {
        w: Default::default(),
        v: -chain.gravity,
    };
    for (i, qdd_i) in qdd.iter_mut().enumerate() {
        let mut a = ws.x[i].motion_to_child(&ap) + ws.c[i];
        *qdd_i = (ws.uu[i] - a.dot(&ws.u[i])) / ws.d[i];
        add_s(chain.bodies[i].axis, &mut a, *qdd_i);
        ap = a;
    }
}
