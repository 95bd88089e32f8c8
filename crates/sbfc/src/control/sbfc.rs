//! The subsystem-based fault-tolerant controller (SBFC), eq. 14–24 and 212; Algorithm 1.
//!
//! ```text
//! e1 = q − x_d,   e2 = q̇ − ẋ_d                                  (eq. 14)
//! Q1 = e1,        Q2 = e2 − κ1                                   (eq. 15)
//! κ1 = −½ (δ1 + ζ1 φ̂1) Q1                                        (eq. 23)
//! T_c = −½ (δ2 + ζ2 φ̂2) I_min⁻¹ Q2                               (eq. 24)
//! dφ̂1/dt = −k1 σ1 φ̂1 + ½ ζ1 k1 ‖Q1‖²                             (eq. 21)
//! dφ̂2/dt = −k2 σ2 φ̂2 + ½ ζ2 k2 ‖Q2‖²                             (eq. 212)
//! ```
//!
//! `‖Q‖² = QᵀQ` as the proof uses it (eq. 28). Algorithm 1's step 9 writes `T_c` with `δ1, ζ1,
//! φ̂1, Q1`: a typo (**Decision** D7, docs/controller.md); eq. 24, which the proof uses, is
//! implemented.
//!
//! The controller is discrete-time: at sample `k`, `κ1`, `Q2` and `T_c` use `φ̂_k`, then the
//! adaptive laws advance `φ̂` over the control period `Ts` with the sample's `Q1, Q2` —
//! by forward Euler (the default) or by the exact solution of the linear ODE with `Q` held.

use super::{ControlInput, Controller, Gains, Signal, SignalKind, Tunable};
use crate::error::{Error, check};

/// The eight positive SBFC gains.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SbfcGains {
    /// `δ1` (1/s): proportional rate of the virtual control κ1 (eq. 23).
    pub delta1: f64,
    /// `δ2` (1/s): proportional gain on `Q2` in `T_c` (eq. 24).
    pub delta2: f64,
    /// `ζ1`: weight of `φ̂1` in κ1 and of `‖Q1‖²` in its law (eq. 21, 23).
    pub zeta1: f64,
    /// `ζ2`: weight of `φ̂2` in `T_c` and of `‖Q2‖²` in its law (eq. 24, 212).
    pub zeta2: f64,
    /// `σ1`: leakage of `φ̂1` (eq. 21).
    pub sigma1: f64,
    /// `σ2`: leakage of `φ̂2` (eq. 212).
    pub sigma2: f64,
    /// `k1`: adaptation rate of `φ̂1` (eq. 21).
    pub k1: f64,
    /// `k2`: adaptation rate of `φ̂2` (eq. 212).
    pub k2: f64,
}

impl SbfcGains {
    /// The paper's tuned gains (Section IV).
    pub const CDC2024: Self = Self {
        delta1: 62.0,
        delta2: 75.0,
        zeta1: 0.2,
        zeta2: 3.5,
        sigma1: 5.6,
        sigma2: 1.9,
        k1: 1.4,
        k2: 0.96,
    };

    /// The default: the paper's gains.
    pub const DEFAULT: Self = Self::CDC2024;

    /// The default search box of tuning: positive (Remark 3), wide around the paper's gains,
    /// and such that forward Euler keeps φ̂ > 0 at 10 kHz (`k σ Ts ≤ 0.02`).
    pub const BOUNDS: [(&'static str, f64, f64); 8] = [
        ("delta1", 1.0, 200.0),
        ("delta2", 1.0, 200.0),
        ("zeta1", 0.01, 10.0),
        ("zeta2", 0.01, 10.0),
        ("sigma1", 0.1, 20.0),
        ("sigma2", 0.1, 20.0),
        ("k1", 0.1, 10.0),
        ("k2", 0.1, 10.0),
    ];

    /// `Ψ1 = min(δ1, k1 σ1)` (after eq. 32).
    pub fn psi1(&self) -> f64 {
        self.delta1.min(self.k1 * self.sigma1)
    }

    /// `Ψ2 = min(Ψ1, λ̄_min δ2, k2 σ2)`: the guaranteed decay rate of `V` (eq. 41, 45);
    /// `‖Q‖` then decays at `Ψ2 / 2`.
    pub fn psi2(&self, lambda_bar_min: f64) -> f64 {
        self.psi1()
            .min(lambda_bar_min * self.delta2)
            .min(self.k2 * self.sigma2)
    }
}

super::gains!(
    SbfcGains,
    "SBFC gains",
    [delta1, delta2, zeta1, zeta2, sigma1, sigma2, k1, k2]
);

/// How the adaptive laws (eq. 21, 212) are advanced over one control period.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Adaptation {
    /// `φ̂_{k+1} = φ̂_k + Ts (−kσ φ̂_k + ½ ζ k ‖Q_k‖²)` (docs/controller.md, D11; keeps φ̂ > 0 iff
    /// `kσ Ts < 1`, I1).
    #[default]
    Euler,
    /// The exact solution over `Ts` with `Q` held: always keeps φ̂ > 0.
    Exact,
}

