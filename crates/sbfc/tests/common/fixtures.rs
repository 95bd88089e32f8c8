//! The paper's case study (`sbfc::case_study`) in the variants the tests and benchmarks run:
//! the `cdc2024` arm with other fault schedules or healthy, shortened tasks, and plain
//! sinusoidal references for other robots; the UR5 and Panda URDF chains and the Panda
//! benchmark's closed loop. Benchmarks include this file with `#[path]`.

#![allow(dead_code)]

use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::case_study;
use sbfc::control::{Adaptation, Sbfc, SbfcGains};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::urdf::{ChainOptions, SerialChain};
use sbfc::dynamics::{Manipulator, TwoLink};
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

/// UR5 (`fixtures/urdf/ur5_robot.urdf`): six revolute joints.
pub fn ur5() -> SerialChain {
    let urdf = include_str!("../../../../fixtures/urdf/ur5_robot.urdf");
    SerialChain::from_urdf_str(urdf, &ChainOptions::default()).expect("UR5 loads")
}

/// The Panda arm (`fixtures/urdf/panda.urdf`) with its two finger joints locked at 0: seven
/// revolute joints.
pub fn panda() -> SerialChain {
    let urdf = include_str!("../../../../fixtures/urdf/panda.urdf");
    let options = ChainOptions {
        locked_joints: vec![
            ("panda_finger_joint1".into(), 0.0),
            ("panda_finger_joint2".into(), 0.0),
        ],
        ..ChainOptions::default()
    };
    SerialChain::from_urdf_str(urdf, &options).expect("Panda loads")
}

/// The middle of each joint's position range (rad; 0 without one): where the URDF tasks
/// centre their sines.
pub fn mid_range(robot: &SerialChain) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .map(|j| j.position.map_or(0.0, |(lo, hi)| 0.5 * (lo + hi)))
        .collect()
}

/// The dynamics benches' state `(q, q̇, q̈, τ)`: fixed, generic, inside the joint limits.
pub fn bench_state(robot: &SerialChain) -> [Vec<f64>; 4] {
    let n = robot.dof();
    let q = robot
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let (lo, hi) = j.sample_range();
            lo + (hi - lo) * (0.2 + 0.09 * i as f64)
        })
        .collect();
    let qd = (0..n).map(|i| 0.7 - 0.3 * i as f64).collect();
    let qdd = (0..n).map(|i| -1.5 + 0.5 * i as f64).collect();
    let tau = (0..n).map(|i| 5.0 - 1.3 * i as f64).collect();
    [q, qd, qdd, tau]
}

/// A URDF arm on its effort limits (`|T| ≤` effort), `fault` on joint 2 and the others
/// healthy, `disturbance` at torque level.
pub fn urdf_plant(
    robot: SerialChain,
    fault: JointFaults,
    disturbance: Disturbance,
) -> Plant<SerialChain> {
    let n = robot.dof();
    let limits = TorqueLimit::from_effort_limits(robot.joints()).unwrap();
    let mut faults = vec![JointFaults::healthy(); n];
    faults[1] = fault;
    Plant {
        actuators: Actuators::new(faults, limits).unwrap(),
        robot,
        disturbance,
        entry: Entry::Torque,
        stops: Default::default(),
        payload: None,
    }
}

/// Sines of 0.2 rad at 1 rad/s about `offsets` (rad), from rest at `q0`, at 10 kHz for
/// `duration` s.
pub fn urdf_task(offsets: &[f64], q0: Vec<f64>, duration: f64) -> Task {
    Task {
        reference: sine_reference(offsets, 0.2, 1.0),
        qd0: vec![0.0; q0.len()],
        q0,
        ..task(duration)
    }
}

/// SBFC gains that track on the Panda (its benchmarks).
pub const PANDA_GAINS: SbfcGains = SbfcGains {
    delta1: 200.0,
    delta2: 46.45,
    zeta1: 10.0,
    zeta2: 10.0,
    sigma1: 20.0,
    sigma2: 8.487,
    k1: 0.1,
    k2: 10.0,
};

/// The Panda benchmark for `duration` s: a fault on joint 2 from `t = 0` (ε_max = 0.5,
/// γ = 50 1/s, stuck at 5 N·m), viscous and Coulomb friction (0.5, 0.2), sines about
/// mid-range from there; SBFC with [`PANDA_GAINS`] and Euler adaptation.
pub fn panda_case(duration: f64) -> (Plant<SerialChain>, Task, Sbfc) {
    let robot = panda();
    let n = robot.dof();
    let fault = JointFaults::new(vec![FaultEvent {
        start: 0.0,
        end: None,
        epsilon_max: 0.5,
        gamma: 50.0,
        t_sat: 5.0,
    }])
    .unwrap();
    let offsets = mid_range(&robot);
    let i_min_inv = robot.inverse_inertia_bound();
    let plant = urdf_plant(robot, fault, friction(n, 0.5, 0.2, 0.0, 0.0));
    let task = urdf_task(&offsets, offsets.clone(), duration);
    let sbfc = Sbfc::new(n, PANDA_GAINS, i_min_inv, [0.1, 0.1], Adaptation::Euler).unwrap();
    (plant, task, sbfc)
}
