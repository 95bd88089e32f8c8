//! Scenario files: TOML text → [`Scenario`] (every key known, every number checked while it is
//! read, with its line) → [`Setup`] (the library's trusted objects, cross-field checks done).
//!
//! `docs/scenario.md` lists every key with its unit, default and allowed range.

pub mod values;

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::control::{
    Adaptation, ComputedTorque, ComputedTorqueGains, Controller, Gains, Humaloja2021,
    Humaloja2021Gains, Humaloja2021Options, PdGravity, PdGravityGains, Sbfc, SbfcGains, Su2020,
    Su2020Gains, Tunable, gain_array,
};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{ChainOptions, Manipulator, SerialChain, TwoLink};
use sbfc::reference::{Omega, Reference, Sinusoid};
use sbfc::sim::metrics::{Band, CostKind, Phase};
use sbfc::sim::{StateBound, Task};

use values::{
    AtLeastOne, AutoOr, Factor, FactorOrZero, FaultLevel, Finite, Fraction, GravityValue, JointRef,
    NonNegative, OmegaValue, PerJoint, Positive, Share,
};

/// A scenario as written, with every default filled in (this is what `summary.json` records).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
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
    pub controller: ControllerSection,
    #[serde(default)]
    pub simulation: SimulationSection,
    #[serde(default)]
    pub phases: Vec<PhaseSection>,
    #[serde(default)]
    pub metrics: MetricsSection,
    #[serde(default)]
    pub output: OutputSection,
    #[serde(default)]
    pub tune: TuneSection,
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masses: Option<[Positive; 2]>,
    /// Link lengths (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lengths: Option<[Positive; 2]>,
    /// Joint-to-centre-of-mass distances (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<[NonNegative; 2]>,
    /// Link inertias about the centres of mass (kg·m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertias: Option<[NonNegative; 2]>,
    /// Gravitational acceleration (m/s²): a magnitude downwards (−y for the presets, −z for
    /// URDF robots) or, for URDF robots, a vector in the root link's frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<GravityValue>,
}

/// `[actuators]`: torque bounds, one value for all joints or one per joint (N·m). Defaults:
/// ±80 N·m for the presets, ± the URDF effort limits for URDF robots (SPEC §2); the resolved
/// scenario records the bounds in use.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSection {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<PerJoint>,
}

/// Default torque bound of the presets (N·m, SPEC §2).
const PRESET_TORQUE_BOUND: f64 = 80.0;

/// `[[faults]]`: one fault event on one joint (SPEC §2).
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

/// `[reference]`: `kind = "cdc2024"` (eq. 30007) or `"sinusoid"` (per joint).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSection {
    pub kind: String,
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
}

fn default_omega() -> OmegaValue {
    OmegaValue(Omega::PiOver4)
}

/// `[disturbance]`: `kind = "none" | "cdc2024" | "friction"` and where it enters.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSection {
    #[serde(default = "default_none")]
    pub kind: String,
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
}

fn default_none() -> String {
    "none".into()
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
    /// `sbfc`.
    #[serde(default = "default_sbfc")]
    pub kind: String,
    /// `I_min` of eq. 2/24 (smallest eigenvalue of `M⁻¹`): `"auto"` or a number.
    #[serde(default = "auto")]
    pub i_min: AutoOr,
    /// `φ̂1(0), φ̂2(0)`, both > 0 (Lemma 1).
    #[serde(default = "default_phi_hat0")]
    pub phi_hat0: [Positive; 2],
    /// `euler` (default) or `exact` update of the adaptive laws.
    #[serde(default)]
    pub adaptation: Adaptation,
    /// SBFC gains; default: the paper's.
    #[serde(default = "paper_gains")]
    pub gains: GainsSection,
    /// Gains of the baselines (SPEC §9), each with its defaults.
    #[serde(default)]
    pub humaloja2021: Humaloja2021Gains,
    #[serde(default)]
    pub su2020: Su2020Gains,
    #[serde(default)]
    pub computed_torque: ComputedTorqueGains,
    #[serde(default)]
    pub pd_gravity: PdGravityGains,
}

fn paper_gains() -> GainsSection {
    let g = SbfcGains::CDC2024;
    GainsSection {
        delta1: Positive(g.delta1),
        delta2: Positive(g.delta2),
        zeta1: Positive(g.zeta1),
        zeta2: Positive(g.zeta2),
        sigma1: Positive(g.sigma1),
        sigma2: Positive(g.sigma2),
        k1: Positive(g.k1),
        k2: Positive(g.k2),
    }
}

/// The controller kinds a scenario can name.
pub const CONTROLLER_KINDS: [&str; 5] = [
    "sbfc",
    "humaloja2021",
    "su2020",
    "computed_torque",
    "pd_gravity",
];

/// Default tuning bounds `(name, lower, upper)` of a controller kind.
pub fn default_bounds(kind: &str) -> &'static [(&'static str, f64, f64)] {
    match kind {
        "humaloja2021" => &Humaloja2021Gains::BOUNDS,
        "su2020" => &Su2020Gains::BOUNDS,
        "computed_torque" => &ComputedTorqueGains::BOUNDS,
        "pd_gravity" => &PdGravityGains::BOUNDS,
        _ => &SBFC_BOUNDS,
    }
}

fn default_sbfc() -> String {
    "sbfc".into()
}
fn auto() -> AutoOr {
    AutoOr::Auto
}
fn default_phi_hat0() -> [Positive; 2] {
    [Positive(0.1), Positive(0.1)]
}

/// `[controller.gains]`: the eight SBFC gains, all > 0.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSection {
    pub delta1: Positive,
    pub delta2: Positive,
    pub zeta1: Positive,
    pub zeta2: Positive,
    pub sigma1: Positive,
    pub sigma2: Positive,
    pub k1: Positive,
    pub k2: Positive,
}

