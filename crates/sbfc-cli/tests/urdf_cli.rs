//! The CLI on URDF robots: `sbfc dynamics` reproduces Pinocchio's fixtures, `sbfc inspect`
//! prints the chain, errors name what is wrong, and the robot scenarios run and tune.

mod common;
#[path = "../../sbfc/tests/long_chain/mod.rs"]
mod long_chain;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{assert_files, assert_success, read_json, repo, stderr, stdout};
use serde_json::Value;

/// `sbfc args` run from the repository root (paths in `args` are relative to it).
fn sbfc(args: &[&str]) -> Output {
    common::sbfc()
        .args(args)
        .current_dir(repo())
        .output()
        .unwrap()
}

/// `sbfc {subcommand} scenarios/{scenario} --out {out} --quiet args`.
fn on_scenario(subcommand: &str, scenario: &str, out: &Path, args: &[&str]) -> Output {
    let scenario = format!("scenarios/{scenario}");
    let head = [
        subcommand,
        &scenario,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    sbfc(&[&head[..], args].concat())
}

/// A scratch folder, removed when dropped.
fn scratch(name: &str) -> tempfile::TempDir {
    common::scratch(&format!("urdf-{name}"))
}

const PANDA_LOCKS: [&str; 4] = [
    "--lock",
    "panda_finger_joint1=0",
    "--lock",
    "panda_finger_joint2=0",
];

fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(flat).collect(),
        Value::Number(x) => vec![x.as_f64().unwrap()],
        other => panic!("not a number: {other}"),
    }
}

/// `sbfc dynamics` on the states of a Pinocchio fixture, compared with its values.
fn reproduces_pinocchio(fixture: &str, urdf: &str, locks: &[&str]) {
    let fixture = read_json(&repo().join("fixtures/pinocchio").join(fixture));
    let expected = fixture["states"].as_array().unwrap();
    assert!(expected.len() >= 20);
    let states: Vec<Value> = expected
        .iter()
        .map(|s| serde_json::json!({"q": s["q"], "qd": s["qd"], "qdd": s["qdd"], "tau": s["tau"]}))
        .collect();
    let dir = scratch(urdf);
    let path = dir.path().join("states.json");
    std::fs::write(&path, serde_json::to_string(&states).unwrap()).unwrap();

    let urdf = format!("fixtures/urdf/{urdf}");
    let mut args = vec![
        "dynamics",
        urdf.as_str(),
        "--states",
        path.to_str().unwrap(),
    ];
    args.extend_from_slice(locks);
    let o = sbfc(&args);
    assert_success(&o);
    let got: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let got = got.as_array().unwrap();
    assert_eq!(got.len(), expected.len());
    for (i, (g, e)) in got.iter().zip(expected).enumerate() {
        for key in ["M", "nle", "g", "rnea", "aba"] {
            let (a, b) = (flat(&g[key]), flat(&e[key]));
            assert_eq!(a.len(), b.len(), "state {i} {key}");
            let scale = b.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).abs() <= 1e-9 * scale,
                    "state {i} {key}: {x} vs Pinocchio {y}"
                );
            }
        }
    }
}

#[test]
fn dynamics_reproduces_pinocchio_on_the_panda() {
    reproduces_pinocchio("panda.json", "panda.urdf", &PANDA_LOCKS);
}

#[test]
fn dynamics_reproduces_pinocchio_on_the_ur5() {
    reproduces_pinocchio("ur5.json", "ur5_robot.urdf", &[]);
}

