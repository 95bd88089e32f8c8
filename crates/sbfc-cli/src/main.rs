//! `sbfc`: fault-tolerant control of robot manipulators from the command line.

mod figures;
mod output;
mod plot;
mod run;
mod scenario;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::Ordering;

use anyhow::Result;
use clap::{Parser, Subcommand};

const EXAMPLES: &str = "\
Examples:
  sbfc run scenarios/cdc2024.toml                      the paper's case study (30 s at 10 kHz)
  sbfc run scenarios/cdc2024.toml --out out/slow --set 'reference.omega=\"1/(4pi)\"'
  sbfc run scenarios/cdc2024.toml --set controller.gains.delta1=80 --set simulation.duration=5
  sbfc check scenarios/*.toml                          validate only

Outputs of `run` (in --out, default out/<scenario name>): timeseries.csv, summary.json,
timing.json and plots (PNG and SVG). Files are complete or absent; after a divergence or
Ctrl-C they hold everything up to the stop and summary.json says so.";

/// Subsystem-based fault-tolerant control (SBFC) of manipulators with actuator faults and
/// torque limits: the system of Heydari Shahna & Mattila, IEEE CDC 2024.
#[derive(Parser, Debug)]
#[command(name = "sbfc", version, about, after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate a scenario and write its time series, summary and plots.
    #[command(after_help = EXAMPLES)]
    Run {
        /// Scenario file (TOML); see docs/scenario.md.
        scenario: PathBuf,
        /// Output folder [default: out/<scenario file name>].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Override a scenario key, e.g. controller.gains.delta1=80 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// No progress bar and no table.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate scenario files without running them.
    Check {
        /// Scenario files (TOML).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// Override a scenario key (repeatable), validated the same way.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
}

fn default_out(scenario: &Path) -> PathBuf {
    let stem = scenario
        .file_stem()
        .map_or("run".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("out").join(stem)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // First Ctrl-C: stop after the current sample and keep what was computed. Second: quit now.
    let _ = ctrlc::set_handler(|| {
        if run::STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn dispatch(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Check {
            scenarios,
            overrides,
        } => {
            let mut failed = false;
            for path in &scenarios {
                match scenario::load(path, &overrides) {
                    Ok(setup) => println!(
                        "{}: ok ({} joints, {} steps, {} fault events)",
                        path.display(),
                        setup.robot.dof(),
                        setup.task.steps(),
                        setup.onsets.len()
                    ),
                    Err(e) => {
                        eprintln!("error: {e}");
                        failed = true;
                    }
                }
            }
            Ok(if failed {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            })
        }
        Command::Run {
            scenario: path,
            out,
            overrides,
            quiet,
        } => {
            let setup = scenario::load(&path, &overrides)?;
            let out = out.unwrap_or_else(|| default_out(&path));
            let result = run::run(&setup, &out, quiet)?;
            let summary = &result.summary;
            if !quiet {
                print!("{}", run::table(summary));
                println!(
                    "{} in {:.2} s; outputs in {}",
                    summary.status,
                    result.elapsed_s,
                    out.display()
                );
            }
            Ok(match summary.status {
                "completed" => ExitCode::SUCCESS,
                "interrupted" => ExitCode::from(130),
                _ => ExitCode::from(3),
            })
        }
    }
}
