//! The scenario file as written, every default filled in: the sections of the TOML file,
//! with every number checked while it is read ([`crate::values`]) and every closed set of
//! names an enum. `docs/scenario.md` lists every key with its unit, default and allowed range.
//!
//! This is the form `summary.json` records; [`crate::Scenario`] holds one, validated, beside
//! the library objects built from it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use sbfc::control::{
    Adaptation, ComputedTorqueGains, Humaloja2021Gains, PdGravityGains, SbfcGains, Su2020Gains,
};
use sbfc::disturbance::Entry;
use sbfc::reference::Omega;
use sbfc::sim::metrics::CostKind;
use sbfc::tune::Algorithm;

use crate::values::{
    AtLeastOne, AutoOr, Factor, FactorOrZero, FaultLevel, Finite, Fraction, GravityValue, JointRef,
    NonNegative, OmegaValue, PerJoint, Positive, Share, exact, exact_option, exact_values, names,
};

/// Serde's `default = "…"` takes a function: one per default value.
macro_rules! defaults {
    ($($name:ident: $ty:ty = $value:expr;)*) => {
        $(fn $name() -> $ty {
            $value
        })*
    };
}

names!(
    /// `[reference] kind`.
    ReferenceKind, "reference kind", {
        /// `x_d = [sin(ω t) − 1, sin(ω t + π/3)]` (eq. 30007).
        Cdc2024 => "cdc2024",
        /// Per joint `offset + amplitude · sin(ω t + phase)`.
        Sinusoid => "sinusoid",
        /// Waypoints joined by quintic polynomials (docs/task.md, "Quintic").
        Quintic => "quintic",
        /// Waypoints joined by synchronous trapezoidal velocity profiles.
        Trapezoidal => "trapezoidal",
        /// A recorded trajectory from a CSV file.
        Recorded => "recorded",
    }
);

names!(
    /// `[disturbance] kind`.
    DisturbanceKind, "disturbance kind", {
        None => "none",
        /// Eq. 3007 (two joints).
        Cdc2024 => "cdc2024",
        /// Viscous and Coulomb friction and a periodic load, per joint.
        Friction => "friction",
        /// The sum of the `[[disturbance.terms]]`, added in order.
        Sum => "sum",
    }
);

names!(
    /// `[controller] kind`.
    ControllerKind, "controller kind", {
        /// The paper's controller.
        Sbfc => "sbfc",
        /// Virtual decomposition control (two-link arm only).
        Humaloja2021 => "humaloja2021",
        /// The stand-in for the cited finite-time controller.
        Su2020 => "su2020",
        ComputedTorque => "computed_torque",
        PdGravity => "pd_gravity",
    }
);

names!(
    /// `[tune] mode`.
    #[derive(Default)]
    TuneMode, "mode", {
        /// Offline: one closed-loop episode per candidate.
        #[default]
        Episodic => "episodic",
        /// While the one loop runs.
        Online => "online",
    }
);

names!(
    /// `[tune] strategy` (online).
    #[derive(Default)]
    StrategyKind, "strategy", {
        #[default]
        Lookahead => "lookahead",
        Live => "live",
    }
);

names!(
    /// `[tune] model` (online look-ahead).
    #[derive(Default)]
    ModelKind, "rollout model", {
        #[default]
        Estimated => "estimated",
        Nominal => "nominal",
        Oracle => "oracle",
    }
);

names!(
    /// `[tune] start` (online).
    #[derive(Default)]
    StartKind, "start", {
        #[default]
        Scenario => "scenario",
        Random => "random",
    }
);

