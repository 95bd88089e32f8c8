//! The fixed-step closed-loop simulator: the reference discretisation (docs/simulation.md).
//!
//! For step `k = 0 … N−1`, `t_k = k · dt` (never accumulated) and:
//! 1. sample the state; at control samples (`k` a multiple of `control_every`) the controller
//!    computes `T_c` from it — or from what [`Task::sensors`] read of it (docs/sensors.md) —
//!    and advances its own state (φ̂ by explicit Euler, docs/controller.md D11); `T_c` is held
//!    between control samples, and reaches the actuators at once or, with [`Task::timing`],
//!    later (docs/simulation.md, "Timing");
//! 2. the actuators give `T = T_c + ε(t_k)(T_sat − T_c)` and `S(T)`, held over the step
//!    (zero-order hold); observers see the sample;
//! 3. the plant `(q, q̇)` advances by classic RK4, the disturbance evaluated at each stage's own
//!    `(t, q, q̇)` (stage times `t_k`, `t_k + dt/2`, `t_k + dt/2`, `t_k + dt`).
//!
//! The trigonometric terms of a step (reference, disturbance, joint angles) come from
//! trigonometric caches in the simulator's workspaces: within ≈ 1.7e-16 of the exact values and a
//! function of the angle alone, so results never depend on what a simulator ran before.
//!
//! A run stops early when the state becomes non-finite or leaves a bound (a [`Divergence`],
//! with time, joint and value), or when an [`Observer`] asks to (Ctrl-C). Either way every
//! sample before the stop has been observed, so outputs can be finalised up to it.

pub mod batch;
pub mod metrics;
mod observer;
mod outcome;
mod payload;
mod rk4;
mod sensors;
mod stops;
pub mod summary;
mod timing;

pub use observer::{Observer, Sample};
pub use outcome::{Divergence, Outcome, Quantity};
pub use payload::Payload;
pub use sensors::{JointSensor, SensorState, Sensors, VelocitySource};
pub use stops::{JointStops, StopEvent, StopLog, StopSide, StopSummary};
pub use timing::{CommandQueue, Timing};

use outcome::divergence;
use rk4::{Stages, rk4_2, rk4_with};

use crate::actuator::{ActuatorOutput, Actuators};
use crate::control::{ControlInput, Controller};
use crate::disturbance::{Disturbance, DisturbanceWorkspace, Entry};
use crate::dynamics::Manipulator;
use crate::error::{Error, check, check_len};
use crate::reference::{Reference, ReferenceWorkspace};

/// The true system: robot, actuators (faults and limits) and the unknown disturbance.
#[derive(Clone, Debug)]
pub struct Plant<M> {
    pub robot: M,
    pub actuators: Actuators,
    pub disturbance: Disturbance,
    pub entry: Entry,
    /// Position stops and velocity limits (default: none).
    pub stops: JointStops,
    /// A payload picked up during the run (default: none).
    pub payload: Option<Payload>,
}

impl<M> Plant<M> {
    /// `robot` driven through `actuators`, without disturbance (set
    /// [`Plant::disturbance`] for one).
    pub fn new(robot: M, actuators: Actuators) -> Self {
        Self {
            robot,
            actuators,
            disturbance: Disturbance::None,
            entry: Entry::Torque,
            stops: JointStops::default(),
            payload: None,
        }
    }
}

impl<M: Manipulator + Clone> Plant<M> {
    /// What a controller may assume it knows: the same robot and limits, without disturbance
    /// and without faults (the rollouts of look-ahead tuning's `model = "nominal"`,
    /// docs/online-tuning.md).
    pub fn nominal(&self) -> Self {
        Self {
            robot: self.robot.clone(),
            actuators: self.actuators.without_faults(),
            disturbance: Disturbance::None,
            entry: self.entry,
            stops: self.stops.clone(),
            payload: None,
        }
    }
}

/// Divergence bounds on the state (docs/simulation.md, I3).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StateBound {
    /// Largest allowed `|q_i|` (rad or m).
    pub q: f64,
    /// Largest allowed `|q̇_i|` (rad/s or m/s).
    pub qd: f64,
}

impl Default for StateBound {
    fn default() -> Self {
        Self { q: 1e4, qd: 1e4 }
    }
}

