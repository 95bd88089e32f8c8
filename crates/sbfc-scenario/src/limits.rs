//! The limits a scenario and the files beside it must respect (docs/scenario.md, "Limits"):
//! the size of the files read, the steps of a run, the memory it holds, the size of a tuning.
//! Each is checked before anything is allocated, with an error that says which key to change.

use std::io::Read;
use std::path::Path;

use sbfc::control::Signal;
use sbfc::sim::metrics::Recorder;

use crate::ScenarioError;
use crate::run::TimeSeries;

/// Largest scenario file (bytes): a scenario is a page of keys; 1 MiB.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// Largest `tune_state.json` or dynamics states file (bytes): 64 MiB, room for the history of
/// [`MAX_GENERATIONS`] generations.
pub const MAX_DATA_BYTES: u64 = 64 << 20;

/// Most steps in one run: 2³¹ (an index of every sample fits any counter).
pub const MAX_STEPS: u64 = 1 << 31;

/// Most memory a run may hold (bytes): 4 GiB for the metrics' full-rate record and the
/// decimated time series.
pub const MEMORY_BUDGET: u64 = 4 << 30;

/// Most candidates per generation of a tuning.
pub const MAX_POPULATION: usize = 10_000;

/// Most generations of a tuning (each is a row of its history, in memory and in
/// `tune_state.json`).
pub const MAX_GENERATIONS: u64 = 100_000;

/// The text of `path`, refused beyond `cap` bytes without reading more (a device such as
/// `/dev/zero` never ends); `what` names the file in errors ("scenario file").
pub fn read_text(path: &Path, cap: u64, what: &str) -> Result<String, ScenarioError> {
    let fail = |message: String| ScenarioError {
        file: path.to_path_buf(),
        line: None,
        key: String::new(),
        message,
    };
    let file =
        std::fs::File::open(path).map_err(|e| fail(format!("cannot read the {what}: {e}")))?;
    let mut bytes = Vec::new();
    file.take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(format!("cannot read the {what}: {e}")))?;
    if bytes.len() as u64 > cap {
        return Err(fail(format!(
            "larger than the {} a {what} may have",
            size(cap)
        )));
    }
    String::from_utf8(bytes).map_err(|e| fail(format!("the {what} is not UTF-8 text: {e}")))
}

/// Memory a run holds (bytes): the metrics' record of every sample and the time series of
/// every `decimate`-th, for `n` joints and the controller's `signals`.
pub fn run_memory(n: usize, signals: &[Signal], steps: u64, decimate: u32) -> u128 {
    let recorded = Recorder::bytes_per_sample(n, signals) as u128 * u128::from(steps);
    let kept = u128::from(steps.div_ceil(u64::from(decimate.max(1))));
    recorded + TimeSeries::bytes_per_row(n, signals) as u128 * kept
}

/// `bytes` for people: `1 MiB`, `4 GiB`, `840 GB`.
pub fn size(bytes: impl Into<u128>) -> String {
    let b = bytes.into();
    match b {
        b if b >= 1 << 30 && b % (1 << 30) == 0 => format!("{} GiB", b >> 30),
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MiB", b >> 20),
        b if b >= 1_000_000_000 => format!("{:.1} GB", b as f64 / 1e9),
        b if b >= 1_000_000 => format!("{:.1} MB", b as f64 / 1e6),
        b => format!("{b} bytes"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endless_file_is_refused_at_the_cap() {
        let e = read_text(Path::new("/dev/zero"), 1024, "scenario file").unwrap_err();
        assert_eq!(
            e.message,
            "larger than the 1024 bytes a scenario file may have"
        );
    }

    #[test]
    fn sizes_read_as_written_in_the_docs() {
        assert_eq!(size(MAX_SCENARIO_BYTES), "1 MiB");
        assert_eq!(size(MEMORY_BUDGET), "4 GiB");
        assert_eq!(size(716_000_000_000_u64), "716.0 GB");
    }
}
