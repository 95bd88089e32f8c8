//! ns per call of the URDF serial-chain dynamics (SPEC §1.2) on UR5 and Panda (arm only):
//! `M(q)` (CRBA), `C q̇ + G` (RNEA, q̈ = 0), `G` (RNEA, q̇ = q̈ = 0), RNEA, and forward
//! dynamics (ABA). Compare with Pinocchio: `python3 scripts/pinocchio_fixtures.py --bench`.
//!
//! Run: `cargo bench -p sbfc --bench dynamics`.
//!
//! Each measurement runs the call in chunks of [`CHUNK`] and reports the fastest chunk's time
//! per call (criterion's `iter_custom`): on a machine shared with other processes the mean
//! mostly measures them, the fastest chunk measures the code. The Pinocchio script times the
//! same way.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use sbfc::dynamics::Manipulator;
use sbfc::dynamics::urdf::{ChainOptions, SerialChain};

const UR5: &str = include_str!("../../../fixtures/urdf/ur5_robot.urdf");
const PANDA: &str = include_str!("../../../fixtures/urdf/panda.urdf");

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

fn robots() -> Vec<(&'static str, SerialChain)> {
    let panda = ChainOptions {
        locked_joints: vec![
            ("panda_finger_joint1".into(), 0.0),
            ("panda_finger_joint2".into(), 0.0),
        ],
        ..ChainOptions::default()
    };
    vec![
        (
            "ur5",
            SerialChain::from_urdf_str(UR5, &ChainOptions::default()).expect("UR5"),
        ),
        (
            "panda",
            SerialChain::from_urdf_str(PANDA, &panda).expect("Panda"),
        ),
    ]
}

fn dynamics(c: &mut Criterion) {
    for (name, robot) in robots() {
        let n = robot.dof();
        let mut ws = robot.workspace();
        // A fixed, generic state inside the joint limits.
        let q: Vec<f64> = robot
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let (lo, hi) = j.sample_range();
                lo + (hi - lo) * (0.2 + 0.09 * i as f64)
            })
            .collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.7 - 0.3 * i as f64).collect();
        let qdd: Vec<f64> = (0..n).map(|i| -1.5 + 0.5 * i as f64).collect();
        let tau: Vec<f64> = (0..n).map(|i| 5.0 - 1.3 * i as f64).collect();
        let mut m = vec![0.0; n * n];
        let mut out = vec![0.0; n];
        let mut group = c.benchmark_group(name);
        group
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2));
        group.bench_function("M (crba)", |b| {
            b.iter_custom(|iters| {
                fastest_chunk(iters, || {
                    robot.mass_matrix(&mut ws, black_box(&q), black_box(&mut m))
                })
            })
        });
        group.bench_function("nle", |b| {
            b.iter_custom(|iters| {
                fastest_chunk(iters, || {
                    robot.nonlinear_effects(
                        &mut ws,
                        black_box(&q),
                        black_box(&qd),
                        black_box(&mut out),
                    )
                })
            })
        });
        group.bench_function("g", |b| {
            b.iter_custom(|iters| {
                fastest_chunk(iters, || {
                    robot.gravity_torque(&mut ws, black_box(&q), black_box(&mut out))
                })
            })
        });
        group.bench_function("rnea", |b| {
            b.iter_custom(|iters| {
                fastest_chunk(iters, || {
                    robot.inverse_dynamics(
                        &mut ws,
                        black_box(&q),
                        black_box(&qd),
                        black_box(&qdd),
                        black_box(&mut out),
                    )
                })
            })
        });
        group.bench_function("fd (aba)", |b| {
            b.iter_custom(|iters| {
                fastest_chunk(iters, || {
                    robot.forward_dynamics(
                        &mut ws,
                        black_box(&q),
                        black_box(&qd),
                        black_box(&tau),
                        black_box(&mut out),
                    )
                })
            })
        });
        group.finish();
    }
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
