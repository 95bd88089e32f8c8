//! The hot loop: one 10 kHz closed-loop step of the `cdc2024` case study (SBFC, faults, limits,
//! disturbance, RK4) and a whole 30 s run (docs/performance.md); and the two-link forward
//! dynamics on `L` lanes (the batched simulator's plant), per lane and call.

#[path = "../tests/common/fixtures.rs"]
mod fixtures;

use std::hint::black_box;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sbfc::control::Sbfc;
use sbfc::dynamics::two_link::TwoLinkLanes;
use sbfc::dynamics::{LaneDynamics, Lanes, TwoLink};
use sbfc::sim::metrics::{CostAccumulator, CostKind};
use sbfc::sim::{Plant, Simulator, Task};

/// One step per call, from a state inside the run (the loop wraps around after the run's
/// steps). `steps()` rounds through a libm call, so it is taken out of the timed loop.
fn one_step<'a>(plant: &'a Plant<TwoLink>, task: &'a Task, sbfc: &'a Sbfc) -> impl FnMut() + 'a {
    let mut sim = Simulator::new(plant, task).unwrap();
    let mut state = sim.initial_state(sbfc).unwrap();
    let steps = task.steps();
    move || {
        if state.k >= steps {
            state = sim.initial_state(sbfc).unwrap();
        }
        let _ = sim.step(sbfc, &mut state, &mut ());
        black_box(&state.q);
    }
}

fn closed_loop(c: &mut Criterion) {
    let (plant, task, sbfc) = fixtures::case_study(30.0);
    let mut sim = Simulator::new(&plant, &task).unwrap();
    c.bench_function("cdc2024 closed-loop step", |b| {
        b.iter(one_step(&plant, &task, &sbfc))
    });

    let mut group = c.benchmark_group("cdc2024 30 s run");
    group.sample_size(10);
    group.bench_function("SBFC, 300 000 steps, cost observer", |b| {
        b.iter(|| {
            let mut cost = CostAccumulator::new(CostKind::Rms, (0, 100_000), task.dt);
            sim.run(&sbfc, &mut cost).unwrap();
            black_box(cost.cost())
        })
    });
    group.finish();
}

/// Calls per benchmark iteration of [`lanes`].
const CALLS: usize = 1000;

/// `CALLS` forward dynamics on `L` lanes as RK4 makes them (one `FIRST` call, three later
/// stages), each state depending on the last `q̈` (semi-implicit Euler, 0.1 ms per four
/// calls as in a 10 kHz step), so that the figure is the simulator's chain and not
/// independent calls. The joints move at ≈ 1 rad/s, as in the case study: each lane crosses
/// a cell of its trigonometric cache every ≈ 20 steps.
#[inline(always)]
fn lanes_kernel<const L: usize>(arm: &TwoLink, ws: &mut TwoLinkLanes<L>, x: &mut [Lanes<L>; 4]) {
    let tau = [Lanes::splat(20.0), Lanes::splat(5.0)];
    let dt = 2.5e-5;
    for i in 0..CALLS {
        let (q, qd) = ([x[0], x[1]], [x[2], x[3]]);
        let mut qdd = [Lanes::splat(0.0); 2];
        if i % 4 == 0 {
            arm.forward_dynamics_lanes::<L, true>(ws, &q, &qd, &tau, &mut qdd);
        } else {
            arm.forward_dynamics_lanes::<L, false>(ws, &q, &qd, &tau, &mut qdd);
        }
        x[2] += qdd[0] * dt;
        x[3] += qdd[1] * dt;
        x[0] += x[2] * dt;
        x[1] += x[3] * dt;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn lanes_avx512(arm: &TwoLink, ws: &mut TwoLinkLanes<8>, x: &mut [Lanes<8>; 4]) {
    lanes_kernel(arm, ws, x)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn lanes_avx2(arm: &TwoLink, ws: &mut TwoLinkLanes<4>, x: &mut [Lanes<4>; 4]) {
    lanes_kernel(arm, ws, x)
}

fn lanes_sse2(arm: &TwoLink, ws: &mut TwoLinkLanes<2>, x: &mut [Lanes<2>; 4]) {
    lanes_kernel(arm, ws, x)
}

/// Lanes start `0.01` rad apart, every iteration (25 ms of motion) from the same state.
fn start<const L: usize>() -> [Lanes<L>; 4] {
    [
        Lanes::from_fn(|j| 0.3 + 0.01 * j as f64),
        Lanes::splat(-0.5),
        Lanes::splat(1.0),
        Lanes::splat(-0.8),
    ]
}

fn lanes<T: Measurement + 'static>(c: &mut Criterion<T>) {
    let arm = TwoLink::cdc2024();
    let mut group = c.benchmark_group("two-link forward_dynamics_lanes, 1000 calls");
    macro_rules! bench {
        ($name:literal, $l:literal, $feature:tt, $f:ident) => {
            #[cfg(target_arch = "x86_64")]
            if $l == 2 || std::is_x86_feature_detected!($feature) {
                group.throughput(Throughput::Elements((CALLS * $l) as u64));
                let mut ws = arm.lane_workspace::<$l>();
                let mut x = start::<$l>();
                group.bench_function($name, |b| {
                    b.iter(|| {
                        x = start();
                        // SAFETY: the CPU has the feature (checked above).
                        #[allow(unused_unsafe)]
                        unsafe {
                            $f(&arm, &mut ws, &mut x)
                        };
                        black_box(&x);
                    })
                });
            }
        };
    }
    bench!("L = 8, AVX-512", 8, "avx512f", lanes_avx512);
    bench!("L = 4, AVX2", 4, "avx2", lanes_avx2);
    bench!("L = 2, SSE2", 2, "sse2", lanes_sse2);
    group.finish();
}

/// The thread's CPU time (docs/performance.md): on a machine shared with other work it leaves
/// out the time the scheduler gave the core to others, which the wall clock counts.
struct OnCpu;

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

fn on_cpu_ns() -> u64 {
    thread_cpu_ns().expect("CLOCK_THREAD_CPUTIME_ID (Linux x86-64)")
}

static WALL: WallTime = WallTime;

impl Measurement for OnCpu {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        on_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        on_cpu_ns() - start
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        WALL.formatter()
    }
}

/// The step of [`closed_loop`] timed on the CPU.
fn closed_loop_on_cpu(c: &mut Criterion<OnCpu>) {
    let (plant, task, sbfc) = fixtures::case_study(30.0);
    c.bench_function("cdc2024 closed-loop step, time on the CPU", |b| {
        b.iter(one_step(&plant, &task, &sbfc))
    });
}

criterion_group!(benches, closed_loop);
criterion_group! {
    name = on_cpu;
    config = Criterion::default().with_measurement(OnCpu);
    targets = closed_loop_on_cpu, lanes
}
criterion_main!(benches, on_cpu);
