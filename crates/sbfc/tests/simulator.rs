//! The fixed-step simulator (docs/simulation.md): RK4 order, disturbance at stage times, zero-order hold,
//! energy conservation, determinism, divergence, interruption, the `t_k = k·dt` grid.

mod common;

use std::ops::ControlFlow;

use common::fixtures::{self, cdc2024_plant, fault, friction, sine_reference};
use sbfc::Error;
use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::case_study;
use sbfc::control::{Adaptation, ControlInput, Controller, Sbfc, SbfcGains};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{Joint, JointKind, Manipulator, TwoLink};
use sbfc::reference::Reference;
use sbfc::sim::{Observer, Outcome, Plant, Quantity, Sample, Simulator, StateBound, Task};

// ---------------------------------------------------------------------------------------------
// Test fixtures
// ---------------------------------------------------------------------------------------------

/// `n` decoupled mass–spring joints, `m_i q̈_i + k_i q_i = τ_i`: exact solutions are known.
#[derive(Clone, Debug)]
struct Springs {
    m: Vec<f64>,
    k: Vec<f64>,
    joints: Vec<Joint>,
}

impl Springs {
    fn new(m: &[f64], k: &[f64]) -> Self {
        let joints = (0..m.len())
            .map(|i| Joint {
                name: format!("j{i}"),
                kind: JointKind::Prismatic,
                position: None,
                velocity: None,
                effort: None,
            })
            .collect();
        Self {
            m: m.to_vec(),
            k: k.to_vec(),
            joints,
        }
    }
}

impl Manipulator for Springs {
    type Workspace = ();
    fn dof(&self) -> usize {
        self.m.len()
    }
    fn with_mass_scale(&self, factor: f64) -> Self {
        Self::new(
            &self.m.iter().map(|m| m * factor).collect::<Vec<_>>(),
            &self.k,
        )
    }
    fn workspace(&self) {}
    fn joints(&self) -> &[Joint] {
        &self.joints
    }
    fn mass_matrix(&self, _: &mut (), _q: &[f64], m: &mut [f64]) {
        let n = self.dof();
        m.fill(0.0);
        for i in 0..n {
            m[i + n * i] = self.m[i];
        }
    }
    fn nonlinear_effects(&self, ws: &mut (), q: &[f64], _qd: &[f64], h: &mut [f64]) {
        self.gravity_torque(ws, q, h);
    }
    fn gravity_torque(&self, _: &mut (), q: &[f64], g: &mut [f64]) {
        for i in 0..self.dof() {
            g[i] = self.k[i] * q[i];
        }
    }
    fn inverse_dynamics(&self, _: &mut (), q: &[f64], _: &[f64], qdd: &[f64], tau: &mut [f64]) {
        for i in 0..self.dof() {
            tau[i] = self.m[i] * qdd[i] + self.k[i] * q[i];
        }
    }
    fn forward_dynamics(&self, _: &mut (), q: &[f64], _: &[f64], tau: &[f64], qdd: &mut [f64]) {
        for i in 0..self.dof() {
            qdd[i] = (tau[i] - self.k[i] * q[i]) / self.m[i];
        }
    }
    fn kinetic_energy(&self, _: &mut (), _: &[f64], qd: &[f64]) -> f64 {
        (0..self.dof())
            .map(|i| 0.5 * self.m[i] * qd[i] * qd[i])
            .sum()
    }
    fn potential_energy(&self, _: &mut (), q: &[f64]) -> f64 {
        (0..self.dof()).map(|i| 0.5 * self.k[i] * q[i] * q[i]).sum()
    }
}

/// Outputs a fixed torque; `T_c = 0` gives the free (unforced) plant.
struct Constant(Vec<f64>);

impl Controller for Constant {
    type State = ();
    fn dof(&self) -> usize {
        self.0.len()
    }
    fn init_state(&self) {}
    fn step(&self, _: &mut (), _: &ControlInput<'_>, tc: &mut [f64]) {
        tc.copy_from_slice(&self.0);
    }
}

/// `T_c = amplitude · sin(c)` with `c` the number of calls so far; asserts the period it sees.
struct Counting {
    n: usize,
    ts: f64,
}

