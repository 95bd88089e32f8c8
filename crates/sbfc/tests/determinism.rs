//! The simulation's bits do not depend on the build of the C library's mathematical functions
//! that the process loaded (docs/simulation.md, "Determinism"). On x86-64 glibc the test runs
//! itself once more with glibc's FMA builds switched off (`GLIBC_TUNABLES`, read at process
//! start) and compares the two hashes; that the switch really changes glibc's results is
//! checked as well, so the test cannot pass by comparing a build with itself.

mod common;

use std::process::Command;

use common::fixtures;
use sbfc::case_study;
use sbfc::control::Sbfc;
use sbfc::dynamics::Manipulator;
use sbfc::reference::Omega;
use sbfc::sim::{Plant, Simulator, Task};

/// Set in the child process: it prints its hashes and compares nothing.
const CHILD: &str = "SBFC_DETERMINISM_CHILD";
/// glibc's tunable that disables its AVX2/FMA builds of `exp`, `sin`, `tanh`, …
const PLAIN_LIBM: &str = "glibc.cpu.hwcaps=-AVX2,-FMA";

fn fnv(h: u64, v: f64) -> u64 {
    (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
}

/// Every step's `q`, `q̇`, `T_c` of one run, into the hash `h`.
fn run_hash<M: Manipulator>(mut h: u64, plant: &Plant<M>, task: &Task, sbfc: &Sbfc) -> u64 {
    let mut sim = Simulator::new(plant, task).unwrap();
    let mut state = sim.initial_state(sbfc).unwrap();
    while state.k < task.steps() {
        let _ = sim.step(sbfc, &mut state, &mut ());
        for v in state.q.iter().chain(&state.qd).chain(&state.tc) {
            h = fnv(h, *v);
        }
    }
    h
}

/// The case study with its faults (30 s, both readings of ω), the Panda with friction and a
/// fault (1 s), and friction alone: the paths through the simulation's elementary functions.
fn simulation_hash() -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325;
    for omega in [Omega::PiOver4, Omega::OneOver4Pi] {
        let plant = case_study::plant(case_study::FAULT_ONSETS);
        let sbfc = case_study::sbfc(&plant.robot);
        h = run_hash(h, &plant, &case_study::task(omega, 30.0), &sbfc);
    }
    let (plant, task, sbfc) = fixtures::panda_case(1.0);
    h = run_hash(h, &plant, &task, &sbfc);
    // Friction over a sweep of velocities: its tanh is evaluated where the two builds of
    // glibc's differ (a run meets such arguments rarely).
    let mut d = [0.0; 7];
    for i in 0..100_000 {
        let qd = [-0.3 + 0.6 * f64::from(i) / 100_000.0; 7];
        plant.disturbance.eval(0.0, &[0.0; 7], &qd, &mut d);
        h = fnv(h, d[0]);
    }
    h
}

/// glibc's own `expm1`, `sin` and `tanh` over a sweep: differs between its builds.
fn libm_hash() -> u64 {
    (0..300_000).fold(0xcbf2_9ce4_8422_2325, |h, i| {
        let x = -10.0 + 20.0 * f64::from(i) / 300_000.0;
        fnv(fnv(fnv(h, x.exp_m1()), x.sin()), x.tanh())
    })
}

#[test]
fn bits_do_not_depend_on_the_c_librarys_build() {
    let (sim, libm) = (simulation_hash(), libm_hash());
    if std::env::var_os(CHILD).is_some() {
        println!("hashes {sim:016x} {libm:016x}");
        return;
    }
    if !cfg!(all(
        target_os = "linux",
        target_arch = "x86_64",
        target_env = "gnu"
    )) {
        eprintln!("not x86-64 glibc: nothing to switch");
        return;
    }
    let out = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "bits_do_not_depend_on_the_c_librarys_build",
            "--nocapture",
        ])
        .env(CHILD, "1")
        .env("GLIBC_TUNABLES", PLAIN_LIBM)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "child failed:\n{stdout}");
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("hashes "))
        .unwrap();
    let (child_sim, child_libm) = line.split_once(' ').unwrap();
    assert_eq!(
        child_sim,
        format!("{sim:016x}"),
        "the simulation's bits moved with glibc's build"
    );
    if std::is_x86_feature_detected!("fma") {
        assert_ne!(
            child_libm,
            format!("{libm:016x}"),
            "GLIBC_TUNABLES did not switch libm"
        );
    }
}
