//! The fuzz targets: what each input format's reader must do with any bytes — a clear error
//! (non-empty, naming the file) or a valid result that the rest of sbfc can use without
//! panicking. A target returns `Err` for a broken promise that is not a panic; a panic is
//! caught by the engine.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use sbfc::dynamics::Manipulator;
use sbfc::dynamics::urdf::{ChainOptions, SerialChain};
use sbfc_scenario::checkpoint::TuneState;
use sbfc_scenario::states::{evaluate, parse_states};
use sbfc_scenario::{Robot, Scenario, ScenarioError, SearchOptions};

/// Simulated time of the short run a valid scenario gets (s): a few steps, to reach the loop.
const RUN: f64 = 1e-3;

/// What a target made of an input that kept its promises.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Not UTF-8: the CLI reads its files as text and stops there.
    NotText,
    /// A clear error: its message.
    Rejected(String),
    /// A valid result, used without a panic.
    Valid,
}

/// One fuzz target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// A scenario file, then `--set` overrides: the parts of the input split at NUL bytes.
    /// A valid scenario is written back (`to_toml`), read again, and run for [`RUN`] s.
    Scenario,
    /// URDF text: the chain builder, then M, RNEA and ABA at two states. A header
    /// `<!-- lock NAME=VALUE ... -->` (taken off before parsing) locks joints.
    Urdf,
    /// A `dynamics --states` file for a robot named on its first line (`cdc2024`, `ur5`,
    /// `mixed`; `cdc2024` if none), evaluated: accepted states have finite dynamics.
    States,
    /// `tune_state.json`: read, its scenario validated, and resumed for one generation on
    /// episodes of [`RUN`] s; a population with a gain outside `tune.bounds` (or NaN) must be
    /// refused.
    TuneState,
}

impl Target {
    pub const ALL: [Target; 4] = [
        Target::Scenario,
        Target::Urdf,
        Target::States,
        Target::TuneState,
    ];

    /// Its name (the corpus folder, the `sbfc-fuzz` argument).
    pub fn name(self) -> &'static str {
        match self {
            Target::Scenario => "scenario",
            Target::Urdf => "urdf",
            Target::States => "states",
            Target::TuneState => "tune_state",
        }
    }

    /// The target named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Runs the target on one input: `Err` for a promise broken without a panic.
    pub fn run(self, data: &[u8]) -> Result<Verdict, String> {
        let Ok(text) = std::str::from_utf8(data) else {
            return Ok(Verdict::NotText);
        };
        match self {
            Target::Scenario => scenario(text),
            Target::Urdf => urdf(text),
            Target::States => states(text),
            Target::TuneState => tune_state(text),
        }
    }

    /// Tokens the mutator inserts: this format's keys, tags and telling values.
    pub fn dictionary(self) -> &'static [&'static str] {
        match self {
            Target::Scenario => SCENARIO_TOKENS,
            Target::Urdf => URDF_TOKENS,
            Target::States => STATES_TOKENS,
            Target::TuneState => STATES_TOKENS,
        }
    }
}

/// Where a fuzzed scenario claims to be: beside the real ones, so that
/// `urdf = "../fixtures/urdf/…"` resolves as in `scenarios/*.toml`.
fn scenario_path() -> PathBuf {
    crate::repository().join("scenarios/fuzz.toml")
}

/// A broken promise of an error: it must say something, and name the file.
fn clear(e: &ScenarioError, path: &Path) -> Result<Verdict, String> {
    let shown = e.to_string();
    if e.message.trim().is_empty() || !shown.starts_with(&path.display().to_string()) {
        return Err(format!("unclear error: {shown:?}"));
    }
    Ok(Verdict::Rejected(shown))
}

fn scenario(text: &str) -> Result<Verdict, String> {
    let path = scenario_path();
    let mut parts = text.split('\0');
    let file = parts.next().unwrap_or_default();
    let overrides: Vec<String> = parts.map(str::to_string).collect();
    let s = match Scenario::parse(&path, file, &overrides) {
        Ok(s) => s,
        Err(e) => return clear(&e, &path),
    };
    // What summary.json and tune_state.json record must read back as the same scenario.
    let written = s.to_toml();
    let again = Scenario::parse(&path, &written, &[])
        .map_err(|e| format!("the resolved scenario does not read back: {e}\n{written}"))?;
    if again.to_toml() != written {
        return Err(format!(
            "the resolved scenario changes when read back:\n{written}\n---\n{}",
            again.to_toml()
        ));
    }
    short_run(s)
}