impl Controller for Counting {
    type State = u64;
    fn dof(&self) -> usize {
        self.n
    }
    fn init_state(&self) -> u64 {
        0
    }
    fn step(&self, calls: &mut u64, x: &ControlInput<'_>, tc: &mut [f64]) {
        assert_eq!(x.ts, self.ts, "the controller sees the control period");
        tc.fill((*calls as f64).sin());
        *calls += 1;
    }
}

/// Holding `q_d = 0` on `n` joints.
fn task(n: usize, q0: &[f64], qd0: &[f64], dt: f64, duration: f64) -> Task {
    Task {
        reference: sine_reference(&vec![0.0; n], 0.0, 0.0),
        q0: q0.to_vec(),
        qd0: qd0.to_vec(),
        dt,
        duration,
        control_every: 1,
        bound: StateBound::default(),
        sensors: Default::default(),
        timing: Default::default(),
    }
}

fn healthy<M>(robot: M, n: usize, limit: f64) -> Plant<M> {
    Plant {
        robot,
        actuators: Actuators::healthy(n, TorqueLimit::symmetric(limit).unwrap()),
        disturbance: Disturbance::None,
        entry: Entry::Torque,
        stops: Default::default(),
        payload: None,
    }
}

/// Final state `(q, q̇)` of a full run.
fn final_state<M: Manipulator, C: Controller>(
    plant: &Plant<M>,
    task: &Task,
    c: &C,
) -> (Vec<f64>, Vec<f64>) {
    let mut sim = Simulator::new(plant, task).unwrap();
    let mut state = sim.initial_state(c).unwrap();
    let out = sim.run_until(c, &mut state, task.steps(), &mut ());
    assert_eq!(out, Outcome::Completed { k: task.steps() });
    (state.q, state.qd)
}

/// Observed order `log2(e(h) / e(h/2))` for each halving.
fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

// ---------------------------------------------------------------------------------------------
// Integrator
// ---------------------------------------------------------------------------------------------

/// Classic RK4 is 4th order (docs/simulation.md, step 3): on `q̈ = −ω² q`, exact solution
/// `q = q0 cos ωt + (q̇0/ω) sin ωt`, halving dt divides the error at t = 2 s by ≈ 16.
#[test]
fn rk4_converges_at_order_four() {
    let (m, k) = (2.0_f64, 2.0 * 19.0);
    let w = (k / m).sqrt();
    let plant = healthy(Springs::new(&[m], &[k]), 1, 1e3);
    let (q0, v0, t_end) = (1.0, 0.5, 2.0);
    let exact = q0 * (w * t_end).cos() + v0 / w * (w * t_end).sin();
    let exact_v = -q0 * w * (w * t_end).sin() + v0 * (w * t_end).cos();
    let errors: Vec<f64> = [0.02, 0.01, 0.005]
        .iter()
        .map(|&dt| {
            let (q, qd) = final_state(
                &plant,
                &task(1, &[q0], &[v0], dt, t_end),
                &Constant(vec![0.0]),
            );
            (q[0] - exact).hypot((qd[0] - exact_v) / w)
        })
        .collect();
    for p in orders(&errors) {
        assert!((3.8..=4.2).contains(&p), "order {p}, errors {errors:?}");
    }
    assert!(errors[2] < 1e-7, "{errors:?}");
}

