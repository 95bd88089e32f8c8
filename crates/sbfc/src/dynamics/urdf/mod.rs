//! Serial-chain manipulators read from URDF text, with dynamics written here in Featherstone's
//! spatial algebra (*Rigid Body Dynamics Algorithms*, Springer, 2008, ch. 2 and 5–7;
//! doi:10.1007/978-1-4899-7560-7), validated against Pinocchio (docs/model.md).
//!
//! [`SerialChain::from_urdf_str`] turns URDF text into a model:
//!
//! 1. parse the links and joints (revolute, continuous, prismatic, fixed; `floating` and
//!    `planar` are rejected);
//! 2. turn every locked joint ([`ChainOptions::locked_joints`]) into a fixed joint at its value;
//! 3. merge every fixed joint into its parent body: child inertias are summed into it
//!    (eq. 2.65), child joint placements are composed; bodies welded to the root link have no
//!    dynamic effect and are dropped (a problem with their inertia is only a
//!    [warning](SerialChain::warnings));
//! 4. check that what is left is a serial chain: one moving joint per body at most
//!    (a branch made only of fixed joints is merged, a branch with moving joints is an error);
//! 5. fold each joint's axis into its body frame, so every joint turns about (revolute,
//!    continuous) or slides along (prismatic) its body's z axis: the motion subspace is
//!    `S = [ẑ; 0]` or `[0; ẑ]` and the algorithms pick single components instead of doing
//!    6 × 6 products;
//! 6. check that `M(q)` is finite and positive definite at a sample state (no joint moves zero
//!    inertia), in `O(n)` from ABA's articulated inertias.
//!
//! Then [`rnea`](Manipulator::inverse_dynamics) (inverse dynamics, §5.3), the composite-rigid-body
//! algorithm (`M(q)`, §6.2) and the articulated-body algorithm (forward dynamics, §7.3) run
//! on the chain with a [`ChainWorkspace`] created once by [`Manipulator::workspace`]; none
//! of them allocates.
//!
//! The root link's frame is the world frame, in which [`ChainOptions::gravity`] is given.
//! A link without `<inertial>` is massless (as in Pinocchio). Continuous joints have one
//! coordinate, the angle (Pinocchio uses `(cos, sin)` for them). Joint axes are normalised.
//! A locked mimic joint stays at its locked value; it does not follow the joint it mimics.
//! `<dynamics>` (damping, friction) is ignored: friction belongs to the disturbance `d`
//! (docs/model.md, D1). Forward dynamics divides by each joint's articulated inertia `D_i`; at a
//! state where `M(q)` is singular it returns non-finite values.
//!
//! Units: SI throughout — m, rad, kg, kg·m², s, N, N·m.
//!
//! ```
//! use sbfc::dynamics::{Manipulator, urdf::{ChainOptions, SerialChain}};
//!
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="arm">
//!     <inertial><origin xyz="0.5 0 0"/><mass value="2"/>
//!       <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
//!   </link>
//!   <joint name="hinge" type="revolute">
//!     <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
//!     <limit lower="-3" upper="3" effort="40" velocity="5"/>
//!   </joint>
//! </robot>"#;
//! let arm = SerialChain::from_urdf_str(urdf, &ChainOptions::default())?;
//! let mut ws = arm.workspace();
//! let mut m = [0.0];
//! arm.mass_matrix(&mut ws, &[0.3], &mut m);
//! assert!((m[0] - 2.0 * 0.5 * 0.5).abs() < 1e-12); // m l² (kg·m²)
//! let mut g = [0.0];
//! arm.gravity_torque(&mut ws, &[0.0], &mut g);
//! // Gravity pulls the arm (along +x at q = 0) down, i.e. turns it about +y: holding it
//! // takes −m g l (N·m).
//! assert!((g[0] + 2.0 * 9.81 * 0.5).abs() < 1e-12);
//! assert_eq!(arm.joints()[0].effort, Some(40.0));
//! # Ok::<(), sbfc::dynamics::urdf::UrdfError>(())
//! ```

mod aba;
#[cfg(target_arch = "x86_64")]
mod aba_avx2;
mod aba_lanes;
mod build;
mod crba;
mod error;
mod inertia_bound;
mod parse;
mod rnea;
mod spatial;

