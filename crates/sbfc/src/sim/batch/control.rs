//! SBFC on lanes: each lane its own gains, the same operations as the scalar controller.

use crate::control::{Adaptation, Controller, Sbfc};
use crate::math::lanes::{Lanes, Mask};

/// The gains of `L` SBFC controllers, one per lane, and what each law needs of them.
#[derive(Clone, Debug)]
pub(super) struct SbfcLanes<const L: usize> {
    delta1: Lanes<L>,
    delta2: Lanes<L>,
    zeta1: Lanes<L>,
    zeta2: Lanes<L>,
    i_min_inv: Lanes<L>,
    /// `k_j σ_j` of eq. 21 / 212.
    decay: [Lanes<L>; 2],
    /// `½ ζ_j k_j`, the factor of `‖Q_j‖²` (evaluated as the scalar code does, left to right).
    drive_gain: [Lanes<L>; 2],
    /// `a_j = e^{−k_j σ_j Ts}` of the exact solution: a function of the gains and `Ts` only.
    a: [Lanes<L>; 2],
    /// Lanes that use [`Adaptation::Exact`].
    exact: Mask<L>,
}

impl<const L: usize> SbfcLanes<L> {
    /// Lane `j` from `controllers[j]`, which must all drive the same number of joints.
    pub(super) fn new(controllers: [&Sbfc; L], ts: f64) -> Self {
        let lane = |f: &dyn Fn(&Sbfc) -> f64| Lanes::from_fn(|j| f(controllers[j]));
        let law = |f: &dyn Fn(&Sbfc, usize) -> f64| [0, 1].map(|i| lane(&|c| f(c, i)));
        let decay = law(&|c, i| {
            let g = c.gains();
            [g.k1 * g.sigma1, g.k2 * g.sigma2][i]
        });
        Self {
            delta1: lane(&|c| c.gains().delta1),
            delta2: lane(&|c| c.gains().delta2),
            zeta1: lane(&|c| c.gains().zeta1),
            zeta2: lane(&|c| c.gains().zeta2),
            i_min_inv: lane(&|c| c.i_min_inv()),
            drive_gain: law(&|c, i| {
                let g = c.gains();
                [0.5 * g.zeta1 * g.k1, 0.5 * g.zeta2 * g.k2][i]
            }),
            // `exp(−decay · Ts)` as `Sbfc::step` computes it at every sample.
            a: [0, 1].map(|i| decay[i].map(|d| crate::math::exp(-d * ts))),
            decay,
            exact: Mask(std::array::from_fn(|j| {
                controllers[j].adaptation() == Adaptation::Exact
            })),
        }
    }

    /// `φ̂` at `t = 0` per lane (`Sbfc::init_state`).
    pub(super) fn init_state(controllers: [&Sbfc; L]) -> [Lanes<L>; 2] {
        [0, 1].map(|i| Lanes::from_fn(|j| controllers[j].init_state().phi_hat[i]))
    }

    /// Lane `dst` takes lane `src`'s gains.
    pub(super) fn copy_lane(&mut self, src: usize, dst: usize) {
        let mut lanes = [
            &mut self.delta1,
            &mut self.delta2,
            &mut self.zeta1,
            &mut self.zeta2,
            &mut self.i_min_inv,
        ];
        for v in &mut lanes {
            v.0[dst] = v.0[src];
        }
        for v in self
            .decay
            .iter_mut()
            .chain(&mut self.drive_gain)
            .chain(&mut self.a)
        {
            v.0[dst] = v.0[src];
        }
        self.exact.0[dst] = self.exact.0[src];
    }

    /// One control sample on every lane: `T_c` (eq. 23–24) into `tc` and `φ̂` advanced over
    /// `ts` (eq. 21, 212), from `e1 = q − x_d`, `e2 = q̇ − ẋ_d` (eq. 14). Mirrors
    /// `Sbfc::step` (with `Sbfc::transform`) operation for operation; the exact law's
    /// `e^{−kσTs}` is the same call, made once at set-up.
    #[inline(always)]
    pub(super) fn step(
        &self,
        phi_hat: &mut [Lanes<L>; 2],
        e1: &[Lanes<L>],
        e2: &[Lanes<L>],
        ts: f64,
        tc: &mut [Lanes<L>],
    ) {
        let n = tc.len();
        let (e1, e2) = (&e1[..n], &e2[..n]);
        let half_gain1 = 0.5 * (self.delta1 + self.zeta1 * phi_hat[0]);
        let half_gain2 = 0.5 * (self.delta2 + self.zeta2 * phi_hat[1]) * self.i_min_inv;
        let (mut q1_sq, mut q2_sq) = (Lanes::splat(0.0), Lanes::splat(0.0));
        for i in 0..n {
            let q1 = e1[i];
            let kappa1 = -half_gain1 * q1;
            let q2 = e2[i] - kappa1;
            q1_sq += q1 * q1;
            q2_sq += q2 * q2;
            tc[i] = -half_gain2 * q2;
        }
        let drive = [self.drive_gain[0] * q1_sq, self.drive_gain[1] * q2_sq];
        let any_exact = self.exact.any();
        for (j, phi) in phi_hat.iter_mut().enumerate() {
            let (decay, drive) = (self.decay[j], drive[j]);
            let euler = *phi + ts * (drive - decay * *phi);
            *phi = if any_exact {
                let a = self.a[j];
                let exact = a * *phi + (1.0 - a) * drive / decay;
                Lanes::select(self.exact, exact, euler)
            } else {
                euler
            };
        }
    }
}
