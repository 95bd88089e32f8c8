//! The baselines' control steps do not allocate (STYLE testing pyramid 6): a counting global
//! allocator — alone in this test binary — counts this thread's allocations while switched on.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::control::{
    ComputedTorque, ComputedTorqueGains, ControlInput, Controller, Humaloja2021, Humaloja2021Gains,
    Humaloja2021Options, PdGravity, PdGravityGains, Su2020, Su2020Gains,
};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{ChainOptions, Manipulator, SerialChain, TwoLink};
use sbfc::reference::{Omega, Reference};
use sbfc::sim::{Plant, Simulator, StateBound, Task};

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    if ON.try_with(Cell::get).unwrap_or(false) {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note();
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(f: impl FnOnce()) -> u64 {
    COUNT.with(|c| c.set(0));
    ON.with(|on| on.set(true));
    f();
    ON.with(|on| on.set(false));
    COUNT.with(Cell::get)
}

/// `step` and `signals` of a controller, called directly on varying samples, allocate nothing
/// once `init_state` has run (including the first sample, which starts integrators/observers).
fn assert_step_does_not_allocate<C: Controller>(name: &str, c: &C) {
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
                ts: 1e-4,
                q: &q,
                qd: &qd,
                q_d: &q_d,
                qd_d: &qd_d,
                qdd_d: &qdd_d,
            };
            c.signals(&state, &x, &mut sig);
            c.step(&mut state, &x, &mut tc);
        }
    });
    assert_eq!(count, 0, "{name}");
    assert!(tc.iter().all(|v| v.is_finite()), "{name}: {tc:?}");
}

#[test]
fn baseline_steps_do_not_allocate() {
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
    let arm = TwoLink::cdc2024();
    assert_step_does_not_allocate(
        "computed_torque",
        &ComputedTorque::new(arm.clone(), ComputedTorqueGains::DEFAULT).unwrap(),
    );
    assert_step_does_not_allocate(
        "pd_gravity",
        &PdGravity::new(arm.clone(), PdGravityGains::DEFAULT).unwrap(),
    );
    assert_step_does_not_allocate(
        "su2020",
        &Su2020::new(arm.clone(), Su2020Gains::DEFAULT).unwrap(),
    );
    assert_step_does_not_allocate(
        "humaloja2021",
        &Humaloja2021::new(
            &arm,
            Humaloja2021Gains::DEFAULT,
            Humaloja2021Options::default(),
        )
        .unwrap(),
    );
}

/// The model-based baselines on a URDF chain (UR5, 6 DoF): their workspace lives in their state.
#[test]
fn baseline_steps_do_not_allocate_on_a_urdf_chain() {
    let text = include_str!("../../../fixtures/urdf/ur5_robot.urdf");
    let chain = SerialChain::from_urdf_str(text, &ChainOptions::default()).unwrap();
    assert_eq!(chain.dof(), 6);
    assert_step_does_not_allocate(
        "computed_torque (urdf)",
        &ComputedTorque::new(chain.clone(), ComputedTorqueGains::DEFAULT).unwrap(),
    );
    assert_step_does_not_allocate(
        "pd_gravity (urdf)",
        &PdGravity::new(chain.clone(), PdGravityGains::DEFAULT).unwrap(),
    );
    assert_step_does_not_allocate(
        "su2020 (urdf)",
        &Su2020::new(chain, Su2020Gains::DEFAULT).unwrap(),
    );
}

/// Each baseline in the full closed loop (faults, limit, disturbance, RK4): `Simulator::step`
/// allocates nothing after set-up.
#[test]
fn baselines_in_the_closed_loop_do_not_allocate() {
    let arm = TwoLink::cdc2024();
    let plant = Plant {
        robot: arm.clone(),
        actuators: Actuators::new(
            vec![
                JointFaults::new(vec![FaultEvent {
                    start: 0.1,
                    end: None,
                    epsilon_max: 0.85,
                    gamma: 5.0,
                    t_sat: 15.0,
                }])
                .unwrap(),
                JointFaults::healthy(),
            ],
            vec![TorqueLimit::CDC2024; 2],
        )
        .unwrap(),
        disturbance: Disturbance::Cdc2024,
        entry: Entry::Torque,
    };
    let task = Task {
        reference: Reference::cdc2024(Omega::PiOver4),
        q0: vec![0.0; 2],
        qd0: vec![0.0; 2],
        dt: 1e-4,
        duration: 1.0,
        control_every: 1,
        bound: StateBound::default(),
    };
    fn check<C: Controller>(name: &str, plant: &Plant<TwoLink>, task: &Task, c: &C) {
        let mut sim = Simulator::new(plant, task).unwrap();
        let mut state = sim.initial_state(c).unwrap();
        let n = allocations(|| {
            for _ in 0..5_000 {
                sim.step(c, &mut state, &mut ()).unwrap();
            }
        });
        assert_eq!(n, 0, "{name}");
    }
    check(
        "computed_torque",
        &plant,
        &task,
        &ComputedTorque::new(arm.clone(), ComputedTorqueGains::DEFAULT).unwrap(),
    );
    check(
        "pd_gravity",
        &plant,
        &task,
        &PdGravity::new(arm.clone(), PdGravityGains::DEFAULT).unwrap(),
    );
    check(
        "su2020",
        &plant,
        &task,
        &Su2020::new(arm.clone(), Su2020Gains::DEFAULT).unwrap(),
    );
    check(
        "humaloja2021",
        &plant,
        &task,
        &Humaloja2021::new(
            &arm,
            Humaloja2021Gains::DEFAULT,
            Humaloja2021Options::default(),
        )
        .unwrap(),
    );
}