/// A scenario as written, with every default filled in (this is what `summary.json` records).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// A short name for reports.
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Seed of every random choice (sampling for `I_min = auto` on URDF robots, tuning).
    #[serde(default)]
    pub seed: u64,
    pub robot: RobotSection,
    #[serde(default)]
    pub actuators: ActuatorSection,
    #[serde(default)]
    pub faults: Vec<FaultSection>,
    pub reference: ReferenceSection,
    #[serde(default)]
    pub disturbance: DisturbanceSection,
    #[serde(default)]
    pub initial: InitialSection,
    /// Optional like every section but `[robot]` and `[reference]` (docs/scenario.md).
    #[serde(default)]
    pub controller: ControllerSection,
    #[serde(default)]
    pub simulation: SimulationSection,
    /// What the controller measures (docs/sensors.md); absent = ideal sensors.
    #[serde(default, skip_serializing_if = "SensorSection::is_ideal")]
    pub sensors: SensorSection,
    /// Delay and jitter of commands (docs/simulation.md, "Timing"); absent = none.
    #[serde(default, skip_serializing_if = "TimingSection::is_ideal")]
    pub timing: TimingSection,
    #[serde(default)]
    pub phases: Vec<PhaseSection>,
    #[serde(default)]
    pub metrics: MetricsSection,
    #[serde(default)]
    pub output: OutputSection,
    #[serde(default)]
    pub tune: TuneSection,
    /// Stops and velocity limits in the plant (docs/scenario.md, "[joint_limits]"); absent =
    /// none, and not recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_limits: Option<JointLimitsSection>,
    /// A payload picked up during the run (docs/scenario.md, "[payload]"); absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<PayloadSection>,
}

/// `[joint_limits]`: hard stops at the joints' position limits and the drive's velocity limit
/// (docs/simulation.md, "Joint limits"), from the URDF's `<limit>` or given here.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimitsSection {
    /// Stops at the position limits.
    #[serde(default)]
    pub position: bool,
    /// `position` only: the stops (rad or m), one number or one per joint; default the URDF's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<PerJoint>,
    /// The drive holds the velocity limits.
    #[serde(default)]
    pub velocity: bool,
    /// `velocity` only: the limits (rad/s or m/s), one number or one per joint; default the
    /// URDF's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_velocity: Option<PerJoint>,
}

/// `[payload]`: a point mass on the last link from `at` on (docs/simulation.md, "Payload").
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSection {
    /// kg
    pub mass: NonNegative,
    /// Pick-up time (s).
    pub at: NonNegative,
    /// Position in the last link's frame (m).
    #[serde(default = "origin", deserialize_with = "exact")]
    pub com: [Finite; 3],
}

fn origin() -> [Finite; 3] {
    [Finite(0.0); 3]
}

/// `[robot]`: a built-in preset, with any parameter overridden, or a URDF file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// `cdc2024` or `humaloja2021`; exactly one of `preset` and `urdf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// A URDF file, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// URDF only: joints held fixed at a value (rad or m), by name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub locked_joints: BTreeMap<String, Finite>,
    /// Link masses (kg).
    #[serde(
        default,
        deserialize_with = "exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub masses: Option<[Positive; 2]>,
    /// Link lengths (m).
    #[serde(
        default,
        deserialize_with = "exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub lengths: Option<[Positive; 2]>,
    /// Joint-to-centre-of-mass distances (m).
    #[serde(
        default,
        deserialize_with = "exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub com: Option<[NonNegative; 2]>,
    /// Link inertias about the centres of mass (kg·m²).
    #[serde(
        default,
        deserialize_with = "exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub inertias: Option<[NonNegative; 2]>,
    /// Gravitational acceleration (m/s²): a magnitude downwards (−y for the presets, −z for
    /// URDF robots) or, for URDF robots, a vector in the root link's frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<GravityValue>,
}

/// `[actuators]`: torque bounds, one value for all joints or one per joint (N·m). Defaults:
/// ±80 N·m for the presets, ± the URDF effort limits for URDF robots (docs/model.md, I18); the
/// resolved scenario records the bounds in use.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<PerJoint>,
}

