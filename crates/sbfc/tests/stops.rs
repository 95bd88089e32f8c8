//! Joint limits in the plant (docs/simulation.md, "Joint limits"): inelastic position stops and
//! the drive's velocity limit, against the closed form of a free slider `m q̈ = τ`.

mod common;

use std::ops::ControlFlow;

use common::fixtures::{case_study, sine_reference};
use sbfc::Error;
use sbfc::actuator::{Actuators, TorqueLimit};
use sbfc::control::{ControlInput, Controller};
use sbfc::dynamics::{ChainOptions, SerialChain};
use sbfc::sim::batch::BatchSimulator;
use sbfc::sim::{JointStops, Observer, Outcome, Plant, Sample, Simulator, StopLog, StopSide, Task};

/// A 2 kg slider along x without gravity: `q̈ = τ / 2`.
fn slider() -> SerialChain {
    let urdf = r#"<robot name="slider">
      <link name="base"/>
      <link name="carriage">
        <inertial><origin xyz="0 0 0"/><mass value="2"/>
          <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
      </link>
      <joint name="rail" type="prismatic">
        <parent link="base"/><child link="carriage"/><axis xyz="1 0 0"/>
        <limit lower="-0.1" upper="0.1" effort="500" velocity="0.3"/>
      </joint>
    </robot>"#;
    let options = ChainOptions {
        gravity: [0.0; 3],
        ..ChainOptions::default()
    };
    SerialChain::from_urdf_str(urdf, &options).unwrap()
}

const MASS: f64 = 2.0;

fn slider_plant(stops: JointStops) -> Plant<SerialChain> {
    let mut plant = Plant::new(
        slider(),
        Actuators::healthy(1, TorqueLimit::symmetric(500.0).unwrap()),
    );
    plant.stops = stops;
    plant
}

fn slider_task(duration: f64) -> Task {
    Task::new(sine_reference(&[0.0], 0.0, 0.0), duration)
}

/// `force` N until `t_flip` (s), `−force` after, flipping again every `t_flip` if `repeat`.
struct BangBang {
    force: f64,
    t_flip: f64,
    repeat: bool,
}

impl Controller for BangBang {
    type State = ();
    fn dof(&self) -> usize {
        1
    }
    fn init_state(&self) {}
    fn step(&self, _: &mut (), x: &ControlInput<'_>, tc: &mut [f64]) {
        let phase = (x.t / self.t_flip).floor() as u64;
        let flipped = if self.repeat {
            phase % 2 == 1
        } else {
            phase >= 1
        };
        tc[0] = if flipped { -self.force } else { self.force };
    }
}

/// Every sample's `q`, `q̇`, `T` and `S(T)`.
#[derive(Default)]
struct Trace {
    q: Vec<f64>,
    qd: Vec<f64>,
    t: Vec<f64>,
    s: Vec<f64>,
}

impl Observer for Trace {
    fn observe(&mut self, x: &Sample<'_>) -> ControlFlow<()> {
        self.q.push(x.q[0]);
        self.qd.push(x.qd[0]);
        self.t.push(x.actuators.t[0]);
        self.s.push(x.actuators.s[0]);
        ControlFlow::Continue(())
    }
}

/// Runs `controller`; the trace, the final state and the stop log.
fn run(
    plant: &Plant<SerialChain>,
    task: &Task,
    controller: &BangBang,
) -> (Trace, (f64, f64), StopLog) {
    let mut sim = Simulator::new(plant, task).unwrap();
    let mut state = sim.initial_state(controller).unwrap();
    let mut trace = Trace::default();
    let outcome = sim.run_until(controller, &mut state, task.steps(), &mut trace);
    assert_eq!(outcome, Outcome::Completed { k: task.steps() });
    (trace, (state.q[0], state.qd[0]), sim.stop_log().clone())
}

fn position_stops(lo: f64, hi: f64) -> JointStops {
    JointStops {
        position: vec![Some((lo, hi))],
        velocity: vec![],
    }
}

