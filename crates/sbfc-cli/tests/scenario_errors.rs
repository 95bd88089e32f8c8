//! Every class of invalid scenario gives its own clear error: the file, the line where it can
//! be known, the key and what was expected (`sbfc check`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn sbfc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sbfc"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn base() -> String {
    std::fs::read_to_string(repo().join("scenarios/cdc2024.toml")).unwrap()
}

/// `sbfc check` on `text` (with `--set` overrides); returns (success, stderr).
fn check(name: &str, text: &str, overrides: &[&str]) -> (bool, String) {
    let dir = std::env::temp_dir().join(format!("sbfc-scenario-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let mut cmd = sbfc();
    cmd.arg("check").arg(&path);
    for o in overrides {
        cmd.arg("--set").arg(o);
    }
    let out = cmd.output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn replace(from: &str, to: &str) -> String {
    let text = base();
    assert!(text.contains(from), "the base scenario has no `{from}`");
    text.replacen(from, to, 1)
}

#[test]
fn valid_base_passes() {
    let (ok, err) = check("valid", &base(), &[]);
    assert!(ok, "{err}");
}

#[test]
fn each_invalid_input_class_gives_its_error() {
    // (case, scenario text, overrides, substrings the error must contain)
    let cases: Vec<(&str, String, Vec<&str>, Vec<&str>)> = vec![
        (
            "unknown key",
            replace("delta1 = 62.0", "delt1 = 62.0"),
            vec![],
            vec!["unknown field `delt1`", ":51", "delta1"],
        ),
        (
            "unknown section",
            base() + "\n[tuning]\nx = 1\n",
            vec![],
            vec!["unknown field `tuning`"],
        ),
        (
            "syntax",
            replace("delta1 = 62.0", "delta1 = = 62.0"),
            vec![],
            vec![":51", "delta1 = = 62.0"],
        ),
        (
            "epsilon_max = 1 (Remark 1)",
            replace("epsilon_max = 0.85", "epsilon_max = 1.0"),
            vec![],
            vec!["Remark 1", "got 1", ":20", "epsilon_max = 1.0"],
        ),
        (
            "epsilon_max < 0",
            replace("epsilon_max = 0.85", "epsilon_max = -0.1"),
            vec![],
            vec!["0 ≤ epsilon_max < 1"],
        ),
        (
            "gamma = 0",
            replace("gamma = 0.5", "gamma = 0"),
            vec![],
            vec!["expected a finite number > 0, got 0", ":21", "gamma = 0"],
        ),
        (
            "dt <= 0",
            replace("dt = 1e-4", "dt = -1e-4"),
            vec![],
            vec!["> 0", "got -0.0001"],
        ),
        (
            "non-finite",
            replace("duration = 30.0", "duration = inf"),
            vec![],
            vec!["finite", "got inf"],
        ),
        (
            "nan gain",
            replace("zeta1 = 0.2", "zeta1 = nan"),
            vec![],
            vec!["controller.gains.zeta1", "finite gain > 0", "NaN"],
        ),
        (
            "gain <= 0",
            replace("sigma2 = 1.9", "sigma2 = 0.0"),
            vec![],
            vec!["> 0", ":56", "controller.gains.sigma2", "= 0"],
        ),
        (
            "lower >= upper",
            replace("lower = -80.0", "lower = 90.0"),
            vec![],
            vec!["actuators.upper", "lower < upper", "[90, 80]"],
        ),
        (
            "wrong length",
            replace("upper = 80.0", "upper = [80.0, 80.0, 80.0]"),
            vec![],
            vec!["actuators.upper", "3 entries", "2 (one per joint)"],
        ),
        (
            "fault end before start",
            replace("gamma = 0.5", "gamma = 0.5\nend = 5.0"),
            vec![],
            vec!["faults[0].end", "after start"],
        ),
        (
            "fault joint out of range",
            replace("joint = 2", "joint = 3"),
            vec![],
            vec!["faults[1].joint", "no joint 3"],
        ),
        (
            "joint 0",
            replace("joint = 2", "joint = 0"),
            vec![],
            vec!["joints count from 1"],
        ),
        (
            "phase end <= start",
            replace("end = 15.0", "end = 10.0"),
            vec![],
            vec!["phases[1].end", "end > start"],
        ),
        (
            "unknown preset",
            replace("preset = \"cdc2024\"", "preset = \"puma\""),
            vec![],
            vec!["robot.preset", "unknown preset \"puma\""],
        ),
        (
            "unknown reference kind",
            replace(
                "kind = \"cdc2024\"            # x_d",
                "kind = \"step\"            # x_d",
            ),
            vec![],
            vec!["reference.kind", "\"step\""],
        ),
        (
            "omega reading",
            replace("omega = \"pi/4\"", "omega = \"pi/5\""),
            vec![],
            vec!["\"pi/4\", \"1/(4pi)\"", "pi/5"],
        ),
        (
            "phi_hat0 <= 0 (Lemma 1)",
            replace("phi_hat0 = [0.1, 0.1]", "phi_hat0 = [0.1, 0.0]"),
            vec![],
            vec!["> 0", "got 0"],
        ),
        (
            "i_min",
            replace("i_min = \"auto\"", "i_min = \"big\""),
            vec![],
            vec!["\"auto\" or a finite number > 0"],
        ),
        (
            "euler instability",
            replace("k1 = 1.4", "k1 = 5000.0"),
            vec![],
            vec!["k1 sigma1 Ts", "forward Euler"],
        ),
        (
            "control_every = 0",
            replace("control_every = 1", "control_every = 0"),
            vec![],
            vec!["simulation.control_every", "≥ 1"],
        ),
        (
            "override unknown key",
            base(),
            vec!["controller.gains.delta9=3"],
            vec!["--set controller.gains.delta9=3", "unknown field `delta9`"],
        ),
        (
            "override bad value",
            base(),
            vec!["controller.gains.delta1=-80"],
            vec!["--set controller.gains.delta1=-80", "> 0", "-80"],
        ),
        (
            "override without =",
            base(),
            vec!["controller.gains.delta1"],
            vec!["KEY=VALUE"],
        ),
    ];
    let mut failures = Vec::new();
    for (i, (case, text, overrides, needles)) in cases.iter().enumerate() {
        let (ok, err) = check(&format!("case{i}"), text, overrides);
        if ok {
            failures.push(format!("{case}: accepted"));
            continue;
        }
        for needle in needles {
            if !err.contains(needle) {
                failures.push(format!("{case}: `{needle}` not in error: {err}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn overrides_are_applied() {
    let out = sbfc()
        .arg("check")
        .arg(repo().join("scenarios/cdc2024.toml"))
        .args([
            "--set",
            "simulation.duration=2",
            "--set",
            "faults[1].gamma=10",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("20000 steps"), "{stdout}");
}

#[test]
fn every_shipped_scenario_passes_check() {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(repo().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty());
    let out = sbfc().arg("check").args(&paths).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