pub use error::UrdfError;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::{Joint, Manipulator};
use spatial::{ArticulatedInertia, Force, Motion, Pose, RigidInertia, V3};

/// Options of [`SerialChain::from_urdf_str`].
#[derive(Clone, Debug, PartialEq)]
pub struct ChainOptions {
    /// Gravitational acceleration in the root link's frame (m/s²); default `(0, 0, −9.81)`.
    pub gravity: [f64; 3],
    /// Joints held fixed at a value (rad or m), by name: e.g. a gripper's fingers. They are
    /// merged into their parent body like fixed joints.
    pub locked_joints: Vec<(String, f64)>,
}

impl Default for ChainOptions {
    fn default() -> Self {
        Self {
            gravity: [0.0, 0.0, -9.81],
            locked_joints: Vec::new(),
        }
    }
}

/// How a body moves relative to its parent, in its own frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum JointAxis {
    /// Rotation about the body's z axis, `S = [ẑ; 0]` (revolute and continuous joints).
    Revolute,
    /// Translation along the body's z axis, `S = [0; ẑ]`.
    Prismatic,
}

/// One moving body of the chain, after merging fixed joints.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Body {
    /// Placement `X_T` of the joint frame (z along the joint axis) in the parent body frame
    /// (the root link frame for the first body).
    pub tree: Pose,
    pub axis: JointAxis,
    /// Inertia of the body and everything welded to it, in the body frame.
    pub inertia: RigidInertia,
}

impl Body {
    /// Placement of the body in its parent at joint coordinate `q`:
    /// `X_T · Rz(q)` (revolute) or `X_T · Trans(q ẑ)` (prismatic).
    #[inline(always)]
    pub fn joint_pose(&self, q: f64) -> Pose {
        let r = &self.tree.rot;
        match self.axis {
            JointAxis::Revolute => {
                let (s, c) = crate::math::sin_cos(q);
                let (r0, r1) = (r.column(0), r.column(1));
                let x = r0 * c + r1 * s;
                let y = r1 * c - r0 * s;
                Pose {
                    rot: spatial::M3::from_columns(&[x, y, r.column(2).into_owned()]),
                    pos: self.tree.pos,
                }
            }
            JointAxis::Prismatic => Pose {
                rot: *r,
                pos: self.tree.pos + r.column(2) * q,
            },
        }
    }
}

impl SerialChain {
    /// Pass 0 of every algorithm: the placements `X_i(q_i)` of all bodies in their parents,
    /// into `x`. The joints are independent here, so their trigonometry overlaps in the
    /// pipeline instead of sitting on the recursion's critical path.
    #[inline(always)]
    pub(crate) fn joint_placements(&self, q: &[f64], x: &mut [Pose]) {
        for ((body, q), x) in self.bodies.iter().zip(q).zip(x.iter_mut()) {
            *x = body.joint_pose(*q);
        }
    }
}

/// A serial-chain manipulator built from URDF: constants only (Pinocchio's `Model`).
/// Evaluations use a [`ChainWorkspace`]. See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct SerialChain {
    name: String,
    gravity: V3,
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    total_mass: f64,
    /// Per moving joint: its unit axis in the joint frame, as the URDF `<axis>` gives it.
    axes: Vec<[f64; 3]>,
    /// Per body: the links it is made of, the moving joint's child link first.
    links: Vec<Vec<String>>,
    /// What was accepted but looks wrong (see [`SerialChain::warnings`]).
    warnings: Vec<String>,
}

/// Per-evaluation buffers of a [`SerialChain`] (Pinocchio's `Data`), sized once.
#[derive(Clone, Debug)]
pub struct ChainWorkspace {
    /// Parent → body placements at the current `q`.
    x: Vec<Pose>,
    /// Root → body placements (CRBA, potential energy).
    world: Vec<Pose>,
    /// Body velocities and accelerations, body frame.
    v: Vec<Motion>,
    a: Vec<Motion>,
    /// RNEA body forces.
    f: Vec<Force>,
    /// CRBA: composite inertias and motion subspaces, world frame.
    ic: Vec<RigidInertia>,
    s: Vec<Motion>,
    /// CRBA: the columns `F_i = I^c_i S_i` as `[n; f]`, in the frame of the joint at hand.
    columns: Vec<[f64; 6]>,
    /// ABA: articulated inertias, bias forces, velocity-product accelerations, `U`, `D`, `u`.
    ia: Vec<ArticulatedInertia>,
    pa: Vec<Force>,
    c: Vec<Motion>,
    u: Vec<Force>,
    d: Vec<f64>,
    uu: Vec<f64>,
    /// ABA's buffers in the AVX2 kernel's layout (`aba_avx2.rs`): one per body when the CPU
    /// has AVX2 (checked once, here), empty otherwise.
    #[cfg(target_arch = "x86_64")]
    quads: Vec<aba_avx2::BodyQuads>,
}

