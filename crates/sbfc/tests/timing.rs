//! When a command reaches the actuators (docs/simulation.md, "Timing"): a delay of exactly
//! `delay · control_every` steps, jitter within `0..=jitter` steps drawn as documented,
//! commands that never overtake, `T_c = 0` until the first arrives, and reproducible runs.

mod common;
// The counting allocator (thread-local counts, on only inside `allocations`).
#[path = "common/alloc_counter.rs"]
mod alloc_counter;

use std::collections::VecDeque;
use std::ops::ControlFlow;

use common::fixtures;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sbfc::control::{ControlInput, Controller, Sbfc, SbfcState, Signal};
use sbfc::dynamics::TwoLink;
use sbfc::sim::{Observer, Outcome, Plant, Sample, Simulator, Task, Timing};

/// A controller whose command is its sample index: `T_c = 1e-6 · (k + 1)` on every joint.
struct Index {
    dt: f64,
}

impl Index {
    fn command(k: u64) -> f64 {
        1e-6 * (k as f64 + 1.0)
    }
}

impl Controller for Index {
    type State = ();
    fn dof(&self) -> usize {
        2
    }
    fn init_state(&self) {}
    fn step(&self, _: &mut (), input: &ControlInput<'_>, tc: &mut [f64]) {
        let k = (input.t / self.dt).round() as u64;
        tc.fill(Self::command(k));
    }
}

/// The commanded torque at the actuators, step by step.
#[derive(Default)]
struct Applied(Vec<f64>);

impl Observer for Applied {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        assert_eq!(s.tc[0], s.tc[1]);
        self.0.push(s.tc[0]);
        ControlFlow::Continue(())
    }
}

fn applied(task: &Task) -> Vec<f64> {
    let plant = fixtures::healthy_cdc2024_plant();
    let mut a = Applied::default();
    let out = Simulator::new(&plant, task)
        .unwrap()
        .run(&Index { dt: task.dt }, &mut a)
        .unwrap();
    assert_eq!(out, Outcome::Completed { k: task.steps() });
    a.0
}

fn task(control_every: u32, timing: Timing) -> Task {
    let mut t = fixtures::task(0.2);
    t.control_every = control_every;
    t.timing = timing;
    t
}

/// With a delay of `d` control periods the actuators hold, at step `k`, the command of the last
/// control sample at or before `k − d · control_every`, and `T_c = 0` before that.
#[test]
fn a_delay_is_exactly_its_number_of_control_periods() {
    for every in [1u32, 3, 10] {
        for delay in [0u32, 1, 4] {
            let timing = Timing {
                delay,
                ..Timing::default()
            };
            let got = applied(&task(every, timing));
            let (ce, latency) = (u64::from(every), u64::from(delay * every));
            for (k, &tc) in got.iter().enumerate() {
                let k = k as u64;
                let want = if k >= latency {
                    Index::command((k - latency) / ce * ce)
                } else {
                    0.0
                };
                assert_eq!(tc, want, "every {every}, delay {delay}, step {k}");
            }
        }
    }
}

/// The arrival steps of the documented model, computed independently: `j_m` from one word of
/// ChaCha8 stream `m` of the seed, `a_m = max(k_m + latency + j_m, a_{m−1})`; the actuators hold
/// the command of the last `m` with `a_m ≤ k`.
fn model(every: u32, t: Timing, steps: u64) -> (Vec<f64>, Vec<u64>) {
    let ce = u64::from(every);
    let mut arrivals: Vec<(u64, u64)> = Vec::new();
    let mut jitters = Vec::new();
    for m in 0..steps.div_ceil(ce) {
        let mut rng = ChaCha8Rng::seed_from_u64(t.seed);
        rng.set_stream(m);
        let j = if t.jitter == 0 {
            0
        } else {
            ((u128::from(rng.next_u64()) * u128::from(t.jitter + 1)) >> 64) as u64
        };
        jitters.push(j);
        let k = m * ce;
        let a = (k + u64::from(t.delay) * ce + j).max(arrivals.last().map_or(0, |p| p.0));
        arrivals.push((a, k));
    }
    let held = (0..steps)
        .map(|k| {
            arrivals
                .iter()
                .rev()
                .find(|(a, _)| *a <= k)
                .map_or(0.0, |(_, km)| Index::command(*km))
        })
        .collect();
    (held, jitters)
}