/// SBFC configuration: gains, the inertia bound and the adaptive laws' start.
#[derive(Clone, Debug, PartialEq)]
pub struct Sbfc {
    n: usize,
    gains: SbfcGains,
    i_min_inv: f64,
    phi_hat0: [f64; 2],
    adaptation: Adaptation,
}

/// The adaptive estimates `φ̂1, φ̂2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SbfcState {
    pub phi_hat: [f64; 2],
}

impl Sbfc {
    /// A controller for `n` joints. `i_min_inv = I_min⁻¹`, the bound `max_q λmax(M(q))` (eq. 2);
    /// `phi_hat0 = (φ̂1(0), φ̂2(0))`, both `> 0` (Lemma 1).
    pub fn new(
        n: usize,
        gains: SbfcGains,
        i_min_inv: f64,
        phi_hat0: [f64; 2],
        adaptation: Adaptation,
    ) -> Result<Self, Error> {
        gains.validate()?;
        check("i_min", i_min_inv, "a finite bound > 0", |v| {
            v.is_finite() && v > 0.0
        })?;
        check("phi_hat1_0", phi_hat0[0], "φ̂1(0) > 0 (Lemma 1)", |v| {
            v.is_finite() && v > 0.0
        })?;
        check("phi_hat2_0", phi_hat0[1], "φ̂2(0) > 0 (Lemma 1)", |v| {
            v.is_finite() && v > 0.0
        })?;
        Ok(Self {
            n,
            gains,
            i_min_inv,
            phi_hat0,
            adaptation,
        })
    }

    /// SBFC for `robot` with `gains`: `I_min = auto` (the robot's
    /// [`Manipulator::inverse_inertia_bound`]), φ̂(0) = (0.1, 0.1), forward Euler.
    ///
    /// [`Manipulator::inverse_inertia_bound`]: crate::dynamics::Manipulator::inverse_inertia_bound
    pub fn for_robot<M: crate::dynamics::Manipulator>(
        robot: &M,
        gains: SbfcGains,
    ) -> Result<Self, Error> {
        Self::new(
            robot.dof(),
            gains,
            robot.inverse_inertia_bound(),
            Self::DEFAULT_PHI_HAT0,
            Adaptation::Euler,
        )
    }

    /// The default start of the adaptive laws, `φ̂1(0) = φ̂2(0) = 0.1`.
    pub const DEFAULT_PHI_HAT0: [f64; 2] = [0.1, 0.1];

    /// The gains.
    pub fn gains(&self) -> &SbfcGains {
        &self.gains
    }

    /// The same controller with other gains (online tuning switches gains without touching φ̂).
    pub fn with_gains(&self, gains: SbfcGains) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self {
            gains,
            ..self.clone()
        })
    }

    /// `I_min⁻¹` in use.
    pub fn i_min_inv(&self) -> f64 {
        self.i_min_inv
    }

    /// How the adaptive laws advance (for `sim::batch`, which restates [`Controller::step`]).
    pub(crate) fn adaptation(&self) -> Adaptation {
        self.adaptation
    }

    /// `(‖Q1‖², ‖Q2‖²)` at the sample (eq. 15, 23); writes `T_c` (eq. 24) into `tc` if given.
    #[inline]
    fn transform(
        &self,
        phi_hat: [f64; 2],
        x: &ControlInput<'_>,
        tc: Option<&mut [f64]>,
    ) -> (f64, f64) {
        let g = &self.gains;
        let half_gain1 = 0.5 * (g.delta1 + g.zeta1 * phi_hat[0]);
        let half_gain2 = 0.5 * (g.delta2 + g.zeta2 * phi_hat[1]) * self.i_min_inv;
        // The same loop for any `n`; with `n = 2` a constant the compiler unrolls it (the
        // two-link arm's full-rate path).
        #[inline(always)]
        fn sums(
            n: usize,
            (half_gain1, half_gain2): (f64, f64),
            x: &ControlInput<'_>,
            tc: Option<&mut [f64]>,
        ) -> (f64, f64) {
            let (mut q1_sq, mut q2_sq) = (0.0, 0.0);
            let (q, q_d, qd, qd_d) = (&x.q[..n], &x.q_d[..n], &x.qd[..n], &x.qd_d[..n]);
            let mut tc = tc.map(|tc| &mut tc[..n]);
            for i in 0..n {
                let q1 = q[i] - q_d[i];
                let kappa1 = -half_gain1 * q1;
                let q2 = (qd[i] - qd_d[i]) - kappa1;
                q1_sq += q1 * q1;
                q2_sq += q2 * q2;
                if let Some(tc) = tc.as_deref_mut() {
                    tc[i] = -half_gain2 * q2;
                }
            }
            (q1_sq, q2_sq)
        }
        let gains = (half_gain1, half_gain2);
        if self.n == 2 {
            sums(2, gains, x, tc)
        } else {
            sums(self.n, gains, x, tc)
        }
    }
}

