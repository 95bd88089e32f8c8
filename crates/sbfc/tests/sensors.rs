//! What the controller measures (docs/sensors.md): quantisation within half a count, Gaussian
//! noise with its statistics and seeds, an exact bias, the difference filter's closed-form
//! responses, the readings the controller gets in a closed loop while observers see the truth,
//! and bit-identity when the sensors are ideal.

mod common;

use std::f64::consts::{PI, TAU};
use std::ops::ControlFlow;

use common::fixtures;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sbfc::Error;
use sbfc::case_study;
use sbfc::control::{ControlInput, Controller};
use sbfc::dynamics::{Joint, JointKind, Manipulator};
use sbfc::sim::metrics::CostKind;
use sbfc::sim::{
    JointSensor, Observer, Outcome, Sample, SensorState, Sensors, Simulator, Timing, VelocitySource,
};

fn joints(n: usize) -> Vec<Joint> {
    (0..n)
        .map(|i| Joint {
            name: format!("j{}", i + 1),
            kind: JointKind::Revolute,
            position: None,
            velocity: None,
            effort: None,
        })
        .collect()
}

fn sensor(resolution: f64, noise_q: f64, noise_qd: f64, bias: f64) -> JointSensor {
    JointSensor {
        resolution,
        noise_q,
        noise_qd,
        bias,
    }
}

/// One reading of `(q, q̇)` at control sample `m` from a state that may remember earlier ones.
fn read(s: &Sensors, st: &mut SensorState, m: u64, q: &[f64], qd: &[f64]) -> (Vec<f64>, Vec<f64>) {
    s.measure(st, m, q, qd);
    (st.q().to_vec(), st.qd().to_vec())
}

// ---------------------------------------------------------------------------------------------
// The reading, joint by joint
// ---------------------------------------------------------------------------------------------

/// `|quantise(q) − q| ≤ r/2` over a sweep of 200 001 positions across several revolutions, for
/// a 4096-count encoder (r = 2π/4096) and a coarse one; every reading a whole number of counts.
#[test]
fn quantisation_error_is_at_most_half_a_count() {
    for counts in [4096.0, 7.0] {
        let r = TAU / counts;
        let s = Sensors {
            joints: vec![sensor(r, 0.0, 0.0, 0.0)],
            ..Sensors::default()
        };
        let mut st = s.state(1, 1e-3);
        let mut worst: f64 = 0.0;
        for i in 0..=200_000 {
            let q = -10.0 + 20.0 * f64::from(i) / 200_000.0;
            let (q_m, _) = read(&s, &mut st, i as u64, &[q], &[0.0]);
            let err = (q_m[0] - q).abs();
            // Half a count, and the rounding of `r · n` (a few ulps of |q| ≤ 10).
            assert!(err <= r / 2.0 + 4.0 * f64::EPSILON * 10.0, "q = {q}: {err}");
            let n = q_m[0] / r;
            assert!((n - n.round()).abs() < 1e-9, "q = {q}: {n} counts");
            worst = worst.max(err);
        }
        // The sweep is fine enough to come close to the bound (the test can fail).
        assert!(
            worst > 0.49 * r,
            "{counts}: worst {worst} vs r/2 = {}",
            r / 2.0
        );
    }
}

/// A bias shifts the reading by exactly itself; the velocity reading is the true one.
#[test]
fn bias_shifts_the_reading_exactly() {
    let s = Sensors {
        joints: vec![sensor(0.0, 0.0, 0.0, 0.01), sensor(0.0, 0.0, 0.0, -0.25)],
        ..Sensors::default()
    };
    let mut st = s.state(2, 1e-4);
    for (m, (q, qd)) in [([0.3, -1.2], [0.5, 4.0]), ([-2.0, 7.5], [-3.0, 0.0])]
        .into_iter()
        .enumerate()
    {
        let (q_m, qd_m) = read(&s, &mut st, m as u64, &q, &qd);
        assert_eq!(q_m, [q[0] + 0.01, q[1] - 0.25]);
        assert_eq!(qd_m, qd);
    }
    // Bias before quantisation: 0.26 + 0.05 = 0.31 reads as 3 counts of 0.1.
    let s = Sensors {
        joints: vec![sensor(0.1, 0.0, 0.0, 0.05)],
        ..Sensors::default()
    };
    let (q_m, _) = read(&s, &mut s.state(1, 1e-4), 0, &[0.26], &[0.0]);
    assert_eq!(q_m, [0.1 * 3.0]);
}

