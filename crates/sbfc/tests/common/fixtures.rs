//! The paper's case study (`sbfc::case_study`) in the variants the tests and benchmarks run:
//! the `cdc2024` arm with other fault schedules or healthy, shortened tasks, and plain
//! sinusoidal references for other robots. Benchmarks include this file with `#[path]`.

#![allow(dead_code)]

use sbfc::actuator::{Actuators, JointFaults, TorqueLimit};
use sbfc::case_study;
use sbfc::control::Sbfc;
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::TwoLink;
use sbfc::reference::{Omega, Reference, Sinusoid};
use sbfc::sim::{Plant, Task};

#[allow(unused_imports)]
pub use case_study::fault;

/// The `cdc2024` arm with ±80 N·m limits, the disturbance of eq. 3007 at torque level and
/// `faults` (one per joint).
pub fn cdc2024_plant(faults: Vec<JointFaults>) -> Plant<TwoLink> {
    Plant {
        robot: TwoLink::cdc2024(),
        actuators: Actuators::new(faults, vec![TorqueLimit::CDC2024; 2]).unwrap(),
        disturbance: Disturbance::Cdc2024,
        entry: Entry::Torque,
        stops: Default::default(),
        payload: None,
    }
}

/// [`cdc2024_plant`] without faults.
pub fn healthy_cdc2024_plant() -> Plant<TwoLink> {
    cdc2024_plant(vec![JointFaults::healthy(); 2])
}

/// The case study's reference with ω = π/4, from rest at 10 kHz, for `duration` s.
pub fn task(duration: f64) -> Task {
    case_study::task(Omega::PiOver4, duration)
}

/// The case study with ω = π/4 for `duration` s: the paper's fault schedule, and SBFC with
/// the paper's gains.
pub fn case_study(duration: f64) -> (Plant<TwoLink>, Task, Sbfc) {
    let plant = case_study::plant(case_study::FAULT_ONSETS);
    let sbfc = case_study::sbfc(&plant.robot);
    (plant, task(duration), sbfc)
}

/// `q_d,i(t) = offsets[i] + amplitude · sin(omega t)` on every joint.
pub fn sine_reference(offsets: &[f64], amplitude: f64, omega: f64) -> Reference {
    let joint = |offset| Sinusoid {
        offset,
        amplitude,
        omega,
        phase: 0.0,
    };
    Reference::new(offsets.iter().copied().map(joint).collect()).unwrap()
}

/// Viscous and Coulomb friction plus a sinusoidal torque (N·m, N·m, N·m, rad/s), the same on
/// each of `n` joints.
pub fn friction(n: usize, viscous: f64, coulomb: f64, amplitude: f64, omega: f64) -> Disturbance {
    Disturbance::Friction {
        viscous: vec![viscous; n],
        coulomb: vec![coulomb; n],
        amplitude: vec![amplitude; n],
        omega: vec![omega; n],
    }
}