/// `[[faults]]`: one fault event on one joint (docs/actuators.md, D3).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSection {
    /// Joint number (from 1) or name.
    pub joint: JointRef,
    /// Onset (s).
    pub start: NonNegative,
    /// Healing time (s), after `start`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<NonNegative>,
    /// Final fault level in [0, 1).
    pub epsilon_max: FaultLevel,
    /// Evolution rate (1/s): small = incipient, large = abrupt.
    pub gamma: Positive,
    /// Stuck torque (N·m); 0 = loss of effectiveness only.
    #[serde(default = "zero")]
    pub t_sat: Finite,
}

fn zero() -> Finite {
    Finite(0.0)
}

/// `[reference]`: `kind = "cdc2024"` (eq. 30007), `"sinusoid"` (per joint), `"quintic"` or
/// `"trapezoidal"` (waypoints) or `"recorded"` (a CSV file).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSection {
    pub kind: ReferenceKind,
    /// `"pi/4"` (default), `"1/(4pi)"` or rad/s.
    #[serde(default = "default_omega")]
    pub omega: OmegaValue,
    /// `sinusoid` only: per joint (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<PerJoint>,
    /// `quintic`, `trapezoidal`: the waypoints, in time order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<WaypointSection>>,
    /// `trapezoidal`: per joint (rad/s); default the URDF velocity limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_max: Option<PerJoint>,
    /// `trapezoidal`: per joint (rad/s²), required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_max: Option<PerJoint>,
    /// `recorded`: the CSV file, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// `recorded`: samples in the smoothing fit of a missing derivative (odd, ≥ 3; default 5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<usize>,
}

/// `[[reference.waypoints]]`: `q` (rad, one per joint) at `t` (s); `qd` (rad/s) optional,
/// quintic only.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointSection {
    pub t: Finite,
    pub q: Vec<Finite>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd: Option<Vec<Finite>>,
}

fn default_omega() -> OmegaValue {
    OmegaValue(Omega::PiOver4)
}

/// `[disturbance]`: `kind = "none" | "cdc2024" | "friction"` and where it enters.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSection {
    #[serde(default = "default_none")]
    pub kind: DisturbanceKind,
    #[serde(default)]
    pub entry: Entry,
    /// `friction` only (N·m·s/rad, N·m, N·m, rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<PerJoint>,
    /// `sum` only: the terms, each a `[disturbance]` of another kind (`[[disturbance.terms]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub terms: Vec<DisturbanceSection>,
}

fn default_none() -> DisturbanceKind {
    DisturbanceKind::None
}

impl Default for DisturbanceSection {
    fn default() -> Self {
        Self {
            kind: default_none(),
            entry: Entry::Torque,
            viscous: None,
            coulomb: None,
            amplitude: None,
            omega: None,
            terms: Vec::new(),
        }
    }
}

/// `[initial]`: `q(0)` and `q̇(0)`.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd: Option<PerJoint>,
}

/// `[controller]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSection {
    /// The controller.
    #[serde(default = "default_sbfc")]
    pub kind: ControllerKind,
    /// `I_min` of eq. 2/24 (smallest eigenvalue of `M⁻¹`): `"auto"` or a number.
    #[serde(default = "auto")]
    pub i_min: AutoOr,
    /// `φ̂1(0), φ̂2(0)`, both > 0 (Lemma 1).
    #[serde(default = "default_phi_hat0", deserialize_with = "exact")]
    pub phi_hat0: [Positive; 2],
    /// `euler` (default) or `exact` update of the adaptive laws.
    #[serde(default)]
    pub adaptation: Adaptation,
    /// SBFC gains; default: the paper's.
    #[serde(default)]
    pub gains: SbfcGains,
    /// Gains of the baselines (docs/baselines.md), each with its defaults.
    #[serde(default)]
    pub humaloja2021: Humaloja2021Gains,
    #[serde(default)]
    pub su2020: Su2020Gains,
    #[serde(default)]
    pub computed_torque: ComputedTorqueGains,
    #[serde(default)]
    pub pd_gravity: PdGravityGains,
}

