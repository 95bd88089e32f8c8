//! Recursive Newton–Euler algorithm (Featherstone 2008, §5.3, Table 5.1), in body coordinates.
//!
//! Forward pass, for bodies `i = 1 … n` with parent `λ(i) = i − 1`:
//!
//! ```text
//! v_i = X_i v_{i−1} + S_i q̇_i
//! a_i = X_i a_{i−1} + S_i q̈_i + v_i × S_i q̇_i          (a_0 = −a_g: gravity as base acceleration)
//! f_i = I_i a_i + v_i ×* I_i v_i
//! ```
//!
//! backward pass `τ_i = S_iᵀ f_i`, `f_{i−1} += X_iᵀ f_i`. Every `S_i` is `[ẑ; 0]` (revolute) or
//! `[0; ẑ]` (prismatic) because the joint axis is folded into the body frame, so `S_i q̇_i` and
//! `S_iᵀ f_i` pick single components.

use super::spatial::{Force, Motion, cross_z};
use super::{ChainWorkspace, JointAxis, SerialChain};

/// `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` into `tau`. `qd = None` means `q̇ = 0` and `qdd = None`
/// means `q̈ = 0` (so `(None, None)` gives `G(q)`, `(Some, None)` gives `C q̇ + G`).
pub(crate) fn rnea(
    chain: &SerialChain,
    ws: &mut ChainWorkspace,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    tau: &mut [f64],
) {
    let n = chain.bodies.len();
    debug_assert!(q.len() == n && tau.len() == n);
    debug_assert!(qd.is_none_or(|x| x.len() == n) && qdd.is_none_or(|x| x.len() == n));
    let a0 = Motion {
        w: Default::default(),
        v: -chain.gravity,
    };
    chain.joint_placements(q, &mut ws.x);
    for (i, body) in chain.bodies.iter().enumerate() {
        let x = ws.x[i];
        let (vp, ap) = if i == 0 {
            (Motion::ZERO, a0)
        } else {
            (ws.v[i - 1], ws.a[i - 1])
        };
        let mut a = x.motion_to_child(&ap);
        let f = if let Some(qd) = qd {
            let mut v = if i == 0 {
                Motion::ZERO
            } else {
                x.motion_to_child(&vp)
            };
            let s = qd[i];
            match body.axis {
                JointAxis::Revolute => {
                    v.w.z += s;
                    a.w += cross_z(&v.w, s);
                    a.v += cross_z(&v.v, s);
                }
                JointAxis::Prismatic => {
                    v.v.z += s;
                    a.v += cross_z(&v.w, s);
                }
            }
            if let Some(qdd) = qdd {
                add_s(body.axis, &mut a, qdd[i]);
            }
            let iv = body.inertia.apply(&v);
            ws.v[i] = v;
            let mut f = body.inertia.apply(&a);
            f += v.cross_force(&iv);
            f
        } else {
            if let Some(qdd) = qdd {
                add_s(body.axis, &mut a, qdd[i]);
            }
            ws.v[i] = Motion::ZERO;
            body.inertia.apply(&a)
        };
        ws.a[i] = a;
        ws.f[i] = f;
    }
    for i in (0..n).rev() {
        let f = ws.f[i];
        tau[i] = project(chain.bodies[i].axis, &f);
        if i > 0 {
            let fp = ws.x[i].force_to_parent(&f);
            ws.f[i - 1] += fp;
        }
    }
}

/// `m += S s`.
#[inline(always)]
pub(crate) fn add_s(axis: JointAxis, m: &mut Motion, s: f64) {
    match axis {
        JointAxis::Revolute => m.w.z += s,
        JointAxis::Prismatic => m.v.z += s,
    }
}

/// `Sᵀ f`.
#[inline(always)]
pub(crate) fn project(axis: JointAxis, f: &Force) -> f64 {
    match axis {
        JointAxis::Revolute => f.n.z,
        JointAxis::Prismatic => f.f.z,
    }
}

/// Body velocities `v_i` only (the forward velocity pass), into `ws.v`; returns the kinetic
/// energy `Σ ½ v_iᵀ I_i v_i` (J).
pub(crate) fn kinetic_energy(
    chain: &SerialChain,
    ws: &mut ChainWorkspace,
    q: &[f64],
    qd: &[f64],
) -> f64 {
    chain.joint_placements(q, &mut ws.x);
    let mut e = 0.0;
    for (i, body) in chain.bodies.iter().enumerate() {
        let mut v = if i == 0 {
            Motion::ZERO
        } else {
            ws.x[i].motion_to_child(&ws.v[i - 1])
        };
        add_s(body.axis, &mut v, qd[i]);
        e += v.dot(&body.inertia.apply(&v));
        ws.v[i] = v;
    }
    0.5 * e
}
