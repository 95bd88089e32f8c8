//! Forward dynamics of `L` closed loops of one robot at once, one loop per lane
//! ([`Lanes`]; docs/batch.md).
//!
//! A model implements [`LaneDynamics`] so that the batched simulator can run it. The contract
//! is exactness: lane `j` of [`LaneDynamics::forward_dynamics_lanes`] has the bits
//! [`Manipulator::forward_dynamics`] (`FIRST`) or [`Manipulator::forward_dynamics_near`] gives
//! for lane `j`'s `(q, q̇, τ)`, whatever the other lanes hold. One exception: a NaN is a NaN on
//! both paths but its sign bit may differ (x86 passes one operand's NaN on, and the compiler
//! may order the operands of a commutative operation differently on the two paths); a NaN
//! state is a divergence either way. [`PerLane`] meets it trivially
//! (the scalar call per lane); a model's own implementation meets it by performing the scalar
//! algorithm's operations in the same order on whole lanes.

pub use crate::math::lanes::{Lanes, Mask};

use super::Manipulator;

/// A robot whose forward dynamics runs on `L` lanes at once.
pub trait LaneDynamics: Manipulator {
    /// The number of joints if the type fixes it (the two-link arm: `Some(2)`), else `None`;
    /// when `Some`, it equals [`Manipulator::dof`]. The batched simulator holds the joints of
    /// a `Some(2)` type in arrays (the joint loops unroll) and of any other in `Vec`s, and
    /// compiles only that kernel for the type.
    const FIXED_DOF: Option<usize> = None;

    /// Scratch memory for `L` lanes (a workspace per lane, or lane-wide buffers).
    type LaneWorkspace<const L: usize>: Clone + Send;

    /// A workspace for [`LaneDynamics::forward_dynamics_lanes`]. Allocate here, once.
    fn lane_workspace<const L: usize>(&self) -> Self::LaneWorkspace<L>;

    /// `q̈` of every lane (slices of length `n`): lane `j` has exactly the bits of
    /// `forward_dynamics` (`FIRST`, the first RK4 stage of a step) or `forward_dynamics_near`
    /// (the later stages, after a `FIRST` call on the same workspace) for lane `j`'s values
    /// (a NaN's sign aside: module docs).
    fn forward_dynamics_lanes<const L: usize, const FIRST: bool>(
        &self,
        ws: &mut Self::LaneWorkspace<L>,
        q: &[Lanes<L>],
        qd: &[Lanes<L>],
        tau: &[Lanes<L>],
        qdd: &mut [Lanes<L>],
    );
}

/// A [`LaneDynamics::LaneWorkspace`] that runs the scalar algorithm lane by lane: exact by
/// construction, for models without a lane-wide implementation.
#[derive(Clone, Debug)]
pub struct PerLane<W, const L: usize> {
    ws: Vec<W>,
    /// `q, q̇, τ, q̈` of one lane.
    buf: [Vec<f64>; 4],
}

impl<W: Clone, const L: usize> PerLane<W, L> {
    /// `L` copies of `ws`, buffers for `n` joints.
    pub fn new(ws: W, n: usize) -> Self {
        Self {
            ws: vec![ws; L],
            buf: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// [`LaneDynamics::forward_dynamics_lanes`] by the scalar call per lane.
    #[inline]
    pub fn forward_dynamics<M, const FIRST: bool>(
        &mut self,
        robot: &M,
        q: &[Lanes<L>],
        qd: &[Lanes<L>],
        tau: &[Lanes<L>],
        qdd: &mut [Lanes<L>],
    ) where
        M: Manipulator<Workspace = W>,
    {
        let [bq, bqd, btau, bqdd] = &mut self.buf;
        for (j, ws) in self.ws.iter_mut().enumerate() {
            for i in 0..bq.len() {
                (bq[i], bqd[i], btau[i]) = (q[i].0[j], qd[i].0[j], tau[i].0[j]);
            }
            if FIRST {
                robot.forward_dynamics(ws, bq, bqd, btau, bqdd);
            } else {
                robot.forward_dynamics_near(ws, bq, bqd, btau, bqdd);
            }
            for i in 0..bq.len() {
                qdd[i].0[j] = bqdd[i];
            }
        }
    }
}
