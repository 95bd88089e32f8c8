//! `[reference] kind = "quintic" | "trapezoidal" | "recorded"` through the scenario layer, on
//! the two-link arm and the Panda (docs/scenario.md, `[reference]`).

use std::path::PathBuf;

use sbfc::sim::Outcome;
use sbfc_scenario::Scenario;

/// A scenario in `scenarios/` (so relative paths resolve as for the repository's files).
fn path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/inline.toml")
}

fn scenario(text: &str) -> Result<Scenario, String> {
    Scenario::from_toml(text, path()).map_err(|e| e.to_string())
}

const TWO_LINK: &str = r#"
[robot]
preset = "cdc2024"
[initial]
q = [0.0, 0.5]
[simulation]
duration = 2.0
[[phases]]
name = "all"
start = 0.0
end = 2.0
"#;

const QUINTIC: &str = r#"
[reference]
kind = "quintic"
[[reference.waypoints]]
t = 0.0
q = [0.0, 0.5]
[[reference.waypoints]]
t = 1.0
q = [0.6, -0.2]
[[reference.waypoints]]
t = 1.5
q = [0.6, 0.0]
qd = [0.0, 0.3]
"#;

#[test]
fn a_quintic_move_on_the_two_link_arm_runs_and_tracks() {
    let s = scenario(&format!("{TWO_LINK}{QUINTIC}")).unwrap();
    assert_eq!(s.setup().task.reference.end_time(), Some(1.5));
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    let report = s.run().unwrap();
    assert!(matches!(report.outcome, Outcome::Completed { k: 20_000 }));
    let p = &report.summary.phases[0];
    assert!(p.e_peak < 0.02, "{p:?}");
    // The resolved scenario keeps the waypoints and reads back to the same reference.
    let text = s.to_toml();
    assert!(text.contains("[[reference.waypoints]]") && text.contains("qd = [0.0, 0.3]"));
    let again = Scenario::from_toml(&text, path()).unwrap();
    assert_eq!(again.setup().task.reference, s.setup().task.reference);
}

#[test]
fn a_trapezoidal_move_needs_limits_and_checks_its_segments() {
    let base = format!("{TWO_LINK}{}", QUINTIC.replace("quintic", "trapezoidal"));
    let e = scenario(&base).unwrap_err();
    assert!(
        e.contains("waypoint 3: `qd` is only used with kind = \"quintic\""),
        "{e}"
    );
    let with = |extra: &str| {
        let kind = "kind = \"trapezoidal\"";
        scenario(
            &base
                .replace("qd = [0.0, 0.3]\n", "")
                .replace(kind, &format!("{kind}\n{extra}")),
        )
    };
    // The two-link preset has no velocity limits: v_max is required; a_max always is.
    let e = with("").unwrap_err();
    assert!(
        e.contains("reference.v_max") && e.contains("is required"),
        "{e}"
    );
    let e = with("v_max = 2.0\n").unwrap_err();
    assert!(
        e.contains("reference.a_max") && e.contains("is required"),
        "{e}"
    );
    // Joint 2 moves 0.7 rad in 1 s: at least 2√(0.7/2) ≈ 1.183 s at a_max = 2.
    let e = with("v_max = 2.0\na_max = [4.0, 2.0]\n").unwrap_err();
    assert!(
        e.contains("segment 1 (t = 0 → 1 s), joint 2") && e.contains("at least 1.183"),
        "{e}"
    );
    let s = with("v_max = 2.0\na_max = [4.0, 6.0]\n").unwrap();
    let report = s.run().unwrap();
    assert!(matches!(report.outcome, Outcome::Completed { .. }));
    assert!(
        report.summary.phases[0].e_peak < 0.05,
        "{:?}",
        report.summary.phases[0]
    );
}

#[test]
fn a_recorded_trajectory_runs_from_its_csv_file() {
    let text = format!(
        "{TWO_LINK}[reference]\nkind = \"recorded\"\nfile = \"../fixtures/trajectories/two_link_sine.csv\"\n"
    )
    .replace("q = [0.0, 0.5]", "q = [-0.2, 0.0]");
    let s = scenario(&text).unwrap();
    // The default window is written into the resolved scenario.
    assert!(s.to_toml().contains("window = 5"), "{}", s.to_toml());
    let report = s.run().unwrap();
    assert!(matches!(report.outcome, Outcome::Completed { .. }));
    assert!(report.summary.phases[0].e_peak < 0.02);
    let e = scenario(&text.replace("two_link_sine.csv", "missing.csv")).unwrap_err();
    assert!(
        e.contains("reference.file") && e.contains("missing.csv: not found"),
        "{e}"
    );
    let e = scenario(&text.replace("file =", "window = 4\nfile =")).unwrap_err();
    assert!(e.contains("`window` = 4"), "{e}");
}

