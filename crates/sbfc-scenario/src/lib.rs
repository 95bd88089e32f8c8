//! # sbfc-scenario — scenario files for sbfc
//!
//! A scenario file (TOML; every key in `docs/scenario.md`) describes one study: the robot (a
//! two-link preset or a URDF file), its actuators and faults, the reference and disturbance,
//! the controller and its gains, the simulation, the phases and metrics, the outputs and the
//! tuning. This crate reads it into a validated [`Scenario`] — the file form with every default
//! filled in, and the library objects of [`sbfc`] built from it ([`Setup`]) — with errors
//! that name the file, the line, the key and what was expected; and it runs and tunes it,
//! without writing files (the `sbfc` command line and the Python package do that).
//!
//! ```
//! use sbfc_scenario::Scenario;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/cdc2024.toml");
//! let mut scenario = Scenario::from_file(path)?;
//! scenario.set_duration(2.0)?.set("controller.gains.delta1", 80.0)?;
//! let report = scenario.run().expect("runs");
//! assert_eq!(report.summary.phases[0].name, "healthy");
//! assert!(report.summary.phases[0].tracking_error < 0.1);
//! # Ok::<(), sbfc_scenario::ScenarioError>(())
//! ```

mod batch;
pub mod campaign;
pub mod checkpoint;
mod error;
pub mod file;
pub mod limits;
mod run;
mod scenario;
mod setup;
pub mod states;
mod text;
mod tuning;
mod validate;
pub mod values;

pub use error::ScenarioError;
pub use file::{
    ControllerKind, DisturbanceKind, ModelKind, ReferenceKind, ScenarioFile, StartKind,
    StrategyKind, TuneMode,
};
pub use run::{Report, SummaryRecord, TimeSeries, column_names, row};
pub use scenario::Scenario;
pub use setup::{Controllers, OnlineSetup, Robot, RobotVisitor, Setup, TuneSetup, Visitor};
pub use tuning::{CheckpointSink, Search, SearchOptions};
pub use validate::read_urdf;

/// The version of sbfc that wrote an output (recorded in `summary.json` and checkpoints).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The paper's case study as a scenario file (`scenarios/cdc2024.toml`), built in, so that a
/// program can run it from any folder.
pub const CDC2024: &str = include_str!("../presets/cdc2024.toml");

// The README's Rust examples are doctests of this crate (run from its folder, where
// `scenarios/` and `fixtures/` link to the repository's).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