impl ChainWorkspace {
    fn new(n: usize) -> Self {
        Self {
            x: vec![Pose::IDENTITY; n],
            world: vec![Pose::IDENTITY; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::default(); n],
            ic: vec![RigidInertia::ZERO; n],
            s: vec![Motion::ZERO; n],
            columns: vec![[0.0; 6]; n],
            ia: vec![ArticulatedInertia::default(); n],
            pa: vec![Force::default(); n],
            c: vec![Motion::ZERO; n],
            u: vec![Force::default(); n],
            d: vec![0.0; n],
            uu: vec![0.0; n],
            #[cfg(target_arch = "x86_64")]
            quads: if aba_avx2::available() {
                vec![aba_avx2::BodyQuads::default(); n]
            } else {
                Vec::new()
            },
        }
    }

    /// Whether [`Manipulator::forward_dynamics`] runs the AVX2 kernel with this workspace
    /// (decided when it was made: the CPU has AVX2). Its results have the bits of
    /// [`SerialChain::forward_dynamics_portable`] either way.
    #[doc(hidden)]
    pub fn forward_dynamics_is_avx2(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            self.quads.len() == self.d.len() && !self.quads.is_empty()
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }
}

/// Relative size of the smallest admissible Cholesky pivot of `M` at the sample state.
const SINGULAR_TOL: f64 = 1e-12;

impl SerialChain {
    /// Build a chain from URDF text. See the module docs for what is done and checked; every
    /// error names the joint or link at fault.
    pub fn from_urdf_str(text: &str, options: &ChainOptions) -> Result<Self, UrdfError> {
        build::build(parse::parse(text)?, options)
    }