/// Runs `s` for [`RUN`] s if it allows that duration (its phases may not).
fn short_run(mut s: Scenario) -> Result<Verdict, String> {
    if s.set_duration(RUN.min(s.file().simulation.duration.0))
        .is_ok()
    {
        // Divergence and other run errors are results; only a panic breaks the promise.
        let _ = s.run();
    }
    Ok(Verdict::Valid)
}

fn urdf(text: &str) -> Result<Verdict, String> {
    let mut options = ChainOptions::default();
    let mut text = text;
    if let Some(rest) = text.strip_prefix("<!-- lock ")
        && let Some((locks, urdf)) = rest.split_once("-->")
    {
        // The header is not URDF: an XML declaration must come first.
        text = urdf.trim_start();
        for lock in locks.split_whitespace() {
            let (name, value) = lock.split_once('=').unwrap_or((lock, "0"));
            let value = value.parse().unwrap_or(0.0);
            options.locked_joints.push((name.to_string(), value));
        }
    }
    let chain = match SerialChain::from_urdf_str(text, &options) {
        Ok(chain) => chain,
        Err(e) if e.to_string().trim().is_empty() => return Err("empty URDF error".into()),
        Err(e) => return Ok(Verdict::Rejected(e.to_string())),
    };
    dynamics_at_two_states(&chain);
    Ok(Verdict::Valid)
}

/// M, C q̇ + G, RNEA and ABA of `robot` at rest at 0 and moving at its joints' mid-range.
fn dynamics_at_two_states<M: Manipulator>(robot: &M) {
    let n = robot.dof();
    let mut ws = robot.workspace();
    let mut m = vec![0.0; n * n];
    let mut out = vec![0.0; n];
    let mid: Vec<f64> = robot
        .joints()
        .iter()
        .map(|j| {
            let (l, u) = j.sample_range();
            0.5 * (l + u)
        })
        .collect();
    for (q, qd) in [(vec![0.0; n], vec![0.0; n]), (mid, vec![1.0; n])] {
        robot.mass_matrix(&mut ws, &q, &mut m);
        robot.nonlinear_effects(&mut ws, &q, &qd, &mut out);
        robot.inverse_dynamics(&mut ws, &q, &qd, &qd, &mut out);
        robot.forward_dynamics(&mut ws, &q, &qd, &qd, &mut out);
    }
}

