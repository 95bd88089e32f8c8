//! `sbfc compare`: every controller on one scenario, a table and an overlaid plot; controllers
//! that exist only for the two-link arm are refused for URDF robots.

use std::path::Path;
use std::process::Command;

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn compares_every_controller_on_cdc2024() {
    let out = std::env::temp_dir().join(format!("sbfc-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let kinds = "sbfc,humaloja2021,su2020,computed_torque,pd_gravity";
    let o = Command::new(env!("CARGO_BIN_EXE_sbfc"))
        .arg("compare")
        .arg(repo().join("scenarios/cdc2024.toml"))
        .args([
            "--controllers",
            kinds,
            "--quiet",
            "--set",
            "simulation.duration=1",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    for k in kinds.split(',') {
        assert!(md.contains(&format!("| {k} | healthy |")), "{k} missing");
        assert!(out.join(k).join("summary.json").is_file());
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    assert_eq!(json.as_array().unwrap().len(), 5);
    assert!(out.join("compare_tracking_error.png").is_file());
}

#[test]
fn two_link_only_controllers_are_refused_for_urdf_robots() {
    let o = Command::new(env!("CARGO_BIN_EXE_sbfc"))
        .arg("compare")
        .arg(repo().join("scenarios/ur5_faults.toml"))
        .args(["--controllers", "sbfc,humaloja2021", "--quiet"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("only for the planar two-link arm"), "{err}");
}
