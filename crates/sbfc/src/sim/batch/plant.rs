//! The plant's scalar parts on lanes: the torque limit after the faults, and the disturbance.

use crate::actuator::Actuators;
use crate::disturbance::Disturbance;
use crate::math::lanes::Lanes;
use crate::math::{TrigCache, TrigCacheLanes};

/// Faults then limit for every lane: `S(T_c + ε (T_sat − T_c))` (eq. 3, 6–9). Mirrors the
/// applied torque of `Actuators::apply` (`TorqueLimit::apply`'s `torque`); the other outputs
/// (`s1`, `s2`, `λ̄`, …) are only computed when an observer asks, by the scalar call.
///
/// `ε(t)` depends on `t` alone, so it is evaluated once per step for each distinct set of
/// actuators in the batch (once for all lanes when they share one) and gathered per lane.
#[derive(Clone, Debug)]
pub(super) struct ActuatorLanes<'s, const L: usize> {
    /// The distinct actuator sets of the chunk.
    sets: Vec<&'s Actuators>,
    /// Which set each lane uses.
    set_of: [usize; L],
    /// `(ε_i, T_sat_i)` of each set at the current step, `sets × n`.
    fault: Vec<(f64, f64)>,
    upper: Vec<Lanes<L>>,
    lower: Vec<Lanes<L>>,
}

impl<'s, const L: usize> ActuatorLanes<'s, L> {
    /// Lane `j` driven through `actuators[j]` (`n` joints each).
    pub(super) fn new(actuators: [&'s Actuators; L], n: usize) -> Self {
        let mut sets: Vec<&Actuators> = Vec::new();
        let set_of = actuators.map(|a| match sets.iter().position(|s| *s == a) {
            Some(i) => i,
            None => {
                sets.push(a);
                sets.len() - 1
            }
        });
        let limit = |f: fn(&crate::actuator::TorqueLimit) -> f64| {
            (0..n)
                .map(|i| Lanes::from_fn(|j| f(&actuators[j].limits()[i])))
                .collect()
        };
        Self {
            fault: vec![(0.0, 0.0); sets.len() * n],
            sets,
            set_of,
            upper: limit(|l| l.upper),
            lower: limit(|l| l.lower),
        }
    }

    /// The actuators of lane `j`.
    pub(super) fn lane(&self, j: usize) -> &'s Actuators {
        self.sets[self.set_of[j]]
    }

    /// Lane `dst` takes lane `src`'s actuators.
    pub(super) fn copy_lane(&mut self, src: usize, dst: usize) {
        self.set_of[dst] = self.set_of[src];
        for v in self.upper.iter_mut().chain(&mut self.lower) {
            v.0[dst] = v.0[src];
        }
    }

    /// The applied torque `S(T)` of every lane at time `t` for the commanded `tc`, into `s`.
    #[inline(always)]
    pub(super) fn apply(&mut self, t: f64, tc: &[Lanes<L>], s: &mut [Lanes<L>]) {
        let n = s.len();
        let (tc, upper, lower) = (&tc[..n], &self.upper[..n], &self.lower[..n]);
        for (set, a) in self.sets.iter().enumerate() {
            for (i, f) in a.faults().iter().enumerate() {
                self.fault[set * n + i] = f.at(t);
            }
        }
        let shared = self.sets.len() == 1;
        for i in 0..n {
            let (eps, t_sat) = if shared {
                let (e, ts) = self.fault[i];
                (Lanes::splat(e), Lanes::splat(ts))
            } else {
                let at = |j: usize| self.fault[self.set_of[j] * n + i];
                (Lanes::from_fn(|j| at(j).0), Lanes::from_fn(|j| at(j).1))
            };
            let torque = tc[i] + eps * (t_sat - tc[i]);
            // `TorqueLimit::apply`: the upper bound first, then the lower, else `T` (NaN too).
            let inside = Lanes::select(torque.le(lower[i]), lower[i], torque);
            s[i] = Lanes::select(torque.ge(upper[i]), upper[i], inside);
        }
    }
}

/// The trigonometric caches of eq. 3007's sines: lane-wide caches whose lanes have the bits
/// of a [`TrigCache`] (the scalar simulator's) at their angle; the values are a function of the
/// angle alone.
#[derive(Clone, Debug, Default)]
pub(super) struct DisturbanceLanes<const L: usize> {
    /// `0.8 q̇1 q2`, `1.8 q2`, `0.7 q̇2`.
    sines: [TrigCacheLanes<L>; 3],
    /// `2 t`: the same angle on every lane.
    time: TrigCache,
}

impl<const L: usize> DisturbanceLanes<L> {
    /// `d(q, q̇, t)` on every lane into `d`: mirrors `Disturbance::eval_cached` (eq. 3007 for
    /// `Cdc2024`) and `Disturbance::eval` for the others, operation for operation.
    #[inline(always)]
    pub(super) fn eval(
        &mut self,
        model: &Disturbance,
        t: f64,
        q: &[Lanes<L>],
        qd: &[Lanes<L>],
        d: &mut [Lanes<L>],
    ) {
        let n = d.len();
        let (q, qd) = (&q[..n], &qd[..n]);
        match model {
            Disturbance::None => d.fill(Lanes::splat(0.0)),
            Disturbance::Constant(c) => {
                for (d, &c) in d.iter_mut().zip(c) {
                    *d = Lanes::splat(c);
                }
            }
            Disturbance::Cdc2024 => {
                let [s0, s2, s3] = &mut self.sines;
                let s0 = s0.sin(0.8 * qd[0] * q[1]);
                let s1 = Lanes::splat(self.time.sin(2.0 * t));
                let s2 = s2.sin(1.8 * q[1]);
                let s3 = s3.sin(0.7 * qd[1]);
                d[0] = 0.6 * s0 + 3.0 * s1;
                d[1] = -1.6 * s2 + 1.3 * s3 - 0.2 * q[1];
            }
            Disturbance::Sum(_) => unreachable!("BatchSimulator::new refuses a sum"),
            Disturbance::Friction {
                viscous,
                coulomb,
                amplitude,
                omega,
            } => {
                for i in 0..n {
                    let load = crate::disturbance::load(amplitude[i], omega[i], t);
                    d[i] = -viscous[i] * qd[i] - coulomb[i] * (qd[i] / 0.01).map(crate::math::tanh)
                        + Lanes::splat(load);
                }
            }
        }
    }
}
