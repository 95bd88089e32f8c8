//! `sbfc._sbfc.Campaign` and `Journal`: the Rust core of fault campaigns (docs/campaigns.md)
//! for the Python drivers in `sbfc.campaign` (local, and Ray: docs/ray.md). A Ray task rebuilds
//! the campaign from its text and path and calls `run` on a batch of run indices.

use std::path::PathBuf;
use std::sync::atomic::Ordering;

use pyo3::exceptions::{PyIndexError, PyOSError};
use pyo3::prelude::*;

use sbfc_scenario::campaign::{self, csv_line};

use crate::errors;
use crate::interrupt;

/// A validated campaign: a base scenario and the axes it varies, expanded into numbered runs.
#[pyclass(module = "sbfc", frozen)]
pub struct Campaign {
    pub inner: campaign::Campaign,
}

#[pymethods]
impl Campaign {
    /// Reads and validates a campaign file (its base scenario, every axis, run 0).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = py
            .detach(|| campaign::Campaign::from_file(&path))
            .map_err(errors::scenario)?;
        Ok(Self { inner })
    }

    /// A campaign from its TOML text; `path` anchors its relative paths (the base scenario,
    /// gain files) and names it in errors.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str, path: PathBuf) -> PyResult<Self> {
        let inner = py
            .detach(|| campaign::Campaign::from_toml(text, &path))
            .map_err(errors::scenario)?;
        Ok(Self { inner })
    }

    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// The campaign file.
    #[getter]
    fn path(&self) -> String {
        self.inner.path().display().to_string()
    }

    /// The campaign file's text.
    #[getter]
    fn text(&self) -> &str {
        self.inner.text()
    }

    /// The results table's columns.
    #[getter]
    fn header(&self) -> Vec<String> {
        self.inner.header()
    }

    /// `KEY=VALUE` arguments that re-run run `index` as `sbfc run BASE --set …`.
    fn set_args(&self, index: usize) -> PyResult<Vec<String>> {
        self.check(index)?;
        Ok(self.inner.set_args(index))
    }

    /// Runs the runs `indices`, in order, with the GIL released: one CSV line (no newline) per
    /// run. A run that fails is a row with status `error`, not an exception. The runs go in
    /// chunks through the batched simulator (docs/batch.md); Ctrl-C stops after the current
    /// chunk and raises `KeyboardInterrupt` with the lines done as `.result`.
    fn run(&self, py: Python<'_>, indices: Vec<usize>) -> PyResult<Vec<String>> {
        for &i in &indices {
            self.check(i)?;
        }
        let (lines, signal) = interrupt::run(py, |stop| {
            let mut lines = Vec::with_capacity(indices.len());
            for chunk in indices.chunks(self.inner.batch_size()) {
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                lines.extend(self.inner.run_many(chunk).iter().map(|r| csv_line(r)));
            }
            lines
        });
        match signal {
            Some(e) => {
                let _ = e.value(py).setattr("result", lines);
                Err(e)
            }
            None => Ok(lines),
        }
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Campaign({:?}, {} runs)",
            self.inner.name(),
            self.inner.len()
        )
    }
}

impl Campaign {
    fn check(&self, index: usize) -> PyResult<()> {
        if index < self.inner.len() {
            Ok(())
        } else {
            Err(PyIndexError::new_err(format!(
                "run {index}: the campaign has {} runs",
                self.inner.len()
            )))
        }
    }
}

/// A campaign's output folder: `journal.csv` (rows appended as runs finish) and, once every
/// run is done, `results.csv` (sorted by run id). Opening a folder resumes it.
#[pyclass(module = "sbfc")]
pub struct Journal {
    inner: campaign::Journal,
}

#[pymethods]
impl Journal {
    /// Creates `out` for `campaign`, or resumes it (its rows count as done).
    #[new]
    fn new(out: PathBuf, campaign: PyRef<'_, Campaign>) -> PyResult<Self> {
        let inner = campaign::Journal::open(&out, &campaign.inner).map_err(PyOSError::new_err)?;
        Ok(Self { inner })
    }

    /// The ids of the runs done.
    #[getter]
    fn done(&self) -> std::collections::BTreeSet<usize> {
        self.inner.done().clone()
    }

    /// The ids still to run, in order.
    #[getter]
    fn pending(&self) -> Vec<usize> {
        self.inner.pending()
    }

    /// Appends rows (lines from `Campaign.run`); a row of a run already done is dropped.
    /// Returns how many were new.
    fn append(&mut self, lines: Vec<String>) -> PyResult<usize> {
        let mut new = 0;
        for l in &lines {
            new += usize::from(
                self.inner
                    .append(l)
                    .map_err(|e| PyOSError::new_err(e.to_string()))?,
            );
        }
        Ok(new)
    }

    /// Whether every run is done.
    #[getter]
    fn complete(&self) -> bool {
        self.inner.is_complete()
    }

    /// Writes `results.csv` (every run must be done) and returns its path.
    fn finish(&mut self) -> PyResult<String> {
        let path = self.inner.finish().map_err(PyOSError::new_err)?;
        Ok(path.display().to_string())
    }
}