/// The disturbance is evaluated at each RK4 stage's own time (docs/simulation.md, I2): with a forced
/// oscillator `m q̈ + k q = A sin Ωt` (d entering at torque level) or `q̈ = −(k/m) q + A sin Ωt`
/// (`Entry::Acceleration`, eq. 13), the exact solution is
/// `q = C1 cos ωt + C2 sin ωt + B sin Ωt`, `B = a/(ω² − Ω²)` with `a = A/m` or `A`. Using
/// `d(t_k)` for all stages would make the method first order; a wrong entry would not converge.
#[test]
fn time_varying_disturbance_keeps_order_four() {
    let (m, k, amp, big_w) = (2.0_f64, 2.0 * 19.0, 3.0, 7.0);
    let w = (k / m).sqrt();
    for entry in [Entry::Torque, Entry::Acceleration] {
        let plant = Plant {
            robot: Springs::new(&[m], &[k]),
            actuators: Actuators::healthy(1, TorqueLimit::CDC2024),
            disturbance: friction(1, 0.0, 0.0, amp, big_w),
            entry,
            stops: Default::default(),
            payload: None,
        };
        let a = if entry == Entry::Torque { amp / m } else { amp };
        let b = a / (w * w - big_w * big_w);
        let (q0, v0, t_end) = (0.2, -0.3, 2.0);
        let (c1, c2) = (q0, (v0 - b * big_w) / w);
        let (wt, bt) = (w * t_end, big_w * t_end);
        let exact = c1 * wt.cos() + c2 * wt.sin() + b * bt.sin();
        let exact_v = -c1 * w * wt.sin() + c2 * w * wt.cos() + b * big_w * bt.cos();
        let errors: Vec<f64> = [0.02, 0.01, 0.005]
            .iter()
            .map(|&dt| {
                let t = task(1, &[q0], &[v0], dt, t_end);
                let (q, qd) = final_state(&plant, &t, &Constant(vec![0.0]));
                (q[0] - exact).hypot((qd[0] - exact_v) / w)
            })
            .collect();
        for p in orders(&errors) {
            assert!(
                (3.8..=4.2).contains(&p),
                "{entry:?}: order {p}, errors {errors:?}"
            );
        }
    }
}

/// Zero-order hold (docs/simulation.md, step 2): `S(T)` computed at `t_k` from the step-start state is held
/// over `[t_k, t_k+1)`. For a free mass (`k = 0`) the held torque gives a constant acceleration,
/// which RK4 integrates exactly: `q_{k+1} = q_k + h q̇_k + ½ h² τ_k/m`, `q̇_{k+1} = q̇_k + h τ_k/m`
/// with `τ_k = sin(k)` (the `Counting` controller). A one-step delay or a non-held torque fails.
#[test]
fn torque_is_held_over_each_step() {
    let m = 0.5;
    let plant = healthy(Springs::new(&[m], &[0.0]), 1, 1e3);
    let dt = 0.01;
    let t = task(1, &[0.1], &[-0.2], dt, 1.0);
    let (q, qd) = final_state(&plant, &t, &Counting { n: 1, ts: dt });
    let (mut qe, mut ve) = (0.1_f64, -0.2_f64);
    for k in 0..t.steps() {
        let a = (k as f64).sin() / m;
        qe += dt * ve + 0.5 * dt * dt * a;
        ve += dt * a;
    }
    assert!(
        (q[0] - qe).abs() < 1e-12 && (qd[0] - ve).abs() < 1e-12,
        "{q:?} {qd:?} vs {qe} {ve}"
    );
}

/// With `control_every = 3` the controller runs at k = 0, 3, 6, … with `Ts = 3 dt` and `T_c` is
/// held in between (docs/simulation.md, step 1: control_every).
#[test]
fn control_period_multiple_of_dt() {
    struct Tcs(Vec<f64>);
    impl Observer for Tcs {
        fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
            self.0.push(s.tc[0]);
            ControlFlow::Continue(())
        }
    }
    let plant = healthy(Springs::new(&[1.0], &[1.0]), 1, 1e3);
    let mut t = task(1, &[0.0], &[0.0], 1e-3, 0.02);
    t.control_every = 3;
    let mut rec = Tcs(Vec::new());
    let out = Simulator::new(&plant, &t)
        .unwrap()
        .run(&Counting { n: 1, ts: 3e-3 }, &mut rec)
        .unwrap();
    assert_eq!(out, Outcome::Completed { k: 20 });
    for (k, tc) in rec.0.iter().enumerate() {
        assert_eq!(*tc, ((k / 3) as f64).sin(), "k = {k}");
    }
    // The period is what check_period sees: SBFC/Euler with k1σ1 = 7.84 fails at Ts = 0.15.
    let sbfc = Sbfc::new(1, SbfcGains::CDC2024, 1.0, [0.1, 0.1], Adaptation::Euler).unwrap();
    let mut t = task(1, &[0.0], &[0.0], 0.05, 1.0);
    assert!(
        Simulator::new(&plant, &t)
            .unwrap()
            .run(&sbfc, &mut ())
            .is_ok()
    );
    t.control_every = 3;
    let err = Simulator::new(&plant, &t)
        .unwrap()
        .run(&sbfc, &mut ())
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::Invalid {
                field: "k1 sigma1 Ts",
                ..
            }
        ),
        "{err:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// Energy