/// Noise on `q` and `q̇` over 40 000 samples with a fixed seed: means within 4 standard errors
/// of 0, standard deviations within 4 standard errors of σ, `n_q` and `n_q̇` uncorrelated,
/// the tails of a normal distribution (≈ 4.55 % beyond 2σ); the same seed gives the same bits,
/// another seed others.
#[test]
fn noise_has_the_statistics_of_its_standard_deviation() {
    const N: usize = 40_000;
    let (sq, sqd) = (2e-3, 5e-2);
    let s = Sensors {
        joints: vec![sensor(0.0, sq, sqd, 0.0), sensor(0.0, 3.0 * sq, 0.0, 0.0)],
        velocity: VelocitySource::Sensor,
        seed: 42,
    };
    let draws = |s: &Sensors| {
        let mut st = s.state(2, 1e-4);
        (0..N as u64)
            .map(|m| read(s, &mut st, m, &[1.0, -1.0], &[0.5, 0.0]))
            .map(|(q, qd)| [q[0] - 1.0, qd[0] - 0.5, q[1] + 1.0, qd[1]])
            .collect::<Vec<_>>()
    };
    let x = draws(&s);
    let n = N as f64;
    for (col, sigma) in [(0, sq), (1, sqd), (2, 3.0 * sq)] {
        let mean = x.iter().map(|r| r[col]).sum::<f64>() / n;
        let var = x.iter().map(|r| (r[col] - mean).powi(2)).sum::<f64>() / (n - 1.0);
        assert!(mean.abs() < 4.0 * sigma / n.sqrt(), "{col}: mean {mean}");
        // The standard error of a sample standard deviation is ≈ σ/√(2N).
        let sd = var.sqrt();
        assert!(
            (sd - sigma).abs() < 4.0 * sigma / (2.0 * n).sqrt(),
            "{col}: sd {sd}"
        );
        let tail = x.iter().filter(|r| r[col].abs() > 2.0 * sigma).count() as f64 / n;
        assert!(
            (tail - 0.0455).abs() < 4.0 * (0.0455f64 * 0.9545 / n).sqrt(),
            "{col}: {tail}"
        );
    }
    // The joint without velocity noise reads q̇ exactly.
    assert!(x.iter().all(|r| r[3] == 0.0));
    // One Box–Muller pair per joint: its two halves are independent.
    let corr = x.iter().map(|r| r[0] * r[1]).sum::<f64>() / n / (sq * sqd);
    assert!(corr.abs() < 4.0 / n.sqrt(), "corr {corr}");
    let bits = |x: &[[f64; 4]]| x.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&x), bits(&draws(&s)), "same seed, same bits");
    let other = draws(&Sensors {
        seed: 43,
        ..s.clone()
    });
    assert_ne!(bits(&x), bits(&other), "another seed, other noise");
}

