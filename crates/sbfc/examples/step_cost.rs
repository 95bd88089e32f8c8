//! What one closed-loop step of the case study costs, for docs/performance.md.
//!
//! - `step_cost steps N`: `N` steps of the `cdc2024` run (SBFC, faults, limits, disturbance,
//!   RK4; restarted every 30 s of simulated time), then the time per step, by the wall clock
//!   and on the CPU. Under `valgrind --tool=callgrind` the instruction count divided by `N`
//!   is the instructions per step (compare two runs of the same `N`: the set-up is the same).
//! - `step_cost fingerprint`: a hash of every step's state bits over four whole runs, to check
//!   that a speed-up changed no bit.
//! - `step_cost clock`: the core clock, from a chain of 10⁹ dependent 64-bit register
//!   additions `add x, y` (one cycle each on every x86-64 core): no performance counters are
//!   needed, so it works in a VM. Multiply a time by it to get cycles. (`add x, 1` would not
//!   do: Golden Cove and later fold chains of immediate additions at register renaming, and
//!   such a chain measures ≈ 21 "GHz" here.)
//!
//! Times on the CPU are the thread's CPU time (Linux `CLOCK_THREAD_CPUTIME_ID`): on a machine
//! shared with other processes they leave out the time the scheduler gave the core to others.

use std::hint::black_box;
use std::time::Instant;

use sbfc::case_study;
use sbfc::reference::Omega;

/// This thread's CPU time (ns), `clock_gettime(CLOCK_THREAD_CPUTIME_ID)` by a raw system call
/// (no `libc` dependency): exact to the nanosecond, unlike `/proc/self/schedstat`, which
/// advances only at scheduler ticks.
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
fn thread_cpu_ns() -> Option<u64> {
    let mut ts = [0i64; 2]; // struct timespec { tv_sec, tv_nsec }
    let ret: i64;
    // SAFETY: syscall 228 is clock_gettime(clockid, *mut timespec) on x86-64 Linux; clock 3 is
    // CLOCK_THREAD_CPUTIME_ID; it writes 16 bytes to `ts`, and clobbers rcx and r11 only.
    unsafe {
        std::arch::asm!(
            "syscall",
            inlateout("rax") 228i64 => ret,
            in("rdi") 3i64,
            in("rsi") ts.as_mut_ptr(),
            lateout("rcx") _,
            lateout("r11") _,
            options(nostack),
        );
    }
    (ret == 0).then(|| ts[0] as u64 * 1_000_000_000 + ts[1] as u64)
}

#[cfg(not(all(target_os = "linux", target_arch = "x86_64")))]
fn thread_cpu_ns() -> Option<u64> {
    None
}

fn steps(n: u64) {
    let plant = case_study::plant(case_study::FAULT_ONSETS);
    let sbfc = case_study::sbfc(&plant.robot);
    let task = case_study::task(Omega::PiOver4, 30.0);
    let mut sim = sbfc::sim::Simulator::new(&plant, &task).expect("the case study is valid");
    let mut state = sim.initial_state(&sbfc).expect("SBFC fits");
    let steps = task.steps();
    let (start, cpu) = (Instant::now(), thread_cpu_ns());
    for _ in 0..n {
        if state.k >= steps {
            state = sim.initial_state(&sbfc).expect("SBFC fits");
        }
        let _ = sim.step(&sbfc, &mut state, &mut ());
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / n as f64;
    let cpu = thread_cpu_ns()
        .zip(cpu)
        .map(|(b, a)| (b - a) as f64 / n as f64);
    let cpu = cpu.map_or(String::new(), |c| format!(", {c:.1} ns on the CPU"));
    println!(
        "{n} steps: {ns:.1} ns per step{cpu}; q = {:?}",
        black_box(&state.q)
    );
}

/// A fingerprint of every step's state bits over whole 30 s runs (both readings of ω, with
/// and without faults): equal fingerprints before and after a speed-up mean equal bits.
fn fingerprint() {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for omega in [Omega::PiOver4, Omega::OneOver4Pi] {
        for onsets in [case_study::FAULT_ONSETS, (1e9, 1e9)] {
            let plant = case_study::plant(onsets);
            let sbfc = case_study::sbfc(&plant.robot);
            let task = case_study::task(omega, 30.0);
            let mut sim = sbfc::sim::Simulator::new(&plant, &task).expect("valid");
            let mut state = sim.initial_state(&sbfc).expect("SBFC fits");
            while state.k < task.steps() {
                let _ = sim.step(&sbfc, &mut state, &mut ());
                for v in state.q.iter().chain(&state.qd).chain(&state.tc) {
                    h = (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
    }
    println!("fingerprint {h:016x}");
}

#[cfg(target_arch = "x86_64")]
fn clock() {
    const ADDS: u64 = 1_000_000_000;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let (mut x, one): (u64, u64) = (black_box(0), black_box(1));
        let (start, cpu) = (Instant::now(), thread_cpu_ns());
        // 10⁷ iterations of 100 dependent `add`s (the loop's own counter runs beside them).
        for _ in 0..ADDS / 100 {
            // SAFETY: register arithmetic only.
            unsafe {
                std::arch::asm!(
                    ".rept 100", "add {x}, {one}", ".endr",
                    x = inout(reg) x,
                    one = in(reg) one,
                    options(nomem, nostack),
                );
            }
        }
        black_box(x);
        let wall = start.elapsed().as_secs_f64();
        let on_cpu = thread_cpu_ns().zip(cpu).map(|(b, a)| (b - a) as f64 * 1e-9);
        best = best.min(on_cpu.unwrap_or(wall));
    }
    println!(
        "core clock ≈ {:.3} GHz (best of 5 chains of 1e9 dependent adds, time on the CPU)",
        ADDS as f64 / best / 1e9
    );
}

#[cfg(not(target_arch = "x86_64"))]
fn clock() {
    println!("the clock measurement is written for x86-64");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["steps", n] => steps(n.parse().expect("a number of steps")),
        ["clock"] => clock(),
        ["fingerprint"] => fingerprint(),
        _ => eprintln!("usage: step_cost steps N | step_cost clock | step_cost fingerprint"),
    }
}