impl GainsSection {
    pub fn gains(&self) -> SbfcGains {
        SbfcGains {
            delta1: self.delta1.0,
            delta2: self.delta2.0,
            zeta1: self.zeta1.0,
            zeta2: self.zeta2.0,
            sigma1: self.sigma1.0,
            sigma2: self.sigma2.0,
            k1: self.k1.0,
            k2: self.k2.0,
        }
    }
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

fn default_dt() -> Positive {
    Positive(1e-4)
}
fn default_duration() -> NonNegative {
    NonNegative(30.0)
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_window: Option<[NonNegative; 2]>,
    /// Settling band: `"auto"` (relative, SPEC §7) or an absolute band (rad).
    #[serde(default = "auto")]
    pub band: AutoOr,
    /// Relative band: fraction of `e_peak − e_ss` and floor (rad).
    #[serde(default = "default_fraction")]
    pub band_fraction: NonNegative,
    #[serde(default = "default_floor")]
    pub band_floor: NonNegative,
}

fn default_fraction() -> NonNegative {
    NonNegative(0.02)
}
fn default_floor() -> NonNegative {
    NonNegative(1e-4)
}

impl Default for MetricsSection {
    fn default() -> Self {
        Self {
            cost: CostKind::Rms,
            cost_window: None,
            band: AutoOr::Auto,
            band_fraction: default_fraction(),
            band_floor: default_floor(),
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

/// `[tune]`: automatic tuning of the controller's gains (SPEC §8).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TuneSection {
    /// `episodic` (offline: one closed-loop episode per candidate) or `online`.
    #[serde(default = "default_mode")]
    pub mode: String,
    /// `jaya`, `samp-jaya` or `tlbo`.
    #[serde(default = "default_algorithm")]
    pub algorithm: String,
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_window: Option<[NonNegative; 2]>,
    /// The scenario's gains are member 0 of the initial population.
    #[serde(default = "yes")]
    pub include_scenario_gains: bool,
    /// `[lower, upper]` per gain; defaults in docs/scenario.md.
    #[serde(default)]
    pub bounds: std::collections::BTreeMap<String, [Positive; 2]>,
    /// `online` only: `live` or `lookahead`.
    #[serde(default = "default_strategy")]
    pub strategy: String,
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
    #[serde(default = "default_model")]
    pub model: String,
    /// `lookahead`, `model = "estimated"`: memory of the uncertainty estimate (s).
    #[serde(default = "default_memory")]
    pub memory: Positive,
    /// `lookahead`: the rollout model's masses and inertias times this (a deliberately wrong
    /// model; 1 = the scenario's robot).
    #[serde(default = "default_one")]
    pub model_mass_scale: Positive,
    /// `online`: `scenario` (the controller's gains) or `random` (uniform in the bounds).
    #[serde(default = "default_start")]
    pub start: String,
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

fn default_mode() -> String {
    "episodic".into()
}
fn default_algorithm() -> String {
    "jaya".into()
}
fn default_strategy() -> String {
    "lookahead".into()
}
fn default_window() -> Positive {
    Positive(sbfc::autotune::OnlineStrategy::DEFAULT_WINDOW)
}
fn default_period() -> Positive {
    Positive(sbfc::autotune::OnlineStrategy::DEFAULT_PERIOD)
}
fn default_horizon() -> Positive {
    Positive(sbfc::autotune::OnlineStrategy::DEFAULT_HORIZON)
}
fn default_model() -> String {
    "estimated".into()
}
fn default_memory() -> Positive {
    Positive(sbfc::autotune::RolloutModel::DEFAULT_MEMORY)
}
fn default_one() -> Positive {
    Positive(1.0)
}
fn default_start() -> String {
    "scenario".into()
}
fn default_margin() -> Fraction {
    Fraction(0.05)
}
fn default_half_share() -> Share {
    Share(0.5)
}
fn default_spread() -> NonNegative {
    NonNegative(0.5)
}
fn default_score_from() -> Fraction {
    Fraction(0.6)
}
fn default_idle_after() -> NonNegative {
    NonNegative(2.0)
}
fn default_rearm() -> FactorOrZero {
    FactorOrZero(2.0)
}
fn default_trust() -> Factor {
    Factor(10.0)
}
fn default_guard() -> AtLeastOne {
    AtLeastOne(1.2)
}

impl Default for TuneSection {
    fn default() -> Self {
        toml::from_str("").expect("every key has a default")
    }
}

/// Default tuning bounds of the SBFC gains: positive (Remark 3), wide, and such that forward
/// Euler keeps φ̂ > 0 at 10 kHz (`k σ Ts ≤ 0.02`).
pub const SBFC_BOUNDS: [(&str, f64, f64); 8] = [
    ("delta1", 1.0, 200.0),
    ("delta2", 1.0, 200.0),
    ("zeta1", 0.01, 10.0),
    ("zeta2", 0.01, 10.0),
    ("sigma1", 0.1, 20.0),
    ("sigma2", 0.1, 20.0),
    ("k1", 0.1, 10.0),
    ("k2", 0.1, 10.0),
];

/// A validated `[tune]` section.
#[derive(Clone, Debug)]
pub struct TuneSetup {
    /// `Some` in online mode: how to tune while the loop runs.
    pub online: Option<OnlineSetup>,
    pub algorithm: sbfc::tune::Algorithm,
    pub population: usize,
    pub generations: Option<u64>,
    pub evaluations: Option<u64>,
    pub stall: Option<u64>,
    pub target: Option<f64>,
    /// Episode length (s).
    pub episode: f64,
    pub cost: CostKind,
    pub cost_window: (f64, f64),
    pub include_start: bool,
    /// `(name, lower, upper)` per gain, in the controller's order.
    pub bounds: Vec<(String, f64, f64)>,
}

/// Online tuning: the library's settings, and the rollout model's mass factor.
#[derive(Clone, Debug)]
pub struct OnlineSetup {
    pub settings: sbfc::autotune::OnlineSettings,
    /// The look-ahead model's masses and inertias times this (1: the scenario's robot).
    pub model_mass_scale: f64,
}

/// An error in a scenario: the file, the line if known, the key and what was expected.
#[derive(Debug)]
pub struct ScenarioError {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub key: String,
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": `{}`: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for ScenarioError {}

/// A validated scenario: the library's objects, ready to run.
#[derive(Clone, Debug)]
pub struct Setup {
    /// Where the scenario came from.
    pub file: PathBuf,
    /// The scenario with every default filled in.
    pub scenario: Scenario,
    pub robot: Robot,
    pub actuators: Actuators,
    pub disturbance: Disturbance,
    pub entry: Entry,
    pub task: Task,
    pub controller: ControllerSpec,
    /// The `I_min⁻¹` in use and whether it was computed (`auto`).
    pub i_min_inv: f64,
    pub i_min_auto: bool,
    pub phases: Vec<Phase>,
    /// Every fault onset `(joint, start)`, by time.
    pub onsets: Vec<(usize, f64)>,
    pub cost: CostKind,
    pub cost_window: (f64, f64),
    pub band: Band,
    pub decimate: u32,
    pub plots: bool,
    pub tune: TuneSetup,
}

/// The robot models a scenario can name.
#[derive(Clone, Debug)]
pub enum Robot {
    TwoLink(TwoLink),
    /// A serial chain read from URDF.
    Chain(SerialChain),
}

impl Robot {
    pub fn dof(&self) -> usize {
        match self {
            Self::TwoLink(r) => r.dof(),
            Self::Chain(r) => r.dof(),
        }
    }

    /// The moving joints in chain order.
    pub fn joints(&self) -> &[sbfc::dynamics::Joint] {
        match self {
            Self::TwoLink(r) => r.joints(),
            Self::Chain(r) => r.joints(),
        }
    }

    pub fn joint_names(&self) -> Vec<String> {
        self.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// The `auto` bound `I_min⁻¹` (SPEC §3): closed form for the two-link arm, the trait's
    /// seeded sampling for URDF chains.
    pub fn inverse_inertia_bound(&self) -> f64 {
        match self {
            Self::TwoLink(r) => r.inverse_inertia_bound(),
            Self::Chain(r) => r.inverse_inertia_bound(),
        }
    }
}

impl Robot {
    /// Calls `v` with the concrete robot type (the simulator is generic over it).
    pub fn visit<V: RobotVisitor>(&self, v: V) -> V::Output {
        match self {
            Self::TwoLink(r) => v.visit(r),
            Self::Chain(r) => v.visit(r),
        }
    }
}

/// Reads a URDF file into a chain; the message names the file and what is wrong.
pub fn read_urdf(file: &Path, options: &ChainOptions) -> Result<SerialChain, String> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| format!("cannot read the URDF file {}: {e}", file.display()))?;
    SerialChain::from_urdf_str(&text, options).map_err(|e| format!("{}: {e}", file.display()))
}

/// Something to do with a robot of any concrete type.
pub trait RobotVisitor {
    type Output;
    fn visit<M: Manipulator + Clone>(self, robot: &M) -> Self::Output;
}

/// Something to do with a robot and a controller of any concrete types.
pub trait Visitor {
    type Output;
    fn visit<M: Manipulator + Clone, C: Tunable + Clone>(
        self,
        robot: &M,
        controller: &C,
    ) -> Self::Output;
}

/// The controllers a scenario can name. Model-based baselines are built for the concrete robot
/// type inside [`Setup::visit`] (they hold a copy of its nominal model); validation has built
/// each once already, so that cannot fail.
#[derive(Clone, Debug)]
pub enum ControllerSpec {
    Sbfc(Sbfc),
    Humaloja2021(Humaloja2021),
    Su2020(Su2020Gains),
    ComputedTorque(ComputedTorqueGains),
    PdGravity(PdGravityGains),
}

impl ControllerSpec {
    /// The SBFC gains, if this is SBFC (for the rates of eq. 45).
    pub fn sbfc_gains(&self) -> Option<SbfcGains> {
        match self {
            Self::Sbfc(c) => Some(*c.gains()),
            _ => None,
        }
    }
}

impl Setup {
    /// Calls `v` with the concrete robot and controller.
    pub fn visit<V: Visitor>(&self, v: V) -> V::Output {
        struct WithController<'a, V>(&'a ControllerSpec, V);
        impl<V: Visitor> RobotVisitor for WithController<'_, V> {
            type Output = V::Output;
            fn visit<M: Manipulator + Clone>(self, robot: &M) -> V::Output {
                const OK: &str = "validated with this robot";
                match self.0 {
                    ControllerSpec::Sbfc(c) => self.1.visit(robot, c),
                    ControllerSpec::Humaloja2021(c) => self.1.visit(robot, c),
                    ControllerSpec::Su2020(g) => self
                        .1
                        .visit(robot, &Su2020::new(robot.clone(), *g).expect(OK)),
                    ControllerSpec::ComputedTorque(g) => self
                        .1
                        .visit(robot, &ComputedTorque::new(robot.clone(), *g).expect(OK)),
                    ControllerSpec::PdGravity(g) => self
                        .1
                        .visit(robot, &PdGravity::new(robot.clone(), *g).expect(OK)),
                }
            }
        }
        self.robot.visit(WithController(&self.controller, v))
    }

    /// The same scenario with other controller gains (`x` in the order of the controller's
    /// `gain_names`); the resolved scenario records them too.
    pub fn with_gains(&self, x: &[f64]) -> Result<Setup, sbfc::Error> {
        let mut s = self.clone();
        let c = &mut s.scenario.controller;
        s.controller = match &self.controller {
            ControllerSpec::Sbfc(sbfc) => {
                let sbfc = sbfc.with_gain_vector(x)?;
                let g = sbfc.gains();
                c.gains = GainsSection {
                    delta1: Positive(g.delta1),
                    delta2: Positive(g.delta2),
                    zeta1: Positive(g.zeta1),
                    zeta2: Positive(g.zeta2),
                    sigma1: Positive(g.sigma1),
                    sigma2: Positive(g.sigma2),
                    k1: Positive(g.k1),
                    k2: Positive(g.k2),
                };
                ControllerSpec::Sbfc(sbfc)
            }
            ControllerSpec::Humaloja2021(h) => {
                let h = h.with_gain_vector(x)?;
                c.humaloja2021 = *h.gains();
                ControllerSpec::Humaloja2021(h)
            }
            ControllerSpec::Su2020(_) => {
                let g = Su2020Gains::from_array(gain_array("su2020 gains", x)?);
                g.validate()?;
                c.su2020 = g;
                ControllerSpec::Su2020(g)
            }
            ControllerSpec::ComputedTorque(_) => {
                let g = ComputedTorqueGains::from_array(gain_array("computed-torque gains", x)?);
                g.validate()?;
                c.computed_torque = g;
                ControllerSpec::ComputedTorque(g)
            }
            ControllerSpec::PdGravity(_) => {
                let g = PdGravityGains::from_array(gain_array("PD + gravity gains", x)?);
                g.validate()?;
                c.pd_gravity = g;
                ControllerSpec::PdGravity(g)
            }
        };
        Ok(s)
    }
}

/// Reads, overrides and validates a scenario file.
pub fn load(path: &Path, overrides: &[String]) -> Result<Setup, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        file: path.to_path_buf(),
        line: None,
        key: String::new(),
        message: format!("cannot read the scenario: {e}"),
    })?;
    parse(path, &text, overrides)
}