/// The documented draw: stream `m` of ChaCha8 seeded with the seed, two words per joint in
/// joint order, Box–Muller (cos half on `q`, sin half on `q̇`). A reading at sample `m` is a
/// function of `m` alone: the same from a fresh state as after any other readings. (sbfc takes
/// the logarithm, sine and cosine from its own `ln` and `sin_cos`, each within 1 ulp of std's,
/// which this test uses: the root and the two products after them may then round up to 4 ulp
/// apart.)
#[test]
fn noise_is_the_documented_draw_of_its_sample() {
    let (sq, sqd) = (1e-3, 2e-2);
    let s = Sensors {
        joints: vec![sensor(0.0, sq, sqd, 0.0); 3],
        velocity: VelocitySource::Sensor,
        seed: 7,
    };
    let mut running = s.state(3, 1e-4);
    for m in 0..50u64 {
        let (q_m, qd_m) = read(&s, &mut running, m, &[0.0; 3], &[0.0; 3]);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        rng.set_stream(m);
        for i in 0..3 {
            let (a, b) = (rng.next_u64(), rng.next_u64());
            let u1 = ((a >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
            let u2 = (b >> 11) as f64 / (1u64 << 53) as f64;
            let r = (-2.0 * u1.ln()).sqrt();
            let (sin, cos) = (TAU * u2).sin_cos();
            let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).abs();
            assert!(
                ulps(q_m[i], 0.0 + sq * (r * cos)) <= 4,
                "m = {m}, joint {i}"
            );
            assert!(
                ulps(qd_m[i], 0.0 + sqd * (r * sin)) <= 4,
                "m = {m}, joint {i}"
            );
        }
        let fresh = read(&s, &mut s.state(3, 1e-4), m, &[0.0; 3], &[0.0; 3]);
        assert_eq!(fresh, (q_m, qd_m));
    }
}

// ---------------------------------------------------------------------------------------------
// The difference filter: v_m = α v_{m−1} + (1 − α)(q_m − q_{m−1})/Ts, α = exp(−2π f_c Ts)
// ---------------------------------------------------------------------------------------------

fn difference(cutoff: f64) -> Sensors {
    Sensors {
        joints: Vec::new(),
        velocity: VelocitySource::Difference { cutoff },
        seed: 0,
    }
}

/// A ramp `q = c t`: the first reading is 0 (no earlier one), then `v_m = c (1 − α^m)`, the
/// first-order filter's step response to the constant difference `c`.
#[test]
fn a_ramp_is_read_as_its_slope_after_the_filters_rise() {
    let (ts, fc, c) = (1e-3, 20.0, 0.7);
    let alpha = (-TAU * fc * ts).exp();
    let s = difference(fc);
    let mut st = s.state(1, ts);
    for m in 0..400u64 {
        let t = m as f64 * ts;
        let (_, v) = read(&s, &mut st, m, &[c * t], &[123.0]);
        let want = c * (1.0 - alpha.powi(m as i32));
        assert!((v[0] - want).abs() < 1e-12, "m = {m}: {} vs {want}", v[0]);
    }
    assert!((st.qd()[0] - c).abs() < 1e-12, "steady state: the slope");
}

/// A parabola `q = a t²/2` (velocity `a t`): in steady state the reading lags the true velocity
/// by `Ts/2` (the backward difference) plus `α Ts/(1 − α)` (the filter).
#[test]
fn a_parabola_is_read_with_the_filters_lag() {
    let (ts, fc, a) = (5e-4, 50.0, 3.0);
    let alpha = (-TAU * fc * ts).exp();
    let lag = ts / 2.0 + alpha * ts / (1.0 - alpha);
    let s = difference(fc);
    let mut st = s.state(1, ts);
    let mut v = 0.0;
    let m_end = 2000u64;
    for m in 0..=m_end {
        let t = m as f64 * ts;
        v = read(&s, &mut st, m, &[a * t * t / 2.0], &[0.0]).1[0];
    }
    let t = m_end as f64 * ts;
    assert!((v - a * (t - lag)).abs() < 1e-9, "{v} vs {}", a * (t - lag));
    // The lag is not the true velocity's: the test can tell them apart.
    assert!((v - a * t).abs() > 1e-3);
}

/// A step of `h` at sample `m0`: `v_{m0+j} = (1 − α) α^j h / Ts`, the filter's impulse response.
#[test]
fn a_step_is_read_as_the_filters_impulse_response() {
    let (ts, fc, h) = (1e-3, 10.0, 0.2);
    let alpha = (-TAU * fc * ts).exp();
    let s = difference(fc);
    let mut st = s.state(1, ts);
    let m0 = 5;
    for m in 0..60u64 {
        let q = if m >= m0 { h } else { 0.0 };
        let v = read(&s, &mut st, m, &[q], &[0.0]).1[0];
        let want = if m >= m0 {
            (1.0 - alpha) * alpha.powi((m - m0) as i32) * h / ts
        } else {
            0.0
        };
        assert!(
            (v - want).abs() < 1e-12 * (h / ts),
            "m = {m}: {v} vs {want}"
        );
    }
    // After a reset the filter starts again: the first reading is 0 whatever q is.
    st.reset();
    assert_eq!(read(&s, &mut st, 60, &[5.0], &[1.0]).1, [0.0]);
}

// ---------------------------------------------------------------------------------------------
// In the closed loop
// ---------------------------------------------------------------------------------------------

/// A PD controller that records what it was given at each control sample (in its state).
#[derive(Clone)]
struct Recording;

#[derive(Clone, Default)]
struct Seen {
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
}

impl Controller for Recording {
    type State = Seen;
    fn dof(&self) -> usize {
        2
    }
    fn init_state(&self) -> Seen {
        Seen::default()
    }
    fn step(&self, s: &mut Seen, input: &ControlInput<'_>, tc: &mut [f64]) {
        s.t.push(input.t);
        s.q.push(input.q.to_vec());
        s.qd.push(input.qd.to_vec());
        for (i, tc) in tc.iter_mut().enumerate() {
            *tc = -100.0 * (input.q[i] - input.q_d[i]) - 10.0 * (input.qd[i] - input.qd_d[i]);
        }
    }
}

/// What observers saw, step by step.
#[derive(Default)]
struct Log {
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    q_m: Vec<Vec<f64>>,
    qd_m: Vec<Vec<f64>>,
    e1: Vec<Vec<f64>>,
    q_d: Vec<Vec<f64>>,
}

impl Observer for Log {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        self.q.push(s.q.to_vec());
        self.qd.push(s.qd.to_vec());
        self.q_m.push(s.q_m.to_vec());
        self.qd_m.push(s.qd_m.to_vec());
        self.e1.push(s.e1.to_vec());
        self.q_d.push(s.q_d.to_vec());
        ControlFlow::Continue(())
    }
}

