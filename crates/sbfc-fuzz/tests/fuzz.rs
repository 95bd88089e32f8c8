//! The fuzz targets in `cargo test` (docs/fuzzing.md): every committed corpus input, then a
//! short fixed budget of mutated inputs per target (deterministic), under the limits —
//! a clear error or a valid result, never a panic, 1 s or 1 GB.
//!
//! One test, so that the counting allocator sees one input at a time.

use sbfc_fuzz::alloc::{self, CountingAlloc};
use sbfc_fuzz::driver::corpus_files;
use sbfc_fuzz::{Finding, Limits, Target, corpus_dir, fuzz, replay};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

/// Mutated inputs per target in `cargo test` (the long run is `sbfc-fuzz`, docs/fuzzing.md).
const EXECUTIONS: u64 = 2_000;

/// Inputs known to break a promise, by file name under `corpus/<target>/crashes/`, each
/// waiting for a fix outside this crate. Empty this list as they are fixed: the replay then
/// holds them to the promise like every other input.
const KNOWN_FAILURES: &[(&str, &str)] = &[];

fn known(target: Target, name: &str) -> bool {
    KNOWN_FAILURES.contains(&(target.name(), name))
}

fn report(findings: &[Finding]) -> String {
    findings
        .iter()
        .map(|f| {
            format!(
                "{}\n  input: {:?}",
                f.headline(),
                String::from_utf8_lossy(&f.input)
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_target_keeps_its_promise_on_the_corpus_and_mutated_inputs() {
    let limits = Limits::default();
    let mut broken = Vec::new();
    for target in Target::ALL {
        let files = corpus_files(&corpus_dir(target));
        assert!(!files.is_empty(), "{}: no corpus seeds", target.name());
        let mut seeds = Vec::new();
        for (path, bytes) in files {
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            let findings = replay(target, std::slice::from_ref(&bytes), limits);
            if known(target, &name) {
                assert!(
                    !findings.is_empty(),
                    "{}: {name} is fixed: take it off KNOWN_FAILURES",
                    target.name()
                );
                continue;
            }
            broken.extend(findings);
            seeds.push(bytes);
        }
        let stats = fuzz(target, seeds, EXECUTIONS, 1, limits, &mut |_| {});
        assert!(stats.executions >= EXECUTIONS);
        eprintln!(
            "{}: {} inputs ({} valid) in {:.2} s, slowest {:.3} s",
            target.name(),
            stats.executions,
            stats.valid,
            stats.seconds,
            stats.slowest
        );
        broken.extend(stats.findings);
    }
    assert!(
        alloc::installed(),
        "the counting allocator is not installed"
    );
    assert!(broken.is_empty(), "{}", report(&broken));
}