/// [`load`] on text already read from `path`.
pub fn parse(path: &Path, text: &str, overrides: &[String]) -> Result<Setup, ScenarioError> {
    let scenario = read(path, text)?;
    let setup = validate(path, text, scenario)?;
    if overrides.is_empty() {
        return Ok(setup);
    }
    // The file is valid on its own; now the overrides, then the same checks on the result.
    let mut table: toml::Table = toml::from_str(text).expect("parsed above");
    for o in overrides {
        apply_override(&mut table, o).map_err(|message| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            key: format!("--set {o}"),
            message,
        })?;
    }
    let merged = toml::to_string(&table).map_err(|e| ScenarioError {
        file: path.to_path_buf(),
        line: None,
        key: String::new(),
        message: e.to_string(),
    })?;
    // Name the override an error comes from: the one whose key the error names or quotes.
    let blame = |e: ScenarioError| {
        let culprit = overrides.iter().rev().find(|o| {
            let key = o.split('=').next().unwrap_or_default().trim();
            let leaf = key.rsplit('.').next().unwrap_or(key);
            let leaf = leaf.split('[').next().unwrap_or(leaf);
            (!e.key.is_empty() && key.starts_with(e.key.as_str()))
                || e.key.ends_with(leaf)
                || e.message.contains(&format!("`{leaf} ="))
                || e.message.contains(&format!("`{leaf}`"))
        });
        let key = match culprit {
            Some(o) if e.key.is_empty() => format!("--set {o}"),
            Some(o) => format!("--set {o}: {}", e.key),
            None if e.key.is_empty() => format!("with --set {}", overrides.join(" --set ")),
            None => format!("with --set {}: {}", overrides.join(" --set "), e.key),
        };
        ScenarioError {
            line: None,
            key,
            ..e
        }
    };
    let scenario = read(path, &merged).map_err(blame)?;
    validate(path, &merged, scenario).map_err(blame)
}

