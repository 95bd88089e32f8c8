//! Output files written whole or not at all (docs/simulation.md, "Outputs"): each file is written under a temporary
//! name (`.NAME.partial`) and renamed when [`OutputDir::commit`] is called. Dropping an
//! `OutputDir` that was not committed removes its temporary files, so an error never leaves a
//! file that looks complete.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;

/// A folder of outputs being written.
#[derive(Debug)]
pub struct OutputDir {
    dir: PathBuf,
    pending: Vec<(PathBuf, PathBuf)>,
}

impl OutputDir {
    /// Creates `dir` (and its parents) if needed.
    pub fn create(dir: &Path) -> Result<Self> {
        fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the output folder {}", dir.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            pending: Vec::new(),
        })
    }

    /// The temporary path for `name`, registered for the commit.
    pub fn path(&mut self, name: &str) -> PathBuf {
        let tmp = self.dir.join(format!(".{name}.partial"));
        self.pending.push((tmp.clone(), self.dir.join(name)));
        tmp
    }

    /// A buffered writer to the temporary file of `name`.
    pub fn writer(&mut self, name: &str) -> Result<BufWriter<File>> {
        let tmp = self.path(name);
        let file =
            File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        Ok(BufWriter::new(file))
    }

    /// Writes `bytes` as `name`.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let mut w = self.writer(name)?;
        w.write_all(bytes)?;
        w.flush()
            .with_context(|| format!("cannot write {}", self.dir.join(name).display()))
    }

    /// Writes `value` as pretty-printed JSON (two-space indent, a final newline) as `name`.
    pub fn write_json(&mut self, name: &str, value: &impl Serialize) -> Result<()> {
        let json = serde_json::to_string_pretty(value)? + "\n";
        self.write(name, json.as_bytes())
    }

    /// Renames every temporary file to its final name.
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        let mut done = Vec::new();
        for (tmp, dst) in std::mem::take(&mut self.pending) {
            if tmp.exists() {
                fs::rename(&tmp, &dst).with_context(|| {
                    format!("cannot rename {} to {}", tmp.display(), dst.display())
                })?;
                done.push(dst);
            }
        }
        Ok(done)
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        for (tmp, _) in &self.pending {
            let _ = fs::remove_file(tmp);
        }
    }
}