impl Controller for Sbfc {
    type State = SbfcState;

    fn dof(&self) -> usize {
        self.n
    }

    /// Forward Euler keeps `φ̂ > 0` only if `k_j σ_j Ts < 1` (Lemma 1).
    fn check_period(&self, ts: f64) -> Result<(), Error> {
        if self.adaptation == Adaptation::Euler {
            let g = &self.gains;
            check(
                "k1 sigma1 Ts",
                g.k1 * g.sigma1 * ts,
                "< 1 so that forward Euler keeps φ̂1 > 0 (use adaptation = \"exact\")",
                |v| v < 1.0,
            )?;
            check(
                "k2 sigma2 Ts",
                g.k2 * g.sigma2 * ts,
                "< 1 so that forward Euler keeps φ̂2 > 0 (use adaptation = \"exact\")",
                |v| v < 1.0,
            )?;
        }
        Ok(())
    }

    fn init_state(&self) -> SbfcState {
        SbfcState {
            phi_hat: self.phi_hat0,
        }
    }

    #[inline]
    fn step(&self, state: &mut SbfcState, x: &ControlInput<'_>, tc: &mut [f64]) {
        debug_assert!(x.q.len() == self.n && tc.len() == self.n);
        let (q1_sq, q2_sq) = self.transform(state.phi_hat, x, Some(tc));
        let g = &self.gains;
        let laws = [
            (g.k1 * g.sigma1, 0.5 * g.zeta1 * g.k1 * q1_sq),
            (g.k2 * g.sigma2, 0.5 * g.zeta2 * g.k2 * q2_sq),
        ];
        for (phi, (decay, drive)) in state.phi_hat.iter_mut().zip(laws) {
            *phi = match self.adaptation {
                Adaptation::Euler => *phi + x.ts * (drive - decay * *phi),
                Adaptation::Exact => {
                    let a = crate::math::exp(-decay * x.ts);
                    a * *phi + (1.0 - a) * drive / decay
                }
            };
        }
    }

    /// `φ̂1, φ̂2`, `‖Q‖` and the active gains (online tuning switches them during a run).
    fn signal_info(&self) -> &'static [Signal] {
        use SignalKind::{AdaptiveEstimate, Gain, QNorm};
        const SIGNALS: [Signal; 11] = [
            Signal::new("phi_hat1", AdaptiveEstimate),
            Signal::new("phi_hat2", AdaptiveEstimate),
            Signal::new("q_norm", QNorm),
            Signal::new("delta1", Gain),
            Signal::new("delta2", Gain),
            Signal::new("zeta1", Gain),
            Signal::new("zeta2", Gain),
            Signal::new("sigma1", Gain),
            Signal::new("sigma2", Gain),
            Signal::new("k1", Gain),
            Signal::new("k2", Gain),
        ];
        &SIGNALS
    }

    /// `φ̂1, φ̂2` and `‖Q‖ = sqrt(‖Q1‖² + ‖Q2‖²)` at the sample, then the gains.
    fn signals(&self, state: &SbfcState, x: &ControlInput<'_>, out: &mut [f64]) {
        let (q1_sq, q2_sq) = self.transform(state.phi_hat, x, None);
        out[0] = state.phi_hat[0];
        out[1] = state.phi_hat[1];
        out[2] = (q1_sq + q2_sq).sqrt();
        out[3..11].copy_from_slice(&self.gains.to_array());
    }
}

impl Tunable for Sbfc {
    type Gains = SbfcGains;

    fn gains(&self) -> &SbfcGains {
        &self.gains
    }

    fn with_gains(&self, gains: SbfcGains) -> Result<Self, Error> {
        Sbfc::with_gains(self, gains)
    }
}
