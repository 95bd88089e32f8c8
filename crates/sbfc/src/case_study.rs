//! The paper's case study (Section IV) as library objects, for Rust users, tests and benchmarks:
//! the `cdc2024` two-link arm with ±80 N·m limits; the fault schedule of docs/actuators.md, D4
//! (joint 1 incipient, ε_max 0.85, γ 0.5, stuck at 15 N·m; joint 2 abrupt, ε_max 0.85, γ 50, stuck
//! at −10 N·m); the disturbance of eq. 3007 at torque level; the reference of eq. 30007 from
//! q(0) = q̇(0) = 0 at 10 kHz; SBFC with the paper's gains. `scenarios/cdc2024.toml` is the same
//! study as a file.
//!
//! ```
//! use sbfc::case_study;
//! use sbfc::reference::Omega;
//! use sbfc::sim::{metrics::{CostAccumulator, CostKind}, Simulator};
//!
//! let plant = case_study::plant(case_study::FAULT_ONSETS);
//! let task = case_study::task(Omega::PiOver4, 1.0);
//! let sbfc = case_study::sbfc(&plant.robot);
//! let mut cost = CostAccumulator::new(CostKind::Rms, (0, task.steps()), task.dt);
//! Simulator::new(&plant, &task)?.run(&sbfc, &mut cost)?;
//! assert!(cost.cost().is_finite());
//! # Ok::<(), sbfc::Error>(())
//! ```

use crate::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use crate::control::{Adaptation, Sbfc, SbfcGains};
use crate::disturbance::{Disturbance, Entry};
use crate::dynamics::{Manipulator, TwoLink};
use crate::reference::{Omega, Reference};
use crate::sim::{Plant, StateBound, Task};

/// The onsets (s) of the joint-1 and joint-2 faults in the paper's schedule.
pub const FAULT_ONSETS: (f64, f64) = (10.0, 15.0);

/// One permanent fault of the paper's kind from `start` (s): ε_max = 0.85, rate `gamma` (1/s),
/// stuck torque `t_sat` (N·m) (eq. 3–4).
pub fn fault(start: f64, gamma: f64, t_sat: f64) -> JointFaults {
    JointFaults::new(vec![FaultEvent {
        start,
        end: None,
        epsilon_max: 0.85,
        gamma,
        t_sat,
    }])
    .expect("valid fault events")
}

/// The two actuators' faults, with the given onsets (joint 1, joint 2).
pub fn faults(onsets: (f64, f64)) -> Vec<JointFaults> {
    vec![fault(onsets.0, 0.5, 15.0), fault(onsets.1, 50.0, -10.0)]
}

/// The arm, its faulty limited actuators and the disturbance.
pub fn plant(onsets: (f64, f64)) -> Plant<TwoLink> {
    Plant {
        robot: TwoLink::cdc2024(),
        actuators: Actuators::new(faults(onsets), vec![TorqueLimit::CDC2024; 2])
            .expect("one per joint"),
        disturbance: Disturbance::Cdc2024,
        entry: Entry::Torque,
        stops: Default::default(),
        payload: None,
    }
}

/// The reference with the given reading of ω, from rest at q = 0, at 10 kHz for `duration` s.
pub fn task(omega: Omega, duration: f64) -> Task {
    Task {
        reference: Reference::cdc2024(omega),
        q0: vec![0.0; 2],
        qd0: vec![0.0; 2],
        dt: 1e-4,
        duration,
        control_every: 1,
        bound: StateBound::default(),
        sensors: Default::default(),
        timing: Default::default(),
    }
}

/// SBFC with the paper's gains, `I_min = auto`, φ̂(0) = (0.1, 0.1), forward Euler.
pub fn sbfc(robot: &TwoLink) -> Sbfc {
    Sbfc::new(
        2,
        SbfcGains::CDC2024,
        robot.inverse_inertia_bound(),
        [0.1, 0.1],
        Adaptation::Euler,
    )
    .expect("the paper's gains are valid")
}
