//! ns per call of the … (docs/model.md, "Any serial robot from URDF") on UR5 and Panda (arm only):
//! `M(q)` (CRBA), `C q̇ + G` (RNEA, q̈ = 0), `G` (RNEA, q̇ = q̈ = 0), RNEA, and forward
//! dynamics (ABA). Compare with Pinocchio: `python3 scripts/pinocchio_fixtures.py --bench`.
//! `<robot> lanes/fd (aba) xL`: forward dynamics of `L` states at once on `L` SIMD lanes
//! (`LaneDynamics`), per call of `L` lanes.
//!
//! `urdf_build/1000` and `urdf_inertia_bound/1000`: building a generated 1000-joint chain from
//! its URDF text, and its `I_min = auto` bound, the two steps of `sbfc inspect` that grow with
//! the chain (issue 10, item 5; docs/model.md, "Long chains").
//!
//! Run: `cargo bench -p sbfc --bench dynamics`.
//!
//! Each measurement runs the call in chunks of [`CHUNK`] and reports the fastest chunk's time
//! per call (criterion's `iter_custom`): on a machine shared with other processes the mean
//! mostly measures them, the fastest chunk measures the code. The Pinocchio script times the
//! same way.

#[path = "../tests/common/fixtures.rs"]
mod fixtures;
#[path = "../tests/long_chain/mod.rs"]
mod long_chain;

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use sbfc::dynamics::Manipulator;
use sbfc::dynamics::urdf::{ChainOptions, SerialChain};

/// Calls per timed chunk.
const CHUNK: u64 = 1000;

/// `iters` calls of `f`, timed in chunks of [`CHUNK`]; returns `iters` × the fastest chunk's
/// time per call.
fn fastest_chunk(iters: u64, mut f: impl FnMut()) -> Duration {
    let mut best = f64::INFINITY; // s per call
    let mut done = 0;
    while done < iters {
        let k = CHUNK.min(iters - done);
        let start = Instant::now();
        for _ in 0..k {
            f();
        }
        best = best.min(start.elapsed().as_secs_f64() / k as f64);
        done += k;
    }
    Duration::from_secs_f64(best * iters as f64)
}

/// `name` in `group`, timed by [`fastest_chunk`].
fn bench_fastest(group: &mut BenchmarkGroup<'_, WallTime>, name: &str, mut f: impl FnMut()) {
    group.bench_function(name, |b| {
        b.iter_custom(|iters| fastest_chunk(iters, &mut f))
    });
}

fn robots() -> Vec<(&'static str, SerialChain)> {
    vec![("ur5", fixtures::ur5()), ("panda", fixtures::panda())]
}

fn dynamics(c: &mut Criterion) {
    for (name, robot) in robots() {
        let n = robot.dof();
        let mut ws = robot.workspace();
        let [q, qd, qdd, tau] = fixtures::bench_state(&robot);
        let mut m = vec![0.0; n * n];
        let mut out = vec![0.0; n];
        let mut group = c.benchmark_group(name);
        group
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2));
        bench_fastest(&mut group, "M (crba)", || {
            robot.mass_matrix(&mut ws, black_box(&q), black_box(&mut m))
        });
        bench_fastest(&mut group, "nle", || {
            robot.nonlinear_effects(&mut ws, black_box(&q), black_box(&qd), black_box(&mut out))
        });
        bench_fastest(&mut group, "g", || {
            robot.gravity_torque(&mut ws, black_box(&q), black_box(&mut out))
        });
        bench_fastest(&mut group, "rnea", || {
            let (q, qd, qdd) = (black_box(&q), black_box(&qd), black_box(&qdd));
            robot.inverse_dynamics(&mut ws, q, qd, qdd, black_box(&mut out))
        });
        bench_fastest(&mut group, "fd (aba)", || {
            let (q, qd, tau) = (black_box(&q), black_box(&qd), black_box(&tau));
            robot.forward_dynamics(&mut ws, q, qd, tau, black_box(&mut out))
        });
        group.finish();
    }
}

/// One 10 kHz closed-loop step of SBFC on the Panda: reference, SBFC, faults and limits,
/// friction, RK4 with four ABA calls.
fn panda_closed_loop(c: &mut Criterion) {
    use sbfc::sim::Simulator;

    // dt = 1e-4 s as in the case study.
    let (plant, task, sbfc) = fixtures::panda_case(10.0);
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut state = sim.initial_state(&sbfc).unwrap();
    c.bench_function("panda closed-loop step (SBFC, RK4 with ABA)", |b| {
        b.iter_custom(|iters| {
            fastest_chunk(iters, || {
                if state.k >= task.steps() {
                    state = sim.initial_state(&sbfc).unwrap();
                }
                let _ = sim.step(&sbfc, &mut state, &mut ());
                black_box(&state.q);
            })
        })
    });
}

