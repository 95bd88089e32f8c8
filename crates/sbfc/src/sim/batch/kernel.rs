//! One chunk of `L` closed loops in lock-step: the lanes of the loop state, the step, RK4.
//!
//! Everything here is `#[inline(always)]` so that it is compiled inside the entry function
//! of its width (module `dispatch`) with that function's target features.

use super::control::SbfcLanes;
use super::plant::{ActuatorLanes, DisturbanceLanes};
use super::{BatchSimulator, Lane, LaneResult, SbfcLoopState};
use crate::control::{ControlInput, Controller, Sbfc, SbfcState};
use crate::disturbance::Entry;
use crate::dynamics::LaneDynamics;
use crate::math::lanes::{Lanes, Mask};
use crate::sim::metrics::CostAccumulator;
use crate::sim::outcome::divergence;
use crate::sim::{Divergence, Observer, Outcome, Sample};

/// One lane-wide number per joint: `[Lanes<L>; 2]` for two-joint robots (fixed length, so
/// the loops over joints unroll without bounds checks, as the scalar step's stack arrays),
/// a `Vec` for any other `n`.
pub(super) trait Joints<const L: usize>: AsRef<[Lanes<L>]> + AsMut<[Lanes<L>]> {
    /// The number of joints if fixed by the type.
    const LEN: Option<usize>;
    fn from_vec(v: Vec<Lanes<L>>) -> Self;
}

impl<const L: usize> Joints<L> for Vec<Lanes<L>> {
    const LEN: Option<usize> = None;
    fn from_vec(v: Vec<Lanes<L>>) -> Self {
        v
    }
}

impl<const L: usize> Joints<L> for [Lanes<L>; 2] {
    const LEN: Option<usize> = Some(2);
    fn from_vec(v: Vec<Lanes<L>>) -> Self {
        v.try_into().expect("two joints")
    }
}

/// The RK4 buffers of one step on lanes (`sim::rk4::Stages`).
struct Stages<V> {
    q: V,
    qd: V,
    qdd: V,
    tau: V,
    d: V,
    v_sum: V,
    a_sum: V,
}

/// The running sums of `CostAccumulator` per lane, and the peak `‖e1‖∞`.
#[derive(Clone, Copy)]
struct CostLanes<const L: usize> {
    mean: Lanes<L>,
    m2: Lanes<L>,
    sum_sq: Lanes<L>,
    peak: Lanes<L>,
}

/// Scalar buffers to show one lane to a scalar [`Observer`].
struct Gather {
    q: Vec<f64>,
    qd: Vec<f64>,
    e1: Vec<f64>,
    e2: Vec<f64>,
    tc: Vec<f64>,
    signals: Vec<f64>,
    act: crate::actuator::ActuatorOutput,
}

/// `L` closed loops: plant state, held torque, controller state and cost per lane.
struct Chunk<'s, M: LaneDynamics, V, const L: usize> {
    q: V,
    qd: V,
    tc: V,
    e1: V,
    e2: V,
    s_t: V,
    phi_hat: [Lanes<L>; 2],
    sbfc: SbfcLanes<L>,
    act: ActuatorLanes<'s, L>,
    dist: DisturbanceLanes<L>,
    dyn_ws: M::LaneWorkspace<L>,
    st: Stages<V>,
    cost: CostLanes<L>,
    /// Lanes still running. A lane that is not (finished, or padding) holds a copy of an
    /// active lane, so it computes nothing the batch would not compute anyway.
    active: Mask<L>,
}

impl<M: LaneDynamics, V: Joints<L>, const L: usize> Chunk<'_, M, V, L> {
    /// Lane `dst` becomes a copy of lane `src` (state, gains, actuators, cost).
    fn copy_lane(&mut self, src: usize, dst: usize) {
        for v in self
            .q
            .as_mut()
            .iter_mut()
            .chain(self.qd.as_mut())
            .chain(self.tc.as_mut())
            .chain(&mut self.phi_hat)
        {
            v.0[dst] = v.0[src];
        }
        let c = &mut self.cost;
        for v in [&mut c.mean, &mut c.m2, &mut c.sum_sq, &mut c.peak] {
            v.0[dst] = v.0[src];
        }
        self.sbfc.copy_lane(src, dst);
        self.act.copy_lane(src, dst);
    }
}