#[test]
fn a_stop_holds_q_within_its_limits_and_releases_the_joint_when_the_torque_reverses() {
    let (lo, hi, force) = (-0.1, 0.1, 1.0);
    let plant = slider_plant(position_stops(lo, hi));
    let task = slider_task(2.5);
    let controller = BangBang {
        force,
        t_flip: 1.0,
        repeat: false,
    };
    let (trace, (q_end, qd_end), log) = run(&plant, &task, &controller);
    let a = force / MASS;
    // Never outside the stops.
    assert!(
        trace
            .q
            .iter()
            .chain([&q_end])
            .all(|q| (lo..=hi).contains(q))
    );
    // Arrival at the upper stop at t = √(2 hi / a) (RK4 is exact for constant q̈), to one step.
    let t_upper = (2.0 * hi / a).sqrt();
    let t_lower = 1.0 + (2.0 * (hi - lo) / a).sqrt();
    let dt = task.dt;
    assert_eq!(log.hits(), 2, "{:?}", log.events());
    let [up, down] = log.events() else {
        panic!("two events")
    };
    assert_eq!((up.joint, up.side), (0, StopSide::Upper));
    assert_eq!((down.joint, down.side), (0, StopSide::Lower));
    assert!(
        up.t >= t_upper && up.t < t_upper + dt,
        "{} vs {t_upper}",
        up.t
    );
    assert_eq!(up.t, task.time(up.k));
    // While pushed: held at the stop with q̇ = 0 (perfectly inelastic).
    let held = (up.k as usize)..task.index(1.0) as usize;
    assert!(held.clone().all(|k| trace.q[k] == hi && trace.qd[k] == 0.0));
    // Released when the torque reverses: from rest at hi under −a, the closed form again.
    let k = task.index(1.5) as usize;
    let tau = task.time(k as u64) - 1.0;
    assert!((trace.q[k] - (hi - 0.5 * a * tau * tau)).abs() < 1e-12);
    assert!(down.t >= t_lower - dt && down.t < t_lower + dt);
    assert_eq!((q_end, qd_end), (lo, 0.0));
    // Steps at a stop: those from sample `k − 1` of each arrival to the flip, and to the end.
    let expected = (task.index(1.0) - up.k + 1) + (task.steps() - down.k + 1);
    assert_eq!(log.steps_at_stop(), &[expected]);
}

#[test]
fn the_log_keeps_its_first_events_and_counts_every_arrival() {
    // Flipping every 20 steps between stops 2 µm apart: an arrival at every flip.
    let plant = slider_plant(position_stops(-1e-6, 1e-6));
    let task = slider_task(3.0);
    let controller = BangBang {
        force: 100.0,
        t_flip: 20.0 * task.dt,
        repeat: true,
    };
    let (trace, _, log) = run(&plant, &task, &controller);
    assert!(trace.q.iter().all(|q| q.abs() <= 1e-6));
    let flips = task.steps() / 20;
    assert!(
        log.hits() >= flips - 1 && log.hits() <= flips + 1,
        "{}",
        log.hits()
    );
    assert!(log.hits() as usize > StopLog::CAP);
    assert_eq!(log.events().len(), StopLog::CAP);
    assert!(
        log.events()
            .windows(2)
            .all(|w| w[0].k < w[1].k && w[0].side != w[1].side)
    );
}

#[test]
fn the_drive_holds_the_velocity_limit_to_one_steps_acceleration() {
    let (v, force) = (0.3, 100.0);
    let plant = slider_plant(JointStops {
        position: vec![],
        velocity: vec![Some(v)],
    });
    let task = slider_task(0.05);
    let controller = BangBang {
        force,
        t_flip: 0.02,
        repeat: false,
    };
    let (trace, (_, qd_end), log) = run(&plant, &task, &controller);
    let a_dt = force / MASS * task.dt;
    let peak = trace.qd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(peak >= v, "the limit is reached");
    assert!(peak <= v + a_dt * (1.0 + 1e-9), "{peak} vs {}", v + a_dt);
    assert!(qd_end.abs() <= v + a_dt * (1.0 + 1e-9));
    // At the limit the observers see the cut torque, flagged as saturated.
    for k in 0..trace.qd.len() {
        let pushing = trace.t[k] * trace.qd[k] > 0.0 && trace.qd[k].abs() >= v;
        assert_eq!(
            trace.s[k],
            if pushing { 0.0 } else { trace.t[k] },
            "k = {k}"
        );
    }
    // Braking is never cut: after the flip the slider decelerates at the full −a.
    let k = task.index(0.02) as usize;
    assert!((trace.qd[k + 10] - (trace.qd[k] - 10.0 * a_dt)).abs() < 1e-12);
    assert!(log.events().is_empty() && log.hits() == 0);
}

