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

/// Mutated inputs per target in `cargo test` (the long run is `sbfc-fuzz`, docs/fuzzing.md);
/// fewer scenarios: a URDF scenario samples `M(q)` 10 000 times for `I_min = auto`.
fn executions(target: Target) -> u64 {
    match target {
        Target::Scenario => 400,
        _ => 2_000,
    }
}

/// Promises known to be broken, each waiting for a fix outside this crate (issue 10):
/// `(target, what the finding says, its input under corpus/<target>/)`. The replay checks
/// that each input still fails — take an entry off when it is fixed, and the input is then
/// held to the promise like every other; mutated inputs that break the same promise are
/// tolerated meanwhile.
const KNOWN_FAILURES: &[(&str, &str, &str)] = &[];

fn known_file(target: Target, file: &str) -> bool {
    KNOWN_FAILURES
        .iter()
        .any(|&(t, _, f)| t == target.name() && f == file)
}

fn known_finding(f: &Finding) -> bool {
    KNOWN_FAILURES
        .iter()
        .any(|&(t, what, _)| t == f.target.name() && f.headline().contains(what))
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
    // The promise's 1 s is for release builds (the long run); the dev profile of `cargo test`
    // is several times slower, and a URDF scenario's `I_min = auto` takes ~0.5 s in it.
    let limits = Limits {
        time: std::time::Duration::from_secs(if cfg!(debug_assertions) { 3 } else { 1 }),
        ..Limits::default()
    };
    let mut broken = Vec::new();
    for target in Target::ALL {
        let files = corpus_files(&corpus_dir(target));
        assert!(!files.is_empty(), "{}: no corpus seeds", target.name());
        let mut seeds = Vec::new();
        let dir = corpus_dir(target);
        for (path, bytes) in files {
            let name = path
                .strip_prefix(&dir)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            // Known hangs are timed in release by the long run (docs/fuzzing.md): replayed in
            // the dev profile they could take the watchdog's 30 s.
            if name.starts_with("hangs/") {
                continue;
            }
            let findings = replay(target, std::slice::from_ref(&bytes), limits);
            if known_file(target, &name) {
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
        let stats = fuzz(target, seeds, executions(target), 1, limits, &mut |_| {});
        assert!(stats.executions >= executions(target));
        eprintln!(
            "{}: {} inputs ({} valid) in {:.2} s, slowest {:.3} s",
            target.name(),
            stats.executions,
            stats.valid,
            stats.seconds,
            stats.slowest
        );
        let tolerated = stats.findings.iter().filter(|f| known_finding(f)).count();
        if tolerated > 0 {
            eprintln!("{}: {tolerated} known failures", target.name());
        }
        broken.extend(stats.findings.into_iter().filter(|f| !known_finding(f)));
    }
    assert!(
        alloc::installed(),
        "the counting allocator is not installed"
    );
    assert!(broken.is_empty(), "{}", report(&broken));
}