/// TOML text → [`Scenario`]; syntax errors, unknown keys and bad numbers carry their line.
fn read(path: &Path, text: &str) -> Result<Scenario, ScenarioError> {
    toml::from_str(text).map_err(|e: toml::de::Error| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let message = e.message().to_string();
        let snippet = line
            .and_then(|l| text.lines().nth(l - 1))
            .map(|s| format!(" (in `{}`)", s.trim()))
            .unwrap_or_default();
        ScenarioError {
            file: path.to_path_buf(),
            line,
            key: String::new(),
            message: format!("{message}{snippet}"),
        }
    })
}

/// `a.b.c=value` (or `a.b[2].c=value`) into the table; `value` is TOML, else a string.
fn apply_override(table: &mut toml::Table, o: &str) -> Result<(), String> {
    let (path, raw) = o
        .split_once('=')
        .ok_or_else(|| "expected KEY=VALUE, e.g. controller.gains.delta1=80".to_string())?;
    let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {}", raw.trim()))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.trim().to_string()));
    let mut parts = Vec::new();
    for part in path.trim().split('.') {
        match part.split_once('[') {
            Some((name, idx)) => {
                let idx = idx
                    .strip_suffix(']')
                    .and_then(|i| i.parse::<usize>().ok())
                    .ok_or_else(|| format!("bad index in `{part}`"))?;
                parts.push((name.to_string(), Some(idx)));
            }
            None => parts.push((part.to_string(), None)),
        }
    }
    let (last, tables) = parts.split_last().ok_or("empty key")?;
    let mut cur = table;
    for (name, idx) in tables {
        let entry = cur
            .entry(name.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let entry = match idx {
            Some(i) => entry
                .as_array_mut()
                .and_then(|a| a.get_mut(*i))
                .ok_or_else(|| format!("`{name}` has no entry [{i}]"))?,
            None => entry,
        };
        cur = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{name}` is not a table"))?;
    }
    match last.1 {
        Some(i) => {
            let arr = cur
                .get_mut(&last.0)
                .and_then(|v| v.as_array_mut())
                .ok_or_else(|| format!("`{}` is not a list", last.0))?;
            let slot = arr
                .get_mut(i)
                .ok_or_else(|| format!("`{}` has no entry [{i}]", last.0))?;
            *slot = value;
        }
        None => {
            cur.insert(last.0.clone(), value);
        }
    }
    Ok(())
}

/// The line of `key` in the TOML section `section` (`faults[1]` = the second `[[faults]]`),
/// for errors found after reading.
fn locate(text: &str, section: &str, key: &str) -> Option<usize> {
    let (name, index) = match section.split_once('[') {
        Some((n, i)) => (n, i.trim_end_matches(']').parse::<usize>().ok()?),
        None => (section, 0),
    };
    let headers = [format!("[{name}]"), format!("[[{name}]]")];
    let mut seen = 0;
    let mut inside = section.is_empty();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            inside = false;
            if headers.iter().any(|h| l.starts_with(h.as_str())) {
                inside = seen == index;
                seen += 1;
                if key.is_empty() && inside {
                    return Some(i + 1);
                }
            }
            continue;
        }
        if inside
            && let Some((k, _)) = l.split_once('=')
            && k.trim() == key
        {
            return Some(i + 1);
        }
    }
    None
}

/// Cross-field checks and construction of the library objects.
fn validate(path: &Path, text: &str, scenario: Scenario) -> Result<Setup, ScenarioError> {
    let fail = |section: &str, key: &str, message: String| ScenarioError {
        file: path.to_path_buf(),
        line: locate(text, section, key),
        key: match (section.is_empty(), key.is_empty()) {
            (true, _) => key.to_string(),
            (false, true) => section.to_string(),
            (false, false) => format!("{section}.{key}"),
        },
        message,
    };
    let s = &scenario;

    // Robot.
    let robot = validate_robot(path, &s.robot, &fail)?;
    let n = robot.dof();
    let names = robot.joint_names();

    let per_joint = |section: &str, key: &str, v: &PerJoint| {
        v.expand(n).map_err(|len| {
            fail(
                section,
                key,
                format!("has {len} entries, expected one number or {n} (one per joint)"),
            )
        })
    };

    // Actuators and faults.
    // Torque bounds: as written, else ±80 N·m (presets) or ± the URDF effort limits.
    let bound = |key: &str, v: &Option<PerJoint>, sign: f64| match v {
        Some(v) => per_joint("actuators", key, v),
        None => match &robot {
            Robot::TwoLink(_) => Ok(vec![sign * PRESET_TORQUE_BOUND; n]),
            Robot::Chain(c) => c
                .joints()
                .iter()
                .enumerate()
                .map(|(i, j)| match j.effort {
                    Some(e) if e > 0.0 => Ok(sign * e),
                    _ => Err(fail(
                        "actuators",
                        key,
                        format!(
                            "joint {} (`{}`) has no positive effort limit in the URDF to take \
                             the torque bound from: set `actuators.lower` and `actuators.upper`",
                            i + 1,
                            j.name
                        ),
                    )),
                })
                .collect(),
        },
    };
    let lower = bound("lower", &s.actuators.lower, -1.0)?;
    let upper = bound("upper", &s.actuators.upper, 1.0)?;
    let mut limits = Vec::with_capacity(n);
    for i in 0..n {
        limits.push(TorqueLimit::new(lower[i], upper[i]).map_err(|_| {
            fail(
                "actuators",
                "upper",
                format!(
                    "joint {}: expected lower < upper, got [{}, {}] N·m",
                    i + 1,
                    lower[i],
                    upper[i]
                ),
            )
        })?);
    }
    let mut events: Vec<Vec<FaultEvent>> = vec![Vec::new(); n];
    let mut onsets = Vec::new();
    for (i, f) in s.faults.iter().enumerate() {
        let section = format!("faults[{i}]");
        let joint = match &f.joint {
            JointRef::Index(j) if *j <= n => j - 1,
            JointRef::Name(name) if names.contains(name) => {
                names.iter().position(|x| x == name).unwrap()
            }
            other => {
                return Err(fail(
                    &section,
                    "joint",
                    format!("no joint {other}: expected 1..={n} or one of {names:?}"),
                ));
            }
        };
        let event = FaultEvent {
            start: f.start.0,
            end: f.end.map(|e| e.0),
            epsilon_max: f.epsilon_max.0,
            gamma: f.gamma.0,
            t_sat: f.t_sat.0,
        };
        event.validate().map_err(|e| match e {
            sbfc::Error::Invalid { field, .. } => fail(&section, field, e.to_string()),
            other => fail(&section, "", other.to_string()),
        })?;
        onsets.push((joint, event.start));
        events[joint].push(event);
    }
    onsets.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut faults = Vec::with_capacity(n);
    for (j, ev) in events.into_iter().enumerate() {
        faults.push(
            JointFaults::new(ev)
                .map_err(|e| fail("faults", "", format!("joint {}: {e}", j + 1)))?,
        );
    }
    let actuators = Actuators::new(faults, limits).expect("one entry per joint");

    // Reference.
    let r = &s.reference;
    let reference = match r.kind.as_str() {
        "cdc2024" => {
            if n != 2 {
                return Err(fail(
                    "reference",
                    "kind",
                    "cdc2024 is for two joints".into(),
                ));
            }
            for (key, v) in [
                ("offset", &r.offset),
                ("amplitude", &r.amplitude),
                ("phase", &r.phase),
            ] {
                if v.is_some() {
                    return Err(fail(
                        "reference",
                        key,
                        "is only used with kind = \"sinusoid\"".into(),
                    ));
                }
            }
            Reference::cdc2024(r.omega.0)
        }
        "sinusoid" => {
            let get = |key: &str, v: &Option<PerJoint>, default: f64| match v {
                Some(v) => per_joint("reference", key, v),
                None => Ok(vec![default; n]),
            };
            let offset = get("offset", &r.offset, 0.0)?;
            let amplitude = get("amplitude", &r.amplitude, 0.0)?;
            let phase = get("phase", &r.phase, 0.0)?;
            let joints = (0..n)
                .map(|i| Sinusoid {
                    offset: offset[i],
                    amplitude: amplitude[i],
                    omega: r.omega.0.value(),
                    phase: phase[i],
                })
                .collect();
            Reference::new(joints).map_err(|e| fail("reference", "", e.to_string()))?
        }
        other => {
            return Err(fail(
                "reference",
                "kind",
                format!("unknown kind \"{other}\", expected \"cdc2024\" or \"sinusoid\""),
            ));
        }
    };

    check_reference_limits(&robot, &reference, &fail)?;

    // Disturbance.
    let d = &s.disturbance;
    let friction_keys = [
        ("viscous", &d.viscous),
        ("coulomb", &d.coulomb),
        ("amplitude", &d.amplitude),
        ("omega", &d.omega),
    ];
    let disturbance = match d.kind.as_str() {
        "none" | "cdc2024" => {
            if let Some((key, _)) = friction_keys.iter().find(|(_, v)| v.is_some()) {
                return Err(fail(
                    "disturbance",
                    key,
                    "is only used with kind = \"friction\"".into(),
                ));
            }
            if d.kind == "none" {
                Disturbance::None
            } else if n == 2 {
                Disturbance::Cdc2024
            } else {
                return Err(fail(
                    "disturbance",
                    "kind",
                    "cdc2024 is for two joints".into(),
                ));
            }
        }
        "friction" => {
            let mut v = Vec::new();
            for (key, value) in friction_keys {
                v.push(match value {
                    Some(x) => per_joint("disturbance", key, x)?,
                    None => vec![0.0; n],
                });
            }
            let [viscous, coulomb, amplitude, omega] = <[Vec<f64>; 4]>::try_from(v).unwrap();
            Disturbance::Friction {
                viscous,
                coulomb,
                amplitude,
                omega,
            }
        }
        other => {
            return Err(fail(
                "disturbance",
                "kind",
                format!("unknown kind \"{other}\", expected \"none\", \"cdc2024\" or \"friction\""),
            ));
        }
    };

    // Initial state and task.
    let q0 = match &s.initial.q {
        Some(v) => per_joint("initial", "q", v)?,
        None => vec![0.0; n],
    };
    for (i, (q, j)) in q0.iter().zip(robot.joints()).enumerate() {
        if let Some((lo, hi)) = j.position
            && !(lo..=hi).contains(q)
        {
            return Err(fail(
                "initial",
                "q",
                format!(
                    "joint {} (`{}`): q(0) = {q} is outside the position limits [{lo}, {hi}] \
                     of the URDF",
                    i + 1,
                    j.name
                ),
            ));
        }
    }
    let qd0 = match &s.initial.qd {
        Some(v) => per_joint("initial", "qd", v)?,
        None => vec![0.0; n],
    };
    let sim = &s.simulation;
    if sim.control_every == 0 {
        return Err(fail(
            "simulation",
            "control_every",
            "expected an integer ≥ 1 (steps per control sample)".into(),
        ));
    }
    if sim.duration.0 / sim.dt.0 > 1e10 {
        return Err(fail(
            "simulation",
            "duration",
            format!(
                "duration / dt = {:e} steps is too many",
                sim.duration.0 / sim.dt.0
            ),
        ));
    }
    let task = Task {
        reference,
        q0,
        qd0,
        dt: sim.dt.0,
        duration: sim.duration.0,
        control_every: sim.control_every,
        bound: StateBound {
            q: sim.max_q.0,
            qd: sim.max_qd.0,
        },
    };

    // Controller.
    let c = &s.controller;
    let (i_min_inv, i_min_auto) = match c.i_min {
        AutoOr::Auto => (robot.inverse_inertia_bound(), true),
        AutoOr::Value(v) => (1.0 / v, false),
    };
    let ctrl_err = |e: sbfc::Error| fail("controller", "", e.to_string());
    let period = |c: &dyn PeriodCheck| {
        c.check(task.control_period())
            .map_err(|e| fail("controller", "", e.to_string()))
    };
    let controller = match (c.kind.as_str(), &robot) {
        ("sbfc", _) => {
            let sbfc = Sbfc::new(
                n,
                c.gains.gains(),
                i_min_inv,
                c.phi_hat0.map(|v| v.0),
                c.adaptation,
            )
            .map_err(ctrl_err)?;
            sbfc.check_period(task.control_period())
                .map_err(|e| fail("controller", "adaptation", e.to_string()))?;
            ControllerSpec::Sbfc(sbfc)
        }
        ("humaloja2021", Robot::TwoLink(arm)) => {
            let h = Humaloja2021::new(arm, c.humaloja2021, Humaloja2021Options::default())
                .map_err(|e| fail("controller", "humaloja2021", e.to_string()))?;
            period(&h)?;
            ControllerSpec::Humaloja2021(h)
        }
        ("humaloja2021", _) => {
            return Err(fail(
                "controller",
                "kind",
                "humaloja2021 (VDC) exists only for the planar two-link arm (a robot preset)"
                    .into(),
            ));
        }
        (kind @ ("su2020" | "computed_torque" | "pd_gravity"), robot) => {
            robot
                .visit(CheckBaseline {
                    kind,
                    section: c,
                    ts: task.control_period(),
                })
                .map_err(|e| fail("controller", kind, e.to_string()))?;
            match kind {
                "su2020" => ControllerSpec::Su2020(c.su2020),
                "computed_torque" => ControllerSpec::ComputedTorque(c.computed_torque),
                _ => ControllerSpec::PdGravity(c.pd_gravity),
            }
        }
        (other, _) => {
            return Err(fail(
                "controller",
                "kind",
                format!("unknown kind \"{other}\", expected one of {CONTROLLER_KINDS:?}"),
            ));
        }
    };

    // Phases and metrics.
    let mut phases: Vec<Phase> = Vec::new();
    for (i, p) in s.phases.iter().enumerate() {
        let section = format!("phases[{i}]");
        if p.end.0 <= p.start.0 {
            return Err(fail(
                &section,
                "end",
                format!("expected end > start = {}, got {}", p.start.0, p.end.0),
            ));
        }
        if phases.iter().any(|q| q.name == p.name) {
            return Err(fail(
                &section,
                "name",
                format!("\"{}\" is used twice", p.name),
            ));
        }
        phases.push(Phase {
            name: p.name.clone(),
            start: p.start.0,
            end: p.end.0,
        });
    }
    let m = &s.metrics;
    let cost_window = match m.cost_window {
        Some([a, b]) if b.0 > a.0 => (a.0, b.0),
        Some([a, b]) => {
            return Err(fail(
                "metrics",
                "cost_window",
                format!(
                    "expected [start, end] with end > start, got [{}, {}]",
                    a.0, b.0
                ),
            ));
        }
        None => phases
            .first()
            .map_or((0.0, task.duration), |p| (p.start, p.end)),
    };
    let band = match m.band {
        AutoOr::Auto => Band::Relative {
            fraction: m.band_fraction.0,
            floor: m.band_floor.0,
        },
        AutoOr::Value(b) => Band::Absolute(b),
    };
    if s.output.decimate == 0 {
        return Err(fail(
            "output",
            "decimate",
            "expected an integer ≥ 1 (write every n-th sample)".into(),
        ));
    }

    let tune = validate_tune(
        &s.tune,
        &cost_window,
        m.cost,
        s.seed,
        default_bounds(&c.kind),
        &fail,
    )?;

    // The resolved scenario records the torque bounds in use.
    let compact = |v: Vec<f64>| match v.as_slice() {
        [first, rest @ ..] if rest.iter().all(|x| x == first) => PerJoint::All(*first),
        _ => PerJoint::Each(v),
    };
    let (entry, decimate, plots, cost) = (d.entry, s.output.decimate, s.output.plots, m.cost);
    let mut scenario = scenario;
    scenario.actuators.lower = Some(compact(lower));
    scenario.actuators.upper = Some(compact(upper));

    Ok(Setup {
        file: path.to_path_buf(),
        tune,
        actuators,
        disturbance,
        entry,
        task,
        controller,
        i_min_inv,
        i_min_auto,
        phases,
        onsets,
        cost,
        cost_window,
        band,
        decimate,
        plots,
        robot,
        scenario,
    })
}

/// `[robot]` → the model: a preset with its overrides, or a URDF file (relative to the
/// scenario file) with its locked joints and gravity.
fn validate_robot(
    path: &Path,
    r: &RobotSection,
    fail: &dyn Fn(&str, &str, String) -> ScenarioError,
) -> Result<Robot, ScenarioError> {
    match (&r.preset, &r.urdf) {
        (Some(_), Some(_)) => Err(fail(
            "robot",
            "urdf",
            "give either `preset` or `urdf`, not both".into(),
        )),
        (None, None) => Err(fail(
            "robot",
            "",
            format!(
                "expected `preset = \"…\"` (one of {:?}) or `urdf = \"path/to/robot.urdf\"`",
                TwoLink::PRESETS
            ),
        )),
        (Some(preset), None) => {
            let mut two_link = TwoLink::preset(preset).ok_or_else(|| {
                fail(
                    "robot",
                    "preset",
                    format!(
                        "unknown preset \"{preset}\", expected one of {:?}",
                        TwoLink::PRESETS
                    ),
                )
            })?;
            if !r.locked_joints.is_empty() {
                return Err(fail(
                    "robot",
                    "locked_joints",
                    "is only used with `urdf`".into(),
                ));
            }
            let g = match r.gravity {
                Some(GravityValue::Magnitude(g)) => g,
                Some(GravityValue::Vector(_)) => {
                    return Err(fail(
                        "robot",
                        "gravity",
                        "the two-link presets move in a vertical x–y plane with gravity along \
                         −y: give its magnitude, e.g. `gravity = 9.81`"
                            .into(),
                    ));
                }
                None => two_link.gravity(),
            };
            let or = |v: Option<[Positive; 2]>, d: [f64; 2]| v.map_or(d, |v| v.map(|x| x.0));
            let or0 = |v: Option<[NonNegative; 2]>, d: [f64; 2]| v.map_or(d, |v| v.map(|x| x.0));
            two_link = TwoLink::new(
                or(r.masses, two_link.masses()),
                or(r.lengths, two_link.lengths()),
                or0(r.com, two_link.com()),
                or0(r.inertias, two_link.inertias()),
                g,
            )
            .map_err(|e| fail("robot", "", e.to_string()))?;
            Ok(Robot::TwoLink(two_link))
        }
        (None, Some(urdf)) => {
            for (key, set) in [
                ("masses", r.masses.is_some()),
                ("lengths", r.lengths.is_some()),
                ("com", r.com.is_some()),
                ("inertias", r.inertias.is_some()),
            ] {
                if set {
                    return Err(fail(
                        "robot",
                        key,
                        "is only used with `preset` (a URDF robot's links come from its file)"
                            .into(),
                    ));
                }
            }
            let options = ChainOptions {
                gravity: match r.gravity {
                    None => ChainOptions::default().gravity,
                    Some(GravityValue::Magnitude(g)) => [0.0, 0.0, -g],
                    Some(GravityValue::Vector(v)) => v,
                },
                locked_joints: r
                    .locked_joints
                    .iter()
                    .map(|(name, v)| (name.clone(), v.0))
                    .collect(),
            };
            let file = path.parent().unwrap_or_else(|| Path::new("")).join(urdf);
            let chain = read_urdf(&file, &options).map_err(|message| {
                let key = if message.contains("locked joint") {
                    "locked_joints"
                } else {
                    "urdf"
                };
                fail("robot", key, message)
            })?;
            Ok(Robot::Chain(chain))
        }
    }
}

