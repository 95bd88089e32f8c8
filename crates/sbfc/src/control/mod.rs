//! Controllers: the [`Controller`] trait and its implementations.
//!
//! A controller's gains are immutable configuration (`&self`); what evolves between control
//! samples — adaptive estimates, integrators, observers — lives in its [`Controller::State`].
//! `reset` is `init_state()` again.
//!
//! - [`Sbfc`]: the paper's controller (eq. 14–24, 212).
//! - Baselines of Table I (docs/baselines.md): [`Humaloja2021`] (VDC with decentralized observers,
//!   planar two-link arm only), [`Su2020`] (a *stand-in* for the cited finite-time controller: an
//!   integral terminal sliding mode), and, for any robot, [`ComputedTorque`] and [`PdGravity`].
//!   Each gains type has `DEFAULT`, `NAMES` and `BOUNDS` (the default TLBO bounds).

pub mod computed_torque;
mod gains;
pub mod humaloja2021;
pub mod pd_gravity;
pub mod sbfc;
pub mod su2020;

pub(crate) use gains::gains;
pub use gains::{Gains, check_positive_gains, gain_array};

pub use computed_torque::{ComputedTorque, ComputedTorqueGains, ComputedTorqueState};
pub use humaloja2021::{
    Humaloja2021, Humaloja2021Gains, Humaloja2021Options, Humaloja2021State, VdcGravity,
};
pub use pd_gravity::{PdGravity, PdGravityGains, PdGravityState};
pub use sbfc::{Adaptation, Sbfc, SbfcGains, SbfcState};
pub use su2020::{Su2020, Su2020Gains, Su2020State};

/// What a controller reads at one control sample: the measured state, the desired trajectory
/// and the time. SBFC knows only `I_min`; the model-based baselines hold a copy of the plant's
/// exact `M, C, G` (docs/baselines.md, I22). No controller sees the disturbance or the fault
/// levels.
#[derive(Clone, Copy, Debug)]
pub struct ControlInput<'a> {
    /// Sample time `t_k` (s).
    pub t: f64,
    /// Control period `Ts` (s): the step of every discrete-time update inside the controller.
    pub ts: f64,
    /// Measured joint positions `q` (rad).
    pub q: &'a [f64],
    /// Measured joint velocities `q̇` (rad/s).
    pub qd: &'a [f64],
    /// Desired positions `x_d` (rad).
    pub q_d: &'a [f64],
    /// Desired velocities `ẋ_d` (rad/s).
    pub qd_d: &'a [f64],
    /// Desired accelerations `ẍ_d` (rad/s²).
    pub qdd_d: &'a [f64],
}

/// What a logged signal is, so that metrics find what they need by kind, never by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalKind {
    /// An adaptive estimate that must stay positive (Lemma 1: SBFC's φ̂).
    AdaptiveEstimate,
    /// `‖Q‖`, the transformed error whose decay eq. 45 bounds.
    QNorm,
    /// A gain in use (online tuning switches them during a run).
    Gain,
    /// Anything else worth logging (observer estimates, a sliding variable).
    Other,
}

/// One logged signal: its name (a CSV column) and what it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Signal {
    pub name: &'static str,
    pub kind: SignalKind,
}

impl Signal {
    /// A signal of `kind` named `name`.
    pub const fn new(name: &'static str, kind: SignalKind) -> Self {
        Self { name, kind }
    }
}

/// A discrete-time joint-space controller producing the commanded torque `T_c`.
pub trait Controller: Send + Sync {
    /// Everything that evolves between samples.
    type State: Clone + Send + Sync + 'static;

    /// Number of joints it drives.
    fn dof(&self) -> usize;

    /// Checks that the controller can run with control period `ts` (s); the simulator calls it
    /// once before the first step.
    fn check_period(&self, _ts: f64) -> Result<(), crate::Error> {
        Ok(())
    }

    /// The state at `t = 0`. Allocate here, once.
    fn init_state(&self) -> Self::State;

    /// One control sample: write `T_c` (N·m) into `tc` and advance `state` by `input.ts`.
    /// Must not allocate.
    fn step(&self, state: &mut Self::State, input: &ControlInput<'_>, tc: &mut [f64]);

    /// The internal signals worth logging (e.g. `phi_hat1`), each with its [`SignalKind`].
    fn signal_info(&self) -> &'static [Signal] {
        &[]
    }

    /// Values of [`Controller::signal_info`] at this sample, before [`Controller::step`]
    /// advances the state, written into `out`.
    fn signals(&self, _state: &Self::State, _input: &ControlInput<'_>, _out: &mut [f64]) {}
}

/// A controller whose gains can be tuned: its [`Gains`], and the same controller with others.
/// The vector form the optimizers use follows.
pub trait Tunable: Controller + Sized {
    /// The gains type.
    type Gains: Gains;

    /// The current gains.
    fn gains(&self) -> &Self::Gains;

    /// The same controller with `gains`; an error if they are not allowed.
    fn with_gains(&self, gains: Self::Gains) -> Result<Self, crate::Error>;

    /// Names of the gains, in the order of [`Tunable::gain_vector`].
    fn gain_names(&self) -> &'static [&'static str] {
        <Self::Gains as Gains>::NAMES
    }

    /// The current gains as a vector.
    fn gain_vector(&self) -> Vec<f64> {
        self.gains().to_vec()
    }

    /// The same controller with the gains `x` (in [`Tunable::gain_names`] order).
    fn with_gain_vector(&self, x: &[f64]) -> Result<Self, crate::Error> {
        self.with_gains(Self::Gains::from_slice(x)?)
    }
}