#[test]
fn keys_of_other_kinds_are_rejected() {
    let e = scenario(
        &format!("{TWO_LINK}{QUINTIC}")
            .replace("kind = \"quintic\"", "kind = \"quintic\"\namplitude = 1.0"),
    )
    .unwrap_err();
    assert!(
        e.contains("reference.amplitude") && e.contains("kind = \"sinusoid\""),
        "{e}"
    );
    let e = scenario(
        &format!("{TWO_LINK}{QUINTIC}")
            .replace("kind = \"quintic\"", "kind = \"quintic\"\nfile = \"x.csv\""),
    )
    .unwrap_err();
    assert!(
        e.contains("reference.file") && e.contains("kind = \"recorded\""),
        "{e}"
    );
    let e = scenario(&format!(
        "{TWO_LINK}[reference]\nkind = \"sinusoid\"\nwindow = 3\n"
    ))
    .unwrap_err();
    assert!(e.contains("reference.window"), "{e}");
    let e = scenario(&format!("{TWO_LINK}[reference]\nkind = \"quintic\"\n")).unwrap_err();
    assert!(
        e.contains("reference.waypoints") && e.contains("is required"),
        "{e}"
    );
    let e = scenario(&format!("{TWO_LINK}{QUINTIC}").replace("q = [0.6, -0.2]", "q = [0.6]"))
        .unwrap_err();
    assert!(
        e.contains("waypoint 2 (t = 1 s): `q` has 1 entries, expected 2"),
        "{e}"
    );
}

#[test]
fn a_run_shorter_than_the_move_warns() {
    let s = scenario(&format!("{TWO_LINK}{QUINTIC}").replace("duration = 2.0", "duration = 1.0"))
        .unwrap();
    let w: Vec<String> = s.warnings().iter().map(|w| w.to_string()).collect();
    assert!(
        w.iter()
            .any(|w| w.contains("simulation.duration") && w.contains("1.5 s")),
        "{w:?}"
    );
}

const PANDA: &str = r#"
[robot]
urdf = "../fixtures/urdf/panda.urdf"
locked_joints = { panda_finger_joint1 = 0.0, panda_finger_joint2 = 0.0 }
gravity = [0.0, 0.0, -9.81]
[initial]
q = [0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8]
[controller]
kind = "sbfc"
i_min = "auto"
[controller.gains]
delta1 = 200.0
delta2 = 46.45
zeta1 = 10.0
zeta2 = 10.0
sigma1 = 20.0
sigma2 = 8.487
k1 = 0.1
k2 = 10.0
[simulation]
duration = 1.0
[[phases]]
name = "all"
start = 0.0
end = 1.0
[reference]
kind = "quintic"
[[reference.waypoints]]
t = 0.0
q = [0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8]
[[reference.waypoints]]
t = 0.8
q = [0.3, -0.2, 0.1, -1.8, 0.1, 1.8, 0.6]
"#;

#[test]
fn a_quintic_move_on_the_panda_runs_and_its_limits_are_checked() {
    let s = scenario(PANDA).unwrap();
    let report = s.run().unwrap();
    assert!(matches!(report.outcome, Outcome::Completed { k: 10_000 }));
    assert!(
        report.summary.phases[0].e_peak < 0.05,
        "{:?}",
        report.summary.phases[0]
    );
    // Joint 4's upper limit is −0.0698 rad: a waypoint at 0 is outside, at its time.
    let e = scenario(&PANDA.replace("-1.8, 0.1, 1.8", "0.0, 0.1, 1.8")).unwrap_err();
    assert!(
        e.contains("reference.waypoints")
            && e.contains("joint 4 (`panda_joint4`): at t = 0.8 s the reference's position 0"),
        "{e}"
    );
    // 15·0.8/(8·0.4) = 3.75 rad/s > 2.175 on joint 1 (from 0 to 0.8 rad in 0.4 s), at 0.2 s.
    let fast = PANDA
        .replace("t = 0.8", "t = 0.4")
        .replace("[0.3, -0.2", "[0.8, -0.2");
    let e = scenario(&fast).unwrap_err();
    let t: f64 = e
        .split("at t = ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let at_middle = (t - 0.2).abs() < 1e-9;
    assert!(
        e.contains("joint 1 (`panda_joint1`)") && at_middle && e.contains("velocity"),
        "{e}"
    );
}
