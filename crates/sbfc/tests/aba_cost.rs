//! Instructions per ABA call, for docs/performance.md ("URDF chains"): run under
//! `valgrind --tool=callgrind` with `ABA_COST=<robot>,<path>,<calls>` (robot `ur5` or
//! `panda`, path `avx2` or `portable`) and compare two call counts: the difference of the
//! totals divided by the difference of the calls is the cost of one call, set-up excluded.
//! Without `ABA_COST` it runs a few calls and checks nothing else.

mod common;

use std::hint::black_box;

use common::fixtures;
use sbfc::dynamics::Manipulator;

#[test]
fn aba_cost() {
    let spec = std::env::var("ABA_COST").unwrap_or_else(|_| "panda,avx2,10".into());
    let parts: Vec<&str> = spec.split(',').collect();
    let [robot, path, calls] = parts[..] else {
        panic!("ABA_COST=<ur5|panda>,<avx2|portable>,<calls>, not {spec}");
    };
    let robot = match robot {
        "ur5" => fixtures::ur5(),
        "panda" => fixtures::panda(),
        _ => panic!("robot {robot}"),
    };
    let calls: usize = calls.parse().expect("a number of calls");
    let n = robot.dof();
    // The bench's state (benches/dynamics.rs).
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
    let tau: Vec<f64> = (0..n).map(|i| 5.0 - 1.3 * i as f64).collect();
    let mut ws = robot.workspace();
    let mut out = vec![0.0; n];
    for _ in 0..calls {
        let (q, qd, tau) = (black_box(&q), black_box(&qd), black_box(&tau));
        match path {
            "avx2" => robot.forward_dynamics(&mut ws, q, qd, tau, black_box(&mut out)),
            "portable" => robot.forward_dynamics_portable(&mut ws, q, qd, tau, black_box(&mut out)),
            _ => panic!("path {path}"),
        }
    }
    assert!(out.iter().all(|x| x.is_finite()));
}
