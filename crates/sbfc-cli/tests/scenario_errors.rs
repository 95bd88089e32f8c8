//! Every class of invalid scenario gives its own clear error: the file, the line where it can
//! be known, the key and what was expected (`sbfc check`).

mod common;

use std::path::PathBuf;

use common::{assert_success, repo, sbfc, scenario};

fn base() -> String {
    std::fs::read_to_string(scenario("cdc2024.toml")).unwrap()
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

/// An invalid scenario: its name, text, `--set` overrides, and what its error must contain.
type Case = (&'static str, String, Vec<&'static str>, Vec<&'static str>);

/// The base scenario with its first `from` replaced by `to`.
fn edit(case: &'static str, from: &str, to: &str, needles: &[&'static str]) -> Case {
    (case, replace(from, to), vec![], needles.to_vec())
}

/// The base scenario with `--set {assignment}`.
fn set(case: &'static str, assignment: &'static str, needles: &[&'static str]) -> Case {
    (case, base(), vec![assignment], needles.to_vec())
}

#[test]
fn valid_base_passes() {
    let (ok, err) = check("valid", &base(), &[]);
    assert!(ok, "{err}");
}

#[test]
fn each_invalid_input_class_gives_its_error() {
    let cases: Vec<Case> = vec![
        (
            "stops on a preset without lower/upper",
            base() + "\n[joint_limits]\nposition = true\n",
            vec![],
            vec!["joint_limits.lower", "joint1", "no position limits"],
        ),
        (
            "payload off the two-link axis",
            base() + "\n[payload]\nmass = 1.0\nat = 1.0\ncom = [0.8, 0.2, 0.0]\n",
            vec![],
            vec!["payload.com", "y = 0"],
        ),
        (
            "a sum without terms",
            base(),
            vec!["disturbance.kind=\"sum\""],
            vec!["disturbance.terms", "at least one"],
        ),
        edit(
            "unknown key",
            "delta1 = 62.0",
            "delt1 = 62.0",
            &["unknown field `delt1`", ":51", "delta1"],
        ),
        (
            "unknown section",
            base() + "\n[tuning]\nx = 1\n",
            vec![],
            vec!["unknown field `tuning`"],
        ),
        edit(
            "syntax",
            "delta1 = 62.0",
            "delta1 = = 62.0",
            &[":51", "delta1 = = 62.0"],
        ),
        edit(
            "epsilon_max = 1 (Remark 1)",
            "epsilon_max = 0.85",
            "epsilon_max = 1.0",
            &["Remark 1", "got 1", ":20", "epsilon_max = 1.0"],
        ),
        edit(
            "epsilon_max < 0",
            "epsilon_max = 0.85",
            "epsilon_max = -0.1",
            &["0 ≤ epsilon_max < 1"],
        ),
        edit(
            "gamma = 0",
            "gamma = 0.5",
            "gamma = 0",
            &["expected a finite number > 0, got 0", ":21", "gamma = 0"],
        ),
        edit(
            "dt <= 0",
            "dt = 1e-4",
            "dt = -1e-4",
            &["> 0", "got -0.0001"],
        ),
        edit(
            "non-finite",
            "duration = 30.0",
            "duration = inf",
            &["finite", "got inf"],
        ),
        edit(
            "nan gain",
            "zeta1 = 0.2",
            "zeta1 = nan",
            &["controller.gains.zeta1", "finite gain > 0", "NaN"],
        ),
        edit(
            "gain <= 0",
            "sigma2 = 1.9",
            "sigma2 = 0.0",
            &["> 0", ":56", "controller.gains.sigma2", "= 0"],
        ),
        edit(
            "lower >= upper",
            "lower = -80.0",
            "lower = 90.0",
            &["actuators.upper", "lower < upper", "[90, 80]"],
        ),
        edit(
            "wrong length",
            "upper = 80.0",
            "upper = [80.0, 80.0, 80.0]",
            &["actuators.upper", "3 entries", "2 (one per joint)"],
        ),
        edit(
            "fault end before start",
            "gamma = 0.5",
            "gamma = 0.5\nend = 5.0",
            &["faults[0].end", "after start"],
        ),
        edit(
            "fault joint out of range",
            "joint = 2",
            "joint = 3",
            &["faults[1].joint", "no joint 3"],
        ),
        edit(
            "joint 0",
            "joint = 2",
            "joint = 0",
            &["joints count from 1"],
        ),
        edit(
            "phase end <= start",
            "end = 15.0",
            "end = 10.0",
            &["phases[1].end", "end > start"],
        ),
        edit(
            "unknown preset",
            "preset = \"cdc2024\"",
            "preset = \"puma\"",
            &["robot.preset", "unknown preset \"puma\""],
        ),
        edit(
            "unknown reference kind",
            "kind = \"cdc2024\"            # x_d",
            "kind = \"step\"            # x_d",
            &["reference.kind", "\"step\""],
        ),
        edit(
            "omega reading",
            "omega = \"pi/4\"",
            "omega = \"pi/5\"",
            &["\"pi/4\", \"1/(4pi)\"", "pi/5"],
        ),
        edit(
            "phi_hat0 <= 0 (Lemma 1)",
            "phi_hat0 = [0.1, 0.1]",
            "phi_hat0 = [0.1, 0.0]",
            &["> 0", "got 0"],
        ),
        edit(
            "i_min",
            "i_min = \"auto\"",
            "i_min = \"big\"",
            &["\"auto\" or a finite number > 0"],
        ),
        edit(
            "euler instability",
            "k1 = 1.4",
            "k1 = 5000.0",
            &["k1 sigma1 Ts", "forward Euler"],
        ),
        edit(
            "control_every = 0",
            "control_every = 1",
            "control_every = 0",
            &["simulation.control_every", "≥ 1"],
        ),
        set(
            "override unknown key",
            "controller.gains.delta9=3",
            &["--set controller.gains.delta9=3", "unknown field `delta9`"],
        ),
        set(
            "override bad value",
            "controller.gains.delta1=-80",
            &["--set controller.gains.delta1=-80", "> 0", "-80"],
        ),
        set(
            "override without =",
            "controller.gains.delta1",
            &["KEY=VALUE"],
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
        .arg(scenario("cdc2024.toml"))
        .args([
            "--set",
            "simulation.duration=2",
            "--set",
            "faults[1].gamma=10",
        ])
        .output()
        .unwrap();
    assert_success(&out);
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
    assert_success(&out);
}
