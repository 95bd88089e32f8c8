//! # sbfc-fuzz — fuzzing sbfc's inputs on stable Rust
//!
//! Every input a user hands sbfc must end in a clear error or a valid result: never a panic,
//! a hang over 1 s or more than 1 GB of memory (docs/fuzzing.md). This crate holds
//!
//! - the [targets](Target): plain `fn(&[u8])` over the scenario parser (TOML text and `--set`
//!   overrides), the URDF parser and chain builder, the `dynamics` states file and
//!   `tune_state.json` (resume) — shared by every engine (this crate's driver, and libFuzzer
//!   in `fuzz/`);
//! - a [driver]: a deterministic mutation fuzzer (seeded, with a dictionary per target and
//!   the committed corpus in `corpus/<target>/`), with a watchdog for the time limit and a
//!   [counting allocator](alloc::CountingAlloc) for the memory limit;
//! - the `sbfc-fuzz` binary for long runs; `tests/fuzz.rs` replays the corpus and runs each
//!   target for a short fixed budget in `cargo test`.

pub mod alloc;
pub mod driver;
mod mutate;
mod structured;
mod targets;

// The driver's tests measure memory.
#[cfg(test)]
#[global_allocator]
static ALLOC: alloc::CountingAlloc = alloc::CountingAlloc;

pub use driver::{Finding, FindingKind, Limits, Stats, fuzz, replay};
pub use targets::{Target, Verdict};

use std::path::PathBuf;

/// The repository's root (scenario paths in the targets are relative to its `scenarios/`).
pub fn repository() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The committed corpus of `target` (`corpus/<name>/`).
pub fn corpus_dir(target: Target) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/corpus")).join(target.name())
}