// ---------------------------------------------------------------------------------------------

/// With τ = 0 and d = 0 the two-link arm is conservative: over 10 s at dt = 1e-4 from a moving
/// start, `|E − E0| ≤ 1e-6 · max(|E0|, (m1 + m2) g (l1 + l2))` at every sample. This checks
/// that `M`, `C q̇` and `G` are mutually consistent (a wrong Coriolis term pumps energy) and
/// that the simulator's RK4 integrates them. The arm must really move (KE swings by > 1 J).
#[test]
fn energy_is_conserved_without_torque() {
    struct Energy<'a> {
        arm: &'a TwoLink,
        e0: Option<f64>,
        max_dev: f64,
        ke: (f64, f64),
        samples: u64,
    }
    impl Observer for Energy<'_> {
        fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
            assert_eq!(s.actuators.s, [0.0, 0.0]);
            let ke = self
                .arm
                .kinetic_energy(&mut self.arm.workspace(), s.q, s.qd);
            let e = ke + self.arm.potential_energy(&mut self.arm.workspace(), s.q);
            let e0 = *self.e0.get_or_insert(e);
            self.max_dev = self.max_dev.max((e - e0).abs());
            self.ke = (self.ke.0.min(ke), self.ke.1.max(ke));
            self.samples += 1;
            ControlFlow::Continue(())
        }
    }
    let arms = [
        TwoLink::cdc2024(),
        TwoLink::new([1.7, 0.9], [1.1, 0.7], [0.45, 0.3], [0.12, 0.05], 9.81).unwrap(),
    ];
    for arm in &arms {
        let plant = healthy(arm.clone(), 2, 80.0);
        let t = task(2, &[0.3, -0.5], &[1.5, -2.0], 1e-4, 10.0);
        let mut obs = Energy {
            arm,
            e0: None,
            max_dev: 0.0,
            ke: (f64::INFINITY, 0.0),
            samples: 0,
        };
        let out = Simulator::new(&plant, &t)
            .unwrap()
            .run(&Constant(vec![0.0; 2]), &mut obs)
            .unwrap();
        assert_eq!(out, Outcome::Completed { k: 100_000 });
        assert_eq!(obs.samples, 100_000);
        let e0 = obs.e0.unwrap();
        let scale = e0.abs().max(
            (arm.masses()[0] + arm.masses()[1])
                * arm.gravity()
                * (arm.lengths()[0] + arm.lengths()[1]),
        );
        assert!(
            obs.max_dev <= 1e-6 * scale,
            "|E − E0| = {} (E0 = {e0})",
            obs.max_dev
        );
        assert!(
            obs.ke.1 - obs.ke.0 > 1.0,
            "the arm moves: KE in {:?}",
            obs.ke
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Determinism, time grid, stops
// ---------------------------------------------------------------------------------------------

/// Every bit of every sample, for bit-identity comparisons.
#[derive(Default)]
struct Bits(Vec<u64>);

impl Observer for Bits {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        self.0.push(s.k);
        self.0.push(s.t.to_bits());
        let a = s.actuators;
        let all: [&[f64]; 13] = [
            s.q,
            s.qd,
            s.q_d,
            s.qd_d,
            s.e1,
            s.e2,
            s.tc,
            s.signals,
            &a.epsilon,
            &a.t,
            &a.s,
            &a.lambda_bar,
            &a.s_max,
        ];
        for v in all {
            self.0.extend(v.iter().map(|x| x.to_bits()));
        }
        ControlFlow::Continue(())
    }
}

fn cdc2024_faulty_plant() -> Plant<TwoLink> {
    let healing = JointFaults::new(vec![FaultEvent {
        start: 0.2,
        end: Some(0.4),
        epsilon_max: 0.85,
        gamma: 50.0,
        t_sat: -10.0,
    }])
    .unwrap();
    cdc2024_plant(vec![fault(0.1, 0.5, 15.0), healing])
}

/// Determinism (docs/simulation.md): the same closed loop (SBFC, faults, disturbance, saturation) run
/// twice gives bit-identical samples; so does reusing one simulator, and resuming a run in
/// chunks with `run_until` (state is all in `LoopState`, nothing hidden in the simulator).
#[test]
fn closed_loop_is_bit_identical() {
    let plant = cdc2024_faulty_plant();
    let task = fixtures::task(0.5);
    let sbfc = case_study::sbfc(&plant.robot);
    let run = || {
        let mut b = Bits::default();
        let out = Simulator::new(&plant, &task)
            .unwrap()
            .run(&sbfc, &mut b)
            .unwrap();
        assert_eq!(out, Outcome::Completed { k: 5000 });
        b.0
    };
    let first = run();
    assert_eq!(first, run());

    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut again = Bits::default();
    sim.run(&sbfc, &mut Bits::default()).unwrap();
    sim.run(&sbfc, &mut again).unwrap();
    assert_eq!(first, again.0, "a reused simulator starts afresh");

    let mut chunks = Bits::default();
    let mut state = sim.initial_state(&sbfc).unwrap();
    for k_end in [1, 1234, 1234, 4000, 5000] {
        let out = sim.run_until(&sbfc, &mut state, k_end, &mut chunks);
        assert_eq!(out, Outcome::Completed { k: k_end });
    }
    assert_eq!(first, chunks.0, "resumed in chunks");
    // The run did saturate and the faults did act, so the comparison covers those paths.
    let mut rec = sbfc::sim::metrics::Recorder::new(2, 1e-4, 5000, sbfc.signal_info());
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut rec)
        .unwrap();
    let st = rec.stability(None);
    assert!(st.lambda_bar_min.unwrap() < 0.05, "saturated: {st:?}");
    assert_eq!(st.lemma1, Some(true));
}

