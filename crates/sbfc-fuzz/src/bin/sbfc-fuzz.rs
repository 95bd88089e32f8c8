//! `sbfc-fuzz`: the long fuzzing run (docs/fuzzing.md).
//!
//! ```text
//! cargo run --release -p sbfc-fuzz -- [TARGET...] [--runs N] [--seed S] [--save DIR]
//! ```
//!
//! Fuzzes each target (all four if none is named) for `N` executions (10⁶ by default) from
//! its committed corpus, prints what it found and the figures, and saves each finding's input
//! into `DIR/<target>/` (default `target/fuzz-findings`). Exits 1 if anything was found.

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
            "-h" | "--help" => usage(""),
            name => targets.push(
                Target::from_name(name).unwrap_or_else(|| usage(&format!("no target {name:?}"))),
            ),
        }
    }
    if targets.is_empty() {
        targets = Target::ALL.to_vec();
    }
    let mut found = 0;
    for target in targets {
        let corpus = read_corpus(target);
        let dir = save.join(target.name());
        let mut on_finding = |f: &sbfc_fuzz::Finding| {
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

/// Every file of the target's corpus (its `crashes/` included: they must stay fixed).
fn read_corpus(target: Target) -> Vec<Vec<u8>> {
    sbfc_fuzz::driver::corpus_files(&corpus_dir(target))
        .into_iter()
        .map(|(_, bytes)| bytes)
        .collect()
}

fn usage(problem: &str) -> ! {
    if !problem.is_empty() {
        eprintln!("sbfc-fuzz: {problem}");
    }
    eprintln!(
        "usage: sbfc-fuzz [TARGET...] [--runs N] [--seed S] [--save DIR]\n  targets: {}",
        Target::ALL.map(Target::name).join(", ")
    );
    std::process::exit(2)
}
