//! Instructions per ABA call, for docs/performance.md ("URDF chains"):
//! `aba_cost <ur5|panda> <avx2|portable> <calls>` runs `calls` forward dynamics of the robot
//! at the bench's state, by the dispatched kernel (`avx2` where the CPU has it) or by the
//! portable scalar ABA. Under `valgrind --tool=callgrind`, run two call counts: the difference
//! of the totals divided by the difference of the calls is one call's cost, set-up excluded.

#[path = "../tests/common/fixtures.rs"]
mod fixtures;

use std::hint::black_box;

use sbfc::dynamics::Manipulator;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [robot, path, calls] = &args[..] else {
        eprintln!("usage: aba_cost <ur5|panda> <avx2|portable> <calls>");
        std::process::exit(2);
    };
    let robot = match robot.as_str() {
        "ur5" => fixtures::ur5(),
        "panda" => fixtures::panda(),
        _ => panic!("robot `{robot}`: ur5 or panda"),
    };
    let calls: usize = calls.parse().expect("a number of calls");
    let [q, qd, _, tau] = fixtures::bench_state(&robot);
    let mut ws = robot.workspace();
    let mut out = vec![0.0; robot.dof()];
    for _ in 0..calls {
        let (q, qd, tau) = (black_box(&q), black_box(&qd), black_box(&tau));
        match path.as_str() {
            "avx2" => robot.forward_dynamics(&mut ws, q, qd, tau, black_box(&mut out)),
            "portable" => robot.forward_dynamics_portable(&mut ws, q, qd, tau, black_box(&mut out)),
            _ => panic!("path `{path}`: avx2 or portable"),
        }
    }
    println!("q̈ = {out:?}");
}