/// Per joint, lane `j` from lane `j`'s start state (`pick` of its snapshot) or `t0`
/// (the task's start); padding lanes copy lane 0.
fn initial<const L: usize>(
    lanes: &[Lane<'_>],
    n: usize,
    pick: fn(&SbfcLoopState) -> &Vec<f64>,
    t0: &[f64],
) -> Vec<Lanes<L>> {
    let lane = |j: usize| &lanes[if j < lanes.len() { j } else { 0 }];
    (0..n)
        .map(|i| Lanes::from_fn(|j| lane(j).start.map_or(t0[i], |s| pick(s)[i])))
        .collect()
}

/// `x` of lane `j` into `out`.
#[inline(always)]
fn gather<const L: usize>(x: &[Lanes<L>], j: usize, out: &mut [f64]) {
    for (o, v) in out.iter_mut().zip(x) {
        *o = v.0[j];
    }
}

/// `q̈` at the stage state into `st.qdd` (`sim::rk4::acceleration`): the disturbance at the
/// stage's `(t, q, q̇)`, entering at torque or acceleration level.
#[inline(always)]
fn acceleration<M: LaneDynamics, V: Joints<L>, const L: usize, const FIRST: bool>(
    sim: &BatchSimulator<'_, M>,
    ws: &mut M::LaneWorkspace<L>,
    dist: &mut DisturbanceLanes<L>,
    s_t: &[Lanes<L>],
    st: &mut Stages<V>,
    t: f64,
    n: usize,
) {
    let plant = sim.plant;
    let (q, qd) = (&st.q.as_ref()[..n], &st.qd.as_ref()[..n]);
    let (d, tau, qdd) = (
        &mut st.d.as_mut()[..n],
        &mut st.tau.as_mut()[..n],
        &mut st.qdd.as_mut()[..n],
    );
    dist.eval(&plant.disturbance, t, q, qd, d);
    let robot = &plant.robot;
    match plant.entry {
        Entry::Torque => {
            for i in 0..n {
                tau[i] = s_t[i] + d[i];
            }
            robot.forward_dynamics_lanes::<L, FIRST>(ws, q, qd, tau, qdd);
        }
        Entry::Acceleration => {
            robot.forward_dynamics_lanes::<L, FIRST>(ws, q, qd, &s_t[..n], qdd);
            for i in 0..n {
                qdd[i] += d[i];
            }
        }
    }
}

/// Classic RK4 over one step on every lane (`sim::rk4::rk4_with`, the same operations).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rk4<M: LaneDynamics, V: Joints<L>, const L: usize>(
    sim: &BatchSimulator<'_, M>,
    ws: &mut M::LaneWorkspace<L>,
    dist: &mut DisturbanceLanes<L>,
    s_t: &[Lanes<L>],
    st: &mut Stages<V>,
    t: f64,
    h: f64,
    q: &mut [Lanes<L>],
    qd: &mut [Lanes<L>],
) {
    let n = q.len();
    let qd = &mut qd[..n];
    st.q.as_mut()[..n].copy_from_slice(q);
    st.qd.as_mut()[..n].copy_from_slice(qd);
    acceleration::<M, V, L, true>(sim, ws, dist, s_t, st, t, n);
    let qd_1 = &st.qd.as_ref()[..n];
    st.v_sum.as_mut()[..n].copy_from_slice(qd_1);
    let qdd_1 = &st.qdd.as_ref()[..n];
    st.a_sum.as_mut()[..n].copy_from_slice(qdd_1);
    for (c, w) in [(0.5, 2.0), (0.5, 2.0), (1.0, 1.0)] {
        let ch = c * h;
        let (q_s, qd_s, qdd_s) = (
            &mut st.q.as_mut()[..n],
            &mut st.qd.as_mut()[..n],
            &st.qdd.as_ref()[..n],
        );
        for i in 0..n {
            let (v, a) = (qd_s[i], qdd_s[i]);
            q_s[i] = q[i] + ch * v;
            qd_s[i] = qd[i] + ch * a;
        }
        acceleration::<M, V, L, false>(sim, ws, dist, s_t, st, t + ch, n);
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

/// Runs `lanes` (at most `L`, all from the same `k`) until `k_end`, writing each lane's
/// result into `out`, with the per-joint buffers of type `V`.
#[inline(always)]
pub(super) fn run_chunk<M, O, V, const L: usize>(
    sim: &BatchSimulator<'_, M>,
    lanes: &[Lane<'_>],
    k_end: u64,
    mut observers: Option<&mut [O]>,
    out: &mut [LaneResult],
) where
    M: LaneDynamics,
    O: Observer,
    V: Joints<L>,
{
    let (plant, task) = (sim.plant, sim.task);
    let n = V::LEN.unwrap_or_else(|| plant.robot.dof());
    let count = lanes.len();
    debug_assert!(count >= 1 && count <= L && out.len() == count);
    // Padding lanes copy lane 0.
    let lane = |j: usize| &lanes[if j < count { j } else { 0 }];
    let controllers: [&Sbfc; L] = std::array::from_fn(|j| lane(j).controller);
    let actuators = std::array::from_fn(|j| lane(j).actuators.unwrap_or(&plant.actuators));
    let k0 = lanes[0].start.map_or(0, |s| s.k);
    let ts = task.control_period();
    let zeros = vec![0.0; n];
    let z = || V::from_vec(vec![Lanes::<L>::default(); n]);
    let mut phi_hat = SbfcLanes::init_state(controllers);
    for (j, l) in lanes.iter().enumerate() {
        if let Some(s) = l.start {
            for (p, v) in phi_hat.iter_mut().zip(s.controller.phi_hat) {
                p.0[j] = v;
            }
        }
    }
    for j in count..L {
        for p in &mut phi_hat {
            p.0[j] = p.0[0];
        }
    }
    let mut c = Chunk::<M, V, L> {
        q: V::from_vec(initial(lanes, n, |s| &s.q, &task.q0)),
        qd: V::from_vec(initial(lanes, n, |s| &s.qd, &task.qd0)),
        tc: V::from_vec(initial(lanes, n, |s| &s.tc, &zeros)),
        e1: z(),
        e2: z(),
        s_t: z(),
        phi_hat,
        sbfc: SbfcLanes::new(controllers, ts),
        act: ActuatorLanes::new(actuators, n),
        dist: DisturbanceLanes::default(),
        dyn_ws: plant.robot.lane_workspace::<L>(),
        st: Stages {
            q: z(),
            qd: z(),
            qdd: z(),
            tau: z(),
            d: z(),
            v_sum: z(),
            a_sum: z(),
        },
        cost: CostLanes {
            mean: Lanes::splat(0.0),
            m2: Lanes::splat(0.0),
            sum_sq: Lanes::splat(0.0),
            peak: Lanes::splat(0.0),
        },
        active: Mask(std::array::from_fn(|j| j < count)),
    };
    let mut reference = task.reference.workspace();
    let (mut q_d, mut qd_d, mut qdd_d) = (zeros.clone(), zeros.clone(), zeros.clone());
    let mut gather_buf = observers.as_ref().map(|_| Gather {
        q: zeros.clone(),
        qd: zeros.clone(),
        e1: zeros.clone(),
        e2: zeros.clone(),
        tc: zeros.clone(),
        signals: vec![0.0; controllers[0].signal_info().len()],
        act: plant.actuators.output(),
    });
    let (window, dt, bound) = (sim.window, task.dt, task.bound);
    let every = task.control_every;
    // Window samples pushed so far: the same for every active lane (they started together).
    let mut pushed: u64 = 0;
    let finish = |c: &Chunk<'_, M, V, L>,
                  j: usize,
                  pushed: u64,
                  outcome: Outcome,
                  k: u64,
                  r: &mut LaneResult| {
        r.outcome = outcome;
        let cl = &c.cost;
        r.cost = CostAccumulator::from_parts(
            sim.kind,
            window,
            dt,
            pushed,
            [cl.mean.0[j], cl.m2.0[j], cl.sum_sq.0[j]],
        );
        r.peak_e1 = cl.peak.0[j];
        let s = &mut r.state;
        s.k = k;
        for (dst, src) in [(&mut s.q, &c.q), (&mut s.qd, &c.qd), (&mut s.tc, &c.tc)] {
            dst.clear();
            dst.extend(src.as_ref().iter().map(|v| v.0[j]));
        }
        s.controller = SbfcState {
            phi_hat: [c.phi_hat[0].0[j], c.phi_hat[1].0[j]],
        };
    };

    let mut k = k0;
    while k < k_end {
        let t = task.time(k);
        // 1. Sample (the reference once, for every lane), control.
        task.reference
            .sample_cached(&mut reference, t, &mut q_d, &mut qd_d, &mut qdd_d);
        {
            let (q, qd) = (&c.q.as_ref()[..n], &c.qd.as_ref()[..n]);
            let (e1, e2) = (&mut c.e1.as_mut()[..n], &mut c.e2.as_mut()[..n]);
            for i in 0..n {
                e1[i] = q[i] - q_d[i];
                e2[i] = qd[i] - qd_d[i];
            }
        }
        let phi_sampled = c.phi_hat;
        if every == 1 || k.is_multiple_of(u64::from(every)) {
            c.sbfc.step(
                &mut c.phi_hat,
                c.e1.as_ref(),
                c.e2.as_ref(),
                ts,
                &mut c.tc.as_mut()[..n],
            );
        }

        // 2. Faults and limits; the cost and the observers see the sample.
        c.act.apply(t, c.tc.as_ref(), &mut c.s_t.as_mut()[..n]);
        if (window.0..window.1).contains(&k) {
            let (e1, e2) = (&c.e1.as_ref()[..n], &c.e2.as_ref()[..n]);
            // `Sample::e_bar` (a sum from −0.0 in order) and `CostAccumulator::push`.
            let mut sum = Lanes::splat(-0.0);
            for e in e1.iter().chain(e2) {
                sum += *e * *e;
            }
            let e_bar = sum.sqrt();
            pushed += 1;
            let cl = &mut c.cost;
            let delta = e_bar - cl.mean;
            cl.mean += delta / pushed as f64;
            cl.m2 += delta * (e_bar - cl.mean);
            cl.sum_sq += e_bar * e_bar;
            // `Sample::e1_inf`, then the running peak (never ±0 ambiguities: all ≥ +0).
            let mut inf = Lanes::<L>::splat(0.0);
            for e in e1 {
                let a = e.abs();
                inf = Lanes::from_fn(|j| inf.0[j].max(a.0[j]));
            }
            cl.peak = Lanes::from_fn(|j| cl.peak.0[j].max(inf.0[j]));
        }
        let mut stop = Mask::<L>::splat(false);
        if let (Some(obs), Some(g)) = (observers.as_deref_mut(), gather_buf.as_mut()) {
            for j in 0..count {
                if !c.active.0[j] {
                    continue;
                }
                let o = &mut obs[j];
                gather(c.q.as_ref(), j, &mut g.q);
                gather(c.qd.as_ref(), j, &mut g.qd);
                gather(c.e1.as_ref(), j, &mut g.e1);
                gather(c.e2.as_ref(), j, &mut g.e2);
                gather(c.tc.as_ref(), j, &mut g.tc);
                c.act.lane(j).apply(t, &g.tc, &mut g.act);
                if o.wants_signals() {
                    // The signals of the state before this sample's control step.
                    let state = SbfcState {
                        phi_hat: [phi_sampled[0].0[j], phi_sampled[1].0[j]],
                    };
                    // `q`, `q̇` before the control step are the sampled ones: unchanged.
                    let input = ControlInput {
                        t,
                        ts,
                        q: &g.q,
                        qd: &g.qd,
                        q_d: &q_d,
                        qd_d: &qd_d,
                        qdd_d: &qdd_d,
                    };
                    lanes[j].controller.signals(&state, &input, &mut g.signals);
                }
                let flow = o.observe(&Sample {
                    k,
                    t,
                    q: &g.q,
                    qd: &g.qd,
                    q_m: &g.q,
                    qd_m: &g.qd,
                    q_d: &q_d,
                    qd_d: &qd_d,
                    e1: &g.e1,
                    e2: &g.e2,
                    tc: &g.tc,
                    actuators: &g.act,
                    signals: &g.signals,
                });
                stop.0[j] = flow.is_break();
            }
        }

        // 3. RK4 with S(T) held.
        rk4::<M, V, L>(
            sim,
            &mut c.dyn_ws,
            &mut c.dist,
            &c.s_t.as_ref()[..n],
            &mut c.st,
            t,
            dt,
            &mut c.q.as_mut()[..n],
            &mut c.qd.as_mut()[..n],
        );
        k += 1;
        let mut inside = Mask::<L>::splat(true);
        for i in 0..n {
            let (a, b) = (
                c.q.as_ref()[i].abs().le(Lanes::splat(bound.q)),
                c.qd.as_ref()[i].abs().le(Lanes::splat(bound.qd)),
            );
            inside = inside.and(a).and(b);
        }
        if inside.all() && !stop.any() {
            continue;
        }
        // Rare: a lane diverged or an observer stopped it.
        let mut q = vec![0.0; n];
        let mut qd = vec![0.0; n];
        for j in 0..count {
            if !c.active.0[j] {
                continue;
            }
            let outcome = if !inside.0[j] {
                gather(c.q.as_ref(), j, &mut q);
                gather(c.qd.as_ref(), j, &mut qd);
                divergence(&q, &qd, bound).map(|d| {
                    Outcome::Diverged(Divergence {
                        k,
                        t: task.time(k),
                        ..d
                    })
                })
            } else {
                None
            };
            let outcome = outcome.or(stop.0[j].then_some(Outcome::Interrupted { k }));
            if let Some(outcome) = outcome {
                finish(&c, j, pushed, outcome, k, &mut out[j]);
                c.active.0[j] = false;
            }
        }
        let Some(src) = c.active.0.iter().position(|&a| a) else {
            return;
        };
        for j in 0..L {
            if !c.active.0[j] {
                c.copy_lane(src, j);
            }
        }
    }
    for j in 0..count {
        if c.active.0[j] {
            finish(&c, j, pushed, Outcome::Completed { k }, k, &mut out[j]);
        }
    }
}