/// `t_k = k · dt`, never accumulated (docs/simulation.md, step 0): with dt = 0.1 over 1000 steps every
/// sample time is bitwise `k as f64 * dt`, where `t += dt` drifts (checked, so the test can
/// fail); `N = round(T/dt)` (0.3/0.1 = 2.9999999999999996 → 3 steps, not 2).
/// The workspaces' trigonometric caches hide no state: a simulator that first ran another
/// controller (other gains) from another state gives the same bits as a fresh one.
#[test]
fn caches_do_not_leak_between_runs() {
    let plant = cdc2024_faulty_plant();
    let task = fixtures::task(0.3);
    let sbfc = case_study::sbfc(&plant.robot);
    let mut fresh = Bits::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut fresh)
        .unwrap();

    let other = sbfc
        .with_gains(SbfcGains {
            delta1: 20.0,
            ..SbfcGains::CDC2024
        })
        .unwrap();
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut w_state = sim.initial_state(&other).unwrap();
    (w_state.q, w_state.qd, w_state.k) = (vec![2.5, -1.0], vec![3.0, -4.0], 1234);
    for _ in 0..777 {
        sim.step(&other, &mut w_state, &mut ()).unwrap();
    }
    let mut warm = Bits::default();
    sim.run(&sbfc, &mut warm).unwrap();
    assert_eq!(fresh.0, warm.0);
}

#[test]
fn time_grid_is_k_times_dt() {
    struct Times(Vec<(u64, f64)>);
    impl Observer for Times {
        fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
            self.0.push((s.k, s.t));
            ControlFlow::Continue(())
        }
    }
    let plant = healthy(Springs::new(&[1.0], &[1.0]), 1, 1e3);
    let t = task(1, &[0.0], &[0.0], 0.1, 100.0);
    let mut times = Times(Vec::new());
    Simulator::new(&plant, &t)
        .unwrap()
        .run(&Constant(vec![0.0]), &mut times)
        .unwrap();
    assert_eq!(times.0.len(), 1000);
    let mut acc = 0.0;
    let mut drifted = false;
    for (i, &(k, time)) in times.0.iter().enumerate() {
        assert_eq!(k, i as u64);
        assert_eq!(time.to_bits(), (k as f64 * 0.1).to_bits(), "k = {k}");
        assert_eq!(time, t.time(k));
        drifted |= acc != time;
        acc += 0.1;
    }
    assert!(drifted, "accumulation would have drifted");

    let short = task(1, &[0.0], &[0.0], 0.1, 0.3);
    assert_eq!(short.steps(), 3);
    let out = Simulator::new(&plant, &short)
        .unwrap()
        .run(&Constant(vec![0.0]), &mut ())
        .unwrap();
    assert_eq!(out.samples(), 3);
    assert_eq!(short.index(0.3), 3);
    assert_eq!(short.control_period(), 0.1);
}

