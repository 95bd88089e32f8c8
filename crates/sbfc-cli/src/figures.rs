//! The plots of a run.

use anyhow::Result;

use crate::output::OutputDir;
use crate::run::{Series, Summary};
use crate::scenario::Setup;

/// Writes every figure of a run as PNG and SVG.
pub fn write_all(
    _dir: &mut OutputDir,
    _setup: &Setup,
    _series: &Series,
    _summary: &Summary,
) -> Result<()> {
    Ok(())
}