/// The reference must stay inside the joints' position and velocity limits: the simulator
/// has no joint stops, so a reference outside them would be tracked through the robot's own
/// structure.
fn check_reference_limits(
    robot: &Robot,
    reference: &Reference,
    fail: &dyn Fn(&str, &str, String) -> ScenarioError,
) -> Result<(), ScenarioError> {
    for (i, (r, j)) in reference.joints().iter().zip(robot.joints()).enumerate() {
        let amplitude = if r.omega == 0.0 {
            0.0
        } else {
            r.amplitude.abs()
        };
        let low = if r.omega == 0.0 {
            r.offset + r.amplitude * r.phase.sin()
        } else {
            r.offset - amplitude
        };
        let high = if r.omega == 0.0 {
            low
        } else {
            r.offset + amplitude
        };
        if let Some((lo, hi)) = j.position
            && (low < lo || high > hi)
        {
            return Err(fail(
                "reference",
                "amplitude",
                format!(
                    "joint {} (`{}`): the reference spans [{low}, {high}], outside the position \
                     limits [{lo}, {hi}] of the URDF (the simulator has no joint stops): \
                     change `offset` or `amplitude`",
                    i + 1,
                    j.name
                ),
            ));
        }
        let speed = amplitude * r.omega;
        if let Some(v) = j.velocity
            && speed > v
        {
            return Err(fail(
                "reference",
                "amplitude",
                format!(
                    "joint {} (`{}`): the reference's peak velocity |amplitude|·ω = {speed} \
                     exceeds the velocity limit {v} of the URDF",
                    i + 1,
                    j.name
                ),
            ));
        }
    }
    Ok(())
}

