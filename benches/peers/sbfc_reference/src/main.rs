//! The cdc2024 case study through sbfc, with the command line and the JSON output of
//! `benches/peers/cdc2024_step.cpp`, so that the harness compares the peers with sbfc number by
//! number: the cost, the final `(q, q̇)` and `φ̂`, and ns per step (best and median of
//! `--repeat` timed units of `--batch` runs each; `bench_peers.py` alternates them with the C++
//! loop's, units of the same length; the criterion benches are the figures to quote).
//!
//! Usage: `sbfc-reference [--repeat R] [--batch B] [--duration T] [--window A B]
//! [--gains d1 d2 z1 z2 s1 s2 k1 k2]`

use std::time::Instant;

use sbfc::case_study;
use sbfc::control::SbfcGains;
use sbfc::reference::Omega;
use sbfc::sim::metrics::{CostAccumulator, CostKind};
use sbfc::sim::{Outcome, Simulator};

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut repeat, mut batch, mut duration, mut window) = (1usize, 1usize, 30.0, (0.0, 10.0));
    let mut gains = SbfcGains::CDC2024.to_array();
    let number =
        |a: Option<String>| -> f64 { a.and_then(|s| s.parse().ok()).unwrap_or_else(|| usage()) };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--repeat" => repeat = number(args.next()) as usize,
            "--batch" => batch = (number(args.next()) as usize).max(1),
            "--duration" => duration = number(args.next()),
            "--window" => window = (number(args.next()), number(args.next())),
            "--gains" => gains = std::array::from_fn(|_| number(args.next())),
            _ => usage(),
        }
    }
    let plant = case_study::plant(case_study::FAULT_ONSETS);
    let task = case_study::task(Omega::PiOver4, duration);
    let sbfc = case_study::sbfc(&plant.robot)
        .with_gains(SbfcGains::from_array(gains))
        .expect("gains inside the box");
    let mut sim = Simulator::new(&plant, &task).expect("the case study");
    let window = (task.index(window.0), task.index(window.1));
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        for _ in 0..batch {
            let mut state = sim.initial_state(&sbfc).expect("the case study");
            let mut cost = CostAccumulator::new(CostKind::Rms, window, task.dt);
            let outcome = sim.run_until(&sbfc, &mut state, task.steps(), &mut cost);
            let steps = match outcome {
                Outcome::Completed { k } | Outcome::Interrupted { k } => k,
                Outcome::Diverged(ref d) => d.k,
            };
            let diverged = matches!(outcome, Outcome::Diverged(_));
            last = Some((cost.cost(), state, steps, diverged));
        }
        let steps = last.as_ref().map_or(1, |l| l.2.max(1));
        times.push(start.elapsed().as_secs_f64() * 1e9 / batch as f64 / steps as f64);
    }
    times.sort_by(f64::total_cmp);
    let (cost, state, steps, diverged) = last.expect("one run");
    let [q0, q1] = [state.q[0], state.q[1]];
    let [qd0, qd1] = [state.qd[0], state.qd[1]];
    let [p0, p1] = state.controller.phi_hat;
    // `{:?}` prints the shortest text that reads back to the same f64.
    println!(
        "{{\"cost\": {cost:?}, \"q\": [{q0:?}, {q1:?}], \"qd\": [{qd0:?}, {qd1:?}], \
         \"phi_hat\": [{p0:?}, {p1:?}], \"steps\": {steps}, \"diverged\": {diverged}, \
         \"ns_per_step_min\": {:.3}, \"ns_per_step_median\": {:.3}, \"runs\": {}}}",
        times[0],
        times[times.len() / 2],
        times.len()
    );
}

fn usage() -> ! {
    eprintln!(
        "usage: sbfc-reference [--repeat R] [--batch B] [--duration T] [--window A B] \
         [--gains d1 d2 z1 z2 s1 s2 k1 k2]"
    );
    std::process::exit(2)
}