/// What to simulate: reference, initial state, step and horizon.
#[derive(Clone, Debug)]
pub struct Task {
    pub reference: Reference,
    /// `q(0)`.
    pub q0: Vec<f64>,
    /// `q̇(0)`.
    pub qd0: Vec<f64>,
    /// Integration step `dt` (s); default 1e-4 (10 kHz).
    pub dt: f64,
    /// Horizon `T` (s): `N = round(T / dt)` steps.
    pub duration: f64,
    /// The controller runs every `control_every` steps (control period `control_every · dt`).
    pub control_every: u32,
    pub bound: StateBound,
    /// What the controller measures (default: the exact state).
    pub sensors: Sensors,
    /// Delay and jitter between measurement and actuation (default: none).
    pub timing: Timing,
}

impl Task {
    /// Default integration step (s): the paper's 10 kHz.
    pub const DEFAULT_DT: f64 = 1e-4;

    /// Tracking `reference` for `duration` s from rest at `q = 0`, at 10 kHz, the controller at
    /// every step, the default divergence bounds. Change the fields for anything else.
    pub fn new(reference: Reference, duration: f64) -> Self {
        let n = reference.dof();
        Self {
            reference,
            q0: vec![0.0; n],
            qd0: vec![0.0; n],
            dt: Self::DEFAULT_DT,
            duration,
            control_every: 1,
            bound: StateBound::default(),
            sensors: Sensors::default(),
            timing: Timing::default(),
        }
    }

    /// Number of steps `N = round(T / dt)`.
    pub fn steps(&self) -> u64 {
        (self.duration / self.dt).round() as u64
    }

    /// `t_k = k · dt`.
    #[inline]
    pub fn time(&self, k: u64) -> f64 {
        k as f64 * self.dt
    }

    /// The sample index of time `t`: `round(t / dt)`.
    pub fn index(&self, t: f64) -> u64 {
        (t / self.dt).round().max(0.0) as u64
    }

    /// The control period `Ts = control_every · dt`.
    pub fn control_period(&self) -> f64 {
        f64::from(self.control_every) * self.dt
    }
}

/// The state of a closed loop between steps: plant state, held torque and controller state.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopState<S> {
    /// Index of the next step.
    pub k: u64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    /// `T_c` held at the actuators: the last command to arrive (docs/simulation.md, "Timing");
    /// without delay, the controller's output at the last control sample.
    pub tc: Vec<f64>,
    pub controller: S,
}

/// Every buffer one step needs, allocated once.
#[derive(Clone, Debug)]
struct Scratch<W> {
    ws: W,
    dist: DisturbanceWorkspace,
    reference: ReferenceWorkspace,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    e1: Vec<f64>,
    e2: Vec<f64>,
    signals: Vec<f64>,
    act: ActuatorOutput,
    /// RK4 buffers for any `n` (two-joint robots use arrays on the stack instead).
    stages: Stages<Vec<f64>>,
    /// Joint limits and payload: whether any is on (computed once), and the stops' log.
    limits: Limits,
    /// The sensors' readings; `None`: the controller sees the exact state (docs/sensors.md).
    sensed: Option<SensorState>,
    /// The commands in flight; `None`: each applied at its own sample (docs/simulation.md,
    /// "Timing").
    queue: Option<CommandQueue>,
}

/// The plant half's extras (docs/simulation.md, "Joint limits", "Payload"), all off by default.
#[derive(Clone, Debug)]
struct Limits {
    /// Stops, a velocity limit or a payload: the step takes [`plant_step`].
    on: bool,
    velocity: bool,
    /// The first sample index with the payload (`u64::MAX`: none).
    payload_k: u64,
    log: StopLog,
}

/// Runs closed loops of one plant on one task; reusable across controllers (tuning).
#[derive(Clone, Debug)]
pub struct Simulator<'a, M: Manipulator> {
    plant: &'a Plant<M>,
    task: &'a Task,
    scratch: Scratch<M::Workspace>,
    /// The plant with its payload (docs/simulation.md, "Payload"), built once.
    loaded: Option<Box<Plant<M>>>,
}