/// Jittered commands arrive as the model says, within `[latency, latency + jitter]` steps of
/// their sample unless held back by the one before (never overtaking); the jitter takes every
/// value of `0..=jitter` about equally often; the same seed gives the same run, another seed
/// another.
#[test]
fn jitter_is_bounded_ordered_and_the_documented_draw() {
    for (every, delay, jitter) in [(4u32, 1u32, 5u32), (1, 0, 3), (2, 2, 7), (10, 0, 25)] {
        let t = Timing {
            delay,
            jitter,
            seed: 9,
        };
        let task = task(every, t);
        let got = applied(&task);
        let (want, jitters) = model(every, t, task.steps());
        assert_eq!(got, want, "every {every}, delay {delay}, jitter {jitter}");
        // Never overtaking: the command held only moves forward.
        assert!(got.windows(2).all(|w| w[1] >= w[0]));
        // Each held command is between latency and latency + jitter + every − 1 steps old.
        let latency = f64::from(delay * every);
        for (k, &tc) in got.iter().enumerate().filter(|(_, tc)| **tc > 0.0) {
            let age = k as f64 - (tc / 1e-6 - 1.0).round();
            let oldest = latency + f64::from(jitter + every - 1);
            assert!((latency..=oldest).contains(&age), "step {k}: age {age}");
        }
        // Uniform over 0..=jitter: each value near its expected count (4 standard deviations).
        let n = jitters.len() as f64;
        let p = 1.0 / f64::from(jitter + 1);
        for v in 0..=u64::from(jitter) {
            let count = jitters.iter().filter(|&&j| j == v).count() as f64;
            assert!(
                (count - n * p).abs() < 4.0 * (n * p * (1.0 - p)).sqrt(),
                "jitter {v}: {count} of {n}"
            );
        }
        assert_eq!(got, applied(&task), "same seed, same run");
        let other = Timing { seed: 10, ..t };
        assert_ne!(got, applied(&self::task(every, other)), "another seed");
    }
}

/// Every bit of the state, the command, the signals and `S(T)` of every sample.
#[derive(Default)]
struct Bits(Vec<u64>);

impl Observer for Bits {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        for v in [s.q, s.qd, s.tc, s.signals, &s.actuators.s] {
            self.0.extend(v.iter().map(|x| x.to_bits()));
        }
        ControlFlow::Continue(())
    }
}

fn bits<C: Controller>(plant: &Plant<TwoLink>, task: &Task, c: &C) -> Vec<u64> {
    let mut b = Bits::default();
    let out = Simulator::new(plant, task).unwrap().run(c, &mut b).unwrap();
    assert_eq!(out, Outcome::Completed { k: task.steps() });
    b.0
}

/// SBFC delayed by the simulator is SBFC delaying its own output by the same number of samples
/// with ideal timing: bit for bit the same closed loop.
#[test]
fn a_delayed_loop_is_the_loop_of_a_delayed_controller() {
    /// SBFC whose output leaves `d` control samples late (0 before the first).
    struct Delayed {
        inner: Sbfc,
        d: usize,
    }
    #[derive(Clone)]
    struct DelayedState {
        inner: SbfcState,
        fifo: VecDeque<Vec<f64>>,
    }
    impl Controller for Delayed {
        type State = DelayedState;
        fn dof(&self) -> usize {
            2
        }
        fn check_period(&self, ts: f64) -> Result<(), sbfc::Error> {
            self.inner.check_period(ts)
        }
        fn init_state(&self) -> DelayedState {
            DelayedState {
                inner: self.inner.init_state(),
                fifo: VecDeque::new(),
            }
        }
        fn step(&self, s: &mut DelayedState, input: &ControlInput<'_>, tc: &mut [f64]) {
            let mut out = vec![0.0; 2];
            self.inner.step(&mut s.inner, input, &mut out);
            s.fifo.push_back(out);
            if s.fifo.len() > self.d {
                tc.copy_from_slice(&s.fifo.pop_front().unwrap());
            } else {
                tc.fill(0.0);
            }
        }
        fn signal_info(&self) -> &'static [Signal] {
            self.inner.signal_info()
        }
        fn signals(&self, s: &DelayedState, input: &ControlInput<'_>, out: &mut [f64]) {
            self.inner.signals(&s.inner, input, out);
        }
    }
    let (plant, base, sbfc) = fixtures::case_study(0.5);
    for (every, d) in [(1u32, 3u32), (5, 2)] {
        let mut ideal = base.clone();
        ideal.control_every = every;
        let mut delayed = ideal.clone();
        delayed.timing.delay = d;
        let by_simulator = bits(&plant, &delayed, &sbfc);
        let wrapper = Delayed {
            inner: sbfc.clone(),
            d: d as usize,
        };
        assert_eq!(
            bits(&plant, &ideal, &wrapper),
            by_simulator,
            "every {every}, delay {d}"
        );
        // The delay matters (the comparison can fail).
        assert_ne!(bits(&plant, &ideal, &sbfc), by_simulator);
    }
}