/// A missing `[controller]`: SBFC with the paper's gains, every key its documented default.
impl Default for ControllerSection {
    fn default() -> Self {
        Self {
            kind: default_sbfc(),
            i_min: auto(),
            phi_hat0: default_phi_hat0(),
            adaptation: Adaptation::default(),
            gains: SbfcGains::default(),
            humaloja2021: Humaloja2021Gains::default(),
            su2020: Su2020Gains::default(),
            computed_torque: ComputedTorqueGains::default(),
            pd_gravity: PdGravityGains::default(),
        }
    }
}

fn default_sbfc() -> ControllerKind {
    ControllerKind::Sbfc
}
fn auto() -> AutoOr {
    AutoOr::Auto
}
fn default_phi_hat0() -> [Positive; 2] {
    [Positive(0.1), Positive(0.1)]
}

/// `[simulation]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Step (s).
    #[serde(default = "default_dt")]
    pub dt: Positive,
    /// Horizon (s).
    #[serde(default = "default_duration")]
    pub duration: NonNegative,
    /// Controller period in steps.
    #[serde(default = "one")]
    pub control_every: u32,
    /// Divergence bounds: |q| (rad) and |q̇| (rad/s).
    #[serde(default = "default_bound")]
    pub max_q: Positive,
    #[serde(default = "default_bound")]
    pub max_qd: Positive,
}

defaults! {
    default_dt: Positive = Positive(1e-4);
    default_duration: NonNegative = NonNegative(30.0);
}
fn one() -> u32 {
    1
}
fn default_bound() -> Positive {
    Positive(1e4)
}

impl Default for SimulationSection {
    fn default() -> Self {
        Self {
            dt: default_dt(),
            duration: default_duration(),
            control_every: 1,
            max_q: default_bound(),
            max_qd: default_bound(),
        }
    }
}

names!(
    /// `[sensors] velocity`.
    #[derive(Default)]
    VelocityKind, "velocity source", {
        /// A velocity sensor: the true `q̇` plus its noise.
        #[default]
        Sensor => "sensor",
        /// No velocity sensor: filtered differences of the measured `q`.
        Difference => "difference",
    }
);

/// `[sensors]`: encoder resolution, noise, bias and the velocity source, per joint
/// (docs/sensors.md). Every key absent = the exact state.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// Encoder counts per revolution (revolute joints) or per metre (prismatic); 0 = not
    /// quantised.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counts_per_rev: Option<PerJoint>,
    /// Standard deviation of the noise on `q` (rad or m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_q: Option<PerJoint>,
    /// Standard deviation of the noise on `q̇` (rad/s or m/s); a velocity sensor's only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_qd: Option<PerJoint>,
    /// Offset of the position reading (rad or m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<PerJoint>,
    /// `sensor` (default) or `difference`.
    #[serde(default)]
    pub velocity: VelocityKind,
    /// `difference` only: cut-off of the low-pass filter (Hz); default 100 (the resolved
    /// scenario records it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutoff: Option<Positive>,
}

impl SensorSection {
    /// Whether the section is absent (every key its default).
    pub fn is_ideal(&self) -> bool {
        *self == Self::default()
    }
}

/// `[timing]`: when a command reaches the actuators (docs/simulation.md, "Timing").
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TimingSection {
    /// Measurement-to-actuation delay (control periods).
    #[serde(default)]
    pub delay: u32,
    /// Up to this many extra plant steps per command, uniform (seeded by `seed`).
    #[serde(default)]
    pub jitter: u32,
}

impl TimingSection {
    /// Whether the section is absent (no delay, no jitter).
    pub fn is_ideal(&self) -> bool {
        *self == Self::default()
    }
}

/// `[[phases]]`: a named window `[start, end)` (s).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseSection {
    pub name: String,
    pub start: NonNegative,
    pub end: NonNegative,
}