impl<'a, M: Manipulator> Simulator<'a, M> {
    /// Checks that every part has one entry per joint and that the numbers are usable.
    pub fn new(plant: &'a Plant<M>, task: &'a Task) -> Result<Self, Error> {
        let n = plant.robot.dof();
        check_len("actuators", plant.actuators.len(), n)?;
        check_len("reference", task.reference.dof(), n)?;
        check_len("q0", task.q0.len(), n)?;
        check_len("qd0", task.qd0.len(), n)?;
        if let Some(m) = plant.disturbance.dof() {
            check_len("disturbance", m, n)?;
        }
        if let Disturbance::Friction {
            coulomb,
            amplitude,
            omega,
            ..
        } = &plant.disturbance
        {
            check_len("disturbance.coulomb", coulomb.len(), n)?;
            check_len("disturbance.amplitude", amplitude.len(), n)?;
            check_len("disturbance.omega", omega.len(), n)?;
        }
        if let Disturbance::Sum(_) = &plant.disturbance {
            plant.disturbance.check_len(n)?;
        }
        check("dt", task.dt, "a finite step > 0 (s)", |v| {
            v.is_finite() && v > 0.0
        })?;
        check(
            "duration",
            task.duration,
            "a finite horizon ≥ 0 (s)",
            |v| v.is_finite() && v >= 0.0,
        )?;
        check(
            "control_every",
            f64::from(task.control_every),
            "an integer ≥ 1",
            |v| v >= 1.0,
        )?;
        for (field, b) in [("bound.q", task.bound.q), ("bound.qd", task.bound.qd)] {
            check(field, b, "a bound > 0", |v| v > 0.0)?;
        }
        for v in task.q0.iter().chain(&task.qd0) {
            check("initial state", *v, "finite numbers", |v| v.is_finite())?;
        }
        let (limits, loaded) = Self::limits(plant, task)?;
        task.sensors.check(plant.robot.joints())?;
        let z = || vec![0.0; n];
        let signals = Vec::with_capacity(16);
        Ok(Self {
            plant,
            task,
            scratch: Scratch {
                ws: plant.robot.workspace(),
                dist: plant.disturbance.workspace(),
                reference: task.reference.workspace(),
                q_d: z(),
                qd_d: z(),
                qdd_d: z(),
                e1: z(),
                e2: z(),
                signals,
                act: plant.actuators.output(),
                stages: Stages::new(n),
                limits,
                sensed: (!task.sensors.is_ideal())
                    .then(|| task.sensors.state(n, task.control_period())),
                queue: (!task.timing.is_ideal())
                    .then(|| task.timing.queue(n, task.control_every, task.steps())),
            },
            loaded,
        })
    }

    /// Checks the stops and the payload, builds the loaded plant.
    #[allow(clippy::type_complexity)]
    fn limits(plant: &Plant<M>, task: &Task) -> Result<(Limits, Option<Box<Plant<M>>>), Error> {
        let n = plant.robot.dof();
        plant.stops.check(n)?;
        if let Some((i, q)) = plant.stops.outside(&task.q0) {
            let e = Error::Invalid {
                field: "q0",
                expected: "an initial position within the joint's stops",
                value: q,
            };
            return Err(e.at_joint(i, &plant.robot.joints()[i].name));
        }
        let loaded = match &plant.payload {
            None => None,
            Some(p) => {
                p.check()?;
                Some(Box::new(Plant {
                    robot: plant.robot.with_payload(p.mass, p.com)?,
                    actuators: plant.actuators.clone(),
                    disturbance: plant.disturbance.clone(),
                    entry: plant.entry,
                    stops: plant.stops.clone(),
                    payload: None,
                }))
            }
        };
        // The first `k` with `t_k = k·dt ≥ at` (`u64::MAX`: later than any run reaches).
        let payload_k = plant.payload.map_or(u64::MAX, |p| {
            let x = (p.at / task.dt).ceil();
            if x >= 2f64.powi(52) {
                return u64::MAX;
            }
            let mut k = x.max(0.0) as u64;
            while k > 0 && task.time(k - 1) >= p.at {
                k -= 1;
            }
            while task.time(k) < p.at {
                k += 1;
            }
            k
        });
        let limits = Limits {
            on: !plant.stops.is_none() || plant.payload.is_some(),
            velocity: plant.stops.has_velocity(),
            payload_k,
            log: StopLog::new(n, plant.stops.has_position()),
        };
        Ok((limits, loaded))
    }

    /// What the position stops did since the last [`Simulator::initial_state`]
    /// (docs/simulation.md, "Joint limits"); empty without stops.
    pub fn stop_log(&self) -> &StopLog {
        &self.scratch.limits.log
    }

