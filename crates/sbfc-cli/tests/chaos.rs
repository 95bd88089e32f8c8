//! Chaos (issue 10): `sbfc run`, `tune` and `reproduce --quick` killed at seeded-random moments
//! with SIGINT, SIGTERM and SIGKILL. After every kill the folder must be complete and
//! consistent or clearly unfinished (docs/simulation.md, "Outputs"), and a tuning continued
//! from what the kill left (`--resume`, or a fresh start when no checkpoint was written) must
//! end bit-identical to an uninterrupted one.
//!
//! `SBFC_CHAOS_KILLS` (default 12) sets the number of kills, `SBFC_CHAOS_SEED` (default 1) the
//! seed; the test prints how many kills the folders survived.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use common::folder::{check_folder, names, signal, wait_for_lock};
use common::{assert_same_files, assert_success, on_cdc2024, sbfc, stderr};

/// 2 s episodes costed over [0.5, 2) s, five generations of four; the final run is 2 s too.
const TUNE: &[&str] = &[
    "--population",
    "4",
    "--generations",
    "5",
    "--seed",
    "3",
    "--threads",
    "1",
    "--set",
    "simulation.duration=2",
    "--set",
    "tune.episode=2",
    "--set",
    "tune.cost_window=[0.5, 2.0]",
];

/// What is killed, and the longest wait (ms) after it has locked its folder.
#[derive(Clone, Copy, Debug)]
enum Target {
    Run,
    Tune,
    Reproduce,
}

impl Target {
    fn command(self, out: &Path) -> Command {
        match self {
            Self::Run => {
                let mut c = on_cdc2024("run", out);
                c.args(["--set", "simulation.duration=10"]);
                c
            }
            Self::Tune => {
                let mut c = on_cdc2024("tune", out);
                c.args(TUNE);
                c
            }
            Self::Reproduce => {
                let mut c = sbfc();
                c.args(["reproduce", "cdc2024", "--quick", "--quiet", "--out"])
                    .arg(out);
                c
            }
        }
    }

    fn max_wait_ms(self) -> u64 {
        match self {
            Self::Run => 400,
            Self::Tune => 500,
            Self::Reproduce => 3000,
        }
    }
}

/// SplitMix64: a seeded stream of draws, the same on every machine.
struct Draws(u64);

impl Draws {
    fn next(&mut self, n: u64) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (z ^ (z >> 31)) % n
    }
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Continues the tuning a kill left in `out` to the end of its budget: `--resume` from its
/// checkpoint if there is one, else the same command again; whether it resumed.
fn continue_tuning(out: &Path) -> bool {
    let resume = out.join("tune_state.json").is_file();
    let o = if resume {
        sbfc()
            .args(["tune", "--quiet", "--generations", "5", "--resume"])
            .arg(out)
            .output()
            .unwrap()
    } else {
        Target::Tune.command(out).output().unwrap()
    };
    assert_success(&o);
    resume
}

#[test]
fn killed_commands_leave_complete_or_clearly_unfinished_folders() {
    let kills = env_u64("SBFC_CHAOS_KILLS", 12);
    let mut draws = Draws(env_u64("SBFC_CHAOS_SEED", 1));
    let root = common::scratch("chaos");

    let reference = root.path().join("reference");
    assert_success(&Target::Tune.command(&reference).output().unwrap());

    let (mut delivered, mut survived) = (0, 0);
    for i in 0..kills {
        let target = [Target::Run, Target::Tune, Target::Reproduce][(i % 3) as usize];
        // Every target meets every signal within nine kills; the moment is drawn.
        let sig = ["INT", "TERM", "KILL"][(i / 3 % 3) as usize];
        let wait = draws.next(target.max_wait_ms() + 1);
        let out = root.path().join(format!("kill-{i}"));
        let what = format!("kill {i}: {target:?}, SIG{sig} {wait} ms after the lock");

        let mut child = target
            .command(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut sent = false;
        if wait_for_lock(&mut child, &out) {
            std::thread::sleep(Duration::from_millis(wait));
            if child.try_wait().unwrap().is_none() {
                signal(&child, sig);
                sent = true;
            }
        }
        let o = child.wait_with_output().unwrap();
        let code = o.status.code();
        match sig {
            _ if !sent => assert!(o.status.success(), "{what}: {}", stderr(&o)),
            "KILL" => {}
            // A graceful stop (130) or the end reached first (0).
            _ => assert!(
                matches!(code, Some(0 | 130)),
                "{what}: exit {code:?}: {}",
                stderr(&o)
            ),
        }
        let markers = check_folder(&out).unwrap_or_else(|e| panic!("{what}: {e}"));
        // A tuning stopped before its first generation was whole keeps nothing, and says so.
        let nothing_kept = stderr(&o).contains("nothing to keep");
        if (sig != "KILL" || !sent) && !matches!(target, Target::Reproduce) && !nothing_kept {
            assert!(
                !markers.is_empty(),
                "{what}: no marker in {:?}",
                names(&out)
            );
        }
        let mut how = String::new();
        if let Target::Tune = target {
            how = if continue_tuning(&out) {
                ", resumed".into()
            } else {
                ", started again".into()
            };
            check_folder(&out).unwrap_or_else(|e| panic!("{what}, continued: {e}"));
            assert_same_files(&out, &reference, &["tuning.csv", "best_gains.toml"]);
        }
        if sent {
            delivered += 1;
        }
        survived += 1;
        eprintln!(
            "{what}: sent {sent}, exit {code:?}, {} markers{how}",
            markers.len()
        );
    }
    println!(
        "chaos: {survived} of {kills} runs survived, {delivered} of them killed before they ended"
    );
}