fn noisy_sensors(velocity: VelocitySource) -> Sensors {
    let noise_qd = if velocity == VelocitySource::Sensor {
        0.01
    } else {
        0.0
    };
    Sensors {
        joints: vec![
            sensor(TAU / 4096.0, 1e-4, noise_qd, 0.002),
            sensor(TAU / 1024.0, 0.0, noise_qd, -0.001),
        ],
        velocity,
        seed: 11,
    }
}

/// The controller gets, at each control sample, the sensors' reading of the true state at that
/// sample (recomputed here from the observed state); observers get the true state, the true
/// errors, and the reading held between control samples.
#[test]
fn the_controller_sees_the_readings_and_observers_the_truth() {
    let plant = fixtures::healthy_cdc2024_plant();
    let mut task = fixtures::task(0.2);
    task.control_every = 10;
    task.sensors = noisy_sensors(VelocitySource::Sensor);
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut state = sim.initial_state(&Recording).unwrap();
    let mut log = Log::default();
    let out = sim.run_until(&Recording, &mut state, task.steps(), &mut log);
    assert_eq!(out, Outcome::Completed { k: 2000 });
    let seen = &state.controller;
    assert_eq!(seen.q.len(), 200);
    for (m, (q_c, qd_c)) in seen.q.iter().zip(&seen.qd).enumerate() {
        let k = m * 10;
        assert_eq!(seen.t[m], task.time(k as u64));
        let mut fresh = task.sensors.state(2, task.control_period());
        let want = read(&task.sensors, &mut fresh, m as u64, &log.q[k], &log.qd[k]);
        assert_eq!((q_c, qd_c), (&want.0, &want.1), "control sample {m}");
        assert_ne!(q_c, &log.q[k], "the reading is not the truth");
        for j in k..k + 10 {
            assert_eq!((&log.q_m[j], &log.qd_m[j]), (q_c, qd_c), "held at step {j}");
            for i in 0..2 {
                assert_eq!(log.e1[j][i], log.q[j][i] - log.q_d[j][i], "true e1");
            }
        }
    }
}

