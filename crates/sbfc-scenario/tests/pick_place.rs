//! `scenarios/panda_pick_place.toml`, the realistic Panda move (docs/realism.md): every section
//! of it reaches the simulator, and ideal sensing is a different, equally reproducible run.

use std::path::PathBuf;

use sbfc::sim::Outcome;
use sbfc_scenario::Scenario;

fn load(overrides: &[&str]) -> Scenario {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda_pick_place.toml");
    // The first 0.4 s: the approach's first waypoint segment (4 000 Panda steps).
    let mut all = vec![
        "simulation.duration=0.4".to_string(),
        "metrics.cost_window=[0.0, 0.4]".to_string(),
    ];
    all.extend(overrides.iter().map(|s| s.to_string()));
    Scenario::load(&path, &all).unwrap()
}

#[test]
fn the_pick_and_place_scenario_sets_up_every_realistic_part() {
    let s = load(&[]);
    let setup = s.setup();
    let task = &setup.task;
    assert_eq!(task.control_every, 10);
    assert!(!task.sensors.is_ideal());
    assert_eq!(task.timing.delay, 1);
    assert_eq!(task.reference.end_time(), Some(9.5));
    assert!(setup.stops.has_position() && setup.stops.has_velocity());
    assert_eq!(setup.payload.map(|p| (p.mass, p.at)), Some((1.5, 3.75)));
}

#[test]
fn realistic_and_ideal_sensing_are_different_reproducible_runs() {
    let run = |overrides: &[&str]| {
        let report = load(overrides).run().unwrap();
        assert!(matches!(report.outcome, Outcome::Completed { k: 4000 }));
        let phase = &report.summary.phases[0];
        assert!(phase.joints.is_some(), "per_joint = true");
        (report.summary.cost.value, phase.rms_e1)
    };
    let realistic = run(&[]);
    assert_eq!(realistic, run(&[]), "the same seed gives the same bits");
    let ideal = run(&["sensors={}", "timing={}"]);
    assert_eq!(ideal, run(&["sensors={}", "timing={}"]));
    assert_ne!(realistic, ideal);
    // Another seed draws other noise.
    assert_ne!(realistic, run(&["seed=1"]));
}
