//! Manipulator dynamics `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` (eq. 1 with `f` and `T_L` moved into the
//! disturbance, docs/model.md D1).
//!
//! The [`Manipulator`] trait is the one interface every robot model implements: the planar
//! two-link arm of the case study ([`TwoLink`]) and serial chains read from URDF. It follows
//! Pinocchio's *model / data* split: an implementor holds only constants (masses, lengths,
//! topology, gravity), and every buffer an evaluation needs lives in a separate
//! [`Manipulator::Workspace`], created once with [`Manipulator::workspace`] and reused, so the
//! hot loop never allocates.
//!
//! Conventions: `n = dof()`; vectors are `&[f64]` of length `n`; matrices are `&mut [f64]` of
//! length `n²`, column-major (`m[i + n * j]` is row `i`, column `j`), as nalgebra stores them.
//! Sizes are checked with `debug_assert!` only: callers size their buffers once from `dof()`.

pub mod lanes;
pub mod two_link;
pub mod urdf;

pub use lanes::{LaneDynamics, Lanes, Mask, PerLane};
pub use two_link::{TwoLink, TwoLinkWorkspace};
pub use urdf::{ChainOptions, SerialChain, UrdfError};

use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The kind of a (non-fixed) joint, as URDF names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Rotation about an axis, with position limits.
    Revolute,
    /// Rotation about an axis, unlimited (one coordinate, the angle).
    Continuous,
    /// Translation along an axis.
    Prismatic,
}

/// A moving joint's name, kind and limits (URDF `<limit>`; `None` when there is no such limit).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Position limits `(lower, upper)` in rad or m.
    pub position: Option<(f64, f64)>,
    /// Velocity limit in rad/s or m/s.
    pub velocity: Option<f64>,
    /// Effort limit in N·m or N: the default torque bound of a URDF robot (docs/model.md, I18).
    pub effort: Option<f64>,
}

impl Joint {
    /// Range sampled for the `I_min = auto` bound: the position limits, or `[−π, π]` for a
    /// joint without them (continuous joints; docs/controller.md, I17).
    pub fn sample_range(&self) -> (f64, f64) {
        self.position
            .unwrap_or((-std::f64::consts::PI, std::f64::consts::PI))
    }
}

/// Rigid-body dynamics of an `n`-joint manipulator. See the module docs for conventions.
pub trait Manipulator: Send + Sync {
    /// Per-evaluation scratch memory (Pinocchio's `Data`).
    type Workspace: Clone + Send + Sync + 'static;

    /// Number of moving joints `n`.
    fn dof(&self) -> usize;

    /// A workspace sized for this model. Allocate here, once.
    fn workspace(&self) -> Self::Workspace;

    /// The moving joints in chain order.
    fn joints(&self) -> &[Joint];

    /// Joint-space inertia `M(q)` (CRBA), column-major `n × n`, symmetric positive definite.
    fn mass_matrix(&self, ws: &mut Self::Workspace, q: &[f64], m: &mut [f64]);

    /// Nonlinear effects `C(q, q̇) q̇ + G(q)` (RNEA with `q̈ = 0`).
    fn nonlinear_effects(&self, ws: &mut Self::Workspace, q: &[f64], qd: &[f64], h: &mut [f64]);

    /// Gravity torques `G(q)` (RNEA with `q̇ = q̈ = 0`).
    fn gravity_torque(&self, ws: &mut Self::Workspace, q: &[f64], g: &mut [f64]);

    /// Inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` (RNEA).
    fn inverse_dynamics(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    );

    /// Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))` (ABA).
    fn forward_dynamics(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    );

    /// [`Manipulator::forward_dynamics`] after a `forward_dynamics` call on this workspace by
    /// the same (unchanged) model — the later RK4 stages of one step — possibly faster by
    /// reusing that call's work (e.g. products of the model's constants). The result may
    /// differ from `forward_dynamics`' by rounding only (≲ 1e-15 relative). The default calls
    /// `forward_dynamics`.
    #[inline]
    fn forward_dynamics_near(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) {
        self.forward_dynamics(ws, q, qd, tau, qdd);
    }

    /// The same robot with every mass and inertia times `factor` (> 0): a deliberately wrong
    /// model (e.g. for online tuning). For rigid bodies under gravity `M`, `C` and `G` all
    /// scale by `factor`.
    fn with_mass_scale(&self, factor: f64) -> Self
    where
        Self: Sized;

    /// The same robot carrying a point mass `mass` (kg) at `com` (m) in the last link's frame:
    /// the plant of a payload picked up during a run (docs/simulation.md, "Payload"). The
    /// default refuses: a model says how a payload changes it.
    fn with_payload(&self, mass: f64, com: [f64; 3]) -> Result<Self, crate::Error>
    where
        Self: Sized,
    {
        let _ = (mass, com);
        Err(crate::Error::Model(
            "this robot model cannot carry a payload".into(),
        ))
    }

    /// Kinetic energy `½ q̇ᵀ M(q) q̇` in J.
    fn kinetic_energy(&self, ws: &mut Self::Workspace, q: &[f64], qd: &[f64]) -> f64;

    /// Potential energy in the gravity field, J, up to a constant.
    fn potential_energy(&self, ws: &mut Self::Workspace, q: &[f64]) -> f64;

    /// The `auto` bound of `I_min⁻¹ = max_q λmax(M(q))` used by SBFC (eq. 2, 24;
    /// docs/controller.md, D8).
    ///
    /// The default is an estimate: [`INERTIA_SAFETY`] × the largest `λmax(M(q))` over
    /// [`INERTIA_SAMPLES`] states drawn (seed 0) uniformly in each joint's
    /// [`Joint::sample_range`]. A model with a closed form overrides it.
    fn inverse_inertia_bound(&self) -> f64 {
        sampled_max_eigenvalue(self, INERTIA_SAMPLES, 0) * INERTIA_SAFETY
    }
}

/// Number of seeded samples of the default [`Manipulator::inverse_inertia_bound`].
pub const INERTIA_SAMPLES: usize = 10_000;
/// Safety factor on the sampled maximum of `λmax(M(q))`: sampling can miss the true maximum,
/// and a bound that is too large only makes SBFC's gain on `Q2` larger (docs/controller.md, I17).
pub const INERTIA_SAFETY: f64 = 1.1;

/// Largest eigenvalue of `M(q)` over `samples` seeded uniform states in the joint ranges.
pub fn sampled_max_eigenvalue<R: Manipulator + ?Sized>(
    robot: &R,
    samples: usize,
    seed: u64,
) -> f64 {
    let n = robot.dof();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ws = robot.workspace();
    let mut q = vec![0.0; n];
    let mut m = vec![0.0; n * n];
    let mut worst = 0.0_f64;
    for _ in 0..samples {
        for (qi, joint) in q.iter_mut().zip(robot.joints()) {
            let (lo, hi) = joint.sample_range();
            *qi = lo + (hi - lo) * rng.random::<f64>();
        }
        robot.mass_matrix(&mut ws, &q, &mut m);
        worst = worst.max(max_eigenvalue(n, &m));
    }
    worst
}

/// Largest eigenvalue of a symmetric column-major `n × n` matrix (eigenvalues only: the
/// eigenvectors would be most of the work and are not needed).
pub fn max_eigenvalue(n: usize, m: &[f64]) -> f64 {
    DMatrix::from_column_slice(n, n, m)
        .symmetric_eigenvalues()
        .max()
}