#[test]
fn inspect_prints_the_locked_panda_chain() {
    let mut args = vec!["inspect", "fixtures/urdf/panda.urdf"];
    args.extend_from_slice(&PANDA_LOCKS);
    let o = sbfc(&args);
    assert_success(&o);
    let out = stdout(&o);
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert_eq!(rows.len(), 7, "{out}");
    for (i, row) in rows.iter().enumerate() {
        assert!(row.contains(&format!("panda_joint{}", i + 1)), "{row}");
        assert!(row.contains("revolute"), "{row}");
        assert!(!row.contains("panda_finger_joint"), "{row}");
    }
    assert!(rows[0].contains("[-2.8973, 2.8973] rad") && rows[0].contains("87 N·m"));
    assert!(rows[3].contains("[-3.0718, -0.0698] rad"));
    assert!(rows[6].contains("12 N·m") && rows[6].contains("panda_leftfinger"));
    // Σ of the link masses, panda_link0 (welded to the root) excluded.
    assert!(out.contains("total mass:         16.822132 kg"), "{out}");
    assert!(out.contains("I_min⁻¹ = 5.10"), "{out}");

    // The scenario's robot is the same chain.
    let o = sbfc(&["inspect", "scenarios/panda_faults.toml"]);
    assert_success(&o);
    let from_scenario = stdout(&o);
    let table = |s: &str| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(table(&from_scenario), table(&out));

    // Unlocked, the mimic finger is refused, naming it.
    let o = sbfc(&["inspect", "fixtures/urdf/panda.urdf"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("panda_finger_joint2"), "{}", stderr(&o));
}

#[test]
fn inspect_prints_a_preset() {
    let o = sbfc(&["inspect", "cdc2024"]);
    assert_success(&o);
    let out = stdout(&o);
    assert!(
        out.contains("(0, -9.81, 0)") && out.contains("4.745124725"),
        "{out}"
    );
    let o = sbfc(&["inspect", "cdc2024", "--gravity", "1,0,0"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("0,-g,0"), "{}", stderr(&o));
    let o = sbfc(&["inspect", "no_such_robot"]);
    assert!(
        stderr(&o).contains("no_such_robot: not found (it is not a preset either: cdc2024"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn dynamics_input_errors_name_the_state_and_the_problem() {
    let tmp = scratch("dyn-errors");
    let dir = tmp.path();
    let ok =
        r#"{"q": [0,0,0,0,0,0], "qd": [0,0,0,0,0,0], "qdd": [0,0,0,0,0,0], "tau": [0,0,0,0,0,0]}"#;
    let cases = [
        (
            format!(r#"[{ok}, {{"q": [0,0,0,0,0], "qd": [0,0,0,0,0,0], "qdd": [0,0,0,0,0,0], "tau": [0,0,0,0,0,0]}}]"#),
            &["`states[1].q`", "has 5 values, expected 6", "shoulder_pan_joint"][..],
        ),
        (
            format!(r#"[{ok}, {ok}, {{"q": [0,0,0,0,0,0], "qd": [0,0,null,0,0,0], "qdd": [0,0,0,0,0,0], "tau": [0,0,0,0,0,0]}}]"#),
            &["`states[2].qd`", "entry 2 is not a finite number"][..],
        ),
        (
            r#"[{"q": [0,0,0,0,0,0], "qd": [0,0,0,0,0,0], "tau": [0,0,0,0,0,0]}]"#.to_string(),
            &["`states[0].qdd`", "missing"][..],
        ),
        (
            r#"[{"q": [0,0,0,0,0,0], "qd": [0,0,0,0,0,0], "qdd": [0,0,0,"x",0,0], "tau": [0,0,0,0,0,0]}]"#.to_string(),
            &["`states[0].qdd`", "entry 3", "\"x\""][..],
        ),
        (
            r#"{"q": [0,0,0,0,0,0]}"#.to_string(),
            &["expected a JSON array of states"][..],
        ),
        (
            r#"[{"q": [0,0,0,0,0,0], "qd": [0,0,0,0,0,0], "qdd": [0,0,0,0,0,0], "tau": [1e400,0,0,0,0,0]}]"#.to_string(),
            &["not valid JSON"][..],
        ),
    ];
    for (i, (text, needles)) in cases.iter().enumerate() {
        let path = dir.join(format!("case{i}.json"));
        std::fs::write(&path, text).unwrap();
        let o = sbfc(&[
            "dynamics",
            "fixtures/urdf/ur5_robot.urdf",
            "--states",
            path.to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "case {i} accepted");
        let err = stderr(&o);
        assert!(err.contains(&format!("case{i}.json")), "case {i}: {err}");
        for n in *needles {
            assert!(err.contains(n), "case {i}: `{n}` not in {err}");
        }
    }
    let o = sbfc(&[
        "dynamics",
        "fixtures/urdf/ur5_robot.urdf",
        "--states",
        "nope.json",
    ]);
    assert!(
        stderr(&o).contains("nope.json: cannot read the states file"),
        "{}",
        stderr(&o)
    );
}

/// `scenarios/panda_faults.toml` with its URDF path made absolute, then `edit` applied.
fn panda_scenario(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/panda_faults.toml")).unwrap();
    let urdf = repo().join("fixtures/urdf/panda.urdf");
    let text = text.replace(
        "urdf = \"../fixtures/urdf/panda.urdf\"",
        &format!("urdf = {:?}", urdf.to_str().unwrap()),
    );
    assert!(text.contains(urdf.to_str().unwrap()));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, edit(text)).unwrap();
    path
}

/// A change to the scenario text.
type Edit = Box<dyn Fn(String) -> String>;

/// Every `from` in the scenario text replaced by `to`.
fn swap(from: &'static str, to: &'static str) -> Edit {
    Box::new(move |t| t.replace(from, to))
}

#[test]
fn urdf_scenario_errors_name_the_file_and_what_is_wrong() {
    let tmp = scratch("scenario-errors");
    let dir = tmp.path();
    std::fs::write(
        dir.join("bad.urdf"),
        "<robot name=\"x\"><link name=\"a\"></robot>",
    )
    .unwrap();
    let cases: Vec<(&str, Edit, Vec<&str>)> = vec![
        (
            "missing",
            swap("panda.urdf\"", "no_such.urdf\""),
            vec!["`robot.urdf`", "not found", "no_such.urdf: not found"],
        ),
        (
            "bad",
            Box::new(|t| {
                let start = t.find("urdf = ").unwrap();
                let end = start + t[start..].find('\n').unwrap();
                format!("{}urdf = \"bad.urdf\"{}", &t[..start], &t[end..])
            }),
            vec!["`robot.urdf`", "bad.urdf", "not well-formed XML"],
        ),
        (
            "unknown_lock",
            swap("panda_finger_joint2 = 0.0", "panda_finger_joint9 = 0.0"),
            vec![
                "`robot.locked_joints`",
                "panda_finger_joint9",
                "does not exist",
            ],
        ),
        (
            "both",
            swap("[robot]\n", "[robot]\npreset = \"cdc2024\"\n"),
            vec!["`robot.urdf`", "not both"],
        ),
        (
            "preset_gravity_vector",
            Box::new(|t| {
                let start = t.find("urdf = ").unwrap();
                let end = start + t[start..].find("gravity").unwrap();
                format!("{}preset = \"cdc2024\"\n{}", &t[..start], &t[end..])
            }),
            vec!["`robot.gravity`", "along −y"],
        ),
        (
            "gravity_length",
            swap("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, -9.81]"),
            vec!["vector [x, y, z] of 3 numbers, got 2"],
        ),
        (
            "preset_key",
            swap("[robot]\n", "[robot]\nmasses = [1.0, 1.0]\n"),
            vec!["`robot.masses`", "only used with `preset`"],
        ),
        (
            "outside_limits",
            swap("amplitude = [0.6, 0.4,", "amplitude = [0.6, 1.5,"),
            vec![
                "`reference.amplitude`",
                "joint 2 (`panda_joint2`)",
                "position",
            ],
        ),
        (
            "q0_outside",
            swap("q = [0.0, -0.4, 0.0, -2.0,", "q = [0.0, -0.4, 0.0, 0.0,"),
            vec!["`initial.q`", "joint 4 (`panda_joint4`)"],
        ),
        (
            "fault_joint",
            swap(
                "joint = \"panda_joint4\"",
                "joint = \"panda_finger_joint1\"",
            ),
            vec!["`faults[1].joint`", "panda_finger_joint1", "panda_joint7"],
        ),
    ];
    for (name, edit, needles) in cases {
        let path = panda_scenario(dir, name, edit);
        let o = sbfc(&["check", path.to_str().unwrap()]);
        assert!(!o.status.success(), "{name} accepted");
        let err = stderr(&o);
        assert!(err.contains(&format!("{name}.toml")), "{name}: {err}");
        for n in needles {
            assert!(err.contains(n), "{name}: `{n}` not in {err}");
        }
    }
}

#[test]
fn urdf_gravity_may_be_a_magnitude_along_minus_z() {
    let dir = scratch("gravity");
    let path = panda_scenario(dir.path(), "g", |t| {
        t.replace("gravity = [0.0, 0.0, -9.81]", "gravity = 9.81")
    });
    let o = sbfc(&["check", path.to_str().unwrap()]);
    assert_success(&o);
}

#[test]
fn urdf_robot_torque_bounds_default_to_the_effort_limits() {
    let dir = scratch("bounds");
    let out = dir.path().join("out");
    let short = [
        "--set",
        "simulation.duration=1.5",
        "--set",
        "output.plots=false",
    ];
    let o = on_scenario("run", "panda_faults.toml", &out, &short);
    assert_success(&o);
    let summary = read_json(&out.join("summary.json"));
    let upper = flat(&summary["scenario"]["actuators"]["upper"]);
    assert_eq!(upper, [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]);
    let lower = flat(&summary["scenario"]["actuators"]["lower"]);
    assert_eq!(lower, [-87.0, -87.0, -87.0, -87.0, -12.0, -12.0, -12.0]);
    // A bound set in the file wins.
    let o = sbfc(&[
        "check",
        "scenarios/panda_faults.toml",
        "--set",
        "actuators.upper=[1, 2, 3]",
    ]);
    assert!(stderr(&o).contains("has 3 entries, expected one number or 7"));
}

#[test]
fn robot_scenarios_run_on_a_short_horizon() {
    for robot in ["panda", "ur5"] {
        let tmp = scratch(&format!("run-{robot}"));
        let out = tmp.path();
        let scenario = format!("{robot}_faults.toml");
        let o = on_scenario("run", &scenario, out, &["--set", "simulation.duration=1.5"]);
        assert!(o.status.success(), "{robot}: {}", stderr(&o));
        assert_files(
            out,
            &[
                "timeseries.csv",
                "summary.json",
                "joints.png",
                "torques.svg",
                "faults.png",
            ],
        );
        let summary = read_json(&out.join("summary.json"));
        assert_eq!(summary["status"], "completed");
        assert_eq!(summary["i_min_auto"], true);
    }
}

#[test]
fn a_robot_scenario_tunes_with_a_tiny_budget() {
    let tmp = scratch("tune-ur5");
    let out = tmp.path();
    let o = on_scenario(
        "tune",
        "ur5_faults.toml",
        out,
        &[
            "--population",
            "3",
            "--generations",
            "1",
            "--threads",
            "1",
            "--no-run",
            "--set",
            "tune.episode=0.2",
            "--set",
            "tune.cost_window=[0.0, 0.2]",
        ],
    );
    assert_success(&o);
    assert!(out.join("best_gains.toml").is_file());
}

/// A scratch folder `name` holding `file` with `text`, and that file's path.
fn scratch_file(name: &str, file: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = scratch(name);
    let path = dir.path().join(file);
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

/// `sbfc args`, which must fail: its stderr.
fn fails(args: &[&str]) -> String {
    let o = sbfc(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    stderr(&o)
}

/// Issue 10, item 7: a missing URDF path was "neither a preset nor a URDF file" (inspect) or an
/// OS error (a scenario's `robot.urdf`); both now say the file is not found.
#[test]
fn a_missing_urdf_path_is_not_found() {
    let err = fails(&["inspect", "fixtures/urdf/no_such.urdf"]);
    assert!(
        err.contains("fixtures/urdf/no_such.urdf: not found"),
        "{err}"
    );
    let tmp = scratch("missing-urdf");
    let path = panda_scenario(
        tmp.path(),
        "missing",
        swap("panda.urdf\"", "no_such.urdf\""),
    );
    let err = fails(&["check", path.to_str().unwrap()]);
    assert!(
        err.contains("`robot.urdf`") && err.contains("no_such.urdf: not found"),
        "{err}"
    );
}

/// A copy of the Panda URDF with `edit` applied, written into `dir`, and a scenario on it.
fn edited_panda(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let urdf = dir.join("edited_panda.urdf");
    let text = std::fs::read_to_string(repo().join("fixtures/urdf/panda.urdf")).unwrap();
    std::fs::write(&urdf, edit(text)).unwrap();
    let urdf = urdf.to_str().unwrap().to_string();
    panda_scenario(dir, "edited", move |t| {
        let at = repo().join("fixtures/urdf/panda.urdf");
        t.replace(at.to_str().unwrap(), &urdf)
    })
}

/// Issue 10, item 7: `lower > upper` in a URDF `<limit>` was reported as the reference leaving
/// the limits; it is a URDF error naming the file, the joint and its limit.
#[test]
fn inverted_urdf_limits_are_reported_in_the_urdf_not_the_reference() {
    let tmp = scratch("inverted-limits");
    let scenario = edited_panda(tmp.path(), |t| {
        t.replacen(
            r#"lower="-1.7628" upper="1.7628""#,
            r#"lower="1.7628" upper="-1.7628""#,
            1,
        )
    });
    let err = fails(&["check", scenario.to_str().unwrap()]);
    assert!(
        err.contains("`robot.urdf`")
            && err.contains("edited_panda.urdf: joint `panda_joint2`: <limit> lower 1.7628 is above upper -1.7628"),
        "{err}"
    );
    assert!(!err.contains("reference"), "{err}");
}

/// Issue 10, item 8: `sbfc dynamics` printed `null` and exited 0 when a result overflowed
/// (q̇ = 1e308); it names the state and the quantity and fails.
#[test]
fn dynamics_with_non_finite_results_is_an_error_not_null() {
    let zeros = "[0,0,0,0,0,0]";
    let state =
        format!(r#"[{{"q": {zeros}, "qd": [1e308,0,0,0,0,0], "qdd": {zeros}, "tau": {zeros}}}]"#);
    let (_tmp, path) = scratch_file("dyn-overflow", "huge.json", &state);
    let o = sbfc(&[
        "dynamics",
        "fixtures/urdf/ur5_robot.urdf",
        "--states",
        path.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(!stdout(&o).contains("null"), "{}", stdout(&o));
    let err = stderr(&o);
    assert!(
        err.contains("huge.json: `states[0]`: nle entry") && err.contains("not finite"),
        "{err}"
    );
}

/// Issue 10, item 8: a link welded to the root with a non-physical inertia (Tiago's antenna)
/// blocked the robot; `inspect` warns and prints the arm.
#[test]
fn inspect_warns_about_a_welded_non_physical_inertia() {
    let o = sbfc(&["inspect", "fixtures/urdf/welded_antenna.urdf"]);
    assert_success(&o);
    assert!(stdout(&o).contains("joints:   2 moving"), "{}", stdout(&o));
    let warning = "warning: link `antenna`: inertia is not positive semi-definite";
    let err = stderr(&o);
    assert!(
        err.starts_with(warning) && err.contains("no dynamic effect"),
        "{err}"
    );
}

/// Issue 10, item 8: `--lock` accepted values outside the joint's limits.
#[test]
fn lock_values_outside_the_limits_are_rejected() {
    let err = fails(&[
        "inspect",
        "fixtures/urdf/welded_antenna.urdf",
        "--lock",
        "elbow=3",
    ]);
    assert!(
        err.contains("welded_antenna.urdf: locked joint `elbow` = 3 is outside its limits [-2, 2]"),
        "{err}"
    );
}

/// Issue 10, item 8: a URDF whose joints are all fixed said "no moving joint left after
/// locking" with nothing locked.
#[test]
fn a_urdf_with_no_moving_joint_says_so() {
    let (_tmp, path) = scratch_file(
        "no-moving-joint",
        "rigid.urdf",
        r#"<robot name="rigid"><link name="a"/><link name="b"/>
        <joint name="weld" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#,
    );
    let err = fails(&["inspect", path.to_str().unwrap()]);
    assert!(
        err.contains("rigid.urdf: the URDF has no moving joint (every joint is fixed)"),
        "{err}"
    );
    assert!(!err.contains("locking"), "{err}");
}

/// Issue 10, item 5: `sbfc inspect` of a 1000-joint chain never finished; it prints the chain,
/// with an `I_min` bound from few Lanczos samples (docs/model.md, "Long chains").
#[test]
fn long_urdf_chains_are_inspected() {
    let text = long_chain::long_chain_urdf(1000);
    let (_tmp, path) = scratch_file("long-chain", "chain1000.urdf", &text);
    let o = sbfc(&["inspect", path.to_str().unwrap()]);
    assert_success(&o);
    let out = stdout(&o);
    assert!(out.contains("joints:   1000 moving"), "{out}");
    assert!(out.contains("\n1000  j999   revolute"), "{out}");
    assert!(
        out.contains("over 5 seeded samples") && out.contains("32-step Lanczos estimate"),
        "{out}"
    );
}
