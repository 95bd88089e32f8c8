//! Regression tests of issue 10 ("Hardening"), one per reported bug, named after it: inputs
//! that were silently accepted, caps that did not exist, errors that blamed the wrong key.
//! Each checks the error names the file, the key and what was expected (docs/scenario.md,
//! "Limits"; docs/tuning.md, "Resume").

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{assert_success, sbfc, scenario, scratch, stderr};

/// `sbfc check scenarios/cdc2024.toml --set …`.
fn check_with(overrides: &[&str]) -> Output {
    let mut cmd = sbfc();
    cmd.arg("check").arg(scenario("cdc2024.toml"));
    for o in overrides {
        cmd.arg("--set").arg(o);
    }
    cmd.output().unwrap()
}

/// `sbfc check` of `scenarios/cdc2024.toml` with its first `from` replaced by `to`, written
/// to `dir`.
fn check_edited(dir: &Path, from: &str, to: &str) -> Output {
    let text = std::fs::read_to_string(scenario("cdc2024.toml")).unwrap();
    assert!(text.contains(from), "the base scenario has no `{from}`");
    let path = dir.join("edited.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    sbfc().arg("check").arg(&path).output().unwrap()
}

/// The command failed and its error holds every needle.
fn assert_error(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert!(!o.status.success(), "accepted: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

#[test]
fn extra_phi_hat0_elements_are_rejected() {
    let dir = scratch("phi-hat0");
    let o = check_edited(
        dir.path(),
        "phi_hat0 = [0.1, 0.1]",
        "phi_hat0 = [0.1, 0.5, -99]",
    );
    assert_error(
        &o,
        &[
            "edited.toml:",
            "`controller.phi_hat0`",
            "list of 2 numbers, got 3",
        ],
    );
    let o = check_with(&["controller.phi_hat0=[0.1, 0.5, -99]"]);
    assert_error(&o, &["controller.phi_hat0", "list of 2 numbers, got 3"]);
}

#[test]
fn extra_cost_window_elements_are_rejected() {
    let dir = scratch("cost-window");
    let o = check_edited(
        dir.path(),
        "cost_window = [0.0, 10.0]",
        "cost_window = [0.0, 5.0, 99.0]",
    );
    assert_error(&o, &["`metrics.cost_window`", "list of 2 numbers, got 3"]);
    let o = check_with(&["metrics.cost_window=[0,5,99]"]);
    assert_error(&o, &["metrics.cost_window", "list of 2 numbers, got 3"]);
}

#[test]
fn extra_tune_bounds_elements_are_rejected() {
    let o = check_with(&["tune.bounds.delta1=[1, 5, -1]"]);
    assert_error(&o, &["tune.bounds.delta1", "list of 2 numbers, got 3"]);
}

#[test]
fn zero_duration_is_rejected() {
    let o = check_with(&["simulation.duration=0"]);
    assert_error(&o, &["simulation.duration", "at least one step", "got 0 s"]);
}

#[test]
fn cost_window_after_the_run_is_rejected() {
    let o = check_with(&["metrics.cost_window=[100.0, 200.0]"]);
    assert_error(
        &o,
        &[
            "metrics.cost_window",
            "holds no sample of the run [0, 30) s",
        ],
    );
}

#[test]
fn tune_cost_window_without_a_sample_is_rejected() {
    let o = check_with(&["tune.cost_window=[1.0, 1.00001]"]);
    assert_error(&o, &["tune.cost_window", "holds no sample of an episode"]);
}

#[test]
fn phases_and_faults_after_the_end_are_reported() {
    let o = check_with(&["simulation.duration=5"]);
    assert_success(&o);
    let err = stderr(&o);
    for needle in [
        "warning:",
        "`phases[1].start`",
        "\"one_faulty\" [10, 15) s holds no sample of the run [0, 5) s",
        "`faults[1].start`",
        "the run does not test it",
    ] {
        assert!(err.contains(needle), "`{needle}` not in: {err}");
    }
    // The whole run: nothing to say.
    let o = check_with(&[]);
    assert_success(&o);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn huge_duration_is_refused_with_its_memory() {
    let o = check_with(&["simulation.duration=1e6"]);
    assert_error(&o, &["simulation.duration", "1e10 steps", "2³¹", "GB"]);
    // Under the step cap, over the memory budget.
    let o = check_with(&["simulation.duration=1e5"]);
    assert_error(
        &o,
        &[
            "simulation.duration",
            "1000000000 steps needs ~",
            "budget of 4 GiB",
            "output.decimate",
        ],
    );
}

#[test]
fn endless_scenario_file_is_refused() {
    let o = sbfc().args(["check", "/dev/zero"]).output().unwrap();
    assert_error(
        &o,
        &[
            "/dev/zero",
            "larger than the 1 MiB a scenario file may have",
        ],
    );
}

#[test]
fn huge_population_is_refused_before_allocation() {
    let dir = scratch("population");
    let o = sbfc()
        .arg("tune")
        .arg(scenario("cdc2024.toml"))
        .args(["--population", "100000000", "--quiet", "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_error(
        &o,
        &["tune.population", "at most 10000 candidates, got 100000000"],
    );
    let o = check_with(&["tune.generations=100000000"]);
    assert_error(&o, &["tune.generations", "more than the 100000"]);
}

#[test]
fn out_of_range_override_is_named_a_number() {
    let o = check_with(&["controller.gains.delta1=1e999"]);
    assert_error(
        &o,
        &[
            "controller.gains.delta1=1e999",
            "out of range for a 64-bit float",
        ],
    );
    assert!(!stderr(&o).contains("string"), "{}", stderr(&o));
}

#[test]
fn too_fast_reference_blames_omega() {
    // The Panda's joint 1 moves at most 2.175 rad/s: 0.5 rad at 10 rad/s is too fast.
    let dir = scratch("omega");
    let text = std::fs::read_to_string(scenario("panda_faults.toml")).unwrap();
    let urdf = common::repo().join("fixtures/urdf/panda.urdf");
    let text = text
        .replacen(
            "\"../fixtures/urdf/panda.urdf\"",
            &format!("{:?}", urdf.display().to_string()),
            1,
        )
        .replacen("omega = \"pi/4\"", "omega = 10.0", 1);
    let path: PathBuf = dir.path().join("fast.toml");
    std::fs::write(&path, text).unwrap();
    let o = sbfc().arg("check").arg(&path).output().unwrap();
    assert_error(&o, &["`reference.omega`", "velocity limit"]);
}

/// A tuning of 4 candidates on 0.2 s episodes, 1 generation, in `dir`: its checkpoint.
fn short_tuning(dir: &Path) -> PathBuf {
    let o = sbfc()
        .arg("tune")
        .arg(scenario("cdc2024.toml"))
        .args([
            "--population",
            "4",
            "--generations",
            "1",
            "--no-run",
            "--quiet",
            "--set",
            "simulation.duration=0.2",
            "--set",
            "tune.episode=0.2",
            "--set",
            "tune.cost_window=[0.1, 0.2]",
            "--out",
        ])
        .arg(dir)
        .output()
        .unwrap();
    assert_success(&o);
    dir.join("tune_state.json")
}

/// `sbfc tune --resume dir` after `edit` changed its checkpoint.
fn resume_edited(dir: &Path, edit: impl Fn(&mut serde_json::Value)) -> Output {
    let path = short_tuning(dir);
    let mut state = common::read_json(&path);
    edit(&mut state);
    std::fs::write(&path, serde_json::to_string(&state).unwrap()).unwrap();
    sbfc()
        .args([
            "tune",
            "--generations",
            "2",
            "--no-run",
            "--quiet",
            "--resume",
        ])
        .arg(dir)
        .output()
        .unwrap()
}

#[test]
fn resume_rejects_a_nan_gain() {
    let dir = scratch("resume-nan");
    let o = resume_edited(dir.path(), |s| {
        s["checkpoint"]["population"]["x"][1] = "NaN".into();
    });
    assert_error(
        &o,
        &[
            "tune_state.json",
            "`integrity`",
            "changed after sbfc wrote it",
        ],
    );
}

#[test]
fn resume_rejects_a_foreign_version() {
    let dir = scratch("resume-version");
    let o = resume_edited(dir.path(), |s| s["sbfc_version"] = "0.0.1-other".into());
    assert_error(&o, &["`sbfc_version`", "written by sbfc 0.0.1-other"]);
}

#[test]
fn resume_rejects_edited_state() {
    let dir = scratch("resume-edited");
    let o = resume_edited(dir.path(), |s| {
        s["checkpoint"]["population"]["cost"][1] = "-1".into();
    });
    assert_error(&o, &["`integrity`", "changed after sbfc wrote it"]);
    let o = resume_edited(dir.path(), |s| {
        s.as_object_mut().unwrap().remove("integrity");
    });
    assert_error(&o, &["`integrity`", "no integrity hash"]);
    // Rewritten by another JSON writer but not changed: resumes.
    let o = resume_edited(dir.path(), |_| {});
    assert_success(&o);
}

/// A minimal scenario of the URDF at `urdf`, written to `dir`.
fn urdf_scenario(dir: &Path, urdf: &Path) -> PathBuf {
    let path = dir.join("urdf.toml");
    let text = format!(
        "name = \"urdf\"\n[robot]\nurdf = {:?}\n[controller]\n\
         [reference]\nkind = \"sinusoid\"\namplitude = [0.1, 0.1]\n",
        urdf.display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_scenario_of_a_urdf_with_a_welded_non_physical_link_warns_and_loads() {
    let dir = scratch("welded-warning");
    let urdf =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/urdf/welded_antenna.urdf");
    let o = sbfc()
        .arg("check")
        .arg(urdf_scenario(dir.path(), &urdf))
        .output()
        .unwrap();
    assert_success(&o);
    let err = stderr(&o);
    assert!(
        err.contains("warning: ")
            && err.contains("`robot.urdf`")
            && err.contains("link `antenna`")
            && err.contains("welded to the root"),
        "{err}"
    );
}

#[test]
fn endless_urdf_file_is_refused() {
    let dir = scratch("endless-urdf");
    let o = sbfc()
        .arg("check")
        .arg(urdf_scenario(dir.path(), Path::new("/dev/zero")))
        .output()
        .unwrap();
    assert_error(
        &o,
        &[
            "`robot.urdf`",
            "/dev/zero",
            "larger than the 64 MiB a URDF file may have",
        ],
    );
}