/// Without a velocity sensor the controller's `q̇` is the filter of its own `q` readings, at the
/// control period, starting from 0.
#[test]
fn without_a_velocity_sensor_the_controller_differences_its_readings() {
    let plant = fixtures::healthy_cdc2024_plant();
    let mut task = fixtures::task(0.1);
    task.control_every = 4;
    let fc = 100.0;
    task.sensors = noisy_sensors(VelocitySource::Difference { cutoff: fc });
    let mut sim = Simulator::new(&plant, &task).unwrap();
    let mut state = sim.initial_state(&Recording).unwrap();
    sim.run_until(&Recording, &mut state, task.steps(), &mut ());
    let (seen, ts) = (&state.controller, task.control_period());
    let alpha = (-2.0 * PI * fc * ts).exp();
    assert_eq!(seen.qd[0], [0.0, 0.0]);
    for m in 1..seen.q.len() {
        for i in 0..2 {
            let want =
                alpha * seen.qd[m - 1][i] + (1.0 - alpha) * (seen.q[m][i] - seen.q[m - 1][i]) / ts;
            assert_eq!(seen.qd[m][i], want, "sample {m}, joint {i}");
        }
    }
}

/// Every bit of every sample.
#[derive(Default)]
struct Bits(Vec<u64>);

impl Observer for Bits {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        self.0.push(s.k);
        let all: [&[f64]; 9] = [
            s.q,
            s.qd,
            s.q_m,
            s.qd_m,
            s.e1,
            s.e2,
            s.tc,
            s.signals,
            &s.actuators.s,
        ];
        for v in all {
            self.0.extend(v.iter().map(|x| x.to_bits()));
        }
        ControlFlow::Continue(())
    }
}

/// Ideal sensors however they are written (none, or an all-zero sensor per joint, any seed)
/// give the bits of the default task; with ideal sensors the readings are the state itself.
#[test]
fn ideal_sensors_are_bit_identical_to_none() {
    let (plant, task, sbfc) = fixtures::case_study(0.3);
    let run = |task: &sbfc::sim::Task| {
        let mut b = Bits::default();
        let out = Simulator::new(&plant, task).unwrap().run(&sbfc, &mut b);
        assert_eq!(out, Ok(Outcome::Completed { k: 3000 }));
        b.0
    };
    let default = run(&task);
    let mut listed = task.clone();
    listed.sensors = Sensors {
        joints: vec![JointSensor::default(); 2],
        velocity: VelocitySource::Sensor,
        seed: 12345,
    };
    listed.timing = Timing {
        delay: 0,
        jitter: 0,
        seed: 99,
    };
    assert!(listed.sensors.is_ideal() && listed.timing.is_ideal());
    assert_eq!(run(&listed), default);
    // Not a vacuous comparison: a real sensor changes the bits.
    let mut noisy = task.clone();
    noisy.sensors = noisy_sensors(VelocitySource::Sensor);
    assert_ne!(run(&noisy), default);
}

/// A run with sensors is a pure function of its inputs: the same bits twice, from a reused
/// simulator (`initial_state` resets the filter), and resumed in chunks on one simulator.
#[test]
fn runs_with_sensors_are_reproducible() {
    let (plant, mut task, sbfc) = fixtures::case_study(0.3);
    task.control_every = 2;
    task.sensors = noisy_sensors(VelocitySource::Difference { cutoff: 200.0 });
    let run = || {
        let mut b = Bits::default();
        Simulator::new(&plant, &task)
            .unwrap()
            .run(&sbfc, &mut b)
            .unwrap();
        b.0
    };
    let first = run();
    assert_eq!(first, run());
    let mut sim = Simulator::new(&plant, &task).unwrap();
    sim.run(&sbfc, &mut Bits::default()).unwrap();
    let mut again = Bits::default();
    sim.run(&sbfc, &mut again).unwrap();
    assert_eq!(first, again.0, "a reused simulator starts afresh");
    let mut chunks = Bits::default();
    let mut state = sim.initial_state(&sbfc).unwrap();
    for k_end in [1, 777, 1500, 3000] {
        sim.run_until(&sbfc, &mut state, k_end, &mut chunks);
    }
    assert_eq!(first, chunks.0, "resumed in chunks");
}

