//! The batched simulator (docs/batch.md): ns per loop-step (one closed loop advanced by one
//! 10 kHz step) of SBFC episodes run in lock-step, for the `cdc2024` case study (2 s
//! episodes, batches of 8 and 64 loops, at the CPU's width and at each forced width) and for
//! the Panda (0.2 s). Criterion's throughput is loop-steps per second:
//! `ns per loop-step = 1000 / (Melem/s)`.
//!
//! `dynamics alone`: the lane forward dynamics of one RK4 step (one first and three later
//! stages) on one chunk, per loop-step: what the loop-step costs beyond it is the rest of the
//! batched step (reference, SBFC, actuators, disturbance, RK4 sums, cost).
//!
//! `kernel alone`: the same loops on two decoupled mass–spring joints whose forward dynamics
//! is lane-wide (`(τ − k q) / m`, a few operations): the batched step's own cost per
//! loop-step, without disturbance and with eq. 3007's, beside the scalar simulator's step on
//! the same plant.
//!
//! Each iteration is timed alone and the fastest is reported (criterion's `iter_custom`): on
//! a machine shared with other processes the mean mostly measures them.
//!
//! Run: `cargo bench -p sbfc --bench batch`.

#[path = "../tests/common/fixtures.rs"]
mod fixtures;

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sbfc::control::{Adaptation, Sbfc, SbfcGains};
use sbfc::disturbance::Disturbance;
use sbfc::disturbance::Entry;
use sbfc::dynamics::{Joint, JointKind, LaneDynamics, Lanes, Manipulator};
use sbfc::sim::batch::{BatchSimulator, Lane, Width};
use sbfc::sim::metrics::CostKind;
use sbfc::sim::{Plant, Simulator, Task};

/// `iters` × the fastest of `iters` timed calls of `f`.
fn fastest(iters: u64, mut f: impl FnMut()) -> Duration {
    let mut best = Duration::MAX;
    for _ in 0..iters {
        let start = Instant::now();
        f();
        best = best.min(start.elapsed());
    }
    best * iters as u32
}

/// `k` controllers around `base`'s gains (each gain scaled by up to ±20 %).
fn population(base: &Sbfc, k: usize) -> Vec<Sbfc> {
    (0..k)
        .map(|i| {
            let mut x = base.gains().to_array();
            for (j, v) in x.iter_mut().enumerate() {
                *v *= 0.8 + 0.4 * (((i * 5 + j * 3) % 17) as f64 / 16.0);
            }
            base.with_gains(SbfcGains::from_array(x)).unwrap()
        })
        .collect()
}

/// Episodes of `controllers` in lock-step at `width`, timed per loop-step.
fn bench_batch<M: LaneDynamics>(
    c: &mut Criterion,
    group: &str,
    name: &str,
    plant: &Plant<M>,
    task: &Task,
    controllers: &[Sbfc],
    width: Width,
) {
    let sim = BatchSimulator::new(plant, task)
        .unwrap()
        .with_cost(CostKind::Rms, (0, task.steps()))
        .with_width(width);
    let lanes: Vec<Lane<'_>> = controllers.iter().map(Lane::new).collect();
    let mut out = sim.results(lanes.len());
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    g.throughput(Throughput::Elements(lanes.len() as u64 * task.steps()));
    g.bench_function(name, |b| {
        b.iter_custom(|iters| {
            fastest(iters, || {
                sim.run(&lanes, task.steps(), &mut out).unwrap();
                black_box(&out);
            })
        })
    });
    g.finish();
}

/// The lane forward dynamics of one RK4 step on a chunk of `L` lanes, per loop-step.
fn bench_dynamics<M: LaneDynamics, const L: usize>(c: &mut Criterion, group: &str, robot: &M) {
    let n = robot.dof();
    let mut ws = robot.lane_workspace::<L>();
    let lanes = |v: f64| vec![Lanes::<L>::from_fn(|j| v + 0.01 * j as f64); n];
    let (q, qd, tau) = (lanes(0.3), lanes(0.1), lanes(2.0));
    let mut qdd = lanes(0.0);
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(L as u64));
    let mut step = || {
        robot.forward_dynamics_lanes::<L, true>(&mut ws, &q, &qd, &tau, &mut qdd);
        for _ in 0..3 {
            robot.forward_dynamics_lanes::<L, false>(&mut ws, &q, &qd, &tau, &mut qdd);
        }
        black_box(&qdd);
    };
    g.bench_function(format!("dynamics alone, {L} lanes"), |b| {
        // Chunks of 1000 steps, the fastest chunk.
        b.iter_custom(|iters| {
            let chunks = iters.div_ceil(1000);
            let best_chunk = fastest(chunks, || (0..1000).for_each(|_| step())) / chunks as u32;
            best_chunk * iters as u32 / 1000
        })
    });
    g.finish();
}

/// Two decoupled mass–spring joints, `m q̈ + k q = τ`, with lane-wide forward dynamics.
#[derive(Clone, Debug)]
struct Springs {
    joints: Vec<Joint>,
}

const M: [f64; 2] = [1.2, 0.8];
const K: [f64; 2] = [3.0, 2.0];

impl Springs {
    fn new() -> Self {
        let joint = |i| Joint {
            name: format!("j{i}"),
            kind: JointKind::Revolute,
            position: None,
            velocity: None,
            effort: None,
        };
        Self {
            joints: vec![joint(0), joint(1)],
        }
    }
}