/// `[metrics]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsSection {
    /// `rms` (default), `std` or `iae` of `ē`.
    #[serde(default)]
    pub cost: CostKind,
    /// `[start, end)` of the cost window (s); default: the first phase, else the whole run.
    #[serde(
        default,
        deserialize_with = "exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub cost_window: Option<[NonNegative; 2]>,
    /// Settling band: `"auto"` (relative, docs/metrics.md D14) or an absolute band (rad).
    #[serde(default = "auto")]
    pub band: AutoOr,
    /// Relative band: fraction of `e_peak − e_ss` and floor (rad).
    #[serde(default = "default_fraction")]
    pub band_fraction: NonNegative,
    #[serde(default = "default_floor")]
    pub band_floor: NonNegative,
    /// Per-joint figures per phase and over the run in `summary.json` (docs/metrics.md,
    /// "Per joint"); written only when true, so that files without it resolve as before.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub per_joint: bool,
}

defaults! {
    default_fraction: NonNegative = NonNegative(0.02);
    default_floor: NonNegative = NonNegative(1e-4);
}

impl Default for MetricsSection {
    fn default() -> Self {
        Self {
            cost: CostKind::Rms,
            cost_window: None,
            band: AutoOr::Auto,
            band_fraction: default_fraction(),
            band_floor: default_floor(),
            per_joint: false,
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Write every `decimate`-th sample to `timeseries.csv` (metrics always use every sample).
    #[serde(default = "default_decimate")]
    pub decimate: u32,
    /// Write the plots.
    #[serde(default = "yes")]
    pub plots: bool,
}

fn default_decimate() -> u32 {
    10
}
fn yes() -> bool {
    true
}

impl Default for OutputSection {
    fn default() -> Self {
        Self {
            decimate: default_decimate(),
            plots: true,
        }
    }
}

/// `[tune]`: automatic tuning of the controller's gains (docs/tuning.md).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TuneSection {
    /// `episodic` (offline: one closed-loop episode per candidate) or `online`.
    #[serde(default)]
    pub mode: TuneMode,
    /// `jaya`, `samp-jaya` or `tlbo`.
    #[serde(default = "default_algorithm")]
    pub algorithm: Algorithm,
    /// Candidates per generation; default 20 (online `live`: 6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
    /// Budget in generations (generation 0, the initial population, not counted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generations: Option<u64>,
    /// Budget in evaluations (the initial population counted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<u64>,
    /// Stop when the best cost has not improved for this many generations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall: Option<u64>,
    /// Stop when the best cost reaches this value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<NonNegative>,
    /// Length of each candidate's episode (s); default: the end of the cost window.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episode: Option<Positive>,
    /// Cost of a candidate; default: `metrics.cost`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost: Option<CostKind>,
    /// Window of the cost (s); default: `metrics.cost_window`.
    #[serde(
        default,
        deserialize_with = "exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub cost_window: Option<[NonNegative; 2]>,
    /// The scenario's gains are member 0 of the initial population.
    #[serde(default = "yes")]
    pub include_scenario_gains: bool,
    /// `[lower, upper]` per gain; defaults in docs/scenario.md.
    #[serde(default, deserialize_with = "exact_values")]
    pub bounds: std::collections::BTreeMap<String, [Positive; 2]>,
    /// `online` only: `live` or `lookahead`.
    #[serde(default)]
    pub strategy: StrategyKind,
    /// `live`: each candidate's turn (s).
    #[serde(default = "default_window")]
    pub window: Positive,
    /// `lookahead`: time between updates (s).
    #[serde(default = "default_period")]
    pub period: Positive,
    /// `lookahead`: length of every rollout (s).
    #[serde(default = "default_horizon")]
    pub horizon: Positive,
    /// `lookahead`: what the rollouts simulate: `estimated` (the robot, the known limits and
    /// the lumped-uncertainty estimate), `nominal` (without it) or `oracle` (the true plant;
    /// for study only).
    #[serde(default)]
    pub model: ModelKind,
    /// `lookahead`, `model = "estimated"`: memory of the uncertainty estimate (s).
    #[serde(default = "default_memory")]
    pub memory: Positive,
    /// `lookahead`: the rollout model's masses and inertias times this (a deliberately wrong
    /// model; 1 = the scenario's robot).
    #[serde(default = "default_one")]
    pub model_mass_scale: Positive,
    /// `online`: `scenario` (the controller's gains) or `random` (uniform in the bounds).
    #[serde(default)]
    pub start: StartKind,
    /// `online`: a challenger must beat the incumbent by this fraction.
    #[serde(default = "default_margin")]
    pub margin: Fraction,
    /// `online`: part of the initial population drawn around the start gains.
    #[serde(default = "default_half_share")]
    pub local: Share,
    /// `online`: spread of those draws (log units).
    #[serde(default = "default_spread")]
    pub spread: NonNegative,
    /// `online`: rollouts and windows are scored over `[score_from × length, length)`.
    #[serde(default = "default_score_from")]
    pub score_from: Fraction,
    /// `online`: rest after this long without a switch (s); `0` = never rest.
    #[serde(default = "default_idle_after")]
    pub idle_after: NonNegative,
    /// `online`: resume when the measured cost exceeds this factor times its settled level;
    /// `0` = never.
    #[serde(default = "default_rearm")]
    pub rearm: FactorOrZero,
    /// `online`: length of the windows the real loop's cost is measured over (s); default 0.5
    /// (`live`: 0.2 of the incumbent's scored samples).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub watch_window: Option<Positive>,
    /// `lookahead`: no switch while the model predicts the incumbent worse than this factor
    /// times its last measured cost.
    #[serde(default = "default_trust")]
    pub trust: Factor,
    /// `live`: stop a challenger whose error exceeds this factor times the incumbent's.
    #[serde(default = "default_guard")]
    pub guard: AtLeastOne,
    /// `online`: stop tuning for good after this many updates (look-ahead) or generations
    /// (live).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub updates: Option<u64>,
    /// `online`: stop tuning for good at this time (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<NonNegative>,
}

defaults! {
    default_algorithm: Algorithm = Algorithm::Jaya;
    default_window: Positive = Positive(sbfc::autotune::OnlineStrategy::DEFAULT_WINDOW);
    default_period: Positive = Positive(sbfc::autotune::OnlineStrategy::DEFAULT_PERIOD);
    default_horizon: Positive = Positive(sbfc::autotune::OnlineStrategy::DEFAULT_HORIZON);
    default_memory: Positive = Positive(sbfc::autotune::RolloutModel::DEFAULT_MEMORY);
    default_one: Positive = Positive(1.0);
    default_margin: Fraction = Fraction(0.05);
    default_half_share: Share = Share(0.5);
    default_spread: NonNegative = NonNegative(0.5);
    default_score_from: Fraction = Fraction(0.6);
    default_idle_after: NonNegative = NonNegative(2.0);
    default_rearm: FactorOrZero = FactorOrZero(2.0);
    default_trust: Factor = Factor(10.0);
    default_guard: AtLeastOne = AtLeastOne(1.2);
}

impl Default for TuneSection {
    fn default() -> Self {
        toml::from_str("").expect("every key has a default")
    }
}

#[cfg(test)]
mod tests {
    use crate::{ControllerKind, Scenario};

    /// Issue 15, item 6: docs/scenario.md gives every `[controller]` key a default, so the
    /// section itself is optional.
    #[test]
    fn a_scenario_without_a_controller_section_runs_sbfc_with_the_papers_gains() {
        let text = "[robot]\npreset = \"cdc2024\"\n[reference]\nkind = \"cdc2024\"\n";
        let s = Scenario::from_toml(text, "minimal.toml").expect("valid without [controller]");
        let c = &s.file().controller;
        assert_eq!(c.kind, ControllerKind::Sbfc);
        let paper = Scenario::from_toml(
            &format!("{text}[controller]\n"),
            "with_empty_controller.toml",
        )
        .unwrap();
        assert_eq!(s.to_toml(), paper.to_toml());
    }
}