/// The robots a states file is checked against, built once.
fn robots() -> &'static [(&'static str, Robot)] {
    static ROBOTS: OnceLock<Vec<(&'static str, Robot)>> = OnceLock::new();
    ROBOTS.get_or_init(|| {
        let repo = crate::repository();
        let from = |file: &str| {
            Scenario::from_file(repo.join(file))
                .expect("a committed scenario")
                .setup()
                .robot
                .clone()
        };
        // As fixtures/pinocchio/mixed.json has it.
        let options = ChainOptions {
            gravity: [0.3, -1.0, -9.7],
            locked_joints: vec![("wrist_lock".into(), 0.6)],
        };
        let mixed = SerialChain::from_urdf_str(
            &std::fs::read_to_string(repo.join("fixtures/urdf/mixed.urdf")).expect("a fixture"),
            &options,
        )
        .expect("a fixture");
        vec![
            ("cdc2024", from("scenarios/cdc2024.toml")),
            ("ur5", from("scenarios/ur5_faults.toml")),
            ("mixed", Robot::Chain(mixed)),
        ]
    })
}

fn states(text: &str) -> Result<Verdict, String> {
    let (name, json) = text.split_once('\n').unwrap_or(("", text));
    let robots = robots();
    let (json, robot) = match robots.iter().find(|(n, _)| *n == name.trim()) {
        Some((_, robot)) => (json, robot),
        None => (text, &robots[0].1),
    };
    let path = Path::new("states.json");
    match parse_states(path, json, robot) {
        Ok(states) => match evaluate(path, robot, &states) {
            // `dynamics` writes JSON, which has no NaN or infinity: a state whose results are
            // not finite must be an error, not `null` in the output.
            Ok(out) => {
                let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
                let all_finite = out.iter().all(|d| {
                    d.m.iter().all(|row| finite(row))
                        && [&d.nle, &d.g, &d.rnea, &d.aba]
                            .into_iter()
                            .all(|v| finite(v))
                });
                if !all_finite {
                    return Err("a state whose dynamics are not finite was accepted".into());
                }
                Ok(Verdict::Valid)
            }
            Err(e) => clear(&e, path),
        },
        Err(e) => clear(&e, path),
    }
}

fn tune_state(text: &str) -> Result<Verdict, String> {
    let path = Path::new("out/tune_state.json");
    // The integrity hash refuses almost every mutation; once the input has had its errors
    // checked as it is, it is re-stamped so that the mutation reaches the checks behind the hash.
    let restamped = serde_json::from_str::<TuneState>(text)
        .ok()
        .and_then(|mut s| {
            s.integrity = s.hash();
            serde_json::to_string(&s).ok()
        });
    let text = match &restamped {
        Some(restamped) => {
            if let Err(e) = TuneState::from_json(path, text) {
                clear(&e, path)?;
            }
            restamped.as_str()
        }
        None => text,
    };
    let state = match TuneState::from_json(path, text) {
        Ok(state) => state,
        Err(e) => return clear(&e, path),
    };
    let mut scenario = match state.scenario() {
        Ok(s) => s,
        Err(e) => return clear(&e, &state.scenario_file),
    };
    let cp = state.checkpoint;
    // Resume for one more generation of tiny episodes, unless the checkpoint asks for more
    // work than a fuzz input may take (the population is checked by the executor).
    if scenario.setup().tune.online.is_some()
        || cp.population.len() > 64
        || scenario.set_tune_episode(RUN, (0.0, RUN)).is_err()
        || scenario
            .set_generations(cp.generation.saturating_add(1))
            .is_err()
    {
        return Ok(Verdict::Valid);
    }
    // A checkpoint must not be trusted with gains the tuning could never have drawn.
    let boxes = scenario.setup().tune.boxes();
    let untrusted = cp
        .population
        .positions()
        .chunks(boxes.len().max(1))
        .any(|x| {
            x.iter()
                .zip(&boxes)
                .any(|(v, (lo, hi))| !(lo <= v && v <= hi))
        });
    let options = SearchOptions {
        threads: Some(1),
        checkpoint: Some(cp),
        ..SearchOptions::default()
    };
    // A mismatch between the checkpoint and its scenario is an error, not a panic.
    match scenario.search(options, &mut |_| {}) {
        Ok(_) if untrusted => Err(
            "resumed a checkpoint whose population has a gain that is not finite or outside \
             tune.bounds"
                .into(),
        ),
        Ok(_) => Ok(Verdict::Valid),
        Err(e) => Ok(Verdict::Rejected(e.to_string())),
    }
}

const SCENARIO_TOKENS: &[&str] = &[
    "\n[robot]\n",
    "\n[actuators]\n",
    "\n[[faults]]\n",
    "\n[reference]\n",
    "\n[disturbance]\n",
    "\n[initial]\n",
    "\n[controller]\n",
    "\n[controller.gains]\n",
    "\n[simulation]\n",
    "\n[[phases]]\n",
    "\n[metrics]\n",
    "\n[output]\n",
    "\n[tune]\n",
    "\n[tune.bounds]\n",
    "\0",
    "\0controller.gains.delta1=",
    "\0simulation.duration=",
    "\0faults[0].start=",
    "\0reference.omega=",
    "\0robot.locked_joints=",
    "\0tune.mode=\"online\"",
    "\0metrics.cost_window=",
    "preset = \"cdc2024\"\n",
    "preset = \"humaloja2021\"\n",
    "urdf = \"../fixtures/urdf/ur5_robot.urdf\"\n",
    "urdf = \"../fixtures/urdf/panda.urdf\"\n",
    "urdf = \"../fixtures/urdf/mixed.urdf\"\n",
    "urdf = \"missing.urdf\"\n",
    "locked_joints = { panda_finger_joint1 = 0.0 }\n",
    "joint = ",
    "start = ",
    "end = ",
    "duration = ",
    "dt = ",
    "epsilon_max = ",
    "gamma = ",
    "t_sat = ",
    "omega = ",
    "amplitude = ",
    "offset = ",
    "phase = ",
    "kind = ",
    "i_min = ",
    "phi_hat0 = ",
    "cost_window = ",
    "decimate = ",
    "population = ",
    "generations = ",
    "evaluations = ",
    "episode = ",
    "mode = \"online\"\n",
    "strategy = \"live\"\n",
    "algorithm = \"tlbo\"\n",
    "algorithm = \"samp-jaya\"\n",
    "controller.kind = \"su2020\"",
    "\"auto\"",
    "\"pi/4\"",
    "\"1/(4pi)\"",
    "\"sinusoid\"",
    "\"friction\"",
    "\"acceleration\"",
    "\"shoulder_lift_joint\"",
    "= 0\n",
    "= 0.0\n",
    "= -1\n",
    "= 1e-300\n",
    "= 1e300\n",
    "= 1e999\n",
    "= nan\n",
    "= inf\n",
    "= -inf\n",
    "= 18446744073709551615\n",
    "= 9223372036854775807\n",
    "= \"\"\n",
    "= []\n",
    "= [0.0, 1.0]\n",
    "= [0.1, 0.5, -99]\n",
    "= {}\n",
    "[",
    "]",
    "[[",
    "]]",
    "\"",
    "'''",
    "=",
    ".",
    ",",
    "#",
    "\n",
];

const URDF_TOKENS: &[&str] = &[
    "<robot name=\"r\">",
    "</robot>",
    "<link name=\"a\"/>",
    "<link name=\"b\">",
    "</link>",
    "<inertial>",
    "</inertial>",
    "<mass value=\"1\"/>",
    "<mass value=\"1e300\"/>",
    "<mass value=\"-1\"/>",
    "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>",
    "<inertia ixx=\"0\" ixy=\"5\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>",
    "<origin xyz=\"0 0 1\" rpy=\"0 1.57 0\"/>",
    "<origin xyz=\"nan 0 0\"/>",
    "<joint name=\"j\" type=\"revolute\">",
    "<joint name=\"k\" type=\"prismatic\">",
    "<joint name=\"f\" type=\"fixed\">",
    "<joint name=\"c\" type=\"continuous\">",
    "type=\"floating\"",
    "type=\"planar\"",
    "</joint>",
    "<parent link=\"a\"/>",
    "<child link=\"b\"/>",
    "<axis xyz=\"0 0 1\"/>",
    "<axis xyz=\"0 0 0\"/>",
    "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>",
    "<limit lower=\"1\" upper=\"-1\" effort=\"0\" velocity=\"1\"/>",
    "<mimic joint=\"j\" multiplier=\"2\"/>",
    "<dynamics damping=\"1\"/>",
    "<!-- lock j=0.5 -->\n",
    "<!-- lock shoulder_pan_joint=1e300 -->\n",
    "name=\"",
    "link=\"",
    "value=\"",
    "\"",
    "<",
    ">",
    "/>",
    "</",
    "&amp;",
    "<![CDATA[",
    "<?xml version=\"1.0\"?>",
    " ",
    "0",
    "-",
    "1e999",
    "nan",
    "inf",
];

const STATES_TOKENS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "\"q\"",
    "\"qd\"",
    "\"qdd\"",
    "\"tau\"",
    "\"states\"",
    "[0.0, 0.0]",
    "[]",
    "null",
    "true",
    "0",
    "-1",
    "1e308",
    "1e999",
    "-1e308",
    "5e-324",
    "18446744073709551616",
    "\"nan\"",
    "\"sbfc_version\"",
    "\"0.1.0\"",
    "\"scenario\"",
    "\"scenario_file\"",
    "\"checkpoint\"",
    "\"population\"",
    "\"generation\"",
    "\"evaluations\"",
    "\"history\"",
    "\"rng\"",
    "\"algorithm\"",
    "\"jaya\"",
    "\"tlbo\"",
    "\"samp-jaya\"",
    "\\n",
    "\\\"",
    "cdc2024\n",
    "ur5\n",
    "mixed\n",
];