/// A fault is active from the first k with `t_k ≥ start` (docs/simulation.md, step 2): onset at 0.25 ms on
/// a 0.1 ms grid acts from k = 3; the sample reports the ε that shaped `S(T)`.
#[test]
fn fault_active_from_first_sample_after_onset() {
    struct Eps(Vec<f64>);
    impl Observer for Eps {
        fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
            self.0.push(s.actuators.epsilon[0]);
            assert_eq!(
                s.actuators.t[0],
                s.tc[0] + s.actuators.epsilon[0] * (5.0 - s.tc[0])
            );
            ControlFlow::Continue(())
        }
    }
    let faults = JointFaults::new(vec![FaultEvent {
        start: 2.5e-4,
        end: None,
        epsilon_max: 0.5,
        gamma: 100.0,
        t_sat: 5.0,
    }])
    .unwrap();
    let plant = Plant {
        robot: Springs::new(&[1.0], &[1.0]),
        actuators: Actuators::new(vec![faults], vec![TorqueLimit::CDC2024]).unwrap(),
        disturbance: Disturbance::None,
        entry: Entry::Torque,
        stops: Default::default(),
        payload: None,
    };
    let t = task(1, &[0.0], &[0.0], 1e-4, 1e-3);
    let mut eps = Eps(Vec::new());
    Simulator::new(&plant, &t)
        .unwrap()
        .run(&Constant(vec![1.0]), &mut eps)
        .unwrap();
    assert_eq!(&eps.0[..3], &[0.0; 3]);
    assert!(eps.0[3] > 0.0);
    let want = 0.5 * (1.0 - (-100.0 * (3e-4 - 2.5e-4_f64)).exp());
    assert!((eps.0[3] - want).abs() < 1e-12);
}

/// Counts samples; `Break` after `stop_after` of them (if set).
struct Stopper {
    seen: u64,
    stop_after: Option<u64>,
    last_q: Vec<f64>,
}

impl Stopper {
    fn new(stop_after: Option<u64>) -> Self {
        Self {
            seen: 0,
            stop_after,
            last_q: Vec::new(),
        }
    }
}