#[test]
fn stops_from_the_urdf_limits() {
    let robot = slider();
    let stops = JointStops::from_joints(sbfc::dynamics::Manipulator::joints(&robot), true, true);
    assert_eq!(stops.position, vec![Some((-0.1, 0.1))]);
    assert_eq!(stops.velocity, vec![Some(0.3)]);
    assert!(JointStops::from_joints(&[], false, false).is_none());
}

#[test]
fn stops_that_never_act_leave_the_run_bit_identical() {
    let (mut plant, task, sbfc) = case_study(2.0);
    let mut off = Trace::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut off)
        .unwrap();
    plant.stops = JointStops {
        position: vec![Some((-1e3, 1e3)); 2],
        velocity: vec![Some(1e3); 2],
    };
    let mut on = Trace::default();
    let mut sim = Simulator::new(&plant, &task).unwrap();
    sim.run(&sbfc, &mut on).unwrap();
    assert_eq!(off.q, on.q);
    assert_eq!(off.qd, on.qd);
    assert_eq!(off.s, on.s);
    assert_eq!(sim.stop_log().hits(), 0);
    assert_eq!(sim.stop_log().steps_at_stop(), &[0, 0]);
}

#[test]
fn bad_stops_and_an_initial_state_outside_them_are_refused() {
    let task = slider_task(0.1);
    let plant = slider_plant(position_stops(0.1, -0.1));
    let e = Simulator::new(&plant, &task).unwrap_err();
    assert!(e.to_string().contains("stops.position.upper"), "{e}");
    let plant = slider_plant(JointStops {
        position: vec![],
        velocity: vec![Some(0.0)],
    });
    let e = Simulator::new(&plant, &task).unwrap_err();
    assert!(e.to_string().contains("stops.velocity"), "{e}");
    let plant = slider_plant(JointStops {
        position: vec![None, None],
        velocity: vec![],
    });
    assert!(matches!(
        Simulator::new(&plant, &task),
        Err(Error::Size {
            what: "stops.position",
            got: 2,
            expected: 1
        })
    ));
    let plant = slider_plant(position_stops(0.05, 0.1));
    let e = Simulator::new(&plant, &task).unwrap_err();
    assert!(
        e.to_string().contains("q0") && e.to_string().contains("rail"),
        "{e}"
    );
}

#[test]
fn the_batched_simulator_refuses_stops_and_the_nominal_model_keeps_them() {
    let (mut plant, task, _) = case_study(0.1);
    plant.stops = JointStops {
        position: vec![Some((-3.0, 3.0)); 2],
        velocity: vec![],
    };
    assert!(BatchSimulator::new(&plant, &task).is_err());
    assert_eq!(plant.nominal().stops, plant.stops);
}

#[test]
fn batched_tuning_falls_back_to_scalar_episodes_on_a_plant_with_stops() {
    use sbfc::autotune::Episode;
    use sbfc::control::{Gains, SbfcGains, Tunable};
    use sbfc::sim::metrics::CostKind;
    use sbfc::tune::Problem;
    let (mut plant, task, base) = case_study(0.2);
    plant.stops = JointStops {
        position: vec![Some((-1.2, 0.2)), Some((-0.5, 1.0))],
        velocity: vec![Some(2.0); 2],
    };
    let bounds = SbfcGains::default_bounds();
    let episode = Episode::new(&plant, &task, &base, bounds, CostKind::Rms, (0.0, 0.2));
    let batched = Episode::new(
        &plant,
        &task,
        &base,
        SbfcGains::default_bounds(),
        CostKind::Rms,
        (0.0, 0.2),
    )
    .batched();
    let x = base.gain_vector();
    let xs: Vec<f64> = [x.clone(), x.iter().map(|g| g * 1.1).collect()].concat();
    let mut costs = [0.0; 2];
    batched.cost_batch(&xs, &mut costs);
    assert!(costs[0].is_finite());
    assert_eq!(costs[0], episode.cost(&x));
    assert_eq!(costs[1], episode.cost(&xs[x.len()..]));
}
