//! The baselines' control steps do not allocate (docs/controller.md, "No allocation"): a counting global
//! allocator — alone in this test binary — counts this thread's allocations while switched on.

#[path = "common/alloc_counter.rs"]
mod alloc_counter;
mod common;

use alloc_counter::{allocations, assert_counter_counts};
use common::baselines::{Baselines, ControllerCheck};
use common::fixtures::{cdc2024_plant, fault, task};
use sbfc::actuator::JointFaults;
use sbfc::control::{ControlInput, Tunable};
use sbfc::dynamics::{ChainOptions, Manipulator, SerialChain, TwoLink};
use sbfc::sim::{Plant, Simulator, Task};

/// `step` and `signals` of a controller, called directly on varying samples, allocate nothing
/// once `init_state` has run (including the first sample, which starts integrators/observers).
/// The field is appended to each controller's name.
struct StepDoesNotAllocate(&'static str);

impl ControllerCheck for StepDoesNotAllocate {
    fn check<C: Tunable>(&mut self, name: &str, c: &C) {
        let name = format!("{name}{}", self.0);
        let n = c.dof();
        let mut state = c.init_state();
        let mut tc = vec![0.0; n];
        let mut sig = vec![0.0; c.signal_info().len()];
        let (mut q, mut qd, mut q_d, mut qd_d, mut qdd_d) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
        );
        let count = allocations(|| {
            for k in 0..10_000 {
                let t = k as f64 * 1e-4;
                for i in 0..n {
                    let w = 1.0 + i as f64;
                    q[i] = (w * t).sin();
                    qd[i] = w * (w * t).cos();
                    q_d[i] = 0.9 * q[i];
                    qd_d[i] = 0.9 * qd[i];
                    qdd_d[i] = -w * w * q_d[i];
                }
                let x = ControlInput {
                    t,
                    ..common::input(1e-4, &q, &qd, &q_d, &qd_d, &qdd_d)
                };
                c.signals(&state, &x, &mut sig);
                c.step(&mut state, &x, &mut tc);
            }
        });
        assert_eq!(count, 0, "{name}");
        assert!(tc.iter().all(|v| v.is_finite()), "{name}: {tc:?}");
    }
}

#[test]
fn baseline_steps_do_not_allocate() {
    assert_counter_counts();
    Baselines::defaults(&TwoLink::cdc2024()).each(&mut StepDoesNotAllocate(""));
}

/// The model-based baselines on a URDF chain (UR5, 6 DoF): their workspace lives in their state.
#[test]
fn baseline_steps_do_not_allocate_on_a_urdf_chain() {
    let text = include_str!("../../../fixtures/urdf/ur5_robot.urdf");
    let chain = SerialChain::from_urdf_str(text, &ChainOptions::default()).unwrap();
    assert_eq!(chain.dof(), 6);
    let baselines = Baselines::defaults(&chain);
    assert!(baselines.humaloja2021.is_none());
    baselines.each(&mut StepDoesNotAllocate(" (urdf)"));
}

/// In the full closed loop, `Simulator::step` allocates nothing after set-up.
struct LoopDoesNotAllocate<'a> {
    plant: &'a Plant<TwoLink>,
    task: &'a Task,
}

impl ControllerCheck for LoopDoesNotAllocate<'_> {
    fn check<C: Tunable>(&mut self, name: &str, c: &C) {
        let mut sim = Simulator::new(self.plant, self.task).unwrap();
        let mut state = sim.initial_state(c).unwrap();
        let n = allocations(|| {
            for _ in 0..5_000 {
                sim.step(c, &mut state, &mut ()).unwrap();
            }
        });
        assert_eq!(n, 0, "{name}");
    }
}

/// Each baseline in the full closed loop (faults, limit, disturbance, RK4).
#[test]
fn baselines_in_the_closed_loop_do_not_allocate() {
    let plant = cdc2024_plant(vec![fault(0.1, 5.0, 15.0), JointFaults::healthy()]);
    let task = task(1.0);
    Baselines::defaults(&plant.robot).each(&mut LoopDoesNotAllocate {
        plant: &plant,
        task: &task,
    });
}