impl Observer for Stopper {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        assert_eq!(s.k, self.seen, "samples in order, none skipped");
        self.seen += 1;
        self.last_q = s.q.to_vec();
        if Some(self.seen) == self.stop_after {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// Divergence (docs/simulation.md, I3): a free mass pushed by 1000 N (limit 1e4) has `q = 500 t²` exactly under
/// RK4; with a 1 rad bound the run stops at the first k with `500 (k dt)² > 1`, k = 45 at
/// dt = 1 ms, reporting time, joint, quantity and value; samples `0 … 44` were observed, the
/// last one inside the bound. The same for a velocity bound on the second joint, and a NaN.
#[test]
fn divergence_reports_time_joint_and_value() {
    let plant = healthy(Springs::new(&[1.0, 1.0], &[0.0, 0.0]), 2, 1e4);
    let mut t = task(2, &[0.0, 0.0], &[0.0, 0.0], 1e-3, 1.0);
    t.bound = StateBound { q: 1.0, qd: 1e4 };
    let mut obs = Stopper::new(None);
    let out = Simulator::new(&plant, &t)
        .unwrap()
        .run(&Constant(vec![1000.0, 0.0]), &mut obs)
        .unwrap();
    let Outcome::Diverged(d) = out else {
        panic!("{out:?}")
    };
    assert_eq!((d.k, d.joint, d.quantity), (45, 0, Quantity::Position));
    assert_eq!(d.t, 45.0 * 1e-3);
    assert!(
        (d.value - 500.0 * 0.045 * 0.045).abs() < 1e-9,
        "{}",
        d.value
    );
    assert_eq!(out.samples(), 45);
    assert_eq!(obs.seen, 45);
    assert!(obs.last_q[0] <= 1.0);
    assert!(
        d.to_string()
            .contains("diverged at t = 0.0450 s: joint 1 q = 1.01"),
        "{d}"
    );

    // Velocity on joint 2: q̇ = 1000 t exceeds 10.5 rad/s first at k = 11.
    t.bound = StateBound { q: 1e4, qd: 10.5 };
    let out = Simulator::new(&plant, &t)
        .unwrap()
        .run(&Constant(vec![0.0, 1000.0]), &mut ())
        .unwrap();
    let Outcome::Diverged(d) = out else {
        panic!("{out:?}")
    };
    assert_eq!((d.k, d.joint, d.quantity), (11, 1, Quantity::Velocity));
    assert!((d.value - 11.0).abs() < 1e-9);

    // A NaN torque stays NaN through the limit and is caught after the first step.
    let out = Simulator::new(&plant, &t)
        .unwrap()
        .run(&Constant(vec![f64::NAN, 0.0]), &mut ())
        .unwrap();
    let Outcome::Diverged(d) = out else {
        panic!("{out:?}")
    };
    assert_eq!((d.k, d.joint), (1, 0));
    assert!(d.value.is_nan());
}

/// An observer returning `Break` interrupts the run after that sample: `Interrupted { k }` with
/// `k` = samples observed; pairs of observers both see every sample and either can stop.
#[test]
fn observer_break_interrupts() {
    let plant = healthy(Springs::new(&[1.0], &[1.0]), 1, 1e3);
    let t = task(1, &[0.5], &[0.0], 1e-3, 1.0);
    let c = Constant(vec![0.0]);
    let mut obs = Stopper::new(Some(42));
    let out = Simulator::new(&plant, &t)
        .unwrap()
        .run(&c, &mut obs)
        .unwrap();
    assert_eq!(out, Outcome::Interrupted { k: 42 });
    assert_eq!(out.samples(), 42);
    assert_eq!(obs.seen, 42);

    let mut pair = (Stopper::new(None), Stopper::new(Some(7)));
    let out = Simulator::new(&plant, &t)
        .unwrap()
        .run(&c, &mut pair)
        .unwrap();
    assert_eq!(out, Outcome::Interrupted { k: 7 });
    assert_eq!((pair.0.seen, pair.1.seen), (7, 7));

    // Through `&mut O`, and resuming after an interruption continues where it stopped.
    let mut sim = Simulator::new(&plant, &t).unwrap();
    let mut state = sim.initial_state(&c).unwrap();
    let mut first = Stopper::new(Some(10));
    assert_eq!(
        sim.run_until(&c, &mut state, 1000, &mut &mut first),
        Outcome::Interrupted { k: 10 }
    );
    assert_eq!(state.k, 10);
    assert_eq!(
        sim.run_until(&c, &mut state, 1000, &mut ()),
        Outcome::Completed { k: 1000 }
    );
}

/// `Simulator::new` and `initial_state` check sizes and numbers once.
#[test]
fn invalid_setups_are_rejected() {
    let plant = healthy(Springs::new(&[1.0, 1.0], &[1.0, 1.0]), 2, 10.0);
    let good = task(2, &[0.0; 2], &[0.0; 2], 1e-3, 1.0);
    assert!(Simulator::new(&plant, &good).is_ok());
    type Change = Box<dyn Fn(&mut Task)>;
    let variants: Vec<(&str, Change)> = vec![
        ("q0", Box::new(|t| t.q0.push(0.0))),
        ("qd0", Box::new(|t| t.qd0.clear())),
        (
            "reference",
            Box::new(|t| t.reference = Reference::new(vec![]).unwrap()),
        ),
        ("dt", Box::new(|t| t.dt = 0.0)),
        ("dt", Box::new(|t| t.dt = f64::NAN)),
        ("duration", Box::new(|t| t.duration = -1.0)),
        ("control_every", Box::new(|t| t.control_every = 0)),
        ("bound.q", Box::new(|t| t.bound.q = 0.0)),
        ("bound.qd", Box::new(|t| t.bound.qd = -1.0)),
        ("initial state", Box::new(|t| t.q0[1] = f64::INFINITY)),
    ];
    for (what, change) in variants {
        let mut t = good.clone();
        change(&mut t);
        let err = Simulator::new(&plant, &t).unwrap_err();
        let field = match err {
            Error::Invalid { field, .. } => field,
            Error::Size { what, .. } => what,
            other => panic!("{other:?}"),
        };
        assert_eq!(field, what, "{err:?}");
    }
    let bad_plant = Plant {
        disturbance: Disturbance::Cdc2024,
        ..healthy(Springs::new(&[1.0], &[1.0]), 1, 10.0)
    };
    assert!(Simulator::new(&bad_plant, &task(1, &[0.0], &[0.0], 1e-3, 1.0)).is_err());
    let err = Simulator::new(&plant, &good)
        .unwrap()
        .run(&Constant(vec![0.0; 3]), &mut ())
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::Size {
                what: "controller",
                got: 3,
                expected: 2
            }
        ),
        "{err:?}"
    );
}