    /// The plant.
    pub fn plant(&self) -> &'a Plant<M> {
        self.plant
    }

    /// The task.
    pub fn task(&self) -> &'a Task {
        self.task
    }

    /// The loop at `t = 0`, after checking that `controller` fits and can run at the task's
    /// control period.
    pub fn initial_state<C: Controller>(
        &mut self,
        controller: &C,
    ) -> Result<LoopState<C::State>, Error> {
        let n = self.plant.robot.dof();
        check_len("controller", controller.dof(), n)?;
        controller.check_period(self.task.control_period())?;
        self.scratch
            .signals
            .resize(controller.signal_info().len(), 0.0);
        self.scratch.limits.log.clear();
        if let Some(sensed) = &mut self.scratch.sensed {
            sensed.reset();
        }
        if let Some(queue) = &mut self.scratch.queue {
            queue.reset();
        }
        Ok(LoopState {
            k: 0,
            q: self.task.q0.clone(),
            qd: self.task.qd0.clone(),
            tc: vec![0.0; n],
            controller: controller.init_state(),
        })
    }

    /// A whole run from `t = 0`.
    pub fn run<C: Controller, O: Observer>(
        &mut self,
        controller: &C,
        observer: &mut O,
    ) -> Result<Outcome, Error> {
        let mut state = self.initial_state(controller)?;
        Ok(self.run_until(controller, &mut state, self.task.steps(), observer))
    }

    /// Steps from `state.k` until `k_end` (exclusive), a divergence or an observer's stop.
    /// `state` must come from [`Simulator::initial_state`] with a controller of the same kind.
    pub fn run_until<C: Controller, O: Observer>(
        &mut self,
        controller: &C,
        state: &mut LoopState<C::State>,
        k_end: u64,
        observer: &mut O,
    ) -> Outcome {
        while state.k < k_end {
            if let Err(outcome) = self.step(controller, state, observer) {
                return outcome;
            }
        }
        Outcome::Completed { k: state.k }
    }

    /// One step of the reference discretisation (module docs). `Err` carries how the run ended.
    #[inline]
    pub fn step<C: Controller, O: Observer>(
        &mut self,
        controller: &C,
        state: &mut LoopState<C::State>,
        observer: &mut O,
    ) -> Result<(), Outcome> {
        let task = self.task;
        let plant = self.plant;
        let s = &mut self.scratch;
        let loaded = self.loaded.as_deref();
        let k = state.k;
        let t = task.time(k);

        // 1. Sample, control.
        task.reference
            .sample_cached(&mut s.reference, t, &mut s.q_d, &mut s.qd_d, &mut s.qdd_d);
        // (`n = 2` a constant: unrolled for the two-link arm.)
        let n = if state.q.len() == 2 { 2 } else { state.q.len() };
        let (e1, e2) = (&mut s.e1[..n], &mut s.e2[..n]);
        let (q, qd, q_d, qd_d) = (&state.q[..n], &state.qd[..n], &s.q_d[..n], &s.qd_d[..n]);
        for i in 0..n {
            e1[i] = q[i] - q_d[i];
            e2[i] = qd[i] - qd_d[i];
        }
        // (`control_every == 1` first: spares a 64-bit division per step at full rate.)
        let control = task.control_every == 1 || k % u64::from(task.control_every) == 0;
        // What the controller sees: the exact state, or the sensors' readings, held between
        // control samples (docs/sensors.md). `e1`, `e2` above stay the true errors.
        let (q_m, qd_m) = match &mut s.sensed {
            None => (&state.q[..], &state.qd[..]),
            Some(sensed) => {
                sense(task, sensed, k, control, &state.q, &state.qd);
                (sensed.q(), sensed.qd())
            }
        };
        let input = ControlInput {
            t,
            ts: task.control_period(),
            q: q_m,
            qd: qd_m,
            q_d: &s.q_d,
            qd_d: &s.qd_d,
            qdd_d: &s.qdd_d,
        };
        if observer.wants_signals() {
            controller.signals(&state.controller, &input, &mut s.signals);
        }
        if control {
            // With a delay the command goes into the queue, else straight to the actuators.
            let tc = match &mut s.queue {
                None => &mut state.tc[..],
                Some(queue) => queue.issued_mut(),
            };
            controller.step(&mut state.controller, &input, tc);
        }
        if let Some(queue) = &mut s.queue {
            transmit(task, queue, k, control, &mut state.tc);
        }

        // 2. Faults and limits; observers.
        plant.actuators.apply(t, &state.tc, &mut s.act);
        if s.limits.velocity {
            velocity_limit(plant, &state.qd, &mut s.act);
        }
        let flow = observer.observe(&Sample {
            k,
            t,
            q: &state.q,
            qd: &state.qd,
            q_m,
            qd_m,
            q_d: &s.q_d,
            qd_d: &s.qd_d,
            e1: &s.e1,
            e2: &s.e2,
            tc: &state.tc,
            actuators: &s.act,
            signals: &s.signals,
        });

        // 3. RK4 with S(T) held (then the stops, with the payload from its sample on).
        if s.limits.on {
            plant_step(plant, loaded, s, k, task, &mut state.q, &mut state.qd);
        } else {
            rk4(plant, s, t, task.dt, &mut state.q, &mut state.qd);
        }
        state.k = k + 1;
        if let Some(d) = divergence(&state.q, &state.qd, task.bound) {
            return Err(Outcome::Diverged(Divergence {
                k: k + 1,
                t: task.time(k + 1),
                ..d
            }));
        }
        if flow.is_break() {
            return Err(Outcome::Interrupted { k: k + 1 });
        }
        Ok(())
    }
}

