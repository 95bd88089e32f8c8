//! Why a URDF text could not become a [`super::SerialChain`].

/// An error from [`super::SerialChain::from_urdf_str`]. Every variant names the joint or link
/// at fault; parse errors also give the 1-based line and column in the URDF text.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The text is not well-formed XML.
    #[error("URDF is not well-formed XML: {0}")]
    Xml(String),
    /// The document's root element is not `<robot>`.
    #[error("URDF root element is <{found}>, expected <robot>")]
    NotARobot { found: String },
    /// A required attribute or child element is missing.
    #[error("{context}: missing {what} (line {line}, column {column})")]
    Missing {
        context: String,
        what: &'static str,
        line: u32,
        column: u32,
    },
    /// A number could not be read, or is not finite.
    #[error("{context}: malformed number(s) {value:?} (line {line}, column {column})")]
    Number {
        context: String,
        value: String,
        line: u32,
        column: u32,
    },
    /// Two links or two joints share a name.
    #[error("duplicate {what} name `{name}`")]
    Duplicate { what: &'static str, name: String },
    /// A joint refers to a link that does not exist.
    #[error("joint `{joint}` refers to unknown link `{link}`")]
    UnknownLink { joint: String, link: String },
    /// A link is the child of two joints.
    #[error("link `{link}` is the child of two joints, `{first}` and `{second}`")]
    TwoParents {
        link: String,
        first: String,
        second: String,
    },
    /// The links do not form one tree (no root, several roots or a cycle).
    #[error("links do not form a single tree: {reason}")]
    NotATree { reason: String },
    /// A joint type this library does not model (`floating`, `planar`, or unknown).
    #[error(
        "joint `{joint}` has unsupported type `{kind}` (supported: revolute, continuous, prismatic, fixed)"
    )]
    UnsupportedJoint { joint: String, kind: String },
    /// A joint's `<axis>` is the zero vector.
    #[error("joint `{joint}` has a zero <axis>")]
    ZeroAxis { joint: String },
    /// A revolute or prismatic joint without `<limit>`.
    #[error("{kind} joint `{joint}` has no <limit> (URDF requires one)")]
    MissingLimit { joint: String, kind: &'static str },
    /// A mimic joint that is not locked: its coordinate would not be independent.
    #[error("joint `{joint}` mimics `{mimicked}`: mimic joints are not supported unless locked")]
    Mimic { joint: String, mimicked: String },
    /// A link with negative mass.
    #[error("link `{link}` has negative mass {mass} kg")]
    NegativeMass { link: String, mass: f64 },
    /// A moving link's mass or an entry of its inertia beyond what the dynamics can represent.
    #[error(
        "link `{link}`: {what} {value:e} {unit} is out of the range the dynamics can represent (at most {max:e} {unit})"
    )]
    InertialOutOfRange {
        link: String,
        what: &'static str,
        value: f64,
        unit: &'static str,
        max: f64,
    },
    /// A link whose rotational inertia is not positive semi-definite.
    #[error(
        "link `{link}`: inertia is not positive semi-definite (smallest eigenvalue {min_eigenvalue} kg·m²)"
    )]
    InertiaNotPsd { link: String, min_eigenvalue: f64 },
    /// A locked joint that the URDF does not contain.
    #[error("locked joint `{joint}` does not exist in the URDF")]
    UnknownLockedJoint { joint: String },
    /// A joint locked twice.
    #[error("joint `{joint}` is locked twice")]
    LockedTwice { joint: String },
    /// A joint whose lower position limit is above its upper one.
    #[error("joint `{joint}`: <limit> lower {lower} is above upper {upper}")]
    InvertedLimit {
        joint: String,
        lower: f64,
        upper: f64,
    },
    /// A joint locked outside its position limits.
    #[error("locked joint `{joint}` = {value} is outside its limits [{lower}, {upper}]")]
    LockedOutOfLimits {
        joint: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// A locked joint value that is not finite.
    #[error("locked joint `{joint}` has a non-finite value {value}")]
    LockedValue { joint: String, value: f64 },
    /// After merging fixed and locked joints, a body still has more than one moving child.
    #[error(
        "the kinematic tree branches at link `{link}` into moving joints `{first}` and `{second}`: only serial chains are supported (lock one branch)"
    )]
    Branching {
        link: String,
        first: String,
        second: String,
    },
    /// Every joint of the URDF is fixed.
    #[error("the URDF has no moving joint (every joint is fixed)")]
    NoMovingJoint,
    /// Every moving joint of the URDF is locked.
    #[error("the URDF has no moving joint left after locking {locked:?}")]
    AllLocked { locked: Vec<String> },
    /// The gravity vector is not finite.
    #[error("gravity {gravity:?} is not finite")]
    Gravity { gravity: [f64; 3] },
    /// The joint-space inertia is singular (not positive definite) at the sample state: some
    /// joint moves no mass. `pivot` is the joint's articulated inertia `D` (ABA), the pivot of
    /// `M = Lᵀ D L`.
    #[error(
        "the mass matrix is singular at the sample state q = {q:?}: joint `{joint}` moves no inertia (pivot {pivot})"
    )]
    SingularMassMatrix {
        joint: String,
        pivot: f64,
        q: Vec<f64>,
    },
    /// `M(q)` overflows at the sample state: the masses, inertias or lengths are too large.
    #[error(
        "the mass matrix is not finite at the sample state q = {q:?} (at joint `{joint}`): the masses, inertias or origins are too large for floating-point dynamics"
    )]
    NonFiniteMassMatrix { joint: String, q: Vec<f64> },
}