/// The trait's default `I_min⁻¹` (docs/controller.md, I17): 1.1 × the largest λmax(M(q)) over seeded samples in
/// the joint ranges; for constant `M = diag(m)` that is exactly 1.1 × max m.
#[test]
fn default_inertia_bound_is_sampled_max_times_safety() {
    let robot = Springs::new(&[0.5, 3.0, 2.0], &[1.0, 1.0, 1.0]);
    assert_eq!(
        robot.joints()[0].sample_range(),
        (-std::f64::consts::PI, std::f64::consts::PI)
    );
    let bound = robot.inverse_inertia_bound();
    assert!((bound - 1.1 * 3.0).abs() < 1e-12, "{bound}");
}

/// The nominal plant a controller may assume (docs/online-tuning.md, model = "nominal"): same robot and limits, no disturbance,
/// no faults.
#[test]
fn nominal_plant_drops_faults_and_disturbance() {
    let plant = cdc2024_faulty_plant();
    let nominal = plant.nominal();
    assert_eq!(nominal.robot, plant.robot);
    assert_eq!(nominal.disturbance, Disturbance::None);
    assert_eq!(nominal.actuators.limits(), plant.actuators.limits());
    assert!(
        nominal
            .actuators
            .faults()
            .iter()
            .all(|f| f.events().count() == 0)
    );
    assert_eq!(plant.actuators.faults()[1].events().count(), 1);
}

/// Regression: a `Friction` disturbance whose per-joint vectors disagree in length used to pass
/// `Simulator::new` (only `viscous` was checked against the robot) and then panic with an
/// index out of bounds inside the hot loop. Sizes are checked once, at construction.
#[test]
fn friction_vectors_are_size_checked() {
    let friction = |c: usize, a: usize, w: usize| Disturbance::Friction {
        viscous: vec![0.1; 2],
        coulomb: vec![0.1; c],
        amplitude: vec![0.1; a],
        omega: vec![1.0; w],
    };
    let t = task(2, &[0.0; 2], &[0.0; 2], 1e-3, 0.01);
    for (c, a, w, what) in [
        (1, 2, 2, "disturbance.coulomb"),
        (2, 3, 2, "disturbance.amplitude"),
        (2, 2, 0, "disturbance.omega"),
    ] {
        let plant = Plant {
            disturbance: friction(c, a, w),
            ..healthy(Springs::new(&[1.0, 1.0], &[1.0, 1.0]), 2, 10.0)
        };
        let err = Simulator::new(&plant, &t).unwrap_err();
        assert!(
            matches!(err, Error::Size { what: w, .. } if w == what),
            "{err:?}"
        );
    }
    let plant = Plant {
        disturbance: friction(2, 2, 2),
        ..healthy(Springs::new(&[1.0, 1.0], &[1.0, 1.0]), 2, 10.0)
    };
    let out = Simulator::new(&plant, &t)
        .unwrap()
        .run(&Constant(vec![0.0; 2]), &mut ())
        .unwrap();
    assert_eq!(out, Outcome::Completed { k: 10 });
}
