//! One classic RK4 step of `(q, q̇)` with the applied torque held, the disturbance evaluated
//! at each stage's own `(t, q, q̇)`; the same code on vectors (any `n`) and on stack arrays.

use super::Plant;
use crate::disturbance::{DisturbanceWorkspace, Entry};
use crate::dynamics::Manipulator;

/// The buffers of one RK4 step: the stage state `(q, q̇)` and its `q̈`, the torque and
/// disturbance at the stage, and the weighted sums of the stage derivatives.
#[derive(Clone, Debug, Default)]
pub(super) struct Stages<V> {
    q: V,
    qd: V,
    qdd: V,
    tau: V,
    d: V,
    v_sum: V,
    a_sum: V,
}

impl Stages<Vec<f64>> {
    pub(super) fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            q: z(),
            qd: z(),
            qdd: z(),
            tau: z(),
            d: z(),
            v_sum: z(),
            a_sum: z(),
        }
    }
}

/// `q̈ = FD(q, q̇, S + d)` (or `FD(q, q̇, S) + d`) at the stage state `(st.q, st.qd)`, into
/// `st.qdd`, with the applied torque `s_t = S(T)`. `FIRST`: the first stage of a step; the
/// later ones use [`Manipulator::forward_dynamics_near`].
#[inline(always)]
fn acceleration<M: Manipulator, V: AsRef<[f64]> + AsMut<[f64]>, const FIRST: bool>(
    plant: &Plant<M>,
    ws: &mut M::Workspace,
    dist: &mut DisturbanceWorkspace,
    s_t: &[f64],
    st: &mut Stages<V>,
    t: f64,
) {
    let (q, qd) = (st.q.as_ref(), st.qd.as_ref());
    let (d, tau, qdd) = (st.d.as_mut(), st.tau.as_mut(), st.qdd.as_mut());
    plant.disturbance.eval_cached(dist, t, q, qd, d);
    let fd = |ws: &mut M::Workspace, tau: &[f64], qdd: &mut [f64]| {
        if FIRST {
            plant.robot.forward_dynamics(ws, q, qd, tau, qdd);
        } else {
            plant.robot.forward_dynamics_near(ws, q, qd, tau, qdd);
        }
    };
    match plant.entry {
        Entry::Torque => {
            for ((tau, s), d) in tau.iter_mut().zip(s_t).zip(&*d) {
                *tau = s + d;
            }
            fd(ws, tau, qdd);
        }
        Entry::Acceleration => {
            fd(ws, s_t, qdd);
            for (a, d) in qdd.iter_mut().zip(&*d) {
                *a += d;
            }
        }
    }
}

/// [`rk4`] on buffers of type `V` (`Vec<f64>` or `[f64; N]`) for a state of type `Q`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn rk4_with<M, V, Q>(
    plant: &Plant<M>,
    ws: &mut M::Workspace,
    dist: &mut DisturbanceWorkspace,
    s_t: &Q,
    st: &mut Stages<V>,
    t: f64,
    h: f64,
    q: &mut Q,
    qd: &mut Q,
) where
    M: Manipulator,
    V: AsRef<[f64]> + AsMut<[f64]>,
    Q: AsRef<[f64]> + AsMut<[f64]> + ?Sized,
{
    let (q, qd, s_t) = (q.as_mut(), qd.as_mut(), s_t.as_ref());
    let n = q.len();
    // Stage 1 at (t, q, q̇).
    st.q.as_mut()[..n].copy_from_slice(q);
    st.qd.as_mut()[..n].copy_from_slice(qd);
    acceleration::<M, V, true>(plant, ws, dist, s_t, st, t);
    {
        let (v_sum, a_sum) = (st.v_sum.as_mut(), st.a_sum.as_mut());
        v_sum[..n].copy_from_slice(&st.qd.as_ref()[..n]);
        a_sum[..n].copy_from_slice(&st.qdd.as_ref()[..n]);
    }
    // Stages 2–4: the stage state is (q, q̇) + c h (v, a) of the previous stage.
    for (c, w) in [(0.5, 2.0), (0.5, 2.0), (1.0, 1.0)] {
        let ch = c * h;
        // Every slice cut to `n`, so that the loops run without bounds checks.
        let (q_s, qd_s) = (&mut st.q.as_mut()[..n], &mut st.qd.as_mut()[..n]);
        let qdd_s = &st.qdd.as_ref()[..n];
        for i in 0..n {
            let (v, a) = (qd_s[i], qdd_s[i]);
            q_s[i] = q[i] + ch * v;
            qd_s[i] = qd[i] + ch * a;
        }
        acceleration::<M, V, false>(plant, ws, dist, s_t, st, t + ch);
        let (v_sum, a_sum) = (&mut st.v_sum.as_mut()[..n], &mut st.a_sum.as_mut()[..n]);
        let (qd_s, qdd_s) = (&st.qd.as_ref()[..n], &st.qdd.as_ref()[..n]);
        for i in 0..n {
            v_sum[i] += w * qd_s[i];
            a_sum[i] += w * qdd_s[i];
        }
    }
    let (v_sum, a_sum) = (&st.v_sum.as_ref()[..n], &st.a_sum.as_ref()[..n]);
    for i in 0..n {
        q[i] += h / 6.0 * v_sum[i];
        qd[i] += h / 6.0 * a_sum[i];
    }
}