/// `initial_state` empties the queue: a reused simulator and a run resumed in chunks on one
/// simulator give the bits of a fresh run.
#[test]
fn runs_with_timing_are_reproducible() {
    let t = Timing {
        delay: 2,
        jitter: 3,
        seed: 1,
    };
    let task = task(2, t);
    let plant = fixtures::healthy_cdc2024_plant();
    let c = Index { dt: task.dt };
    let fresh = applied(&task);
    let mut sim = Simulator::new(&plant, &task).unwrap();
    sim.run(&c, &mut Applied::default()).unwrap();
    let mut again = Applied::default();
    sim.run(&c, &mut again).unwrap();
    assert_eq!(again.0, fresh, "a reused simulator starts afresh");
    let mut state = sim.initial_state(&c).unwrap();
    let mut chunks = Applied::default();
    for k_end in [1, 3, 700, 2000] {
        sim.run_until(&c, &mut state, k_end, &mut chunks);
    }
    assert_eq!(chunks.0, fresh, "resumed in chunks");
}

/// A run resumed from a snapshot on a fresh simulator (as look-ahead rollouts are) holds the
/// snapshot's `T_c` until its own first command arrives: the commands in flight at the
/// snapshot belong to the simulator that sent them (docs/simulation.md, "Timing").
#[test]
fn a_resumed_run_holds_the_snapshots_command_until_its_own_arrives() {
    let t = Timing {
        delay: 3,
        ..Timing::default()
    };
    let task = task(1, t);
    let plant = fixtures::healthy_cdc2024_plant();
    let c = Index { dt: task.dt };
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut state = sim.initial_state(&c).unwrap();
    sim.run_until(&c, &mut state, 100, &mut ());
    let held = state.tc[0];
    assert_eq!(held, Index::command(96));
    let mut fresh = Simulator::new(&plant, &task).unwrap();
    fresh.initial_state(&c).unwrap();
    let mut a = Applied::default();
    fresh.run_until(&c, &mut state, 110, &mut a);
    assert_eq!(a.0[..3], [held; 3]);
    assert_eq!(a.0[3], Index::command(100));
    assert_eq!(a.0[9], Index::command(106));
}

/// With sensors (noise, quantisation, differences) and timing (delay, jitter) on, a step
/// allocates nothing: the readings, the filter and the queue of commands are allocated in
/// `Simulator::new`.
#[test]
fn steps_with_sensors_and_timing_do_not_allocate() {
    use sbfc::sim::{JointSensor, Sensors, VelocitySource};
    alloc_counter::assert_counter_counts();
    let (plant, mut task, sbfc) = fixtures::case_study(0.2);
    task.control_every = 2;
    task.sensors = Sensors {
        joints: vec![
            JointSensor {
                resolution: 1e-4,
                noise_q: 1e-5,
                noise_qd: 0.0,
                bias: 1e-3,
            };
            2
        ],
        velocity: VelocitySource::Difference { cutoff: 200.0 },
        seed: 4,
    };
    task.timing = Timing {
        delay: 3,
        jitter: 5,
        seed: 8,
    };
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut state = sim.initial_state(&sbfc).unwrap();
    sim.run_until(&sbfc, &mut state, 10, &mut ());
    let n = alloc_counter::allocations(|| {
        sim.run_until(&sbfc, &mut state, task.steps(), &mut ());
    });
    assert_eq!(n, 0, "allocations in {} steps", task.steps() - 10);
    assert!(state.q.iter().all(|q| q.is_finite()));
}
