//! `tune_state.json`: a tuning checkpoint, enough to continue exactly where a tuning stopped
//! (`sbfc tune --resume`), and the checks it must pass before it is trusted.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use sbfc::tune::{AlgorithmState, Checkpoint, TuneResult};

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
}

impl TuneState {
    /// The checkpoint after `result`, a search of `scenario`.
    pub fn of(scenario: &Scenario, result: &TuneResult<AlgorithmState>) -> Self {
        Self::at(scenario, &result.checkpoint)
    }

    /// `checkpoint`, taken during a search of `scenario`.
    pub fn at(scenario: &Scenario, checkpoint: &Checkpoint<AlgorithmState>) -> Self {
        Self {
            sbfc_version: VERSION.into(),
            // Absolute, so that a URDF path relative to the scenario resolves from any folder.
            scenario_file: std::fs::canonicalize(scenario.path())
                .unwrap_or_else(|_| scenario.path().to_path_buf()),
            scenario: scenario.to_toml(),
            checkpoint: checkpoint.clone(),
        }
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
        Ok(state)
    }

    /// The scenario the tuning ran, validated again.
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        Scenario::parse(&self.scenario_file, &self.scenario, &[])
    }
}