/// The drive's velocity limit after `S(T)` (docs/simulation.md, "Joint limits"), out of line.
#[cold]
#[inline(never)]
fn velocity_limit<M>(plant: &Plant<M>, qd: &[f64], act: &mut ActuatorOutput) {
    plant.stops.limit_velocity(qd, act);
}

/// Step 3 with joint limits or a payload: RK4 on the loaded plant from the payload's sample on
/// (else on `plant`), then the inelastic stops on the new state, logged at `k + 1`.
#[cold]
#[inline(never)]
fn plant_step<M: Manipulator>(
    plant: &Plant<M>,
    loaded: Option<&Plant<M>>,
    s: &mut Scratch<M::Workspace>,
    k: u64,
    task: &Task,
    q: &mut [f64],
    qd: &mut [f64],
) {
    let t = task.time(k);
    match loaded {
        Some(p) if k >= s.limits.payload_k => rk4(p, s, t, task.dt, q, qd),
        _ => rk4(plant, s, t, task.dt, q, qd),
    }
    if !plant.stops.position.is_empty() {
        s.limits
            .log
            .apply(&plant.stops, k + 1, task.time(k + 1), q, qd);
    }
}

/// The sensors' readings of step `k`: a new measurement at control samples (and at the first
/// step after a reset, so that a run resumed between control samples has one), else the last
/// one held (docs/sensors.md).
#[cold]
#[inline(never)]
fn sense(task: &Task, sensed: &mut SensorState, k: u64, control: bool, q: &[f64], qd: &[f64]) {
    if control || !sensed.primed() {
        let m = k / u64::from(task.control_every);
        task.sensors.measure(sensed, m, q, qd);
    }
}

/// Sends the command of control sample `k` (if it is one) and applies into `tc` every command
/// arriving by step `k` (docs/simulation.md, "Timing").
#[cold]
#[inline(never)]
fn transmit(task: &Task, queue: &mut CommandQueue, k: u64, control: bool, tc: &mut [f64]) {
    if control {
        queue.send(k, k / u64::from(task.control_every));
    }
    queue.deliver(k, tc);
}

/// Classic RK4 over one step of `(q, q̇)` with the applied torque held. Two-joint robots run
/// it on values (`rk4_2`: unrolled, in registers), others on the scratch vectors; both perform
/// the same operations in the same order.
#[inline(always)]
fn rk4<M: Manipulator>(
    plant: &Plant<M>,
    s: &mut Scratch<M::Workspace>,
    t: f64,
    h: f64,
    q: &mut [f64],
    qd: &mut [f64],
) {
    let (ws, dist, s_t) = (&mut s.ws, &mut s.dist, &s.act.s[..]);
    match (
        <&mut [f64; 2]>::try_from(&mut *q),
        <&mut [f64; 2]>::try_from(&mut *qd),
    ) {
        (Ok(q), Ok(qd)) if s_t.len() == 2 => {
            rk4_2(plant, ws, dist, [s_t[0], s_t[1]], t, h, q, qd);
        }
        _ => rk4_with(plant, ws, dist, s_t, &mut s.stages, t, h, q, qd),
    }
}
