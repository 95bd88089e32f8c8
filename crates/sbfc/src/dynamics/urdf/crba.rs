//! Composite-rigid-body algorithm (Featherstone 2008, §6.2, Table 6.2) for `M(q)`, evaluated
//! in the root (world) frame as Pinocchio does, which removes the per-entry spatial transforms
//! of the body-frame version:
//!
//! ```text
//! ⁰X_i = ⁰X_{i−1} X_i,   I⁰_i = ⁰X_i⁻ᵀ I_i ⁰X_i⁻¹,   S⁰_i = ⁰X_i⁻¹ S_i
//! I^c_i = Σ_{k ≥ i} I⁰_k                     (composite inertia of the subchain from i)
//! M_ji = M_ij = S⁰_jᵀ I^c_i S⁰_i   for j ≤ i
//! ```
//!
//! For a revolute joint `S⁰_i = [z_i; p_i × z_i]` with `z_i` the world axis and `p_i` the world
//! position of the joint; for a prismatic joint `S⁰_i = [0; z_i]`.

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

/// `M(q)`, column-major `n × n`, into `m`.
pub(crate) fn crba(chain: &SerialChain, ws: &mut ChainWorkspace, q: &[f64], m: &mut [f64]) {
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

/// The diagonal of `M(q)` into `diag`, in `O(n)`: `M_ii = S⁰_iᵀ I^c_i S⁰_i`, as [`crba`]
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
