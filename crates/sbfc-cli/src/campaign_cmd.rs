//! `sbfc campaign check | run`: a fault campaign (docs/campaigns.md) expanded, and run on all
//! cores. Rows are appended to `journal.csv` as runs finish, so a campaign stopped at any
//! moment (Ctrl-C, a kill) restarts with the same command where it stopped; `results.csv`, the
//! table sorted by run id, is written once every run is done.

use std::path::Path;
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use rayon::prelude::*;

use sbfc_scenario::campaign::{Campaign, Journal, Levels, csv_line};

use crate::output;
use crate::progress;
use crate::run::STOP;

/// What `sbfc campaign check FILE` prints: the runs, the axes, the first run.
pub fn check(campaign: &Campaign) -> String {
    let mut s = format!(
        "{}: {} runs of {} ({} s each, {} joints)\n",
        campaign.name(),
        campaign.len(),
        campaign.base_path().display(),
        campaign.base().setup().task.duration,
        campaign.base().setup().robot.dof(),
    );
    for a in campaign.axes() {
        match &a.levels {
            Levels::Discrete(l) => {
                let labels: Vec<&str> = l.iter().map(|x| x.0.as_str()).collect();
                s += &format!(
                    "  {:<14} {} levels: {}\n",
                    a.name,
                    l.len(),
                    labels.join(", ")
                );
            }
            Levels::Sampled {
                key,
                low,
                high,
                log,
            } => {
                let how = if *log { "log-uniform" } else { "uniform" };
                s += &format!("  {:<14} {key} drawn {how} in [{low}, {high}]\n", a.name);
            }
        }
    }
    s += &format!(
        "run 0 is: sbfc run {} {}\n",
        campaign.base_path().display(),
        campaign
            .set_args(0)
            .iter()
            .map(|a| format!("--set {}", shell_quote(a)))
            .collect::<Vec<_>>()
            .join(" ")
    );
    s += &format!("columns: {}\n", campaign.header().join(", "));
    s
}

/// `arg` quoted for a POSIX shell when it needs it.
pub fn shell_quote(arg: &str) -> String {
    if arg
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// How `sbfc campaign run` ended.
pub enum Finish {
    /// Every run is done; the table is written.
    Completed,
    /// Ctrl-C: the rows so far are kept; the same command continues.
    Interrupted,
}

/// Runs the runs of `campaign` not yet in `out`'s journal on `threads` threads (default: all
/// cores), then writes the table.
pub fn run(campaign: &Campaign, out: &Path, threads: Option<usize>, quiet: bool) -> Result<Finish> {
    let _lock = output::lock(out)?;
    let mut journal = Journal::open(out, campaign).map_err(|e| anyhow!(e))?;
    let pending = journal.pending();
    let total = campaign.len() as u64;
    let bar = progress::bar(
        quiet,
        total,
        "{spinner} campaign: {pos}/{len} runs [{bar:30}] {msg} ({eta} left)",
    );
    bar.set_position(total - pending.len() as u64);
    if !quiet && !journal.done().is_empty() && !pending.is_empty() {
        bar.println(format!(
            "resuming: {} of {} runs done in {}",
            journal.done().len(),
            total,
            out.display()
        ));
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        pool = pool.num_threads(t);
    }
    let pool = pool.build().context("cannot start the threads")?;
    let started = Instant::now();
    let (rows, finished) = mpsc::channel::<(String, bool)>();
    let mut failed = 0u64;
    let mut written: Result<()> = Ok(());
    std::thread::scope(|s| {
        s.spawn(move || {
            pool.install(|| {
                // In chunks that the batched simulator runs in lock-step (docs/batch.md).
                let chunk = campaign.batch_size();
                pending
                    .par_chunks(chunk)
                    .for_each_with(rows, |rows, indices| {
                        if STOP.load(Ordering::Relaxed) {
                            return;
                        }
                        for row in campaign.run_many(indices) {
                            let ok = row[2] == "completed";
                            let _ = rows.send((csv_line(&row), ok));
                        }
                    });
            });
        });
        // The rows are written here, one thread, as they come.
        for (line, ok) in finished {
            if written.is_err() {
                continue;
            }
            written = journal
                .append(&line)
                .map(|_| ())
                .with_context(|| format!("{}: cannot write journal.csv", out.display()));
            if written.is_err() {
                STOP.store(true, Ordering::Relaxed);
            }
            failed += u64::from(!ok);
            bar.inc(1);
            bar.set_message(format!("{failed} not completed"));
        }
    });
    written?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    if !journal.is_complete() {
        if !quiet {
            println!(
                "interrupted: {} of {} runs in {}; the same command continues",
                journal.done().len(),
                total,
                out.display()
            );
        }
        return Ok(Finish::Interrupted);
    }
    let table = journal.finish().map_err(|e| anyhow!(e))?;
    if !quiet {
        println!(
            "{} runs in {elapsed:.1} s ({failed} of them not completed this time); table: {}",
            total,
            table.display()
        );
    }
    Ok(Finish::Completed)
}
