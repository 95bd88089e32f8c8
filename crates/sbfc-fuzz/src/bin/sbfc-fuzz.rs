//! `sbfc-fuzz`: the long fuzzing run (docs/fuzzing.md).
//!
//! ```text
//! cargo run --release -p sbfc-fuzz -- [TARGET...] [--runs N] [--seed S] [--save DIR]
//! cargo run --release -p sbfc-fuzz -- TARGET --input FILE...
//! ```
//!
//! Fuzzes each target (all four if none is named) for `N` executions (10⁶ by default) from
//! its committed corpus, prints what it found and the figures, and saves each finding's input
//! into `DIR/<target>/` (default `target/fuzz-findings`), the first of each kind. Exits 1 if
//! anything was found. With `--input`, runs those files only (a finding, once saved).

use std::path::PathBuf;
use std::process::ExitCode;

use sbfc_fuzz::alloc::CountingAlloc;
use sbfc_fuzz::{Limits, Target, corpus_dir, fuzz};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn main() -> ExitCode {
    let mut targets = Vec::new();
    let (mut runs, mut seed) = (1_000_000u64, 1u64);
    let mut save = sbfc_fuzz::repository().join("target/fuzz-findings");
    let mut inputs = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .unwrap_or_else(|| usage(&format!("{name} needs a value")))
        };
        match a.as_str() {
            "--runs" => {
                runs = value("--runs")
                    .parse()
                    .unwrap_or_else(|_| usage("--runs takes a count"))
            }
            "--seed" => {
                seed = value("--seed")
                    .parse()
                    .unwrap_or_else(|_| usage("--seed takes an integer"))
            }
            "--save" => save = PathBuf::from(value("--save")),
            "--input" => inputs.push(PathBuf::from(value("--input"))),
            "-h" | "--help" => usage(""),
            name => targets.push(
                Target::from_name(name).unwrap_or_else(|| usage(&format!("no target {name:?}"))),
            ),
        }
    }
    if targets.is_empty() {
        targets = Target::ALL.to_vec();
    }
    if !inputs.is_empty() {
        return run_inputs(&targets, &inputs);
    }
    let mut found = 0;
    for target in targets {
        let (corpus, hangs) = read_corpus(target);
        for f in sbfc_fuzz::replay(target, &hangs, Limits::default()) {
            found += 1;
            eprintln!("known hang, {}", f.headline());
        }
        let dir = save.join(target.name());
        // The first input of each kind of finding is saved and printed; the rest are counted.
        let mut kinds = std::collections::BTreeMap::<String, u64>::new();
        let mut on_finding = |f: &sbfc_fuzz::Finding| {
            let kind: String = f
                .headline()
                .chars()
                .filter(|c| !c.is_ascii_digit())
                .collect();
            let count = kinds.entry(kind).or_default();
            *count += 1;
            if *count > 1 {
                return;
            }
            let file = dir.join(f.file_name());
            let saved =
                std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&file, &f.input));
            match saved {
                Ok(()) => eprintln!("{} (input: {})", f.headline(), file.display()),
                Err(e) => eprintln!("{} (input not saved: {e})", f.headline()),
            }
        };
        let s = fuzz(
            target,
            corpus,
            runs,
            seed,
            Limits::default(),
            &mut on_finding,
        );
        found += s.findings.len();
        for (kind, count) in &kinds {
            println!("  {count} × {kind}");
        }
        println!(
            "{:<10} {:>9} executions ({} valid) in {:>7.1} s ({:>6.0}/s), corpus {:>4}, \
             outcomes {:>4}, slowest {:.3} s, peak {:.1} MB, findings {}",
            target.name(),
            s.executions,
            s.valid,
            s.seconds,
            s.executions as f64 / s.seconds,
            s.corpus,
            s.outcomes,
            s.slowest,
            s.peak_memory as f64 / 1e6,
            s.findings.len()
        );
    }
    if found == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// `--input FILE`: each file through each target, with its verdict, time and peak memory.
fn run_inputs(targets: &[Target], inputs: &[PathBuf]) -> ExitCode {
    let mut found = 0;
    for target in targets {
        for file in inputs {
            let bytes =
                std::fs::read(file).unwrap_or_else(|e| usage(&format!("{}: {e}", file.display())));
            let started = std::time::Instant::now();
            let findings = sbfc_fuzz::replay(*target, &[bytes], Limits::default());
            let seconds = started.elapsed().as_secs_f64();
            found += findings.len();
            let verdict = findings
                .first()
                .map_or("kept its promise".to_string(), |f| f.headline());
            println!(
                "{} {}: {verdict} ({seconds:.3} s)",
                target.name(),
                file.display()
            );
        }
    }
    if found == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Every file of the target's corpus (its `crashes/` included: they must stay fixed).
///
/// Returns the seeds and the known hangs (`hangs/`), which are only timed: a mutation of one
/// is as slow.
fn read_corpus(target: Target) -> (Vec<Vec<u8>>, Vec<Vec<u8>>) {
    let dir = corpus_dir(target);
    let (mut seeds, mut hangs) = (Vec::new(), Vec::new());
    for (path, bytes) in sbfc_fuzz::driver::corpus_files(&dir) {
        if path.starts_with(dir.join("hangs")) {
            hangs.push(bytes);
        } else {
            seeds.push(bytes);
        }
    }
    (seeds, hangs)
}

fn usage(problem: &str) -> ! {
    if !problem.is_empty() {
        eprintln!("sbfc-fuzz: {problem}");
    }
    eprintln!(
        "usage: sbfc-fuzz [TARGET...] [--runs N] [--seed S] [--save DIR]\n       \
         sbfc-fuzz TARGET --input FILE...\n  targets: {}",
        Target::ALL.map(Target::name).join(", ")
    );
    std::process::exit(2)
}