fn validate_tune(
    t: &TuneSection,
    cost_window: &(f64, f64),
    cost: CostKind,
    seed: u64,
    defaults: &[(&str, f64, f64)],
    fail: &dyn Fn(&str, &str, String) -> ScenarioError,
) -> Result<TuneSetup, ScenarioError> {
    let online = match t.mode.as_str() {
        "episodic" => false,
        "online" => true,
        other => {
            return Err(fail(
                "tune",
                "mode",
                format!("unknown mode \"{other}\", expected \"episodic\" or \"online\""),
            ));
        }
    };
    let algorithm: sbfc::tune::Algorithm = t
        .algorithm
        .parse()
        .map_err(|e: String| fail("tune", "algorithm", e))?;
    let population = t.population.unwrap_or(20);
    if population < 2 {
        return Err(fail(
            "tune",
            "population",
            format!("expected at least 2 candidates, got {population}"),
        ));
    }
    for (key, v) in [
        ("generations", t.generations),
        ("evaluations", t.evaluations),
        ("stall", t.stall),
        ("updates", t.updates),
    ] {
        if v == Some(0) {
            return Err(fail("tune", key, "expected a budget ≥ 1".into()));
        }
    }
    let cost_window = match t.cost_window {
        Some([a, b]) if b.0 > a.0 => (a.0, b.0),
        Some([a, b]) => {
            return Err(fail(
                "tune",
                "cost_window",
                format!(
                    "expected [start, end] with end > start, got [{}, {}]",
                    a.0, b.0
                ),
            ));
        }
        None => *cost_window,
    };
    let episode = t.episode.map_or(cost_window.1, |e| e.0);
    if episode < cost_window.1 {
        return Err(fail(
            "tune",
            "episode",
            format!(
                "expected an episode of at least the cost window's end ({} s), got {episode}",
                cost_window.1
            ),
        ));
    }
    if let Some(unknown) = t
        .bounds
        .keys()
        .find(|k| !defaults.iter().any(|(n, ..)| n == k))
    {
        return Err(fail(
            "tune.bounds",
            unknown,
            format!(
                "unknown gain, expected one of {:?}",
                defaults.iter().map(|b| b.0).collect::<Vec<_>>()
            ),
        ));
    }
    let mut bounds = Vec::new();
    for &(name, lo, hi) in defaults {
        let (lo, hi) = t.bounds.get(name).map_or((lo, hi), |[a, b]| (a.0, b.0));
        if lo > hi {
            return Err(fail(
                "tune.bounds",
                name,
                format!("expected [lower, upper] with lower ≤ upper, got [{lo}, {hi}]"),
            ));
        }
        bounds.push((name.to_string(), lo, hi));
    }
    let cost = t.cost.unwrap_or(cost);
    let online = if online {
        Some(validate_online(t, algorithm, seed, cost, &bounds, fail)?)
    } else {
        None
    };
    Ok(TuneSetup {
        online,
        algorithm,
        population,
        // Without any budget: 30 generations.
        generations: t.generations.or(if t.evaluations.is_none() {
            Some(30)
        } else {
            None
        }),
        evaluations: t.evaluations,
        stall: t.stall,
        target: t.target.map(|v| v.0),
        episode,
        cost,
        cost_window,
        include_start: t.include_scenario_gains,
        bounds,
    })
}