impl Manipulator for Springs {
    type Workspace = ();
    fn dof(&self) -> usize {
        2
    }
    fn with_mass_scale(&self, _: f64) -> Self {
        self.clone()
    }
    fn workspace(&self) {}
    fn joints(&self) -> &[Joint] {
        &self.joints
    }
    fn mass_matrix(&self, _: &mut (), _: &[f64], m: &mut [f64]) {
        m.copy_from_slice(&[M[0], 0.0, 0.0, M[1]]);
    }
    fn nonlinear_effects(&self, ws: &mut (), q: &[f64], _: &[f64], h: &mut [f64]) {
        self.gravity_torque(ws, q, h);
    }
    fn gravity_torque(&self, _: &mut (), q: &[f64], g: &mut [f64]) {
        for i in 0..2 {
            g[i] = K[i] * q[i];
        }
    }
    fn inverse_dynamics(&self, _: &mut (), q: &[f64], _: &[f64], qdd: &[f64], tau: &mut [f64]) {
        for i in 0..2 {
            tau[i] = M[i] * qdd[i] + K[i] * q[i];
        }
    }
    fn forward_dynamics(&self, _: &mut (), q: &[f64], _: &[f64], tau: &[f64], qdd: &mut [f64]) {
        for i in 0..2 {
            qdd[i] = (tau[i] - K[i] * q[i]) / M[i];
        }
    }
    fn kinetic_energy(&self, _: &mut (), _: &[f64], qd: &[f64]) -> f64 {
        (0..2).map(|i| 0.5 * M[i] * qd[i] * qd[i]).sum()
    }
    fn potential_energy(&self, _: &mut (), q: &[f64]) -> f64 {
        (0..2).map(|i| 0.5 * K[i] * q[i] * q[i]).sum()
    }
}

impl LaneDynamics for Springs {
    const FIXED_DOF: Option<usize> = Some(2);
    type LaneWorkspace<const L: usize> = ();
    fn lane_workspace<const L: usize>(&self) {}
    #[inline(always)]
    fn forward_dynamics_lanes<const L: usize, const FIRST: bool>(
        &self,
        _: &mut (),
        q: &[Lanes<L>],
        _: &[Lanes<L>],
        tau: &[Lanes<L>],
        qdd: &mut [Lanes<L>],
    ) {
        for i in 0..2 {
            qdd[i] = (tau[i] - K[i] * q[i]) / M[i];
        }
    }
}

/// The batched step's own cost: [`Springs`] with the case study's actuators and task.
fn kernel_alone(c: &mut Criterion) {
    let (cdc, task, _) = fixtures::case_study(2.0);
    let robot = Springs::new();
    let sbfc = Sbfc::new(2, SbfcGains::CDC2024, 1.0, [0.1, 0.1], Adaptation::Euler).unwrap();
    let controllers = population(&sbfc, 64);
    for (what, disturbance) in [
        ("none", Disturbance::None),
        ("eq. 3007", Disturbance::Cdc2024),
    ] {
        let plant = Plant {
            robot: robot.clone(),
            actuators: cdc.actuators.clone(),
            disturbance,
            entry: Entry::Torque,
            stops: Default::default(),
            payload: None,
        };
        for width in [Width::Eight, Width::Four, Width::Two, Width::One] {
            let name = format!("disturbance {what}, 64 loops, {} lanes", width.lanes());
            bench_batch(
                c,
                "kernel alone 2 s",
                &name,
                &plant,
                &task,
                &controllers,
                width,
            );
        }
        let mut sim = Simulator::new(&plant, &task).unwrap();
        let mut g = c.benchmark_group("kernel alone 2 s");
        g.sample_size(10);
        g.throughput(Throughput::Elements(task.steps()));
        g.bench_function(format!("disturbance {what}, scalar simulator"), |b| {
            b.iter_custom(|iters| {
                fastest(iters, || {
                    black_box(sim.run(&sbfc, &mut ()).unwrap());
                })
            })
        });
        g.finish();
    }
}

fn cdc2024(c: &mut Criterion) {
    let (plant, task, sbfc) = fixtures::case_study(2.0);
    let native = Width::from_env();
    for k in [8, 64] {
        let controllers = population(&sbfc, k);
        let name = format!("{k} loops, {} lanes", native.lanes());
        bench_batch(
            c,
            "batch cdc2024 2 s",
            &name,
            &plant,
            &task,
            &controllers,
            native,
        );
    }
    let controllers = population(&sbfc, 64);
    for width in [Width::One, Width::Two, Width::Four, Width::Eight] {
        if width != native {
            let name = format!("64 loops, {} lanes", width.lanes());
            bench_batch(
                c,
                "batch cdc2024 2 s",
                &name,
                &plant,
                &task,
                &controllers,
                width,
            );
        }
    }
    bench_dynamics::<_, 8>(c, "batch cdc2024 2 s", &plant.robot);
    bench_dynamics::<_, 4>(c, "batch cdc2024 2 s", &plant.robot);
}

/// The Panda of `benches/dynamics.rs`'s closed-loop step (`fixtures::panda_case`): SBFC, a
/// fault, friction, RK4 with four ABA calls per loop-step.
fn panda(c: &mut Criterion) {
    let (plant, task, sbfc) = fixtures::panda_case(0.2);
    let native = Width::from_env();
    let controllers = population(&sbfc, 16);
    let name = format!("16 loops, {} lanes", native.lanes());
    bench_batch(
        c,
        "batch panda 0.2 s",
        &name,
        &plant,
        &task,
        &controllers,
        native,
    );
    bench_dynamics::<_, 8>(c, "batch panda 0.2 s", &plant.robot);
}

criterion_group!(benches, cdc2024, panda, kernel_alone);
criterion_main!(benches);