/// `q̈` of `L` states at once by `LaneDynamics::forward_dynamics_lanes` (lane-wide ABA,
/// docs/performance.md, "URDF chains"), reported per call of `L` lanes; divide by `L` for the time per
/// lane-FD, to set against `fd (aba)`. The kernel is compiled for SSE2 (`L = 2`), AVX2
/// (`L = 4`) and AVX-512 (`L = 8`) as the batched simulator compiles it.
fn lanes(c: &mut Criterion) {
    use sbfc::dynamics::{LaneDynamics, Lanes};

    /// One call on `L` lanes, inlined into the caller's target features.
    #[inline(always)]
    fn call<const L: usize>(
        robot: &SerialChain,
        ws: &mut <SerialChain as LaneDynamics>::LaneWorkspace<L>,
        x: &[Vec<Lanes<L>>; 3],
        qdd: &mut [Lanes<L>],
    ) {
        let [q, qd, tau] = x;
        let (q, qd, tau) = (black_box(q), black_box(qd), black_box(tau));
        robot.forward_dynamics_lanes::<L, true>(ws, q, qd, tau, black_box(qdd));
    }
    #[target_feature(enable = "avx2")]
    fn avx2(
        robot: &SerialChain,
        ws: &mut <SerialChain as LaneDynamics>::LaneWorkspace<4>,
        x: &[Vec<Lanes<4>>; 3],
        qdd: &mut [Lanes<4>],
    ) {
        call(robot, ws, x, qdd)
    }
    #[target_feature(enable = "avx512f")]
    fn avx512(
        robot: &SerialChain,
        ws: &mut <SerialChain as LaneDynamics>::LaneWorkspace<8>,
        x: &[Vec<Lanes<8>>; 3],
        qdd: &mut [Lanes<8>],
    ) {
        call(robot, ws, x, qdd)
    }
    /// The bench's state with lane `j` shifted a little, so the lanes differ.
    fn states<const L: usize>(robot: &SerialChain) -> [Vec<Lanes<L>>; 3] {
        let [q, qd, _, tau] = fixtures::bench_state(robot);
        let lane = |v: &[f64]| -> Vec<Lanes<L>> {
            v.iter()
                .map(|&x| Lanes::from_fn(|j| x + 0.01 * j as f64))
                .collect()
        };
        [lane(&q), lane(&qd), lane(&tau)]
    }

    for (name, robot) in robots() {
        let n = robot.dof();
        let mut group = c.benchmark_group(format!("{name} lanes"));
        group
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2));
        let (x2, mut ws2, mut out2) = (
            states::<2>(&robot),
            robot.lane_workspace::<2>(),
            vec![Lanes::default(); n],
        );
        bench_fastest(&mut group, "fd (aba) x2, sse2", || {
            call(&robot, &mut ws2, &x2, &mut out2)
        });
        if is_x86_feature_detected!("avx2") {
            let (x, mut ws, mut out) = (
                states::<4>(&robot),
                robot.lane_workspace::<4>(),
                vec![Lanes::default(); n],
            );
            bench_fastest(&mut group, "fd (aba) x4, avx2", || {
                // SAFETY: the CPU has AVX2.
                unsafe { avx2(&robot, &mut ws, &x, &mut out) }
            });
        }
        if is_x86_feature_detected!("avx512f") {
            let (x, mut ws, mut out) = (
                states::<8>(&robot),
                robot.lane_workspace::<8>(),
                vec![Lanes::default(); n],
            );
            bench_fastest(&mut group, "fd (aba) x8, avx512f", || {
                // SAFETY: the CPU has AVX-512F.
                unsafe { avx512(&robot, &mut ws, &x, &mut out) }
            });
        }
        group.finish();
    }
}

/// `group/1000` timing `f`, one call per iteration (each takes milliseconds).
fn bench_long(c: &mut Criterion, group: &str, n: usize, mut f: impl FnMut()) {
    let mut group = c.benchmark_group(group);
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    group.bench_function(n.to_string(), |b| b.iter(&mut f));
    group.finish();
}

fn long_chain(c: &mut Criterion) {
    let n = 1000;
    let text = long_chain::long_chain_urdf(n);
    let options = ChainOptions::default();
    let chain = SerialChain::from_urdf_str(&text, &options).expect("long chain");
    bench_long(c, "urdf_build", n, || {
        drop(black_box(SerialChain::from_urdf_str(
            black_box(&text),
            &options,
        )))
    });
    bench_long(c, "urdf_inertia_bound", n, || {
        black_box(black_box(&chain).inverse_inertia_bound());
    });
}

criterion_group!(benches, dynamics, lanes, panda_closed_loop, long_chain);
criterion_main!(benches);
