//! The hot loop does not allocate (SPEC §3 "Its `step` must not allocate"; STYLE testing
//! pyramid 6). A counting global allocator — alone in this test binary — counts the
//! allocations made by the current thread while counting is switched on.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::control::{Adaptation, Controller, Sbfc, SbfcGains};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{Manipulator, TwoLink};
use sbfc::reference::{Omega, Reference};
use sbfc::sim::metrics::{CostAccumulator, CostKind, Recorder};
use sbfc::sim::{Plant, Simulator, StateBound, Task};

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the allocator may run while thread-locals are being torn down.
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

/// Allocations (and frees) made by this thread while running `f`.
fn allocations(f: impl FnOnce()) -> u64 {
    COUNT.with(|c| c.set(0));
    ON.with(|on| on.set(true));
    f();
    ON.with(|on| on.set(false));
    COUNT.with(Cell::get)
}

/// The full cdc2024 closed loop — SBFC (eq. 14–24), faults on both joints (eq. 3–4, incl. a
/// healing and a superseding event), the torque limit (eq. 6–9), the disturbance (eq. 3007),
/// the two-link dynamics and RK4 — allocates nothing in `Simulator::step` over 10 000 steps
/// after set-up, with the `()` observer, a `CostAccumulator` and a pre-sized `Recorder`.
/// The first assertion proves the counter works, so a zero cannot be vacuous.
#[test]
fn simulator_step_does_not_allocate() {
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);

    let faults = vec![
        JointFaults::new(vec![
            FaultEvent {
                start: 0.1,
                end: Some(0.3),
                epsilon_max: 0.85,
                gamma: 5.0,
                t_sat: 15.0,
            },
            FaultEvent {
                start: 0.5,
                end: None,
                epsilon_max: 0.6,
                gamma: 50.0,
                t_sat: 0.0,
            },
        ])
        .unwrap(),
        JointFaults::new(vec![FaultEvent {
            start: 0.2,
            end: None,
            epsilon_max: 0.85,
            gamma: 50.0,
            t_sat: -10.0,
        }])
        .unwrap(),
    ];
    let robot = TwoLink::cdc2024();
    let i_min_inv = robot.inverse_inertia_bound();
    let plant = Plant {
        actuators: Actuators::new(faults, vec![TorqueLimit::CDC2024; 2]).unwrap(),
        robot,
        disturbance: Disturbance::Cdc2024,
        entry: Entry::Torque,
    };
    let task = Task {
        reference: Reference::cdc2024(Omega::PiOver4),
        q0: vec![0.0; 2],
        qd0: vec![0.0; 2],
        dt: 1e-4,
        duration: 3.0,
        control_every: 1,
        bound: StateBound::default(),
    };
    for adaptation in [Adaptation::Euler, Adaptation::Exact] {
        let sbfc = Sbfc::new(2, SbfcGains::CDC2024, i_min_inv, [0.1, 0.1], adaptation).unwrap();
        let mut sim = Simulator::new(&plant, &task).unwrap();

        let mut state = sim.initial_state(&sbfc).unwrap();
        let n = allocations(|| {
            for _ in 0..10_000 {
                sim.step(&sbfc, &mut state, &mut ()).unwrap();
            }
        });
        assert_eq!(n, 0, "{adaptation:?}, `()` observer");
        assert_eq!(state.k, 10_000);

        let mut cost = CostAccumulator::new(CostKind::Rms, (0, 30_000), task.dt);
        let n = allocations(|| {
            for _ in 0..10_000 {
                sim.step(&sbfc, &mut state, &mut cost).unwrap();
            }
        });
        assert_eq!(n, 0, "{adaptation:?}, CostAccumulator");
        assert!(cost.cost().is_finite());

        let mut rec = Recorder::new(2, task.dt, 10_000, sbfc.signal_info());
        let n = allocations(|| {
            for _ in 0..10_000 {
                sim.step(&sbfc, &mut state, &mut rec).unwrap();
            }
        });
        assert_eq!(n, 0, "{adaptation:?}, pre-sized Recorder");
        assert_eq!(rec.len(), 10_000);
        // The faults and the limit were active during the counted steps.
        assert!(state.q.iter().all(|q| q.is_finite()));
    }
}

/// The pieces on their own, called directly: `Sbfc::step`, `Actuators::apply`, the two-link
/// `forward_dynamics`/`inverse_dynamics`/`mass_matrix`.
#[test]
fn components_do_not_allocate() {
    let robot = TwoLink::cdc2024();
    let sbfc = Sbfc::new(2, SbfcGains::CDC2024, 4.745, [0.1, 0.1], Adaptation::Euler).unwrap();
    let act = Actuators::new(
        vec![
            JointFaults::new(vec![FaultEvent {
                start: 0.0,
                end: Some(1.0),
                epsilon_max: 0.5,
                gamma: 3.0,
                t_sat: 2.0,
            }])
            .unwrap(),
            JointFaults::healthy(),
        ],
        vec![TorqueLimit::CDC2024; 2],
    )
    .unwrap();
    let mut out = act.output();
    let mut s = sbfc.init_state();
    let (mut tc, mut qdd, mut tau, mut m) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 4]);
    let mut ws = robot.workspace();
    let n = allocations(|| {
        for k in 0..10_000 {
            let t = k as f64 * 1e-4;
            let q = [t.sin(), t.cos()];
            let qd = [0.3, -0.1];
            let x = sbfc::control::ControlInput {
                t,
                ts: 1e-4,
                q: &q,
                qd: &qd,
                q_d: &[0.0, 0.0],
                qd_d: &[0.0, 0.0],
                qdd_d: &[0.0, 0.0],
            };
            sbfc.step(&mut s, &x, &mut tc);
            act.apply(t, &tc, &mut out);
            robot.forward_dynamics(&mut ws, &q, &qd, &out.s, &mut qdd);
            robot.inverse_dynamics(&mut ws, &q, &qd, &qdd, &mut tau);
            robot.mass_matrix(&mut ws, &q, &mut m);
        }
    });
    assert_eq!(n, 0);
    assert!(tau.iter().all(|v| v.is_finite()));
}