/// The online keys of `[tune]` as the library's settings.
fn validate_online(
    t: &TuneSection,
    algorithm: sbfc::tune::Algorithm,
    seed: u64,
    cost: CostKind,
    bounds: &[(String, f64, f64)],
    fail: &dyn Fn(&str, &str, String) -> ScenarioError,
) -> Result<OnlineSetup, ScenarioError> {
    use sbfc::autotune::{OnlineSettings, OnlineStrategy, RolloutModel, Start};
    use sbfc::tune::Optimizer;
    let model = match t.model.as_str() {
        "estimated" => RolloutModel::Estimated { memory: t.memory.0 },
        "nominal" => RolloutModel::Nominal,
        "oracle" => RolloutModel::Oracle,
        other => {
            return Err(fail(
                "tune",
                "model",
                format!(
                    "unknown rollout model \"{other}\", expected \"estimated\", \"nominal\" or \"oracle\""
                ),
            ));
        }
    };
    let strategy = match t.strategy.as_str() {
        "live" => OnlineStrategy::Live { window: t.window.0 },
        "lookahead" => OnlineStrategy::Lookahead {
            period: t.period.0,
            horizon: t.horizon.0,
            model,
        },
        other => {
            return Err(fail(
                "tune",
                "strategy",
                format!("unknown strategy \"{other}\", expected \"live\" or \"lookahead\""),
            ));
        }
    };
    let start = match t.start.as_str() {
        "scenario" => Start::Base,
        "random" => Start::Random,
        other => {
            return Err(fail(
                "tune",
                "start",
                format!("unknown start \"{other}\", expected \"scenario\" or \"random\""),
            ));
        }
    };
    let mut s = OnlineSettings::new(strategy, bounds.iter().map(|b| (b.1, b.2)).collect());
    s.algorithm = algorithm;
    if let Some(p) = t.population {
        s.population = p;
    }
    if s.population < algorithm.min_population() {
        return Err(fail(
            "tune",
            "population",
            format!(
                "{algorithm} needs at least {} candidates, got {}",
                algorithm.min_population(),
                s.population
            ),
        ));
    }
    s.seed = seed;
    s.cost = cost;
    s.start = start;
    s.margin = t.margin.0;
    s.local = t.local.0;
    s.spread = t.spread.0;
    s.score_from = t.score_from.0;
    s.stall = (t.idle_after.0 > 0.0).then_some(t.idle_after.0);
    s.rearm = (t.rearm.0 > 0.0).then_some(t.rearm.0);
    if let Some(w) = t.watch_window {
        s.watch_window = w.0;
    }
    s.trust = t.trust.0;
    s.guard = t.guard.0;
    s.max_updates = t.updates;
    s.tune_until = t.until.map(|v| v.0);
    Ok(OnlineSetup {
        settings: s,
        model_mass_scale: t.model_mass_scale.0,
    })
}

/// Builds a model-based baseline for the concrete robot once, to check its gains and period.
struct CheckBaseline<'a> {
    kind: &'a str,
    section: &'a ControllerSection,
    ts: f64,
}

impl RobotVisitor for CheckBaseline<'_> {
    type Output = Result<(), sbfc::Error>;

    fn visit<M: Manipulator + Clone>(self, robot: &M) -> Self::Output {
        let c = self.section;
        match self.kind {
            "su2020" => Su2020::new(robot.clone(), c.su2020)?.check_period(self.ts),
            "computed_torque" => {
                ComputedTorque::new(robot.clone(), c.computed_torque)?.check_period(self.ts)
            }
            _ => PdGravity::new(robot.clone(), c.pd_gravity)?.check_period(self.ts),
        }
    }
}

/// `check_period` of any controller, object-safe for validation.
trait PeriodCheck {
    fn check(&self, ts: f64) -> Result<(), sbfc::Error>;
}

impl<C: Controller> PeriodCheck for C {
    fn check(&self, ts: f64) -> Result<(), sbfc::Error> {
        self.check_period(ts)
    }
}