/// [`rk4_with`] for two joints on values: the same operations in the same order, with the
/// stage state, `q̈`, torque and disturbance in local arrays that never reach memory (with the
/// slices of [`rk4_with`]'s buffers, a disturbance or model called out of line keeps them on
/// the stack, and every stage then goes through store-to-load forwarding).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn rk4_2<M: Manipulator>(
    plant: &Plant<M>,
    ws: &mut M::Workspace,
    dist: &mut DisturbanceWorkspace,
    s_t: [f64; 2],
    t: f64,
    h: f64,
    q: &mut [f64; 2],
    qd: &mut [f64; 2],
) {
    /// `q̈` at the stage, as [`acceleration`].
    #[inline(always)]
    fn acc<M: Manipulator, const FIRST: bool>(
        plant: &Plant<M>,
        ws: &mut M::Workspace,
        dist: &mut DisturbanceWorkspace,
        s_t: [f64; 2],
        t: f64,
        q: [f64; 2],
        qd: [f64; 2],
    ) -> [f64; 2] {
        let d = plant.disturbance.eval_cached2(dist, t, q, qd);
        let mut qdd = [0.0; 2];
        let mut fd = |tau: [f64; 2]| {
            if FIRST {
                plant.robot.forward_dynamics(ws, &q, &qd, &tau, &mut qdd);
            } else {
                plant
                    .robot
                    .forward_dynamics_near(ws, &q, &qd, &tau, &mut qdd);
            }
        };
        match plant.entry {
            Entry::Torque => fd([s_t[0] + d[0], s_t[1] + d[1]]),
            Entry::Acceleration => {
                fd(s_t);
                qdd[0] += d[0];
                qdd[1] += d[1];
            }
        }
        qdd
    }
    // Stage 1 at (t, q, q̇).
    let (mut q_s, mut qd_s) = (*q, *qd);
    let mut qdd = acc::<M, true>(plant, ws, dist, s_t, t, q_s, qd_s);
    let (mut v_sum, mut a_sum) = (qd_s, qdd);
    // Stages 2–4: the stage state is (q, q̇) + c h (v, a) of the previous stage.
    for (c, w) in [(0.5, 2.0), (0.5, 2.0), (1.0, 1.0)] {
        let ch = c * h;
        for i in 0..2 {
            let (v, a) = (qd_s[i], qdd[i]);
            q_s[i] = q[i] + ch * v;
            qd_s[i] = qd[i] + ch * a;
        }
        qdd = acc::<M, false>(plant, ws, dist, s_t, t + ch, q_s, qd_s);
        for i in 0..2 {
            v_sum[i] += w * qd_s[i];
            a_sum[i] += w * qdd[i];
        }
    }
    for i in 0..2 {
        q[i] += h / 6.0 * v_sum[i];
        qd[i] += h / 6.0 * a_sum[i];
    }
}