    /// The URDF's robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Gravitational acceleration in the root frame (m/s²).
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity.into()
    }

    /// Total mass of the moving bodies (kg); links welded to the root link are not counted
    /// (they do not move), as in Pinocchio's `computeTotalMass`.
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// [`Manipulator::forward_dynamics`] by the portable scalar ABA (`aba.rs`), whatever the
    /// CPU: the reference the AVX2 kernel is tested against, bit for bit.
    #[doc(hidden)]
    pub fn forward_dynamics_portable(
        &self,
        ws: &mut ChainWorkspace,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) {
        aba::aba(self, ws, q, qd, tau, qdd);
    }

    /// The unit axis of each moving joint (in chain order) in its joint frame, as the URDF's
    /// `<axis>` gives it, normalised.
    pub fn joint_axes(&self) -> &[[f64; 3]] {
        &self.axes
    }

    /// The links that make up the body moved by joint `i` (chain order, from 0): the joint's
    /// child link first, then every link welded to it by fixed or locked joints.
    pub fn body_links(&self, i: usize) -> &[String] {
        &self.links[i]
    }

    /// The mass of the body moved by joint `i` (kg), welded links included.
    pub fn body_mass(&self, i: usize) -> f64 {
        self.bodies[i].inertia.m
    }

    /// The points of a stick figure at `q`, in the root (world) frame, m: the root, each moving
    /// joint's frame origin in chain order, and the last body's centre of mass (the tool end;
    /// a URDF gives no tip). For drawing the arm, not for dynamics: it allocates.
    pub fn skeleton(&self, q: &[f64]) -> Vec<[f64; 3]> {
        let mut ws = self.workspace();
        crba::world_placements(self, &mut ws, q);
        let mut points = vec![[0.0; 3]];
        points.extend(ws.world.iter().map(|w| [w.pos.x, w.pos.y, w.pos.z]));
        if let (Some(w), Some(b)) = (ws.world.last(), self.bodies.last())
            && b.inertia.m > 0.0
        {
            let c = w.rot * (b.inertia.h / b.inertia.m) + w.pos;
            points.push([c.x, c.y, c.z]);
        }
        points
    }

    /// What the URDF has that is ignored but looks wrong, one sentence each: e.g. a link
    /// welded to the root link (dropped, no dynamic effect) whose inertia is not physical.
    /// Callers print them as `warning: …`.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// How [`Manipulator::inverse_inertia_bound`] samples this chain: the number of seeded
    /// states, and `Some(steps)` when each state's `λmax` is a Lanczos estimate of that many
    /// steps (chains of more than 24 joints) rather than a dense eigendecomposition.
    pub fn inertia_bound_sampling(&self) -> (usize, Option<usize>) {
        inertia_bound::sampling(self.dof())
    }

    /// `M(q)` must be positive definite at a seeded sample state in the joint ranges, checked
    /// in `O(n)`: the articulated inertias `D_i` of ABA are the pivots of the factorisation
    /// `M = Lᵀ D L` (Featherstone 2008, §6.5), so `M` is positive definite if and only if every
    /// `D_i > 0`. A pivot ≤ tol · max diag `M` means a joint whose motion moves (almost) no
    /// inertia; the pivots are checked from the tip, in the order the factorisation finds them.
    fn check_regular(&self) -> Result<(), UrdfError> {
        let n = self.dof();
        let mut rng = ChaCha8Rng::seed_from_u64(0x5bfc);
        let mut q = vec![0.0; n];
        inertia_bound::sample_state(&self.joints, &mut rng, &mut q);
        let mut ws = self.workspace();
        let mut diag = vec![0.0; n];
        crba::crba_diagonal(self, &mut ws, &q, &mut diag);
        let scale = diag.iter().copied().fold(0.0, f64::max);
        let (zero, mut qdd) = (vec![0.0; n], vec![0.0; n]);
        self.forward_dynamics(&mut ws, &q, &zero, &zero, &mut qdd);
        for k in (0..n).rev() {
            let pivot = ws.d[k];
            if !pivot.is_finite() || !scale.is_finite() {
                return Err(UrdfError::NonFiniteMassMatrix {
                    joint: self.joints[k].name.clone(),
                    q,
                });
            }
            if pivot <= SINGULAR_TOL * scale {
                return Err(UrdfError::SingularMassMatrix {
                    joint: self.joints[k].name.clone(),
                    pivot,
                    q,
                });
            }
        }
        Ok(())
    }
}

impl Manipulator for SerialChain {
    /// Every body's mass, first moment and rotational inertia times `factor`.
    fn with_mass_scale(&self, factor: f64) -> Self {
        let mut chain = self.clone();
        for body in &mut chain.bodies {
            let i = &mut body.inertia;
            i.m *= factor;
            i.h *= factor;
            i.i *= factor;
        }
        chain.total_mass *= factor;
        chain
    }

    /// A point mass `mass` at `com` in the frame of the last moving joint's child link (the
    /// URDF link frame), added to the last body's spatial inertia in that body's frame (where
    /// links welded to it by fixed joints are merged too; eq. 2.63, 2.65).
    fn with_payload(&self, mass: f64, com: [f64; 3]) -> Result<Self, crate::Error> {
        crate::error::check("payload.mass", mass, "a finite mass ≥ 0 (kg)", |v| {
            v.is_finite() && v >= 0.0
        })?;
        for c in com {
            crate::error::check("payload.com", c, "finite coordinates (m)", f64::is_finite)?;
        }
        let mut chain = self.clone();
        let (Some(body), Some(axis)) = (chain.bodies.last_mut(), self.axes.last()) else {
            return Err(crate::Error::Model("a chain without moving joints".into()));
        };
        // The body frame is the link frame turned so that z is the joint axis (build.rs): a
        // point at `p` in the link frame is at `Rᵀ p` in the body frame.
        let frame = build::axis_frame(&V3::from(*axis));
        let c = frame.tr_mul(&V3::from(com));
        let point = RigidInertia::from_com(mass, &c, &spatial::M3::zeros());
        body.inertia = body.inertia.add(&point);
        chain.total_mass += mass;
        Ok(chain)
    }

    type Workspace = ChainWorkspace;

    fn dof(&self) -> usize {
        self.bodies.len()
    }

    fn workspace(&self) -> ChainWorkspace {
        ChainWorkspace::new(self.bodies.len())
    }

    fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The default rule up to 24 joints; on longer chains fewer samples, each bounded by
    /// Lanczos instead of a dense eigendecomposition (docs/model.md, "Long chains").
    fn inverse_inertia_bound(&self) -> f64 {
        inertia_bound::inverse_inertia_bound(self)
    }

    /// CRBA in the world frame (Featherstone §6.2).
    fn mass_matrix(&self, ws: &mut ChainWorkspace, q: &[f64], m: &mut [f64]) {
        crba::crba(self, ws, q, m);
    }

    /// RNEA with `q̈ = 0` (Featherstone §5.3).
    fn nonlinear_effects(&self, ws: &mut ChainWorkspace, q: &[f64], qd: &[f64], h: &mut [f64]) {
        rnea::rnea(self, ws, q, Some(qd), None, h);
    }

    /// RNEA with `q̇ = q̈ = 0`: no velocity terms are computed.
    fn gravity_torque(&self, ws: &mut ChainWorkspace, q: &[f64], g: &mut [f64]) {
        rnea::rnea(self, ws, q, None, None, g);
    }

    /// RNEA (Featherstone §5.3, Table 5.1).
    fn inverse_dynamics(
        &self,
        ws: &mut ChainWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) {
        rnea::rnea(self, ws, q, Some(qd), Some(qdd), tau);
    }

    /// ABA (Featherstone §7.3, Table 7.1); on x86-64 with AVX2 by the hand-vectorised kernel
    /// `aba_avx2.rs`, which has the bits of the portable `aba.rs` (docs/performance.md).
    fn forward_dynamics(
        &self,
        ws: &mut ChainWorkspace,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) {
        #[cfg(target_arch = "x86_64")]
        if ws.forward_dynamics_is_avx2() {
            // SAFETY: `quads` is filled only when the CPU has AVX2 (`ChainWorkspace::new`).
            return unsafe { aba_avx2::aba(self, ws, q, qd, tau, qdd) };
        }
        aba::aba(self, ws, q, qd, tau, qdd);
    }

    /// `Σ ½ v_iᵀ I_i v_i` from the body velocities (equal to `½ q̇ᵀ M q̇`).
    fn kinetic_energy(&self, ws: &mut ChainWorkspace, q: &[f64], qd: &[f64]) -> f64 {
        rnea::kinetic_energy(self, ws, q, qd)
    }

    /// `−Σ m_i g · c_i` over the moving bodies, `c_i` their world centres of mass (J); zero
    /// when every centre of mass is at the root origin.
    fn potential_energy(&self, ws: &mut ChainWorkspace, q: &[f64]) -> f64 {
        crba::world_placements(self, ws, q);
        let mut first_moment = V3::zeros();
        for (w, body) in ws.world.iter().zip(&self.bodies) {
            first_moment += w.rot * body.inertia.h + w.pos * body.inertia.m;
        }
        -self.gravity.dot(&first_moment)
    }
}

/// ABA on whole lanes (`aba_lanes.rs`): the scalar algorithm's operations in its order, so
/// every lane has the scalar bits (docs/performance.md, "URDF chains"). The later RK4 stages are the
/// first one's computation (`forward_dynamics_near` is `forward_dynamics` here).
impl super::LaneDynamics for SerialChain {
    type LaneWorkspace<const L: usize> = LaneWorkspace<L>;

    fn lane_workspace<const L: usize>(&self) -> Self::LaneWorkspace<L> {
        LaneWorkspace(aba_lanes::AbaWorkspace::new(self.dof()))
    }

    #[inline(always)]
    fn forward_dynamics_lanes<const L: usize, const FIRST: bool>(
        &self,
        ws: &mut Self::LaneWorkspace<L>,
        q: &[super::Lanes<L>],
        qd: &[super::Lanes<L>],
        tau: &[super::Lanes<L>],
        qdd: &mut [super::Lanes<L>],
    ) {
        aba_lanes::aba_compiled(self, &mut ws.0, q, qd, tau, qdd);
    }
}

/// The [`LaneDynamics`](super::LaneDynamics) workspace of a [`SerialChain`]: ABA's buffers
/// for `L` lanes, sized once (for any chain of that many joints).
#[derive(Clone, Debug)]
pub struct LaneWorkspace<const L: usize>(aba_lanes::AbaWorkspace<super::Lanes<L>>);