/// Settings the simulator cannot use are errors that name the field and the joint.
#[test]
fn invalid_sensors_are_clear_errors() {
    let (plant, task, _) = fixtures::case_study(0.1);
    let with = |sensors: Sensors| {
        let mut t = task.clone();
        t.sensors = sensors;
        Simulator::new(&plant, &t).map(|_| ()).unwrap_err()
    };
    let e = with(Sensors {
        joints: vec![JointSensor::default(); 3],
        ..Sensors::default()
    });
    assert!(
        matches!(
            e,
            Error::Size {
                what: "sensors.joints",
                got: 3,
                expected: 2
            }
        ),
        "{e}"
    );
    let e = with(Sensors {
        joints: vec![sensor(0.0, 0.0, 0.0, 0.0), sensor(0.0, -1.0, 0.0, 0.0)],
        ..Sensors::default()
    });
    let Error::Joint {
        joint: 1, source, ..
    } = &e
    else {
        panic!("{e}")
    };
    assert!(
        matches!(
            **source,
            Error::Invalid {
                field: "sensors.noise_q",
                ..
            }
        ),
        "{e}"
    );
    let e = with(Sensors {
        joints: vec![sensor(0.0, 0.0, 0.1, 0.0); 2],
        velocity: VelocitySource::Difference { cutoff: 50.0 },
        seed: 0,
    });
    assert!(e.to_string().contains("no velocity sensor"), "{e}");
    let e = with(difference(0.0));
    assert!(
        matches!(
            e,
            Error::Invalid {
                field: "sensors.cutoff",
                ..
            }
        ),
        "{e}"
    );
    let e = with(Sensors {
        joints: vec![sensor(f64::NAN, 0.0, 0.0, 0.0); 2],
        ..Sensors::default()
    });
    assert!(e.to_string().contains("sensors.resolution"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// The batched simulator falls back
// ---------------------------------------------------------------------------------------------

/// The batched simulator refuses sensors and timing, so episodic tuning with sensors runs the
/// scalar episodes: `.batched()` changes nothing, bit for bit.
#[test]
fn episodic_tuning_with_sensors_is_the_same_batched_or_not() {
    use sbfc::autotune::Episode;
    use sbfc::control::{Gains, SbfcGains, Tunable};
    use sbfc::sim::batch::BatchSimulator;
    use sbfc::tune::{Executor, Jaya, Problem};
    let plant = case_study::plant((0.1, 0.2));
    let mut task = fixtures::task(0.2);
    task.sensors = noisy_sensors(VelocitySource::Sensor);
    assert!(BatchSimulator::new(&plant, &task).is_err());
    let mut delayed = fixtures::task(0.2);
    delayed.timing.delay = 1;
    assert!(BatchSimulator::new(&plant, &delayed).is_err());
    let base = case_study::sbfc(&plant.robot);
    let episode = || {
        Episode::new(
            &plant,
            &task,
            &base,
            SbfcGains::default_bounds(),
            CostKind::Rms,
            (0.05, 0.2),
        )
    };
    let run = |problem: &dyn Problem| {
        let r = Executor::new(problem, Jaya)
            .population(6)
            .seed(3)
            .start_point(base.gain_vector())
            .threads(2)
            .max_generations(1)
            .run()
            .unwrap();
        assert!(r.best_cost.is_finite());
        format!("{:?} {:?} {:?}", r.best_x, r.best_cost, r.history)
    };
    let batched = episode().batched();
    assert_eq!(batched.batch_size(), 1, "falls back to the scalar episodes");
    assert_eq!(run(&batched), run(&episode()));
    // And the sensors do reach the episodes: the ideal task's tuning differs.
    let ideal = fixtures::task(0.2);
    let plain = Episode::new(
        &plant,
        &ideal,
        &base,
        SbfcGains::default_bounds(),
        CostKind::Rms,
        (0.05, 0.2),
    );
    assert_ne!(run(&plain), run(&episode()));
}

/// The robot's own joints name the joint of an error (the check takes the robot's joints).
#[test]
fn checks_name_the_robots_joints() {
    let s = Sensors {
        joints: vec![sensor(-1.0, 0.0, 0.0, 0.0)],
        ..Sensors::default()
    };
    let e = s.check(&joints(1)).unwrap_err();
    assert!(e.to_string().contains("joint 1 (`j1`)"), "{e}");
    assert!(s.check(&joints(2)).is_err(), "one sensor for two joints");
    let robot = sbfc::dynamics::TwoLink::cdc2024();
    assert!(Sensors::default().check(robot.joints()).is_ok());
}
