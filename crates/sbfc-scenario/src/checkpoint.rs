//! `tune_state.json`: a tuning checkpoint, enough to continue exactly where a tuning stopped
//! (`sbfc tune --resume`), and the checks it must pass before it is trusted: the version that
//! wrote it, a hash of its content (an edited checkpoint would not resume bit-identically), and
//! then the executor's checks of the state itself (docs/tuning.md, "Resume").

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use sbfc::tune::{AlgorithmState, Checkpoint, TuneResult};

use crate::limits::{MAX_DATA_BYTES, read_text};
use crate::{Scenario, ScenarioError, VERSION};

/// What `tune_state.json` holds.
#[derive(Debug, Serialize, Deserialize)]
pub struct TuneState {
    pub sbfc_version: String,
    /// The scenario file the tuning started from (for relative paths and messages).
    pub scenario_file: PathBuf,
    /// The resolved scenario (TOML, every default filled in): resuming does not depend on the
    /// file having stayed the same.
    pub scenario: String,
    pub checkpoint: Checkpoint<AlgorithmState>,
    /// `fnv1a64:` and the hash of the fields above as sbfc writes them ([`TuneState::hash`]).
    #[serde(default)]
    pub integrity: String,
}

/// The fields the integrity hash covers, in the order written.
#[derive(Serialize)]
struct Content<'a> {
    sbfc_version: &'a str,
    scenario_file: &'a Path,
    scenario: &'a str,
    checkpoint: &'a Checkpoint<AlgorithmState>,
}

impl TuneState {
    /// The checkpoint after `result`, a search of `scenario`.
    pub fn of(scenario: &Scenario, result: &TuneResult<AlgorithmState>) -> Self {
        Self::at(scenario, &result.checkpoint)
    }

    /// `checkpoint`, taken during a search of `scenario`.
    pub fn at(scenario: &Scenario, checkpoint: &Checkpoint<AlgorithmState>) -> Self {
        let mut state = Self {
            sbfc_version: VERSION.into(),
            // Absolute, so that a URDF path relative to the scenario resolves from any folder.
            scenario_file: std::fs::canonicalize(scenario.path())
                .unwrap_or_else(|_| scenario.path().to_path_buf()),
            scenario: scenario.to_toml(),
            checkpoint: checkpoint.clone(),
            integrity: String::new(),
        };
        state.integrity = state.hash();
        state
    }

    /// `fnv1a64:` and the 64-bit FNV-1a hash of the content's compact JSON, floats as their
    /// exact strings: it detects a changed number or string, not a deliberate forgery (it has
    /// no key), which is all a checkpoint needs.
    pub fn hash(&self) -> String {
        let content = Content {
            sbfc_version: &self.sbfc_version,
            scenario_file: &self.scenario_file,
            scenario: &self.scenario,
            checkpoint: &self.checkpoint,
        };
        let bytes = serde_json::to_vec(&content).expect("a checkpoint serialises");
        let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
        format!("fnv1a64:{h:016x}")
    }

    /// Reads `path` (at most [`MAX_DATA_BYTES`]) and checks it ([`TuneState::from_json`]).
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        Self::from_json(path, &read_text(path, MAX_DATA_BYTES, "tuning checkpoint")?)
    }

    /// Parses the text of `path`, refusing a checkpoint written by another version of sbfc
    /// (it may draw its random numbers or evaluate candidates differently).
    pub fn from_json(path: &Path, text: &str) -> Result<Self, ScenarioError> {
        let fail = |key: &str, message: String| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            key: key.into(),
            message,
        };
        let state: TuneState = serde_json::from_str(text)
            .map_err(|e| fail("", format!("not a tuning checkpoint: {e}")))?;
        if state.sbfc_version != VERSION {
            return Err(fail(
                "sbfc_version",
                format!(
                    "written by sbfc {}, this is sbfc {VERSION}: resume it with the version that \
                     wrote it, or start again",
                    state.sbfc_version
                ),
            ));
        }
        let hash = state.hash();
        if state.integrity != hash {
            return Err(fail(
                "integrity",
                format!(
                    "the checkpoint was changed after sbfc wrote it ({}): an edited state cannot \
                     resume bit-identically; start the tuning again (with `tune.population`, \
                     `tune.bounds` or the gains changed in the scenario instead)",
                    if state.integrity.is_empty() {
                        "it has no integrity hash".to_string()
                    } else {
                        format!("it says {}, its content hashes to {hash}", state.integrity)
                    }
                ),
            ));
        }
        Ok(state)
    }

    /// The scenario the tuning ran, validated again.
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        Scenario::parse(&self.scenario_file, &self.scenario, &[])
    }
}
